//! Rate and acceleration from a predicted path: five-point finite-difference stencils
//! across horizons, exact for polynomials of degree 4.
//!
//! Why five points and a wide spacing: the path's steps carry independent estimation
//! noise (each horizon's target has its own sensor noise), which a second difference
//! amplifies by 1/(kΔt)⁴ in variance, so the acceleration needs a wide spacing k; the
//! three-point stencil's bias ω²(kΔt)²/12 would then dominate, the five-point one's is
//! O((ωkΔt)⁴). Near the origin the points are shifted forward (never below step 1: the
//! path at step 0 is the noisy sample itself) and the weights are solved for the
//! shifted points (a 5 × 5 Vandermonde system, done once at construction).

use super::MAX_STEPS;

/// Taps (step, weight) of one derivative.
pub type Taps = [(usize, f64); 5];

/// Rate and acceleration taps for every step 1..=steps − reach.
#[derive(Debug, Clone)]
pub struct Stencils {
    rate: [Taps; MAX_STEPS],
    accel: [Taps; MAX_STEPS],
}

/// Steps beyond h a stencil of spacing k may reach: the centred stencil's 2k.
pub fn reach(k: usize) -> usize {
    2 * k
}

impl Stencils {
    /// Spacing `k_rate` for the rate, `k_accel` for the acceleration; horizons up to
    /// `steps − 2·max(k)`.
    pub fn new(steps: usize, k_rate: usize, k_accel: usize, dt: f64) -> Self {
        let mut s = Stencils {
            rate: [[(1, 0.0); 5]; MAX_STEPS],
            accel: [[(1, 0.0); 5]; MAX_STEPS],
        };
        let last = steps.saturating_sub(reach(k_rate.max(k_accel)));
        for h in 1..=last.min(MAX_STEPS) {
            s.rate[h - 1] = taps(h, k_rate, dt, 1);
            s.accel[h - 1] = taps(h, k_accel, dt, 2);
        }
        s
    }

    pub fn rate(&self, h: usize) -> &Taps {
        &self.rate[h - 1]
    }

    pub fn accel(&self, h: usize) -> &Taps {
        &self.accel[h - 1]
    }
}

/// Weights of the `deriv`-th derivative at step h from the points m0 + j·k, j = 0..4,
/// m0 = max(h − 2k, 1).
fn taps(h: usize, k: usize, dt: f64, deriv: usize) -> Taps {
    let m0 = h.saturating_sub(2 * k).max(1);
    let u: [f64; 5] = std::array::from_fn(|j| ((m0 + j * k) as f64 - h as f64) / k as f64);
    // Σ_j w_j u_j^p = p!·δ_{p,deriv}, p = 0..4 (Taylor expansion about h, unit spacing).
    let mut a = [[0.0f64; 6]; 5];
    for (p, row) in a.iter_mut().enumerate() {
        for j in 0..5 {
            row[j] = u[j].powi(p as i32);
        }
        row[5] = if p == deriv {
            (1..=deriv).product::<usize>() as f64
        } else {
            0.0
        };
    }
    let w = solve5(a);
    let scale = (k as f64 * dt).powi(deriv as i32);
    std::array::from_fn(|j| (m0 + j * k, w[j] / scale))
}

/// Gaussian elimination with partial pivoting on an augmented 5 × 6 system (the
/// Vandermonde matrix of distinct points is never singular).
fn solve5(mut a: [[f64; 6]; 5]) -> [f64; 5] {
    for c in 0..5 {
        let p = (c..5)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap_or(c);
        a.swap(c, p);
        let pivot = a[c];
        for row in a.iter_mut().skip(c + 1) {
            let f = row[c] / pivot[c];
            for (x, p) in row.iter_mut().zip(pivot.iter()).skip(c) {
                *x -= f * p;
            }
        }
    }
    let mut x = [0.0; 5];
    for r in (0..5).rev() {
        let s: f64 = (r + 1..5).map(|k| a[r][k] * x[k]).sum();
        x[r] = (a[r][5] - s) / a[r][r];
    }
    x
}

/// Σ w·path(m) over the taps.
#[inline]
pub fn apply(t: &Taps, path: impl Fn(usize) -> f64) -> f64 {
    t.iter().map(|&(m, w)| w * path(m)).sum()
}

/// Variance factor of white noise on the path's steps: Σ w².
pub fn noise_gain(t: &Taps) -> f64 {
    t.iter().map(|(_, w)| w * w).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_quartic_paths_centred_and_shifted() {
        let dt = 0.05;
        let f = |t: f64| 1.0 + 2.0 * t - 3.0 * t * t + 0.5 * t.powi(3) - 0.25 * t.powi(4);
        let fd = |t: f64| 2.0 - 6.0 * t + 1.5 * t * t - t.powi(3);
        let fdd = |t: f64| -6.0 + 3.0 * t - 3.0 * t * t;
        let s = Stencils::new(40, 2, 6, dt);
        for h in [1usize, 3, 5, 10, 20, 28] {
            let t = h as f64 * dt;
            let path = |m: usize| f(m as f64 * dt);
            assert!((apply(s.rate(h), path) - fd(t)).abs() < 1e-8, "rate at {h}");
            assert!(
                (apply(s.accel(h), path) - fdd(t)).abs() < 1e-6,
                "accel at {h}"
            );
            assert!(s.accel(h).iter().all(|&(m, _)| (1..=40).contains(&m)));
        }
    }
}
