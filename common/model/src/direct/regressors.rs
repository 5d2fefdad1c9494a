//! The regressor vector φ_t of the direct model, built from the channel's past.
//!
//! φ_t = (1, level, z_t − z_{t−k} for k = 1..dense−1, z_t − K_i(t) for each kernel i)
//! where K_i(t) = Σ_j b_i(j) z_{t−j} / Σ_j b_i(j) is a weighted mean of the past under
//! the cubic B-spline b_i on the knots c_i … c_{i+4} (lags). The knots start at
//! `knot_start` and their spacing grows geometrically (`knot_first`·`knot_growth`^m,
//! rounded) out to the span (100 s by default); an interval longer than `knot_cap` is
//! split evenly (φ's long lags finer than the learnt long bank's, [`super::coarsen`]).
//! The constant absorbs any offset (and, on an unwrapped yaw, a mean turn rate); the
//! level (non-circular channels only: a heading has no fixed reference) carries the mean
//! reversion of a stationary sea.
//!
//! Why smooth kernels over a long span: the Wiener predictor of a narrow-band sea from
//! noisy samples is a smooth weight function over many wave periods. A weighted mean
//! keeps the sea (periods 6–20 s are much longer than any kernel's spacing) and averages
//! the white sensor noise, which sparse point lags cannot do; the cubic splines represent
//! a smooth weight function far better than the earlier piecewise-constant boxes with
//! the same number of regressors. Measured by least squares on 4-hour series (no
//! estimation error): roll 1 s on the 20 s-period sea 1.198 → 1.041 × the limit, worst
//! of four seas 1.198 → 1.049, with 54 regressors (docs/skill.md).
//!
//! Cost: a kernel is a cubic polynomial in the local lag u on each of its four knot
//! segments, so K_i is a fixed combination of the segments' power moments
//! P_{m,p} = Σ_u u^p z_{t−c_m−u} (p = 0..3), and each moment advances in O(1) per sample
//! by the binomial shift u → u + 1 (one value enters at u = 0, one leaves at u = L_m).
//! About 500 operations per sample instead of ≈ 7 700 for the kernels as FIR filters;
//! one segment per sample is re-summed exactly so rounding never accumulates.

use super::{DirectSpec, MAX_REGRESSORS, MAX_SPAN};

/// Most knot segments (kernels + 3).
const MAX_SEGMENTS: usize = MAX_REGRESSORS + 3;

/// Where each regressor looks: fixed for a spec, shared by estimator and forecaster.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    pub level: bool,
    pub dense: usize,
    /// Knot lags c_0 < c_1 < …; kernel i uses c_i … c_{i+4}.
    pub knots: [usize; MAX_REGRESSORS + 4],
    pub kernels: usize,
    /// Samples of history needed before φ is defined (the deepest lag + 1).
    pub span: usize,
    /// Regressors the knots would need (above MAX_REGRESSORS the spec is refused).
    needed: usize,
}

impl Layout {
    pub fn new(spec: &DirectSpec) -> Self {
        let span = spec.span_samples();
        let mut l = Layout {
            level: !spec.circular,
            dense: spec.dense,
            knots: [0; MAX_REGRESSORS + 4],
            kernels: 0,
            span: spec.dense,
            needed: 0,
        };
        let fixed = 1 + usize::from(l.level) + spec.dense - 1;
        // The learnt banks' knots (geometric spacing), then each interval longer than
        // `knot_cap` split evenly: the finer long lags of φ ([`super::coarsen`]).
        let mut coarse = [0usize; MAX_REGRESSORS + 4];
        let mut n_coarse = 0;
        let mut c = spec.knot_start.max(1);
        let mut width = spec.knot_first as f64;
        while n_coarse < coarse.len() && c <= span {
            coarse[n_coarse] = c;
            n_coarse += 1;
            c += (width.round() as usize).max(1);
            width *= spec.knot_growth;
        }
        let mut count = 0;
        for (m, &b) in coarse[..n_coarse].iter().enumerate() {
            if m > 0 {
                let a = coarse[m - 1];
                let parts = (b - a).div_ceil(spec.knot_cap.max(1));
                for p in 1..parts {
                    if count < l.knots.len() {
                        l.knots[count] = a + ((p * (b - a)) as f64 / parts as f64).round() as usize;
                        count += 1;
                    }
                }
            }
            if count < l.knots.len() {
                l.knots[count] = b;
                count += 1;
            }
        }
        l.needed = fixed + count.saturating_sub(4);
        l.kernels = count.saturating_sub(4).min(MAX_REGRESSORS - fixed);
        if l.kernels > 0 {
            // The deepest tap is c_{i+4} − 1 (the spline vanishes at its last knot).
            l.span = l.span.max(l.knots[l.kernels + 3]);
        }
        l
    }

    /// Regressors the spec's knots need before any cut at MAX_REGRESSORS.
    pub fn needed(spec: &DirectSpec) -> usize {
        Layout::new(spec).needed
    }

    /// Number of regressors n.
    pub fn count(&self) -> usize {
        1 + usize::from(self.level) + (self.dense - 1) + self.kernels
    }

    /// Writes the FIR taps of regressor `i` (φ_i = Σ_k taps[k] z_{t−k}) into `taps`
    /// (zeroed first; its length must exceed `span`); the constant (i = 0) has none. For
    /// deriving a known sea's β from its spectrum ([`super::family`]).
    pub fn taps(&self, i: usize, taps: &mut [f64]) {
        taps.fill(0.0);
        let level = usize::from(self.level);
        if i == 0 || i >= self.count() {
            return;
        }
        taps[0] = 1.0;
        if i <= level {
            return;
        }
        let k = i - level;
        if k < self.dense {
            taps[k] -= 1.0;
            return;
        }
        let j = k - self.dense;
        let t: [f64; 5] = std::array::from_fn(|q| self.knots[j + q] as f64);
        let lags = self.knots[j]..self.knots[j + 4];
        let sum: f64 = lags.clone().map(|l| cubic_bspline(&t, l as f64)).sum();
        if sum > 0.0 {
            for l in lags {
                taps[l] -= cubic_bspline(&t, l as f64) / sum;
            }
        }
    }

    /// Knot segments m = 0..segments, lags [c_m, c_{m+1}).
    fn segments(&self) -> usize {
        if self.kernels > 0 {
            self.kernels + 3
        } else {
            0
        }
    }
}

/// Cubic B-spline on the five knots `t` at `x` (Cox–de Boor), 0 outside [t_0, t_4).
fn cubic_bspline(t: &[f64; 5], x: f64) -> f64 {
    let mut b = [0.0f64; 4];
    for (i, v) in b.iter_mut().enumerate() {
        *v = if t[i] <= x && x < t[i + 1] { 1.0 } else { 0.0 };
    }
    for k in 1..=3 {
        for i in 0..4 - k {
            let left = if t[i + k] > t[i] {
                (x - t[i]) / (t[i + k] - t[i]) * b[i]
            } else {
                0.0
            };
            let right = if t[i + k + 1] > t[i + 1] {
                (t[i + k + 1] - x) / (t[i + k + 1] - t[i + 1]) * b[i + 1]
            } else {
                0.0
            };
            b[i] = left + right;
        }
    }
    b[0]
}

/// Coefficients a_p of the cubic that equals the spline with knots `t` on the segment
/// starting at knot `t[k]` (x = t[k] + u), from its values at four points inside it.
fn segment_cubic(t: &[f64; 5], k: usize) -> [f64; 4] {
    let (a, len) = (t[k], t[k + 1] - t[k]);
    let u: [f64; 4] = std::array::from_fn(|q| q as f64 * len / 4.0);
    let mut m = [[0.0f64; 5]; 4];
    for (q, row) in m.iter_mut().enumerate() {
        for (p, x) in row.iter_mut().take(4).enumerate() {
            *x = u[q].powi(p as i32);
        }
        row[4] = cubic_bspline(t, a + u[q]);
    }
    super::solve::augmented(m)
}

/// Rolling history of one channel and the kernels' segment moments; produces φ_t.
#[derive(Debug, Clone)]
pub struct Regressors {
    layout: Layout,
    /// z relative to the first sample (keeps the values small on an unwrapped heading).
    hist: Box<[f64; MAX_SPAN]>,
    origin: Option<f64>,
    /// Samples pushed so far.
    count: u64,
    /// P[m][p] = Σ_{u < L_m} u^p z_{t−c_m−u}.
    moments: [[f64; 4]; MAX_SEGMENTS],
    /// coef[i][k][p]: weight of P[i+k][p] in K_i (the spline's cubic on its k-th
    /// segment, divided by the spline's sum over its integer lags).
    coef: [[[f64; 4]; 4]; MAX_REGRESSORS],
    /// Next segment to re-sum exactly.
    refresh: usize,
}

impl Regressors {
    pub fn new(layout: Layout) -> Self {
        let mut coef = [[[0.0; 4]; 4]; MAX_REGRESSORS];
        for (i, c) in coef.iter_mut().enumerate().take(layout.kernels) {
            let t: [f64; 5] = std::array::from_fn(|k| layout.knots[i + k] as f64);
            let sum: f64 = (layout.knots[i]..layout.knots[i + 4])
                .map(|j| cubic_bspline(&t, j as f64))
                .sum();
            let norm = if sum > 0.0 { 1.0 / sum } else { 0.0 };
            for (k, ck) in c.iter_mut().enumerate() {
                *ck = segment_cubic(&t, k).map(|a| a * norm);
            }
        }
        Regressors {
            layout,
            hist: Box::new([0.0; MAX_SPAN]),
            origin: None,
            count: 0,
            moments: [[0.0; 4]; MAX_SEGMENTS],
            coef,
            refresh: 0,
        }
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Value at lag `k` (0 = newest, k < MAX_SPAN), relative to the origin; 0 before
    /// the first sample at that lag.
    #[inline]
    pub(super) fn lag(&self, k: usize) -> f64 {
        if k >= self.count as usize {
            return 0.0;
        }
        self.hist[(self.count as usize - 1 - k) % MAX_SPAN]
    }

    /// Appends a (finite, unwrapped) sample.
    pub fn push(&mut self, z: f64) {
        let o = *self.origin.get_or_insert(z);
        let v = z - o;
        self.hist[self.count as usize % MAX_SPAN] = v;
        self.count += 1;
        let segments = self.layout.segments();
        for m in 0..segments {
            let (c, len) = (
                self.layout.knots[m],
                self.layout.knots[m + 1] - self.layout.knots[m],
            );
            let (zin, zout) = (self.lag(c), self.lag(c + len));
            let l = len as f64;
            let [p0, p1, p2, p3] = self.moments[m];
            self.moments[m] = [
                p0 + zin - zout,
                p1 + p0 - l * zout,
                p2 + 2.0 * p1 + p0 - l * l * zout,
                p3 + 3.0 * p2 + 3.0 * p1 + p0 - l * l * l * zout,
            ];
        }
        if segments > 0 {
            let m = self.refresh % segments;
            self.refresh = self.refresh.wrapping_add(1);
            let c = self.layout.knots[m];
            let mut p = [0.0; 4];
            for u in 0..self.layout.knots[m + 1] - c {
                let (x, uf) = (self.lag(c + u), u as f64);
                p[0] += x;
                p[1] += uf * x;
                p[2] += uf * uf * x;
                p[3] += uf * uf * uf * x;
            }
            self.moments[m] = p;
        }
    }

    /// True once the regressors reaching back fewer than `span` samples are defined
    /// (`layout().span`: all of them; the short bank's span: its prefix of φ, the deeper
    /// kernels being finite but partial until then).
    pub fn filled(&self, span: usize) -> bool {
        self.count as usize >= span
    }

    /// Samples pushed so far.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Newest value, relative to the origin.
    pub fn newest(&self) -> f64 {
        self.lag(0)
    }

    /// The origin (first sample) that all stored values are relative to.
    pub fn origin(&self) -> f64 {
        self.origin.unwrap_or(0.0)
    }

    /// Kernel i's weighted mean K_i(t).
    #[inline]
    fn kernel_mean(&self, i: usize) -> f64 {
        let mut k = 0.0;
        for (c, p) in self.coef[i].iter().zip(&self.moments[i..i + 4]) {
            k += c[0] * p[0] + c[1] * p[1] + c[2] * p[2] + c[3] * p[3];
        }
        k
    }

    /// Writes φ_t into `phi[..n]`; only meaningful when [`Self::ready`].
    pub fn fill(&self, phi: &mut [f64]) {
        let l = &self.layout;
        let z = self.lag(0);
        let mut i = 0;
        phi[i] = 1.0;
        i += 1;
        if l.level {
            // The level itself, not relative to the first sample: two processes that
            // started at different samples (an estimator restarted mid-stream and the
            // predictor's forecaster) must see the same φ for the same past.
            phi[i] = z + self.origin();
            i += 1;
        }
        for k in 1..l.dense {
            phi[i] = z - self.lag(k);
            i += 1;
        }
        for j in 0..l.kernels {
            phi[i] = z - self.kernel_mean(j);
            i += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// φ_t depends on the past only, not on the sample a process started at: an
    /// estimator restarted mid-stream and the predictor's forecaster, which started with
    /// the stream, must agree (before, the level was relative to the first sample, and
    /// a restarted estimator's β then forecast roll with a ≈ 1° bias in the pipeline).
    #[test]
    fn phi_does_not_depend_on_the_first_sample() {
        let spec = DirectSpec::default_for(0.05, false, 1.0);
        let layout = Layout::new(&spec);
        let z =
            |k: usize| 5.0 + 3.0 * (k as f64 * 0.05 * 0.7).sin() + 0.2 * (k as f64 * 0.31).cos();
        let (mut early, mut late) = (Regressors::new(layout), Regressors::new(layout));
        let start = 1234;
        for k in 0..start + layout.span + 50 {
            early.push(z(k));
            if k >= start {
                late.push(z(k));
            }
        }
        let n = layout.count();
        let (mut a, mut b) = ([0.0; MAX_REGRESSORS], [0.0; MAX_REGRESSORS]);
        early.fill(&mut a);
        late.fill(&mut b);
        for j in 0..n {
            assert!(
                (a[j] - b[j]).abs() < 1e-9,
                "regressor {j}: {} vs {}",
                a[j],
                b[j]
            );
        }
    }

    #[test]
    fn bspline_is_a_partition_of_unity_inside_the_knots() {
        let t = [0.0, 1.0, 3.0, 4.0, 7.0, 9.0, 12.0, 13.0];
        for x in [4.0, 4.2, 5.9, 6.99] {
            let s: f64 = (0..4)
                .map(|i| cubic_bspline(&std::array::from_fn(|k| t[i + k]), x))
                .sum();
            assert!((s - 1.0).abs() < 1e-12, "{x}: {s}");
        }
        let t5 = [0.0, 1.0, 3.0, 4.0, 7.0];
        assert_eq!(cubic_bspline(&t5, -0.1), 0.0);
        assert_eq!(cubic_bspline(&t5, 7.0), 0.0);
    }

    #[test]
    fn kernels_match_direct_weighted_means() {
        let spec = DirectSpec::default_for(0.05, false, 1.0);
        let layout = Layout::new(&spec);
        assert!(layout.count() <= MAX_REGRESSORS);
        assert!(layout.span <= MAX_SPAN);
        let mut r = Regressors::new(layout);
        let series: Vec<f64> = (0..6000)
            .map(|i| (i as f64 * 0.013).sin() * 3.0 + 10.0 + 0.001 * i as f64)
            .collect();
        let mut phi = [0.0; MAX_REGRESSORS];
        let n = layout.count();
        let mut checked = 0;
        for (t, &z) in series.iter().enumerate() {
            r.push(z);
            if r.filled(layout.span) && t % 97 == 0 {
                r.fill(&mut phi);
                for j in 0..layout.kernels {
                    let tk: [f64; 5] = std::array::from_fn(|k| layout.knots[j + k] as f64);
                    let (mut num, mut den) = (0.0, 0.0);
                    for lag in layout.knots[j]..=layout.knots[j + 4] {
                        let b = cubic_bspline(&tk, lag as f64);
                        num += b * series[t - lag];
                        den += b;
                    }
                    let want = series[t] - num / den;
                    let got = phi[n - layout.kernels + j];
                    assert!((got - want).abs() < 1e-9, "kernel {j}: {got} vs {want}");
                }
                assert!((phi[2] - (series[t] - series[t - 1])).abs() < 1e-12);
                checked += 1;
            }
        }
        assert!(checked > 20);
    }
}
