//! The pointing consumer's output: where the antenna must point, in the deck frame.

use crate::limits::MAX_HORIZONS;
use crate::stamps::Stamps;
use iceoryx2::prelude::ZeroCopySend;

/// Deck-frame elevation/azimuth of the configured target at each horizon, with rates.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swellcast.PointingSolution.v2")]
pub struct PointingSolution {
    pub seq: u64,
    pub sample_time: f64,
    pub stamps: Stamps,
    pub horizon_s: [f64; MAX_HORIZONS],
    pub elevation_deg: [f64; MAX_HORIZONS],
    pub azimuth_deg: [f64; MAX_HORIZONS],
    pub elevation_rate_dps: [f64; MAX_HORIZONS],
    pub azimuth_rate_dps: [f64; MAX_HORIZONS],
    /// The shortest reliability horizon (s) of the channels the solution is built from
    /// (`ChannelForecast::reliable_s`): the horizons up to it are within every channel's
    /// tolerance; 0 if none is. (v2)
    pub reliable_s: f64,
    /// Bit 0: some input channel was stale or missing.
    pub flags: u32,
    pub horizon_count: u16,
    pub _reserved: u16,
}

const _: () = assert!(core::mem::size_of::<PointingSolution>() == 48 + 5 * 8 * MAX_HORIZONS + 16);
const _: () = assert!(core::mem::align_of::<PointingSolution>() == 8);
