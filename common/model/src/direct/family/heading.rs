//! The family for a heading: z = course + ∫u + x + noise, with x a member of the sea
//! family ([`super::spectrum`]: the wave-induced yaw) and u a slowly varying turn rate of
//! Gaussian correlation σ_u² e^{−α_u τ²} (the drift). A heading has no finite variance, so
//! the fit works on the increments of its block means, which are stationary; their mean
//! is the mean turn rate (fitted by GLS as a level channel's mean is).
//!
//! Why the drift must be in the model: over a one-second horizon the turn rate's
//! departure from its mean over the record moves a heading by as much as the wave part
//! (σ_u = 0.05 °/s against a 1 s limit of 0.033° on the rough preset's yaw); a predictor
//! that treats the mean rate as known extrapolates the record's mean rate instead of the
//! current one. The drift adds two axes to the grid: α_u and the ratio ρ = σ_u²/σ_x²
//! (σ_x² the wave part's variance), both geometric.

#[cfg(doc)]
use super::likelihood::block_correlation_stages;
use super::likelihood::{
    block_correlations, block_mean, climb, gls_loglik, keep, spread, Fit, RunningMean, Tables,
};
use super::spectrum::{self, GRID_LEN, RESPONSE_LEN};
use std::sync::Arc;

/// α_u of the turn rate's correlation e^{−α_u τ²}: 0.0005–0.008 s⁻² (correlation times
/// 45 s down to 11 s).
pub const DRIFT_ALPHA_AXIS: (f64, f64, usize) = (0.0005, 2.0, 5);
/// ρ = σ_u²/σ_x² in s⁻²: 10⁻⁴ … 3.3 (the presets' yaw: 0.007 rough, 0.028 moderate).
pub const DRIFT_RATIO_AXIS: (f64, f64, usize) = (1e-4, 2.0, 16);
/// Shapes × drifts.
pub const HEADING_LEN: usize = GRID_LEN * DRIFT_ALPHA_AXIS.2 * DRIFT_RATIO_AXIS.2;
/// κ = Var x₂/Var x₁ of a share ([`Share`]): 0.02 … 1.3.
pub const SHARE_AXIS: (f64, f64, usize) = (0.02, 2.0, 7);
/// A share must raise the log-likelihood by this much to be kept (three more parameters:
/// Akaike's 1 per parameter, a little more so that noise does not add one). Measured on
/// the adaptation table: 4 → 141 of 144 ratios within 1.2×, 8 → 140, 16 → 137 (yaw 24,
/// 23, 20 of 24); 16 would win back the calm preset's steady yaw (1.068 → ~1.060× at 1 s).
const SHARE_GAIN: f64 = 4.0;

/// A second component of a heading's wave part, a member of the response sub-grid at
/// κ = Var x₂/Var x₁: the share of roll that a ship's yaw holds (the presets mix 5 % of
/// the roll into the yaw). Why: without it the family's one shape straddles the yaw's
/// own peak and the roll's, and the bank's β alone was at 1.21× the limit pooled after a
/// moderate → rough change (1.08× on the same seas simulated without the share; the
/// adaptation table's 12 runs, docs/skill.md, *Adaptation*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Share {
    pub shape: spectrum::Shape,
    pub ratio: f64,
}

/// Natural-log standard deviation of the turn-rate prior ([`DriftPrior`]) on α_u and on
/// σ_u². Measured in the adaptation table's yaw (48 ratios, seeds 1–12): pooled 1.070
/// without the prior; 0.35 → 1.055, 0.5 → 1.052, 0.7 → 1.057, 1.0 → 1.058 (the record's
/// weight [`PRIOR_WEIGHT`] 0.2; 0.1 → 1.053, 0.35 → 1.060 with 0.5).
const PRIOR_SD: f64 = 0.5;
/// Weight of each fit's own turn rate in the running estimate (the mean of the fits so
/// far until there are 1/PRIOR_WEIGHT of them).
const PRIOR_WEIGHT: f64 = 0.2;
/// Fits seen before the running estimate becomes a prior.
const PRIOR_FITS: u32 = 3;
/// The prior's σ_u² is the running arithmetic mean of the fits' own σ_u² times this.
///
/// Why a mean of σ_u² and not of its log, and why more than the mean: a record of
/// 50–100 s holds two to four of the turn rate's correlation times, and the mean turn
/// rate, fitted with it, takes the slow part of the turn rate's excursion with it; so each
/// fit sees less of σ_u² than there is, and where the record happens to be a quiet spell
/// it sees almost none. The rough preset's steady yaw, 1200 s, seeds 1–3 (σ_u² 2.5·10⁻³
/// (°/s)²): the fits' σ_u² had an arithmetic mean of 0.69–0.82× the truth and a geometric
/// mean of 0.50–0.61×; the first fits of a run (50 s records) saw as little as 1/300 of
/// it (moderate → rough at 200 s, seed 30). The turn rate itself (simulated alone, seeds
/// 1, 2, 30, 1200 s): its variance about each 100 s record's mean averaged 0.57–0.72×
/// σ_u². The geometric mean, which a few such spells pull down by orders of magnitude,
/// centred the prior at half the truth; the prior then held the fits after a change of
/// sea state at a turn rate too quiet for the new record (seed 30 at 200 s: 1.28× the limit at
/// 1 s, 1.15× with the arithmetic mean, 1.09× with this factor). Measured in the
/// adaptation table's yaw (seeds 1–12 / 13–24 / 25–36, 48 ratios each, pooled RMS and
/// within 1.2×): the geometric mean 1.043 / 1.080 / 1.058 and 136 of 144; the
/// arithmetic mean ×1 1.040 / 1.075 / 1.045, 138; ×1.5 (kept) 1.032 / 1.068 / 1.044, 140;
/// ×2 1.034 / 1.064 / 1.043, 140; ×3 1.033 / 1.067 / 1.048, 140. ×1.5 centres the prior
/// nearest the truth (1.03–1.23× on the steady runs above).
pub const DRIFT_VAR_BIAS: f64 = 1.5;

/// A prior on a heading's turn rate from the fits before: about the running mean of
/// their ln α_u and the running mean of their σ_u² (the turn rate's own variance, ρ·σ_x²,
/// which a change of sea state does not move) times [`DRIFT_VAR_BIAS`], [`PRIOR_SD`] wide
/// in the logs.
///
/// Why: a record of 50–100 s holds two or three of the turn rate's excursions (its
/// correlation time is tens of seconds), so each fit's drift scattered over a factor of
/// a hundred in σ_u² and sixteen in α_u (the rough preset's yaw, seed 12: σ_u 0.006–0.10
/// °/s for the true 0.05), and at 1 s ahead the drift moves a heading as much as the
/// waves do. With the true drift imposed the bank's β alone went from 1.107/1.164× the
/// limit at 0.5/1.0 s to 1.017/1.032× (that run, 150–400 s); with this prior 1.030/1.060×
/// (with the geometric mean of σ_u², before DRIFT_VAR_BIAS).
/// The running estimate is fed each fit's drift by its record alone
/// ([`IncrementFit::free_drift`]), not the drift the prior pulled: fed the pulled one,
/// the first fits' σ_u of 0.003 °/s held every later fit near it (moderate → rough at
/// 200 s, seed 8: 1.12 → 1.28× the limit 60–120 s after the change).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftPrior {
    pub ln_alpha: f64,
    pub ln_var: f64,
}

impl DriftPrior {
    /// −ln of the prior density (up to a constant) of a turn rate of correlation α and
    /// variance `var`.
    pub(super) fn penalty(&self, alpha: f64, var: f64) -> f64 {
        if !(var > 0.0 && alpha > 0.0) {
            return 0.0;
        }
        let (a, v) = (alpha.ln() - self.ln_alpha, var.ln() - self.ln_var);
        0.5 * (a * a + v * v) / (PRIOR_SD * PRIOR_SD)
    }
}

/// The running estimate of a heading's turn rate over its fits ([`DriftPrior`]): the
/// running mean of ln α_u and of σ_u².
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriftRecord {
    mean: RunningMean<2>,
}

impl DriftRecord {
    /// Adds one fit's own turn rate (α_u, σ_u²); ignored unless both are positive and
    /// finite.
    pub fn push(&mut self, alpha: f64, var: f64) {
        if var > 0.0 {
            self.mean.push([alpha.ln(), var], PRIOR_WEIGHT);
        }
    }

    /// The prior for the next fit, once PRIOR_FITS fits have been seen.
    pub fn prior(&self) -> Option<DriftPrior> {
        self.mean
            .after(PRIOR_FITS)
            .map(|[ln_alpha, var]| DriftPrior {
                ln_alpha,
                ln_var: (DRIFT_VAR_BIAS * var).ln(),
            })
    }
}

/// The turn rate of a heading's member: correlation ratio · e^{−ατ²} relative to the wave
/// part's variance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drift {
    pub alpha: f64,
    pub ratio: f64,
}

impl Drift {
    /// One-sided spectral density of the unit-variance turn rate at ω (rad/s).
    pub fn rate_density(alpha: f64, w: f64) -> f64 {
        (-w * w / (4.0 * alpha)).exp() / (std::f64::consts::PI * alpha).sqrt()
    }
}

/// (shape index, drift α index, drift ratio index) of a heading grid index.
pub fn unindex(i: usize) -> (usize, usize, usize) {
    let shape = i % GRID_LEN;
    let rest = i / GRID_LEN;
    (shape, rest % DRIFT_ALPHA_AXIS.2, rest / DRIFT_ALPHA_AXIS.2)
}

pub fn index(shape: usize, ka: usize, kr: usize) -> usize {
    (kr * DRIFT_ALPHA_AXIS.2 + ka) * GRID_LEN + shape
}

/// Member indices ([`member`]) fit in a usize.
const _: () = assert!(
    (HEADING_LEN as u128) * (1 + SHARE_AXIS.2 as u128 * RESPONSE_LEN as u128) <= usize::MAX as u128
);

/// A member: a heading grid index and, if any, its share's (response shape, κ index).
fn member(single: usize, share: Option<(usize, usize)>) -> usize {
    match share {
        None => single,
        Some((shape2, kk)) => single + HEADING_LEN * (1 + kk * RESPONSE_LEN + shape2),
    }
}

/// The heading grid index and the share of member index `m` ([`member`]).
fn unmember(m: usize) -> (usize, Option<(usize, usize)>) {
    let (single, rest) = (m % HEADING_LEN, m / HEADING_LEN);
    if rest == 0 {
        return (single, None);
    }
    let r = rest - 1;
    (single, Some((r % RESPONSE_LEN, r / RESPONSE_LEN)))
}

/// Whether `m` is a member index ([`member`]) of the grid.
fn in_grid(m: usize) -> bool {
    let (_, share) = unmember(m);
    share.is_none_or(|(_, kk)| kk < SHARE_AXIS.2)
}

/// Calls `f` with the neighbours of member `m`: its heading index's ([`neighbours`]),
/// then its share's ([`share_neighbours`]).
fn member_neighbours(m: usize, f: &mut dyn FnMut(usize)) {
    let (single, share) = unmember(m);
    neighbours(single, &mut |j| f(member(j, share)));
    share_neighbours(m, f);
}

/// Calls `f` with the neighbours of member `m` along its share's axes: the shape's (axes
/// only) and κ.
fn share_neighbours(m: usize, f: &mut dyn FnMut(usize)) {
    let (single, share) = unmember(m);
    if let Some((shape2, kk)) = share {
        spectrum::for_each_neighbour(shape2, true, |s2| f(member(single, Some((s2, kk)))));
        if kk > 0 {
            f(member(single, Some((shape2, kk - 1))));
        }
        if kk + 1 < SHARE_AXIS.2 {
            f(member(single, Some((shape2, kk + 1))));
        }
    }
}

/// The drift of heading grid index `i`.
pub fn drift(i: usize) -> Drift {
    let (_, ka, kr) = unindex(i);
    Drift {
        alpha: spectrum::axis(DRIFT_ALPHA_AXIS, ka),
        ratio: spectrum::axis(DRIFT_RATIO_AXIS, kr),
    }
}

/// Calls `f` with the neighbours of heading grid index `i` along the axes: the shape's
/// (in its sub-grid), then α_u's and ρ's.
fn neighbours(i: usize, f: &mut dyn FnMut(usize)) {
    let (shape, ka, kr) = unindex(i);
    spectrum::for_each_neighbour(shape, true, |s| f(index(s, ka, kr)));
    if ka > 0 {
        f(index(shape, ka - 1, kr));
    }
    if ka + 1 < DRIFT_ALPHA_AXIS.2 {
        f(index(shape, ka + 1, kr));
    }
    if kr > 0 {
        f(index(shape, ka, kr - 1));
    }
    if kr + 1 < DRIFT_RATIO_AXIS.2 {
        f(index(shape, ka, kr + 1));
    }
}

/// Correlations of the increments of block means (d samples at dt) of ∫u for a
/// unit-variance turn rate of each α on the axis: ∫ S_u(ω)/ω² |D(ω)|² 2(1 − cos ωT)
/// cos(ωkT) dω, T = d·dt, by the midpoint rule on a fine uniform grid (the integrand is
/// smooth and tends to S_u(0)·T² at ω = 0).
fn drift_correlations(dt: f64, d: usize, blocks: usize) -> Vec<f64> {
    let big_t = d as f64 * dt;
    let mut out = vec![0.0; DRIFT_ALPHA_AXIS.2 * blocks];
    for (ka, row) in out.chunks_mut(blocks).enumerate() {
        let alpha = spectrum::axis(DRIFT_ALPHA_AXIS, ka);
        let top = 10.0 * (2.0 * alpha).sqrt();
        let steps = 5_000;
        let dw = top / steps as f64;
        for q in 0..steps {
            let w = (q as f64 + 0.5) * dw;
            let x = 0.5 * w * dt;
            let dir = (d as f64 * x).sin() / (d as f64 * x.sin());
            let diff = 2.0 * (1.0 - (w * big_t).cos()) / (w * w);
            let s = Drift::rate_density(alpha, w) * dir * dir * diff * dw;
            let (c1, mut prev, mut cur) = ((w * big_t).cos(), (w * big_t).cos(), 1.0);
            for r in row.iter_mut() {
                *r += s * cur;
                let next = 2.0 * c1 * cur - prev;
                prev = cur;
                cur = next;
            }
        }
    }
    out
}

/// A fixed-size memo of one fit's evaluations (open addressing on the grid index; no
/// allocation per fit).
struct Memo {
    keys: Vec<u64>,
    vals: Vec<(f64, f64, f64, f64)>,
}

impl Memo {
    const SIZE: usize = 8192;
    fn new() -> Self {
        Memo {
            keys: vec![u64::MAX; Self::SIZE],
            vals: vec![(0.0, 0.0, 0.0, 0.0); Self::SIZE],
        }
    }
    fn clear(&mut self) {
        self.keys.fill(u64::MAX);
    }
    fn slot(&self, i: usize) -> (usize, bool) {
        let mut h = (i.wrapping_mul(0x9E37_79B9)) % Self::SIZE;
        for _ in 0..Self::SIZE {
            match self.keys[h] {
                k if k == i as u64 => return (h, true),
                u64::MAX => return (h, false),
                _ => h = (h + 1) % Self::SIZE,
            }
        }
        (usize::MAX, false)
    }
}

/// Maximum-likelihood fit of the heading family to the increments of `blocks` block
/// means of `d` samples.
pub struct IncrementFit {
    d: usize,
    blocks: usize,
    /// The sea family's increment correlations (GRID_LEN × blocks) and level variances.
    corr: Arc<[f64]>,
    var: Arc<[f64]>,
    drift: Vec<f64>,
    /// The turn rate's prior for the next fit ([`DriftPrior`]).
    prior: Option<DriftPrior>,
    /// The last fit's turn rate by its record alone ([`Self::free_drift`]).
    free: Option<(f64, f64)>,
    // scratch
    y: Vec<f64>,
    gamma: Vec<f64>,
    phi: Vec<f64>,
    scratch: Vec<f64>,
    memo: Memo,
}

impl IncrementFit {
    pub fn new(dt: f64, d: usize, blocks: usize) -> Self {
        Self::with_tables(dt, d, blocks, block_correlations(dt, d, blocks, true))
    }

    /// The same with the stage's tables ([`block_correlation_stages`], differenced).
    pub(super) fn with_tables(dt: f64, d: usize, blocks: usize, tables: Tables) -> Self {
        let (corr, var) = tables;
        IncrementFit {
            d,
            blocks,
            corr,
            var,
            drift: drift_correlations(dt, d, blocks),
            prior: None,
            free: None,
            y: vec![0.0; blocks - 1],
            gamma: vec![0.0; blocks - 1],
            phi: vec![0.0; blocks - 1],
            scratch: vec![0.0; 2 * (blocks - 1)],
            memo: Memo::new(),
        }
    }

    /// Samples one fit uses.
    pub fn window(&self) -> usize {
        self.blocks * self.d
    }

    /// The turn-rate prior of the following fits (None: the record alone).
    pub fn set_prior(&mut self, prior: Option<DriftPrior>) {
        self.prior = prior;
    }

    /// The last fit's turn rate by its record alone, (α_u, σ_u²): with a prior, the drift
    /// of the grid that is most likely at the fit's wave part without the prior
    /// ([`Self::unpenalised_drift`]); else the fit's own. None before a fit, or after one
    /// that failed.
    pub fn free_drift(&self) -> Option<(f64, f64)> {
        self.free
    }

    /// Block length in samples.
    pub fn block(&self) -> usize {
        self.d
    }

    /// Fits the newest `window()` samples (`lag(k)` = the unwrapped heading k steps
    /// back); the fit's `scale2` is σ_x², `mean` the mean increment of the block means
    /// (the mean turn rate × d·dt) and `mean_var` its variance. None if flat.
    pub fn fit(
        &mut self,
        lag: impl Fn(usize) -> f64,
        noise_var: f64,
        warm: Option<usize>,
    ) -> Option<Fit> {
        let (d, nb) = (self.d, self.blocks);
        let mut last = block_mean(&lag, d, nb, 0);
        for (b, y) in self.y.iter_mut().enumerate() {
            let next = block_mean(&lag, d, nb, b + 1);
            *y = next - last;
            last = next;
        }
        let block_noise = noise_var.max(0.0) / d as f64;
        let var = spread(&self.y, block_noise)?;
        self.memo.clear();
        let mut best: [(f64, usize); 4] = [(f64::NEG_INFINITY, 0); 4];
        let warm = warm.filter(|m| in_grid(*m));
        if let Some((i, _)) = warm.map(unmember) {
            best[0] = (self.evaluate(i, var, block_noise).0, i);
        } else {
            spectrum::for_each_coarse(|i| {
                for kr in (1..DRIFT_RATIO_AXIS.2).step_by(4) {
                    let j = index(i, 2, kr);
                    keep(&mut best, self.profile(j, var, block_noise, false).0, j);
                }
            });
        }
        self.free = None;
        let single = climb(
            self,
            &best,
            |fit, j| fit.evaluate(j, var, block_noise).0,
            neighbours,
        );
        if !single.0.is_finite() {
            return None;
        }
        let top = self.add_share(single, warm, var, block_noise);
        let (loglik, scale2, mean, mean_var) = self.evaluate(top.1, var, block_noise);
        let (i, share) = unmember(top.1);
        let (shape, _, _) = unindex(i);
        let own = drift(i);
        self.free = match self.prior {
            Some(_) => self.unpenalised_drift(top.1, var, block_noise),
            None => Some((own.alpha, own.ratio * scale2)),
        };
        Some(Fit {
            index: top.1,
            shape: spectrum::grid_shape(shape),
            drift: Some(own),
            share: share.map(|(shape2, kk)| Share {
                shape: spectrum::grid_shape(shape2),
                ratio: spectrum::axis(SHARE_AXIS, kk),
            }),
            scale2,
            mean,
            mean_var,
            loglik,
        })
    }

    /// The best member with a share that climbs from the single-shape fit `single`, if
    /// it beats `single` by SHARE_GAIN; else `single`. The climb starts from the warm
    /// start's share if it had one, else from the best two of a coarse pass over the
    /// response shapes (every 4th Tp, 3rd Tn and 3rd ζ: 147) at the middle κ, as the
    /// share of `single` and of the best Gaussian shape ([`Self::gaussian_main`]); it
    /// moves the share first, then everything.
    ///
    /// Why a warm fit without a share searches too: the first fit after a change of sea
    /// state (50 s of record) often finds none, and the later, longer fits that climbed
    /// from it stayed without (the adaptation table's yaw: 21 of 24 ratios within 1.2× with
    /// only cold fits searching, 24 with every fit that has no share; docs/skill.md).
    fn add_share(
        &mut self,
        single: (f64, usize),
        warm: Option<usize>,
        var: f64,
        block_noise: f64,
    ) -> (f64, usize) {
        let mut best: [(f64, usize); 4] = [(f64::NEG_INFINITY, 0); 4];
        if let Some((_, Some(share))) = warm.map(unmember) {
            let m = member(single.1, Some(share));
            keep(&mut best, self.evaluate(m, var, block_noise).0, m);
        } else {
            let kk = SHARE_AXIS.2 / 2;
            let gaussian = self.gaussian_main(single.1, var, block_noise);
            for main in std::iter::once(single.1).chain(gaussian) {
                spectrum::for_each_response((4, 3, 3), |shape2| {
                    let m = member(main, Some((shape2, kk)));
                    keep(&mut best, self.profile(m, var, block_noise, false).0, m);
                });
            }
        }
        best[2].0 = f64::NEG_INFINITY;
        best[3].0 = f64::NEG_INFINITY;
        let eval = |fit: &mut Self, m: usize| fit.evaluate(m, var, block_noise).0;
        let share = climb(self, &best, eval, share_neighbours);
        let none = (f64::NEG_INFINITY, 0);
        let top = climb(self, &[share, none, none, none], eval, member_neighbours);
        if top.0.is_finite() && top.0 > single.0 + SHARE_GAIN {
            top
        } else {
            single
        }
    }

    /// When the single-shape fit `single` is a response shape, the best Gaussian shape
    /// with its drift: a coarse pass (every 2nd period and α: 231 shapes), then a climb.
    /// [`Self::add_share`] searches a share for it as well.
    ///
    /// Why: a single response shape with a sharp resonance (ζ 0.04) fits a Gaussian wave
    /// part plus the roll's share better than the Gaussian alone, so the share was only
    /// ever searched for that resonance, and the climbs never leave the response grid
    /// (the preset's yaw is Gaussian, 8 s, plus 5 % of the roll). Measured in the
    /// adaptation table: yaw pooled 1.082 → 1.071 (seeds 1–6), 1.085 → 1.070 (seeds
    /// 7–12); within 1.2× the oracle 22 → 24 of 24 (seeds 1–6).
    fn gaussian_main(&mut self, single: usize, var: f64, block_noise: f64) -> Option<usize> {
        let (shape, ka, kr) = unindex(single);
        if shape >= RESPONSE_LEN {
            return None;
        }
        let none = (f64::NEG_INFINITY, 0);
        let mut start = [none; 4];
        spectrum::for_each_gaussian(0, (2, 2), |g| {
            let j = index(g, ka, kr);
            keep(&mut start, self.profile(j, var, block_noise, false).0, j);
        });
        let eval = |fit: &mut Self, j: usize| fit.evaluate(j, var, block_noise).0;
        let best = climb(self, &[start[0], none, none, none], eval, neighbours);
        best.0.is_finite().then_some(best.1)
    }

    /// The drift of member `m`'s wave part that the record alone makes most likely,
    /// (α_u, σ_u²), without the prior: all 80 drifts of the grid at the moment estimate of
    /// the scale, then the best four at the likelihood update.
    ///
    /// Why not all 80 at the update: that raised the heading's cost per sample from 1.83×
    /// to 1.97× its bank-less run (18.6 µs of the 20 µs budget, `cargo bench -p
    /// swellcast-model --bench direct_step`) for the same ratios. Measured in the
    /// adaptation table's yaw (seeds 1–12, 48 ratios): pooled 1.050 and 48 within 1.2×;
    /// the best at the moment estimate alone 1.053 and 47; a climb from `m` along the
    /// drift's axes stayed near the prior's pull, 1.056 and 47.
    fn unpenalised_drift(&mut self, m: usize, var: f64, block_noise: f64) -> Option<(f64, f64)> {
        let prior = self.prior.take();
        let (single, share) = unmember(m);
        let (shape, _, _) = unindex(single);
        let none = (f64::NEG_INFINITY, 0);
        let mut start = [none; 4];
        for ka in 0..DRIFT_ALPHA_AXIS.2 {
            for kr in 0..DRIFT_RATIO_AXIS.2 {
                let j = member(index(shape, ka, kr), share);
                keep(&mut start, self.profile(j, var, block_noise, false).0, j);
            }
        }
        let mut top = (f64::NEG_INFINITY, 0, 0.0);
        for (_, j) in start.into_iter().filter(|(ll, _)| ll.is_finite()) {
            let (ll, c, _, _) = self.profile(j, var, block_noise, true);
            if ll > top.0 {
                top = (ll, j, c);
            }
        }
        let (ll, top, c) = top;
        self.prior = prior;
        let d = drift(unmember(top).0);
        ll.is_finite().then_some((d.alpha, d.ratio * c))
    }

    fn evaluate(&mut self, i: usize, var: f64, block_noise: f64) -> (f64, f64, f64, f64) {
        let (slot, hit) = self.memo.slot(i);
        if hit {
            return self.memo.vals[slot];
        }
        let v = self.profile(i, var, block_noise, true);
        if slot != usize::MAX {
            self.memo.keys[slot] = i as u64;
            self.memo.vals[slot] = v;
        }
        v
    }

    /// Profile log-likelihood of heading grid point `i` as in the level fit: at the
    /// moment estimate of σ_x² and (with `update`) at its likelihood update.
    fn profile(
        &mut self,
        i: usize,
        var: f64,
        block_noise: f64,
        update: bool,
    ) -> (f64, f64, f64, f64) {
        let bad = (f64::NEG_INFINITY, 0.0, 0.0, 0.0);
        let (single, share) = unmember(i);
        let (shape, ka, _) = unindex(single);
        let (nb, rho) = (self.blocks, drift(single).ratio);
        let vx = self.var[shape];
        if !(vx.is_finite() && vx > 0.0) {
            return bad;
        }
        let (prior, alpha_u) = (self.prior, drift(single).alpha);
        let penalty = |c: f64| prior.map_or(0.0, |p| p.penalty(alpha_u, rho * c));
        let mut r0 = self.corr[shape * nb] / vx + rho * self.drift[ka * nb];
        if let Some((shape2, kk)) = share {
            let v2 = self.var[shape2];
            if !(v2.is_finite() && v2 > 0.0) {
                return bad;
            }
            r0 += spectrum::axis(SHARE_AXIS, kk) * self.corr[shape2 * nb] / v2;
        }
        if !(r0.is_finite() && r0 > 0.0) {
            return bad;
        }
        let noise0 = 2.0 * block_noise;
        let c0 = ((var - noise0) / r0).max(1e-6 * var / r0);
        let (ll0, quad, mu0, mv0) = self.loglik(i, c0, block_noise);
        let ll0 = ll0 - penalty(c0);
        if !update {
            return (ll0, c0, mu0, mv0);
        }
        let c1 = c0 * quad / self.y.len() as f64;
        let (ll1, _, mu1, mv1) = if c1.is_finite() && c1 > 0.0 {
            let (ll, quad, mu, mv) = self.loglik(i, c1, block_noise);
            (ll - penalty(c1), quad, mu, mv)
        } else {
            bad
        };
        if ll1 > ll0 {
            (ll1, c1, mu1, mv1)
        } else {
            (ll0, c0, mu0, mv0)
        }
    }

    /// γ(k) = c·(r_x(k)/Var x + κ r_x₂(k)/Var x₂ + ρ r_u(k)) (κ = 0 without a share) plus
    /// the block noise's increments (an MA(1): 2σ²/d at lag 0, −σ²/d at lag 1), then
    /// [`gls_loglik`].
    fn loglik(&mut self, i: usize, c: f64, block_noise: f64) -> (f64, f64, f64, f64) {
        let (single, share) = unmember(i);
        let (shape, ka, _) = unindex(single);
        let (nb, rho) = (self.blocks, drift(single).ratio);
        let vx = self.var[shape];
        let rx = &self.corr[shape * nb..(shape + 1) * nb];
        let ru = &self.drift[ka * nb..(ka + 1) * nb];
        for ((g, x), u) in self.gamma.iter_mut().zip(rx).zip(ru) {
            *g = c * (x / vx + rho * u);
        }
        if let Some((shape2, kk)) = share {
            let k2 = c * spectrum::axis(SHARE_AXIS, kk) / self.var[shape2];
            let r2 = &self.corr[shape2 * nb..(shape2 + 1) * nb];
            for (g, x) in self.gamma.iter_mut().zip(r2) {
                *g += k2 * x;
            }
        }
        self.gamma[0] += 2.0 * block_noise;
        if self.gamma.len() > 1 {
            self.gamma[1] -= block_noise;
        }
        gls_loglik(&self.gamma, &self.y, &mut self.phi, &mut self.scratch)
    }
}
