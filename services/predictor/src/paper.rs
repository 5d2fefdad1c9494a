//! One channel of the paper model (eqs. 12–18): `swellcast_model::Forecaster` with the
//! parameters through k − 1, as `ChannelModel::step` runs it offline.

use crate::ring::{handover_frames, ParamsRing};
use swellcast_model::{Forecaster, ModelError, ModelParams, ModelSpec, ParamFlags, Prediction};
use swellcast_wire::topics::PARAMS_RING;
use swellcast_wire::{model_kind, quality, ChannelForecast, MAX_HORIZONS};

pub struct PaperChannel {
    forecaster: Forecaster,
    ring: ParamsRing<ModelParams>,
    initial: ModelParams,
    out: Vec<Prediction>,
    /// Horizon indices by increasing horizon (for the reliability horizon).
    by_horizon: [usize; MAX_HORIZONS],
    tolerance_deg: f64,
}

impl PaperChannel {
    pub fn new(
        spec: &ModelSpec,
        horizons_s: &[f64],
        tolerance_deg: f64,
    ) -> Result<Self, ModelError> {
        // The parameters before any estimate, exactly what ChannelModel hands the
        // forecaster for sample 0.
        let initial = ModelParams::empty(spec.ar_order, spec.ma_order);
        let mut by_horizon = [0usize; MAX_HORIZONS];
        let n = horizons_s.len().min(MAX_HORIZONS);
        for (i, slot) in by_horizon.iter_mut().enumerate().take(n) {
            *slot = i;
        }
        by_horizon[..n].sort_by(|&a, &b| horizons_s[a].total_cmp(&horizons_s[b]));
        Ok(Self {
            forecaster: Forecaster::new(spec, horizons_s)?,
            ring: ParamsRing::new(PARAMS_RING, initial, handover_frames(spec.dt)),
            initial,
            out: vec![Prediction::default(); horizons_s.len()],
            by_horizon,
            tolerance_deg,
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
            self.reliable_horizon()
        };
        q
    }

    /// Longest configured horizon whose 95 % half-width (eq. 18, 1.96·√V(l)) stays
    /// within the tolerance at it and every shorter configured horizon.
    fn reliable_horizon(&self) -> f64 {
        let z95 = swellcast_model::two_sided_z(0.95);
        let mut best = 0.0;
        for &i in &self.by_horizon[..self.out.len()] {
            let p = &self.out[i];
            if z95 * p.sd <= self.tolerance_deg {
                best = p.horizon_s;
            } else {
                break;
            }
        }
        best
    }
}
