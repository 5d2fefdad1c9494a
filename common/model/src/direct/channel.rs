//! [`DirectChannel`]: estimator and forecaster in the pipeline's order, for
//! `swellcast predict`, `swellcast skill` and tests: forecast from sample K with the
//! parameters through K − 1, then update the parameters with sample K.

use super::MAX_REPORTED;
use super::{DirectEstimator, DirectForecaster, DirectPrediction, DirectSpec, DirectSpecError};

pub struct DirectChannel {
    est: DirectEstimator,
    fc: DirectForecaster,
    out: [DirectPrediction; MAX_REPORTED],
    count: usize,
}

impl DirectChannel {
    pub fn new(spec: &DirectSpec, horizons_s: &[f64]) -> Result<Self, DirectSpecError> {
        Ok(DirectChannel {
            est: DirectEstimator::new(spec)?,
            fc: DirectForecaster::new(spec, horizons_s)?,
            out: [DirectPrediction::default(); MAX_REPORTED],
            count: horizons_s.len(),
        })
    }

    /// Predictions made at sample K (flags say whether they are warm); a rejected
    /// sample leaves the previous predictions and all state unchanged.
    pub fn step(&mut self, z_deg: f64) -> &[DirectPrediction] {
        let accepted = self.fc.step(z_deg, self.est.params(), &mut self.out);
        self.est.update(z_deg); // counts a rejected sample there too
        for p in self.out.iter_mut() {
            p.flags = if accepted {
                p.flags & !super::DirectFlags::REJECTED
            } else {
                p.flags | super::DirectFlags::REJECTED
            };
        }
        &self.out[..self.count]
    }

    /// The forecaster's last predicted path ([`DirectForecaster::path`]).
    pub fn path(&self) -> &[f64] {
        self.fc.path()
    }

    /// The angle sd of that path's steps ([`DirectForecaster::sd_path`]).
    pub fn sd_path(&self) -> &[f64] {
        self.fc.sd_path()
    }

    pub fn estimator(&self) -> &DirectEstimator {
        &self.est
    }

    /// Moves the family bank's fits to a worker thread
    /// ([`DirectEstimator::run_fits_on_worker`]); the predictions do not change.
    pub fn run_fits_on_worker(&mut self) -> std::io::Result<()> {
        self.est.run_fits_on_worker()
    }

    pub fn is_warm(&self) -> bool {
        self.est.params().flags & super::DirectFlags::WARMING_UP == 0
    }
}
