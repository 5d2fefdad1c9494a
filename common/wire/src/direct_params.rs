//! The direct model's parameters (issue 5), as one estimator publishes them after each
//! frame: the model crate's `DirectParams` plus the stream index it refers to.
//!
//! About 34 KB per channel per frame, so it is never built on the stack and copied:
//! the estimator writes every field straight into the loaned shared-memory slot
//! (`swellcast_service_kit::model::publish_direct_params`) and the predictor copies the
//! coefficient block straight from the sample into its parameter ring.
//!
//! Sized from the model crate's public capacities: a retune of `MAX_REGRESSORS` or
//! `MAX_STEPS` changes this layout without an edit here. iceoryx2 compares the type's
//! size and alignment besides its name, so a process built against another tuning fails
//! to open the topic (`IncompatibleTypes`) instead of misreading it.

use crate::limits::{MAX_DIRECT_REGRESSORS, MAX_DIRECT_STEPS};
use crate::stamps::Stamps;
use iceoryx2::prelude::ZeroCopySend;

/// The direct model's `DirectParams` on the wire. The predictor forecasts frame k with
/// the parameters whose `through == k − 1`, the order `DirectChannel::step` runs offline.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swellcast.DirectParams.v1")]
pub struct DirectChannelParams {
    /// Stream index (`AttitudeFrame::seq`) of the last frame this estimate used.
    pub through: u64,
    /// The model's own `DirectParams::through` (differs from `through` after a restart).
    pub model_through: u64,
    pub stamps: Stamps,
    /// β[h−1][j]: coefficient of regressor j for the target z_{t+h} − z_t.
    pub beta: [[f64; MAX_DIRECT_REGRESSORS]; MAX_DIRECT_STEPS],
    /// Out-of-sample error sd of angle, rate and acceleration per step (index h − 1).
    pub sd_angle: [f64; MAX_DIRECT_STEPS],
    pub sd_rate: [f64; MAX_DIRECT_STEPS],
    pub sd_accel: [f64; MAX_DIRECT_STEPS],
    /// Estimated white sensor-noise sd, degrees.
    pub noise_sd: f64,
    /// The model's `DirectFlags` bits (= `ParamFlags`: warming up, reset, fallback, rejected).
    pub flags: u32,
    /// How many times the supervisor has started this estimator (0 = first start).
    pub generation: u32,
    /// Regressors n and steps H in use.
    pub n: u16,
    pub steps: u16,
    pub channel: u16,
    pub _reserved: u16,
}

/// No padding anywhere: writing every field initialises every byte of the slot (the
/// in-place writer relies on it).
const _: () = assert!(
    core::mem::size_of::<DirectChannelParams>()
        == 16
            + 32
            + 8 * (MAX_DIRECT_REGRESSORS * MAX_DIRECT_STEPS + 3 * MAX_DIRECT_STEPS)
            + 8
            + 8
            + 8
);
const _: () = assert!(core::mem::align_of::<DirectChannelParams>() == 8);
