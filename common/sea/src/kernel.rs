//! The generator's hot loop: one coefficient row of the frozen VAR(L) dotted with
//! [`BLOCK`] consecutive windows of the history at once.
//!
//! *Why blocked*: a VAR(L) row of a smooth latent is 3L coefficients (≈ 6 600 for the
//! moderate roll, 53 KB), so one sample at a time streams every coefficient from L2 once
//! per sample. Computing the far part of [`BLOCK`] future samples in one pass (the
//! windows overlap; the slots of the not-yet-generated samples hold 0 and their terms are
//! added afterwards, see `var.rs`) loads each coefficient once per block.
//!
//! *Why the same bytes everywhere*: each of the BLOCK dot products uses four lane
//! accumulators in a fixed order, combined as (a0 + a1) + (a2 + a3), then the remainder
//! in order. Rust never reassociates or contracts (no FMA) floating-point operations, so
//! the AVX build of the same body (selected at run time) gives bit-identical results to
//! the baseline SSE2 one; only the speed differs.

/// Samples per coefficient pass.
pub const BLOCK: usize = 4;

/// out[b] = Σ_i c[i] · x[b·stride + i], b < BLOCK; `x` must hold (BLOCK−1)·stride + c.len().
#[inline(always)]
fn dots_body(c: &[f64], x: &[f64], stride: usize) -> [f64; BLOCK] {
    let n = c.len();
    let n4 = n / 4 * 4;
    let xs: [&[f64]; BLOCK] = std::array::from_fn(|b| &x[b * stride..b * stride + n]);
    let mut acc = [[0.0f64; 4]; BLOCK];
    for (ci, cc) in c[..n4].chunks_exact(4).enumerate() {
        let i = ci * 4;
        for b in 0..BLOCK {
            let xx = &xs[b][i..i + 4];
            for k in 0..4 {
                acc[b][k] += cc[k] * xx[k];
            }
        }
    }
    std::array::from_fn(|b| {
        let a = &acc[b];
        let mut s = (a[0] + a[1]) + (a[2] + a[3]);
        for i in n4..n {
            s += c[i] * xs[b][i];
        }
        s
    })
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn dots_avx(c: &[f64], x: &[f64], stride: usize) -> [f64; BLOCK] {
    dots_body(c, x, stride)
}

/// Whether the AVX body may run here (checked once per latent at construction).
pub fn avx_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// [`BLOCK`] dot products of `c` with the windows `x[b·stride..][..c.len()]`.
/// `avx` must come from [`avx_available`].
#[inline]
pub fn block_dots(c: &[f64], x: &[f64], stride: usize, avx: bool) -> [f64; BLOCK] {
    assert!(
        x.len() >= (BLOCK - 1) * stride + c.len(),
        "window too short"
    );
    #[cfg(target_arch = "x86_64")]
    if avx {
        // SAFETY: `avx` is true only when `avx_available()` detected AVX on this CPU.
        return unsafe { dots_avx(c, x, stride) };
    }
    let _ = avx;
    dots_body(c, x, stride)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both bodies give the same bits, and the value of a plain dot product (to rounding).
    #[test]
    fn avx_and_baseline_agree_bit_for_bit() {
        let c: Vec<f64> = (0..1003)
            .map(|i| ((i * 37 % 101) as f64 - 50.0) / 7.0)
            .collect();
        let x: Vec<f64> = (0..1003 + 3 * 3)
            .map(|i| ((i * 53 % 97) as f64).sin())
            .collect();
        let base = block_dots(&c, &x, 3, false);
        let fast = block_dots(&c, &x, 3, avx_available());
        assert_eq!(base.map(f64::to_bits), fast.map(f64::to_bits));
        for (b, v) in base.iter().enumerate() {
            let plain: f64 = c.iter().zip(&x[3 * b..]).map(|(a, y)| a * y).sum();
            assert!(
                (v - plain).abs() < 1e-10 * (1.0 + plain.abs()),
                "{v} vs {plain}"
            );
        }
    }
}
