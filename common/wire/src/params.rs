//! Per-channel model parameters, as one estimator publishes them after each frame.

use crate::limits::{MAX_AR_ORDER, MAX_MA_ORDER};
use crate::stamps::Stamps;
use iceoryx2::prelude::ZeroCopySend;

/// The model crate's `ModelParams` on the wire, plus the stream index it refers to.
/// The predictor forecasts frame k with the parameters whose `through == k − 1`, as
/// eq. (4) predicts W_N with α⁽ᴺ⁻¹⁾.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swellcast.ChannelParams.v1")]
pub struct ChannelParams {
    /// Stream index (`AttitudeFrame::seq`) of the last frame this estimate used.
    pub through: u64,
    /// The model's own `ModelParams::through` (samples seen by this estimator instance,
    /// minus one; `u64::MAX` before any). Differs from `through` after a restart.
    pub model_through: u64,
    /// AR coefficients α_1..α_M (eq. 1), M = `ar_order`.
    pub ar: [f64; MAX_AR_ORDER],
    /// MA coefficients θ_1..θ_q (eq. 9), q = `ma_order`.
    pub ma: [f64; MAX_MA_ORDER],
    /// σ_a (eq. 10), degrees.
    pub sigma_a: f64,
    pub stamps: Stamps,
    /// The model's `ParamFlags` bits (warming up, repaired, reset, fallback).
    pub flags: u32,
    /// How many times the supervisor has started this estimator (0 = first start).
    pub generation: u32,
    pub ar_order: u16,
    pub ma_order: u16,
    pub channel: u16,
    pub _reserved: u16,
}

const _: () = assert!(
    core::mem::size_of::<ChannelParams>() == 16 + 8 * (MAX_AR_ORDER + MAX_MA_ORDER) + 8 + 32 + 16
);
const _: () = assert!(core::mem::align_of::<ChannelParams>() == 8);
