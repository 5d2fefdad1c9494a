//! Small dense q×q helpers (row-major slices) for the block recursion. q ≤ 3 for the
//! latent processes, so plain loops beat any library here and keep the order of
//! floating-point operations fixed (bit-reproducible results).

/// out −= a·b (q×q). The 1×1 and 3×3 cases (angle-only and (x, x′, x″) latents) are
/// instantiated with a constant size so the compiler unrolls them: the recursion's inner
/// loop, O(n q³) per order, is most of the build and start-up time. Same operations in the
/// same order for every size, so the results are bit-identical to the generic loop.
pub fn mul_sub(a: &[f64], b: &[f64], q: usize, out: &mut [f64]) {
    match q {
        1 => mul_sub_n::<1>(a, b, out),
        2 => mul_sub_n::<2>(a, b, out),
        3 => mul_sub_n::<3>(a, b, out),
        _ => mul_sub_dyn(a, b, q, out),
    }
}

#[inline(always)]
fn mul_sub_n<const Q: usize>(a: &[f64], b: &[f64], out: &mut [f64]) {
    let (a, b, out) = (&a[..Q * Q], &b[..Q * Q], &mut out[..Q * Q]);
    for i in 0..Q {
        for j in 0..Q {
            let mut s = 0.0;
            for k in 0..Q {
                s += a[i * Q + k] * b[k * Q + j];
            }
            out[i * Q + j] -= s;
        }
    }
}

fn mul_sub_dyn(a: &[f64], b: &[f64], q: usize, out: &mut [f64]) {
    for i in 0..q {
        for j in 0..q {
            let mut s = 0.0;
            for k in 0..q {
                s += a[i * q + k] * b[k * q + j];
            }
            out[i * q + j] -= s;
        }
    }
}

/// out −= a·bᵀ (q×q).
pub fn mul_sub_bt(a: &[f64], b: &[f64], q: usize, out: &mut [f64]) {
    for i in 0..q {
        for j in 0..q {
            let mut s = 0.0;
            for k in 0..q {
                s += a[i * q + k] * b[j * q + k];
            }
            out[i * q + j] -= s;
        }
    }
}

/// out = aᵀ.
pub fn transpose(a: &[f64], q: usize, out: &mut [f64]) {
    for i in 0..q {
        for j in 0..q {
            out[j * q + i] = a[i * q + j];
        }
    }
}

/// Symmetrises a in place (rounding makes V_n drift from symmetry).
pub fn symmetrise(a: &mut [f64], q: usize) {
    for i in 0..q {
        for j in 0..i {
            let m = 0.5 * (a[i * q + j] + a[j * q + i]);
            a[i * q + j] = m;
            a[j * q + i] = m;
        }
    }
}

/// Lower Cholesky factor of symmetric `a` into `l`. Fails, returning the offending pivot,
/// when a pivot is not above `floor` (the matrix is not numerically positive definite).
pub fn cholesky(a: &[f64], n: usize, floor: f64, l: &mut [f64]) -> Result<(), f64> {
    for x in l.iter_mut().take(n * n) {
        *x = 0.0;
    }
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= l[j * n + k] * l[j * n + k];
        }
        // written so that NaN fails too
        if d.partial_cmp(&floor) != Some(std::cmp::Ordering::Greater) {
            return Err(d);
        }
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = s / d;
        }
    }
    Ok(())
}

/// out = b·A⁻¹ for symmetric A = L·Lᵀ (each row x of out solves A xᵀ = bᵀ).
pub fn right_solve(l: &[f64], b: &[f64], q: usize, out: &mut [f64]) {
    for r in 0..q {
        let row = &mut out[r * q..(r + 1) * q];
        row.copy_from_slice(&b[r * q..(r + 1) * q]);
        for i in 0..q {
            let mut s = row[i];
            for k in 0..i {
                s -= l[i * q + k] * row[k];
            }
            row[i] = s / l[i * q + i];
        }
        for i in (0..q).rev() {
            let mut s = row[i];
            for k in i + 1..q {
                s -= l[k * q + i] * row[k];
            }
            row[i] = s / l[i * q + i];
        }
    }
}
