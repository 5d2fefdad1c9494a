//! Which member of the family produced the last minute of a channel: the maximum of the
//! *exact* Gaussian likelihood over the grid ([`super::spectrum`]), the scale profiled.
//!
//! Why exact: the Whittle (periodogram) likelihood of a 60 s record resolves frequency
//! only to 2π/60 s, coarser than the peaks it must place; its fits predicted at 1.2–1.37×
//! (pitch) and 2–3× (roll) the limit where the exact likelihood's were at 1.01–1.03×
//! (docs/research/adaptation/bayes_bound.py). Why block means: the sea lives below
//! 0.4 Hz, so the means of blocks of half a second keep its information while cutting
//! the record to n = 100 values (an O(n²) Durbin–Levinson per shape instead of O(n²) on
//! 1000 samples); the block means of white noise are white, with variance σ²/d.

use super::cells;
use super::shape_prior::ShapePrior;
use super::spectrum::{self, Shape, GRID_LEN};
use crate::direct::rls::dot;
use std::sync::{Arc, Mutex, OnceLock};

/// One stage's tables: the grid's block-mean correlations r_d(k), k < blocks, at unit
/// scale (GRID_LEN × blocks) and each shape's variance ∫S (GRID_LEN).
pub(super) type Tables = (Arc<[f64]>, Arc<[f64]>);

/// The tables of block length `d` and `blocks` blocks — with `differenced`, of the
/// increments of the block means (a heading's stationary part) — computed once per
/// process ([`block_correlation_stages`]).
pub(super) fn block_correlations(dt: f64, d: usize, blocks: usize, differenced: bool) -> Tables {
    block_correlation_stages(dt, &[d], blocks, differenced).remove(0)
}

/// The tables of every block length in `ds`, computed once per process for each (dt, d,
/// blocks, differenced) and together: each shape's cell powers ([`cells::integrate`],
/// the costly part: two spectral densities per cell) serve every stage.
pub(super) fn block_correlation_stages(
    dt: f64,
    ds: &[usize],
    blocks: usize,
    differenced: bool,
) -> Vec<Tables> {
    type Cache = Mutex<Vec<((u64, usize, usize, bool), Tables)>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let key = |d: usize| (dt.to_bits(), d, blocks, differenced);
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    let cached = |d: usize| -> Option<Tables> {
        let c = cache.lock().ok()?;
        c.iter().find(|(k, _)| *k == key(d)).map(|(_, v)| v.clone())
    };
    let missing: Vec<usize> = ds
        .iter()
        .copied()
        .filter(|d| cached(*d).is_none())
        .collect();
    if !missing.is_empty() {
        let edges = cells::edges();
        let quads: Vec<Quadrature> = missing
            .iter()
            .map(|d| Quadrature::new(&edges, dt, *d, blocks, differenced))
            .collect();
        let mut out: Vec<Vec<f64>> = missing
            .iter()
            .map(|_| vec![0.0; GRID_LEN * blocks])
            .collect();
        let mut var = vec![0.0; GRID_LEN];
        let mut power = vec![0.0; edges.len() - 1];
        for (i, v) in var.iter_mut().enumerate() {
            cells::integrate(&spectrum::grid_shape(i), &edges, &mut power);
            *v = power.iter().sum();
            for (q, o) in quads.iter().zip(out.iter_mut()) {
                q.correlation(&power, &mut o[i * blocks..(i + 1) * blocks]);
            }
        }
        let var: Arc<[f64]> = var.into();
        if let Ok(mut c) = cache.lock() {
            for (d, o) in missing.iter().zip(out) {
                c.push((key(*d), (o.into(), var.clone())));
            }
        }
    }
    ds.iter()
        .map(|d| {
            cached(*d).unwrap_or_else(|| {
                // The cache's lock was poisoned: compute this stage alone, uncached.
                let edges = cells::edges();
                let q = Quadrature::new(&edges, dt, *d, blocks, differenced);
                let mut o = vec![0.0; GRID_LEN * blocks];
                let mut var = vec![0.0; GRID_LEN];
                let mut power = vec![0.0; edges.len() - 1];
                for (i, v) in var.iter_mut().enumerate() {
                    cells::integrate(&spectrum::grid_shape(i), &edges, &mut power);
                    *v = power.iter().sum();
                    q.correlation(&power, &mut o[i * blocks..(i + 1) * blocks]);
                }
                (o.into(), var.into())
            })
        })
        .collect()
}

/// The block-mean correlation integral r_d(k) = ∫ S(ν) |D(ν)|² cos(ν k d dt) dν, D the
/// block mean's transfer function, over log-spaced cells: S integrated over each cell
/// (Simpson), |D|² and the cosine at its centre. Why cells and not a fine uniform grid:
/// every estimator and predictor process computes the grid's correlations at start-up,
/// and on a uniform 0.002 rad/s grid that took seconds of CPU each (the pipeline's
/// services missed their start gate); the cells' line spectrum keeps every Toeplitz
/// matrix positive definite.
struct Quadrature {
    blocks: usize,
    /// Per cell q and lag k: |D(ν_q)|² cos(ν_q k d dt) ([q · blocks + k]), so a shape's
    /// row is a sum of scaled table rows (vectorisable; no recurrence per shape).
    table: Vec<f64>,
}

impl Quadrature {
    /// `differenced`: of the increments of the block means, |1 − e^{−iνd·dt}|² more.
    fn new(edges: &[f64], dt: f64, d: usize, blocks: usize, differenced: bool) -> Self {
        let q = edges.len() - 1;
        let mut table = vec![0.0; q * blocks];
        for (k, e) in edges.windows(2).enumerate() {
            let w = cells::centre(e);
            let x = 0.5 * w * dt;
            let dir = (d as f64 * x).sin() / (d as f64 * x.sin());
            let mut weight = dir * dir;
            if differenced {
                weight *= 2.0 * (1.0 - (w * d as f64 * dt).cos());
            }
            for (j, t) in table[k * blocks..(k + 1) * blocks].iter_mut().enumerate() {
                *t = weight * (w * (j * d) as f64 * dt).cos();
            }
        }
        Quadrature { blocks, table }
    }

    /// r_d(k) at unit scale of the shape whose cell powers are `power` into `row`.
    fn correlation(&self, power: &[f64], row: &mut [f64]) {
        row.fill(0.0);
        for (p, t) in power.iter().zip(self.table.chunks_exact(self.blocks)) {
            if *p == 0.0 {
                continue;
            }
            for (r, c) in row.iter_mut().zip(t) {
                *r += p * c;
            }
        }
    }
}

/// The best member found, its profiled scale (Hs² · gain²) and mean.
#[derive(Debug, Clone, Copy)]
pub struct Fit {
    pub index: usize,
    pub shape: Shape,
    /// A heading's turn rate ([`super::heading`]); None for a level channel.
    pub drift: Option<super::heading::Drift>,
    /// A heading's second wave component, if the fit found one ([`super::heading`]).
    pub share: Option<super::heading::Share>,
    pub scale2: f64,
    /// GLS mean of the record (in the units of the samples given to [`BlockFit::fit`]).
    pub mean: f64,
    /// Its variance (the sea's shape known).
    pub mean_var: f64,
    pub loglik: f64,
}

pub struct BlockFit {
    d: usize,
    blocks: usize,
    corr: Arc<[f64]>,
    // scratch
    y: Vec<f64>,
    gamma: Vec<f64>,
    phi: Vec<f64>,
    scratch: Vec<f64>,
    /// Memo of one fit: profile log-likelihood, scale, mean and the mean's variance of
    /// each shape (NaN: not yet).
    seen: Vec<(f64, f64, f64, f64)>,
    /// The shape prior of the following fits ([`ShapePrior`]).
    prior: ShapePrior,
    /// The last fit's shape by its record alone ([`Self::free_shape`]).
    free: Option<Shape>,
}

impl BlockFit {
    /// Fits records of `blocks` means of `d` samples at interval `dt`.
    pub fn new(dt: f64, d: usize, blocks: usize) -> Self {
        Self::with_tables(d, blocks, block_correlations(dt, d, blocks, false))
    }

    /// The same with the stage's tables ([`block_correlation_stages`], not differenced).
    pub(super) fn with_tables(d: usize, blocks: usize, tables: Tables) -> Self {
        BlockFit {
            d,
            blocks,
            corr: tables.0,
            y: vec![0.0; blocks],
            gamma: vec![0.0; blocks],
            phi: vec![0.0; blocks],
            scratch: vec![0.0; 2 * blocks],
            seen: vec![(f64::NAN, 0.0, 0.0, 0.0); GRID_LEN],
            prior: ShapePrior::default(),
            free: None,
        }
    }

    /// Samples one fit uses (`blocks · d`).
    pub fn window(&self) -> usize {
        self.blocks * self.d
    }

    /// The shape prior of the following fits (the default: none).
    pub fn set_prior(&mut self, prior: ShapePrior) {
        self.prior = prior;
    }

    /// The last fit's shape by its record alone (the likelihood's maximum without the
    /// prior, which is what the prior's record is fed); None before a fit, or after one
    /// that failed.
    pub fn free_shape(&self) -> Option<Shape> {
        self.free
    }

    /// Fits the newest `window()` samples, `lag(k)` being the sample k steps back (0 =
    /// newest), with white noise of variance `noise_var`. None if the record is flat.
    /// `warm`: a grid point to climb from instead of the coarse pass (the previous fit of
    /// the same sea: a tenth of the cost). With a prior ([`Self::set_prior`]) the fit is
    /// the penalised likelihood's maximum, climbed from the likelihood's own and from the
    /// prior's centres.
    pub fn fit(
        &mut self,
        lag: impl Fn(usize) -> f64,
        noise_var: f64,
        warm: Option<usize>,
    ) -> Option<Fit> {
        let (d, nb) = (self.d, self.blocks);
        for (b, y) in self.y.iter_mut().enumerate() {
            *y = block_mean(&lag, d, nb, b);
        }
        let block_noise = noise_var.max(0.0) / d as f64;
        self.free = None;
        let var = spread(&self.y, block_noise)?;
        self.seen.fill((f64::NAN, 0.0, 0.0, 0.0));
        // Coarse pass ([`spectrum::for_each_coarse`]), unless warm.
        let mut best: [(f64, usize); 4] = [(f64::NEG_INFINITY, 0); 4];
        if let Some(i) = warm.filter(|i| *i < GRID_LEN) {
            best[0] = (self.evaluate(i, var, block_noise).0, i);
        } else {
            spectrum::for_each_coarse(|i| keep(&mut best, self.rank(i, var, block_noise), i));
        }
        // Hill-climb at full resolution from the four best coarse points; a warm fit
        // moves along the axes only (6 neighbours, not 26).
        let axes_only = warm.is_some();
        let top = climb(
            self,
            &best,
            |fit, i| fit.evaluate(i, var, block_noise).0,
            |i, f| spectrum::for_each_neighbour(i, axes_only, f),
        );
        if !top.0.is_finite() {
            return None;
        }
        self.free = Some(spectrum::grid_shape(top.1));
        let prior = self.prior;
        let top = if prior.is_active() {
            let penalised = |fit: &mut Self, i: usize| fit.penalised(i, var, block_noise);
            let mut starts: [(f64, usize); 4] = [(f64::NEG_INFINITY, 0); 4];
            starts[0] = (penalised(self, top.1), top.1);
            for c in prior.centres().into_iter().flatten() {
                let ll = penalised(self, c);
                keep(&mut starts, ll, c);
            }
            climb(self, &starts, penalised, |i, f| {
                spectrum::for_each_neighbour(i, axes_only, f)
            })
        } else {
            top
        };
        if !top.0.is_finite() {
            return None;
        }
        let (loglik, scale2, mean, mean_var) = self.evaluate(top.1, var, block_noise);
        let shape = self.between_points(top.1, var, block_noise);
        Some(Fit {
            index: top.1,
            shape,
            drift: None,
            share: None,
            scale2,
            mean,
            mean_var,
            loglik,
        })
    }

    /// The maximum between the grid's points: along each axis, the vertex of the parabola
    /// through the (penalised) log-likelihood of grid point `i` and its two neighbours,
    /// within half a step of `i` (0 where `i` is at the grid's edge or the parabola is not
    /// concave); the scale stays the one profiled at `i`.
    ///
    /// Why: the grid's steps (Tn 10 %, ζ 40 %) cost a projection up to several per cent
    /// where the data place the shape better (the rough roll, moderate → rough at 250 s,
    /// seed 27, 60–120 s after the change, the bank's β alone at 1.0 s: at the true shape
    /// 1.246× the limit, at the grid point nearest to it 1.278×; its fits on the grid
    /// 1.351×, between the points 1.254×). The neighbours along the axes are in the fit's
    /// memo already (the climb stopped at `i`), so this costs three parabolas.
    fn between_points(&mut self, i: usize, var: f64, block_noise: f64) -> Shape {
        let score = |fit: &mut Self, j: usize| fit.penalised(j, var, block_noise);
        let centre = score(self, i);
        let mut offset = [0.0; 3];
        for (a, o) in offset.iter_mut().enumerate() {
            let (Some(lo), Some(hi)) = (
                spectrum::axis_neighbour(i, a, -1),
                spectrum::axis_neighbour(i, a, 1),
            ) else {
                continue;
            };
            let (l, h) = (score(self, lo), score(self, hi));
            let curvature = l - 2.0 * centre + h;
            if l.is_finite() && h.is_finite() && centre.is_finite() && curvature < 0.0 {
                *o = (0.5 * (l - h) / curvature).clamp(-0.5, 0.5);
            }
        }
        spectrum::shape_between(i, offset)
    }

    /// The profile log-likelihood of grid shape `i` less the shape prior's penalty (0
    /// without a prior): what the fit maximises.
    fn penalised(&mut self, i: usize, var: f64, block_noise: f64) -> f64 {
        self.evaluate(i, var, block_noise).0 - self.prior.penalty(&spectrum::grid_shape(i))
    }

    /// Profile log-likelihood of grid shape `i` and its scale: two Durbin–Levinson
    /// passes, at the moment estimate of the scale and at its likelihood update ĉ =
    /// c·Q/(n − 1) (the restricted likelihood's, [`reml_loglik`]; exact when the noise is
    /// negligible). Memoised per fit.
    fn evaluate(&mut self, i: usize, var: f64, block_noise: f64) -> (f64, f64, f64, f64) {
        if !self.seen[i].0.is_nan() {
            return self.seen[i];
        }
        let best = self.profile(i, var, block_noise);
        self.seen[i] = best;
        best
    }

    /// The coarse pass's cheaper score: the likelihood at the moment estimate of the
    /// scale alone (one Durbin–Levinson pass instead of two).
    fn rank(&mut self, i: usize, var: f64, block_noise: f64) -> f64 {
        let r0 = self.corr[i * self.blocks];
        if r0.is_nan() || r0 <= 0.0 {
            return f64::NEG_INFINITY;
        }
        let c0 = ((var - block_noise) / r0).max(1e-6 * var / r0);
        self.loglik(i, c0, block_noise).0
    }

    fn profile(&mut self, i: usize, var: f64, block_noise: f64) -> (f64, f64, f64, f64) {
        let nb = self.blocks;
        let r0 = self.corr[i * nb];
        if r0.is_nan() || r0 <= 0.0 {
            return (f64::NEG_INFINITY, 0.0, 0.0, 0.0);
        }
        let c0 = ((var - block_noise) / r0).max(1e-6 * var / r0);
        let (ll0, quad, mu0, mv0) = self.loglik(i, c0, block_noise);
        let c1 = c0 * quad / nb.saturating_sub(1).max(1) as f64;
        let (ll1, _, mu1, mv1) = if c1.is_finite() && c1 > 0.0 {
            self.loglik(i, c1, block_noise)
        } else {
            (f64::NEG_INFINITY, 0.0, 0.0, 0.0)
        };
        if ll1 > ll0 {
            (ll1, c1, mu1, mv1)
        } else {
            (ll0, c0, mu0, mv0)
        }
    }

    /// Exact Gaussian restricted log-likelihood (constants dropped) of the block means
    /// under γ(k) = c·r_i(k) + noise·δ_k, the mean estimated by generalised least squares,
    /// its quadratic form Q = (y − μ̂)ᵀΓ⁻¹(y − μ̂), μ̂ and its variance 1/(1ᵀΓ⁻¹1)
    /// ([`reml_loglik`]).
    ///
    /// Why GLS and not the record's mean: a minute of a narrow-band sea does not average
    /// out (part cycles), and the family has no power at 0 Hz, so subtracting the
    /// record's mean leaves an offset the model calls impossible (every fit then ran to
    /// the grid's longest periods). The GLS mean uses the sea's shape to see through the
    /// cycles; an unknown mean left to the regressors instead would cost the projected
    /// predictor 1.12/1.21× on the rough roll (basis.py with a random level).
    fn loglik(&mut self, i: usize, c: f64, block_noise: f64) -> (f64, f64, f64, f64) {
        let nb = self.blocks;
        let r = &self.corr[i * nb..(i + 1) * nb];
        for (g, x) in self.gamma.iter_mut().zip(r) {
            *g = c * x;
        }
        self.gamma[0] += block_noise;
        reml_loglik(&self.gamma, &self.y, &mut self.phi, &mut self.scratch)
    }
}

/// The mean of block `b` (0 = the oldest) of the `blocks` blocks of `d` samples that end
/// at the newest sample, `lag(k)` being the sample k steps back. Shared by the level fit
/// (the block means) and the heading's (their increments).
pub(super) fn block_mean(lag: &impl Fn(usize) -> f64, d: usize, blocks: usize, b: usize) -> f64 {
    let first = (blocks - 1 - b) * d;
    (first..first + d).map(lag).sum::<f64>() / d as f64
}

/// The variance of the record `y` about its mean, or None if the record is flat: not
/// above a thousandth of the block means' noise `block_noise` (nothing to fit).
pub(super) fn spread(y: &[f64], block_noise: f64) -> Option<f64> {
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let var = y.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n;
    (var.is_finite() && var > 1e-3 * block_noise && var > f64::MIN_POSITIVE).then_some(var)
}

/// Exact Gaussian log-likelihood (constants dropped) of `y` under the Toeplitz covariance
/// `g` (g.len() ≥ y.len()) with the mean profiled out by generalised least squares: (log
/// likelihood, Q = (y − μ̂)ᵀΓ⁻¹(y − μ̂), μ̂, Var μ̂ = 1/(1ᵀΓ⁻¹1)). Durbin–Levinson: the
/// innovations of y and of the vector of ones whiten both at once, O(n²); `phi` is scratch
/// of y's length, `scratch` of twice it.
///
/// Why written this way: it is most of a fit's cost (a fit evaluates it for hundreds of
/// shapes), and each order's two sums are chains of dependent adds. Held as reversed
/// copies of g and y, they are forward dot products with [`dot`]'s four partial
/// sums; the order-k coefficients are updated in place pairwise (no copy of the previous
/// order); Σφ (the innovation of the ones) follows from Σφ of the order before, and the
/// log-determinant is the logarithm of a product of the innovation variances, taken when
/// the product nears the ends of the floating-point range, not a logarithm per order.
pub(super) fn gls_loglik(
    g: &[f64],
    y: &[f64],
    phi: &mut [f64],
    scratch: &mut [f64],
) -> (f64, f64, f64, f64) {
    let bad = (f64::NEG_INFINITY, f64::INFINITY, 0.0, 0.0);
    let nb = y.len();
    if nb == 0 || g.len() < nb || phi.len() < nb || scratch.len() < 2 * nb {
        return bad;
    }
    // gr[m] = g[nb − 1 − m], yr[m] = y[nb − 1 − m]
    let (gr, yr) = scratch[..2 * nb].split_at_mut(nb);
    for (r, x) in gr.iter_mut().zip(g[..nb].iter().rev()) {
        *r = *x;
    }
    for (r, x) in yr.iter_mut().zip(y.iter().rev()) {
        *r = *x;
    }
    let mut v = g[0];
    if v.is_nan() || v <= 0.0 {
        return bad;
    }
    let (mut syy, mut sy1, mut s11) = (y[0] * y[0] / v, y[0] / v, 1.0 / v);
    // log det Γ = Σ ln v_k: the logarithm of the product of the v_k, taken whenever the
    // product leaves [1e-100, 1e100] (a v_k outside it is taken alone), so the product
    // stays normal.
    let (mut logdet, mut vprod) = (0.0, 1.0);
    let mut take = |v: f64| {
        if (1e-100..=1e100).contains(&v) {
            vprod *= v;
            if !(1e-100..=1e100).contains(&vprod) {
                logdet += f64::ln(vprod);
                vprod = 1.0;
            }
        } else {
            logdet += v.ln();
        }
    };
    take(v);
    let mut sum_phi = 0.0;
    for k in 1..nb {
        // κ_k = (γ(k) − Σ_{j<k} φ_{k−1,j} γ(k − j)) / v_{k−1}; γ(k − 1 − i) = gr[nb − k + i]
        let kap = (g[k] - dot(&phi[..k - 1], &gr[nb - k..nb - 1])) / v;
        // φ_{k,j} = φ_{k−1,j} − κ φ_{k−1,k−j}, in place in pairs (j, k − j)
        let (lo, hi) = phi[..k - 1].split_at_mut((k - 1) / 2);
        for (a, b) in lo.iter_mut().zip(hi.iter_mut().rev()) {
            (*a, *b) = (*a - kap * *b, *b - kap * *a);
        }
        if (k - 1) % 2 == 1 {
            hi[0] -= kap * hi[0];
        }
        phi[k - 1] = kap;
        sum_phi = sum_phi * (1.0 - kap) + kap;
        v *= 1.0 - kap * kap;
        if v.is_nan() || v <= 0.0 {
            return bad;
        }
        take(v);
        // innovations of y (y[k − 1 − i] = yr[nb − k + i]) and of the ones
        let e = y[k] - dot(&phi[..k], &yr[nb - k..]);
        let e1 = 1.0 - sum_phi;
        syy += e * e / v;
        sy1 += e * e1 / v;
        s11 += e1 * e1 / v;
    }
    let logdet = logdet + vprod.ln();
    let mu = sy1 / s11;
    let quad = (syy - sy1 * mu).max(0.0);
    if !(quad.is_finite() && mu.is_finite() && logdet.is_finite()) {
        return bad;
    }
    (-0.5 * (logdet + quad), quad, mu, 1.0 / s11)
}

/// [`gls_loglik`] restricted (REML): the likelihood of the record's contrasts, which do
/// not depend on the mean, −½(ln det Γ + Q + ln 1ᵀΓ⁻¹1); the same tuple otherwise.
///
/// Why: with the mean profiled out the plain likelihood is that of a record whose mean
/// is known to be the one that fits it best, so it credits a shape for the part of the
/// record that the mean absorbs. That part is largest where a shape puts power near 0 Hz
/// (long periods, broad peaks): 40–100 s of a narrow-band sea hold only a few cycles.
/// The ln 1ᵀΓ⁻¹1 term charges a shape for the mean it lets float. Measured in the
/// adaptation table (launch/adaptation-table.sh, seeds 13–48, 864 ratios): 841 → 845
/// within 1.2× the limit, the deformation channels' pooled ratios up to 0.012 nearer
/// (docs/research/adaptation/README.md, *Session 19*). A heading's fit keeps the plain
/// likelihood: its turn-rate prior's [`super::heading::DRIFT_VAR_BIAS`] was measured with
/// it, and restricted, the yaw's 192 ratios were 187 within 1.2× with that bias and 188
/// with none, against 188.
pub(super) fn reml_loglik(
    g: &[f64],
    y: &[f64],
    phi: &mut [f64],
    scratch: &mut [f64],
) -> (f64, f64, f64, f64) {
    let (ll, quad, mu, mean_var) = gls_loglik(g, y, phi, scratch);
    if !(mean_var > 0.0 && mean_var.is_finite()) {
        return (f64::NEG_INFINITY, f64::INFINITY, 0.0, 0.0);
    }
    (ll + 0.5 * mean_var.ln(), quad, mu, mean_var)
}

/// The running mean of N values over fits, each fit's weight `weight` (or 1/(fits + 1)
/// while that is larger: the plain mean of the first 1/`weight` fits). Shared by a
/// heading's turn-rate prior (ln α_u, and σ_u² itself) and a level channel's shape prior
/// (its parameters' logs), which are the same estimate of different parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct RunningMean<const N: usize> {
    mean: [f64; N],
    fits: u32,
}

impl<const N: usize> Default for RunningMean<N> {
    fn default() -> Self {
        RunningMean {
            mean: [0.0; N],
            fits: 0,
        }
    }
}

impl<const N: usize> RunningMean<N> {
    /// Adds one fit's values; ignored unless all are finite.
    pub(super) fn push(&mut self, values: [f64; N], weight: f64) {
        if !values.iter().all(|x| x.is_finite()) {
            return;
        }
        let w = weight.max(1.0 / (f64::from(self.fits) + 1.0));
        for (m, x) in self.mean.iter_mut().zip(values) {
            *m += w * (x - *m);
        }
        self.fits = self.fits.saturating_add(1);
    }

    /// The means, once at least `fits` fits have been added.
    pub(super) fn after(&self, fits: u32) -> Option<[f64; N]> {
        (self.fits >= fits).then_some(self.mean)
    }
}

/// Keeps (ll, i) in `best` (the four best so far, best first) if it beats the worst.
pub(super) fn keep(best: &mut [(f64, usize); 4], ll: f64, i: usize) {
    if ll > best[3].0 {
        best[3] = (ll, i);
        best.sort_by(|a, b| b.0.total_cmp(&a.0));
    }
}

/// Hill-climbs from each finite start in `best` to a local maximum of `eval` over the
/// grid points `neighbours` offers (it calls its argument with each), and returns the
/// best point reached ((−∞, 0) if no start is finite). Shared by the level and the
/// heading fit, which differ in their grid's neighbours and their evaluation.
pub(super) fn climb<S>(
    this: &mut S,
    best: &[(f64, usize); 4],
    mut eval: impl FnMut(&mut S, usize) -> f64,
    neighbours: impl Fn(usize, &mut dyn FnMut(usize)),
) -> (f64, usize) {
    let mut top = (f64::NEG_INFINITY, 0usize);
    for &(ll0, start) in best {
        if !ll0.is_finite() {
            continue;
        }
        let (mut here, mut ll) = (start, ll0);
        loop {
            let mut step = (ll, here);
            neighbours(here, &mut |j| {
                let v = eval(this, j);
                if v > step.0 {
                    step = (v, j);
                }
            });
            if step.1 == here {
                break;
            }
            (ll, here) = step;
        }
        if ll > top.0 {
            top = (ll, here);
        }
    }
    top
}
