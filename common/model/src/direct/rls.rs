//! One shared RLS covariance recursion for all horizons.
//!
//! The gain g_t = P_{t−1}φ_t / (λ + φ_tᵀP_{t−1}φ_t) (the paper's eqs. 4–5 with forgetting
//! λ) depends on the regressors only, so the same g_t serves every horizon's coefficient
//! update when that horizon's target arrives. P is kept exactly symmetric and its trace
//! bounded, so directions the data never excite (a constant signal) cannot wind P up
//! without limit.

use super::MAX_REGRESSORS;

/// Trace of P may not exceed this multiple of its initial trace.
const TRACE_CAP: f64 = 1e4;

/// Σ a_i b_i over the common length.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[derive(Debug, Clone)]
pub struct SharedGain {
    n: usize,
    lambda: f64,
    p0: f64,
    p: Box<[[f64; MAX_REGRESSORS]; MAX_REGRESSORS]>,
    pphi: [f64; MAX_REGRESSORS],
}

impl SharedGain {
    /// P₀ = p0·I over n regressors.
    pub fn new(n: usize, lambda: f64, p0: f64) -> Self {
        let mut s = SharedGain {
            n,
            lambda,
            p0,
            p: Box::new([[0.0; MAX_REGRESSORS]; MAX_REGRESSORS]),
            pphi: [0.0; MAX_REGRESSORS],
        };
        s.reset();
        s
    }

    /// Sets the forgetting factor of the next updates (raised memory loss after a
    /// detected change of sea state, see the estimator).
    pub fn set_forgetting(&mut self, lambda: f64) {
        self.lambda = lambda;
    }

    /// Back to P₀ (used after a failed check).
    pub fn reset(&mut self) {
        for (i, row) in self.p.iter_mut().enumerate() {
            row.fill(0.0);
            if i < self.n {
                row[i] = self.p0;
            }
        }
    }

    /// Updates P with φ and writes the gain into `gain[..n]`. Returns false (and leaves P
    /// untouched) when the update is not finite.
    pub fn update(&mut self, phi: &[f64], gain: &mut [f64]) -> bool {
        let n = self.n;
        let mut den = self.lambda;
        for i in 0..n {
            let s = dot(&self.p[i][..n], &phi[..n]);
            self.pphi[i] = s;
            den += phi[i] * s;
        }
        if !(den.is_finite() && den > 0.0) {
            return false;
        }
        for (g, p) in gain.iter_mut().zip(&self.pphi).take(n) {
            *g = p / den;
        }
        let inv = 1.0 / self.lambda;
        let mut trace = 0.0;
        for (i, &gi) in gain.iter().enumerate().take(n) {
            for j in i..n {
                let v = (self.p[i][j] - gi * self.pphi[j]) * inv;
                self.p[i][j] = v;
                self.p[j][i] = v;
            }
            trace += self.p[i][i];
        }
        let cap = TRACE_CAP * self.p0 * n as f64;
        if !trace.is_finite() {
            return false;
        }
        if trace > cap {
            let s = cap / trace;
            for row in self.p.iter_mut().take(n) {
                for v in row.iter_mut().take(n) {
                    *v *= s;
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With λ = 1 and a diffuse prior, RLS reproduces ordinary least squares.
    #[test]
    fn converges_to_least_squares() {
        let n = 3;
        let mut g = SharedGain::new(n, 1.0, 1e8);
        let mut beta = [0.0; 3];
        let mut gain = [0.0; MAX_REGRESSORS];
        let truth = [0.5, -2.0, 1.25];
        let mut state = 12345u64;
        let mut rnd = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for _ in 0..2000 {
            let phi = [1.0, rnd(), rnd()];
            let y: f64 = (0..3).map(|i| truth[i] * phi[i]).sum::<f64>() + 0.01 * rnd();
            assert!(g.update(&phi, &mut gain));
            let e = y - (0..3).map(|i| beta[i] * phi[i]).sum::<f64>();
            for i in 0..3 {
                beta[i] += gain[i] * e;
            }
        }
        for i in 0..3 {
            assert!((beta[i] - truth[i]).abs() < 2e-3, "{beta:?}");
        }
    }
}
