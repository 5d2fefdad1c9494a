//! [`SafePredictor`]: what the direct model falls back to when it fails its own checks
//! (and uses while warming up).
//!
//! For an angle that oscillates about a level (pitch, roll, deformations) the safe
//! predictor is the hold, z_{t+h} = z_t: it cannot diverge. For a heading it is the
//! current rate of turn carried forward, z_{t+h} = z_t + h·ṙ_t, with ṙ_t the least-squares
//! slope of the last `safe_trend_s` seconds: a turning ship is exactly when the model
//! fails (its regressors reach back across the onset of the turn), and the hold would
//! then lag by the turn rate × h (measured: a 2 °/s turn, 1 s ahead, −2.5° for the 8 s
//! the model was in fallback; docs/skill.md, *Non-stationary heading*).
//!
//! The estimator scores the safe predictor exactly as the forecaster forms it (same
//! samples, same weights), so its published error variances are the ones in use.

use super::regressors::Regressors;
use super::DirectSpec;

/// Longest trend window, samples.
pub const MAX_TREND: usize = 256;

/// Fewest samples after a long gap for a slope of their own ([`SafePredictor::slope_recent`]).
pub const MIN_RECENT: usize = 4;

#[derive(Debug, Clone)]
pub struct SafePredictor {
    /// w_j: weight of z_{t−j} in the per-sample slope (Σ w_j = 0, Σ −j·w_j = 1).
    weights: Box<[f64; MAX_TREND]>,
    /// Window length in samples; 0 for the hold.
    len: usize,
}

impl SafePredictor {
    /// The hold for a level channel; the trend over `spec.safe_trend_s` for a circular one
    /// (the hold if that is below two samples).
    pub fn new(spec: &DirectSpec) -> Self {
        let len = if spec.circular {
            ((spec.safe_trend_s / spec.dt).round() as usize).min(MAX_TREND)
        } else {
            0
        };
        let len = if len >= 2 { len } else { 0 };
        let mut weights = Box::new([0.0; MAX_TREND]);
        if len > 0 {
            // Positions x_j = −j; slope = Σ (x_j − x̄) z_j / Σ (x_j − x̄)².
            let mean = -((len - 1) as f64) / 2.0;
            let ss: f64 = (0..len).map(|j| (-(j as f64) - mean).powi(2)).sum();
            for (j, w) in weights.iter_mut().enumerate().take(len) {
                *w = (-(j as f64) - mean) / ss;
            }
        }
        SafePredictor { weights, len }
    }

    /// True for the hold (a level channel, or no trend window).
    pub fn is_hold(&self) -> bool {
        self.len == 0
    }

    /// Predicted change per sample ahead (0 for the hold, and until the window is full).
    pub fn slope(&self, regs: &Regressors) -> f64 {
        self.slope_of(regs.filled(self.len), |j| regs.lag(j))
    }

    /// [`Self::slope`] when only the last `real` samples of the history are measured
    /// (after a long gap; `usize::MAX` without one): their own least-squares slope while
    /// they are fewer than the window, the hold below MIN_RECENT. Why: the window across
    /// the gap's imputed values (the path from before it, then its end) is no rate of
    /// turn; after the yaw's 10 s outage it gave 0.34° rms at 0.5 s for the first second.
    pub fn slope_recent(&self, regs: &Regressors, real: usize) -> f64 {
        if real >= self.len {
            return self.slope(regs);
        }
        if real < MIN_RECENT {
            return 0.0;
        }
        let k = real as f64;
        let mean = -(k - 1.0) / 2.0;
        let ss = k * (k * k - 1.0) / 12.0;
        (0..real)
            .map(|j| (-(j as f64) - mean) * regs.lag(j))
            .sum::<f64>()
            / ss
    }

    /// [`Self::slope`] from any history: `filled` when it holds the whole window, `lag(j)`
    /// its sample j steps back (a carried channel's own samples, `crate::carry`).
    pub fn slope_of(&self, filled: bool, lag: impl Fn(usize) -> f64) -> f64 {
        if self.len == 0 || !filled {
            return 0.0;
        }
        (0..self.len).map(|j| self.weights[j] * lag(j)).sum()
    }

    /// The trend window in samples (0 for the hold).
    pub fn window(&self) -> usize {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::super::regressors::Layout;
    use super::*;

    fn regs_with(spec: &DirectSpec, z: impl Fn(usize) -> f64, n: usize) -> Regressors {
        let mut r = Regressors::new(Layout::new(spec));
        for k in 0..n {
            r.push(z(k));
        }
        r
    }

    #[test]
    fn a_level_channel_holds() {
        let spec = DirectSpec::default_for(0.05, false, 1.0);
        let safe = SafePredictor::new(&spec);
        assert!(safe.is_hold());
        let regs = regs_with(&spec, |k| 0.3 * k as f64, 100);
        assert_eq!(safe.slope(&regs), 0.0);
    }

    #[test]
    fn a_heading_continues_its_rate_of_turn() {
        let spec = DirectSpec::default_for(0.05, true, 1.0);
        let safe = SafePredictor::new(&spec);
        assert!(!safe.is_hold());
        // 2 °/s = 0.1° per sample, from 123.4°.
        let regs = regs_with(&spec, |k| 123.4 + 0.1 * k as f64, 100);
        assert!((safe.slope(&regs) - 0.1).abs() < 1e-12);
        // Not yet a full window: the hold.
        let short = regs_with(&spec, |k| 0.1 * k as f64, 5);
        assert_eq!(safe.slope(&short), 0.0);
    }

    /// After a long gap only the samples since count: 0.1° per sample after 100 samples of
    /// an imputed flat history (the gap) is 0.1 from MIN_RECENT samples on, the hold
    /// before; without a gap (`usize::MAX`) it is the whole window's slope.
    #[test]
    fn after_a_gap_only_the_measured_samples_count() {
        let spec = DirectSpec::default_for(0.05, true, 1.0);
        let safe = SafePredictor::new(&spec);
        let turn = |real: usize| {
            move |k: usize| {
                if k + real >= 100 {
                    50.0 + 0.1 * (k + real - 100) as f64
                } else {
                    7.0
                }
            }
        };
        for real in [MIN_RECENT, 7, safe.window() - 1] {
            let regs = regs_with(&spec, turn(real), 100);
            let s = safe.slope_recent(&regs, real);
            assert!((s - 0.1).abs() < 1e-9, "{real} samples: slope {s}");
            // across the gap the window's slope is no rate of turn
            assert!((safe.slope(&regs) - 0.1).abs() > 0.1, "{real}");
        }
        let regs = regs_with(&spec, turn(MIN_RECENT - 1), 100);
        assert_eq!(safe.slope_recent(&regs, MIN_RECENT - 1), 0.0);
        let regs = regs_with(&spec, |k| 0.1 * k as f64, 100);
        assert_eq!(safe.slope_recent(&regs, usize::MAX), safe.slope(&regs));
        let level = SafePredictor::new(&DirectSpec::default_for(0.05, false, 1.0));
        assert_eq!(level.slope_recent(&regs, 5), 0.0);
    }
}
