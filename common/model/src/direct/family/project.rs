//! From a spectrum to β: the coefficients over a prefix of φ that a sea with that
//! spectrum's Wiener predictor has (the normal equations E[φφᵀ] β_h = E[φ y_h] evaluated
//! from the spectrum instead of from data).
//!
//! For regressors that are FIR filters f_i of the measured angle y = x + white noise,
//! Cov(f_i∗y, f_j∗y) = ∫ S(ν) Re(F_i(ν) F_j(ν)*) dν + σ² Σ_k f_i[k] f_j[k] and
//! Cov(x_{t+h}, f_i∗y) = ∫ S(ν) Re(e^{iνh·dt} F_i(ν)*) dν, with F_i(ν) = Σ_k f_i[k]
//! e^{−iνk·dt} and S one-sided (r(τ) = ∫₀^∞ S(ν) cos ντ dν). The integrals run over
//! log-spaced cells wide enough for every member of the family: S is integrated over each
//! cell (Simpson) and the regressors' responses taken at its centre, so a narrow peak is
//! not missed while the Gram costs O(n² · cells) with a few hundred cells. The noise term
//! is exact. Everything sized at construction: `project` does not allocate.

use super::cells;
use super::heading::{Drift, Share};
use super::spectrum::Shape;
use crate::direct::regressors::Layout;
use crate::direct::{MAX_REGRESSORS, MAX_SPAN, MAX_STEPS};
use crate::rls::{cholesky, cholesky_solve};
use std::sync::{Mutex, OnceLock};

/// Frequencies where the spectrum is below this fraction of its peak are skipped.
const NEGLIGIBLE: f64 = 1e-9;

#[derive(Clone)]
pub struct Projector {
    layout: Layout,
    /// Regressors 1..n of the prefix (the constant, 0, is set from the mean).
    n: usize,
    steps: usize,
    level: bool,
    /// Cell centres ν_q and edges.
    nu: Vec<f64>,
    edges: Vec<f64>,
    /// F_i(ν_q): re[(i − 1)·Q + q], im[…].
    re: Vec<f64>,
    im: Vec<f64>,
    /// Σ_k f_i[k] f_j[k], (n − 1)².
    noise_gram: Vec<f64>,
    /// f_i[0] (each regressor's weight on the newest sample) and −Σ_k k f_i[k] (its
    /// response to a unit ramp, for a heading's mean turn rate).
    tap0: Vec<f64>,
    ramp: Vec<f64>,
    /// Scratch: a heading's drift power and its share's power per cell.
    drift_power: Vec<f64>,
    share_power: Vec<f64>,
    /// cos / sin(ν_q h dt), h = 1..steps: [(h − 1)·Q + q].
    cos_h: Vec<f64>,
    sin_h: Vec<f64>,
    // scratch
    density: Vec<f64>,
    /// The cells above NEGLIGIBLE: `active[..n_active]` (sized for every cell, so a
    /// projection never grows it, in a clone too).
    active: Vec<usize>,
    n_active: usize,
    gram: Vec<f64>,
    chol: Vec<f64>,
    rhs: Vec<f64>,
    rhs0: Vec<f64>,
    /// Error variance of the last projection's β_h at each horizon, measured target
    /// (its noise included), if the sea is the fitted one.
    expected: [f64; MAX_STEPS],
}

impl Projector {
    /// For the regressors of `layout` (its whole φ), `steps` horizons at interval `dt`.
    /// Built once per process for each (layout, steps, dt) and cloned after that: the
    /// regressors' responses cost ~0.1 s for all of φ (one sin/cos per tap and cell),
    /// and `swellcast skill` or `predict` run a bank on every channel.
    pub fn new(layout: Layout, steps: usize, dt: f64) -> Self {
        type Cache = Mutex<Vec<((Layout, usize, u64), Projector)>>;
        static CACHE: OnceLock<Cache> = OnceLock::new();
        let key = (layout, steps, dt.to_bits());
        let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
        if let Some(p) = cache
            .lock()
            .ok()
            .and_then(|c| c.iter().find(|(k, _)| *k == key).map(|(_, p)| p.clone()))
        {
            return p;
        }
        let p = Self::build(layout, steps, dt);
        // A poisoned lock only loses the cache.
        if let Ok(mut c) = cache.lock() {
            c.push((key, p.clone()));
        }
        p
    }

    fn build(layout: Layout, steps: usize, dt: f64) -> Self {
        let n = layout.count();
        let m = n - 1;
        let edges = if layout.level {
            cells::edges()
        } else {
            cells::edges_from(cells::NU_MIN_HEADING)
        };
        let nu: Vec<f64> = edges.windows(2).map(cells::centre).collect();
        let q = nu.len();
        let (mut re, mut im) = (vec![0.0; m * q], vec![0.0; m * q]);
        let mut taps = vec![vec![0.0; MAX_SPAN]; m];
        for (i, t) in taps.iter_mut().enumerate() {
            layout.taps(i + 1, t);
        }
        for (i, t) in taps.iter().enumerate() {
            let nz: Vec<(f64, f64)> = t
                .iter()
                .enumerate()
                .filter(|(_, v)| **v != 0.0)
                .map(|(k, v)| (k as f64 * dt, *v))
                .collect();
            for (qi, w) in nu.iter().enumerate() {
                let (mut a, mut b) = (0.0, 0.0);
                for (lag, v) in &nz {
                    let (s, c) = (w * lag).sin_cos();
                    a += v * c;
                    b -= v * s;
                }
                re[i * q + qi] = a;
                im[i * q + qi] = b;
            }
        }
        let tap0: Vec<f64> = taps.iter().map(|t| t[0]).collect();
        let ramp: Vec<f64> = taps
            .iter()
            .map(|t| -t.iter().enumerate().map(|(k, v)| k as f64 * v).sum::<f64>())
            .collect();
        let mut noise_gram = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                noise_gram[i * m + j] = taps[i].iter().zip(&taps[j]).map(|(a, b)| a * b).sum();
            }
        }
        let (mut cos_h, mut sin_h) = (vec![0.0; steps * q], vec![0.0; steps * q]);
        for h in 1..=steps {
            for (qi, w) in nu.iter().enumerate() {
                let (s, c) = (w * h as f64 * dt).sin_cos();
                cos_h[(h - 1) * q + qi] = c;
                sin_h[(h - 1) * q + qi] = s;
            }
        }
        Projector {
            layout,
            n,
            steps,
            level: layout.level,
            nu,
            edges,
            re,
            im,
            noise_gram,
            tap0,
            ramp,
            drift_power: vec![0.0; q],
            share_power: vec![0.0; q],
            cos_h,
            sin_h,
            density: vec![0.0; q],
            active: vec![0; q],
            n_active: 0,
            gram: vec![0.0; m * m],
            chol: vec![0.0; m * m],
            rhs: vec![0.0; m * steps],
            rhs0: vec![0.0; m],
            expected: [f64::NAN; MAX_STEPS],
        }
    }

    /// Variance of `shape` at unit scale over the cells (∫ S dω); its power per cell is
    /// left in `density`.
    pub fn shape_variance(&mut self, shape: &Shape) -> f64 {
        cells::integrate(shape, &self.edges, &mut self.density);
        self.density.iter().sum()
    }

    /// Regressors the projection fills (the layout's whole φ).
    pub fn regressors(&self) -> usize {
        self.n
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The error variance the last projected β_h (h = 1..steps) would have on the
    /// measured target z_{t+h} − z_t if the sea were the fitted one: Var x + Var μ̂ −
    /// αᵀc_h (the Wiener error of the prefix) plus the target's own noise. What the
    /// estimator holds the family bank's errors against to see a change of sea state
    /// that its own detector missed.
    pub fn expected_error_var(&self, h: usize) -> f64 {
        self.expected[h - 1]
    }

    /// β_h over φ (h = 1..steps into `beta[h − 1]`) of the sea `scale² · shape` seen
    /// with white noise of variance `noise_var` around the mean `mean`, itself uncertain
    /// by `mean_var`. False (β untouched) if the normal equations are not positive
    /// definite or φ has no level (a heading: [`Projector::project_heading`]).
    pub fn project(
        &mut self,
        shape: &Shape,
        scale2: f64,
        noise_var: f64,
        mean: f64,
        mean_var: f64,
        beta: &mut [[f64; MAX_REGRESSORS]; MAX_STEPS],
    ) -> bool {
        if !self.level || self.n < 2 {
            return false;
        }
        self.project_level(shape, scale2, noise_var, mean, mean_var, beta)
    }

    fn project_level(
        &mut self,
        shape: &Shape,
        scale2: f64,
        noise_var: f64,
        mean: f64,
        mean_var: f64,
        beta: &mut [[f64; MAX_REGRESSORS]; MAX_STEPS],
    ) -> bool {
        let q = self.nu.len();
        let m = self.n - 1;
        cells::integrate(shape, &self.edges, &mut self.density);
        let (mut peak, mut total) = (0.0f64, 0.0);
        for (d, e) in self.density.iter_mut().zip(self.edges.windows(2)) {
            *d *= scale2;
            total += *d;
            peak = peak.max(*d / (e[1] - e[0]));
        }
        // A noise-free record would leave the normal equations singular: at least a
        // 1e-9 relative noise floor.
        let noise_var = noise_var.max(1e-9 * total);
        self.n_active = 0;
        for (k, (d, e)) in self.density.iter().zip(self.edges.windows(2)).enumerate() {
            if *d > NEGLIGIBLE * peak * (e[1] - e[0]) {
                self.active[self.n_active] = k;
                self.n_active += 1;
            }
        }
        self.spectral_gram(noise_var);
        // The mean's error is an offset common to the level (regressor 1, the only one
        // with a DC gain) and to every target. Why it must be in the normal equations:
        // the family has no power at 0 Hz, so the known-mean predictor's DC gain is free
        // and runs to −60 (roll 1 s); a GLS mean 5·10⁻⁴° off then costs 0.03°, and the
        // predictor measured 1.19× the limit instead of 1.09× in the adaptation harness.
        self.gram[0] += mean_var.max(0.0);
        if !self.factor() {
            return false;
        }
        for (h, b) in beta.iter_mut().enumerate().take(self.steps) {
            let (c, s) = (
                &self.cos_h[h * q..(h + 1) * q],
                &self.sin_h[h * q..(h + 1) * q],
            );
            let rhs = &mut self.rhs[h * m..(h + 1) * m];
            for (i, r) in rhs.iter_mut().enumerate() {
                let (ri, ii) = (&self.re[i * q..(i + 1) * q], &self.im[i * q..(i + 1) * q]);
                let mut acc = 0.0;
                for &k in &self.active[..self.n_active] {
                    acc += self.density[k] * (c[k] * ri[k] + s[k] * ii[k]);
                }
                *r = acc;
            }
            rhs[0] += mean_var.max(0.0);
            self.rhs0.copy_from_slice(rhs);
            cholesky_solve(&self.chol, rhs, m);
            let explained: f64 = self.rhs0.iter().zip(rhs.iter()).map(|(c, a)| c * a).sum();
            self.expected[h] = (total + mean_var.max(0.0) - explained).max(0.0) + noise_var;
            // α predicts x_{t+h} − μ from f∗(y − μ); β predicts z_{t+h} − z_t from φ, whose
            // level is z_t itself: β_level = α_level − 1 and the constant carries the mean.
            b.fill(0.0);
            for (bi, a) in b[1..self.n].iter_mut().zip(rhs.iter()) {
                *bi = *a;
            }
            b[0] = mean * (1.0 - rhs[0]);
            b[1] -= 1.0;
        }
        true
    }

    /// The Gram of regressors 1..n over the active cells' power (`density`) plus the
    /// white noise's exact term, into `gram` (symmetric, (n − 1)²).
    fn spectral_gram(&mut self, noise_var: f64) {
        let (q, m) = (self.nu.len(), self.n - 1);
        for i in 0..m {
            for j in 0..=i {
                let (ri, ii, rj, ij) = (
                    &self.re[i * q..(i + 1) * q],
                    &self.im[i * q..(i + 1) * q],
                    &self.re[j * q..(j + 1) * q],
                    &self.im[j * q..(j + 1) * q],
                );
                let mut s = 0.0;
                for &k in &self.active[..self.n_active] {
                    s += self.density[k] * (ri[k] * rj[k] + ii[k] * ij[k]);
                }
                let g = s + noise_var * self.noise_gram[i * m + j];
                self.gram[i * m + j] = g;
                self.gram[j * m + i] = g;
            }
        }
    }

    /// Adds a little ridge to `gram` (the dense differences are nearly collinear on a
    /// smooth sea) and factors it into `chol`; false if not positive definite.
    fn factor(&mut self) -> bool {
        let m = self.n - 1;
        let ridge = 1e-12 * (0..m).map(|i| self.gram[i * m + i]).sum::<f64>() / m as f64;
        for i in 0..m {
            self.gram[i * m + i] += ridge;
        }
        cholesky(&self.gram, &mut self.chol, m)
    }

    /// β_h of a heading (φ without a level; every regressor a difference, Σ_k f_i[k] =
    /// 0) for the member `scale2 · (shape/Var shape + κ shape₂/Var shape₂ + ρ S_u/ω²)`
    /// ([`super::heading`]; κ = 0 without a share) with
    /// white noise `noise_var`, mean turn rate `rate` per sample, uncertain by `rate_var`.
    /// The target z_{t+h} − z_t is itself a difference: its cross-covariance with φ_i is
    /// ∫ S Re((e^{iνh·dt} − 1) F_i*) dν − σ² f_i[0]. The rate's error δ moves φ_i by
    /// g_i δ (g the ramp response) and the target by h δ: with α the weights on φ, the
    /// constant is (h − αᵀg)·rate and the normal equations gain Var(rate)·(g gᵀ, h g)
    /// (as a level channel's mean error enters through its level). False (β untouched)
    /// if φ has a level or the normal equations are not positive definite.
    #[allow(clippy::too_many_arguments)]
    pub fn project_heading(
        &mut self,
        shape: &Shape,
        share: Option<Share>,
        scale2: f64,
        drift: Drift,
        noise_var: f64,
        rate: f64,
        rate_var: f64,
        beta: &mut [[f64; MAX_REGRESSORS]; MAX_STEPS],
    ) -> bool {
        if self.level || self.n < 2 {
            return false;
        }
        let q = self.nu.len();
        let m = self.n - 1;
        let vx = self.shape_variance(shape);
        if !(vx.is_finite() && vx > 0.0) {
            return false;
        }
        if let Some(share) = share {
            cells::integrate(&share.shape, &self.edges, &mut self.share_power);
            let v2: f64 = self.share_power.iter().sum();
            if !(v2.is_finite() && v2 > 0.0) {
                return false;
            }
            let k2 = share.ratio * vx / v2;
            for (d, p) in self.density.iter_mut().zip(&self.share_power) {
                *d += k2 * p;
            }
        }
        let f = |w: f64| Drift::rate_density(drift.alpha, w) / (w * w);
        let (mut peak_x, mut peak_u) = (0.0f64, 0.0f64);
        for ((d, u), e) in self
            .density
            .iter_mut()
            .zip(self.drift_power.iter_mut())
            .zip(self.edges.windows(2))
        {
            let width = e[1] - e[0];
            *d *= scale2 / vx;
            *u = scale2 * drift.ratio * width * (f(e[0]) + 4.0 * f(cells::centre(e)) + f(e[1]))
                / 6.0;
            peak_x = peak_x.max(*d / width);
            peak_u = peak_u.max(*u / width);
        }
        self.n_active = 0;
        for (k, e) in self.edges.windows(2).enumerate() {
            let width = e[1] - e[0];
            if self.density[k] > NEGLIGIBLE * peak_x * width
                || self.drift_power[k] > NEGLIGIBLE * peak_u * width
            {
                self.active[self.n_active] = k;
                self.n_active += 1;
            }
        }
        for (d, u) in self.density.iter_mut().zip(&self.drift_power) {
            *d += u;
        }
        let noise_var = noise_var.max(1e-9 * scale2);
        let rate_var = rate_var.max(0.0);
        self.spectral_gram(noise_var);
        for i in 0..m {
            for j in 0..=i {
                let g = self.gram[i * m + j] + rate_var * self.ramp[i] * self.ramp[j];
                self.gram[i * m + j] = g;
                self.gram[j * m + i] = g;
            }
        }
        if !self.factor() {
            return false;
        }
        for (h, b) in beta.iter_mut().enumerate().take(self.steps) {
            let hs = (h + 1) as f64;
            let (c, s) = (
                &self.cos_h[h * q..(h + 1) * q],
                &self.sin_h[h * q..(h + 1) * q],
            );
            let mut target_var = 2.0 * noise_var + hs * hs * rate_var;
            for &k in &self.active[..self.n_active] {
                target_var += self.density[k] * 2.0 * (1.0 - c[k]);
            }
            let rhs = &mut self.rhs[h * m..(h + 1) * m];
            for (i, r) in rhs.iter_mut().enumerate() {
                let (ri, ii) = (&self.re[i * q..(i + 1) * q], &self.im[i * q..(i + 1) * q]);
                let mut acc = 0.0;
                for &k in &self.active[..self.n_active] {
                    acc += self.density[k] * ((c[k] - 1.0) * ri[k] + s[k] * ii[k]);
                }
                *r = acc - noise_var * self.tap0[i] + rate_var * hs * self.ramp[i];
            }
            self.rhs0.copy_from_slice(rhs);
            cholesky_solve(&self.chol, rhs, m);
            let explained: f64 = self.rhs0.iter().zip(rhs.iter()).map(|(c, a)| c * a).sum();
            self.expected[h] = (target_var - explained).max(noise_var);
            b.fill(0.0);
            for (bi, a) in b[1..self.n].iter_mut().zip(rhs.iter()) {
                *bi = *a;
            }
            let gain: f64 = rhs.iter().zip(&self.ramp).map(|(a, g)| a * g).sum();
            b[0] = (hs - gain) * rate;
        }
        true
    }
}
