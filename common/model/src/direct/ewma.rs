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

/// The white sensor-noise variance of a channel from its third differences: for white
/// noise Var Δ³z = 20σ², and a sea's own Δ³ at 20 Hz is far below it, so E[(Δ³z)²]/20
/// estimates σ², averaged like the errors. It is what a published sd subtracts to score
/// against the noise-free angle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NoiseEstimate {
    d3: [f64; 4],
    seen: usize,
    mean: Ewma,
}

impl NoiseEstimate {
    pub(crate) fn new(alpha: f64) -> Self {
        NoiseEstimate {
            d3: [0.0; 4],
            seen: 0,
            mean: Ewma::new(alpha),
        }
    }

    /// Takes the next accepted sample (unwrapped, for a heading).
    pub(crate) fn push(&mut self, z: f64) {
        // Δ³z = z_t − 3z_{t−1} + 3z_{t−2} − z_{t−3}
        self.d3 = [z, self.d3[0], self.d3[1], self.d3[2]];
        self.seen += 1;
        if self.seen >= 4 {
            let d = self.d3[0] - 3.0 * self.d3[1] + 3.0 * self.d3[2] - self.d3[3];
            self.mean.push(d * d / 20.0);
        }
    }

    /// A missing sample: the differences restart after it (a Δ³ across the gap would be
    /// the sea's motion over it, not noise: after a 1 s gap in the roll the estimate rose
    /// past the model's error variance and the published limits shrank 2–3× for a
    /// minute). The mean is kept.
    pub(crate) fn gap(&mut self) {
        self.seen = 0;
    }

    /// The noise variance σ² (0 before any estimate).
    pub(crate) fn variance(&self) -> f64 {
        self.mean.mean.max(0.0)
    }
}
