//! Rate and acceleration from a predicted path: fourth-order central differences across
//! horizons h ± k, h ± 2k.
//!
//! Why fourth order: the second-order stencil's bias ω²(kΔt)²/6 (0.7 % of the rate of a
//! 6 s roll at k = 4) dominated the rate error of low-noise seas; the five-point stencil's
//! bias is O(ω⁴(kΔt)⁴) while the predicted path, being a regression on the same φ, is
//! smooth across horizons so the extra taps cost little noise.

/// Taps (step offset from the origin, weight) of one derivative.
pub type Taps = [(usize, f64); 5];

/// Stencil half-step actually usable at step h: k, reduced so h − 2k ≥ 0 (the path at
/// step 0 is the current sample), at least 1.
pub fn half_step(h: usize, k: usize) -> usize {
    k.min(h / 2).max(1)
}

/// Weights for the rate (per second) and acceleration (per second²) at step h, with
/// half-step k (from [`half_step`]) and sampling interval dt. For h = 1 (no room for five
/// points) the three-point stencil over steps 0, 1, 2 is used.
pub fn taps(h: usize, k: usize, dt: f64) -> (Taps, Taps) {
    let kd = k as f64 * dt;
    if h < 2 * k {
        let r = [
            (h - 1, -0.5 / kd),
            (h + 1, 0.5 / kd),
            (h, 0.0),
            (h, 0.0),
            (h, 0.0),
        ];
        let a = [
            (h - 1, 1.0 / (kd * kd)),
            (h, -2.0 / (kd * kd)),
            (h + 1, 1.0 / (kd * kd)),
            (h, 0.0),
            (h, 0.0),
        ];
        return (r, a);
    }
    let r = [
        (h - 2 * k, 1.0 / (12.0 * kd)),
        (h - k, -8.0 / (12.0 * kd)),
        (h, 0.0),
        (h + k, 8.0 / (12.0 * kd)),
        (h + 2 * k, -1.0 / (12.0 * kd)),
    ];
    let c = 1.0 / (12.0 * kd * kd);
    let a = [
        (h - 2 * k, -c),
        (h - k, 16.0 * c),
        (h, -30.0 * c),
        (h + k, 16.0 * c),
        (h + 2 * k, -c),
    ];
    (r, a)
}

/// Σ w·path(m) over the taps.
#[inline]
pub fn apply(t: &Taps, path: impl Fn(usize) -> f64) -> f64 {
    t.iter()
        .map(|&(m, w)| if w == 0.0 { 0.0 } else { w * path(m) })
        .sum()
}

/// Variance factor of white noise on the path's steps ≥ 1 (step 0 is the sample itself
/// and carries no prediction error): Σ w² over taps with m ≥ 1.
pub fn noise_gain(t: &Taps) -> f64 {
    t.iter().filter(|(m, _)| *m >= 1).map(|(_, w)| w * w).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_quartic_paths() {
        let dt = 0.05;
        // path(m) = f(m dt), f = a cubic + quartic: the 5-point stencils are exact for
        // the rate up to degree 4 and the acceleration up to degree 5 minus one.
        let f = |t: f64| 1.0 + 2.0 * t - 3.0 * t * t + 0.5 * t * t * t;
        let fd = |t: f64| 2.0 - 6.0 * t + 1.5 * t * t;
        let fdd = |t: f64| -6.0 + 3.0 * t;
        for h in [4usize, 10, 20] {
            let k = half_step(h, 2);
            let (r, a) = taps(h, k, dt);
            let t = h as f64 * dt;
            let path = |m: usize| f(m as f64 * dt);
            assert!((apply(&r, path) - fd(t)).abs() < 1e-9);
            assert!((apply(&a, path) - fdd(t)).abs() < 1e-7);
        }
    }
}
