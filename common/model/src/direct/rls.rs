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
///
/// Four independent partial sums: a single running sum is one chain of dependent adds
/// (its latency, not the multiplies, set the direct model's cost), and the compiler may
/// not reassociate floating-point sums by itself. The order is fixed, so estimator and
/// forecaster (and every process) still get bit-identical results.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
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
        let rden = 1.0 / den;
        let mut trace = 0.0;
        // Whole rows, contiguous (vectorisable): (Pφ)_i(Pφ)_j is the same product as
        // (Pφ)_j(Pφ)_i, so P stays exactly symmetric without mirroring each element.
        let pphi = &self.pphi[..n];
        for (i, row) in self.p.iter_mut().enumerate().take(n) {
            for (v, &pj) in row[..n].iter_mut().zip(pphi) {
                *v = (*v - (pphi[i] * pj) * rden) * inv;
            }
            trace += row[i];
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
