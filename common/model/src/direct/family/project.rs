//! From a spectrum to β: the coefficients over a prefix of φ that a sea with that
//! spectrum's Wiener predictor has (the normal equations E[φφᵀ] β_h = E[φ y_h] evaluated
//! from the spectrum instead of from data).
//!
//! For regressors that are FIR filters f_i of the measured angle y = x + white noise,
//! Cov(f_i∗y, f_j∗y) = ∫ S(ν) Re(F_i(ν) F_j(ν)*) dν + σ² Σ_k f_i[k] f_j[k] and
//! Cov(x_{t+h}, f_i∗y) = ∫ S(ν) Re(e^{iνh·dt} F_i(ν)*) dν, with F_i(ν) = Σ_k f_i[k]
//! e^{−iνk·dt} and S one-sided (r(τ) = ∫₀^∞ S(ν) cos ντ dν). The integrals run over a
//! uniform frequency grid wide enough for every member of the family; the noise term is
//! exact. Everything sized at construction: `project` does not allocate.

use super::spectrum::Shape;
use crate::direct::regressors::Layout;
use crate::direct::{MAX_REGRESSORS, MAX_SPAN, MAX_STEPS};
use crate::rls::{cholesky, cholesky_solve};

/// Frequency grid of the integrals (rad/s): the family's members hold their power within
/// it (a JONSWAP tail at 6 rad/s is below 1e-5 of its peak for Tp ≥ 5 s).
const NU_MIN: f64 = 0.02;
const NU_MAX: f64 = 6.0;
/// Grid step: a regressor reaching 50 s back oscillates in ν with period 2π/50 ≈ 0.13
/// rad/s, and the family's narrowest peak (ζ = 0.04 at Tn = 24 s) is ±0.01 rad/s wide.
const NU_STEP: f64 = 0.002;
/// Frequencies where the spectrum is below this fraction of its peak are skipped.
const NEGLIGIBLE: f64 = 1e-9;

pub struct Projector {
    layout: Layout,
    /// Regressors 1..n of the prefix (the constant, 0, is set from the mean).
    n: usize,
    steps: usize,
    level: bool,
    nu: Vec<f64>,
    /// F_i(ν_q): re[(i − 1)·Q + q], im[…].
    re: Vec<f64>,
    im: Vec<f64>,
    /// Σ_k f_i[k] f_j[k], (n − 1)².
    noise_gram: Vec<f64>,
    /// cos / sin(ν_q h dt), h = 1..steps: [(h − 1)·Q + q].
    cos_h: Vec<f64>,
    sin_h: Vec<f64>,
    // scratch
    density: Vec<f64>,
    active: Vec<usize>,
    gram: Vec<f64>,
    chol: Vec<f64>,
    rhs: Vec<f64>,
}

impl Projector {
    /// For the regressors of `layout` (its whole φ), `steps` horizons at interval `dt`.
    pub fn new(layout: Layout, steps: usize, dt: f64) -> Self {
        let n = layout.count();
        let m = n - 1;
        let q = ((NU_MAX - NU_MIN) / NU_STEP).round() as usize + 1;
        let nu: Vec<f64> = (0..q).map(|k| NU_MIN + k as f64 * NU_STEP).collect();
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
            re,
            im,
            noise_gram,
            cos_h,
            sin_h,
            density: vec![0.0; q],
            active: Vec::with_capacity(q),
            gram: vec![0.0; m * m],
            chol: vec![0.0; m * m],
            rhs: vec![0.0; m * steps],
        }
    }

    /// Regressors the projection fills (the layout's whole φ).
    pub fn regressors(&self) -> usize {
        self.n
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// β_h over φ (h = 1..steps into `beta[h − 1]`) of the sea `scale² · shape` seen
    /// with white noise of variance `noise_var` around the mean `mean`. False (β
    /// untouched) if the normal equations are not positive definite or φ has no level
    /// (a heading is not a stationary sea).
    pub fn project(
        &mut self,
        shape: &Shape,
        scale2: f64,
        noise_var: f64,
        mean: f64,
        beta: &mut [[f64; MAX_REGRESSORS]; MAX_STEPS],
    ) -> bool {
        if !self.level || self.n < 2 {
            return false;
        }
        let q = self.nu.len();
        let m = self.n - 1;
        let mut peak = 0.0f64;
        for (d, w) in self.density.iter_mut().zip(&self.nu) {
            *d = scale2 * shape.density(*w) * NU_STEP;
            peak = peak.max(*d);
        }
        self.active.clear();
        for (k, d) in self.density.iter().enumerate() {
            if *d > NEGLIGIBLE * peak {
                self.active.push(k);
            }
        }
        for i in 0..m {
            for j in 0..=i {
                let (ri, ii, rj, ij) = (
                    &self.re[i * q..(i + 1) * q],
                    &self.im[i * q..(i + 1) * q],
                    &self.re[j * q..(j + 1) * q],
                    &self.im[j * q..(j + 1) * q],
                );
                let mut s = 0.0;
                for &k in &self.active {
                    s += self.density[k] * (ri[k] * rj[k] + ii[k] * ij[k]);
                }
                let g = s + noise_var * self.noise_gram[i * m + j];
                self.gram[i * m + j] = g;
                self.gram[j * m + i] = g;
            }
        }
        // A little ridge: the dense differences are nearly collinear on a smooth sea.
        let ridge = 1e-12 * (0..m).map(|i| self.gram[i * m + i]).sum::<f64>() / m as f64;
        for i in 0..m {
            self.gram[i * m + i] += ridge;
        }
        if !cholesky(&self.gram, &mut self.chol, m) {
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
                for &k in &self.active {
                    acc += self.density[k] * (c[k] * ri[k] + s[k] * ii[k]);
                }
                *r = acc;
            }
            cholesky_solve(&self.chol, rhs, m);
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
}
