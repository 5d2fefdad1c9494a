//! [`RestartBank`]: the direct model's bank on the last second of samples, which serves
//! after a long gap while the history refills.
//!
//! After more samples are missing than the predicted path is long, the imputed history
//! is no prediction of the sea, so the banks whose regressors reach into the gap cannot
//! serve: the short bank needs its 10 s span of real samples again. Before this bank the
//! safe predictor served those 10 s, and on a narrow-band sea the hold is the worst
//! predictor there is (the moderate sea's roll after a 10 s outage: 1.17° rms at 0.5 s
//! for the 5 s after it, 0.78° for the next 10 s, against 0.022° steady;
//! `examples/outages.rs`). The last second already holds the wave's phase and its rate:
//! a regression on φ's prefix of that span (the constant, the level, the dense
//! differences and the first kernels, 13 regressors at 20 Hz) predicts from one second
//! after the gap.
//!
//! It is learnt like the short bank (its own shared RLS gain, a β per horizon, on every
//! scored origin, forgetting the same) and scored on every origin, so its error
//! statistics are ready when a gap comes. It is never part of the combination: on clean
//! data it changes nothing the model publishes.
//!
//! Allocation-free per sample: every buffer is sized at construction.

use super::ewma::Ewma;
use super::rls::{dot, SharedGain};
use super::stencil::{self, Stencils};
use super::{DirectSpec, MAX_REGRESSORS, MAX_STEPS};

/// The span of its regressors, seconds.
pub const RESTART_SPAN_S: f64 = 1.0;

const RING: usize = MAX_STEPS + 1;

pub struct RestartBank {
    n: usize,
    span: usize,
    rls: SharedGain,
    pub(super) beta: Box<[[f64; MAX_REGRESSORS]; MAX_STEPS]>,
    gain: Box<[[f64; MAX_REGRESSORS]; RING]>,
    pred: Box<[[f64; MAX_STEPS]; RING]>,
    err: Box<[[f64; MAX_STEPS + 1]; RING]>,
    pub(super) var: [Ewma; MAX_STEPS],
    pub(super) rate: [Ewma; MAX_STEPS],
    pub(super) accel: [Ewma; MAX_STEPS],
}

impl RestartBank {
    /// A bank over the first regressors of `spec`'s φ that reach back RESTART_SPAN_S,
    /// its angle errors' means with smoothing `alpha` (the model's), its rate and
    /// acceleration errors' with `sparse_alpha` (the estimator scores those on every few
    /// origins only, the same memory).
    pub fn new(spec: &DirectSpec, alpha: f64, sparse_alpha: f64) -> Self {
        let layout = spec.prefix_layout(RESTART_SPAN_S);
        let n = layout.count();
        let (e, sparse) = (Ewma::new(alpha), Ewma::new(sparse_alpha));
        RestartBank {
            n,
            span: layout.span,
            rls: SharedGain::new(n, spec.forgetting, 1e4),
            beta: Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]),
            gain: Box::new([[0.0; MAX_REGRESSORS]; RING]),
            pred: Box::new([[0.0; MAX_STEPS]; RING]),
            err: Box::new([[0.0; MAX_STEPS + 1]; RING]),
            var: [e; MAX_STEPS],
            rate: [sparse; MAX_STEPS],
            accel: [sparse; MAX_STEPS],
        }
    }

    /// Regressors (a prefix of φ).
    pub fn regressors(&self) -> usize {
        self.n
    }

    /// Samples of history its regressors need.
    pub fn span(&self) -> usize {
        self.span
    }

    /// Records origin `slot`'s predictions of z_{t+h} − z_t, h = 1..=steps, from φ_t
    /// (only its prefix is read).
    pub fn predict(&mut self, slot: usize, phi: &[f64], steps: usize) {
        let n = self.n;
        for h in 0..steps {
            self.pred[slot][h] = dot(&self.beta[h][..n], &phi[..n]);
        }
        self.err[slot][0] = 0.0;
    }

    /// Origin `slot`'s recorded prediction at step h.
    pub fn prediction(&self, slot: usize, h: usize) -> f64 {
        self.pred[slot][h - 1]
    }

    /// The target y = z_{s+h} − z_s of origin `slot` (φ_s = `phi`) has arrived: scores
    /// it and learns β_h. False if the update is not finite.
    pub fn score(&mut self, slot: usize, h: usize, y: f64, phi: &[f64]) -> bool {
        let e = y - self.pred[slot][h - 1];
        self.err[slot][h] = e;
        self.var[h - 1].push(e * e);
        let n = self.n;
        let beta = &mut self.beta[h - 1][..n];
        let r = y - dot(&phi[..n], beta);
        for (b, g) in beta.iter_mut().zip(&self.gain[slot][..n]) {
            *b += g * r;
        }
        r.is_finite() && beta.last().is_some_and(|b| b.is_finite())
    }

    /// Origin `slot`'s RLS gain from φ (the gain its targets will be learnt with).
    pub fn learn(&mut self, slot: usize, phi: &[f64]) -> bool {
        self.rls.update(&phi[..self.n], &mut self.gain[slot])
    }

    /// Origin `slot`'s whole error path has arrived: its rate and acceleration errors at
    /// h = 1..=max.
    pub fn derivative_errors(&mut self, slot: usize, max: usize, stencils: &Stencils) {
        for h in 1..=max {
            let r = stencil::apply_slice(stencils.rate(h), &self.err[slot]);
            let a = stencil::apply_slice(stencils.accel(h), &self.err[slot]);
            self.rate[h - 1].push(r * r);
            self.accel[h - 1].push(a * a);
        }
    }

    pub fn set_forgetting(&mut self, lambda: f64) {
        self.rls.set_forgetting(lambda);
    }

    /// After a failed check: back to P₀, β = 0, no statistics.
    pub fn reset(&mut self) {
        self.rls.reset();
        for b in self.beta.iter_mut() {
            b.fill(0.0);
        }
        self.forget_errors();
    }

    /// Restarts the error statistics (the model's settling, see the estimator).
    pub fn forget_errors(&mut self) {
        for v in self
            .var
            .iter_mut()
            .chain(self.rate.iter_mut())
            .chain(self.accel.iter_mut())
        {
            *v = Ewma::new(v.alpha);
        }
    }
}
