//! Error analysis: ψ weights (eq. 16) and the forecast-error variance V(l) (eq. 17).
//!
//! z_K = ψ(B) a_K with ψ(B) = θ(B) / (1 − B)ᵖ, so the l-step error is
//! a_{K+l} + ψ_1 a_{K+l−1} + … + ψ_{l−1} a_{K+1} and V(l) = σ_a² Σ_{j<l} ψ_j².

use crate::diff::diff_coefficients;

/// The ψ recursion of eq. (16) generalised: ψ_0 = 1,
/// ψ_j = Σ_{i=1..p} c_i ψ_{j−i} − θ_j (θ_j = 0 for j > q, ψ_{<0} = 0).
/// For p = 3, q = 2 this is the paper's ψ_1 = 3 − θ_1, ψ_2 = 3ψ_1 − 3 − θ_2, … .
/// Fills all of `psi`.
pub fn psi_weights(theta: &[f64], p: usize, psi: &mut [f64]) {
    let c = diff_coefficients(p);
    let mut ring = PsiRecursion::new(c, p);
    for out in psi.iter_mut() {
        *out = ring.next_weight(theta);
    }
}

/// Eq. (17): V(l) = σ_a² Σ_{j=0..l−1} ψ_j². Uses `psi[..l]` (l ≤ psi.len()).
pub fn forecast_variance(psi: &[f64], sigma_a: f64, l: usize) -> f64 {
    let s: f64 = psi[..l.min(psi.len())].iter().map(|v| v * v).sum();
    sigma_a * sigma_a * s
}

/// Streams ψ_0, ψ_1, … without a buffer (the forecaster needs only the running sum of
/// squares at its horizons, so nothing is stored per weight).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PsiRecursion {
    c: [f64; 3],
    p: usize,
    /// ψ_{j−1}, ψ_{j−2}, ψ_{j−3}.
    prev: [f64; 3],
    j: usize,
}

impl PsiRecursion {
    pub(crate) fn new(c: [f64; 3], p: usize) -> Self {
        PsiRecursion {
            c,
            p,
            prev: [0.0; 3],
            j: 0,
        }
    }

    /// ψ_j for the next j (starting at 0).
    #[inline]
    pub(crate) fn next_weight(&mut self, theta: &[f64]) -> f64 {
        let psi = if self.j == 0 {
            1.0
        } else {
            let mut s = 0.0;
            for i in 0..self.p {
                s += self.c[i] * self.prev[i];
            }
            s - theta.get(self.j - 1).copied().unwrap_or(0.0)
        };
        self.prev = [psi, self.prev[0], self.prev[1]];
        self.j += 1;
        psi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_psi_for_p3_q2() {
        let th = [1.5618, -0.6046];
        let mut psi = [0.0; 6];
        psi_weights(&th, 3, &mut psi);
        let p1 = 3.0 - th[0];
        let p2 = 3.0 * p1 - 3.0 - th[1];
        let p3 = 3.0 * p2 - 3.0 * p1 + 1.0;
        let p4 = 3.0 * p3 - 3.0 * p2 + p1;
        assert_eq!(psi[..5], [1.0, p1, p2, p3, p4]);
        let v2 = forecast_variance(&psi, 2.0, 2);
        assert!((v2 - 4.0 * (1.0 + p1 * p1)).abs() < 1e-12);
    }
}
