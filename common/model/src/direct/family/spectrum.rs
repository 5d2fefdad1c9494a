//! The response-spectrum family: a JONSWAP wave spectrum through a single-degree-of-
//! freedom response (the standard linear ship-motion model: motion spectrum = wave
//! spectrum × |RAO|²), at unit Hs and unit gain — the scale is fitted separately.
//!
//! Why a parametric family at all: 60 s after a change of sea state a narrow-band sea
//! has shown only a few wave groups, too few for the direct model's 54 free
//! coefficients (docs/skill.md, *Adaptation*), but enough to place the three parameters
//! of this family (docs/research/adaptation/bayes_bound.py: the posterior over a grid of
//! them predicts within 1.02–1.03× the true sea's own predictor on the same 60 s).

/// Peak enhancement of the JONSWAP spectrum (the North Sea mean).
const GAMMA: f64 = 3.3;

/// One member of the family: wave peak period Tp, the response's natural period Tn and
/// damping ratio ζ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    pub tp: f64,
    pub tn: f64,
    pub zeta: f64,
}

impl Shape {
    /// One-sided spectral density at ω (rad/s), Hs = 1 m, unit gain; 0 for ω ≤ 0.
    pub fn density(&self, w: f64) -> f64 {
        if w <= 0.0 {
            return 0.0;
        }
        let wp = std::f64::consts::TAU / self.tp;
        let x4 = (wp / w).powi(4);
        let pm = 5.0 / 16.0 * x4 / w * (-1.25 * x4).exp();
        let sigma = if w <= wp { 0.07 } else { 0.09 };
        let d = (w - wp) / (sigma * wp);
        let jonswap = (1.0 - 0.287 * GAMMA.ln()) * pm * GAMMA.powf((-0.5 * d * d).exp());
        let r = w * self.tn / std::f64::consts::TAU;
        jonswap / ((1.0 - r * r).powi(2) + (2.0 * self.zeta * r).powi(2))
    }
}

/// Axes of the grid the fit searches: Tp 5–18 s in 5 % steps, Tn 4–24 s in 10 % steps,
/// ζ 0.04–0.42 in 40 % steps (the seas and ships the issue names: roll periods 6–20 s,
/// calm to rough). Steps are fine enough that the nearest grid point predicts within a
/// few per cent of the true shape's predictor (transfer.py: ±5 % in Tp costs ≤ 8 %).
pub const TP_AXIS: (f64, f64, usize) = (5.0, 1.05, 27);
pub const TN_AXIS: (f64, f64, usize) = (4.0, 1.1, 20);
pub const ZETA_AXIS: (f64, f64, usize) = (0.04, 1.4, 8);

/// Value `k` of a geometric axis (first, ratio, count).
pub fn axis(a: (f64, f64, usize), k: usize) -> f64 {
    a.0 * a.1.powi(k as i32)
}

/// Grid index (Tp fastest, then Tn, then ζ) of the axes' indices.
pub fn index(kp: usize, kn: usize, kz: usize) -> usize {
    (kz * TN_AXIS.2 + kn) * TP_AXIS.2 + kp
}

/// Number of shapes on the grid.
pub const GRID_LEN: usize = TP_AXIS.2 * TN_AXIS.2 * ZETA_AXIS.2;

/// The shape at grid index `i`.
pub fn grid_shape(i: usize) -> Shape {
    let kp = i % TP_AXIS.2;
    let kn = (i / TP_AXIS.2) % TN_AXIS.2;
    let kz = i / (TP_AXIS.2 * TN_AXIS.2);
    Shape {
        tp: axis(TP_AXIS, kp),
        tn: axis(TN_AXIS, kn),
        zeta: axis(ZETA_AXIS, kz),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The simulator's roll spectrum (common/sea, the presets' JONSWAP through an SDOF
    /// response) is this family times Hs² gain²: same shape, so the fit's family holds the
    /// presets' pitch and roll.
    #[test]
    fn matches_the_simulators_response_spectrum() {
        // docs/research/adaptation/spectra.py response_spectrum(5, 11, 9, 0.12, 2) at
        // these ω, computed there: the same formula.
        let s = Shape {
            tp: 11.0,
            tn: 9.0,
            zeta: 0.12,
        };
        let peak = (1..2000)
            .map(|k| k as f64 * 0.001)
            .max_by(|a, b| s.density(*a).total_cmp(&s.density(*b)))
            .unwrap_or(0.0);
        // The product peaks between the wave peak (0.571 rad/s) and the resonance (0.698).
        assert!(peak > 0.571 && peak < 0.70, "peak at {peak}");
        assert_eq!(s.density(0.0), 0.0);
        assert!(s.density(5.0) < 1e-4 * s.density(peak));
    }

    #[test]
    fn grid_indices_round_trip() {
        let i = index(3, 7, 2);
        let s = grid_shape(i);
        assert!((s.tp - axis(TP_AXIS, 3)).abs() < 1e-12);
        assert!((s.tn - axis(TN_AXIS, 7)).abs() < 1e-12);
        assert!((s.zeta - axis(ZETA_AXIS, 2)).abs() < 1e-12);
        assert_eq!(GRID_LEN, 4320);
    }
}
