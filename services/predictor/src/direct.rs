//! One channel of the direct model (issue 5): `DirectForecaster` with the parameters
//! through k − 1, in exactly the steps `DirectChannel::step` (and so `AnyChannelModel`,
//! `swellcast predict`) takes: forecast sample K, then set or clear REJECTED on every
//! output slot; a rejected sample repeats the previous predictions.

use crate::ring::{handover_frames, ParamsRing};
use swellcast_model::carry::Part;
use swellcast_model::direct::{
    DirectEstimator, DirectFlags, DirectForecaster, DirectParams, DirectPrediction, DirectSpec,
    DirectSpecError, MAX_REPORTED,
};
use swellcast_service_kit::direct::direct_params_from_wire;
use swellcast_wire::topics::DIRECT_PARAMS_RING;
use swellcast_wire::{model_kind, quality, ChannelForecast, DirectChannelParams};

pub struct DirectChannel {
    forecaster: DirectForecaster,
    ring: ParamsRing<DirectParams>,
    /// What a fresh estimator publishes before any sample (`DirectChannel` forecasts
    /// sample 0 with it).
    initial: Box<DirectParams>,
    out: [DirectPrediction; MAX_REPORTED],
    count: usize,
}

impl DirectChannel {
    pub fn new(spec: &DirectSpec, horizons_s: &[f64]) -> Result<Self, DirectSpecError> {
        let initial = Box::new(*DirectEstimator::new(spec)?.params());
        Ok(Self {
            forecaster: DirectForecaster::new(spec, horizons_s)?,
            ring: ParamsRing::new(DIRECT_PARAMS_RING, *initial, handover_frames(spec.dt)),
            initial,
            out: [DirectPrediction::default(); MAX_REPORTED],
            count: horizons_s.len(),
        })
    }

    /// Copies the block from the (shared-memory) message straight into its ring slot.
    pub fn on_params(&mut self, w: &DirectChannelParams) {
        self.ring
            .insert_with(w.through, w.generation, w.flags, |slot| {
                direct_params_from_wire(w, slot)
            });
    }

    /// The last forecast's predicted path and flags, if its sample was accepted: what a
    /// carried channel combines (`swellcast_model::carry`).
    pub fn part(&self) -> Option<Part<'_>> {
        Part::accepted(
            self.forecaster.path(),
            self.forecaster.sd_path(),
            self.out[0].flags,
        )
    }

    pub fn ready_for(&self, need: u64) -> bool {
        self.ring.ready_for(need)
    }

    /// Forecasts from sample `z` of frame k (`need` = k − 1) into `w`; returns the
    /// quality bits of the parameters used.
    pub fn predict(&mut self, need: Option<u64>, z: f64, w: &mut ChannelForecast) -> u32 {
        let (params, q, through) = self.ring.choose(need, &*self.initial);
        // DirectChannel::step, step for step
        let accepted = self.forecaster.step(z, params, &mut self.out);
        for p in self.out.iter_mut() {
            p.flags = if accepted {
                p.flags & !DirectFlags::REJECTED
            } else {
                p.flags | DirectFlags::REJECTED
            };
        }
        let first = &self.out[0];
        let mut quality = q;
        // AnyChannelModel::is_warm: the predictions' own flag (the parameters' flag or
        // the forecaster's regressors not yet filled)
        if first.flags & DirectFlags::WARMING_UP != 0 {
            quality |= quality::WARMING_UP;
        }
        w.z = z;
        w.sigma_a = params.sd_angle[0];
        w.reliable_s = first.reliable_s;
        w.params_through = through;
        w.quality = quality;
        w.model = model_kind::DIRECT;
        for (h, p) in self.out[..self.count].iter().enumerate() {
            w.horizons[h] = crate::horizon_forecast(&p.into());
        }
        q
    }
}

/// Writes a carried channel's combined predictions over its residual's in `w`: its
/// one-step sd `sd1` as `sigma_a`, and WARMING_UP as the combined predictions say (as
/// `ShipModel::is_warm` offline), the residual parameters' other quality bits kept.
pub fn write_combined(preds: &[DirectPrediction], sd1: f64, z: f64, w: &mut ChannelForecast) {
    let Some(first) = preds.first() else {
        return;
    };
    w.z = z;
    w.sigma_a = sd1;
    w.reliable_s = first.reliable_s;
    w.quality &= !quality::WARMING_UP;
    if first.flags & DirectFlags::WARMING_UP != 0 {
        w.quality |= quality::WARMING_UP;
    }
    for (h, p) in preds.iter().enumerate() {
        w.horizons[h] = crate::horizon_forecast(&p.into());
    }
}
