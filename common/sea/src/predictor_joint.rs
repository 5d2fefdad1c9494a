//! The joint Wiener predictor: the weights whose error is [`crate::joint_prediction_limits`],
//! applied to every channel's noisy samples as they arrive.
//!
//! Why: as [`crate::WienerPredictor`] separates a scored window's luck from a model's own
//! loss against the channel's own limit, this one does against the joint limit, the
//! yardstick of a model that uses its neighbours (docs/research/cross-channel).
//!
//! x̂⁽ᵐ⁾(t_K + h) = μ_c·[m = 0, level] + y_K·[m = 0, heading] + Σ_s Σ_b a⁽ᵐ⁾_{s,b} Y_b(K − s),
//! Y_b the sample less its mean μ_b for a level channel, the increment of the unwrapped
//! heading for a heading.

use crate::config::SeaConfig;
use crate::error::SeaError;
use crate::limit::WienerLimit;
use crate::limit_joint::{joint_limits_and_weights, JointTarget};

/// One channel's optimal predictor at one horizon from all channels' pasts.
#[derive(Debug, Clone)]
pub struct JointWienerPredictor {
    /// Its root mean-square errors: the joint limit at its past.
    pub limit: WienerLimit,
    /// `weights[m][s·p + b]` on Y_b(K − s), m = angle, rate, acceleration.
    pub weights: [Vec<f64>; 3],
    channel: usize,
    p: usize,
    heading: Vec<bool>,
    mean: Vec<f64>,
}

impl JointWienerPredictor {
    /// The predictor of `channel` at `horizon_s` from the joint limit's own past, or from
    /// `most` samples of every channel if that is shorter.
    pub fn with_past_at_most(
        cfg: &SeaConfig,
        channel: usize,
        horizon_s: f64,
        most: usize,
    ) -> Result<Self, SeaError> {
        let mut all = Self::for_horizons(cfg, channel, &[horizon_s], most)?;
        all.pop()
            .ok_or_else(|| SeaError::config("horizon", "no predictor was built"))
    }

    /// [`Self::with_past_at_most`] at each of `horizons_s`: see [`Self::for_targets`].
    pub fn for_horizons(
        cfg: &SeaConfig,
        channel: usize,
        horizons_s: &[f64],
        most: usize,
    ) -> Result<Vec<Self>, SeaError> {
        let targets: Vec<JointTarget> = horizons_s
            .iter()
            .map(|&horizon_s| JointTarget { channel, horizon_s })
            .collect();
        Self::for_targets(cfg, &targets, most)
    }

    /// The predictor of each target, in order, from one block recursion: its O(n² p³)
    /// is shared by all targets, and each target adds O(n² p²) for its weights.
    pub fn for_targets(
        cfg: &SeaConfig,
        targets: &[JointTarget],
        most: usize,
    ) -> Result<Vec<Self>, SeaError> {
        let heading: Vec<bool> = cfg.channels.iter().map(|c| c.heading.is_some()).collect();
        let mean: Vec<f64> = cfg
            .channels
            .iter()
            .zip(&heading)
            .map(|(c, &h)| if h { 0.0 } else { c.mean })
            .collect();
        Ok(joint_limits_and_weights(cfg, targets, most)?
            .into_iter()
            .zip(targets)
            .map(|((limit, weights), t)| JointWienerPredictor {
                limit,
                weights,
                channel: t.channel,
                p: cfg.channels.len(),
                heading: heading.clone(),
                mean: mean.clone(),
            })
            .collect())
    }

    /// Sample instants of the past it needs: n, and one more for the increments.
    pub fn span(&self) -> usize {
        self.weights[0].len() / self.p.max(1) + 1
    }

    /// Angle, rate and acceleration at t_K + h from `newest_first[s·p + b]` = y_b(K − s)
    /// (headings unwrapped), at least [`Self::span`] instants long.
    pub fn predict(&self, newest_first: &[f64]) -> [f64; 3] {
        let p = self.p;
        debug_assert!(
            newest_first.len() >= self.span() * p,
            "a window of span() instants"
        );
        let [w0, w1, w2] = &self.weights;
        let n = (w0.len().min(w1.len()).min(w2.len()) / p)
            .min((newest_first.len() / p).saturating_sub(1));
        let mut out = [0.0; 3];
        for s in 0..n {
            for b in 0..p {
                let y = newest_first[s * p + b];
                let v = if self.heading[b] {
                    y - newest_first[(s + 1) * p + b]
                } else {
                    y - self.mean[b]
                };
                let i = s * p + b;
                out[0] += w0[i] * v;
                out[1] += w1[i] * v;
                out[2] += w2[i] * v;
            }
        }
        let c = self.channel;
        out[0] += if self.heading[c] {
            newest_first.get(c).copied().unwrap_or(0.0)
        } else {
            self.mean[c]
        };
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// A level channel with a mean, a heading whose wave part holds 0.3 of its latent,
    /// and a level channel holding 0.5 of the heading's own latent.
    fn sea() -> SeaConfig {
        let toml = "dt = 0.05\nmixing = [[1.0, 0.0, 0.0], [0.3, 1.0, 0.0], [0.0, 0.5, 1.0]]\n\
            [[channel]]\nname = \"roll\"\nnoise_sd = 0.01\nmean = 1.5\n\
            correlation = { kind = \"gauss-cos\", sigma = 0.5, alpha = 0.2, period = 5.0 }\n\
            [[channel]]\nname = \"yaw\"\nnoise_sd = 0.01\n\
            correlation = { kind = \"gauss-cos\", sigma = 0.3, alpha = 0.2, period = 7.0 }\n\
            [channel.heading]\ncourse = 355.0\n\
            drift = { kind = \"gauss-cos\", sigma = 0.05, alpha = 0.05 }\n\
            [[channel]]\nname = \"def\"\nnoise_sd = 0.01\n\
            correlation = { kind = \"gauss-cos\", sigma = 0.1, alpha = 0.3, period = 6.0 }\n";
        SeaConfig::from_toml_str(toml, Path::new(".")).unwrap()
    }

    /// Its realised errors on the generator's samples are its limit, and below the own
    /// predictor's for the channels that share a latent.
    #[test]
    fn realised_error_is_the_joint_limit() {
        let cfg = sea();
        let (past, l) = (300, 20); // 1 s ahead
        let n = 60_000;
        let samples = crate::generator::simulated(&cfg, 5, n);
        let p = 3;
        // all channels, the heading unwrapped, oldest first
        let yaw = crate::generator::unwrapped(samples.iter().map(|s| s.measured[1]));
        let y: Vec<f64> = samples
            .iter()
            .zip(&yaw)
            .flat_map(|(s, &h)| [s.measured[0], h, s.measured[2]])
            .collect();
        for c in 0..p {
            let pred =
                JointWienerPredictor::with_past_at_most(&cfg, c, l as f64 * 0.05, past).unwrap();
            let h = l as f64 * 0.05;
            let own = if c == 1 {
                crate::limit_increments::heading_prediction_limit_with_past(&cfg, c, h, Some(past))
            } else {
                crate::limit::prediction_limit_with_past(&cfg, c, h, Some(past))
            }
            .unwrap();
            // the heading holds the roll's latent, the deformation the heading's
            if c > 0 {
                assert!(
                    pred.limit.angle_rms < 0.95 * own.angle_rms,
                    "channel {c}: joint {} vs own {}",
                    pred.limit.angle_rms,
                    own.angle_rms
                );
            }
            let span = pred.span();
            let mut newest_first = vec![0.0; span * p];
            let mut sse = [0.0; 3];
            let ks = span..n - l;
            let count = ks.len() as f64;
            for k in ks {
                for s in 0..span {
                    newest_first[s * p..(s + 1) * p]
                        .copy_from_slice(&y[(k - s) * p..(k - s + 1) * p]);
                }
                let x = pred.predict(&newest_first);
                let t = &samples[k + l].truth[c];
                let e0 = (x[0] - t.angle + 180.0).rem_euclid(360.0) - 180.0;
                let e = [e0, x[1] - t.rate, x[2] - t.accel];
                for m in 0..3 {
                    sse[m] += e[m] * e[m];
                }
            }
            let rms = [
                pred.limit.angle_rms,
                pred.limit.rate_rms,
                pred.limit.accel_rms,
            ];
            for m in 0..3 {
                let empirical = (sse[m] / count).sqrt();
                assert!(
                    (empirical / rms[m] - 1.0).abs() < 0.04,
                    "channel {c} target {m}: empirical {empirical} vs joint limit {}",
                    rms[m]
                );
            }
        }
    }
}
