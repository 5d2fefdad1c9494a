//! One channel's forecaster (the pipeline's predictor): the one-step filter (eq. 19),
//! the forecasts ẑ_K(l) (12, 13), rate and acceleration from the eventual polynomial
//! (14, 15), V(l) from the ψ weights (16, 17) and the limits (18). Allocation-free.
//!
//! **Horizons.** A horizon of h seconds is l = round(h / Δt) samples ahead (ties away
//! from zero); it must be at least one sample (h ≥ Δt/2) and at most
//! [`MAX_HORIZON_STEPS`]. The `horizon_s` reported is the requested h.
//!
//! **Rate and acceleration** are the derivatives of the eventual polynomial (14) at l:
//! rate = (b1 + 2 b2 l)/Δt, accel = 2 b2/Δt². For p = 3 this is the paper's reading of
//! b1, b2; for p = 2 the forecast is eventually a straight line (accel = 0) and for p = 1
//! a constant (rate = accel = 0): the model forecasts no curvature then, and says so.

use crate::diff::{diff_coefficients, wrap_360, Unwrapper};
use crate::error::ModelError;
use crate::invert::{is_invertible, repair_invertibility, Repair};
use crate::params::{ModelParams, ParamFlags};
use crate::poly::{forecast_path, polynomial_first_node, EventualPolynomial};
use crate::psi::PsiRecursion;
use crate::quantile::{two_sided_z, Z50, Z95};
use crate::spec::ModelSpec;
use crate::{MAX_HORIZONS, MAX_MA_ORDER};

/// An innovation â_K larger than this (degrees) cannot come from attitude data: the
/// one-step filter is restarted (â history cleared) and the event counted.
pub const INNOVATION_LIMIT_DEG: f64 = 1e6;

/// Longest horizon in samples: V(l) costs O(l) per sample, so it is bounded.
pub const MAX_HORIZON_STEPS: usize = 100_000;

/// l = round(h / Δt); an error unless 1 ≤ l ≤ [`MAX_HORIZON_STEPS`].
pub fn horizon_steps(horizon_s: f64, dt: f64) -> Result<usize, ModelError> {
    let err = |msg: String| Err(ModelError::Horizon { horizon_s, msg });
    if !(horizon_s.is_finite() && horizon_s > 0.0) {
        return err("must be a positive number of seconds".into());
    }
    if !(dt.is_finite() && dt > 0.0) {
        return err(format!("sampling interval {dt} s is not positive"));
    }
    let l = (horizon_s / dt).round();
    if l < 1.0 {
        return err(format!("is less than half a sample (Δt = {dt} s)"));
    }
    if l > MAX_HORIZON_STEPS as f64 {
        return err(format!("is more than {MAX_HORIZON_STEPS} samples"));
    }
    Ok(l as usize)
}

/// The prediction of one horizon at one sample, in the channel's units (degrees).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Prediction {
    /// The requested horizon h (the forecast is for l = round(h/Δt) samples ahead).
    pub horizon_s: f64,
    /// ẑ_K(l); wrapped into [0, 360) on circular channels.
    pub angle: f64,
    /// Rate at K + l, °/s.
    pub rate: f64,
    /// Acceleration at K + l, °/s².
    pub accel: f64,
    /// √V(l) (eq. 17).
    pub sd: f64,
    /// Eq. (18) at 95 % and 50 %: angle ∓ λ·sd, not wrapped (lo ≤ angle ≤ hi always;
    /// on circular channels lo may be < 0 or hi ≥ 360).
    pub lo95: f64,
    pub hi95: f64,
    pub lo50: f64,
    pub hi50: f64,
    /// [`ParamFlags`] of the parameters used, plus the forecaster's own events.
    pub flags: u32,
}

impl Prediction {
    /// Eq. (18) at any two-sided `level` ∈ (0, 1): (angle − λ sd, angle + λ sd).
    pub fn limits(&self, level: f64) -> (f64, f64) {
        let z = two_sided_z(level);
        (self.angle - z * self.sd, self.angle + z * self.sd)
    }
}

/// Events the forecaster survived.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ForecasterCounters {
    /// Non-finite samples rejected (previous predictions repeated, flagged REJECTED).
    pub rejected: u64,
    /// Non-finite forecasts: the filter's innovations were cleared and θ = 0 used.
    pub resets: u64,
    /// Samples whose θ (as received) was not invertible and was repaired here.
    pub repairs: u64,
}

/// Longest forecast path computed by recursion: max(p, q).
const PATH_MAX: usize = if MAX_MA_ORDER > 3 { MAX_MA_ORDER } else { 3 };

/// The forecaster of one channel.
#[derive(Debug, Clone)]
pub struct Forecaster {
    p: usize,
    dt: f64,
    circular: bool,
    unwrap: Unwrapper,
    n: usize,
    horizons_s: [f64; MAX_HORIZONS],
    steps: [usize; MAX_HORIZONS],
    /// Horizon indices sorted by steps, for the single pass over the ψ weights.
    by_steps: [usize; MAX_HORIZONS],
    max_steps: usize,
    /// z_K, z_{K−1}, z_{K−2} (unwrapped).
    z: [f64; 3],
    /// â_K, â_{K−1}, … (eq. 12).
    a: [f64; MAX_MA_ORDER],
    /// ẑ_{K}(1), the next sample's one-step forecast; `None` before the first sample.
    one_step: Option<f64>,
    last: [Prediction; MAX_HORIZONS],
    /// The last non-invertible θ received and its repair, so a θ that stays bad costs
    /// one root finding, not one per sample.
    bad_theta: [f64; MAX_MA_ORDER],
    fixed_theta: [f64; MAX_MA_ORDER],
    fixed_zeroed: bool,
    counters: ForecasterCounters,
}

impl Forecaster {
    pub fn new(spec: &ModelSpec, horizons_s: &[f64]) -> Result<Self, ModelError> {
        spec.validate()?;
        if horizons_s.len() > MAX_HORIZONS {
            return Err(ModelError::TooManyHorizons(horizons_s.len()));
        }
        let mut f = Forecaster {
            p: spec.diff,
            dt: spec.dt,
            circular: spec.circular,
            unwrap: Unwrapper::new(spec.circular),
            n: horizons_s.len(),
            horizons_s: [0.0; MAX_HORIZONS],
            steps: [0; MAX_HORIZONS],
            by_steps: [0; MAX_HORIZONS],
            max_steps: 0,
            z: [0.0; 3],
            a: [0.0; MAX_MA_ORDER],
            one_step: None,
            last: [Prediction::default(); MAX_HORIZONS],
            bad_theta: [f64::NAN; MAX_MA_ORDER],
            fixed_theta: [0.0; MAX_MA_ORDER],
            fixed_zeroed: false,
            counters: ForecasterCounters::default(),
        };
        for (i, &h) in horizons_s.iter().enumerate() {
            f.horizons_s[i] = h;
            f.steps[i] = horizon_steps(h, spec.dt)?;
            f.by_steps[i] = i;
            f.last[i].horizon_s = h;
            f.last[i].flags = ParamFlags::WARMING_UP;
        }
        let steps = f.steps;
        f.by_steps[..f.n].sort_by_key(|&i| steps[i]);
        f.max_steps = f.steps[..f.n].iter().copied().max().unwrap_or(0);
        Ok(f)
    }

    /// l per horizon, in the order given.
    pub fn horizon_steps(&self) -> &[usize] {
        &self.steps[..self.n]
    }

    /// ẑ_K(1) of the last accepted sample (unwrapped), NaN before any.
    pub fn one_step(&self) -> f64 {
        self.one_step.unwrap_or(f64::NAN)
    }

    pub fn counters(&self) -> ForecasterCounters {
        self.counters
    }

    /// Takes sample K and predicts K + l for every horizon from samples ≤ K, using
    /// `params` (the estimate through K − 1). Fills `out[..min(out.len(), horizons)]`.
    /// A non-finite sample is rejected: the previous predictions are repeated with the
    /// REJECTED flag and nothing else changes.
    pub fn step(&mut self, z_deg: f64, params: &ModelParams, out: &mut [Prediction]) {
        let n = self.n.min(out.len());
        if !z_deg.is_finite() {
            self.counters.rejected += 1;
            tracing::warn!(
                rejected = self.counters.rejected,
                "forecaster: non-finite sample {z_deg} rejected"
            );
            for (o, l) in out[..n].iter_mut().zip(&self.last) {
                *o = *l;
                o.flags |= ParamFlags::REJECTED;
            }
            return;
        }
        let z = self.unwrap.unwrap(z_deg);
        // Eq. (12): â_K = z_K − ẑ_{K−1}(1); before the first sample the past is z_0.
        let mut a_k = match self.one_step {
            Some(f) => z - f,
            None => {
                self.z = [z; 3];
                0.0
            }
        };
        let mut restarted = false;
        if !a_k.is_finite() || a_k.abs() > INNOVATION_LIMIT_DEG {
            // A corrupted sample (or its aftermath): through a filter whose slowest mode
            // decays as 0.999ᵏ it would spoil forecasts for ~10⁵ samples. Restart it.
            self.counters.resets += 1;
            tracing::warn!(
                resets = self.counters.resets,
                "forecaster: innovation {a_k:e}° beyond {INNOVATION_LIMIT_DEG:e}°, filter restarted"
            );
            self.a.fill(0.0);
            a_k = 0.0;
            restarted = true;
        }
        self.z = [z, self.z[0], self.z[1]];
        self.a.copy_within(0..MAX_MA_ORDER - 1, 1);
        self.a[0] = a_k;

        let mut flags = params.flags;
        if restarted {
            flags |= ParamFlags::RESET;
        }
        let mut theta_buf = [0.0; MAX_MA_ORDER];
        let q = params.theta().len();
        theta_buf[..q].copy_from_slice(params.theta());
        let mut sigma_a = params.sigma_a;
        if theta_buf[..q].iter().any(|t| !t.is_finite()) || !sigma_a.is_finite() {
            theta_buf.fill(0.0);
            sigma_a = 0.0;
            flags |= ParamFlags::FALLBACK;
        }
        if !is_invertible(&theta_buf[..q]) {
            // The estimator publishes repaired θ; this guards any other source (fixed
            // parameters, a corrupted message): eq. (19) must never run unstable.
            if theta_buf[..q] != self.bad_theta[..q] {
                self.bad_theta = theta_buf;
                self.fixed_theta = theta_buf;
                self.fixed_zeroed =
                    repair_invertibility(&mut self.fixed_theta[..q]) == Repair::Zeroed;
            }
            if self.fixed_zeroed {
                flags |= ParamFlags::FALLBACK;
            }
            theta_buf = self.fixed_theta;
            self.counters.repairs += 1;
            flags |= ParamFlags::REPAIRED;
        }
        let theta = &theta_buf[..q];

        let len = self.p.max(q);
        let mut path = [0.0; PATH_MAX];
        forecast_path(self.p, &self.z, &self.a, theta, &mut path[..len]);
        if path[..len].iter().any(|v| !v.is_finite()) {
            // Only reachable with absurd inputs (e.g. |z| near f64::MAX): restart the
            // filter instead of letting an infinity into every later innovation.
            self.counters.resets += 1;
            tracing::warn!(
                resets = self.counters.resets,
                "forecaster: non-finite forecast, innovations cleared"
            );
            self.a.fill(0.0);
            self.z = [z; 3];
            forecast_path(self.p, &self.z, &self.a, &[], &mut path[..len]);
            if path[..len].iter().any(|v| !v.is_finite()) {
                path[..len].fill(z); // even the extrapolation overflows: hold z_K
            }
            flags |= ParamFlags::RESET | ParamFlags::FALLBACK;
        }
        self.one_step = Some(path[0]).filter(|v| v.is_finite());

        let n0 = polynomial_first_node(self.p, q);
        let poly = EventualPolynomial::fit(self.p, n0, &path[n0 - 1..n0 - 1 + self.p]);

        // Eq. (17): one pass over ψ_0..ψ_{max l − 1}, reading off Σψ² at each horizon.
        let mut var = [0.0; MAX_HORIZONS];
        let mut psi = PsiRecursion::new(diff_coefficients(self.p), self.p);
        let mut sum = 0.0;
        let mut j = 0;
        for &i in &self.by_steps[..self.n] {
            while j < self.steps[i] {
                let w = psi.next_weight(theta);
                sum += w * w;
                j += 1;
            }
            var[i] = sigma_a * sigma_a * sum;
        }

        let (dt, dt2) = (self.dt, self.dt * self.dt);
        // Indexes five per-horizon arrays in step; an iterator chain would hide that.
        #[allow(clippy::needless_range_loop)]
        for i in 0..self.n {
            let l = self.steps[i];
            let lf = l as f64;
            let raw = if l <= len {
                path[l - 1]
            } else {
                poly.value(lf)
            };
            // Extrapolating an absurd path far out can overflow: hold z_K instead.
            let raw = if raw.is_finite() { raw } else { z };
            let angle = if self.circular { wrap_360(raw) } else { raw };
            // Bounded so that the limits below stay finite.
            let sd = if var[i].is_finite() {
                var[i].sqrt()
            } else {
                f64::MAX / 4.0
            };
            let rate = poly.slope(lf) / dt;
            let accel = poly.curvature() / dt2;
            let pred = Prediction {
                horizon_s: self.horizons_s[i],
                angle,
                rate: if rate.is_finite() { rate } else { 0.0 },
                accel: if accel.is_finite() { accel } else { 0.0 },
                sd,
                lo95: angle - Z95 * sd,
                hi95: angle + Z95 * sd,
                lo50: angle - Z50 * sd,
                hi50: angle + Z50 * sd,
                flags,
            };
            self.last[i] = pred;
        }
        out[..n].copy_from_slice(&self.last[..n]);
    }
}
