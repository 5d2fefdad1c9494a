//! One channel's estimator: RLS AR(M) on the differenced angle (eqs. 4–5), its MA form
//! (eq. 9) and σ_a (eq. 10), via `swellcast_model::Estimator` — the very code
//! `ChannelModel` runs offline, so the pipeline's parameters are bit-identical.
//!
//! One process per channel: a crash in one channel touches no other. The direct model
//! (the default, issue 5) has its own estimator in [`direct`].

pub mod direct;

use swellcast_model::{Estimator, ModelError, ModelSpec};
use swellcast_service_kit::model::params_to_wire;
use swellcast_wire::{AttitudeFrame, ChannelParams};

pub struct ChannelEstimator {
    estimator: Estimator,
    channel: u16,
    generation: u32,
    frames: u64,
}

impl ChannelEstimator {
    pub fn new(spec: &ModelSpec, channel: usize, generation: u32) -> Result<Self, ModelError> {
        Ok(Self {
            estimator: Estimator::new(spec)?,
            channel: channel as u16,
            generation,
            frames: 0,
        })
    }

    /// Updates with frame `f` and writes the parameters through `f.seq` into `out`.
    /// An invalid sample (NaN) goes to the model too, which rejects it and keeps its
    /// state, exactly as offline. Returns false (and writes nothing) for end-of-stream.
    pub fn on_frame(&mut self, f: &AttitudeFrame, out: &mut ChannelParams) -> bool {
        if f.is_end_of_stream() {
            return false;
        }
        let p = self.estimator.update(f.value(self.channel as usize));
        params_to_wire(p, f.seq, self.channel, self.generation, out);
        self.frames += 1;
        true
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
    use swellcast_wire::ipc::zeroed;

    fn frame(seq: u64, v: f64) -> AttitudeFrame {
        let mut f: AttitudeFrame = zeroed();
        f.seq = seq;
        f.channel_count = 2;
        f.values[1] = v;
        f.valid = if v.is_finite() { 0b10 } else { 0 };
        f
    }

    #[test]
    fn publishes_what_the_model_estimates_with_stream_indices() {
        let spec = ModelSpec::paper(0.05, false);
        let mut est = ChannelEstimator::new(&spec, 1, 0).expect("spec");
        let mut reference = Estimator::new(&spec).expect("spec");
        let mut out: ChannelParams = zeroed();
        for k in 0..400u64 {
            let z = (k as f64 * 0.05 * std::f64::consts::TAU / 6.0).sin() * 3.0;
            // seq offset as after an ingest restart: `through` follows the stream
            assert!(est.on_frame(&frame(1000 + k, z), &mut out));
            let p = *reference.update(z);
            assert_eq!(out.through, 1000 + k);
            assert_eq!(swellcast_service_kit::model::params_from_wire(&out), p);
        }
        assert_eq!(est.frames(), 400);
    }

    #[test]
    fn invalid_sample_is_rejected_not_fatal_and_end_of_stream_publishes_nothing() {
        let spec = ModelSpec::paper(0.05, false);
        let mut est = ChannelEstimator::new(&spec, 1, 0).expect("spec");
        let mut out: ChannelParams = zeroed();
        assert!(est.on_frame(&frame(0, 1.0), &mut out));
        assert!(est.on_frame(&frame(1, f64::NAN), &mut out));
        assert_eq!(est.rejected(), 1);
        let mut eos = frame(2, 0.0);
        eos.status = swellcast_wire::frame_status::END_OF_STREAM;
        out.through = 77;
        assert!(!est.on_frame(&eos, &mut out));
        assert_eq!(out.through, 77);
    }
}
