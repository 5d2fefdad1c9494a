//! The learnt long bank's coarser basis inside φ.
//!
//! φ's long lags are finer than the long bank learns them: the knot intervals of the
//! geometric spacing that are longer than `knot_cap` are split ([`super::regressors`]).
//! Why two bases: a β derived from a fitted spectrum ([`super::family`]) has no
//! estimation noise, and on a narrow-band sea its loss is φ's resolution at long lags
//! (the true rough roll's best predictor over φ's 100 s at 1.0 s: 1.035× the limit with
//! the geometric knots, whose spacing reaches 8.8 s, against 1.007× with the intervals
//! split to ≤ 4 s and 1.004× over every sample; docs/research/adaptation/basis.py). The
//! RLS banks pay for every coefficient they learn: the same finer φ learnt by RLS cost
//! js-calm-roll6's roll 1.094 → 1.119× and paper-gauss-narrow's pitch 1.081 → 1.098× at
//! 1.0 s (the family bank off, `swellcast skill --tune`).
//!
//! So the long bank keeps the geometric knots. Those are a subset of φ's, so each of
//! its cubic B-splines is exactly a combination of φ's finer ones (knot insertion), and
//! since both are normalised to weighted means, each of its regressors z_t − K_j is a
//! convex-sum combination Σ_k T_jk (z_t − K_k) of φ's. The bank runs its RLS on
//! φ_long = Tφ and keeps its β in φ's coordinates as Tᵀβ_long, updated with the gain
//! mapped the same way: the same predictions φᵀTᵀβ_long = φ_longᵀβ_long, and one β over
//! φ for the published combination, the wire and the forecaster.

use super::regressors::Layout;
use super::MAX_REGRESSORS;

/// T: φ (fine) → φ_long (the long bank's). The first `shared` regressors are the same in
/// both; each later row j of T has `len[j]` weights on the consecutive fine regressors
/// from `start[j]`.
#[derive(Debug, Clone)]
pub struct Coarsen {
    n_fine: usize,
    n_long: usize,
    shared: usize,
    start: [usize; MAX_REGRESSORS],
    len: [usize; MAX_REGRESSORS],
    w: Box<[[f64; MAX_REGRESSORS]; MAX_REGRESSORS]>,
}

impl Coarsen {
    /// T from φ's layout `fine` to `long` (the same spec without the split); `None` when
    /// they are the same layout (no interval was split).
    pub fn new(fine: &Layout, long: &Layout) -> Option<Self> {
        if fine == long {
            return None;
        }
        let fixed = fine.count() - fine.kernels;
        let same_kernels = (0..long.kernels.min(fine.kernels))
            .take_while(|&i| fine.knots[i..i + 5] == long.knots[i..i + 5])
            .count();
        let shared = fixed + same_kernels;
        let mut c = Coarsen {
            n_fine: fine.count(),
            n_long: long.count(),
            shared,
            start: [0; MAX_REGRESSORS],
            len: [0; MAX_REGRESSORS],
            w: Box::new([[0.0; MAX_REGRESSORS]; MAX_REGRESSORS]),
        };
        let span = fine.span.max(long.span) + 1;
        let (mut taps_long, mut taps) = (vec![0.0; span], vec![vec![0.0; span]; fine.count()]);
        for (i, t) in taps.iter_mut().enumerate() {
            fine.taps(i, t);
        }
        for j in shared..c.n_long {
            let kj = j - fixed;
            let (lo, hi) = (long.knots[kj], long.knots[kj + 4]);
            // φ's kernels whose support lies inside this spline's (consecutive).
            let members: Vec<usize> = (0..fine.kernels)
                .filter(|&k| fine.knots[k] >= lo && fine.knots[k + 4] <= hi)
                .map(|k| fixed + k)
                .collect();
            let (Some(&first), m) = (members.first(), members.len()) else {
                continue;
            };
            long.taps(j, &mut taps_long);
            // Least squares over the support's lags: exact up to rounding (knot insertion).
            let mut a = vec![0.0; m * m];
            let mut b = vec![0.0; m];
            for p in 0..m {
                for q in 0..m {
                    a[p * m + q] = (lo..hi)
                        .map(|l| taps[first + p][l] * taps[first + q][l])
                        .sum();
                }
                b[p] = (lo..hi).map(|l| taps[first + p][l] * taps_long[l]).sum();
            }
            super::solve::dense(m, &mut a, &mut b);
            c.start[j] = first;
            c.len[j] = m;
            c.w[j][..m].copy_from_slice(&b);
        }
        Some(c)
    }

    /// Regressors of the long bank.
    pub fn n_long(&self) -> usize {
        self.n_long
    }

    /// φ_long = Tφ into `out[..n_long]`.
    pub fn coarsen(&self, phi: &[f64], out: &mut [f64]) {
        out[..self.shared].copy_from_slice(&phi[..self.shared]);
        let rows = self.shared..self.n_long;
        for ((o, w), (&s, &m)) in out[rows.clone()]
            .iter_mut()
            .zip(&self.w[rows.clone()])
            .zip(self.start[rows.clone()].iter().zip(&self.len[rows]))
        {
            *o = super::rls::dot(&w[..m], &phi[s..s + m]);
        }
    }

    /// g = Tᵀg_long into `out[..n_fine]` (the long bank's gain in φ's coordinates).
    pub fn expand(&self, g_long: &[f64], out: &mut [f64]) {
        out[..self.shared].copy_from_slice(&g_long[..self.shared]);
        out[self.shared..self.n_fine].fill(0.0);
        let rows = self.shared..self.n_long;
        for ((&g, w), (&s, &m)) in g_long[rows.clone()]
            .iter()
            .zip(&self.w[rows.clone()])
            .zip(self.start[rows.clone()].iter().zip(&self.len[rows]))
        {
            for (o, w) in out[s..s + m].iter_mut().zip(&w[..m]) {
                *o += w * g;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::direct::regressors::Regressors;
    use crate::direct::DirectSpec;

    fn layouts() -> (Layout, Layout) {
        let spec = DirectSpec {
            knot_cap: 80,
            ..DirectSpec::default_for(0.05, false, 1.0)
        };
        let long = DirectSpec {
            knot_cap: usize::MAX,
            ..spec
        };
        (Layout::new(&spec), Layout::new(&long))
    }

    /// Tφ is the long bank's own φ, computed from its own kernels, on a rough signal.
    #[test]
    fn the_coarsened_regressors_are_the_long_banks_own() {
        let (fine, long) = layouts();
        assert!(fine.count() > long.count() && fine.span == long.span);
        let c = Coarsen::new(&fine, &long).expect("split intervals");
        let (mut rf, mut rl) = (Regressors::new(fine), Regressors::new(long));
        let (mut pf, mut pl, mut out) = (
            [0.0; MAX_REGRESSORS],
            [0.0; MAX_REGRESSORS],
            [0.0; MAX_REGRESSORS],
        );
        let mut worst = 0.0f64;
        for t in 0..6000 {
            let x = t as f64 * 0.05;
            let z = 3.0 * (0.7 * x).sin() + (2.3 * x).cos() + 0.01 * ((t * 7919) % 101) as f64;
            rf.push(z);
            rl.push(z);
            if t > 2100 {
                rf.fill(&mut pf);
                rl.fill(&mut pl);
                c.coarsen(&pf, &mut out);
                for (a, b) in out[..long.count()].iter().zip(&pl[..long.count()]) {
                    worst = worst.max((a - b).abs());
                }
            }
        }
        assert!(worst < 1e-9, "largest |Tφ − φ_long| {worst:e}");
    }

    /// expand is Tᵀ: g·φ over φ's regressors equals g_long·φ_long.
    #[test]
    fn expand_is_the_transpose() {
        let (fine, long) = layouts();
        let c = Coarsen::new(&fine, &long).expect("split intervals");
        let phi: Vec<f64> = (0..fine.count()).map(|i| (i as f64 * 0.37).sin()).collect();
        let g_long: Vec<f64> = (0..long.count()).map(|i| (i as f64 * 1.3).cos()).collect();
        let (mut pl, mut g) = ([0.0; MAX_REGRESSORS], [0.0; MAX_REGRESSORS]);
        c.coarsen(&phi, &mut pl);
        c.expand(&g_long, &mut g);
        let lhs: f64 = g[..fine.count()].iter().zip(&phi).map(|(a, b)| a * b).sum();
        let rhs: f64 = g_long.iter().zip(&pl).map(|(a, b)| a * b).sum();
        assert!((lhs - rhs).abs() < 1e-12, "{lhs} vs {rhs}");
    }

    /// The default φ (docs/skill.md, *Regressors*): 64 regressors, 63 for a heading, the
    /// long bank 54 on the 49 geometric knots; the split starts at lag 807.
    #[test]
    fn the_default_layouts_are_the_documented_ones() {
        for (circular, n) in [(false, 64), (true, 63)] {
            let spec = DirectSpec::default_for(0.05, circular, 1.0);
            let (fine, long) = (Layout::new(&spec), Layout::new(&spec.learnt()));
            assert_eq!((fine.count(), long.count()), (n, n - 10));
            assert_eq!(fine.span, 1925);
            let split = (0..fine.kernels + 4).find(|&i| fine.knots[i] != long.knots[i]);
            assert_eq!(split.map(|i| fine.knots[i - 1]), Some(807));
        }
    }

    /// A split that would need more regressors than the wire holds is refused, by name.
    #[test]
    fn a_split_past_the_wires_regressors_is_refused() {
        let spec = DirectSpec {
            knot_cap: 40,
            ..DirectSpec::default_for(0.05, false, 1.0)
        };
        let e = spec.validate().expect_err("too many regressors");
        assert_eq!(e.field, "knot_cap", "{e}");
        assert!(DirectSpec::default_for(0.05, false, 1.0).validate().is_ok());
    }

    #[test]
    fn no_split_no_coarsening() {
        let (_, long) = layouts();
        assert!(Coarsen::new(&long, &long).is_none());
    }
}
