//! Recursive least squares for the AR(M) model on W (§3, eqs. 4, 5), with an optional
//! forgetting factor and the numerical guards a 24/7 estimator needs.
//!
//! With ω_N = (W_{N−1}, …, W_{N−M})ᵀ and forgetting λ ∈ (0, 1] (λ = 1 is the paper):
//!   u = P_{N−1} ω_N,  g_N = u / (λ + ω_Nᵀ u)                          (5)
//!   α⁽ᴺ⁾ = α⁽ᴺ⁻¹⁾ + g_N (W_N − ω_Nᵀ α⁽ᴺ⁻¹⁾)                           (4)
//!   P_N = (P_{N−1} − u uᵀ / (λ + ω_Nᵀ u)) / λ
//! starting from α = 0 and P = r²I. Written as u uᵀ, the P update is symmetric by
//! construction: only the upper triangle is computed and mirrored.
//!
//! **The prior r².** P = r²I acts as a ridge penalty |α|²/r² on the least-squares cost
//! (3), so "large r" is relative to the scale of W (third differences of degrees at
//! 20 Hz are ~1e-4°). Unless overridden, r² = [`P0_RELATIVE`] / mean(ω²) of the first
//! non-zero regressor vector: the penalty is then 1e-12 of one sample's information.
//!
//! **Cancellation-free start.** With a large r² the first covariance-form updates
//! subtract numbers of size r² to leave numbers of size 1/|ω|², and the rounding (≈ ε·r²|ω|²
//! relative) never washes out when λ = 1: with r² = 1e10/mean(ω²) the covariance form
//! misses batch OLS by ~1e-7, with 1e8 it is biased by ~1e-8 (measured on an AR(2) and on
//! a sea-like roll series). So for the first [`INFO_START_FACTOR`]·M updates we run the
//! *same recursion in information form*: R = λR + ωωᵀ (R₀ = I/r²), b = λb + ωW,
//! P = R⁻¹ by Cholesky, α = P b — in exact arithmetic these are exactly eqs. (4)(5) from
//! α = 0, P = r²I, step by step — and only then continue with the covariance form.
//! Measured: RLS = OLS to ~1e-12 after 300–400 samples.
//!
//! **Guards** (each counted in [`ArRls::resets`] and logged with `tracing`): a non-finite
//! W, a non-positive or non-finite denominator, non-finite α or P, |α_j| > [`ALPHA_MAX`],
//! or a non-positive diagonal of P reset α = 0 and P = r²I (r² re-scaled to the current
//! data). With λ < 1 and no excitation, P grows as λ⁻ᴺ ("wind-up"); its trace is capped
//! at M·r² (the prior's size), which never binds when λ = 1 because P only shrinks then.

use crate::error::ModelError;
use crate::MAX_AR_ORDER;

/// r² = P0_RELATIVE / mean(ω²): see the module docs.
pub const P0_RELATIVE: f64 = 1e12;

/// The information-form start lasts INFO_START_FACTOR·M updates (see the module docs).
pub const INFO_START_FACTOR: usize = 2;

/// |α_j| above this is a blow-up (a stationary AR on Δᵖz has |α_j| of order 1–100).
pub const ALPHA_MAX: f64 = 1e6;

/// What one [`ArRls::update`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RlsEvent {
    /// Not yet M lagged values (or only zero regressors so far): α unchanged.
    Filling,
    /// α and P updated.
    Updated,
    /// A guard fired; α = 0, P = r²I.
    Reset,
}

/// RLS estimator of α in W_k = Σ α_j W_{k−j} + a_k. All storage is allocated in
/// [`ArRls::new`]; [`ArRls::update`] does not allocate.
#[derive(Debug, Clone)]
pub struct ArRls {
    m: usize,
    lambda: f64,
    p0_override: Option<f64>,
    p0: f64,
    initialised: bool,
    alpha: Vec<f64>,
    /// P, row-major M×M.
    p: Vec<f64>,
    /// ω: W_{k−1}, …, W_{k−M} (newest first).
    omega: Vec<f64>,
    u: Vec<f64>,
    /// Information form of the start: R (row-major M×M), b, and the Cholesky factor.
    info_r: Vec<f64>,
    info_b: Vec<f64>,
    chol: Vec<f64>,
    /// Updates done since the (re)start; the information form runs while < 2M.
    updates: usize,
    filled: usize,
    resets: u64,
}

impl ArRls {
    pub fn new(order: usize, forgetting: f64, p0: Option<f64>) -> Result<Self, ModelError> {
        let bad = |field, msg: String| Err(ModelError::Spec { field, msg });
        if !(1..=MAX_AR_ORDER).contains(&order) {
            return bad("ar_order", format!("{order} is not in 1..={MAX_AR_ORDER}"));
        }
        if !(forgetting > 0.0 && forgetting <= 1.0) {
            return bad("forgetting", format!("{forgetting} is not in (0, 1]"));
        }
        if let Some(v) = p0 {
            if !(v.is_finite() && v > 0.0) {
                return bad("p0", format!("{v} is not a positive number"));
            }
        }
        Ok(ArRls {
            m: order,
            lambda: forgetting,
            p0_override: p0,
            p0: p0.unwrap_or(1.0),
            initialised: false,
            alpha: vec![0.0; order],
            p: vec![0.0; order * order],
            omega: vec![0.0; order],
            u: vec![0.0; order],
            info_r: vec![0.0; order * order],
            info_b: vec![0.0; order],
            chol: vec![0.0; order * order],
            updates: 0,
            filled: 0,
            resets: 0,
        })
    }

    /// The current estimate α = (α_1, …, α_M).
    pub fn alpha(&self) -> &[f64] {
        &self.alpha
    }

    /// The current P, row-major M×M.
    pub fn p_matrix(&self) -> &[f64] {
        &self.p
    }

    /// The prior r² in use (0 until the first non-zero regressor when scaled to the data).
    pub fn p0(&self) -> f64 {
        if self.initialised {
            self.p0
        } else {
            0.0
        }
    }

    /// How many times a guard reset the estimator.
    pub fn resets(&self) -> u64 {
        self.resets
    }

    /// Feeds W_N: updates α with the regressor of the M previous values, then shifts W_N
    /// into the lag vector.
    pub fn update(&mut self, w: f64) -> RlsEvent {
        if !w.is_finite() {
            self.reset("non-finite W");
            self.filled = 0;
            self.omega.fill(0.0);
            return RlsEvent::Reset;
        }
        let event = if self.filled < self.m || (!self.initialised && !self.try_initialise()) {
            RlsEvent::Filling
        } else if self.updates < INFO_START_FACTOR * self.m {
            self.info_step(w)
        } else {
            self.step(w)
        };
        self.omega.copy_within(0..self.m - 1, 1);
        self.omega[0] = w;
        self.filled = (self.filled + 1).min(self.m);
        event
    }

    fn step(&mut self, w: f64) -> RlsEvent {
        let m = self.m;
        let mut wpw = 0.0;
        let mut pred = 0.0;
        for i in 0..m {
            let row = &self.p[i * m..(i + 1) * m];
            let ui: f64 = row.iter().zip(&self.omega).map(|(a, b)| a * b).sum();
            self.u[i] = ui;
            wpw += self.omega[i] * ui;
            pred += self.omega[i] * self.alpha[i];
        }
        let denom = self.lambda + wpw;
        if !(denom.is_finite() && denom > 0.0) {
            self.reset("non-positive RLS denominator");
            return RlsEvent::Reset;
        }
        let e = w - pred;
        let inv_lambda = 1.0 / self.lambda;
        let mut ok = true;
        for i in 0..m {
            let a = self.alpha[i] + self.u[i] / denom * e;
            ok &= a.is_finite() && a.abs() <= ALPHA_MAX;
            self.alpha[i] = a;
        }
        let mut trace = 0.0;
        for i in 0..m {
            let ui = self.u[i] / denom;
            for j in i..m {
                let v = (self.p[i * m + j] - ui * self.u[j]) * inv_lambda;
                self.p[i * m + j] = v;
                self.p[j * m + i] = v;
            }
            let d = self.p[i * m + i];
            ok &= d.is_finite() && d > 0.0;
            trace += d;
        }
        if !ok {
            self.reset("non-finite or blown-up α or P");
            return RlsEvent::Reset;
        }
        self.updates = self.updates.saturating_add(1);
        let cap = self.p0 * m as f64;
        if trace > cap {
            let s = cap / trace;
            self.p.iter_mut().for_each(|v| *v *= s);
        }
        RlsEvent::Updated
    }

    /// Eqs. (4)(5) in information form (see the module docs): O(M³), only at the start.
    fn info_step(&mut self, w: f64) -> RlsEvent {
        let m = self.m;
        let l = self.lambda;
        for i in 0..m {
            for j in 0..m {
                self.info_r[i * m + j] = l * self.info_r[i * m + j] + self.omega[i] * self.omega[j];
            }
            self.info_b[i] = l * self.info_b[i] + self.omega[i] * w;
        }
        if !cholesky(&self.info_r, &mut self.chol, m) {
            self.reset("information matrix not positive definite");
            return RlsEvent::Reset;
        }
        // P = R⁻¹ column by column, α = P b.
        for j in 0..m {
            self.u.fill(0.0);
            self.u[j] = 1.0;
            cholesky_solve(&self.chol, &mut self.u, m);
            for i in 0..m {
                self.p[i * m + j] = self.u[i];
            }
        }
        for i in 0..m {
            for j in i + 1..m {
                let v = 0.5 * (self.p[i * m + j] + self.p[j * m + i]);
                self.p[i * m + j] = v;
                self.p[j * m + i] = v;
            }
        }
        self.u.copy_from_slice(&self.info_b);
        cholesky_solve(&self.chol, &mut self.u, m);
        self.alpha.copy_from_slice(&self.u);
        self.updates += 1;
        if self.state_is_sane() {
            RlsEvent::Updated
        } else {
            self.reset("non-finite or blown-up α or P");
            RlsEvent::Reset
        }
    }

    fn state_is_sane(&self) -> bool {
        let m = self.m;
        self.alpha
            .iter()
            .all(|a| a.is_finite() && a.abs() <= ALPHA_MAX)
            && (0..m).all(|i| {
                let d = self.p[i * m + i];
                d.is_finite() && d > 0.0
            })
    }

    /// Sets P = r²I once the lag vector carries information (see the module docs).
    fn try_initialise(&mut self) -> bool {
        let p0 = match self.p0_override {
            Some(v) => v,
            None => {
                let ms = self.omega.iter().map(|w| w * w).sum::<f64>() / self.m as f64;
                if !(ms > 0.0 && ms.is_finite()) {
                    return false;
                }
                let v = P0_RELATIVE / ms;
                if !v.is_finite() {
                    return false;
                }
                v
            }
        };
        self.p0 = p0;
        self.alpha.fill(0.0);
        self.p.fill(0.0);
        self.info_r.fill(0.0);
        self.info_b.fill(0.0);
        for i in 0..self.m {
            self.p[i * self.m + i] = p0;
            self.info_r[i * self.m + i] = 1.0 / p0;
        }
        self.updates = 0;
        self.initialised = true;
        true
    }

    fn reset(&mut self, why: &str) {
        self.resets += 1;
        tracing::warn!(
            resets = self.resets,
            order = self.m,
            "RLS reset: {why}; α = 0, P = r²I"
        );
        self.initialised = false;
        self.alpha.fill(0.0);
        self.p.fill(0.0);
        if !self.try_initialise() {
            self.initialised = false;
        }
    }
}

/// In-place Cholesky R = L Lᵀ into `l` (row-major, lower triangle); false if R is not
/// numerically positive definite.
pub(crate) fn cholesky(r: &[f64], l: &mut [f64], m: usize) -> bool {
    l.fill(0.0);
    for i in 0..m {
        for j in 0..=i {
            let mut s = r[i * m + j];
            for k in 0..j {
                s -= l[i * m + k] * l[j * m + k];
            }
            if i == j {
                if !(s > 0.0 && s.is_finite()) {
                    return false;
                }
                l[i * m + i] = s.sqrt();
            } else {
                l[i * m + j] = s / l[j * m + j];
            }
        }
    }
    true
}

/// Solves L Lᵀ x = v in place.
pub(crate) fn cholesky_solve(l: &[f64], v: &mut [f64], m: usize) {
    for i in 0..m {
        let mut s = v[i];
        for k in 0..i {
            s -= l[i * m + k] * v[k];
        }
        v[i] = s / l[i * m + i];
    }
    for i in (0..m).rev() {
        let mut s = v[i];
        for k in i + 1..m {
            s -= l[k * m + i] * v[k];
        }
        v[i] = s / l[i * m + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Batch OLS of the AR(M) on `w` (normal equations, Gaussian elimination).
    // Textbook Gaussian elimination on the augmented normal equations: row indices read
    // clearer than iterator chains that borrow two rows at once.
    #[allow(clippy::needless_range_loop)]
    fn ols(w: &[f64], m: usize) -> Vec<f64> {
        let mut a = vec![vec![0.0; m + 1]; m];
        for k in m..w.len() {
            for i in 0..m {
                for j in 0..m {
                    a[i][j] += w[k - 1 - i] * w[k - 1 - j];
                }
                a[i][m] += w[k - 1 - i] * w[k];
            }
        }
        for c in 0..m {
            for r in c + 1..m {
                let f = a[r][c] / a[c][c];
                for k in c..=m {
                    a[r][k] -= f * a[c][k];
                }
            }
        }
        let mut x = vec![0.0; m];
        for r in (0..m).rev() {
            let s: f64 = (r + 1..m).map(|k| a[r][k] * x[k]).sum();
            x[r] = (a[r][m] - s) / a[r][r];
        }
        x
    }

    fn ar2_series(n: usize, scale: f64) -> Vec<f64> {
        // Deterministic pseudo-noise (LCG) through an AR(2).
        let mut s: u64 = 12345;
        let mut noise = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale
        };
        let mut w = vec![0.0; n];
        for k in 2..n {
            w[k] = 1.6 * w[k - 1] - 0.8 * w[k - 2] + noise();
        }
        w
    }

    #[test]
    fn converges_to_batch_ols_at_tiny_scales() {
        for scale in [1e-5, 1.0, 1e4] {
            let w = ar2_series(400, scale);
            let mut r = ArRls::new(5, 1.0, None).unwrap();
            for &x in &w {
                r.update(x);
            }
            let o = ols(&w, 5);
            for (a, b) in r.alpha().iter().zip(&o) {
                assert!(
                    (a - b).abs() <= 1e-10 * b.abs().max(1e-3),
                    "{a} vs {b} at {scale}"
                );
            }
        }
    }

    #[test]
    fn non_finite_w_resets_and_recovers() {
        let w = ar2_series(600, 1.0);
        let mut r = ArRls::new(2, 1.0, None).unwrap();
        for &x in &w[..300] {
            r.update(x);
        }
        assert_eq!(r.update(f64::INFINITY), RlsEvent::Reset);
        assert_eq!(r.resets(), 1);
        for &x in &w[300..] {
            r.update(x);
        }
        assert!((r.alpha()[0] - 1.6).abs() < 0.1 && (r.alpha()[1] + 0.8).abs() < 0.1);
    }

    #[test]
    fn forgetting_without_excitation_does_not_wind_up() {
        let mut r = ArRls::new(3, 0.9, Some(1.0)).unwrap();
        for k in 0..20 {
            r.update(k as f64 * 0.1);
        }
        for _ in 0..100_000 {
            r.update(0.0);
        }
        let trace: f64 = (0..3).map(|i| r.p_matrix()[i * 3 + i]).sum();
        assert!(trace.is_finite() && trace <= 3.0 + 1e-9, "{trace}");
        assert_eq!(r.resets(), 0);
    }
}
