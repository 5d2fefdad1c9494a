//! The simulator service's cycle: the Toeplitz sea (§5, `swellcast_sea::SeaGenerator`)
//! as raw frames.

use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};
use swellcast_wire::{frame_status, AttitudeFrame, Source};

/// The sea of a plan's simulator source: a TOML file if given, else a preset.
pub fn load_sea(
    preset: Option<&str>,
    config: Option<&std::path::Path>,
) -> Result<SeaConfig, swellcast_sea::SeaError> {
    match config {
        Some(p) => SeaConfig::from_path(p),
        None => SeaConfig::preset(preset.unwrap_or("moderate")),
    }
}

pub struct SeaSource {
    generator: SeaGenerator,
    sample: SeaSample,
    channels: usize,
    seq: u64,
    limit: Option<u64>,
}

impl SeaSource {
    pub fn new(
        sea: &SeaConfig,
        seed: u64,
        limit: Option<u64>,
    ) -> Result<Self, swellcast_sea::SeaError> {
        let generator = SeaGenerator::new(sea, seed)?;
        let channels = generator.channel_count();
        Ok(Self {
            generator,
            sample: SeaSample::default(),
            channels,
            seq: 0,
            limit,
        })
    }

    pub fn channels(&self) -> &[String] {
        self.generator.channels()
    }

    /// Writes the next raw frame (or the end-of-stream frame after `limit`) in place.
    /// Returns false once end-of-stream has been written.
    pub fn next_frame(&mut self, out: &mut AttitudeFrame) -> bool {
        out.seq = self.seq;
        out.channel_count = self.channels as u16;
        out.source = Source::Simulator as u16;
        if self.limit.is_some_and(|n| self.seq >= n) {
            out.status = frame_status::END_OF_STREAM;
            return false;
        }
        self.generator.next(&mut self.sample);
        out.sample_time = self.sample.t;
        out.values[..self.channels].copy_from_slice(&self.sample.measured[..self.channels]);
        out.valid = (1u32 << self.channels) - 1;
        self.seq += 1;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swellcast_wire::ipc::zeroed;

    #[test]
    fn frames_follow_the_generator_and_end_after_the_limit() {
        let sea = load_sea(Some("moderate"), None).expect("preset");
        let mut src = SeaSource::new(&sea, 7, Some(3)).expect("sea");
        let mut reference = SeaGenerator::new(&sea, 7).expect("sea");
        let mut s = SeaSample::default();
        for k in 0..3 {
            let mut f: AttitudeFrame = zeroed();
            assert!(src.next_frame(&mut f));
            reference.next(&mut s);
            assert_eq!(f.seq, k);
            assert_eq!(f.sample_time, s.t);
            assert_eq!(
                &f.values[..src.channels().len()],
                &s.measured[..src.channels().len()]
            );
        }
        let mut f: AttitudeFrame = zeroed();
        assert!(!src.next_frame(&mut f));
        assert!(f.is_end_of_stream());
        assert_eq!(f.seq, 3);
    }
}
