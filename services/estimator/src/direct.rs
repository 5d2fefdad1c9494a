//! One channel's direct-model estimator (issue 5): the multi-horizon RLS regressions of
//! `swellcast_model::direct::DirectEstimator`, the very code `DirectChannel` runs inside
//! `swellcast predict`, so the pipeline's parameters are bit-identical to offline.
//! A carried channel's estimator estimates its residual (the channel less its carriers'
//! gains × samples, `swellcast_model::carry`), as `ShipModel` does offline.

use swellcast_model::carry::CarrySet;
use swellcast_model::direct::{DirectEstimator, DirectParams, DirectSpec, DirectSpecError};
use swellcast_service_kit::direct::DirectHeader;
use swellcast_wire::{AttitudeFrame, MAX_CHANNELS};

pub struct DirectChannelEstimator {
    estimator: DirectEstimator,
    /// The plan's carries (this channel's residual is what it estimates, if carried).
    carry: CarrySet,
    circular: bool,
    channel: u16,
    generation: u32,
    frames: u64,
}

impl DirectChannelEstimator {
    pub fn new(
        spec: &DirectSpec,
        carry: CarrySet,
        channel: usize,
        generation: u32,
    ) -> Result<Self, DirectSpecError> {
        let mut estimator = DirectEstimator::new(spec)?;
        // The family bank's fits (milliseconds, a cold search up to ~60 ms) would
        // otherwise run inside one 50 ms cycle; on the worker they cost the cycle a copy
        // of the record and are installed 10 samples later, as offline.
        if let Err(e) = estimator.run_fits_on_worker() {
            tracing::warn!(
                channel,
                error = %e,
                "no worker thread for the family bank's fits: they run inside the cycle"
            );
        }
        Ok(Self {
            estimator,
            carry,
            circular: spec.circular,
            channel: channel as u16,
            generation,
            frames: 0,
        })
    }

    /// Updates with frame `f` and returns the parameters through `f.seq` with their wire
    /// header; `None` for end-of-stream. An invalid sample (NaN) goes to the model, which
    /// rejects it and keeps its state, exactly as offline.
    pub fn on_frame(&mut self, f: &AttitudeFrame) -> Option<(&DirectParams, DirectHeader)> {
        if f.is_end_of_stream() {
            return None;
        }
        let c = self.channel as usize;
        let z = if self.carry.of(c).is_some() {
            let mut values = [f64::NAN; MAX_CHANNELS];
            for (i, v) in values.iter_mut().enumerate() {
                *v = f.value(i);
            }
            self.carry.residual(c, &values, self.circular)
        } else {
            f.value(c)
        };
        let p = self.estimator.update(z);
        self.frames += 1;
        Some((
            p,
            DirectHeader {
                through: f.seq,
                channel: self.channel,
                generation: self.generation,
                stamps: f.stamps,
            },
        ))
    }

    pub fn frames(&self) -> u64 {
        self.frames
    }

    pub fn rejected(&self) -> u64 {
        self.estimator.counters().rejected
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swellcast_service_kit::direct::same_direct_params;
    use swellcast_wire::ipc::zeroed;

    fn frame(seq: u64, v: f64) -> AttitudeFrame {
        let mut f: AttitudeFrame = zeroed();
        f.seq = seq;
        f.channel_count = 1;
        f.values[0] = v;
        f.valid = u32::from(v.is_finite());
        f
    }

    #[test]
    fn publishes_what_the_model_estimates_with_stream_indices() {
        let spec = DirectSpec::default_for(0.05, false, 1.0);
        let mut est = DirectChannelEstimator::new(&spec, CarrySet::none(1), 0, 1).expect("spec");
        let mut reference = DirectEstimator::new(&spec).expect("spec");
        for k in 0..1400u64 {
            let z = if k == 700 {
                f64::NAN
            } else {
                (k as f64 * 0.05 * std::f64::consts::TAU / 8.0).sin() * 2.0
            };
            let (p, h) = est.on_frame(&frame(500 + k, z)).expect("not end of stream");
            assert_eq!((h.through, h.generation), (500 + k, 1));
            assert!(same_direct_params(p, reference.update(z)), "k {k}");
        }
        assert_eq!(est.rejected(), 1);
        let mut eos = frame(2000, 0.0);
        eos.status = swellcast_wire::frame_status::END_OF_STREAM;
        assert!(est.on_frame(&eos).is_none());
        assert_eq!(est.frames(), 1400);
    }
}
