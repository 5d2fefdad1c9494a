//! [`ChannelModel`]: one channel's estimator and forecaster in the pipeline's order, for
//! `swellcast predict` and tests, so both produce the pipeline's numbers bit for bit.

use crate::error::ModelError;
use crate::estimator::{Estimator, EstimatorCounters};
use crate::forecast::{Forecaster, ForecasterCounters, Prediction};
use crate::params::{ModelParams, ParamFlags};
use crate::spec::ModelSpec;
use crate::MAX_HORIZONS;

/// Estimator + forecaster of one channel.
#[derive(Debug, Clone)]
pub struct ChannelModel {
    estimator: Estimator,
    forecaster: Forecaster,
    /// The estimate through the previous sample (K − 1), as the predictor would have it.
    params: ModelParams,
    out: [Prediction; MAX_HORIZONS],
    n: usize,
    warm: bool,
}

impl ChannelModel {
    pub fn new(spec: &ModelSpec, horizons_s: &[f64]) -> Result<Self, ModelError> {
        Ok(ChannelModel {
            estimator: Estimator::new(spec)?,
            forecaster: Forecaster::new(spec, horizons_s)?,
            params: ModelParams::empty(spec.ar_order, spec.ma_order),
            out: [Prediction::default(); MAX_HORIZONS],
            n: horizons_s.len(),
            warm: false,
        })
    }

    /// Takes sample K: predicts K + l from samples ≤ K with the estimate through K − 1
    /// (`forecaster.step(z, params_{K−1})`), then updates the estimate with z_K.
    pub fn step(&mut self, z_deg: f64) -> &[Prediction] {
        self.forecaster
            .step(z_deg, &self.params, &mut self.out[..self.n]);
        self.warm = self.params.flags & ParamFlags::WARMING_UP == 0;
        self.params = *self.estimator.update(z_deg);
        &self.out[..self.n]
    }

    /// True once the warm-up (a fixed sample count, ≤ 30 s) is over for the predictions
    /// last returned, i.e. they were made with an estimate past warm-up (no WARMING_UP
    /// flag): from the sample after the estimator's warm-up count on.
    pub fn is_warm(&self) -> bool {
        self.warm
    }

    pub fn spec(&self) -> &ModelSpec {
        self.estimator.spec()
    }

    /// The predictions the last [`ChannelModel::step`] returned.
    pub fn predictions(&self) -> &[Prediction] {
        &self.out[..self.n]
    }

    /// The estimate through the last sample.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    pub fn estimator(&self) -> &Estimator {
        &self.estimator
    }

    pub fn forecaster(&self) -> &Forecaster {
        &self.forecaster
    }

    pub fn counters(&self) -> (EstimatorCounters, ForecasterCounters) {
        (self.estimator.counters(), self.forecaster.counters())
    }
}
