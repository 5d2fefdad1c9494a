//! Wave spectra (JONSWAP, Pierson–Moskowitz) seen through a single-degree-of-freedom ship
//! response, and the correlation R(τ) = ∫₀^∞ S_x(ω) cos ωτ dω by quadrature.
//!
//! *Why a quadrature with positive weights*: R(τ) = Σ_j w_j S_x(ω_j) cos ω_j τ is exactly
//! the covariance of a sum of random-phase cosines, so it is positive definite for any
//! grid, and its derivatives R⁽ᵏ⁾ (the same sum with ωᵏ and sin/cos) are exactly
//! consistent with it. The model *is* the quadrature: generator, tests and prediction limit
//! all use the same numbers. The grid is uniform in ln ω (Simpson weights), fine enough that
//! the quasi-period 2π/Δω of the sum is thousands of seconds, far beyond any lag used.

use super::DERIVATIVES;
use crate::portable;

/// Number of quadrature nodes (odd, for Simpson's rule).
const NODES: usize = 6001;
/// Recompute the rotations exactly every this many lags (bounds rounding drift).
const RESEED: usize = 128;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WaveSpectrum {
    /// JONSWAP with peak enhancement γ (γ = 1 is Pierson–Moskowitz).
    Jonswap {
        gamma: f64,
    },
    PiersonMoskowitz,
}

/// The discretised response spectrum: nodes ω_j (rad/s) and weights w_j·S_x(ω_j) (deg²).
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralModel {
    omega: Vec<f64>,
    weight: Vec<f64>,
}

impl SpectralModel {
    /// `hs` significant wave height (m), `tp` peak period (s); the response has natural
    /// period `natural_period` (s), damping ratio `damping` and static gain `gain` (deg/m).
    pub fn new(
        spectrum: WaveSpectrum,
        hs: f64,
        tp: f64,
        natural_period: f64,
        damping: f64,
        gain: f64,
    ) -> Self {
        let two_pi = 2.0 * std::f64::consts::PI;
        let wp = two_pi / tp;
        let wn = two_pi / natural_period;
        let lo = 0.3 * wp.min(wn);
        let hi = 40.0 * wp.max(wn);
        let (ln_lo, ln_hi) = (portable::ln(lo), portable::ln(hi));
        let h = (ln_hi - ln_lo) / (NODES - 1) as f64;
        let gamma = match spectrum {
            WaveSpectrum::Jonswap { gamma } => gamma,
            WaveSpectrum::PiersonMoskowitz => 1.0,
        };
        let norm = 1.0 - 0.287 * portable::ln(gamma);
        let mut omega = Vec::with_capacity(NODES);
        let mut weight = Vec::with_capacity(NODES);
        for j in 0..NODES {
            let w = portable::exp(ln_lo + j as f64 * h);
            let simpson = if j == 0 || j == NODES - 1 {
                1.0
            } else if j % 2 == 1 {
                4.0
            } else {
                2.0
            };
            // dω = ω du in the log variable
            let dw = simpson * h / 3.0 * w;
            let s_eta = wave_elevation(w, wp, hs, gamma, norm);
            let r = w / wn;
            let h2 = gain * gain / ((1.0 - r * r) * (1.0 - r * r) + (2.0 * damping * r).powi(2));
            omega.push(w);
            weight.push(dw * s_eta * h2);
        }
        SpectralModel { omega, weight }
    }

    /// R⁽ᵏ⁾(τ), k = 0..4, by direct summation.
    pub fn derivatives_at(&self, tau: f64) -> [f64; DERIVATIVES] {
        let mut out = [0.0; DERIVATIVES];
        for (&w, &a) in self.omega.iter().zip(&self.weight) {
            let (s, c) = portable::sin_cos(w * tau);
            accumulate(&mut out, w, a, s, c);
        }
        out
    }

    /// R⁽ᵏ⁾(offset + s·dt), s = 0..n: the phase of each node is advanced by a rotation,
    /// re-seeded exactly every [`RESEED`] lags.
    pub fn lag_table(&self, offset: f64, dt: f64, n: usize) -> Vec<[f64; DERIVATIVES]> {
        let m = self.omega.len();
        let mut sin = vec![0.0; m];
        let mut cos = vec![0.0; m];
        let step: Vec<(f64, f64)> = self
            .omega
            .iter()
            .map(|&w| portable::sin_cos(w * dt))
            .collect();
        let mut out = Vec::with_capacity(n);
        for s in 0..n {
            let tau = offset + s as f64 * dt;
            let mut acc = [0.0; DERIVATIVES];
            for j in 0..m {
                if s % RESEED == 0 {
                    let (sj, cj) = portable::sin_cos(self.omega[j] * tau);
                    sin[j] = sj;
                    cos[j] = cj;
                } else {
                    let (ds, dc) = step[j];
                    let (sj, cj) = (sin[j], cos[j]);
                    sin[j] = sj * dc + cj * ds;
                    cos[j] = cj * dc - sj * ds;
                }
                accumulate(&mut acc, self.omega[j], self.weight[j], sin[j], cos[j]);
            }
            out.push(acc);
        }
        out
    }
}

/// d/dτ of cos ωτ: −ω sin, −ω² cos, ω³ sin, ω⁴ cos.
#[inline]
fn accumulate(out: &mut [f64; DERIVATIVES], w: f64, a: f64, s: f64, c: f64) {
    let w2 = w * w;
    out[0] += a * c;
    out[1] -= a * w * s;
    out[2] -= a * w2 * c;
    out[3] += a * w2 * w * s;
    out[4] += a * w2 * w2 * c;
}

/// One-sided wave elevation spectrum (m²·s): Pierson–Moskowitz
/// S = (5/16) Hs² ωp⁴ ω⁻⁵ exp(−1.25 (ωp/ω)⁴), times the JONSWAP peak enhancement
/// γ^exp(−(ω−ωp)²/(2σ²ωp²)) (σ = 0.07 below the peak, 0.09 above) and the normalisation
/// 1 − 0.287 ln γ that keeps Hs = 4√m₀ approximately.
fn wave_elevation(w: f64, wp: f64, hs: f64, gamma: f64, norm: f64) -> f64 {
    let x = wp / w;
    let x4 = x * x * x * x;
    let pm = 5.0 / 16.0 * hs * hs * x4 / w * portable::exp(-1.25 * x4);
    if gamma == 1.0 {
        return pm;
    }
    let sigma = if w <= wp { 0.07 } else { 0.09 };
    let d = (w - wp) / (sigma * wp);
    norm * pm * portable::powf(gamma, portable::exp(-0.5 * d * d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hs_is_four_root_m0_for_unit_gain_far_below_resonance() {
        // natural period tiny ⇒ |H| ≈ gain over the wave band: Var x ≈ gain² m₀ = gain² Hs²/16
        for spectrum in [
            WaveSpectrum::PiersonMoskowitz,
            WaveSpectrum::Jonswap { gamma: 3.3 },
        ] {
            let m = SpectralModel::new(spectrum, 2.0, 8.0, 0.05, 0.5, 1.0);
            let m0 = m.derivatives_at(0.0)[0];
            assert!(
                (4.0 * m0.sqrt() - 2.0).abs() < 0.05,
                "{spectrum:?}: Hs {}",
                4.0 * m0.sqrt()
            );
        }
    }

    #[test]
    fn rotated_lag_table_matches_direct_sums() {
        let m = SpectralModel::new(
            WaveSpectrum::Jonswap { gamma: 3.3 },
            3.0,
            9.0,
            10.0,
            0.1,
            2.0,
        );
        let table = m.lag_table(0.125, 0.05, 600);
        for &s in &[0usize, 1, 127, 128, 300, 599] {
            let d = m.derivatives_at(0.125 + s as f64 * 0.05);
            for k in 0..DERIVATIVES {
                let scale = m.derivatives_at(0.0)[k & !1].abs();
                assert!((table[s][k] - d[k]).abs() < 1e-11 * scale, "s={s} k={k}");
            }
        }
    }
}
