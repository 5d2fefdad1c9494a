//! Whittle's multivariate Levinson recursion — the paper's (27)–(30).
//!
//! For a q-dimensional stationary sequence with Γ(h) = E[X_{t+h} X_tᵀ] (the paper's
//! R_s = E[X_K X_{K+s}ᵀ] is Γ(−s)), the forward filter of order n, X̂_{n+1} = Σ_j Φ_{nj}
//! X_{n+1−j}, with innovation covariance V_n, and the backward filter Ψ_{nj}, Ṽ_n, are
//! updated together (Brockwell & Davis, *Time Series: Theory and Methods*, §11.4):
//!
//! ```text
//! Δ_n        = Γ(n+1) − Σ_{j=1..n} Φ_{nj} Γ(n+1−j)
//! Φ_{n+1,n+1} = Δ_n Ṽ_n⁻¹          Ψ_{n+1,n+1} = Δ_nᵀ V_n⁻¹            (30)
//! Φ_{n+1,j}  = Φ_{nj} − Φ_{n+1,n+1} Ψ_{n,n+1−j}                       (27)
//! Ψ_{n+1,j}  = Ψ_{nj} − Ψ_{n+1,n+1} Φ_{n,n+1−j}
//! V_{n+1}    = V_n − Φ_{n+1,n+1} Δ_nᵀ     Ṽ_{n+1} = Ṽ_n − Ψ_{n+1,n+1} Δ_n     (28)(29)
//! ```
//!
//! In the paper's notation the block rows of B are (−Φ_{n,n}, …, −Φ_{n,1}, I), P_KK = V_K
//! and A_KK = chol(P_KK). Memory is O(n q²): only the current filters are kept.
//! All matrices are in *standardised* coordinates (unit variances), so the positive
//! definiteness floor and the diagonal correction are scale-free.

use crate::matrix;

/// A Cholesky pivot of V_n or Ṽ_n (innovation variance, in units of the variance) at or
/// below this is treated as loss of positive definiteness: rounding error in V_n is
/// ~1e-16 × n, so pivots above 1e-12 are still known to several digits.
pub const PIVOT_FLOOR: f64 = 1e-12;

/// The recursion stopped: V_n or Ṽ_n lost positive definiteness at this order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdLoss {
    pub order: usize,
    pub pivot: f64,
}

pub struct Whittle {
    q: usize,
    max_order: usize,
    gamma: Vec<f64>,
    phi: Vec<f64>,
    psi: Vec<f64>,
    phi_next: Vec<f64>,
    psi_next: Vec<f64>,
    v: Vec<f64>,
    vt: Vec<f64>,
    chol_v: Vec<f64>,
    chol_vt: Vec<f64>,
    delta: Vec<f64>,
    delta_t: Vec<f64>,
    phi_nn: Vec<f64>,
    psi_nn: Vec<f64>,
    order: usize,
}

impl Whittle {
    /// `gamma` holds Γ(0..=max_order) (each q×q row-major). Everything is allocated here;
    /// [`advance`](Self::advance) never allocates.
    pub fn new(gamma: Vec<f64>, q: usize, max_order: usize) -> Result<Self, PdLoss> {
        assert_eq!(gamma.len(), (max_order + 1) * q * q, "Γ(0..=max_order)");
        let qq = q * q;
        let v = gamma[..qq].to_vec();
        let mut chol_v = vec![0.0; qq];
        matrix::cholesky(&v, q, PIVOT_FLOOR, &mut chol_v)
            .map_err(|pivot| PdLoss { order: 0, pivot })?;
        Ok(Whittle {
            q,
            max_order,
            phi: vec![0.0; max_order * qq],
            psi: vec![0.0; max_order * qq],
            phi_next: vec![0.0; max_order * qq],
            psi_next: vec![0.0; max_order * qq],
            vt: v.clone(),
            chol_vt: chol_v.clone(),
            v,
            chol_v,
            delta: vec![0.0; qq],
            delta_t: vec![0.0; qq],
            phi_nn: vec![0.0; qq],
            psi_nn: vec![0.0; qq],
            gamma,
            order: 0,
        })
    }

    pub fn order(&self) -> usize {
        self.order
    }

    /// Φ_{n,1..n} (block j−1 is Φ_{nj}).
    pub fn forward(&self) -> &[f64] {
        &self.phi[..self.order * self.q * self.q]
    }

    /// chol(V_n): the paper's A_nn, scaling white noise into the order-n innovation.
    pub fn innovation_factor(&self) -> &[f64] {
        &self.chol_v
    }

    /// V_n, the order-n innovation covariance (the paper's P_nn).
    pub fn innovation(&self) -> &[f64] {
        &self.v
    }

    /// Ψ_{n,1..n} (block j−1 is Ψ_{nj}): the backward filter, X̂_0 = Σ_j Ψ_{nj} X_j.
    pub fn backward(&self) -> &[f64] {
        &self.psi[..self.order * self.q * self.q]
    }

    /// chol(Ṽ_n), the backward innovation covariance's factor.
    pub fn backward_innovation_factor(&self) -> &[f64] {
        &self.chol_vt
    }

    /// Raises the order by one. Allocation-free.
    pub fn advance(&mut self) -> Result<(), PdLoss> {
        let (q, n) = (self.q, self.order);
        assert!(n < self.max_order, "order {n} is already the maximum");
        let qq = q * q;
        // Δ_n = Γ(n+1) − Σ_j Φ_{nj} Γ(n+1−j)
        self.delta
            .copy_from_slice(&self.gamma[(n + 1) * qq..(n + 2) * qq]);
        for j in 1..=n {
            let g = &self.gamma[(n + 1 - j) * qq..(n + 2 - j) * qq];
            matrix::mul_sub(&self.phi[(j - 1) * qq..j * qq], g, q, &mut self.delta);
        }
        matrix::transpose(&self.delta, q, &mut self.delta_t);
        matrix::right_solve(&self.chol_vt, &self.delta, q, &mut self.phi_nn);
        matrix::right_solve(&self.chol_v, &self.delta_t, q, &mut self.psi_nn);
        for j in 1..=n {
            let (a, b) = ((j - 1) * qq, j * qq);
            let m = (n - j) * qq; // block n+1−j
            self.phi_next[a..b].copy_from_slice(&self.phi[a..b]);
            matrix::mul_sub(
                &self.phi_nn,
                &self.psi[m..m + qq],
                q,
                &mut self.phi_next[a..b],
            );
            self.psi_next[a..b].copy_from_slice(&self.psi[a..b]);
            matrix::mul_sub(
                &self.psi_nn,
                &self.phi[m..m + qq],
                q,
                &mut self.psi_next[a..b],
            );
        }
        self.phi_next[n * qq..(n + 1) * qq].copy_from_slice(&self.phi_nn);
        self.psi_next[n * qq..(n + 1) * qq].copy_from_slice(&self.psi_nn);
        std::mem::swap(&mut self.phi, &mut self.phi_next);
        std::mem::swap(&mut self.psi, &mut self.psi_next);
        matrix::mul_sub_bt(&self.phi_nn, &self.delta, q, &mut self.v);
        matrix::mul_sub(&self.psi_nn, &self.delta, q, &mut self.vt);
        matrix::symmetrise(&mut self.v, q);
        matrix::symmetrise(&mut self.vt, q);
        self.order = n + 1;
        let loss = |pivot| PdLoss {
            order: n + 1,
            pivot,
        };
        matrix::cholesky(&self.v, q, PIVOT_FLOOR, &mut self.chol_v).map_err(loss)?;
        matrix::cholesky(&self.vt, q, PIVOT_FLOOR, &mut self.chol_vt).map_err(loss)?;
        Ok(())
    }
}

/// The block lower-triangular factor A (N q × N q, row-major) with X = A V, built from the
/// recursion: block row n is Σ_j Φ_{nj} (block row n−j) plus chol(V_n) on the diagonal.
/// O(N² q²) memory: a verification aid (tests, benchmark), never used by the generator.
pub fn block_factor(gamma: &[f64], q: usize, n: usize) -> Result<Vec<f64>, PdLoss> {
    let dim = n * q;
    let mut a = vec![0.0; dim * dim];
    let mut w = Whittle::new(gamma[..n * q * q].to_vec(), q, n - 1)?;
    for k in 0..n {
        if k > 0 {
            w.advance()?;
        }
        let phi = w.forward().to_vec();
        for j in 1..=k {
            let blk = &phi[(j - 1) * q * q..j * q * q];
            for r in 0..q {
                for col in 0..dim {
                    let mut s = 0.0;
                    for c in 0..q {
                        s += blk[r * q + c] * a[((k - j) * q + c) * dim + col];
                    }
                    a[(k * q + r) * dim + col] += s;
                }
            }
        }
        let l = w.innovation_factor();
        for r in 0..q {
            for c in 0..=r {
                a[(k * q + r) * dim + k * q + c] += l[r * q + c];
            }
        }
    }
    Ok(a)
}

/// The dense block-Toeplitz covariance of (X_1, …, X_N): block (i, j) is Γ(i − j).
/// O(N² q²) memory: the batch "square-root" method's matrix (tests, benchmark).
pub fn block_toeplitz(gamma: &[f64], q: usize, n: usize) -> Vec<f64> {
    let dim = n * q;
    let mut r = vec![0.0; dim * dim];
    for bi in 0..n {
        for bj in 0..n {
            for a in 0..q {
                for b in 0..q {
                    let v = if bi >= bj {
                        gamma[(bi - bj) * q * q + a * q + b]
                    } else {
                        gamma[(bj - bi) * q * q + b * q + a]
                    };
                    r[(bi * q + a) * dim + bj * q + b] = v;
                }
            }
        }
    }
    r
}
