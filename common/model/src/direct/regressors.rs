//! The regressor vector φ_t of the direct model, built from the channel's past.
//!
//! φ_t = (1, level, z_t − z_{t−k} for k = 1..dense−1, z_t − box_j for each box j) where
//! box_j is the mean of z over lags [a_j, a_j + w_j), the boxes tiling [dense, span) with
//! widths growing geometrically. The constant absorbs any offset (and, on an unwrapped
//! yaw, a mean turn rate); the level (non-circular channels only: a heading has no
//! fixed reference) carries the mean reversion of a stationary sea.
//!
//! Why boxes rather than point lags: a box keeps a narrow-band sea (roll periods 6–20 s
//! are much longer than any box) while averaging the white sensor noise over w_j samples.
//! Box sums are kept incrementally, O(1) per box per sample, and one box per sample is
//! re-summed exactly so rounding never accumulates.

use super::{DirectSpec, MAX_REGRESSORS, MAX_SPAN};

/// Where each regressor looks: fixed for a spec, shared by estimator and forecaster.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    pub level: bool,
    pub dense: usize,
    /// Box j covers lags [start[j], start[j] + width[j]).
    pub box_start: [usize; MAX_REGRESSORS],
    pub box_width: [usize; MAX_REGRESSORS],
    pub boxes: usize,
    /// Samples of history needed before φ is defined (the deepest lag + 1).
    pub span: usize,
}

impl Layout {
    pub fn new(spec: &DirectSpec) -> Self {
        let span = spec.span_samples();
        let mut l = Layout {
            level: !spec.circular,
            dense: spec.dense,
            box_start: [0; MAX_REGRESSORS],
            box_width: [0; MAX_REGRESSORS],
            boxes: 0,
            span: spec.dense,
        };
        let mut start = spec.dense;
        let mut width = spec.box_first as f64;
        let fixed = 1 + usize::from(l.level) + spec.dense - 1;
        while fixed + l.boxes < MAX_REGRESSORS {
            let w = (width.round() as usize).max(1);
            if start + w > span {
                break;
            }
            l.box_start[l.boxes] = start;
            l.box_width[l.boxes] = w;
            l.boxes += 1;
            start += w;
            width *= spec.box_growth;
        }
        l.span = start;
        l
    }

    /// Number of regressors n.
    pub fn count(&self) -> usize {
        1 + usize::from(self.level) + (self.dense - 1) + self.boxes
    }
}

/// Rolling history of one channel and its box sums; produces φ_t.
#[derive(Debug, Clone)]
pub struct Regressors {
    layout: Layout,
    /// z relative to the first sample (keeps the sums small on an unwrapped heading).
    hist: Box<[f64; MAX_SPAN]>,
    origin: Option<f64>,
    /// Samples pushed so far.
    count: u64,
    sums: [f64; MAX_REGRESSORS],
    /// Next box to re-sum exactly.
    refresh: usize,
}

impl Regressors {
    pub fn new(layout: Layout) -> Self {
        Regressors {
            layout,
            hist: Box::new([0.0; MAX_SPAN]),
            origin: None,
            count: 0,
            sums: [0.0; MAX_REGRESSORS],
            refresh: 0,
        }
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Value at lag `k` (0 = newest), relative to the origin.
    #[inline]
    fn lag(&self, k: usize) -> f64 {
        let i = (self.count as usize + MAX_SPAN - 1 - k) % MAX_SPAN;
        self.hist[i]
    }

    /// Appends a (finite, unwrapped) sample.
    pub fn push(&mut self, z: f64) {
        let o = *self.origin.get_or_insert(z);
        let v = z - o;
        self.hist[self.count as usize % MAX_SPAN] = v;
        self.count += 1;
        let l = &self.layout;
        for j in 0..l.boxes {
            let a = l.box_start[j];
            let w = l.box_width[j];
            // The box [a, a+w) gains lag a and loses lag a+w.
            if self.count as usize > a {
                self.sums[j] += self.lag(a);
            }
            if self.count as usize > a + w {
                self.sums[j] -= self.lag(a + w);
            }
        }
        if l.boxes > 0 {
            let j = self.refresh % l.boxes;
            self.refresh = self.refresh.wrapping_add(1);
            let (a, w) = (l.box_start[j], l.box_width[j]);
            let have = (self.count as usize).min(a + w);
            self.sums[j] = (a..have).map(|k| self.lag(k)).sum();
        }
    }

    /// True once every regressor is defined.
    pub fn ready(&self) -> bool {
        self.count as usize >= self.layout.span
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

    /// Writes φ_t into `phi[..n]`; only meaningful when [`Self::ready`].
    pub fn fill(&self, phi: &mut [f64]) {
        let l = &self.layout;
        let z = self.lag(0);
        let mut i = 0;
        phi[i] = 1.0;
        i += 1;
        if l.level {
            phi[i] = z;
            i += 1;
        }
        for k in 1..l.dense {
            phi[i] = z - self.lag(k);
            i += 1;
        }
        for j in 0..l.boxes {
            phi[i] = z - self.sums[j] / l.box_width[j] as f64;
            i += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_tile_the_span_and_match_direct_means() {
        let spec = DirectSpec::default_for(0.05, false, 1.0);
        let layout = Layout::new(&spec);
        assert!(layout.count() <= MAX_REGRESSORS);
        let mut next = spec.dense;
        for j in 0..layout.boxes {
            assert_eq!(layout.box_start[j], next);
            next += layout.box_width[j];
        }
        assert_eq!(layout.span, next);
        let mut r = Regressors::new(layout);
        let series: Vec<f64> = (0..3000)
            .map(|i| (i as f64 * 0.013).sin() * 3.0 + 10.0)
            .collect();
        let mut phi = [0.0; MAX_REGRESSORS];
        for (t, &z) in series.iter().enumerate() {
            r.push(z);
            if r.ready() && t % 97 == 0 {
                r.fill(&mut phi);
                let n = layout.count();
                for j in 0..layout.boxes {
                    let (a, w) = (layout.box_start[j], layout.box_width[j]);
                    let mean: f64 = (a..a + w).map(|k| series[t - k]).sum::<f64>() / w as f64;
                    let want = series[t] - mean;
                    let got = phi[n - layout.boxes + j];
                    assert!((got - want).abs() < 1e-9, "box {j}: {got} vs {want}");
                }
                assert!((phi[2] - (series[t] - series[t - 1])).abs() < 1e-12);
            }
        }
    }
}
