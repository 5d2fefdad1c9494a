//! Correlation models of one latent stationary process and their lag tables.
//!
//! A *smooth* model (gauss-cos, wave spectrum) is mean-square twice differentiable, so the
//! generator can produce the joint process Z = (x, x′, x″) whose cross-covariances follow
//! from R(τ) alone: E[x⁽ᵐ⁾(t+τ) x⁽ⁿ⁾(t)] = (−1)ⁿ R⁽ᵐ⁺ⁿ⁾(τ). A *rough* model (exponential,
//! table, recorded) defines x only at the sample instants, so it has no derivative truth.

mod spectrum;
mod table;

pub use spectrum::{SpectralModel, WaveSpectrum};
pub use table::{estimate_autocovariance, read_table};

use crate::portable;

/// Number of derivatives of R needed for the (x, x′, x″) joint process: R, R′ … R⁗.
pub const DERIVATIVES: usize = 5;

/// A validated correlation model (units: degrees, seconds).
#[derive(Debug, Clone, PartialEq)]
pub enum Correlation {
    /// The paper's roll model, R(τ) = σ² e^{−ατ²} cos βτ, β = 2π/period (β = 0 without period).
    GaussCos { sigma: f64, alpha: f64, beta: f64 },
    /// R(τ) = σ² e^{−|τ|/T}: the sampled process is AR(1) (φ = e^{−Δt/T}); rough.
    Exponential { sigma: f64, time_constant: f64 },
    /// A wave spectrum through a single-degree-of-freedom response, by quadrature.
    Spectral(SpectralModel),
    /// R_s at lags s = 0, 1, … samples (zero beyond the table); rough.
    Table { lags: Vec<f64> },
}

impl Correlation {
    /// Whether the model has derivatives (and the latent is the 3-component joint process).
    pub fn is_smooth(&self) -> bool {
        matches!(
            self,
            Correlation::GaussCos { .. } | Correlation::Spectral(_)
        )
    }

    /// Components of the latent process: 3 for smooth models (x, x′, x″), 1 otherwise.
    pub fn components(&self) -> usize {
        if self.is_smooth() {
            3
        } else {
            1
        }
    }

    /// R(0), the variance in deg².
    pub fn variance(&self) -> f64 {
        match self {
            Correlation::GaussCos { sigma, .. } | Correlation::Exponential { sigma, .. } => {
                sigma * sigma
            }
            Correlation::Spectral(m) => m.derivatives_at(0.0)[0],
            Correlation::Table { lags } => lags[0],
        }
    }

    /// R⁽ᵏ⁾(offset + s·dt) for k = 0..4 and s = 0..n (rough models fill only k = 0).
    /// Tables ignore `offset` unless it is a whole number of samples (callers check).
    pub fn lag_table(&self, offset: f64, dt: f64, n: usize) -> Vec<[f64; DERIVATIVES]> {
        match self {
            Correlation::GaussCos { sigma, alpha, beta } => (0..n)
                .map(|s| gauss_cos(sigma * sigma, *alpha, *beta, offset + s as f64 * dt))
                .collect(),
            Correlation::Exponential {
                sigma,
                time_constant,
            } => (0..n)
                .map(|s| {
                    let tau = (offset + s as f64 * dt).abs();
                    [
                        sigma * sigma * portable::exp(-tau / time_constant),
                        0.0,
                        0.0,
                        0.0,
                        0.0,
                    ]
                })
                .collect(),
            Correlation::Spectral(m) => m.lag_table(offset, dt, n),
            Correlation::Table { lags } => {
                let shift = (offset / dt).round() as i64;
                (0..n)
                    .map(|s| {
                        let lag = (s as i64 + shift).unsigned_abs() as usize;
                        [lags.get(lag).copied().unwrap_or(0.0), 0.0, 0.0, 0.0, 0.0]
                    })
                    .collect()
            }
        }
    }

    /// Lag (in samples) beyond which every |R⁽ᵏ⁾(s·dt)| used by the latent is below
    /// `tolerance` × its value scale, searched up to `cap`. This is the order L of the
    /// streaming filter (at least 1).
    pub fn negligible_lag(&self, dt: f64, tolerance: f64, cap: usize) -> usize {
        if let Correlation::Table { lags } = self {
            let last = lags
                .iter()
                .rposition(|r| r.abs() > tolerance * lags[0])
                .unwrap_or(0);
            return (last + 1).clamp(1, cap.max(1));
        }
        let table = self.lag_table(0.0, dt, cap + 1);
        let kmax = if self.is_smooth() { DERIVATIVES } else { 1 };
        // value scale of R⁽ᵏ⁾: √(Var x⁽ⁱ⁾ Var x⁽ʲ⁾) with i + j = k; use the geometric
        // mean of the variances R(0), −R″(0), R⁗(0) that bracket it.
        let var = [table[0][0], -table[0][2], table[0][4]];
        let scale = |k: usize| -> f64 {
            let i = k / 2;
            let j = k - i;
            (var[i.min(2)] * var[j.min(2)]).sqrt()
        };
        let last = (0..=cap)
            .rev()
            .find(|&s| (0..kmax).any(|k| table[s][k].abs() > tolerance * scale(k)))
            .unwrap_or(0);
        (last + 1).clamp(1, cap.max(1))
    }
}

/// R⁽ᵏ⁾(τ), k = 0..4, of σ² e^{−ατ²} cos βτ: with f = e^{−ατ²+iβτ} and u = −2ατ + iβ,
/// f′ = u f, f″ = (u² − 2α) f, f‴ = (u³ − 6αu) f, f⁗ = (u⁴ − 12αu² + 12α²) f; R⁽ᵏ⁾ = σ² Re f⁽ᵏ⁾.
fn gauss_cos(var: f64, alpha: f64, beta: f64, tau: f64) -> [f64; DERIVATIVES] {
    let env = var * portable::exp(-alpha * tau * tau);
    let (s, c) = portable::sin_cos(beta * tau);
    let (fr, fi) = (env * c, env * s);
    let (ur, ui) = (-2.0 * alpha * tau, beta);
    let mul = |(ar, ai): (f64, f64), (br, bi): (f64, f64)| (ar * br - ai * bi, ar * bi + ai * br);
    let u = (ur, ui);
    let u2 = mul(u, u);
    let u3 = mul(u2, u);
    let u4 = mul(u3, u);
    let p1 = u;
    let p2 = (u2.0 - 2.0 * alpha, u2.1);
    let p3 = (u3.0 - 6.0 * alpha * u.0, u3.1 - 6.0 * alpha * u.1);
    let p4 = (
        u4.0 - 12.0 * alpha * u2.0 + 12.0 * alpha * alpha,
        u4.1 - 12.0 * alpha * u2.1,
    );
    let re = |p: (f64, f64)| p.0 * fr - p.1 * fi;
    [fr, re(p1), re(p2), re(p3), re(p4)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic derivatives agree with central differences of R itself.
    #[test]
    fn gauss_cos_derivatives_match_finite_differences() {
        let (v, a, b) = (4.0, 0.02, 2.0 * std::f64::consts::PI / 6.0);
        let h = 1e-4;
        for &tau in &[0.0, 0.3, 1.7, 5.0, 12.5] {
            let d = gauss_cos(v, a, b, tau);
            for k in 0..4 {
                let fd =
                    (gauss_cos(v, a, b, tau + h)[k] - gauss_cos(v, a, b, tau - h)[k]) / (2.0 * h);
                assert!(
                    (fd - d[k + 1]).abs() < 1e-6 * (1.0 + d[k + 1].abs()),
                    "k={k} τ={tau}"
                );
            }
        }
    }
}
