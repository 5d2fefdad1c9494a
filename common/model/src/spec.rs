//! What model to run on one channel: [`ModelKind`], [`ModelSpec`] and their validation.
//!
//! A spec is checked once, up front ([`ModelSpec::validate`]), so the per-sample paths
//! never have to handle a bad order or a bad forgetting factor.

use crate::error::ModelError;
use crate::{MAX_AR_ORDER, MAX_MA_ORDER};

/// Largest differencing order: the paper uses p = 2 or 3 (§2), and the eventual forecast
/// polynomial of eq. (14) has degree p − 1, so p ≤ 3 keeps rate and acceleration defined.
pub const MAX_DIFF: usize = 3;

/// Default warm-up: 20 s of data (400 samples at the paper's 20 Hz), enough for the RLS
/// of a few dozen coefficients to settle. Deterministic: a fixed sample count.
pub const DEFAULT_WARMUP_S: f64 = 20.0;

/// The warm-up may never exceed 30 s of data (the predict command's contract).
pub const MAX_WARMUP_S: f64 = 30.0;

/// Which model family. Only the paper's model exists today; a later issue adds a better
/// default, which becomes a new variant with its own `ModelSpec` constructor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModelKind {
    /// ARIMA(0,p,q) from RLS AR(M) on Δᵖz, the paper's §2–§4.
    Paper,
    /// The default (issue 5): direct multi-horizon RLS regressions, see
    /// [`crate::direct`] and docs/skill.md. Run whole channels with
    /// [`crate::direct::AnyChannelModel`].
    Direct,
}

impl ModelKind {
    /// Every kind with its command-line name, for `--model` parsing and help texts.
    pub const ALL: &'static [(&'static str, ModelKind)] =
        &[("direct", ModelKind::Direct), ("paper", ModelKind::Paper)];

    /// The kind named `name` on the command line (`paper`), if any.
    pub fn from_name(name: &str) -> Option<ModelKind> {
        Self::ALL
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|&(_, k)| k)
    }

    /// The command-line name of this kind.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Paper => "paper",
            ModelKind::Direct => "direct",
        }
    }
}

/// Everything needed to build one channel's [`crate::Estimator`] and [`crate::Forecaster`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSpec {
    pub kind: ModelKind,
    /// Differencing order p of W = Δᵖz, 1 ≤ p ≤ 3.
    pub diff: usize,
    /// AR order M of the model (1) on W, 1 ≤ M ≤ [`MAX_AR_ORDER`].
    pub ar_order: usize,
    /// MA order q of the prediction form (6), 1 ≤ q ≤ [`MAX_MA_ORDER`].
    pub ma_order: usize,
    /// RLS forgetting factor λ ∈ (0, 1]; 1 is the paper's growing memory.
    pub forgetting: f64,
    /// Sampling interval Δt in seconds (> 0).
    pub dt: f64,
    /// Circular channel (yaw/heading): unwrapped inside, predictions wrapped to [0, 360).
    pub circular: bool,
    /// RLS prior P₀ = p0·I (the paper's r²). `None`: scaled to the data, see
    /// [`crate::rls::ArRls`].
    pub p0: Option<f64>,
    /// Warm-up length in seconds (≤ [`MAX_WARMUP_S`]).
    pub warmup_s: f64,
    /// Tolerance (degrees) of the reliability horizon: the longest horizon whose 95 %
    /// half-width stays within it ([`crate::reliability`]; the direct model's
    /// `DirectSpec::tolerance_deg`).
    pub tolerance_deg: f64,
}

impl ModelSpec {
    /// The paper's model: p = 3, M = 5, q = 2, λ = 1 (§3, §4).
    pub fn paper(dt: f64, circular: bool) -> Self {
        ModelSpec {
            kind: ModelKind::Paper,
            diff: 3,
            ar_order: 5,
            ma_order: 2,
            forgetting: 1.0,
            dt,
            circular,
            p0: None,
            warmup_s: DEFAULT_WARMUP_S,
            tolerance_deg: crate::DEFAULT_TOLERANCE_DEG,
        }
    }

    /// The default spec of `kind`.
    pub fn for_kind(kind: ModelKind, dt: f64, circular: bool) -> Self {
        match kind {
            ModelKind::Paper => Self::paper(dt, circular),
            // The paper fields are kept valid but unused by the direct model.
            ModelKind::Direct => ModelSpec {
                kind: ModelKind::Direct,
                ..Self::paper(dt, circular)
            },
        }
    }

    /// Checks every field; the error names the field and the accepted range.
    pub fn validate(&self) -> Result<(), ModelError> {
        let bad = |field: &'static str, msg: String| Err(ModelError::Spec { field, msg });
        if !(1..=MAX_DIFF).contains(&self.diff) {
            return bad("diff", format!("{} is not in 1..={MAX_DIFF}", self.diff));
        }
        if !(1..=MAX_AR_ORDER).contains(&self.ar_order) {
            return bad(
                "ar_order",
                format!("{} is not in 1..={MAX_AR_ORDER}", self.ar_order),
            );
        }
        if !(1..=MAX_MA_ORDER).contains(&self.ma_order) {
            return bad(
                "ma_order",
                format!("{} is not in 1..={MAX_MA_ORDER}", self.ma_order),
            );
        }
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return bad(
                "forgetting",
                format!("{} is not in (0, 1]", self.forgetting),
            );
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad("dt", format!("{} s is not a positive interval", self.dt));
        }
        if let Some(p0) = self.p0 {
            if !(p0.is_finite() && p0 > 0.0) {
                return bad("p0", format!("{p0} is not a positive number"));
            }
        }
        if !(self.warmup_s.is_finite() && self.warmup_s >= 0.0 && self.warmup_s <= MAX_WARMUP_S) {
            return bad(
                "warmup_s",
                format!("{} s is not in [0, {MAX_WARMUP_S}]", self.warmup_s),
            );
        }
        if !(self.tolerance_deg.is_finite() && self.tolerance_deg > 0.0) {
            return bad(
                "tolerance_deg",
                format!("{} is not a positive angle", self.tolerance_deg),
            );
        }
        Ok(())
    }

    /// Warm-up length in samples: round(warmup_s / Δt), at least 1 and never more than
    /// 30 s of data.
    pub fn warmup_samples(&self) -> u64 {
        let n = (self.warmup_s / self.dt).round().max(1.0);
        let cap = (MAX_WARMUP_S / self.dt).floor().max(1.0);
        n.min(cap) as u64
    }
}
