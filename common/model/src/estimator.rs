//! One channel's estimator (the pipeline's estimator process): unwrap, difference,
//! RLS AR(M) (eqs. 4, 5), MA(q) by eq. (9), invertibility test and repair, σ_a by
//! eq. (10). One [`Estimator::update`] per sample, allocation-free.

use crate::diff::{Differencer, Unwrapper};
use crate::error::ModelError;
use crate::invert::{is_invertible, repair_invertibility, Repair};
use crate::ma::{ma_from_ar, sigma_a_from};
use crate::params::{ModelParams, ParamFlags};
use crate::rls::{ArRls, RlsEvent};
use crate::spec::ModelSpec;
use crate::MAX_MA_ORDER;

/// Events the estimator survived; every one is also logged with `tracing`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EstimatorCounters {
    /// RLS resets by a numerical guard (see [`crate::rls`]).
    pub resets: u64,
    /// Updates whose θ failed the invertibility test and was repaired.
    pub repairs: u64,
    /// Repairs that had to fall back to θ = 0.
    pub fallbacks: u64,
    /// Non-finite samples rejected (state unchanged).
    pub rejected: u64,
}

/// The estimator of one channel.
#[derive(Debug, Clone)]
pub struct Estimator {
    spec: ModelSpec,
    unwrap: Unwrapper,
    diff: Differencer,
    rls: ArRls,
    /// σ_W² as a (λ-weighted) running mean of W²: Σ λ^{N−k} W_k² / Σ λ^{N−k}.
    w2_sum: f64,
    w2_weight: f64,
    accepted: u64,
    warmup: u64,
    params: ModelParams,
    counters: EstimatorCounters,
}

impl Estimator {
    pub fn new(spec: &ModelSpec) -> Result<Self, ModelError> {
        spec.validate()?;
        Ok(Estimator {
            spec: *spec,
            unwrap: Unwrapper::new(spec.circular),
            diff: Differencer::new(spec.diff),
            rls: ArRls::new(spec.ar_order, spec.forgetting, spec.p0)?,
            w2_sum: 0.0,
            w2_weight: 0.0,
            accepted: 0,
            warmup: spec.warmup_samples(),
            params: ModelParams::empty(spec.ar_order, spec.ma_order),
            counters: EstimatorCounters::default(),
        })
    }

    /// Feeds the next sample (degrees) and returns the estimate through it. A non-finite
    /// sample is rejected: counted, logged, state and returned params unchanged.
    pub fn update(&mut self, z_deg: f64) -> &ModelParams {
        if !z_deg.is_finite() {
            self.counters.rejected += 1;
            tracing::warn!(
                rejected = self.counters.rejected,
                "estimator: non-finite sample {z_deg} rejected"
            );
            return &self.params;
        }
        let z = self.unwrap.unwrap(z_deg);
        let index = self.accepted;
        self.accepted += 1;
        let mut flags = 0;
        if let Some(w) = self.diff.push(z) {
            self.track_sigma_w(w);
            if self.rls.update(w) == RlsEvent::Reset {
                self.counters.resets += 1;
                flags |= ParamFlags::RESET;
            }
        }
        let q = self.spec.ma_order;
        let mut theta = [0.0; MAX_MA_ORDER];
        ma_from_ar(self.rls.alpha(), q, &mut theta[..q]);
        if !is_invertible(&theta[..q]) {
            let how = repair_invertibility(&mut theta[..q]);
            self.counters.repairs += 1;
            flags |= ParamFlags::REPAIRED;
            if how == Repair::Zeroed {
                self.counters.fallbacks += 1;
                flags |= ParamFlags::FALLBACK;
                tracing::warn!(
                    fallbacks = self.counters.fallbacks,
                    "estimator: θ could not be repaired, using θ = 0"
                );
            } else {
                tracing::debug!(repairs = self.counters.repairs, ?how, "θ repaired");
            }
        }
        let sigma_w2 = self.sigma_w2();
        let p = &mut self.params;
        p.through = index;
        let m = self.spec.ar_order;
        p.ar[..m].copy_from_slice(self.rls.alpha());
        p.ma[..q].copy_from_slice(&theta[..q]);
        p.sigma_a = sigma_a_from(sigma_w2, &theta[..q]);
        if self.accepted < self.warmup {
            flags |= ParamFlags::WARMING_UP;
        }
        p.flags = flags;
        &self.params
    }

    fn track_sigma_w(&mut self, w: f64) {
        let l = self.spec.forgetting;
        let s = l * self.w2_sum + w * w;
        if s.is_finite() {
            self.w2_sum = s;
            self.w2_weight = l * self.w2_weight + 1.0;
        } else {
            // W² overflowed: restart the mean rather than carry an infinity into σ_a.
            self.w2_sum = 0.0;
            self.w2_weight = 0.0;
        }
    }

    /// σ_W² ≈ (1/N) Σ W_k² (λ-weighted when λ < 1); 0 before the first W.
    pub fn sigma_w2(&self) -> f64 {
        if self.w2_weight > 0.0 {
            self.w2_sum / self.w2_weight
        } else {
            0.0
        }
    }

    /// The RLS's current α (same as `params().alpha()`).
    pub fn alpha(&self) -> &[f64] {
        self.rls.alpha()
    }

    /// The RLS itself (P, prior), for diagnostics.
    pub fn rls(&self) -> &ArRls {
        &self.rls
    }

    /// The last published estimate.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    pub fn counters(&self) -> EstimatorCounters {
        self.counters
    }

    /// Samples accepted so far.
    pub fn accepted(&self) -> u64 {
        self.accepted
    }

    /// True once the warm-up sample count has been reached.
    pub fn is_warm(&self) -> bool {
        self.accepted >= self.warmup
    }

    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }
}
