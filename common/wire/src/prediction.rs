//! Predictions of one frame: every channel at every configured horizon.

use crate::limits::{MAX_CHANNELS, MAX_HORIZONS, NAME_LEN};
use crate::stamps::Stamps;
use iceoryx2::prelude::ZeroCopySend;

/// `ChannelForecast::quality` bits (the model's `Prediction::flags` are kept apart in
/// `HorizonForecast::flags`).
pub mod quality {
    /// The parameters through k − 1 were late beyond the deadline: the newest ones
    /// were used instead.
    pub const STALE_PARAMS: u32 = 1 << 0;
    /// No parameters of this channel had arrived at all: the model's initial ones.
    pub const NO_PARAMS: u32 = 1 << 1;
    /// The sample of this channel was invalid (NaN) in this frame.
    pub const INVALID_SAMPLE: u32 = 1 << 2;
    /// The estimator is still warming up (copied from its parameter flags).
    pub const WARMING_UP: u32 = 1 << 3;
}

/// `PredictionSet::status` bits.
pub mod set_status {
    /// End of the stream: no predictions; `seq` = number of frames before it.
    pub const END_OF_STREAM: u32 = 1 << 0;
}

/// One channel at one horizon (eqs. 12–18): angle, rate, acceleration and limits.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swellcast.HorizonForecast.v1")]
pub struct HorizonForecast {
    pub horizon_s: f64,
    pub angle: f64,
    pub rate: f64,
    pub accel: f64,
    /// √V(l) (eq. 17).
    pub sd: f64,
    pub lo95: f64,
    pub hi95: f64,
    pub lo50: f64,
    pub hi50: f64,
    /// The model's `Prediction::flags`.
    pub flags: u32,
    pub _reserved: u32,
}

const _: () = assert!(core::mem::size_of::<HorizonForecast>() == 80);

/// `ChannelForecast::model`: which model made the forecasts.
pub mod model_kind {
    pub const PAPER: u32 = 1;
    pub const DIRECT: u32 = 2;
}

/// All horizons of one channel. v2: the reliability horizon and the model kind.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swellcast.ChannelForecast.v2")]
pub struct ChannelForecast {
    /// The sample z_k the forecasts start from, degrees.
    pub z: f64,
    /// Paper model: σ_a of the parameters used (eq. 10). Direct model: the out-of-sample
    /// error sd of its one-step prediction (`sd_angle[0]` of the parameters used), its
    /// counterpart of the innovation sd; infinite until it has an estimate.
    pub sigma_a: f64,
    /// Reliability horizon (issue 5), s: the longest horizon whose 95 % half-width
    /// (1.96·sd) stays within the plan's tolerance at every shorter horizon; 0 if none.
    /// Direct model: over whole-sample steps, as `AnyChannelModel::reliable_horizon_s`;
    /// paper model: over the configured horizons.
    pub reliable_s: f64,
    /// `ChannelParams::through` of the parameters used (`u64::MAX`: initial).
    pub params_through: u64,
    /// `quality` bits.
    pub quality: u32,
    /// [`model_kind`] value.
    pub model: u32,
    pub horizons: [HorizonForecast; MAX_HORIZONS],
}

const _: () = assert!(core::mem::size_of::<ChannelForecast>() == 40 + 80 * MAX_HORIZONS);

/// The predictor's output for frame `seq`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swellcast.PredictionSet.v2")]
pub struct PredictionSet {
    pub seq: u64,
    pub sample_time: f64,
    pub stamps: Stamps,
    /// Channel names (UTF-8, NUL padded), so a recorder needs no side channel.
    pub names: [[u8; NAME_LEN]; MAX_CHANNELS],
    pub channels: [ChannelForecast; MAX_CHANNELS],
    /// `set_status` bits.
    pub status: u32,
    pub channel_count: u16,
    pub horizon_count: u16,
}

impl PredictionSet {
    pub fn is_end_of_stream(&self) -> bool {
        self.status & set_status::END_OF_STREAM != 0
    }
    /// Name of channel `c` (empty when out of range or not UTF-8).
    pub fn name(&self, c: usize) -> &str {
        self.names.get(c).map(crate::name::decode).unwrap_or("")
    }
}

const _: () = assert!(
    core::mem::size_of::<PredictionSet>()
        == 16 + 32 + NAME_LEN * MAX_CHANNELS + MAX_CHANNELS * (40 + 80 * MAX_HORIZONS) + 8
);
const _: () = assert!(core::mem::align_of::<PredictionSet>() == 8);
