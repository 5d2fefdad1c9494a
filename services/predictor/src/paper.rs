//! One channel of the paper model (eqs. 12–18): `swellcast_model::Forecaster` with the
//! parameters through k − 1, as `ChannelModel::step` runs it offline.

use crate::ring::{handover_frames, ParamsRing};
use swellcast_model::{Forecaster, ModelError, ModelParams, ModelSpec, ParamFlags, Prediction};
use swellcast_wire::topics::PARAMS_RING;
use swellcast_wire::{model_kind, quality, ChannelForecast};

pub struct PaperChannel {
    forecaster: Forecaster,
    ring: ParamsRing<ModelParams>,
    initial: ModelParams,
    out: Vec<Prediction>,
    tolerance_deg: f64,
}

impl PaperChannel {
    pub fn new(spec: &ModelSpec, horizons_s: &[f64]) -> Result<Self, ModelError> {
        // The parameters before any estimate, exactly what ChannelModel hands the
        // forecaster for sample 0.
        let initial = ModelParams::empty(spec.ar_order, spec.ma_order);
        Ok(Self {
            forecaster: Forecaster::new(spec, horizons_s)?,
            ring: ParamsRing::new(PARAMS_RING, initial, handover_frames(spec.dt)),
            initial,
            out: vec![Prediction::default(); horizons_s.len()],
            tolerance_deg: spec.tolerance_deg,
        })
    }

    /// An estimate through `through` by estimator `generation`.
    pub fn on_params(&mut self, through: u64, generation: u32, p: ModelParams) {
        self.ring.insert(through, generation, p.flags, p);
    }

    pub fn ready_for(&self, need: u64) -> bool {
        self.ring.ready_for(need)
    }

    /// Forecasts from sample `z` of frame k (`need` = k − 1) into `w`; returns the
    /// quality bits of the parameters used.
    pub fn predict(&mut self, need: Option<u64>, z: f64, w: &mut ChannelForecast) -> u32 {
        let (params, q, through) = self.ring.choose(need, &self.initial);
        let mut quality = q;
        if params.flags & ParamFlags::WARMING_UP != 0 {
            quality |= quality::WARMING_UP;
        }
        let sigma_a = params.sigma_a;
        self.forecaster.step(z, params, &mut self.out);
        w.z = z;
        w.sigma_a = sigma_a;
        w.params_through = through;
        w.quality = quality;
        w.model = model_kind::PAPER;
        for (h, p) in self.out.iter().enumerate() {
            w.horizons[h] = crate::horizon_forecast(p);
        }
        w.reliable_s = if quality & quality::WARMING_UP != 0 {
            0.0 // σ_a = 0 before an estimate: no horizon is known to be reliable
        } else {
            swellcast_model::reliable_horizon_s(&self.out, self.tolerance_deg)
        };
        q
    }
}
