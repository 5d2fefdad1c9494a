//! [`Ewma`]: the exponentially weighted means behind the direct model's error figures
//! (its limits, its fallback decision, its change detection) and a carried channel's
//! ([`crate::carry`]).

#[derive(Debug, Clone, Copy)]
pub(crate) struct Ewma {
    pub(crate) alpha: f64,
    pub(crate) mean: f64,
    pub(crate) weight: f64,
}

impl Ewma {
    pub(crate) fn new(alpha: f64) -> Self {
        Ewma {
            alpha,
            mean: 0.0,
            weight: 0.0,
        }
    }
    /// Bias-corrected during the first samples (mean of what was seen so far).
    pub(crate) fn push(&mut self, x: f64) {
        self.weight = self.weight * (1.0 - self.alpha) + self.alpha;
        self.mean += (x - self.mean) * (self.alpha / self.weight);
    }
}

/// A published sd never falls below √FLOOR of the raw error (the noise estimate is
/// itself noisy, and a negative variance is no limit).
pub(crate) const FLOOR: f64 = 0.05;

/// The sd against the noise-free angle from the mean square error against the measured
/// target, `noise` being the target noise's share of it; infinite before any error.
pub(crate) fn clean_sd(e: &Ewma, noise: f64) -> f64 {
    if e.weight > 0.0 {
        (e.mean - noise).max(FLOOR * e.mean).sqrt()
    } else {
        f64::INFINITY
    }
}
