//! The theoretical prediction limit: the minimum mean-square error of the best linear
//! predictor (Wiener–Kolmogorov, finite past) of a channel's angle, rate and acceleration
//! at t_K + h from its own noisy samples y_K, y_{K−1}, …, y_{K−n+1}.
//!
//! With y = x + e (e white, variance σ_e² = noise_sd² + quantum²/12, the usual uniform
//! model of rounding), the predictor a solves the Toeplitz system Γ a = c,
//! Γ_{st} = R((s−t)Δt) + σ_e² δ_st, c_s = Cov(x⁽ᵐ⁾(t_K+h), y_{K−s}) = R⁽ᵐ⁾(h + sΔt),
//! and the error is MSE = Var x⁽ᵐ⁾ − cᵀ Γ⁻¹ c, with Var x⁽ᵐ⁾ = R(0), −R″(0), R⁗(0).
//! Γ is solved by Levinson's algorithm (Golub & Van Loan, Alg. 4.7.2) in O(n²).
//!
//! The channel's correlation is Σ_j M_ij² R_j (latents are independent), plus
//! Σ_{a≠b} M_ia M_ib Γ_ab for latents of one `[[cross]]` group. For a heading,
//! the limit is that of its stationary wave-induced part alone: the integrated turn rate
//! has no finite variance, so the limit means "the error that remains even if the course
//! and drift were known exactly" — a lower bound for any heading predictor.

use crate::config::SeaConfig;
use crate::correlation::{Correlation, DERIVATIVES};
use crate::error::SeaError;
use crate::levinson::PIVOT_FLOOR;
use crate::MAX_CHANNELS;

/// Fewest past samples used, however short the correlation.
pub const MIN_PAST: usize = 400;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WienerLimit {
    pub horizon_s: f64,
    /// Root minimum mean-square errors (deg, deg/s, deg/s²); rate and accel are NaN for
    /// channels without derivatives.
    pub angle_rms: f64,
    pub rate_rms: f64,
    pub accel_rms: f64,
    /// Past samples the predictor uses (n).
    pub past_samples: usize,
    /// The angle's root MSE with only the n/2 most recent samples: if it is close to
    /// `angle_rms`, n is long enough.
    pub angle_rms_half_past: f64,
    /// Relative diagonal correction needed for Γ to stay numerically positive definite
    /// (noise-free smooth channels), 0 if none.
    pub correction: f64,
}

/// See the module documentation. `channel` indexes `cfg.channels`. The past is
/// n = max(2L, [`MIN_PAST`]) samples, L the longest order among the channel's latents.
pub fn prediction_limit(
    cfg: &SeaConfig,
    channel: usize,
    horizon_s: f64,
) -> Result<WienerLimit, SeaError> {
    prediction_limit_with_past(cfg, channel, horizon_s, None)
}

/// [`prediction_limit`] with an explicit number of past samples.
pub fn prediction_limit_with_past(
    cfg: &SeaConfig,
    channel: usize,
    horizon_s: f64,
    past: Option<usize>,
) -> Result<WienerLimit, SeaError> {
    level_limit_and_forms(cfg, channel, horizon_s, past, usize::MAX).map(|(limit, _)| limit)
}

/// [`prediction_limit_with_past`] with at most `cap` past samples, and its quadratic
/// forms (the optimal weights).
pub(crate) fn level_limit_and_forms(
    cfg: &SeaConfig,
    channel: usize,
    horizon_s: f64,
    past: Option<usize>,
    cap: usize,
) -> Result<(WienerLimit, Forms), SeaError> {
    check_channel(cfg, channel)?;
    check_horizon(horizon_s)?;
    let dt = cfg.dt;
    let ChannelParts { parts, cross_terms } = ChannelParts::of(cfg, channel);
    let smooth = parts.iter().all(|(_, c, _)| c.is_smooth());
    let steps = horizon_s / dt;
    check_whole_samples(horizon_s, steps, smooth)?;
    let order = ChannelParts::lags(&parts, &cross_terms, cfg)
        .max()
        .unwrap_or(1);
    let n = past
        .unwrap_or((2 * order).clamp(MIN_PAST, crate::config::LAG_CEILING))
        .min(cap)
        .max(1);
    let mut at_lags = vec![[0.0; DERIVATIVES]; n];
    let mut at_horizon = vec![[0.0; DERIVATIVES]; n];
    for (m, corr, _) in &parts {
        let w = m * m;
        for (acc, r) in at_lags.iter_mut().zip(corr.lag_table(0.0, dt, n)) {
            for k in 0..DERIVATIVES {
                acc[k] += w * r[k];
            }
        }
        for (acc, r) in at_horizon.iter_mut().zip(corr.lag_table(horizon_s, dt, n)) {
            for k in 0..DERIVATIVES {
                acc[k] += w * r[k];
            }
        }
    }
    let shift = steps.round() as i64; // whole samples here: cross terms are rough
    for (w, g, a, b) in &cross_terms {
        for (s, (lag, hor)) in at_lags.iter_mut().zip(at_horizon.iter_mut()).enumerate() {
            lag[0] += w * g.gamma_at(s as i64, *a, *b);
            hor[0] += w * g.gamma_at(s as i64 + shift, *a, *b);
        }
    }
    let spec = &cfg.channels[channel];
    let noise = spec.noise_variance();
    let var0 = at_lags[0][0];
    let targets = if smooth {
        [var0, -at_lags[0][2], at_lags[0][4]]
    } else {
        [var0, f64::NAN, f64::NAN]
    };
    let rhs: [Vec<f64>; 3] = [0, 1, 2].map(|m| at_horizon.iter().map(|r| r[m]).collect());
    let r: Vec<f64> = at_lags.iter().map(|r| r[0]).collect();
    let problem = ToeplitzProblem {
        gamma: &r,
        white: noise,
        rhs: &rhs,
        targets,
        smooth,
    };
    problem.limit(horizon_s, var0, || {
        (
            format!("channel[{channel}].correlation"),
            "the Toeplitz matrix of the samples stays singular",
        )
    })
}

/// A finite-past Wiener problem: Γ = toeplitz(γ) + white·I, the right-hand sides c_m of
/// the angle, rate and acceleration targets (only the angle's when not `smooth`) and the
/// targets' variances. Shared by the stationary and the heading limits.
pub(crate) struct ToeplitzProblem<'a> {
    pub gamma: &'a [f64],
    pub white: f64,
    pub rhs: &'a [Vec<f64>; 3],
    pub targets: [f64; 3],
    pub smooth: bool,
}

impl ToeplitzProblem<'_> {
    /// The limit, with the smallest diagonal correction ε·`unit` (ε = 0, 1e-14, 1e-13, …,
    /// 1e-4) that keeps Γ numerically positive definite; the error names `what()`'s key
    /// and message when none does. Also returns the quadratic forms (and weights).
    pub fn limit(
        &self,
        horizon_s: f64,
        unit: f64,
        what: impl FnOnce() -> (String, &'static str),
    ) -> Result<(WienerLimit, Forms), SeaError> {
        let solve = |eps: f64| self.forms(eps * unit);
        let (eps, forms) = match solve(0.0) {
            Ok(f) => (0.0, f),
            Err(()) => {
                let mut eps = 1e-14;
                loop {
                    if let Ok(f) = solve(eps) {
                        break (eps, f);
                    }
                    eps *= 10.0;
                    if eps > 1e-4 {
                        let (key, message) = what();
                        return Err(SeaError::NotPositiveDefinite {
                            key,
                            message: message.into(),
                        });
                    }
                }
            }
        };
        let rms = |m: usize, q: f64| (self.targets[m] - q).max(0.0).sqrt();
        let derivative = |m: usize| {
            if self.smooth {
                rms(m, forms.full[m])
            } else {
                f64::NAN
            }
        };
        let limit = WienerLimit {
            horizon_s,
            angle_rms: rms(0, forms.full[0]),
            rate_rms: derivative(1),
            accel_rms: derivative(2),
            past_samples: self.gamma.len(),
            angle_rms_half_past: rms(0, forms.half_angle),
            correction: eps,
        };
        Ok((limit, forms))
    }

    /// The forms with `extra` added to the diagonal.
    pub fn forms(&self, extra: f64) -> Result<Forms, ()> {
        levinson_quadratic_forms(self.gamma, self.white + extra, self.rhs, self.smooth)
    }
}

/// cᵀΓ⁻¹c per right-hand side (zero for those not solved), the angle's over the first
/// half of the past, and the solutions Γ⁻¹c (the optimal weights).
pub(crate) struct Forms {
    pub full: [f64; 3],
    pub half_angle: f64,
    pub weights: [Vec<f64>; 3],
}

/// A latent's weight in the channel, its correlation and its fixed lag (if given).
pub(crate) type Part<'a> = (f64, &'a Correlation, Option<usize>);
/// An ordered pair a ≠ b of one `[[cross]]` group's latents: weight M_ia M_ib, the group,
/// a, b.
pub(crate) type CrossTerm<'a> = (f64, &'a crate::cross::CrossSpec, usize, usize);

/// The pieces of a channel's correlation Σ_j M_ij² R_j + Σ_{a≠b} M_ia M_ib Γ_ab, shared by
/// the stationary and the heading limits.
pub(crate) struct ChannelParts<'a> {
    pub parts: Vec<Part<'a>>,
    pub cross_terms: Vec<CrossTerm<'a>>,
}

impl<'a> ChannelParts<'a> {
    pub(crate) fn of(cfg: &'a SeaConfig, channel: usize) -> Self {
        let row = &cfg.mixing[channel];
        let parts = (0..cfg.channels.len())
            .filter(|&j| row[j] != 0.0)
            .map(|j| (row[j], &cfg.channels[j].correlation, cfg.channels[j].lag))
            .collect();
        // `[[cross]]` groups: latents in a group are correlated, adding M_ia M_ib Γ_ab(s)
        // for every ordered pair a ≠ b of the group (the diagonal terms are in `parts`)
        let cross_terms = cfg
            .cross
            .iter()
            .flat_map(|g| {
                g.channels.iter().enumerate().flat_map(move |(a, &ja)| {
                    g.channels
                        .iter()
                        .enumerate()
                        .filter(move |&(b, &jb)| b != a && row[ja] * row[jb] != 0.0)
                        .map(move |(b, &jb)| (row[ja] * row[jb], g, a, b))
                })
            })
            .collect();
        ChannelParts { parts, cross_terms }
    }

    /// The lag beyond which each piece's correlation is negligible.
    pub(crate) fn lags<'b>(
        parts: &'b [Part<'a>],
        cross_terms: &'b [CrossTerm<'a>],
        cfg: &'b SeaConfig,
    ) -> impl Iterator<Item = usize> + 'b {
        parts
            .iter()
            .map(|(_, c, lag)| {
                lag.unwrap_or_else(|| c.negligible_lag(cfg.dt, cfg.lag_tolerance, cfg.max_lag))
            })
            .chain(
                cross_terms
                    .iter()
                    .map(|(_, g, _, _)| g.order(cfg.lag_tolerance, cfg.max_lag)),
            )
    }
}

pub(crate) fn check_channel(cfg: &SeaConfig, channel: usize) -> Result<(), SeaError> {
    let n_ch = cfg.channels.len();
    if channel >= n_ch || channel >= MAX_CHANNELS {
        return Err(SeaError::config(
            "channel",
            format!("index {channel} out of range (sea has {n_ch})"),
        ));
    }
    Ok(())
}

pub(crate) fn check_horizon(horizon_s: f64) -> Result<(), SeaError> {
    if !(horizon_s >= 0.0 && horizon_s.is_finite()) {
        return Err(SeaError::config(
            "horizon",
            format!("must be ≥ 0 s (got {horizon_s})"),
        ));
    }
    Ok(())
}

/// Rough models are defined only at the sample instants: their horizon must be whole samples.
pub(crate) fn check_whole_samples(
    horizon_s: f64,
    steps: f64,
    smooth: bool,
) -> Result<(), SeaError> {
    if !smooth && (steps - steps.round()).abs() > 1e-9 * steps.max(1.0) {
        return Err(SeaError::config(
            "horizon",
            format!("{horizon_s} s is not a whole number of samples, and this channel's model is defined only at the sample instants"),
        ));
    }
    Ok(())
}

/// cᵀ Γ⁻¹ c for up to three right-hand sides, Γ = toeplitz(r) + white·I, by Levinson's
/// algorithm (Golub & Van Loan, Alg. 4.7.2) on the normalised matrix. Err if the
/// diagonal is not positive or a prediction-error variance drops to the
/// positive-definiteness floor.
fn levinson_quadratic_forms(
    r: &[f64],
    white: f64,
    rhs: &[Vec<f64>; 3],
    all: bool,
) -> Result<Forms, ()> {
    let n = r.len();
    let r0 = r[0] + white;
    if r0.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(());
    }
    let rho: Vec<f64> = r.iter().map(|v| v / r0).collect(); // rho[0] = r[0]/r0, unused
    let nr = if all { 3 } else { 1 };
    let mut x = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut v = vec![0.0; n];
    let mut y = vec![0.0; n];
    let mut z = vec![0.0; n];
    for m in 0..nr {
        x[m][0] = rhs[m][0] / r0;
    }
    if n == 1 {
        let full = [0, 1, 2].map(|m| if m < nr { rhs[m][0] * x[m][0] } else { 0.0 });
        return Ok(Forms {
            full,
            half_angle: full[0],
            weights: x,
        });
    }
    y[0] = -rho[1];
    let mut alpha = -rho[1];
    let mut beta = 1.0;
    // n = 2, 3: the newest half is the newest sample alone (the loop starts at k = 1)
    let mut half_angle = if n / 2 == 1 { rhs[0][0] * x[0][0] } else { 0.0 };
    for k in 1..n {
        beta *= 1.0 - alpha * alpha;
        if beta.partial_cmp(&PIVOT_FLOOR) != Some(std::cmp::Ordering::Greater) {
            return Err(());
        }
        for m in 0..nr {
            let xm = &mut x[m];
            let mut s = rhs[m][k] / r0;
            for i in 0..k {
                s -= rho[i + 1] * xm[k - 1 - i];
            }
            let mu = s / beta;
            for i in 0..k {
                v[i] = xm[i] + mu * y[k - 1 - i];
            }
            xm[..k].copy_from_slice(&v[..k]);
            xm[k] = mu;
        }
        if k + 1 == n / 2 {
            half_angle = (0..=k).map(|i| rhs[0][i] * x[0][i]).sum();
        }
        if k < n - 1 {
            let mut s = rho[k + 1];
            for i in 0..k {
                s += rho[i + 1] * y[k - 1 - i];
            }
            alpha = -s / beta;
            for i in 0..k {
                z[i] = y[i] + alpha * y[k - 1 - i];
            }
            y[..k].copy_from_slice(&z[..k]);
            y[k] = alpha;
        }
    }
    let full = [0, 1, 2].map(|m| {
        if m < nr {
            (0..n).map(|i| rhs[m][i] * x[m][i]).sum()
        } else {
            0.0
        }
    });
    Ok(Forms {
        full,
        half_angle,
        weights: x,
    })
}
