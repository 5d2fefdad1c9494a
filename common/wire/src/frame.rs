//! The attitude frame: one sample of every channel, as the ingest publishes it.

use crate::limits::MAX_CHANNELS;
use crate::stamps::Stamps;
use iceoryx2::prelude::ZeroCopySend;

/// Where a frame came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u16)]
pub enum Source {
    Unknown = 0,
    Simulator = 1,
    CsvReplay = 2,
}

impl Source {
    pub fn from_wire(v: u16) -> Self {
        match v {
            1 => Source::Simulator,
            2 => Source::CsvReplay,
            _ => Source::Unknown,
        }
    }
}

/// `AttitudeFrame::status` bits.
pub mod frame_status {
    /// The source has ended (end of a CSV replay or of a finite simulation): this frame
    /// carries no sample; `seq` is the number of frames that preceded it.
    pub const END_OF_STREAM: u32 = 1 << 0;
    /// At least one frame was lost between this one and the previous (sequence gap at
    /// the source); set by the ingest.
    pub const GAP_BEFORE: u32 = 1 << 1;
}

/// One sample of every channel. Published by the simulator on `RAW` and by the ingest
/// on `ATTITUDE`; `seq` is the ingest's stream index (0-based), the index the model
/// crate calls K and that `ChannelParams::through` refers to.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swellcast.AttitudeFrame.v1")]
pub struct AttitudeFrame {
    pub seq: u64,
    /// Stream time of the sample, s (the CSV `t` column, or the simulator's t).
    pub sample_time: f64,
    pub stamps: Stamps,
    /// Channel values in degrees; entries ≥ `channel_count` are 0.
    pub values: [f64; MAX_CHANNELS],
    /// Bit i set: `values[i]` passed validation.
    pub valid: u32,
    /// `frame_status` bits.
    pub status: u32,
    pub channel_count: u16,
    /// [`Source`] as u16.
    pub source: u16,
    pub _reserved: u32,
}

impl AttitudeFrame {
    pub fn is_end_of_stream(&self) -> bool {
        self.status & frame_status::END_OF_STREAM != 0
    }
    /// The value of channel `c`, or NaN when it is not valid (the model rejects
    /// non-finite samples and keeps its state, exactly as offline).
    pub fn value(&self, c: usize) -> f64 {
        if c < MAX_CHANNELS && self.valid & (1 << c) != 0 {
            self.values[c]
        } else {
            f64::NAN
        }
    }
}

const _: () = assert!(core::mem::size_of::<AttitudeFrame>() == 128);
const _: () = assert!(core::mem::align_of::<AttitudeFrame>() == 8);
