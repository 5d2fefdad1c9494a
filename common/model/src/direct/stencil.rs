//! Rate and acceleration from a predicted path: the derivative at step h of the
//! least-squares quartic through the path at steps h − w … h + w (a Savitzky–Golay
//! filter across horizons), exact for polynomials of degree 4.
//!
//! Why a least-squares fit over every step rather than a five-point stencil: each step's
//! coefficients carry estimation noise that is independent from step to step (each
//! horizon's target has its own sensor noise), and a second difference amplifies it by
//! 1/(kΔt)⁴ in variance. A quartic fitted to all 2w + 1 points has the same reach and
//! bias order, O((ωwΔt)⁴), as the five-point stencil of spacing w/2, but a white-noise
//! gain 8× smaller for the acceleration at w = 12 (Σw² = 149 vs 1212 at Δt = 0.05 s):
//! measured on the calm deformation channels, whose acceleration is noise-dominated.
//! Near the origin the window is shifted forward (never below step 1: the path at step 0
//! is the noisy sample itself) and the fit is made about h on the shifted points. The
//! weights are solved once, at construction.

use super::MAX_STEPS;

/// Most points one derivative's window may have (half-width ≤ [`MAX_HALF_WIDTH`]).
pub const MAX_HALF_WIDTH: usize = 24;
const MAX_TAPS: usize = 2 * MAX_HALF_WIDTH + 1;
/// Degree of the local polynomial.
const DEGREE: usize = 4;

/// The weights of one derivative at one step: steps `first .. first + len`.
#[derive(Debug, Clone, Copy)]
pub struct Taps {
    first: usize,
    len: usize,
    w: [f64; MAX_TAPS],
}

impl Taps {
    const EMPTY: Taps = Taps {
        first: 1,
        len: 0,
        w: [0.0; MAX_TAPS],
    };

    /// (step, weight) pairs.
    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.w[..self.len]
            .iter()
            .enumerate()
            .map(move |(j, &w)| (self.first + j, w))
    }
}

/// Rate and acceleration taps for every step 1..=steps − reach.
#[derive(Debug, Clone)]
pub struct Stencils {
    rate: [Taps; MAX_STEPS],
    accel: [Taps; MAX_STEPS],
}

/// Steps beyond h a window of half-width w may reach.
pub fn reach(w: usize) -> usize {
    w
}

impl Stencils {
    /// The stencils of a channel's spec: its steps and derivative windows, boxed (they
    /// are ~50 KB).
    pub fn for_spec(spec: &super::DirectSpec) -> Box<Self> {
        Box::new(Stencils::new(
            spec.steps,
            spec.rate_window,
            spec.accel_window,
            spec.dt,
        ))
    }

    /// Half-width `w_rate` for the rate, `w_accel` for the acceleration (each in
    /// DEGREE/2..=MAX_HALF_WIDTH, checked by the spec); horizons up to
    /// `steps − max(w)`.
    pub fn new(steps: usize, w_rate: usize, w_accel: usize, dt: f64) -> Self {
        let mut s = Stencils {
            rate: [Taps::EMPTY; MAX_STEPS],
            accel: [Taps::EMPTY; MAX_STEPS],
        };
        let last = steps.saturating_sub(reach(w_rate.max(w_accel)));
        for h in 1..=last.min(MAX_STEPS) {
            s.rate[h - 1] = taps(h, w_rate, dt, 1);
            s.accel[h - 1] = taps(h, w_accel, dt, 2);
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

/// Weights of the `deriv`-th derivative at step h of the least-squares quartic through
/// the points m0 … m0 + 2w, m0 = max(h − w, 1).
fn taps(h: usize, w: usize, dt: f64, deriv: usize) -> Taps {
    let w = w.clamp(DEGREE / 2, MAX_HALF_WIDTH);
    let m0 = h.saturating_sub(w).max(1);
    let len = 2 * w + 1;
    // Abscissae about h in units of w (conditioning), powers 0..=DEGREE.
    let u = |j: usize| ((m0 + j) as f64 - h as f64) / w as f64;
    // Normal equations M c = e_deriv, M = VᵀV; the weight of point j is deriv!·v_jᵀc.
    let mut a = [[0.0f64; DEGREE + 2]; DEGREE + 1];
    for (p, row) in a.iter_mut().enumerate() {
        for (q, x) in row.iter_mut().take(DEGREE + 1).enumerate() {
            *x = (0..len).map(|j| u(j).powi((p + q) as i32)).sum();
        }
        row[DEGREE + 1] = if p == deriv { 1.0 } else { 0.0 };
    }
    let c = super::solve::augmented(a);
    let fact = (1..=deriv).product::<usize>() as f64;
    let scale = fact / (w as f64 * dt).powi(deriv as i32);
    let mut t = Taps {
        first: m0,
        len,
        w: [0.0; MAX_TAPS],
    };
    for (j, x) in t.w.iter_mut().take(len).enumerate() {
        *x = scale
            * (0..=DEGREE)
                .map(|p| c[p] * u(j).powi(p as i32))
                .sum::<f64>();
    }
    t
}

/// Σ w·`path[m]` over the taps, the path given as a slice indexed by step.
#[inline]
pub fn apply_slice(t: &Taps, path: &[f64]) -> f64 {
    super::rls::dot(&t.w[..t.len], &path[t.first..t.first + t.len])
}

/// Variance factor of white noise on the path's steps: Σ w².
pub fn noise_gain(t: &Taps) -> f64 {
    t.w[..t.len].iter().map(|w| w * w).sum()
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
        let s = Stencils::new(40, 4, 12, dt);
        let path: Vec<f64> = (0..=40).map(|m| f(m as f64 * dt)).collect();
        for h in [1usize, 3, 5, 10, 20, 28] {
            let t = h as f64 * dt;
            assert!(
                (apply_slice(s.rate(h), &path) - fd(t)).abs() < 1e-8,
                "rate at {h}"
            );
            assert!(
                (apply_slice(s.accel(h), &path) - fdd(t)).abs() < 1e-6,
                "accel at {h}"
            );
            // The taps as (step, weight) pairs give the same sum (up to its order).
            let plain: f64 = s.accel(h).iter().map(|(m, w)| w * path[m]).sum();
            assert!((apply_slice(s.accel(h), &path) - plain).abs() < 1e-9 * plain.abs().max(1.0));
            assert!(s.accel(h).iter().all(|(m, _)| (1..=40).contains(&m)));
        }
    }

    #[test]
    fn least_squares_window_is_quieter_than_five_points() {
        // Five-point centred second difference of spacing 6 at Δt = 0.05: Σw² = 1212.
        let s = Stencils::new(40, 4, 12, 0.05);
        let g = noise_gain(s.accel(20));
        assert!((g - 149.27).abs() < 0.1, "{g}");
    }
}
