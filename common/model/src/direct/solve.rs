//! Small dense solves done once at construction (stencil weights, spline pieces).

/// Solves the N × N system held in the first N columns of the augmented matrix `a`
/// (right-hand side in column N, so M = N + 1) by Gaussian elimination with partial
/// pivoting. The callers' systems (Vandermonde-type on distinct points, Gram matrices of
/// at least N distinct points) are never singular.
pub fn augmented<const N: usize, const M: usize>(a: [[f64; M]; N]) -> [f64; N] {
    debug_assert_eq!(M, N + 1);
    let mut m: Vec<f64> = a.iter().flat_map(|row| row[..N].iter().copied()).collect();
    let mut x: [f64; N] = std::array::from_fn(|r| a[r][N]);
    dense(N, &mut m, &mut x);
    x
}

/// Solves the m × m system `a` (row-major) x = `b` in place (x in `b`) by Gaussian
/// elimination with partial pivoting; for systems sized at run time (a knot refinement,
/// [`super::coarsen`]). A zero pivot leaves that unknown 0.
pub fn dense(m: usize, a: &mut [f64], b: &mut [f64]) {
    for c in 0..m {
        let p = (c..m)
            .max_by(|&i, &j| a[i * m + c].abs().total_cmp(&a[j * m + c].abs()))
            .unwrap_or(c);
        if p != c {
            for k in 0..m {
                a.swap(c * m + k, p * m + k);
            }
            b.swap(c, p);
        }
        let pivot = a[c * m + c];
        if pivot == 0.0 {
            continue;
        }
        for r in c + 1..m {
            let f = a[r * m + c] / pivot;
            for k in c..m {
                a[r * m + k] -= f * a[c * m + k];
            }
            b[r] -= f * b[c];
        }
    }
    for r in (0..m).rev() {
        let s: f64 = (r + 1..m).map(|k| a[r * m + k] * b[k]).sum();
        let d = a[r * m + r];
        b[r] = if d == 0.0 { 0.0 } else { (b[r] - s) / d };
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn solves_a_pivoting_system() {
        // 0·x + y = 2, x + y = 3 needs a row swap: x = 1, y = 2.
        let x = super::augmented([[0.0, 1.0, 2.0], [1.0, 1.0, 3.0]]);
        assert!(
            (x[0] - 1.0).abs() < 1e-12 && (x[1] - 2.0).abs() < 1e-12,
            "{x:?}"
        );
        let (mut a, mut b) = ([0.0, 1.0, 1.0, 1.0], [2.0, 3.0]);
        super::dense(2, &mut a, &mut b);
        assert!(
            (b[0] - 1.0).abs() < 1e-12 && (b[1] - 2.0).abs() < 1e-12,
            "{b:?}"
        );
    }
}
