//! The prediction limit of a heading: the minimum mean-square error of the best linear
//! predictor of its angle, rate and acceleration at t_K + h from its own noisy past,
//! including the integrated turn rate that [`crate::prediction_limit`] leaves out.
//!
//! A heading z = course + I + x (I(t) = ∫₀ᵗ u, u the turn rate, x the stationary wave
//! part) has no finite variance, but its increments are stationary. A predictor with a
//! finite error must be translation invariant (its weights on the samples sum to 1 for
//! the angle, to 0 for the derivatives), i.e. a linear function of the measured
//! increments d_k = y_k − y_{k−1}, y = z + e (e white, σ_e² = noise_sd² + quantum²/12).
//! So the limit is the finite-past Wiener problem of predicting the angle's target
//! T = z(t_K + h) − y_K (and z′, z″ at t_K + h) from d_K … d_{K−n+1}:
//! MSE = Var T − cᵀ Γ⁻¹ c, solved by Levinson's algorithm as for stationary channels.
//!
//! Every covariance follows from the variogram V(τ) = Var(z(t+τ) − z(t)) of the noise-free
//! heading, V(τ) = 2(R_x(0) − R_x(τ)) + D(τ), D(τ) = 2∫₀^τ (τ − s) R_u(s) ds = 2(τA − B),
//! A(τ) = ∫₀^τ R_u, B(τ) = ∫₀^τ s R_u (the corrected trapezoid, as the generator integrates
//! I, with error O(Δt⁴)):
//! * Cov(z(b₁) − z(a₁), z(b₂) − z(a₂)) = ½[V(b₁−a₂) + V(a₁−b₂) − V(b₁−b₂) − V(a₁−a₂)];
//! * Cov(z′(t), z(b) − z(a)) = ½[V′(t−a) − V′(t−b)], V′ = −2R_x′ + 2A (odd);
//! * Cov(z″(t), z(b) − z(a)) = ½[V″(t−a) − V″(t−b)], V″ = −2R_x″ + 2R_u (even);
//! * Var z′ = −R_x″(0) + R_u(0), Var z″ = R_x⁗(0) − R_u″(0), Var T = V(h) + σ_e².
//!
//! The noise adds 2σ_e² to Γ's diagonal, −σ_e² next to it, and −σ_e² to c_angle at lag 0
//! (T contains −e_K).

use crate::config::SeaConfig;
use crate::correlation::{Correlation, DERIVATIVES};
use crate::error::SeaError;
use crate::limit::{
    check_channel, check_horizon, check_whole_samples, ChannelParts, Forms, ToeplitzProblem,
    WienerLimit, MIN_PAST,
};

/// See the module documentation. `channel` must be a heading (`[channel.heading]`). The
/// past is n = max(2L, [`MIN_PAST`]) increments, L the longest order among the channel's
/// latents and its turn rate.
pub fn heading_prediction_limit(
    cfg: &SeaConfig,
    channel: usize,
    horizon_s: f64,
) -> Result<WienerLimit, SeaError> {
    heading_prediction_limit_with_past(cfg, channel, horizon_s, None)
}

/// [`heading_prediction_limit`] with an explicit number of past increments.
pub fn heading_prediction_limit_with_past(
    cfg: &SeaConfig,
    channel: usize,
    horizon_s: f64,
    past: Option<usize>,
) -> Result<WienerLimit, SeaError> {
    heading_limit_and_forms(cfg, channel, horizon_s, past, usize::MAX).map(|(limit, _)| limit)
}

/// [`heading_prediction_limit_with_past`] with at most `cap` past increments, and its
/// quadratic forms (the optimal weights on the increments).
pub(crate) fn heading_limit_and_forms(
    cfg: &SeaConfig,
    channel: usize,
    horizon_s: f64,
    past: Option<usize>,
    cap: usize,
) -> Result<(WienerLimit, Forms), SeaError> {
    let problem = IncrementProblem::build(cfg, channel, horizon_s, past, cap)?;
    problem.toeplitz().limit(horizon_s, problem.gamma[0], || {
        (
            format!("channel[{channel}].heading"),
            "the Toeplitz matrix of the increments stays singular",
        )
    })
}

/// The optimal weights of the angle's, rate's and acceleration's targets on d_K,
/// d_{K−1}, … (index s = lag) and their root MSEs; for the tests, which apply them to
/// simulated headings.
#[cfg(test)]
pub(crate) fn optimal_weights(
    cfg: &SeaConfig,
    channel: usize,
    horizon_s: f64,
    past: usize,
) -> ([Vec<f64>; 3], [f64; 3]) {
    let problem = IncrementProblem::build(cfg, channel, horizon_s, Some(past), usize::MAX).unwrap();
    let forms = problem.toeplitz().forms(0.0).unwrap();
    let rms = [0, 1, 2].map(|m| (problem.targets[m] - forms.full[m]).max(0.0).sqrt());
    (forms.weights, rms)
}

/// Γ (first row), the three right-hand sides and the three target variances.
pub(crate) struct IncrementProblem {
    pub gamma: Vec<f64>,
    pub rhs: [Vec<f64>; 3],
    pub targets: [f64; 3],
    pub smooth: bool,
}

impl IncrementProblem {
    /// The Levinson problem of these increments (their noise is already in Γ).
    fn toeplitz(&self) -> ToeplitzProblem<'_> {
        ToeplitzProblem {
            gamma: &self.gamma,
            white: 0.0,
            rhs: &self.rhs,
            targets: self.targets,
            smooth: self.smooth,
        }
    }

    pub(crate) fn build(
        cfg: &SeaConfig,
        channel: usize,
        horizon_s: f64,
        past: Option<usize>,
        cap: usize,
    ) -> Result<Self, SeaError> {
        check_channel(cfg, channel)?;
        let spec = &cfg.channels[channel];
        let Some(heading) = spec.heading.as_ref() else {
            return Err(SeaError::config(
                format!("channel[{channel}].heading"),
                "not a heading: its limit is prediction_limit's",
            ));
        };
        check_horizon(horizon_s)?;
        let dt = cfg.dt;
        let ChannelParts { parts, cross_terms } = ChannelParts::of(cfg, channel);
        let smooth = parts.iter().all(|(_, c, _)| c.is_smooth()) && cross_terms.is_empty();
        let steps = horizon_s / dt;
        check_whole_samples(horizon_s, steps, smooth)?;
        let order = ChannelParts::lags(&parts, &cross_terms, cfg)
            .chain(std::iter::once(heading.drift.negligible_lag(
                dt,
                cfg.lag_tolerance,
                cfg.max_lag,
            )))
            .max()
            .unwrap_or(1);
        let n = past
            .unwrap_or((2 * order).clamp(MIN_PAST, crate::config::LAG_CEILING))
            .min(cap)
            .max(1);
        // the wave part's R_x⁽ᵏ⁾ at s·Δt and h + s·Δt, s = 0..=n+1
        let table = |offset: f64| -> Vec<[f64; DERIVATIVES]> {
            let mut acc = vec![[0.0; DERIVATIVES]; n + 2];
            for (m, corr, _) in &parts {
                let w = m * m;
                for (a, r) in acc.iter_mut().zip(corr.lag_table(offset, dt, n + 2)) {
                    for k in 0..DERIVATIVES {
                        a[k] += w * r[k];
                    }
                }
            }
            let shift = (offset / dt).round() as i64;
            for (w, g, a, b) in &cross_terms {
                for (s, r) in acc.iter_mut().enumerate() {
                    r[0] += w * g.gamma_at(s as i64 + shift, *a, *b);
                }
            }
            acc
        };
        let wave_lags = table(0.0);
        let wave_hor = table(horizon_s);
        let drift_lags = Drift::tabulate(&heading.drift, 0.0, dt, n + 2);
        let drift_hor = Drift::tabulate(&heading.drift, horizon_s, dt, n + 2);
        let r0 = wave_lags[0];
        let variogram = |w: &[f64; DERIVATIVES], d: &Drift, s: usize| -> [f64; 3] {
            [
                2.0 * (r0[0] - w[0]) + 2.0 * (d.tau[s] * d.a[s] - d.b[s]),
                -2.0 * w[1] + 2.0 * d.a[s],
                -2.0 * w[2] + 2.0 * d.r[s][0],
            ]
        };
        let v_lag: Vec<[f64; 3]> = (0..n + 2)
            .map(|s| variogram(&wave_lags[s], &drift_lags, s))
            .collect();
        let v_hor: Vec<[f64; 3]> = (0..n + 2)
            .map(|s| variogram(&wave_hor[s], &drift_hor, s))
            .collect();
        let noise = spec.noise_variance();
        let gamma: Vec<f64> = (0..n)
            .map(|k| {
                let below = if k == 0 { v_lag[1][0] } else { v_lag[k - 1][0] };
                let white = match k {
                    0 => 2.0 * noise,
                    1 => -noise,
                    _ => 0.0,
                };
                0.5 * (v_lag[k + 1][0] + below - 2.0 * v_lag[k][0]) + white
            })
            .collect();
        // target t = K + l, increment s: a = K − s − 1, b = K − s ⇒ t − a = l + s + 1
        let rhs = [
            (0..n)
                .map(|s| {
                    let white = if s == 0 { -noise } else { 0.0 };
                    0.5 * (v_hor[s + 1][0] + v_lag[s][0] - v_hor[s][0] - v_lag[s + 1][0]) + white
                })
                .collect(),
            (0..n)
                .map(|s| 0.5 * (v_hor[s + 1][1] - v_hor[s][1]))
                .collect(),
            (0..n)
                .map(|s| 0.5 * (v_hor[s + 1][2] - v_hor[s][2]))
                .collect(),
        ];
        let u0 = drift_lags.r[0];
        let targets = [v_hor[0][0] + noise, -r0[2] + u0[0], r0[4] - u0[2]];
        Ok(IncrementProblem {
            gamma,
            rhs,
            targets,
            smooth,
        })
    }
}

/// The turn rate's R_u, R_u′, R_u″ and the integrals A, B at τ_s = offset + s·Δt.
struct Drift {
    tau: Vec<f64>,
    r: Vec<[f64; 3]>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Drift {
    /// A and B by the corrected trapezoid ∫ₚ^q f ≈ δ/2 (f(p) + f(q)) + δ²/12 (f′(p) − f′(q)),
    /// f = R_u (f′ = R_u′) and f = τR_u (f′ = R_u + τR_u′); [0, offset] in sub-steps.
    fn tabulate(u: &Correlation, offset: f64, dt: f64, n: usize) -> Drift {
        let step =
            |acc: &mut (f64, f64), p: (f64, [f64; DERIVATIVES]), q: (f64, [f64; DERIVATIVES])| {
                let d = q.0 - p.0;
                let (fp, fq) = (p.1[0], q.1[0]);
                acc.0 += 0.5 * d * (fp + fq) + d * d / 12.0 * (p.1[1] - q.1[1]);
                let (gp, gq) = (p.0 * fp, q.0 * fq);
                let (gdp, gdq) = (fp + p.0 * p.1[1], fq + q.0 * q.1[1]);
                acc.1 += 0.5 * d * (gp + gq) + d * d / 12.0 * (gdp - gdq);
            };
        let mut acc = (0.0, 0.0);
        if offset > 0.0 {
            let m = 4 * ((offset / dt).ceil() as usize).max(1);
            let fine = u.lag_table(0.0, offset / m as f64, m + 1);
            for i in 0..m {
                let t = |j: usize| j as f64 * offset / m as f64;
                step(&mut acc, (t(i), fine[i]), (t(i + 1), fine[i + 1]));
            }
        }
        let table = u.lag_table(offset, dt, n);
        let tau: Vec<f64> = (0..n).map(|s| offset + s as f64 * dt).collect();
        let mut a = Vec::with_capacity(n);
        let mut b = Vec::with_capacity(n);
        for s in 0..n {
            if s > 0 {
                step(&mut acc, (tau[s - 1], table[s - 1]), (tau[s], table[s]));
            }
            a.push(acc.0);
            b.push(acc.1);
        }
        let r = table.iter().map(|t| [t[0], t[1], t[2]]).collect();
        Drift { tau, r, a, b }
    }
}

#[cfg(test)]
mod tests;
