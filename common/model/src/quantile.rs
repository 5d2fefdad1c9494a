//! Normal quantiles for the confidence limits of eq. (18).
//!
//! The paper rounds λ to 1.96 (95 %) and 0.674 (50 %); we use the exact quantiles so any
//! level can be requested and 95 %/50 % agree with statsmodels' intervals.

/// λ for the 95 % limits of eq. (18): Φ⁻¹(0.975).
pub const Z95: f64 = 1.959_963_984_540_054;
/// λ for the 50 % limits of eq. (18): Φ⁻¹(0.75).
pub const Z50: f64 = 0.674_489_750_196_081_7;

/// Φ⁻¹(p) for p ∈ (0, 1) (NaN outside): Acklam's rational approximation, relative
/// error < 1.2e-9 — far below the uncertainty of any estimated σ_a.
pub fn normal_quantile(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let lo = 0.02425;
    if p < lo {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - lo {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    }
}

/// λ of eq. (18) for a two-sided interval of probability `level` ∈ (0, 1):
/// Φ⁻¹((1 + level) / 2).
pub fn two_sided_z(level: f64) -> f64 {
    normal_quantile(0.5 * (1.0 + level))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_quantiles() {
        assert!((two_sided_z(0.95) - Z95).abs() < 1e-8 * Z95);
        assert!((two_sided_z(0.5) - Z50).abs() < 1e-8 * Z50);
        assert!((normal_quantile(0.5)).abs() < 1e-12);
        assert!((normal_quantile(0.001) + 3.090_232_306_167_813).abs() < 1e-8 * 3.1);
        assert!(normal_quantile(0.0).is_nan() && normal_quantile(1.5).is_nan());
    }
}
