//! The finite-past Wiener predictor itself, not only its error: the weights that
//! [`crate::prediction_limit`] (and, for a heading, [`crate::heading_prediction_limit`])
//! solve for, applied to a channel's noisy samples as they arrive.
//!
//! Why: the limit is an expectation. Over a scored window of a minute, even the true
//! sea's own predictor scores a little above or below it by chance (a narrow-band sea's
//! error has few independent values in 60 s). Running this predictor on the same
//! samples as a model separates that window's luck from the model's own loss
//! (`swellcast skill --model oracle`). It knows the sea exactly, so it is a reference,
//! not a model one can deploy.
//!
//! A stationary channel: x̂⁽ᵐ⁾(t_K + h) = μ·[m = 0] + Σ_s a⁽ᵐ⁾_s (y_{K−s} − μ), μ the
//! channel's constant mean. A heading: ẑ(t_K + h) = y_K + Σ_s a_s d_{K−s},
//! d_k = y_k − y_{k−1} on the unwrapped heading, and the derivatives Σ_s a⁽ᵐ⁾_s d_{K−s}.

use crate::config::SeaConfig;
use crate::error::SeaError;
use crate::limit::{level_limit_and_forms, WienerLimit};
use crate::limit_increments::heading_limit_and_forms;

/// One channel's optimal predictor at one horizon.
#[derive(Debug, Clone)]
pub struct WienerPredictor {
    /// Its root mean-square errors (what it achieves in expectation).
    pub limit: WienerLimit,
    /// Weights by lag s = 0 … n − 1 for the angle, rate and acceleration (the
    /// derivatives' are zero for channels without derivatives): on y_{K−s} − μ, or for
    /// a heading on the increment d_{K−s}.
    pub weights: [Vec<f64>; 3],
    /// A heading: the weights apply to increments and the angle adds y_K.
    pub increments: bool,
    /// The channel's constant mean μ (0 for a heading).
    pub mean: f64,
}

impl WienerPredictor {
    /// The predictor of `channel` at `horizon_s` from `past` samples (increments for a
    /// heading; `None`: the limit's own past).
    pub fn new(
        cfg: &SeaConfig,
        channel: usize,
        horizon_s: f64,
        past: Option<usize>,
    ) -> Result<Self, SeaError> {
        Self::build(cfg, channel, horizon_s, past, usize::MAX)
    }

    /// The predictor from the limit's own past, or from `most` samples if that is
    /// shorter (a scored window with less history before it).
    pub fn with_past_at_most(
        cfg: &SeaConfig,
        channel: usize,
        horizon_s: f64,
        most: usize,
    ) -> Result<Self, SeaError> {
        Self::build(cfg, channel, horizon_s, None, most)
    }

    fn build(
        cfg: &SeaConfig,
        channel: usize,
        horizon_s: f64,
        past: Option<usize>,
        cap: usize,
    ) -> Result<Self, SeaError> {
        crate::limit::check_channel(cfg, channel)?;
        let increments = cfg.channels[channel].heading.is_some();
        let (limit, forms) = if increments {
            heading_limit_and_forms(cfg, channel, horizon_s, past, cap)?
        } else {
            level_limit_and_forms(cfg, channel, horizon_s, past, cap)?
        };
        let mean = if increments {
            0.0
        } else {
            cfg.channels[channel].mean
        };
        Ok(WienerPredictor {
            limit,
            weights: forms.weights,
            increments,
            mean,
        })
    }

    /// Samples of the past it needs: n values y_{K−s}, or n + 1 for n increments.
    pub fn span(&self) -> usize {
        self.weights[0].len() + usize::from(self.increments)
    }

    /// Angle, rate and acceleration at t_K + h from `newest_first[s]` = y_{K−s}
    /// (unwrapped for a heading), at least [`Self::span`] long.
    pub fn predict(&self, newest_first: &[f64]) -> [f64; 3] {
        let [w0, w1, w2] = &self.weights;
        let mut out = [0.0; 3];
        // One pass, three accumulators: the harness calls this for every sample, horizon
        // and channel with pasts of thousands of samples.
        let mut add = |s: usize, v: f64| {
            out[0] += w0[s] * v;
            out[1] += w1[s] * v;
            out[2] += w2[s] * v;
        };
        let n = w0.len().min(w1.len()).min(w2.len());
        if self.increments {
            for (s, y) in newest_first.windows(2).take(n).enumerate() {
                add(s, y[0] - y[1]);
            }
            out[0] += newest_first.first().copied().unwrap_or(0.0);
        } else {
            for (s, y) in newest_first.iter().take(n).enumerate() {
                add(s, y - self.mean);
            }
            out[0] += self.mean;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// A level channel with a mean and noise, and a heading on a drifting turn rate.
    fn sea() -> SeaConfig {
        let toml = "dt = 0.05\n\
            [[channel]]\nname = \"pitch\"\nnoise_sd = 0.01\nmean = 1.5\n\
            correlation = { kind = \"gauss-cos\", sigma = 0.3, alpha = 0.2, period = 5.0 }\n\
            [[channel]]\nname = \"yaw\"\nnoise_sd = 0.005\n\
            correlation = { kind = \"gauss-cos\", sigma = 0.3, alpha = 0.2, period = 7.0 }\n\
            [channel.heading]\ncourse = 355.0\n\
            drift = { kind = \"gauss-cos\", sigma = 0.05, alpha = 0.05 }\n";
        SeaConfig::from_toml_str(toml, Path::new(".")).unwrap()
    }

    /// Its realised errors on the generator's samples are its limit: the weights are
    /// applied as a model would apply them (newest first, unwrapped heading, the mean).
    #[test]
    fn realised_error_is_the_limit() {
        let cfg = sea();
        let (past, l) = (400, 20); // 1 s ahead
        let n = 100_000;
        let samples = crate::generator::simulated(&cfg, 3, n);
        for c in 0..2 {
            let p = WienerPredictor::new(&cfg, c, l as f64 * 0.05, Some(past)).unwrap();
            assert_eq!(p.increments, c == 1);
            let y = crate::generator::unwrapped(samples.iter().map(|s| s.measured[c]));
            let mut sse = [0.0; 3];
            let ks = p.span()..n - l;
            let count = ks.len() as f64;
            let mut newest_first = vec![0.0; p.span()];
            for k in ks {
                for (s, v) in newest_first.iter_mut().enumerate() {
                    *v = y[k - s];
                }
                let pred = p.predict(&newest_first);
                let t = &samples[k + l].truth[c];
                // a heading's truth is wrapped to 0–360: its error is taken on the circle
                let e0 = (pred[0] - t.angle + 180.0).rem_euclid(360.0) - 180.0;
                let e = [e0, pred[1] - t.rate, pred[2] - t.accel];
                for m in 0..3 {
                    sse[m] += e[m] * e[m];
                }
            }
            let rms = [p.limit.angle_rms, p.limit.rate_rms, p.limit.accel_rms];
            for m in 0..3 {
                let empirical = (sse[m] / count).sqrt();
                assert!(
                    (empirical / rms[m] - 1.0).abs() < 0.04,
                    "channel {c} target {m}: empirical {empirical} vs limit {}",
                    rms[m]
                );
            }
        }
    }
}
