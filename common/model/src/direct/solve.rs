//! Small dense solves done once at construction (stencil weights, spline pieces).

/// Solves the N × N system held in the first N columns of the augmented matrix `a`
/// (right-hand side in column N, so M = N + 1) by Gaussian elimination with partial
/// pivoting. The callers' systems (Vandermonde-type on distinct points, Gram matrices of
/// at least N distinct points) are never singular.
pub fn augmented<const N: usize, const M: usize>(mut a: [[f64; M]; N]) -> [f64; N] {
    debug_assert_eq!(M, N + 1);
    for c in 0..N {
        let p = (c..N)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap_or(c);
        a.swap(c, p);
        let pivot = a[c];
        for row in a.iter_mut().skip(c + 1) {
            let f = row[c] / pivot[c];
            for (x, p) in row.iter_mut().zip(pivot.iter()).skip(c) {
                *x -= f * p;
            }
        }
    }
    let mut x = [0.0; N];
    for r in (0..N).rev() {
        let s: f64 = (r + 1..N).map(|k| a[r][k] * x[k]).sum();
        x[r] = (a[r][N] - s) / a[r][r];
    }
    x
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
    }
}
