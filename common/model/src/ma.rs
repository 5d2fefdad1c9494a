//! From the AR(M) estimate to the MA(q) prediction form: eq. (9) and σ_a by eq. (10).
//!
//! The paper predicts from W_K = θ(B) a_K (eq. 8) with θ(B) the truncation at Bᵠ of
//! 1 / α(B), because the MA form gives the forecast recursion (12) directly.

/// Eq. (9): θ_j = −α_j + Σ_{i=1..j−1} α_{j−i} θ_i for j = 1..q, with α_j = 0 for j > M,
/// i.e. (1 − Σα_j Bʲ)(1 − Σθ_j Bʲ) = 1 + O(B^{q+1}). Writes `theta[..q]`.
///
/// (The paper's printed signs give θ_1 = −α_1: with W_K = α(B)⁻¹ a_K, the coefficient of
/// B in 1/α(B) is +α_1, so −θ_1 = α_1.)
pub fn ma_from_ar(alpha: &[f64], q: usize, theta: &mut [f64]) {
    let q = q.min(theta.len());
    let a = |j: usize| -> f64 {
        if j >= 1 && j <= alpha.len() {
            alpha[j - 1]
        } else {
            0.0
        }
    };
    for j in 1..=q {
        let mut t = -a(j);
        for i in 1..j {
            t += a(j - i) * theta[i - 1];
        }
        theta[j - 1] = t;
    }
}

/// Eq. (10): σ_a = √(σ_W² / (1 + Σθ_j²)), the innovation sd implied by the MA(q) form
/// and the variance of W. Non-negative and finite for finite non-negative σ_W².
pub fn sigma_a_from(sigma_w2: f64, theta: &[f64]) -> f64 {
    let s: f64 = 1.0 + theta.iter().map(|t| t * t).sum::<f64>();
    (sigma_w2.max(0.0) / s).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq9_written_out_for_q4() {
        let a = [0.5, -0.2, 0.1, 0.05, 0.3];
        let mut t = [0.0; 4];
        ma_from_ar(&a, 4, &mut t);
        let t1 = -a[0];
        let t2 = -a[1] + a[0] * t1;
        let t3 = -a[2] + a[1] * t1 + a[0] * t2;
        let t4 = -a[3] + a[2] * t1 + a[1] * t2 + a[0] * t3;
        assert_eq!(t, [t1, t2, t3, t4]);
    }
}
