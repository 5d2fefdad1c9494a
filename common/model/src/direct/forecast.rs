//! [`DirectForecaster`]: the predictor half of the direct model. It keeps its own copy
//! of the regressors (from samples ≤ K) and forms predictions for K + l with parameters
//! estimated through K − 1, as the pipeline's predictor process does.
//!
//! Angle at horizon h: z_K + φ_Kᵀβ_h. Rate and acceleration: derivatives of the local
//! least-squares quartic through that predicted path across horizons
//! ([`super::stencil`]) — the same as regressing the differenced targets. Limits: Gaussian
//! quantiles (1.96, 0.674) of the published out-of-sample sd, as in the paper's
//! eq. (18) but with an honest sd. The reliability horizon is the longest horizon whose
//! 95 % half-width stays within the spec's tolerance at every shorter horizon.

use super::params::{DirectFlags, DirectParams};
use super::regressors::{Layout, Regressors};
use super::rls::dot;
use super::safe::SafePredictor;
use super::stencil::{self, Stencils};
use super::unwrap::{wrap_360, Unwrapper};
use super::{DirectSpec, DirectSpecError, MAX_REGRESSORS, MAX_REPORTED, MAX_STEPS};

pub(crate) const Z95: f64 = 1.959_963_984_540_054;
pub(crate) const Z50: f64 = 0.674_489_750_196_081_7;

/// One horizon's prediction of one channel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DirectPrediction {
    pub horizon_s: f64,
    pub angle: f64,
    pub rate: f64,
    pub accel: f64,
    pub sd: f64,
    pub sd_rate: f64,
    pub sd_accel: f64,
    pub lo95: f64,
    pub hi95: f64,
    pub lo50: f64,
    pub hi50: f64,
    pub flags: u32,
    /// Longest horizon (s) whose 95 % half-width is within tolerance (0: none).
    pub reliable_s: f64,
}

/// The model-independent view (the paper model's [`crate::Prediction`]; the flags use the
/// same bits). The direct model's sd of rate and acceleration and its reliability
/// horizon are not part of it.
impl From<&DirectPrediction> for crate::Prediction {
    fn from(p: &DirectPrediction) -> Self {
        crate::Prediction {
            horizon_s: p.horizon_s,
            angle: p.angle,
            rate: p.rate,
            accel: p.accel,
            sd: p.sd,
            lo95: p.lo95,
            hi95: p.hi95,
            lo50: p.lo50,
            hi50: p.hi50,
            flags: p.flags,
        }
    }
}

pub struct DirectForecaster {
    spec: DirectSpec,
    n: usize,
    unwrap: Unwrapper,
    regs: Regressors,
    steps: [usize; MAX_REPORTED],
    horizons: [f64; MAX_REPORTED],
    count: usize,
    phi: [f64; MAX_REGRESSORS],
    /// The predicted path z_{K+m} − z_K for m = 0..=steps (the safe predictor's under a
    /// fallback).
    path: [f64; MAX_STEPS + 1],
    /// The angle sd of each step (index h − 1) of the last accepted sample's parameters:
    /// what a carried channel adds in quadrature while a part is on its restart bank
    /// ([`crate::carry`]).
    sd_path: [f64; MAX_STEPS],
    safe: SafePredictor,
    rejected: u64,
    /// Samples missing since the last accepted one, and that one (relative to the
    /// regressors' origin): a missing sample is imputed from them and `path`.
    missing: usize,
    last: f64,
    /// Samples accepted since the last long gap, as the estimator counts them (its safe
    /// predictor's slope, [`SafePredictor::slope_recent`]).
    real: usize,
    stencils: Box<Stencils>,
    /// Samples before φ's short-bank prefix is defined (the estimator publishes only that
    /// bank until the long kernels are filled, so the forecaster may predict from then).
    short_span: usize,
}

impl DirectForecaster {
    /// A forecaster reporting `horizons_s` (each rounded to whole samples, 1..=steps −
    /// stencil).
    pub fn new(spec: &DirectSpec, horizons_s: &[f64]) -> Result<Self, DirectSpecError> {
        spec.validate()?;
        let (steps, horizons) = reported_steps(spec, horizons_s)?;
        let layout = Layout::new(spec);
        let f = DirectForecaster {
            spec: *spec,
            n: layout.count(),
            unwrap: Unwrapper::default(),
            regs: Regressors::new(layout),
            steps,
            horizons,
            count: horizons_s.len(),
            phi: [0.0; MAX_REGRESSORS],
            path: [0.0; MAX_STEPS + 1],
            sd_path: [f64::INFINITY; MAX_STEPS],
            safe: SafePredictor::new(spec),
            rejected: 0,
            missing: 0,
            last: 0.0,
            real: usize::MAX,
            stencils: Stencils::for_spec(spec),
            short_span: spec.short_span_samples(),
        };
        Ok(f)
    }

    pub fn horizons(&self) -> &[f64] {
        &self.horizons[..self.count]
    }

    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Fills the predicted path (offsets from z_K) at steps 1..=steps, from the model or
    /// the safe predictor.
    fn fill_path(&mut self, params: &DirectParams, safe: bool) {
        let steps = self.spec.steps;
        if safe {
            let slope = self.safe.slope_recent(&self.regs, self.real);
            for (m, p) in self.path[..=steps].iter_mut().enumerate() {
                *p = m as f64 * slope;
            }
            return;
        }
        self.path[0] = 0.0;
        for m in 1..=steps {
            self.path[m] = dot(&params.beta[m - 1][..self.n], &self.phi[..self.n]);
        }
    }

    /// Takes sample K and writes predictions of K + l into `out[..horizons]`, using
    /// `params` estimated through K − 1. Returns false (out untouched) for a rejected
    /// (non-finite) sample, whose slot of the history then holds its prediction from the
    /// last accepted sample (the path at the steps since, beyond its end its end), as the
    /// estimator imputes it ([`super::DirectEstimator::update`]: why).
    pub fn step(
        &mut self,
        z_deg: f64,
        params: &DirectParams,
        out: &mut [DirectPrediction],
    ) -> bool {
        if !z_deg.is_finite() {
            self.rejected += 1;
            if self.regs.count() > 0 {
                self.missing += 1;
                let v = self.last + self.path[self.missing.min(self.spec.steps)];
                self.regs.push(self.regs.origin() + v);
            }
            return false;
        }
        let z = if self.spec.circular {
            self.unwrap.unwrap(z_deg)
        } else {
            z_deg
        };
        self.regs.push(z);
        if self.missing > self.spec.steps {
            self.real = 0;
        }
        self.real = self.real.saturating_add(1);
        self.missing = 0;
        self.last = self.regs.newest();
        let ready = self.regs.filled(self.short_span) && params.n as usize == self.n;
        if ready {
            self.regs.fill(&mut self.phi);
        }
        let hold = !ready || params.uses_fallback();
        let mut flags = params.flags;
        if !ready {
            flags |= DirectFlags::WARMING_UP;
        }
        let reliable = self.reliable_horizon(params);
        self.fill_path(params, hold);
        self.sd_path = params.sd_angle;
        for (i, o) in out.iter_mut().take(self.count).enumerate() {
            let h = self.steps[i];
            let p0 = self.path[h];
            let rate = stencil::apply_slice(self.stencils.rate(h), &self.path);
            let accel = stencil::apply_slice(self.stencils.accel(h), &self.path);
            let mut angle = z + p0;
            if self.spec.circular {
                angle = wrap_360(angle);
            }
            let sd = params.sd_angle[h - 1];
            *o = DirectPrediction {
                horizon_s: self.horizons[i],
                angle,
                rate,
                accel,
                sd,
                sd_rate: params.sd_rate[h - 1],
                sd_accel: params.sd_accel[h - 1],
                lo95: angle - Z95 * sd,
                hi95: angle + Z95 * sd,
                lo50: angle - Z50 * sd,
                hi50: angle + Z50 * sd,
                flags,
                reliable_s: reliable,
            };
        }
        true
    }

    fn reliable_horizon(&self, params: &DirectParams) -> f64 {
        let max = (params.steps as usize).saturating_sub(self.spec.reach());
        reliable_horizon(
            &params.sd_angle[..max],
            self.spec.tolerance_deg,
            self.spec.dt,
        )
    }

    /// The last accepted sample's predicted path: offsets z_{K+m} − z_K for m =
    /// 0..=steps (the safe predictor's under a fallback or while warming up). A carried
    /// channel adds its carriers' paths to its residual's ([`crate::carry`]).
    pub fn path(&self) -> &[f64] {
        &self.path[..=self.spec.steps]
    }

    /// The angle sd of the last accepted sample's path at steps 1..=steps (index h − 1).
    pub fn sd_path(&self) -> &[f64] {
        &self.sd_path[..self.spec.steps]
    }
}

/// Each reported horizon (1..=MAX_REPORTED of them) as whole samples, which must lie in
/// 1..=steps − reach (the derivative windows' reach); the steps and the horizons as given.
pub(crate) type Reported = ([usize; MAX_REPORTED], [f64; MAX_REPORTED]);

pub(crate) fn reported_steps(
    spec: &DirectSpec,
    horizons_s: &[f64],
) -> Result<Reported, DirectSpecError> {
    if horizons_s.is_empty() || horizons_s.len() > MAX_REPORTED {
        return Err(DirectSpecError {
            field: "horizons",
            msg: format!("{} horizons, need 1..={MAX_REPORTED}", horizons_s.len()),
        });
    }
    let (mut steps, mut horizons) = ([0; MAX_REPORTED], [0.0; MAX_REPORTED]);
    let max = spec.steps - spec.reach();
    for (i, &h) in horizons_s.iter().enumerate() {
        let l = (h / spec.dt).round();
        if !(h.is_finite() && l >= 1.0 && l as usize <= max) {
            return Err(DirectSpecError {
                field: "horizons",
                msg: format!("{h} s is not 1..={max} samples of {} s", spec.dt),
            });
        }
        steps[i] = l as usize;
        horizons[i] = h;
    }
    Ok((steps, horizons))
}

/// The longest horizon (s) whose 95 % half-width is within `tolerance_deg` at it and at
/// every shorter step; `sd_angle[h − 1]` is step h's sd.
pub(crate) fn reliable_horizon(sd_angle: &[f64], tolerance_deg: f64, dt: f64) -> f64 {
    let best = sd_angle
        .iter()
        .take_while(|&&sd| Z95 * sd <= tolerance_deg)
        .count();
    best as f64 * dt
}
