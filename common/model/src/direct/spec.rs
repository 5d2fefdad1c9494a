//! [`DirectSpec`]: the knobs of the direct model, checked once so the per-sample paths
//! never meet a bad value.

use super::{MAX_REGRESSORS, MAX_SPAN, MAX_STEPS};

/// A spec field outside its accepted range.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectSpecError {
    pub field: &'static str,
    pub msg: String,
}

impl std::fmt::Display for DirectSpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "direct model: {}: {}", self.field, self.msg)
    }
}

impl std::error::Error for DirectSpecError {}

/// Configuration of one channel's direct model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectSpec {
    /// Sampling interval Δt in seconds.
    pub dt: f64,
    /// Circular channel (yaw/heading): unwrapped, differences only, wrapped on output.
    pub circular: bool,
    /// Whole-sample horizons estimated: 1..=steps (max reported horizon + 2·max stencil).
    pub steps: usize,
    /// Half-width w (steps) of the local quartic fit across horizons that gives the
    /// rate ([`super::stencil`]).
    pub rate_window: usize,
    /// Half-width of the fit for the acceleration (wider: see there).
    pub accel_window: usize,
    /// Dense differences z_t − z_{t−k}, k = 1..dense−1.
    pub dense: usize,
    /// First knot (lag, samples) of the spline kernels ([`super::regressors`]).
    pub knot_start: usize,
    /// First knot spacing, samples.
    pub knot_first: usize,
    /// Growth factor of the knot spacing.
    pub knot_growth: f64,
    /// Longest knot interval of φ, samples: a longer interval of the geometric spacing
    /// is split evenly (the family bank's projections gain the resolution; the learnt
    /// long bank keeps the unsplit knots, [`super::coarsen`]). `usize::MAX`: no split.
    pub knot_cap: usize,
    /// How far back the kernels reach, seconds.
    pub span_s: f64,
    /// Span of the short bank (a prefix of the regressors), seconds; equal to `span_s`
    /// to run one bank only.
    pub short_span_s: f64,
    /// RLS forgetting factor λ (time constant Δt/(1−λ)).
    pub forgetting: f64,
    /// Time constant of the residual-variance averages, seconds.
    pub residual_tau_s: f64,
    /// Warm-up: predictions are flagged WARMING_UP for this long, seconds.
    pub warmup_s: f64,
    /// Tolerance (degrees) for the reliability horizon: the longest horizon whose 95 %
    /// half-width stays below it.
    pub tolerance_deg: f64,
    /// Window (seconds) of the rate of turn that a circular channel's safe predictor
    /// carries forward ([`super::safe`]); 0 for the hold. Level channels always hold.
    pub safe_trend_s: f64,
    /// The family bank's reference record, seconds ([`super::family`]): a level
    /// channel's fits use records of 0.8–2× it (its first fit needs 0.8× of the current
    /// sea), a heading's 1–2×; a heading projects onto φ's prefix of this span. 0 turns
    /// the bank off.
    pub family_s: f64,
}

impl DirectSpec {
    /// The measured default (docs/skill.md) for sampling interval `dt`, reporting
    /// horizons up to `max_horizon_s`.
    pub fn default_for(dt: f64, circular: bool, max_horizon_s: f64) -> Self {
        let rate_window = 8usize;
        let accel_window = 16usize;
        let h = if dt > 0.0 && max_horizon_s.is_finite() {
            (max_horizon_s / dt).round().max(1.0) as usize
        } else {
            1
        };
        let mut spec = DirectSpec {
            dt,
            circular,
            steps: 0,
            rate_window,
            accel_window,
            dense: 8,
            knot_start: 5,
            knot_first: 2,
            knot_growth: 1.1,
            knot_cap: 80,
            span_s: 100.0,
            short_span_s: 10.0,
            forgetting: 0.9998,
            residual_tau_s: 20.0,
            warmup_s: 30.0,
            tolerance_deg: crate::DEFAULT_TOLERANCE_DEG,
            safe_trend_s: 1.0,
            family_s: 50.0,
        };
        spec.steps = spec.steps_for(h);
        spec
    }

    /// [`Self::default_for`] reporting `horizons_s` (any order): what `swellcast predict`
    /// and the pipeline both build, so their predictions agree bit for bit.
    pub fn default_for_horizons(dt: f64, circular: bool, horizons_s: &[f64]) -> Self {
        let max_h = horizons_s.iter().cloned().fold(0.0, f64::max);
        Self::default_for(dt, circular, max_h)
    }

    /// The steps to estimate for reported horizons up to `max_h` steps: the windows'
    /// reach beyond it, and at least one whole window (shifted forward near the origin).
    pub fn steps_for(&self, max_h: usize) -> usize {
        let w = self.rate_window.max(self.accel_window);
        (max_h + self.reach()).max(2 * w + 1).min(MAX_STEPS)
    }

    /// Steps beyond the longest reported horizon that the stencils need.
    pub fn reach(&self) -> usize {
        super::stencil::reach(self.rate_window.max(self.accel_window))
    }

    /// Regressors of the short bank: those of the layout cut at `short_span_s` (a prefix
    /// of the full layout's, which continues the same knots further).
    pub fn short_regressors(&self) -> usize {
        self.short_layout().count()
    }

    /// Samples of history the short bank needs (its deepest lag + 1).
    pub fn short_span_samples(&self) -> usize {
        self.short_layout().span
    }

    fn short_layout(&self) -> super::regressors::Layout {
        self.prefix_layout(self.short_span_s)
    }

    /// The spec of the learnt long bank's regressors: φ's without the split of its
    /// long knot intervals ([`super::coarsen`]).
    pub fn learnt(&self) -> Self {
        DirectSpec {
            knot_cap: usize::MAX,
            ..*self
        }
    }

    /// The layout of φ's prefix that spans at most `span_s` (the same knots, cut there).
    pub fn prefix_layout(&self, span_s: f64) -> super::regressors::Layout {
        let mut prefix = *self;
        prefix.span_s = span_s.min(self.span_s);
        super::regressors::Layout::new(&prefix)
    }

    /// Span of the regressors in samples.
    pub fn span_samples(&self) -> usize {
        ((self.span_s / self.dt).round() as usize).clamp(self.dense, MAX_SPAN - 1)
    }

    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<(), DirectSpecError> {
        let bad = |field: &'static str, msg: String| Err(DirectSpecError { field, msg });
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad("dt", format!("{} s is not a positive interval", self.dt));
        }
        if !(2..=MAX_STEPS).contains(&self.steps) {
            return bad("steps", format!("{} is not in 2..={MAX_STEPS}", self.steps));
        }
        for (field, k) in [
            ("rate_window", self.rate_window),
            ("accel_window", self.accel_window),
        ] {
            let max = super::stencil::MAX_HALF_WIDTH;
            if !(2..=max).contains(&k) {
                return bad(field, format!("{k} is not in 2..={max}"));
            }
            if 2 * k + 1 > self.steps {
                return bad(field, format!("{k} does not fit in {} steps", self.steps));
            }
        }
        if !(2..=16).contains(&self.dense) {
            return bad("dense", format!("{} is not in 2..=16", self.dense));
        }
        if !(self.knot_growth.is_finite() && self.knot_growth >= 1.0 && self.knot_growth <= 4.0) {
            return bad(
                "knot_growth",
                format!("{} is not in [1, 4]", self.knot_growth),
            );
        }
        if self.knot_first == 0 || self.knot_start == 0 || self.knot_cap == 0 {
            return bad(
                "knot_first",
                "knots must start and be spaced at least 1 lag".into(),
            );
        }
        let needed = super::regressors::Layout::needed(self);
        if needed > MAX_REGRESSORS {
            return bad(
                "knot_cap",
                format!("the knots need {needed} regressors, more than {MAX_REGRESSORS}"),
            );
        }
        if !(self.span_s.is_finite()
            && self.span_s > 0.0
            && self.span_s / self.dt < MAX_SPAN as f64)
        {
            return bad(
                "span_s",
                format!("{} s is not in (0, {} samples)", self.span_s, MAX_SPAN),
            );
        }
        if !(self.forgetting > 0.9 && self.forgetting <= 1.0) {
            return bad(
                "forgetting",
                format!("{} is not in (0.9, 1]", self.forgetting),
            );
        }
        if !(self.residual_tau_s.is_finite() && self.residual_tau_s > self.dt) {
            return bad(
                "residual_tau_s",
                format!("{} s is not longer than Δt", self.residual_tau_s),
            );
        }
        if !(self.warmup_s.is_finite() && (0.0..=60.0).contains(&self.warmup_s)) {
            return bad("warmup_s", format!("{} s is not in [0, 60]", self.warmup_s));
        }
        if !(self.tolerance_deg.is_finite() && self.tolerance_deg > 0.0) {
            return bad(
                "tolerance_deg",
                format!("{} is not positive", self.tolerance_deg),
            );
        }
        if !(self.short_span_s.is_finite() && self.short_span_s > 0.0) {
            return bad(
                "short_span_s",
                format!("{} s is not a positive span", self.short_span_s),
            );
        }
        let max_trend = super::safe::MAX_TREND as f64 * self.dt;
        if !(self.safe_trend_s.is_finite() && (0.0..=max_trend).contains(&self.safe_trend_s)) {
            return bad(
                "safe_trend_s",
                format!("{} s is not in [0, {max_trend}]", self.safe_trend_s),
            );
        }
        let max_family = (MAX_SPAN - 1) as f64 * self.dt;
        if !(self.family_s == 0.0
            || (self.family_s.is_finite() && (10.0..=max_family).contains(&self.family_s)))
        {
            return bad(
                "family_s",
                format!(
                    "{} s is neither 0 (off) nor in [10, {max_family}]",
                    self.family_s
                ),
            );
        }
        let n = super::regressors::Layout::new(self).count();
        if n > MAX_REGRESSORS {
            return bad("span_s", format!("{n} regressors exceed {MAX_REGRESSORS}"));
        }
        Ok(())
    }
}
