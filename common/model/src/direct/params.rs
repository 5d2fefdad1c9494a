//! [`DirectParams`]: what the estimator publishes and the forecaster consumes.
//!
//! Fixed-size and `Copy` so the pipeline's estimator can publish it as-is in shared
//! memory: β is MAX_STEPS × MAX_REGRESSORS f64 plus three sd vectors, about 34 KB
//! (`size_of::<DirectParams>()`, asserted in the tests).

use super::{MAX_REGRESSORS, MAX_STEPS};

/// Bits of [`DirectParams::flags`] and of each prediction's flags.
pub struct DirectFlags;

impl DirectFlags {
    /// Not enough data yet for the model's own checks; predictions come from the hold.
    pub const WARMING_UP: u32 = 1;
    /// The RLS was reset after a failed numerical check.
    pub const RESET: u32 = 4;
    /// The model did worse than the safe predictor (hold the last value; a heading
    /// carries its rate of turn forward, [`super::safe`]) and the safe predictor is in use.
    pub const FALLBACK: u32 = 8;
    /// The sample was rejected (non-finite); the previous predictions are repeated.
    pub const REJECTED: u32 = 16;
    /// The history is refilling after a long gap: the restart bank (the last second's
    /// samples, [`super::restart`]) serves in place of the model, its own limits with it.
    pub const RESTART: u32 = 32;
}

#[derive(Debug, Clone, Copy)]
pub struct DirectParams {
    /// Index of the last sample the estimate used (0-based), u64::MAX before any.
    pub through: u64,
    /// Regressors n and horizons H in use.
    pub n: u16,
    pub steps: u16,
    /// β[h−1][j]: coefficient of regressor j for the target z_{t+h} − z_t.
    pub beta: [[f64; MAX_REGRESSORS]; MAX_STEPS],
    /// Out-of-sample error sd of the predictor in use, against the noise-free angle, for
    /// angle, rate and acceleration at each step (index h−1).
    pub sd_angle: [f64; MAX_STEPS],
    pub sd_rate: [f64; MAX_STEPS],
    pub sd_accel: [f64; MAX_STEPS],
    /// Estimated white sensor-noise sd (degrees).
    pub noise_sd: f64,
    pub flags: u32,
}

impl DirectParams {
    /// Bit for bit the same parameters (β of every step, the sd vectors, noise, flags,
    /// indices): the check that the pipeline publishes what `swellcast predict` computes.
    pub fn bit_identical(&self, other: &DirectParams) -> bool {
        let bits = |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits());
        self.through == other.through
            && self.n == other.n
            && self.steps == other.steps
            && self.flags == other.flags
            && self.noise_sd.to_bits() == other.noise_sd.to_bits()
            && self.beta.iter().zip(&other.beta).all(|(x, y)| bits(x, y))
            && bits(&self.sd_angle, &other.sd_angle)
            && bits(&self.sd_rate, &other.sd_rate)
            && bits(&self.sd_accel, &other.sd_accel)
    }

    pub fn empty() -> Self {
        DirectParams {
            through: u64::MAX,
            n: 0,
            steps: 0,
            beta: [[0.0; MAX_REGRESSORS]; MAX_STEPS],
            sd_angle: [f64::INFINITY; MAX_STEPS],
            sd_rate: [f64::INFINITY; MAX_STEPS],
            sd_accel: [f64::INFINITY; MAX_STEPS],
            noise_sd: 0.0,
            flags: DirectFlags::WARMING_UP,
        }
    }

    /// True when the forecaster must use the safe predictor.
    pub fn uses_fallback(&self) -> bool {
        self.flags & (DirectFlags::WARMING_UP | DirectFlags::FALLBACK) != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_block_is_a_few_kilobytes() {
        let s = std::mem::size_of::<DirectParams>();
        assert!(s < 40 * 1024, "{s} bytes");
        assert!(s >= 8 * (MAX_REGRESSORS * MAX_STEPS + 3 * MAX_STEPS));
    }
}
