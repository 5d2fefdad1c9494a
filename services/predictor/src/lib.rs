//! The predictor's cycle, free of IPC: frames and parameters in, prediction sets out.
//!
//! For frame k it forecasts every channel with the parameters estimated through
//! k − 1 (eq. (4) predicts with α⁽ᴺ⁻¹⁾), via `swellcast_model::Forecaster` — the code
//! `ChannelModel` runs offline. Frames wait in a bounded queue until every channel's
//! parameters through k − 1 have arrived, or until the deadline after the frame's
//! arrival: then the newest parameters are used and the channel is flagged stale, so a
//! late channel never blocks the others for longer than the deadline.

pub mod ring;

use ring::ParamsRing;
use std::collections::VecDeque;
use std::time::{Duration, Instant};
use swellcast_model::{Forecaster, ModelParams, ParamFlags, Prediction};
use swellcast_service_kit::model::{params_from_wire, spec_for};
use swellcast_wire::topics::PARAMS_RING;
use swellcast_wire::{
    name, quality, set_status, AttitudeFrame, ChannelParams, HorizonForecast, Plan, PredictionSet,
    NAME_LEN,
};

struct ChannelPredictor {
    forecaster: Forecaster,
    ring: ParamsRing,
    initial: ModelParams,
    out: Vec<Prediction>,
}

/// Counters the heartbeat reports.
#[derive(Debug, Default, Clone, Copy)]
pub struct PredictorCounters {
    pub frames: u64,
    pub predicted: u64,
    /// Channel forecasts made with stale or missing parameters.
    pub stale: u64,
    /// Parameters for a channel not in the plan.
    pub rejected: u64,
}

pub struct Predictor {
    channels: Vec<ChannelPredictor>,
    names: [[u8; NAME_LEN]; swellcast_wire::MAX_CHANNELS],
    horizons: usize,
    pending: VecDeque<(AttitudeFrame, Instant)>,
    capacity: usize,
    wait: Duration,
    pub counters: PredictorCounters,
}

impl Predictor {
    /// `wait`: how long a frame may wait for its parameters (the real-time deadline, or
    /// the lossless last resort); `capacity`: frames held while waiting.
    pub fn new(
        plan: &Plan,
        wait: Duration,
        capacity: usize,
    ) -> Result<Self, swellcast_model::ModelError> {
        let mut channels = Vec::with_capacity(plan.channels.len());
        let mut names = [[0u8; NAME_LEN]; swellcast_wire::MAX_CHANNELS];
        for (c, ch) in plan.channels.iter().enumerate() {
            let spec = spec_for(ch, plan.dt)?;
            // The parameters before any estimate, exactly what ChannelModel hands the
            // forecaster for sample 0.
            let initial = ModelParams::empty(spec.ar_order, spec.ma_order);
            channels.push(ChannelPredictor {
                forecaster: Forecaster::new(&spec, &plan.horizons)?,
                ring: ParamsRing::new(PARAMS_RING, initial),
                initial,
                out: vec![Prediction::default(); plan.horizons.len()],
            });
            names[c] = name::encode(&ch.name);
        }
        Ok(Self {
            channels,
            names,
            horizons: plan.horizons.len(),
            pending: VecDeque::with_capacity(capacity),
            capacity,
            wait,
            counters: PredictorCounters::default(),
        })
    }

    pub fn on_params(&mut self, p: &ChannelParams) {
        match self.channels.get_mut(p.channel as usize) {
            Some(ch) => ch.ring.insert(p.through, params_from_wire(p)),
            None => {
                self.counters.rejected += 1;
                tracing::warn!(
                    channel = p.channel,
                    "parameters for a channel not in the plan"
                );
            }
        }
    }

    /// Room for another frame? When full the caller leaves frames in the subscriber
    /// buffer, which is how back-pressure reaches the source in lossless flow.
    pub fn has_room(&self) -> bool {
        self.pending.len() < self.capacity
    }

    pub fn on_frame(&mut self, f: AttitudeFrame, arrived: Instant) {
        self.counters.frames += 1;
        self.pending.push_back((f, arrived));
    }

    /// Are the parameters through k − 1 here for every channel? A channel whose newest
    /// estimate is already past k − 1 without it (an estimator restarted mid-stream)
    /// can never get it: that counts as here (it will be flagged stale).
    fn params_ready(&self, k: u64) -> bool {
        let Some(need) = k.checked_sub(1) else {
            return true;
        };
        self.channels.iter().all(|ch| {
            ch.ring.exact(need).is_some() || ch.ring.newest_through().is_some_and(|n| n > need)
        })
    }

    /// The front frame may be predicted now (its parameters are in, or it is late).
    pub fn front_due(&self, now: Instant) -> bool {
        match self.pending.front() {
            None => false,
            Some((f, arrived)) => {
                f.is_end_of_stream()
                    || self.params_ready(f.seq)
                    || now.duration_since(*arrived) >= self.wait
            }
        }
    }

    /// When the front frame's deadline falls.
    pub fn next_deadline(&self) -> Option<Instant> {
        self.pending
            .front()
            .map(|(_, arrived)| *arrived + self.wait)
    }

    /// Predicts the front frame into `out` (zeroed by the caller) and removes it.
    pub fn predict_front(&mut self, out: &mut PredictionSet) -> bool {
        let Some((f, _)) = self.pending.pop_front() else {
            return false;
        };
        out.seq = f.seq;
        out.sample_time = f.sample_time;
        out.stamps = f.stamps;
        out.names = self.names;
        out.channel_count = self.channels.len() as u16;
        out.horizon_count = self.horizons as u16;
        if f.is_end_of_stream() {
            out.status = set_status::END_OF_STREAM;
            return true;
        }
        let need = f.seq.checked_sub(1);
        for (c, ch) in self.channels.iter_mut().enumerate() {
            let (params, mut q, through) = match need {
                None => (&ch.initial, 0, u64::MAX),
                Some(n) => match ch.ring.exact(n) {
                    Some(p) => (p, 0, n),
                    None => match ch.ring.newest() {
                        Some(p) => (
                            p,
                            quality::STALE_PARAMS,
                            ch.ring.newest_through().unwrap_or(u64::MAX),
                        ),
                        None => (
                            &ch.initial,
                            quality::STALE_PARAMS | quality::NO_PARAMS,
                            u64::MAX,
                        ),
                    },
                },
            };
            if q != 0 {
                self.counters.stale += 1;
            }
            let z = f.value(c);
            if !z.is_finite() {
                q |= quality::INVALID_SAMPLE;
            }
            if params.flags & ParamFlags::WARMING_UP != 0 {
                q |= quality::WARMING_UP;
            }
            let sigma_a = params.sigma_a;
            ch.forecaster.step(z, params, &mut ch.out);
            let w = &mut out.channels[c];
            w.z = z;
            w.sigma_a = sigma_a;
            w.params_through = through;
            w.quality = q;
            for (h, p) in ch.out.iter().enumerate() {
                w.horizons[h] = HorizonForecast {
                    horizon_s: p.horizon_s,
                    angle: p.angle,
                    rate: p.rate,
                    accel: p.accel,
                    sd: p.sd,
                    lo95: p.lo95,
                    hi95: p.hi95,
                    lo50: p.lo50,
                    hi50: p.hi50,
                    flags: p.flags,
                    _reserved: 0,
                };
            }
        }
        self.counters.predicted += 1;
        true
    }
}

#[cfg(test)]
mod tests;
