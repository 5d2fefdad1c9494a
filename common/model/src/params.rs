//! The estimate one channel's estimator publishes: fixed-size and `Copy`, so the pipeline
//! can ship it as one shared-memory message (the wire crate mirrors it field by field).

use crate::{MAX_AR_ORDER, MAX_MA_ORDER};

/// Bits of [`ModelParams::flags`] and [`crate::Prediction::flags`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamFlags;

impl ParamFlags {
    /// Fewer samples than the warm-up length have been seen: not for use yet.
    pub const WARMING_UP: u32 = 1 << 0;
    /// θ from eq. (9) failed the invertibility test and was repaired in this update.
    pub const REPAIRED: u32 = 1 << 1;
    /// A numerical guard reset the RLS (or the forecaster's filter) in this update.
    pub const RESET: u32 = 1 << 2;
    /// The model fell back to θ = 0 (pure ARIMA(0,p,0) extrapolation) in this update.
    pub const FALLBACK: u32 = 1 << 3;
    /// The sample was rejected (non-finite); the previous output is repeated.
    pub const REJECTED: u32 = 1 << 4;
}

/// One channel's estimate through sample `through`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelParams {
    /// 0-based index of the last accepted sample the estimate used; `u64::MAX` before any.
    pub through: u64,
    /// α_1..α_M of eq. (1); entries beyond `ar_order` are 0.
    pub ar: [f64; MAX_AR_ORDER],
    pub ar_order: u16,
    /// θ_1..θ_q of eq. (6) after the invertibility repair; entries beyond `ma_order` are 0.
    pub ma: [f64; MAX_MA_ORDER],
    pub ma_order: u16,
    /// σ_a of eq. (10).
    pub sigma_a: f64,
    /// [`ParamFlags`] bits.
    pub flags: u32,
}

impl ModelParams {
    /// Before any estimate: θ = 0, σ_a = 0, WARMING_UP. A forecaster given these
    /// extrapolates the last p samples with the polynomial of degree p − 1.
    pub fn empty(ar_order: usize, ma_order: usize) -> Self {
        ModelParams {
            through: u64::MAX,
            ar: [0.0; MAX_AR_ORDER],
            ar_order: ar_order.min(MAX_AR_ORDER) as u16,
            ma: [0.0; MAX_MA_ORDER],
            ma_order: ma_order.min(MAX_MA_ORDER) as u16,
            sigma_a: 0.0,
            flags: ParamFlags::WARMING_UP,
        }
    }

    /// Fixed θ and σ_a (at most [`MAX_MA_ORDER`] values are used), for running the
    /// forecaster as a plain ARIMA(0,p,q) with known parameters.
    pub fn fixed(theta: &[f64], sigma_a: f64) -> Self {
        let q = theta.len().min(MAX_MA_ORDER);
        let mut p = ModelParams::empty(0, q);
        p.ma[..q].copy_from_slice(&theta[..q]);
        p.sigma_a = sigma_a;
        p.through = 0;
        p.flags = 0;
        p
    }

    /// θ_1..θ_q.
    pub fn theta(&self) -> &[f64] {
        &self.ma[..(self.ma_order as usize).min(MAX_MA_ORDER)]
    }

    /// α_1..α_M.
    pub fn alpha(&self) -> &[f64] {
        &self.ar[..(self.ar_order as usize).min(MAX_AR_ORDER)]
    }
}
