//! The response-spectrum family: a JONSWAP wave spectrum through a single-degree-of-
//! freedom response (the standard linear ship-motion model: motion spectrum = wave
//! spectrum × |RAO|²), at unit Hs and unit gain — the scale is fitted separately.
//!
//! Why a parametric family at all: 60 s after a change of sea state a narrow-band sea
//! has shown only a few wave groups, too few for the direct model's 54 free
//! coefficients (docs/skill.md, *Adaptation*), but enough to place the three parameters
//! of this family (docs/research/adaptation/bayes_bound.py: the posterior over a grid of
//! them predicts within 1.02–1.03× the true sea's own predictor on the same 60 s).

/// Peak enhancement of the JONSWAP spectrum (the North Sea mean).
const GAMMA: f64 = 3.3;

/// One member of the family (at unit scale; the fit profiles the scale):
/// * `Response`: a JONSWAP wave spectrum of peak period Tp through a single-degree-of-
///   freedom response of natural period Tn and damping ratio ζ (Hs = 1 m, unit gain);
/// * `Gaussian`: the seed paper's correlation model R(τ) = e^{−ατ²} cos(2πτ/T) (unit
///   variance), a Gaussian spectral peak at 2π/T of standard deviation √(2α). Why it is
///   in the family: the hull-deformation channels and the wave part of a heading are
///   modelled that way by the paper, and a Gaussian peak is not a member of the response
///   family (its skirts fall faster), so without it the bank's fits of those channels
///   lost to the learnt banks after a change of sea state (docs/skill.md, *Adaptation*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    Response { tp: f64, tn: f64, zeta: f64 },
    Gaussian { period: f64, alpha: f64 },
}

impl Shape {
    /// One-sided spectral density at ω (rad/s); 0 for ω ≤ 0.
    pub fn density(&self, w: f64) -> f64 {
        if w <= 0.0 {
            return 0.0;
        }
        match *self {
            Shape::Response { tp, tn, zeta } => {
                let wp = std::f64::consts::TAU / tp;
                let x4 = (wp / w).powi(4);
                let pm = 5.0 / 16.0 * x4 / w * (-1.25 * x4).exp();
                let sigma = if w <= wp { 0.07 } else { 0.09 };
                let d = (w - wp) / (sigma * wp);
                let jonswap = (1.0 - 0.287 * GAMMA.ln()) * pm * GAMMA.powf((-0.5 * d * d).exp());
                let r = w * tn / std::f64::consts::TAU;
                jonswap / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2))
            }
            Shape::Gaussian { period, alpha } => {
                // ∫₀^∞ S(ω) cos ωτ dω = e^{−ατ²} cos βτ for S(ω) = g(ω − β) + g(ω + β),
                // g the normal density of variance 2α.
                let beta = std::f64::consts::TAU / period;
                let g = |x: f64| (-x * x / (4.0 * alpha)).exp();
                (g(w - beta) + g(w + beta)) / (2.0 * (std::f64::consts::PI * alpha).sqrt())
            }
        }
    }
}

/// Axes of the response grid: Tp 5–18 s in 5 % steps, Tn 4–24 s in 10 % steps,
/// ζ 0.04–0.42 in 40 % steps (the seas and ships the issue names: roll periods 6–20 s,
/// calm to rough). Steps are fine enough that the nearest grid point predicts within a
/// few per cent of the true shape's predictor (transfer.py: ±5 % in Tp costs ≤ 8 %).
pub const TP_AXIS: (f64, f64, usize) = (5.0, 1.05, 27);
pub const TN_AXIS: (f64, f64, usize) = (4.0, 1.1, 20);
pub const ZETA_AXIS: (f64, f64, usize) = (0.04, 1.4, 8);
/// Axes of the Gaussian grid: period 4–20 s in 4 % steps, α 0.002–0.22 s⁻² in 25 %
/// steps (correlation times from 2 s to 22 s; bandwidth √(2α) in 12 % steps).
pub const PERIOD_AXIS: (f64, f64, usize) = (4.0, 1.04, 42);
pub const ALPHA_AXIS: (f64, f64, usize) = (0.002, 1.25, 22);

/// Value `k` of a geometric axis (first, ratio, count).
pub fn axis(a: (f64, f64, usize), k: usize) -> f64 {
    a.0 * a.1.powi(k as i32)
}

/// Shapes of the response grid: indices 0..RESPONSE_LEN; the Gaussian grid follows.
pub const RESPONSE_LEN: usize = TP_AXIS.2 * TN_AXIS.2 * ZETA_AXIS.2;
/// Number of shapes on the grid.
pub const GRID_LEN: usize = RESPONSE_LEN + PERIOD_AXIS.2 * ALPHA_AXIS.2;

/// Grid index (Tp fastest, then Tn, then ζ) of the response axes' indices.
pub fn index(kp: usize, kn: usize, kz: usize) -> usize {
    (kz * TN_AXIS.2 + kn) * TP_AXIS.2 + kp
}

/// Grid index (period fastest, then α) of the Gaussian axes' indices.
pub fn gaussian_index(kt: usize, ka: usize) -> usize {
    RESPONSE_LEN + ka * PERIOD_AXIS.2 + kt
}

/// The shape at grid index `i`.
pub fn grid_shape(i: usize) -> Shape {
    if i < RESPONSE_LEN {
        let kp = i % TP_AXIS.2;
        let kn = (i / TP_AXIS.2) % TN_AXIS.2;
        let kz = i / (TP_AXIS.2 * TN_AXIS.2);
        Shape::Response {
            tp: axis(TP_AXIS, kp),
            tn: axis(TN_AXIS, kn),
            zeta: axis(ZETA_AXIS, kz),
        }
    } else {
        let j = i - RESPONSE_LEN;
        Shape::Gaussian {
            period: axis(PERIOD_AXIS, j % PERIOD_AXIS.2),
            alpha: axis(ALPHA_AXIS, j / PERIOD_AXIS.2),
        }
    }
}

/// The axis indices of grid index `i` and the axes' lengths (a Gaussian shape has a
/// third axis of length 1).
fn coordinates(i: usize) -> ([usize; 3], [usize; 3]) {
    if i < RESPONSE_LEN {
        (
            [
                i % TP_AXIS.2,
                (i / TP_AXIS.2) % TN_AXIS.2,
                i / (TP_AXIS.2 * TN_AXIS.2),
            ],
            [TP_AXIS.2, TN_AXIS.2, ZETA_AXIS.2],
        )
    } else {
        let j = i - RESPONSE_LEN;
        (
            [j % PERIOD_AXIS.2, j / PERIOD_AXIS.2, 0],
            [PERIOD_AXIS.2, ALPHA_AXIS.2, 1],
        )
    }
}

fn from_coordinates(response: bool, k: [usize; 3]) -> usize {
    if response {
        index(k[0], k[1], k[2])
    } else {
        gaussian_index(k[0], k[1])
    }
}

/// The neighbour of grid index `i` one step along axis `a` (0: Tp or the period, 1: Tn
/// or α, 2: ζ) in direction `dir` (±1), if the grid has it (a Gaussian shape has none
/// along the third: that axis has length 1).
pub fn axis_neighbour(i: usize, a: usize, dir: i64) -> Option<usize> {
    let (mut k, len) = coordinates(i);
    let v = k[a] as i64 + dir;
    (v >= 0 && v < len[a] as i64).then(|| {
        k[a] = v as usize;
        from_coordinates(i < RESPONSE_LEN, k)
    })
}

/// The shape at grid index `i` moved by `offset[a]` grid steps along each axis `a`:
/// between the grid's points, on its geometric axes (a Gaussian shape ignores the
/// third).
pub fn shape_between(i: usize, offset: [f64; 3]) -> Shape {
    match grid_shape(i) {
        Shape::Response { tp, tn, zeta } => Shape::Response {
            tp: tp * TP_AXIS.1.powf(offset[0]),
            tn: tn * TN_AXIS.1.powf(offset[1]),
            zeta: zeta * ZETA_AXIS.1.powf(offset[2]),
        },
        Shape::Gaussian { period, alpha } => Shape::Gaussian {
            period: period * PERIOD_AXIS.1.powf(offset[0]),
            alpha: alpha * ALPHA_AXIS.1.powf(offset[1]),
        },
    }
}

/// Calls `f` with every grid neighbour of `i` in its own sub-grid: the 26 (8 for a
/// Gaussian) of the surrounding cube, or with `axes_only` the 6 (4) along the axes.
pub fn for_each_neighbour(i: usize, axes_only: bool, mut f: impl FnMut(usize)) {
    let (k, len) = coordinates(i);
    let response = i < RESPONSE_LEN;
    for d2 in -1i64..=1 {
        for d1 in -1i64..=1 {
            for d0 in -1i64..=1 {
                let moves = d0.abs() + d1.abs() + d2.abs();
                if moves == 0 || (axes_only && moves > 1) {
                    continue;
                }
                let mut m = [0usize; 3];
                let mut inside = true;
                for (a, d) in [d0, d1, d2].into_iter().enumerate() {
                    let v = k[a] as i64 + d;
                    inside &= v >= 0 && v < len[a] as i64;
                    m[a] = v.max(0) as usize;
                }
                if inside {
                    f(from_coordinates(response, m));
                }
            }
        }
    }
}

/// Calls `f` with every response shape of a sub-grid: every `every.0`-th Tp from the
/// second, every `every.1`-th Tn and every `every.2`-th ζ from the first (ζ slowest).
pub fn for_each_response(every: (usize, usize, usize), mut f: impl FnMut(usize)) {
    for kz in (0..ZETA_AXIS.2).step_by(every.2) {
        for kn in (0..TN_AXIS.2).step_by(every.1) {
            for kp in (1..TP_AXIS.2).step_by(every.0) {
                f(index(kp, kn, kz));
            }
        }
    }
}

/// Calls `f` with every Gaussian shape of a sub-grid: every `every.0`-th period from the
/// index `first_period`, every `every.1`-th α from the first (α slowest).
pub fn for_each_gaussian(first_period: usize, every: (usize, usize), mut f: impl FnMut(usize)) {
    for ka in (0..ALPHA_AXIS.2).step_by(every.1) {
        for kt in (first_period..PERIOD_AXIS.2).step_by(every.0) {
            f(gaussian_index(kt, ka));
        }
    }
}

/// Calls `f` with every point of the coarse pass: every 3rd Tp and every 2nd Tn and ζ;
/// every 3rd period (from the second) and every 2nd α.
pub fn for_each_coarse(mut f: impl FnMut(usize)) {
    for_each_response((3, 2, 2), &mut f);
    for_each_gaussian(1, (3, 2), f);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The simulator's roll spectrum (common/sea, the presets' JONSWAP through an SDOF
    /// response) is this family times Hs² gain²: same shape, so the fit's family holds the
    /// presets' pitch and roll.
    #[test]
    fn matches_the_simulators_response_spectrum() {
        // docs/research/adaptation/spectra.py response_spectrum(5, 11, 9, 0.12, 2) at
        // these ω, computed there: the same formula.
        let s = Shape::Response {
            tp: 11.0,
            tn: 9.0,
            zeta: 0.12,
        };
        let peak = (1..2000)
            .map(|k| k as f64 * 0.001)
            .max_by(|a, b| s.density(*a).total_cmp(&s.density(*b)))
            .unwrap_or(0.0);
        // The product peaks between the wave peak (0.571 rad/s) and the resonance (0.698).
        assert!(peak > 0.571 && peak < 0.70, "peak at {peak}");
        assert_eq!(s.density(0.0), 0.0);
        assert!(s.density(5.0) < 1e-4 * s.density(peak));
    }

    #[test]
    fn axis_neighbours_and_shapes_between_them() {
        let i = index(5, 7, 2);
        assert_eq!(axis_neighbour(i, 0, 1), Some(index(6, 7, 2)));
        assert_eq!(axis_neighbour(i, 1, -1), Some(index(5, 6, 2)));
        assert_eq!(axis_neighbour(i, 2, 1), Some(index(5, 7, 3)));
        assert_eq!(axis_neighbour(index(0, 7, 2), 0, -1), None);
        assert_eq!(axis_neighbour(index(5, 7, ZETA_AXIS.2 - 1), 2, 1), None);
        let g = gaussian_index(3, 4);
        assert_eq!(axis_neighbour(g, 1, 1), Some(gaussian_index(3, 5)));
        assert_eq!(
            (axis_neighbour(g, 2, 1), axis_neighbour(g, 2, -1)),
            (None, None),
            "a Gaussian shape has two axes"
        );
        // Whole steps land on the neighbours; half a step on their geometric means.
        assert_eq!(shape_between(i, [0.0; 3]), grid_shape(i));
        let close = |a: Shape, b: Shape| match (a, b) {
            (
                Shape::Response { tp, tn, zeta },
                Shape::Response {
                    tp: p,
                    tn: n,
                    zeta: z,
                },
            ) => {
                (tp / p - 1.0).abs() < 1e-12
                    && (tn / n - 1.0).abs() < 1e-12
                    && (zeta / z - 1.0).abs() < 1e-12
            }
            (
                Shape::Gaussian { period, alpha },
                Shape::Gaussian {
                    period: p,
                    alpha: a,
                },
            ) => (period / p - 1.0).abs() < 1e-12 && (alpha / a - 1.0).abs() < 1e-12,
            _ => false,
        };
        assert!(close(
            shape_between(i, [1.0, -1.0, 1.0]),
            grid_shape(index(6, 6, 3))
        ));
        assert!(close(
            shape_between(g, [-1.0, 1.0, 0.0]),
            grid_shape(gaussian_index(2, 5))
        ));
        let Shape::Response { tn, .. } = shape_between(i, [0.0, 0.5, 0.0]) else {
            panic!("a response shape");
        };
        assert!((tn - (axis(TN_AXIS, 7) * axis(TN_AXIS, 8)).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn grid_indices_round_trip() {
        assert_eq!(
            grid_shape(index(3, 7, 2)),
            Shape::Response {
                tp: axis(TP_AXIS, 3),
                tn: axis(TN_AXIS, 7),
                zeta: axis(ZETA_AXIS, 2),
            }
        );
        assert_eq!(
            grid_shape(gaussian_index(5, 9)),
            Shape::Gaussian {
                period: axis(PERIOD_AXIS, 5),
                alpha: axis(ALPHA_AXIS, 9),
            }
        );
        assert_eq!(RESPONSE_LEN, 4320);
        assert_eq!(GRID_LEN, 4320 + 924);
    }

    #[test]
    fn neighbours_stay_in_their_sub_grid() {
        let mut seen = Vec::new();
        for_each_neighbour(index(0, 0, 0), false, |j| seen.push(j));
        assert_eq!(seen.len(), 7);
        seen.clear();
        for_each_neighbour(index(5, 5, 5), true, |j| seen.push(j));
        assert_eq!(seen.len(), 6);
        seen.clear();
        for_each_neighbour(gaussian_index(0, 3), false, |j| seen.push(j));
        assert_eq!(seen.len(), 5);
        assert!(seen.iter().all(|j| *j >= RESPONSE_LEN && *j < GRID_LEN));
        seen.clear();
        for_each_neighbour(gaussian_index(41, 21), true, |j| seen.push(j));
        assert_eq!(seen, vec![gaussian_index(41, 20), gaussian_index(40, 21)]);
    }

    /// The Gaussian member's density integrates to the paper's correlation.
    #[test]
    fn gaussian_density_is_the_papers_correlation() {
        let s = Shape::Gaussian {
            period: 8.0,
            alpha: 0.05,
        };
        for tau in [0.0, 1.0, 3.5, 8.0] {
            let dw = 1e-4;
            let r: f64 = (0..100_000)
                .map(|k| (k as f64 + 0.5) * dw)
                .map(|w| s.density(w) * (w * tau).cos() * dw)
                .sum();
            let want = (-0.05 * tau * tau).exp() * (std::f64::consts::TAU * tau / 8.0).cos();
            assert!((r - want).abs() < 1e-6, "tau {tau}: {r} vs {want}");
        }
    }
}
