//! The predictor's cycle, free of IPC: frames and parameters in, prediction sets out.
//!
//! For frame k it forecasts every channel with the parameters estimated through
//! k − 1 (eq. (4) predicts with α⁽ᴺ⁻¹⁾), with the plan's model: the paper's
//! `Forecaster` ([`paper`]) or the direct model's `DirectForecaster` ([`direct`]) — the
//! code `swellcast predict` runs offline. Frames wait in a bounded queue until every
//! channel's parameters through k − 1 have arrived, or until the deadline after the
//! frame's arrival: then the newest parameters are used and the channel is flagged
//! stale, so a late channel never blocks the others for longer than the deadline.

pub mod direct;
pub mod paper;
pub mod ring;
pub mod timing;

use std::collections::VecDeque;
use std::time::{Duration, Instant};
use swellcast_model::carry::{CarrySet, Combiner, Part, MAX_CARRIERS};
use swellcast_service_kit::direct::direct_spec_for;
use swellcast_service_kit::model::{params_from_wire, spec_for};
use swellcast_wire::plan::ModelChoice;
use swellcast_wire::{
    name, quality, set_status, AttitudeFrame, ChannelParams, DirectChannelParams, HorizonForecast,
    Plan, PredictionSet, NAME_LEN,
};

/// One channel, with the plan's model.
enum ChannelPredictor {
    Paper(Box<paper::PaperChannel>),
    Direct(Box<direct::DirectChannel>),
}

impl ChannelPredictor {
    fn ready_for(&self, need: u64) -> bool {
        match self {
            ChannelPredictor::Paper(c) => c.ready_for(need),
            ChannelPredictor::Direct(c) => c.ready_for(need),
        }
    }
    fn predict(
        &mut self,
        need: Option<u64>,
        z: f64,
        w: &mut swellcast_wire::ChannelForecast,
    ) -> u32 {
        match self {
            ChannelPredictor::Paper(c) => c.predict(need, z, w),
            ChannelPredictor::Direct(c) => c.predict(need, z, w),
        }
    }
}

/// Counters the heartbeat reports.
#[derive(Debug, Default, Clone, Copy)]
pub struct PredictorCounters {
    pub frames: u64,
    pub predicted: u64,
    /// Channel forecasts made with stale or missing parameters.
    pub stale: u64,
    /// Parameters for a channel not in the plan, or of the other model.
    pub rejected: u64,
}

/// A model or plan error at construction.
pub type BuildError = Box<dyn std::error::Error>;

pub struct Predictor {
    channels: Vec<ChannelPredictor>,
    /// Bit c: channel c is a heading.
    circular: u32,
    /// The plan's carries, the order that predicts carriers first, and each carried
    /// channel's combiner (`swellcast_model::carry`, as `ShipModel` offline).
    carry: CarrySet,
    order: Vec<usize>,
    combiners: Vec<Option<Box<Combiner>>>,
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
    pub fn new(plan: &Plan, wait: Duration, capacity: usize) -> Result<Self, BuildError> {
        let mut channels = Vec::with_capacity(plan.channels.len());
        let mut names = [[0u8; NAME_LEN]; swellcast_wire::MAX_CHANNELS];
        for (c, ch) in plan.channels.iter().enumerate() {
            // the reliability tolerance: the plan's, else the default (both specs)
            channels.push(match ch.model.kind {
                ModelChoice::Paper => ChannelPredictor::Paper(Box::new(paper::PaperChannel::new(
                    &spec_for(ch, plan.dt)?,
                    &plan.horizons,
                )?)),
                ModelChoice::Direct => {
                    ChannelPredictor::Direct(Box::new(direct::DirectChannel::new(
                        &direct_spec_for(ch, plan.dt, &plan.horizons)?,
                        &plan.horizons,
                    )?))
                }
            });
            names[c] = name::encode(&ch.name);
        }
        let carry = plan.carry_set()?;
        let mut combiners: Vec<Option<Box<Combiner>>> =
            plan.channels.iter().map(|_| None).collect();
        for k in carry.carries() {
            let spec = direct_spec_for(&plan.channels[k.channel], plan.dt, &plan.horizons)?;
            for &(j, _) in &k.carriers {
                let sj = direct_spec_for(&plan.channels[j], plan.dt, &plan.horizons)?;
                if sj.steps != spec.steps {
                    return Err(format!(
                        "carry: `{}` predicts {} steps, the channel it carries {}",
                        plan.channels[j].name, sj.steps, spec.steps
                    )
                    .into());
                }
            }
            combiners[k.channel] = Some(Box::new(Combiner::new(&spec, k, &plan.horizons)?));
        }
        let order = if carry.is_empty() {
            (0..channels.len()).collect()
        } else {
            carry.order()
        };
        let circular = plan
            .channels
            .iter()
            .enumerate()
            .fold(0u32, |m, (c, ch)| m | (u32::from(ch.circular) << c));
        Ok(Self {
            channels,
            circular,
            carry,
            order,
            combiners,
            names,
            horizons: plan.horizons.len(),
            pending: VecDeque::with_capacity(capacity),
            capacity,
            wait,
            counters: PredictorCounters::default(),
        })
    }

    fn reject(&mut self, channel: u16, why: &str) {
        self.counters.rejected += 1;
        tracing::warn!(channel, "parameters rejected: {why}");
    }

    /// Parameters of the paper model.
    pub fn on_params(&mut self, p: &ChannelParams) {
        match self.channels.get_mut(p.channel as usize) {
            Some(ChannelPredictor::Paper(ch)) => {
                ch.on_params(p.through, p.generation, params_from_wire(p))
            }
            Some(ChannelPredictor::Direct(_)) => {
                self.reject(p.channel, "paper parameters for a direct channel")
            }
            None => self.reject(p.channel, "channel not in the plan"),
        }
    }

    /// Parameters of the direct model (copied from the sample into the ring in place).
    pub fn on_direct_params(&mut self, p: &DirectChannelParams) {
        match self.channels.get_mut(p.channel as usize) {
            Some(ChannelPredictor::Direct(ch)) => ch.on_params(p),
            Some(ChannelPredictor::Paper(_)) => {
                self.reject(p.channel, "direct parameters for a paper channel")
            }
            None => self.reject(p.channel, "channel not in the plan"),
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
        self.channels.iter().all(|ch| ch.ready_for(need))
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

    /// When the front frame arrived (taken from the subscriber).
    pub fn front_arrived(&self) -> Option<Instant> {
        self.pending.front().map(|(_, arrived)| *arrived)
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
        let mut values = [f64::NAN; swellcast_wire::MAX_CHANNELS];
        for (c, v) in values.iter_mut().enumerate().take(self.channels.len()) {
            *v = f.value(c);
        }
        for i in 0..self.order.len() {
            let c = self.order[i];
            let z = values[c];
            let x = self.carry.residual(c, &values, self.channel_circular(c));
            let w = &mut out.channels[c];
            if self.channels[c].predict(need, x, w) != 0 {
                self.counters.stale += 1;
            }
            self.combine(c, z, out);
            if !z.is_finite() {
                out.channels[c].quality |= quality::INVALID_SAMPLE;
            }
        }
        self.counters.predicted += 1;
        true
    }
}

impl Predictor {
    fn channel_circular(&self, c: usize) -> bool {
        self.circular & (1 << c) != 0
    }

    /// A carried channel's predictions: its residual's (just forecast into `w`) plus its
    /// carriers' (forecast before it), from its combiner.
    /// The carriers' parameter quality (stale or missing parameters, an invalid sample)
    /// is the carried channel's too: its prediction is made of theirs. Not when it fell
    /// back to its own safe predictor (a carrier's sample missing): that owes them nothing.
    fn combine(&mut self, c: usize, z: f64, out: &mut PredictionSet) {
        let (Some(mut comb), Some(k)) = (self.combiners[c].take(), self.carry.of(c)) else {
            return;
        };
        let inherited = k.carriers.iter().fold(0, |q, &(j, _)| {
            q | out.channels[j].quality
                & (quality::STALE_PARAMS | quality::NO_PARAMS | quality::INVALID_SAMPLE)
        });
        let w = &mut out.channels[c];
        let part_of = |j: usize| -> Option<Part<'_>> {
            match (&self.combiners[j], &self.channels[j]) {
                (Some(cj), _) => cj.part(),
                (None, ChannelPredictor::Direct(d)) => d.part(),
                (None, ChannelPredictor::Paper(_)) => None,
            }
        };
        let residual = match &self.channels[c] {
            ChannelPredictor::Direct(d) => d.part(),
            ChannelPredictor::Paper(_) => None,
        };
        let mut parts: [Option<Part<'_>>; MAX_CARRIERS] = [None; MAX_CARRIERS];
        for (p, &(j, _)) in parts.iter_mut().zip(&k.carriers) {
            *p = part_of(j);
        }
        comb.step(z, residual, &parts[..k.carriers.len()]);
        direct::write_combined(comb.predictions(), comb.sd1(), z, w);
        if !comb.is_fallback() {
            w.quality |= inherited;
        }
        self.combiners[c] = Some(comb);
    }
}

/// One horizon's prediction on the wire.
pub(crate) fn horizon_forecast(p: &swellcast_model::Prediction) -> HorizonForecast {
    HorizonForecast {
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
    }
}

#[cfg(test)]
mod tests;
