//! The recursion against the batch "square-root" method: the factor A built from the
//! Whittle recursion must equal the dense Cholesky factor of the block-Toeplitz R.

use swellcast_sea::correlation::{Correlation, SpectralModel, WaveSpectrum};
use swellcast_sea::latent::standardised_gamma;
use swellcast_sea::levinson::{block_factor, block_toeplitz, Whittle};

fn dense_cholesky(a: &[f64], n: usize) -> Vec<f64> {
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= l[j * n + k] * l[j * n + k];
        }
        assert!(d > 0.0, "dense R not positive definite at {j}");
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = s / d;
        }
    }
    l
}

/// A genuinely multivariate Γ(h) (not symmetric for h ≠ 0): a VAR(1)-like cross structure
/// Γ(h) = C Mʰ Σ-style built from a known positive definite spectral form.
fn cross_gamma(n: usize) -> Vec<f64> {
    // X_t = Φ X_{t−1} + e_t, Φ non-symmetric and stable: Γ(h) = Φʰ Γ(0), Γ(0) solves the
    // Lyapunov equation (by iteration).
    let q = 3;
    let phi = [0.6, 0.2, -0.1, -0.3, 0.5, 0.25, 0.1, -0.2, 0.7];
    let sig = [1.0, 0.3, 0.1, 0.3, 2.0, -0.4, 0.1, -0.4, 0.5];
    let mul = |a: &[f64], b: &[f64]| {
        let mut o = vec![0.0; 9];
        for i in 0..q {
            for j in 0..q {
                for k in 0..q {
                    o[i * q + j] += a[i * q + k] * b[k * q + j];
                }
            }
        }
        o
    };
    let t = |a: &[f64]| {
        let mut o = vec![0.0; 9];
        for i in 0..q {
            for j in 0..q {
                o[j * q + i] = a[i * q + j];
            }
        }
        o
    };
    let mut g0 = sig.to_vec();
    for _ in 0..500 {
        let p = mul(&mul(&phi, &g0), &t(&phi));
        g0 = p.iter().zip(&sig).map(|(a, b)| a + b).collect();
    }
    let mut out = g0.clone();
    let mut g = g0;
    for _ in 1..n {
        g = mul(&phi, &g);
        out.extend_from_slice(&g);
    }
    out
}

fn assert_factor_matches(gamma: &[f64], q: usize, n: usize) {
    let a = block_factor(gamma, q, n).expect("recursion");
    let r = block_toeplitz(gamma, q, n);
    let l = dense_cholesky(&r, n * q);
    let scale = r.iter().fold(0.0f64, |m, v| m.max(v.abs())).sqrt();
    let worst = a
        .iter()
        .zip(&l)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9 * scale, "max |A − chol(R)| = {worst:e}");
}

#[test]
fn recursion_factor_equals_dense_cholesky_cross_correlated() {
    assert_factor_matches(&cross_gamma(12), 3, 12);
}

#[test]
fn recursion_factor_equals_dense_cholesky_joint_angle_rate_accel() {
    let corr = Correlation::Spectral(SpectralModel::new(
        WaveSpectrum::Jonswap { gamma: 3.3 },
        2.5,
        8.0,
        9.0,
        0.12,
        1.0,
    ));
    // dt = 1 s and N = 12 keep the dense problem conditioned well enough for a 1e-9 check
    let (g, _) = standardised_gamma(&corr, 1.0, 12);
    assert_factor_matches(&g, 3, 12);
}

#[test]
fn forward_filter_solves_the_yule_walker_equations() {
    // Σ_j Φ_{nj} Γ(k − j) = Γ(k), k = 1..n (the defining normal equations).
    let q = 3;
    let n = 8;
    let g = cross_gamma(n + 1);
    let mut w = Whittle::new(g.clone(), q, n).unwrap();
    while w.order() < n {
        w.advance().unwrap();
    }
    let phi = w.forward();
    let gam = |h: i64| -> Vec<f64> {
        let b = &g[h.unsigned_abs() as usize * 9..h.unsigned_abs() as usize * 9 + 9];
        if h >= 0 {
            b.to_vec()
        } else {
            (0..9).map(|i| b[(i % 3) * 3 + i / 3]).collect()
        }
    };
    for k in 1..=n as i64 {
        let mut lhs = [0.0; 9];
        for j in 1..=n as i64 {
            let p = &phi[(j as usize - 1) * 9..j as usize * 9];
            let gk = gam(k - j);
            for r in 0..q {
                for c in 0..q {
                    for m in 0..q {
                        lhs[r * q + c] += p[r * q + m] * gk[m * q + c];
                    }
                }
            }
        }
        let rhs = gam(k);
        for i in 0..9 {
            assert!(
                (lhs[i] - rhs[i]).abs() < 1e-10,
                "k={k} entry {i}: {} vs {}",
                lhs[i],
                rhs[i]
            );
        }
    }
}
