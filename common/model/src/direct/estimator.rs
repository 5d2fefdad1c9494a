//! [`DirectEstimator`]: the estimator half of the direct model (the pipeline's estimator
//! process runs it and publishes [`DirectParams`]).
//!
//! Two banks of coefficients run side by side: the long bank over every regressor and
//! the short bank over the prefix of φ that spans 10 s; a third, the family bank
//! ([`super::family`]), derives β from a sea-response spectrum fitted to the last 50 s.
//! The published β is their per-horizon convex combination (Bates–Granger weights,
//! `Combination`: family against short, that pair against long).
//!
//! Per sample t: (1) record the out-of-sample predictions of every horizon by both banks
//! and their combination, made with parameters through t − 1 as the forecaster makes
//! them (up to rounding); (2) for every h whose target z_t − z_{t−h} just arrived, score
//! the predictions made at t − h and update each bank's β_h ← β_h + g_{t−h}(y −
//! φ_{t−h}ᵀβ_h) with its stored shared gain (exact RLS per horizon, see [`super::rls`]),
//! then publish the combination; (3) update each bank's shared P with φ_t; (4) when the
//! last horizon of origin t − H is scored, update the rate and acceleration error
//! variances from the derivatives (local quartic fits, [`super::stencil`]) of that
//! origin's error path. After a change of sea state (and at start-up) the long bank waits
//! for its kernels to hold only the current sea (`DirectEstimator::detect_change`).
//!
//! Limits are honest: the variances are exponentially weighted means of a-priori errors,
//! minus the white sensor noise that the measured target contains (noise variance
//! estimated as E[(Δ³z)²]/20: Δ³ of a 20 Hz sea is dominated by the noise).

use super::coarsen::Coarsen;
use super::ewma::{clean_sd, Ewma, NoiseEstimate};
use super::family::deferred::{DeferredBank, Installed};
use super::params::{DirectFlags, DirectParams};
use super::regressors::{Layout, Regressors};
use super::restart::RestartBank;
use super::rls::{dot, SharedGain};
use super::safe::SafePredictor;
use super::stencil::{self, Stencils};
use super::unwrap::Unwrapper;
use super::{DirectSpec, DirectSpecError, MAX_REGRESSORS, MAX_STEPS};

const RING: usize = MAX_STEPS + 1;
/// A model whose error variance exceeds the hold's by this factor is reset.
const DIVERGED: f64 = 100.0;
/// The short and restart banks' rate and acceleration errors are kept on every this
/// many origins ([`DirectEstimator::derivative_errors`]).
const SPARSE_EVERY: u64 = 4;
/// Time constant of the fallback decision's error averages, seconds.
const QUICK_TAU_S: f64 = 3.0;
/// Fall back when the model's recent error variance exceeds the safe predictor's by this
/// factor; return when it is below the safe predictor's again (hysteresis, so the choice
/// does not chatter).
const FALLBACK_RATIO: f64 = 2.0;
/// In the fallback decision one squared model error counts at most this many times the
/// safe predictor's recent error variance: a few seconds of wild errors at the onset of
/// a turn (measured 5° rms at 1 s ahead) would otherwise keep the model out for the 3 s
/// average's ln(error ratio) time constants after it has recovered (measured: ~18 s
/// instead of ~5 s).
const CHOICE_CLIP: f64 = 10.0;
/// Time constant of a heading's (clipped) model error average in the fallback decision,
/// seconds: a turn starts suddenly and its safe predictor is good, so the fallback
/// follows within a second or two either way (at a 2 °/s turn's onset the 3 s average
/// let 10° errors through at 1 s ahead, this one 2.6°). Level channels keep QUICK_TAU_S:
/// with 1 s their choice chattered where model and hold are close (calm deformation
/// channels, 1.019 → 1.039 × the limit at 0.5 s).
const CHOICE_TAU_HEADING_S: f64 = 1.0;
/// Change detection: when the model's 3 s error variance at the longest horizon exceeds
/// CHANGE_RATIO × its 20 s variance, the sea has changed state; for CHANGE_HOLD_S the RLS
/// forgets with CHANGE_FORGETTING (a 10 s memory at 20 Hz) so the new sea is learnt in
/// well under a minute, then returns to the spec's λ.
const CHANGE_RATIO: f64 = 4.0;
const CHANGE_HOLD_S: f64 = 20.0;
const CHANGE_FORGETTING_TAU_S: f64 = 10.0;
/// After the long bank's restart (see [`DirectEstimator::detect_change`]), the short bank
/// alone is published for this long, then the combination weights take over.
const RELEARN_S: f64 = 30.0;
/// Seconds of model predictions before the model's error statistics start.
const SETTLE_S: f64 = 10.0;
/// Memory (seconds) of the error moments that weigh the long and the short bank.
const COMBINE_TAU_S: f64 = 30.0;
/// The family bank refits every FAMILY_REFIT_S for FAMILY_ADAPT_S after a change (or the
/// start), then every FAMILY_STEADY_REFIT_S; a fit that was rejected, every
/// FAMILY_REJECTED_REFIT_S at most (see [`DirectEstimator::refit_family`]). Why 30 s in a
/// steady sea: a change the detector does not see (a change of scale alone) is caught
/// only by these refits, and one every 60 s left it above 1.2× the limit a minute later
/// (def_bow, adaptation seed 23 at 250 s: 1.27 at 1 s, 1.19 with 30 s; the adaptation
/// table 1122 → 1126 of 1152 within 1.2×). It costs a level channel ~0.7 µs per sample
/// on the bench (docs/skill.md, *Cost*). Rejected fits stay at 60 s: a sea outside the
/// family gains nothing from them. A heading stays at FAMILY_HEADING_STEADY_REFIT_S: its
/// fits are the dearer (30 s took a heading on a simulated sea from 1.5× to 1.9× the
/// cost without its bank, 18.5 µs per sample against the 20 µs budget; the bench's sea
/// report), and its adaptation did not gain (yaw pooled 1.033/1.053 → 1.037/1.057 on
/// adaptation seeds 25–36).
const FAMILY_REFIT_S: f64 = 10.0;
const FAMILY_ADAPT_S: f64 = 120.0;
const FAMILY_STEADY_REFIT_S: f64 = 30.0;
const FAMILY_HEADING_STEADY_REFIT_S: f64 = 60.0;
const FAMILY_REJECTED_REFIT_S: f64 = 60.0;
/// The family bank's record starts this long after a detected change: the detection
/// fires at the first large errors, while the sea is still passing from one state to the
/// other (a fit across that transition is wild: measured Tp 16 s, 40× the power, for the
/// rough sea's 11 s).
const FAMILY_SETTLE_S: f64 = 5.0;
/// At a change of sea state a level channel's family bank serves its last fit rescaled
/// to the variance of this many seconds of newest samples (less the noise) until the new
/// sea's first fit, instead of nothing ([`FamilyBank::rescale`]).
///
/// Why: the first fit needs FAMILY_SETTLE_S and a full first stage (45 s), and where the
/// change is seen late that gap falls inside the minute the adaptation target scores.
/// The late ones are changes of scale that the errors show only weakly: on a
/// deformation channel the sensor noise bounds the error, so four times the variance
/// raised the old β's errors only about twofold (def_bow, moderate → rough at 200 s,
/// seed 38: the first 40 s of the new sea quiet, detected 47 s after the change, first
/// fit at 92 s). The old shape at the new scale is that sea's predictor when only the
/// scale changed, and it is weighed against the short bank (primed on the last 3.2 s)
/// as any fit is.
///
/// [`FamilyBank::rescale`]: super::family::FamilyBank::rescale
const RESCALE_S: f64 = 10.0;
/// A refit of a bank whose weight had fallen below this starts its evidence afresh: a
/// wild fit (a sea outside the family, the passage between two seas) would otherwise keep
/// a good successor out for minutes of the 30 s memory.
const FAMILY_REJECTED: f64 = 0.05;
/// The family bank is published only once its errors have been scored for about this
/// long (its combination's weight of evidence): a fit of a sea outside the family (two
/// pure sines, measured) could otherwise be published at full weight before its first
/// error arrives, and its errors tripped the RLS reset.
const FAMILY_EVIDENCE_S: f64 = 3.0;

/// The frozen candidate is dropped (weight 0) while its out-of-sample mean square error
/// exceeds FROZEN_CUT × the pair's, and published alone while the pair's exceeds
/// FROZEN_CUT × its own. Why: the Bates–Granger weight of a much worse member is its
/// errors' regression on the other's, estimated from 30 s of errors that overlap by the
/// horizon: at 1 s it scattered by ±0.05–0.1 around 0, and the old sea's bank is many
/// times worse on the new sea, so a weight of 0.1 cost more than the pair's whole error
/// (pitch, moderate → rough at 200 s, seed 1, 1.0 s ahead: 1.28 → 1.15× the limit with
/// this cut alone; pooled pitch 1.099 → 1.078 in the adaptation table).
const FROZEN_CUT: f64 = 4.0;

/// The family bank's own change detection: its errors at the check horizon, each over
/// the error variance its fit expects
/// ([`super::family::FamilyBank::expected_error_var`]), averaged over FAMILY_WATCH_S.
/// Once that ratio has been at most FAMILY_CONSISTENT (the sea is the one fitted), a
/// rise above FAMILY_CHANGE_RATIO is a change of sea state. Why: the model's
/// own detector compares 3 s of errors with their 20 s mean, and a change whose errors
/// grow over several seconds never reaches its ratio (moderate → rough at 200 s: pitch
/// not detected, 1.17/1.31× the limit a minute later, docs/skill.md); the fit's expected
/// error is an absolute reference that does not follow the new sea. A bank that was never
/// consistent (a sea outside the family, a wild fit) does not detect anything.
///
/// A heading's reference is the larger of the installed fit's expected error variance
/// and the previous fit's of the same sea. Why: a single refit's expectation carries the
/// scatter of a 100 s estimate (the 1st percentile of consecutive fits' ratio 0.76–0.82
/// on every channel), and a heading's squared errors run at 1.15× its fits' expectation
/// (level channels 1.07–1.09×; moderate seed 1, 10 200 s), so after a refit that expected
/// 25–35 % less than the one before, the next wave group read as a change. Stationary
/// simulated seas, yaw, 10 200 s each, calm/moderate/rough seeds 1–8
/// (`examples/false_changes.rs`): 7 false changes in 24 runs → 2 (both at a ratio of
/// 4.00–4.03). Not for level channels: they declared none on stationary seas either way
/// (all five, seeds 1–2 of each preset), and with the rule their rows of the adaptation
/// table moved by chaos alone (1126 → 1124 of 1152 within 1.2× for the whole table, one
/// seed set's def_transverse at the deadline, pooled, 1.191 → 1.208).
const FAMILY_WATCH_S: f64 = 10.0;
const FAMILY_CONSISTENT: f64 = 2.0;
const FAMILY_CHANGE_RATIO: f64 = 4.0;

/// Out-of-sample error moments of the two banks at one horizon, and the convex weight
/// of the long bank that minimises the combined error variance (Bates–Granger):
/// w = (s₂₂ − s₁₂)/(s₁₁ + s₂₂ − 2s₁₂), clamped to [0, 1].
#[derive(Debug, Clone, Copy)]
struct Combination {
    s11: Ewma,
    s22: Ewma,
    s12: Ewma,
}

impl Combination {
    fn new(alpha: f64) -> Self {
        let e = Ewma::new(alpha);
        Combination {
            s11: e,
            s22: e,
            s12: e,
        }
    }
    fn push(&mut self, e_long: f64, e_short: f64) {
        self.s11.push(e_long * e_long);
        self.s22.push(e_short * e_short);
        self.s12.push(e_long * e_short);
    }
    /// Weight of the first bank once its errors carry `evidence` (the weight of its
    /// moments' average), else 0; also 0 when its moments are not finite (a wild fit).
    /// For a candidate bank that must earn its place: the family bank, the frozen one.
    fn weight_after(&self, evidence: f64) -> f64 {
        if self.s11.weight >= evidence && self.s11.mean.is_finite() && self.s12.mean.is_finite() {
            self.weight()
        } else {
            0.0
        }
    }

    /// [`Self::weight_after`], but 0 while the first bank's mean square error exceeds
    /// `cut` × the second's and 1 while the second's exceeds `cut` × the first's (see
    /// FROZEN_CUT).
    fn weight_cut(&self, evidence: f64, cut: f64) -> f64 {
        let w = self.weight_after(evidence);
        if w == 0.0 {
            w
        } else if self.s11.mean > cut * self.s22.mean {
            0.0
        } else if self.s22.mean > cut * self.s11.mean {
            1.0
        } else {
            w
        }
    }

    /// Weight of the long bank (1 before any data).
    fn weight(&self) -> f64 {
        let (a, b, c) = (self.s11.mean, self.s22.mean, self.s12.mean);
        let d = a + b - 2.0 * c;
        if self.s11.weight > 0.0 && d > 0.0 && d.is_finite() {
            ((b - c) / d).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }
}

/// Counters of what the estimator did with its input.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DirectCounters {
    pub accepted: u64,
    pub rejected: u64,
    pub resets: u64,
    pub fallbacks: u64,
    /// Changes of sea state detected (each starts a spell of fast forgetting).
    pub changes: u64,
    /// Fits of the family bank (each a search of its grid or a climb, milliseconds).
    pub family_fits: u64,
}

/// One horizon's RLS update β ← β + g(y − φᵀβ) with a stored shared gain; false if the
/// result is not finite.
fn rls_step(beta: &mut [f64], phi: &[f64], gain: &[f64], y: f64) -> bool {
    let e = y - dot(phi, beta);
    for (b, g) in beta.iter_mut().zip(gain) {
        *b += g * e;
    }
    e.is_finite() && beta.last().is_some_and(|b| b.is_finite())
}

pub struct DirectEstimator {
    spec: DirectSpec,
    layout: Layout,
    n: usize,
    steps: usize,
    /// Steps beyond the longest reported horizon used only by the stencils.
    reach: usize,
    stencils: Box<Stencils>,
    unwrap: Unwrapper,
    regs: Regressors,
    /// The long bank: every regressor, learnt on the geometric knots (φ_long = Tφ when
    /// φ's long lags are finer, [`Coarsen`]); its β and stored gains are in φ's
    /// coordinates.
    rls: SharedGain,
    coarsen: Option<Box<Coarsen>>,
    /// Scratch: φ_long and the long bank's gain in its own coordinates.
    phi_long: [f64; MAX_REGRESSORS],
    gain_long: [f64; MAX_REGRESSORS],
    /// The short bank: the first `n_short` regressors (the spec's short span). Fewer
    /// coefficients learn faster and carry less estimation noise; the long span is
    /// needed for narrow-band seas. The published β is their per-horizon convex
    /// combination ([`Combination`]); φ_short is a prefix of φ, so the combination is one
    /// β over φ and the forecaster does not know there are two banks.
    rls_short: SharedGain,
    n_short: usize,
    /// Samples the short bank's regressors need: the model is used from then on (the
    /// long bank joins once its kernels are filled, as after a change).
    short_span: usize,
    beta_long: Box<[[f64; MAX_REGRESSORS]; MAX_STEPS]>,
    beta_short: Box<[[f64; MAX_REGRESSORS]; MAX_STEPS]>,
    /// The family bank ([`super::family`], when `family_s` > 0): β of
    /// the parametric sea fitted to the newest 0.8–2 `family_s` of clean record, over the first
    /// `n_family` regressors. It is weighed against the short bank first (`combine_family`,
    /// weight `family_weight`); that pair is then weighed against the long bank
    /// (`combine`), so the published β stays one β over φ.
    /// Its fits run off the sample path and are installed FIT_DELAY samples after they
    /// start ([`super::family::deferred`]).
    family: Option<Box<DeferredBank>>,
    n_family: usize,
    /// The installed fit's expected error variance by horizon (index h).
    family_expected: [f64; MAX_STEPS + 1],
    /// A heading's previous fit's at the detector's horizon, if it was of the current sea
    /// (NaN otherwise, and for a level channel). The detector's reference is the larger
    /// of the two: FAMILY_WATCH_S.
    family_expected_prev: f64,
    /// The family bank had been rejected (every horizon's weight below FAMILY_REJECTED)
    /// when the fit in flight began.
    family_was_rejected: bool,
    /// The installed β is a rescaled stand-in for the new sea's first fit (RESCALE_S).
    family_stand_in: bool,
    beta_family: Box<[[f64; MAX_REGRESSORS]; MAX_STEPS]>,
    family_ready: bool,
    combine_family: [Combination; MAX_STEPS],
    family_weight: [f64; MAX_STEPS],
    /// First sample of the current sea (the start, or the last detected change): the
    /// family bank fits only samples from here on.
    clean_from: u64,
    next_fit: u64,
    /// The family bank's errors over its fit's expected error variance
    /// (FAMILY_WATCH_S), and whether they have been consistent with the fit.
    family_ratio: Ewma,
    family_consistent: bool,
    /// Multiplier of the adapting refit interval: doubled after each rejected fit.
    family_backoff: f64,
    combine: [Combination; MAX_STEPS],
    /// The long bank's weight in the published β, per horizon.
    weight: [f64; MAX_STEPS],
    /// Ring over origins s (index s % RING): φ_s, g_s, z_s, out-of-sample predictions
    /// of every horizon, and the model's and the hold's errors.
    phi: Box<[[f64; MAX_REGRESSORS]; RING]>,
    gain: Box<[[f64; MAX_REGRESSORS]; RING]>,
    gain_short: Box<[[f64; MAX_REGRESSORS]; RING]>,
    z: [f64; RING],
    valid: [bool; RING],
    /// Every target of the origin was a sample (none imputed): its error path is whole,
    /// and its rate and acceleration errors can be scored.
    complete: [bool; RING],
    /// The origin's published prediction was the safe predictor's (the forecaster's
    /// hold: the parameters it used were warming up or in fallback), by origin mod RING.
    path_hold: [bool; RING],
    /// Samples missing since the last accepted one (each imputed, see [`Self::update`]).
    missing: u64,
    /// A long gap ([`Self::in_long_gap`]): after more missing samples than the predicted
    /// path is long, the imputed history (the path's end, held) is no prediction of the
    /// sea, and the model's β on it was wild (a 10 s gap in the moderate sea's roll: 7.1°
    /// rms at 0.5 s for the 5 s after it, the limits 50× the error for a minute). So for
    /// the short bank's span after it (`regap_left`, samples left) the safe predictor
    /// serves, flagged FALLBACK, and its origins are neither scored nor learnt; then,
    /// until the gap has left the regressors' whole span (`broken_until`), the short bank
    /// alone is published and learnt, the long bank, the family bank and the frozen one
    /// neither serve nor are scored (`long_from`), and the family's record starts after
    /// the gap (`clean_from`).
    regap_left: u64,
    broken_until: u64,
    /// The published β are the short bank's alone because of a long gap (`broken_until`;
    /// set by [`Self::publish_beta`]), and so were origin s's predictions (by s mod RING).
    /// Why kept apart: the limits must be the served predictor's. Scored into the
    /// combination's statistics, the short bank's errors after a 10 s roll outage left
    /// the limits 5–10 % narrow for 30 s (the combination's errors before the gap, with a
    /// 20 s memory), then too wide for 20 s when the combination came back
    /// (`examples/outages.rs`).
    serving_short: bool,
    /// Samples accepted since the last long gap (`usize::MAX` before any): the safe
    /// predictor's slope uses these only ([`SafePredictor::slope_recent`]).
    real: usize,
    short_alone: [bool; RING],
    /// Serves from its span after a long gap until the short bank's span has refilled
    /// (flagged RESTART; the safe predictor before it).
    restart: RestartBank,
    pred: Box<[[f64; MAX_STEPS]; RING]>,
    pred_long: Box<[[f64; MAX_STEPS]; RING]>,
    pred_short: Box<[[f64; MAX_STEPS]; RING]>,
    pred_family: Box<[[f64; MAX_STEPS]; RING]>,
    /// The family/short pair's prediction (what the long bank is weighed against).
    pred_pair: Box<[[f64; MAX_STEPS]; RING]>,
    family_valid: [bool; RING],
    err: Box<[[f64; MAX_STEPS + 1]; RING]>,
    /// The short bank's errors: its statistics (`short_var`, …) are scored on every origin,
    /// so they are ready when a long gap leaves it alone (`serving_short`).
    err_short: Box<[[f64; MAX_STEPS + 1]; RING]>,
    /// Errors of the safe predictor ([`SafePredictor`]; the hold for a level channel).
    hold: Box<[[f64; MAX_STEPS + 1]; RING]>,
    /// The safe predictor's slope at each origin.
    safe_slope: [f64; RING],
    safe: SafePredictor,
    /// The plain hold's error variance at the check horizon: the divergence bound (a
    /// heading's safe predictor is far better than the hold, and a model that lags a
    /// turn for a few seconds has not diverged).
    hold_raw: Ewma,
    model_var: [Ewma; MAX_STEPS],
    hold_var: [Ewma; MAX_STEPS],
    model_rate: [Ewma; MAX_STEPS],
    hold_rate: [Ewma; MAX_STEPS],
    model_accel: [Ewma; MAX_STEPS],
    hold_accel: [Ewma; MAX_STEPS],
    short_var: [Ewma; MAX_STEPS],
    /// (on every SPARSE_EVERY-th origin, [`Self::derivative_errors`])
    short_rate: [Ewma; MAX_STEPS],
    short_accel: [Ewma; MAX_STEPS],
    /// Origins whose whole error path has been scored.
    scored_paths: u64,
    noise: NoiseEstimate,
    /// Fast (3 s) error variances of model and safe predictor at the longest horizon: the
    /// fallback decision must follow a failure within seconds, not the 20 s of the limits.
    quick_model: Ewma,
    /// The model's error variance with each squared error clipped at CHOICE_CLIP ×
    /// `quick_hold`, over CHOICE_TAU_HEADING_S or QUICK_TAU_S: what the fallback decision compares with
    /// `quick_hold` (the change detection keeps the unclipped 3 s one).
    quick_choice: Ewma,
    quick_hold: Ewma,
    /// Samples left of fast forgetting after a detected change.
    change_left: u64,
    /// Samples left during which the long bank is frozen after a change (its kernels
    /// still reach back to the old sea), then the samples of its relearning during
    /// which only the short bank is published.
    quarantine_left: u64,
    relearn_left: u64,
    /// First origin whose stored long-bank gain belongs to the current long bank.
    long_from: u64,
    /// The long bank as it was when a change of sea state was detected, kept as a
    /// candidate while the long bank is frozen and relearning (`frozen_left` samples):
    /// when the sea changed its scale but not its shape (Hs up, the same ship and
    /// period), its β is still the right one — a linear predictor does not depend on
    /// the scale — while the short bank's 10 s span is too short for a slow sea.
    /// Weighed against the family/short pair on its errors in the new sea
    /// (`combine_frozen`), so a sea that changed shape gives it no weight.
    beta_frozen: Box<[[f64; MAX_REGRESSORS]; MAX_STEPS]>,
    frozen_left: u64,
    combine_frozen: [Combination; MAX_STEPS],
    pred_frozen: Box<[[f64; MAX_STEPS]; RING]>,
    frozen_valid: [bool; RING],
    params: DirectParams,
    counters: DirectCounters,
    /// Samples flagged WARMING_UP (the spec's warm-up, ≤ 60 s; 30 s by default).
    warmup: u64,
    /// Sample at which the model may first be used: the short bank's span, the longest
    /// horizon and SETTLE_S of RLS convergence. Until then the safe predictor is used
    /// (FALLBACK).
    settle: u64,
    t: u64,
    scratch: [f64; MAX_REGRESSORS],
}

impl DirectEstimator {
    pub fn new(spec: &DirectSpec) -> Result<Self, DirectSpecError> {
        spec.validate()?;
        let layout = Layout::new(spec);
        let n = layout.count();
        let coarsen = Coarsen::new(&layout, &Layout::new(&spec.learnt())).map(Box::new);
        let n_long = coarsen.as_ref().map_or(n, |c| c.n_long());
        let (n_short, short_span) = (spec.short_regressors(), spec.short_span_samples());
        let alpha = (spec.dt / spec.residual_tau_s).min(1.0);
        let e = Ewma::new(alpha);
        let sparse = Ewma::new((alpha * SPARSE_EVERY as f64).min(1.0));
        let mut params = DirectParams::empty();
        params.n = n as u16;
        params.steps = spec.steps as u16;
        let warm = (spec.warmup_s / spec.dt).round() as u64;
        let family = DeferredBank::new(spec).map(Box::new);
        let n_family = family.as_ref().map_or(0, |f| f.regressors());
        let first_fit = family.as_ref().map_or(u64::MAX, |f| f.window() as u64);
        let combine = Combination::new((spec.dt / COMBINE_TAU_S).min(1.0));
        Ok(DirectEstimator {
            spec: *spec,
            layout,
            n,
            steps: spec.steps,
            reach: spec.reach(),
            stencils: Stencils::for_spec(spec),
            unwrap: Unwrapper::default(),
            regs: Regressors::new(layout),
            rls: SharedGain::new(n_long, spec.forgetting, 1e4),
            coarsen,
            phi_long: [0.0; MAX_REGRESSORS],
            gain_long: [0.0; MAX_REGRESSORS],
            rls_short: SharedGain::new(n_short, spec.forgetting, 1e4),
            n_short,
            short_span,
            beta_long: Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]),
            beta_short: Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]),
            family,
            n_family,
            family_expected: [f64::NAN; MAX_STEPS + 1],
            family_expected_prev: f64::NAN,
            family_was_rejected: false,
            family_stand_in: false,
            beta_family: Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]),
            family_ready: false,
            combine_family: [combine; MAX_STEPS],
            family_weight: [0.0; MAX_STEPS],
            clean_from: 0,
            next_fit: first_fit,
            family_ratio: Ewma::new((spec.dt / FAMILY_WATCH_S).min(1.0)),
            family_consistent: false,
            family_backoff: 1.0,
            combine: [combine; MAX_STEPS],
            weight: [1.0; MAX_STEPS],
            phi: Box::new([[0.0; MAX_REGRESSORS]; RING]),
            gain: Box::new([[0.0; MAX_REGRESSORS]; RING]),
            gain_short: Box::new([[0.0; MAX_REGRESSORS]; RING]),
            z: [0.0; RING],
            valid: [false; RING],
            complete: [false; RING],
            path_hold: [true; RING],
            missing: 0,
            regap_left: 0,
            broken_until: 0,
            serving_short: false,
            real: usize::MAX,
            short_alone: [false; RING],
            restart: RestartBank::new(spec, alpha, sparse.alpha),
            pred: Box::new([[0.0; MAX_STEPS]; RING]),
            pred_long: Box::new([[0.0; MAX_STEPS]; RING]),
            pred_short: Box::new([[0.0; MAX_STEPS]; RING]),
            pred_family: Box::new([[0.0; MAX_STEPS]; RING]),
            pred_pair: Box::new([[0.0; MAX_STEPS]; RING]),
            family_valid: [false; RING],
            err: Box::new([[0.0; MAX_STEPS + 1]; RING]),
            err_short: Box::new([[0.0; MAX_STEPS + 1]; RING]),
            hold: Box::new([[0.0; MAX_STEPS + 1]; RING]),
            safe_slope: [0.0; RING],
            safe: SafePredictor::new(spec),
            hold_raw: e,
            model_var: [e; MAX_STEPS],
            hold_var: [e; MAX_STEPS],
            model_rate: [e; MAX_STEPS],
            hold_rate: [e; MAX_STEPS],
            model_accel: [e; MAX_STEPS],
            hold_accel: [e; MAX_STEPS],
            short_var: [e; MAX_STEPS],
            short_rate: [sparse; MAX_STEPS],
            short_accel: [sparse; MAX_STEPS],
            scored_paths: 0,
            noise: NoiseEstimate::new(alpha),
            quick_model: Ewma::new((spec.dt / QUICK_TAU_S).min(1.0)),
            quick_choice: Ewma::new(
                (spec.dt
                    / if spec.circular {
                        CHOICE_TAU_HEADING_S
                    } else {
                        QUICK_TAU_S
                    })
                .min(1.0),
            ),
            quick_hold: Ewma::new((spec.dt / QUICK_TAU_S).min(1.0)),
            change_left: 0,
            // At start-up the long bank waits for its kernels exactly as after a change.
            quarantine_left: if n_short < n { layout.span as u64 } else { 0 },
            relearn_left: 0,
            long_from: 0,
            beta_frozen: Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]),
            frozen_left: 0,
            combine_frozen: [combine; MAX_STEPS],
            pred_frozen: Box::new([[0.0; MAX_STEPS]; RING]),
            frozen_valid: [false; RING],
            params,
            counters: DirectCounters::default(),
            warmup: warm,
            settle: short_span as u64 + spec.steps as u64 + (SETTLE_S / spec.dt) as u64,
            t: 0,
            scratch: [0.0; MAX_REGRESSORS],
        })
    }

    pub fn spec(&self) -> &DirectSpec {
        &self.spec
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    pub fn params(&self) -> &DirectParams {
        &self.params
    }

    /// Raw (noise included) out-of-sample error variance of the model at step h.
    pub fn model_error_var(&self, h: usize) -> f64 {
        self.model_var[h - 1].mean
    }

    /// The out-of-sample prediction of z_{s+h} − z_s recorded for origin s (if still held).
    pub fn recorded_prediction(&self, s: u64, h: usize) -> f64 {
        self.pred[(s % RING as u64) as usize][h - 1]
    }

    pub fn counters(&self) -> DirectCounters {
        self.counters
    }

    /// Takes sample t (degrees) and returns the parameters through it.
    ///
    /// A non-finite sample is counted and imputed: its slot of the history holds the
    /// prediction of it that was published from the last accepted sample (z_K plus the
    /// predicted path at the steps since; beyond the path's end, its end), nothing is
    /// learnt or scored from it, and time moves on. Why: the regressors are lags of one
    /// sampling grid. A sample left out joined the samples on either side of it as if they
    /// were one interval apart, and every kernel across the join then saw a sea that does
    /// not exist: one missing roll sample raised the 0.5 s error 7× for 5 s and the limits
    /// 4× for a minute, 20 missing samples (1 s) raised it to 8.7° rms (a pipeline replay
    /// of the moderate sea, session 25). The forecaster imputes the same way
    /// ([`super::forecast::DirectForecaster::step`]).
    pub fn update(&mut self, z_deg: f64) -> &DirectParams {
        if !z_deg.is_finite() {
            self.counters.rejected += 1;
            tracing::debug!(z_deg, "direct estimator: non-finite sample imputed");
            self.impute();
            return &self.params;
        }
        if self.in_long_gap() {
            // the history's short span holds imputed values that are no prediction
            // (beyond the path's end): a warm-up of that span
            self.regap_left = self.short_span as u64;
            self.real = 0;
            self.broken_until = self.t + self.regs.layout().span as u64;
            self.long_from = self.long_from.max(self.broken_until);
            self.clean_from = self.clean_from.max(self.t);
            tracing::info!(
                through = self.t,
                missing = self.missing,
                "direct estimator: long gap, the safe predictor then the restart bank serve while the history refills"
            );
        }
        self.missing = 0;
        self.real = self.real.saturating_add(1);
        self.counters.accepted += 1;
        let z = if self.spec.circular {
            self.unwrap.unwrap(z_deg)
        } else {
            z_deg
        };
        self.regs.push(z);
        let zr = self.regs.newest();
        let t = self.t;
        let slot = (t % RING as u64) as usize;
        self.noise.push(zr);

        // (1) out-of-sample predictions of origin t with β through t − 1.
        let ready = self.regs.filled(self.short_span) && self.regap_left == 0;
        let restarting = self.restart_ready();
        self.regap_left = self.regap_left.saturating_sub(1);
        self.path_hold[slot] = !(ready || restarting) || self.params.uses_fallback();
        self.short_alone[slot] = self.serving_short;
        if ready || restarting {
            self.regs.fill(&mut self.scratch);
            self.restart.predict(slot, &self.scratch, self.steps);
        }
        if restarting {
            // only φ's prefix of the restart bank's span is real samples
            for h in 1..=self.steps {
                self.pred[slot][h - 1] = self.restart.prediction(slot, h);
            }
        }
        if ready {
            let (n, ns, nf) = (self.n, self.n_short, self.n_family);
            for h in 0..self.steps {
                // A frozen long bank's predictions are not published nor scored.
                let pl = if self.quarantine_left == 0 {
                    dot(&self.beta_long[h][..n], &self.scratch[..n])
                } else {
                    0.0
                };
                let ps = dot(&self.beta_short[h][..ns], &self.scratch[..ns]);
                let pf = if self.family_ready {
                    dot(&self.beta_family[h][..nf], &self.scratch[..nf])
                } else {
                    0.0
                };
                let pz = if self.frozen_left > 0 {
                    dot(&self.beta_frozen[h][..n], &self.scratch[..n])
                } else {
                    0.0
                };
                self.pred_frozen[slot][h] = pz;
                // = params.beta[h]·φ, the forecaster's prediction (up to rounding): the
                // published long member is the frozen bank while it serves.
                let (w, u) = (self.weight[h], self.family_weight[h]);
                let pair = u * pf + (1.0 - u) * ps;
                let long = if self.frozen_left > 0 { pz } else { pl };
                self.pred[slot][h] = w * long + (1.0 - w) * pair;
                self.pred_long[slot][h] = pl;
                self.pred_short[slot][h] = ps;
                self.pred_family[slot][h] = pf;
                self.pred_pair[slot][h] = pair;
            }
        }
        let whole = t >= self.broken_until;
        self.family_valid[slot] = ready && self.family_ready && whole;
        self.frozen_valid[slot] = ready && self.frozen_left > 0 && whole;

        // (2) targets that arrived with z_t: score and update β_h.
        let mut finite = true;
        for h in 1..=self.steps {
            if (h as u64) > t {
                break;
            }
            let s = ((t - h as u64) % RING as u64) as usize;
            if !self.valid[s] {
                continue;
            }
            let y = zr - self.z[s];
            let e_oos = y - self.pred[s][h - 1];
            let e_safe = y - h as f64 * self.safe_slope[s];
            let e_short = y - self.pred_short[s][h - 1];
            self.err[s][h] = e_oos;
            self.hold[s][h] = e_safe;
            self.err_short[s][h] = e_short;
            if !self.short_alone[s] {
                self.model_var[h - 1].push(e_oos * e_oos);
            }
            self.short_var[h - 1].push(e_short * e_short);
            finite &= self.restart.score(s, h, y, &self.phi[s]);
            self.hold_var[h - 1].push(e_safe * e_safe);
            if h == self.steps - self.reach {
                self.quick_model.push(e_oos * e_oos);
                self.quick_hold.push(e_safe * e_safe);
                let cap = CHOICE_CLIP * self.quick_hold.mean;
                self.quick_choice.push((e_oos * e_oos).min(cap));
                self.hold_raw.push(y * y);
            }
            let phi = &self.phi[s];
            // Origins of the current long bank only (not frozen, made after its restart).
            if self.family_valid[s] {
                let e_family = y - self.pred_family[s][h - 1];
                self.combine_family[h - 1].push(e_family, y - self.pred_short[s][h - 1]);
                if h == self.steps - self.reach {
                    let ev = self.family_expected[h].max(self.family_expected_prev);
                    if ev.is_finite() && ev > 0.0 {
                        self.family_ratio.push(e_family * e_family / ev);
                    }
                }
            }
            if self.frozen_valid[s] {
                self.combine_frozen[h - 1]
                    .push(y - self.pred_frozen[s][h - 1], y - self.pred_pair[s][h - 1]);
            }
            if self.quarantine_left == 0 && t - h as u64 >= self.long_from {
                self.combine[h - 1]
                    .push(y - self.pred_long[s][h - 1], y - self.pred_pair[s][h - 1]);
                finite &= rls_step(&mut self.beta_long[h - 1][..self.n], phi, &self.gain[s], y);
            }
            let ns = self.n_short;
            finite &= rls_step(
                &mut self.beta_short[h - 1][..ns],
                &phi[..ns],
                &self.gain_short[s],
                y,
            );
        }
        self.publish_beta();

        // (3) shared gain for origin t.
        if ready {
            self.phi[slot] = self.scratch;
            if self.quarantine_left == 0 {
                finite &= match &self.coarsen {
                    Some(c) => {
                        c.coarsen(&self.scratch[..self.n], &mut self.phi_long);
                        let ok = self
                            .rls
                            .update(&self.phi_long[..c.n_long()], &mut self.gain_long);
                        c.expand(&self.gain_long, &mut self.gain[slot]);
                        ok
                    }
                    None => self
                        .rls
                        .update(&self.scratch[..self.n], &mut self.gain[slot]),
                };
            }
            finite &= self
                .rls_short
                .update(&self.scratch[..self.n_short], &mut self.gain_short[slot]);
            finite &= self.restart.learn(slot, &self.scratch);
            self.err[slot][0] = 0.0;
            self.err_short[slot][0] = 0.0;
            self.hold[slot][0] = 0.0;
        }
        // for every accepted sample: what a missing sample after it is imputed from
        self.z[slot] = zr;
        self.safe_slope[slot] = self.safe.slope_recent(&self.regs, self.real);
        self.valid[slot] = ready;
        self.complete[slot] = ready;
        self.refit_family();

        // (4) origin t − H is complete: rate and acceleration errors.
        if t >= self.steps as u64 {
            let s = ((t - self.steps as u64) % RING as u64) as usize;
            if self.valid[s] && self.complete[s] {
                self.derivative_errors(s);
            }
        }

        self.t += 1;
        self.params.through = t;
        self.check(finite);
        self.publish_sd();
        &self.params
    }

    /// More samples are missing than the predicted path is long (see `regap_left`).
    fn in_long_gap(&self) -> bool {
        self.missing as usize > self.steps
    }

    /// The next origin is after a long gap, before the short bank's span has refilled
    /// (`regap_left` > 0), with the restart bank's span of real samples since the gap.
    fn restart_ready(&self) -> bool {
        let since_gap = (self.short_span as u64 + 1).saturating_sub(self.regap_left);
        self.regap_left > 0
            && !self.in_long_gap()
            && self.regs.filled(self.short_span)
            && since_gap >= self.restart.span() as u64
    }

    /// The restart bank has been scored and does better than the safe predictor at the
    /// check horizon (else the safe predictor serves after a gap, as before it).
    fn restart_beats_safe(&self) -> bool {
        let h = self.steps - self.reach - 1;
        let r = self.restart.var[h];
        r.weight > 0.5 && r.mean < self.hold_var[h].mean
    }

    /// The published β: the restart bank's (zero beyond its prefix of φ).
    fn publish_restart_beta(&mut self) {
        let nr = self.restart.regressors().min(self.n);
        for (b, r) in self
            .params
            .beta
            .iter_mut()
            .zip(self.restart.beta.iter())
            .take(self.steps)
        {
            b[..nr].copy_from_slice(&r[..nr]);
            b[nr..self.n].fill(0.0);
        }
    }

    /// A missing sample t (see [`Self::update`]): the history gets its predicted value;
    /// no prediction is recorded for origin t, no target is scored or learnt at t, and the
    /// origins whose target it was lose their rate and acceleration scoring. Before any
    /// sample there is nothing to impute and time does not start.
    fn impute(&mut self) {
        let t = self.t;
        if t == 0 {
            return;
        }
        self.missing += 1;
        self.noise.gap();
        let m = self.missing as usize;
        let last = t - m as u64;
        let s0 = (last % RING as u64) as usize;
        let zr = if m < RING {
            // the path published from the last accepted sample, s0 (its slot not yet
            // overwritten): the safe predictor's, or the model's prediction
            let h = m.min(self.steps);
            let ahead = if self.path_hold[s0] {
                h as f64 * self.safe_slope[s0]
            } else {
                self.pred[s0][h - 1]
            };
            self.z[s0] + ahead
        } else {
            // a gap longer than the ring: the last imputed value (the path's end)
            self.regs.newest()
        };
        self.regs.push(self.regs.origin() + zr);
        let slot = (t % RING as u64) as usize;
        self.valid[slot] = false;
        self.family_valid[slot] = false;
        self.frozen_valid[slot] = false;
        for h in 1..=self.steps.min(t as usize) {
            self.complete[((t - h as u64) % RING as u64) as usize] = false;
        }
        self.t += 1;
        self.params.through = t;
        self.check(true);
        self.publish_sd();
    }

    /// β_h = w_h β_long,h + (1 − w_h)(u_h β_family,h + (1 − u_h) β_short,h) (a bank's
    /// missing regressors have coefficient 0; u_h = 0 until the family bank has a fit).
    fn publish_beta(&mut self) {
        let n = self.n;
        let (ns, nf) = (self.n_short.min(n), self.n_family.min(n));
        let broken = self.t < self.broken_until;
        self.serving_short = broken;
        let short_only = self.quarantine_left > 0 || self.relearn_left > 0 || broken;
        let frozen = self.frozen_left > 0;
        let evidence = 1.0 - (-FAMILY_EVIDENCE_S / COMBINE_TAU_S).exp();
        for h in 0..self.steps {
            let w = if broken {
                0.0
            } else if frozen {
                self.combine_frozen[h].weight_cut(evidence, FROZEN_CUT)
            } else if short_only {
                0.0
            } else {
                self.combine[h].weight()
            };
            let u = if self.family_ready && !broken {
                self.combine_family[h].weight_after(evidence)
            } else {
                0.0
            };
            self.weight[h] = w;
            self.family_weight[h] = u;
            let (b, l, sh, fa) = (
                &mut self.params.beta[h],
                if frozen {
                    &self.beta_frozen[h]
                } else {
                    &self.beta_long[h]
                },
                &self.beta_short[h],
                &self.beta_family[h],
            );
            // Three straight passes (the banks' prefixes), not one loop with a branch
            // per regressor: this runs steps × n times a sample and must vectorise.
            let (cs, cf) = ((1.0 - w) * (1.0 - u), (1.0 - w) * u);
            for (b, l) in b[..n].iter_mut().zip(&l[..n]) {
                *b = w * l;
            }
            for (b, s) in b[..ns].iter_mut().zip(&sh[..ns]) {
                *b += cs * s;
            }
            for (b, f) in b[..nf].iter_mut().zip(&fa[..nf]) {
                *b += cf * f;
            }
        }
    }

    /// Refits the family bank when due: every FAMILY_REFIT_S once its first stage's record
    /// of the current sea is clean, every FAMILY_STEADY_REFIT_S after FAMILY_ADAPT_S (a
    /// heading every FAMILY_HEADING_STEADY_REFIT_S; every FAMILY_REJECTED_REFIT_S while
    /// the fits are rejected). A fit
    /// begun here is installed FIT_DELAY samples later ([`Self::install_family`]).
    fn refit_family(&mut self) {
        self.install_family();
        let Some(bank) = self.family.as_mut() else {
            return;
        };
        let done = self.t + 1;
        if done < self.next_fit
            || done < self.clean_from
            || ((done - self.clean_from) as usize) < bank.window()
            || bank.is_pending()
        {
            return;
        }
        let noise = self.noise.variance();
        // A rescaled stand-in (RESCALE_S) is not the new sea's fit: its weight does not
        // make the first fit a refit of a rejected bank (measured: it did, every fit then
        // restarted its evidence and backed off, and the pitch's bank stayed at weight
        // ~0 after moderate → rough).
        let rejected = !self.family_stand_in
            && self
                .family_weight
                .iter()
                .take(self.steps)
                .all(|u| *u < FAMILY_REJECTED);
        let clean = (done - self.clean_from) as usize;
        self.counters.family_fits += 1;
        // A level channel's refit after a rejected fit searches the whole grid rather
        // than climbing from it: a wild first fit otherwise held every later one in its
        // basin (def_transverse, moderate → rough at 200 s, seed 7: a 40 s fit at the
        // start went to a 17.8 s JONSWAP for the 9 s Gaussian sea, and the warm refits
        // stayed there for the whole run, weight ~0, so the bank's detector never armed:
        // 1.27/1.33× the limit 60–120 s after the change, 1.20/1.23 with this). Not for a
        // heading: its family loses to the short bank for long spells, and the cold
        // refits cost the yaw (seed 3 at 200 s 1.18 → 1.23).
        let was_rejected = self.family_ready && rejected;
        if was_rejected && !self.spec.circular {
            bank.forget();
        }
        bank.begin(self.t, &self.regs, clean, noise);
        self.family_was_rejected = rejected;
        // A refit that follows a rejected fit waits twice as long as the last (up to
        // FAMILY_REJECTED_REFIT_S): a sea outside the family would otherwise cost a fit
        // every 10 s for nothing.
        self.family_backoff = if was_rejected {
            (self.family_backoff * 2.0).min(FAMILY_REJECTED_REFIT_S / FAMILY_REFIT_S)
        } else {
            1.0
        };
        let adapting = done - self.clean_from < (FAMILY_ADAPT_S / self.spec.dt) as u64;
        let every = if adapting {
            (FAMILY_REFIT_S * self.family_backoff).min(FAMILY_REJECTED_REFIT_S)
        } else if was_rejected {
            FAMILY_REJECTED_REFIT_S
        } else if self.spec.circular {
            FAMILY_HEADING_STEADY_REFIT_S
        } else {
            FAMILY_STEADY_REFIT_S
        };
        self.next_fit = done + (every / self.spec.dt).round() as u64;
    }

    /// Installs the family bank's fit in flight when it is due: its β from the next
    /// sample on, and a fresh combination if the bank was not serving (or rejected).
    fn install_family(&mut self) {
        let Some(bank) = self.family.as_mut() else {
            return;
        };
        let before = self.family_expected[self.steps - self.reach];
        let Some(installed) = bank.finish(self.t, &mut self.beta_family, &mut self.family_expected)
        else {
            return;
        };
        let (fit, stand_in) = match installed {
            Installed::Fit(fit) => (fit, false),
            Installed::Rescaled(fit) => (fit, true),
            Installed::Failed => return,
        };
        self.family_expected_prev = if self.family_ready && self.spec.circular {
            before
        } else {
            f64::NAN
        };
        // The new sea's first fit starts its evidence afresh after a rescaled stand-in
        // (RESCALE_S): the stand-in's errors say nothing of it (measured: kept, the
        // combination's memory of a rescaled pitch of the old Tp held the first fits
        // out, pitch pooled 1.03/1.04 → 1.18/1.35 in the adaptation table).
        if !self.family_ready || self.family_was_rejected || self.family_stand_in {
            for c in self.combine_family.iter_mut() {
                *c = Combination::new(c.s11.alpha);
            }
            if self.family_stand_in || self.family_was_rejected {
                // The origins in flight were the stand-in's (or the rejected fit's)
                // predictions: primed below with the new β, they must not also be scored
                // with the old one's as their targets arrive (measured: they were, and
                // after a stand-in the first fits of moderate → rough stayed at weight ~0
                // on the pitch; after a rejected fit, def_mast seed 26 at 200 s
                // 1.13/1.23 → 1.09/1.16 in the adaptation table).
                self.family_valid.fill(false);
            }
            self.prime_family();
        }
        self.family_ready = true;
        self.family_stand_in = stand_in;
        if let Some(f) = fit {
            tracing::debug!(
                stand_in,
                through = self.t,
                shape = ?f.shape,
                share = ?f.share,
                drift = ?f.drift,
                scale2 = f.scale2,
                weight_1s = self.family_weight[(self.steps - self.reach).saturating_sub(1)],
                long_weight_1s = self.weight[(self.steps - self.reach).saturating_sub(1)],
                "family bank refit"
            );
        }
    }

    /// Starts a fresh family combination with the errors the new β would have made on
    /// the origins still in the ring (the last 3.2 s, each horizon whose target has
    /// arrived), against the short bank's recorded ones.
    ///
    /// Why: otherwise the family bank waits FAMILY_EVIDENCE_S plus its horizon for live
    /// errors before it serves, and after a change of sea state those ~4 s are the short
    /// bank's, 1.5–2× the limit. The fit saw most of these samples, but with four
    /// parameters over 50–100 s its in-sample error is nearly the out-of-sample one; a
    /// fit outside the family scores badly here too. The evidence threshold still holds
    /// (the ring gives 2.2 s at 1 s ahead). Measured in the adaptation table (with the
    /// longer projections and FROZEN_CUT): pitch pooled 1.078 → 1.051; for the yaw, once
    /// its family held the share of roll ([`super::family::heading::Share`]), 21 → 23 of
    /// 24 ratios within 1.2× (with an earlier form of the share's search; before the
    /// share, the early weight cost the yaw).
    fn prime_family(&mut self) {
        let t = self.t;
        let nf = self.n_family;
        for age in (1..RING as u64).rev().filter(|a| *a <= t) {
            let origin = t - age;
            let o = (origin % RING as u64) as usize;
            if !self.valid[o] {
                continue;
            }
            for h in 1..=(age as usize).min(self.steps) {
                let target = ((origin + h as u64) % RING as u64) as usize;
                if !self.valid[target] {
                    continue;
                }
                let y = self.z[target] - self.z[o];
                let pf = dot(&self.beta_family[h - 1][..nf], &self.phi[o][..nf]);
                self.combine_family[h - 1].push(y - pf, y - self.pred_short[o][h - 1]);
            }
        }
    }

    /// A family bank fit has begun and is not installed yet (it is due FIT_DELAY samples
    /// after it began).
    pub fn fit_in_flight(&self) -> bool {
        self.family.as_ref().is_some_and(|b| b.is_pending())
    }

    /// Moves the family bank's fits to a worker thread (the estimator service: a fit
    /// then costs the sample only a copy of the record). The parameters do not change.
    /// Fails only if the thread cannot be started; the fits then stay inline.
    pub fn run_fits_on_worker(&mut self) -> std::io::Result<()> {
        match self.family.as_mut() {
            Some(bank) => bank.run_on_worker(),
            None => Ok(()),
        }
    }

    /// The current sea starts at sample `t`: the family bank's fits wait for a clean
    /// record of it.
    fn new_sea(&mut self, t: u64) {
        if let Some(bank) = self.family.as_mut() {
            bank.forget();
        }
        self.clean_from = t;
        self.family_ready = false;
        self.family_backoff = 1.0;
        self.family_ratio = Ewma::new(self.family_ratio.alpha);
        self.family_expected_prev = f64::NAN;
        self.family_consistent = false;
        self.family_weight = [0.0; MAX_STEPS];
        self.next_fit = self
            .family
            .as_ref()
            .map_or(u64::MAX, |f| t + f.window() as u64);
    }

    /// Origin `s`'s rate and acceleration errors (its whole error path has arrived). The
    /// short and restart banks' are kept on every SPARSE_EVERY-th origin only (their
    /// means' weights scaled to the same memory): they serve only after a long gap, and
    /// neighbouring origins' errors are nearly the same numbers; on every origin they
    /// cost ~1 µs per sample (benches/direct_step.rs).
    fn derivative_errors(&mut self, s: usize) {
        self.scored_paths = self.scored_paths.wrapping_add(1);
        let sparse = self.scored_paths.is_multiple_of(SPARSE_EVERY);
        for h in 1..=self.steps - self.reach {
            let (r, a) = (self.stencils.rate(h), self.stencils.accel(h));
            let (e, y, es) = (&self.err[s], &self.hold[s], &self.err_short[s]);
            let er = stencil::apply_slice(r, e);
            let ea = stencil::apply_slice(a, e);
            let yr = stencil::apply_slice(r, y);
            let ya = stencil::apply_slice(a, y);
            if !self.short_alone[s] {
                self.model_rate[h - 1].push(er * er);
                self.model_accel[h - 1].push(ea * ea);
            }
            if sparse {
                let sr = stencil::apply_slice(r, es);
                let sa = stencil::apply_slice(a, es);
                self.short_rate[h - 1].push(sr * sr);
                self.short_accel[h - 1].push(sa * sa);
            }
            self.hold_rate[h - 1].push(yr * yr);
            self.hold_accel[h - 1].push(ya * ya);
        }
        if sparse {
            self.restart
                .derivative_errors(s, self.steps - self.reach, &self.stencils);
        }
    }

    /// The model's own checks: finite numbers, no divergence against the hold, and the
    /// model beating the safe predictor at the longest horizon; otherwise fall back,
    /// flagged.
    fn check(&mut self, finite: bool) {
        let h = self.steps - self.reach - 1;
        let served = if self.serving_short {
            self.short_var[h]
        } else {
            self.model_var[h]
        };
        let (m, hold) = (served.mean, self.hold_raw.mean);
        let diverged = served.weight > 0.5 && m > DIVERGED * hold.max(f64::MIN_POSITIVE);
        if !finite || !m.is_finite() || diverged {
            self.counters.resets += 1;
            tracing::warn!(
                through = self.t - 1,
                "direct model failed its checks: RLS reset"
            );
            self.rls.reset();
            self.rls_short.reset();
            self.restart.reset();
            (self.quarantine_left, self.relearn_left) = (0, 0);
            self.long_from = self.t.max(self.broken_until);
            self.frozen_left = 0;
            self.new_sea(self.t);
            for b in self
                .params
                .beta
                .iter_mut()
                .chain(self.beta_long.iter_mut())
                .chain(self.beta_short.iter_mut())
                .chain(self.beta_family.iter_mut())
            {
                b.fill(0.0);
            }
            for c in self.combine.iter_mut() {
                *c = Combination::new(c.s11.alpha);
            }
            for v in self.model_var.iter_mut().chain(self.short_var.iter_mut()) {
                *v = Ewma::new(v.alpha);
            }
            self.quick_model = self.quick_hold;
            self.quick_choice = self.quick_hold;
            self.params.flags = DirectFlags::RESET | DirectFlags::FALLBACK;
            return;
        }
        let warming = self.t < self.warmup;
        let settling = self.t < self.settle;
        if self.t == self.settle {
            // The errors of the first, unconverged predictions (hold-sized) would
            // otherwise inflate the limits for minutes: restart the model's statistics.
            for v in self
                .model_var
                .iter_mut()
                .chain(self.model_rate.iter_mut())
                .chain(self.model_accel.iter_mut())
                .chain(self.short_var.iter_mut())
                .chain(self.short_rate.iter_mut())
                .chain(self.short_accel.iter_mut())
            {
                *v = Ewma::new(v.alpha);
            }
            self.restart.forget_errors();
        }
        let (qm, qh) = (self.quick_model.mean, self.quick_hold.mean);
        self.detect_change(qm, m);
        let qc = self.quick_choice.mean;
        let was = self.params.flags & DirectFlags::FALLBACK != 0;
        let limit = if was { qh } else { FALLBACK_RATIO * qh };
        let worse = qc.partial_cmp(&limit) == Some(std::cmp::Ordering::Greater);
        let mut flags = 0;
        if warming {
            flags |= DirectFlags::WARMING_UP;
        }
        if !settling && self.restart_ready() && self.restart_beats_safe() {
            flags |= DirectFlags::RESTART;
            self.publish_restart_beta();
        } else if settling || self.regap_left > 0 || self.in_long_gap() {
            // (in a long gap the sample after it is predicted by the safe predictor
            // already)
            flags |= DirectFlags::FALLBACK;
        } else if worse {
            flags |= DirectFlags::FALLBACK;
            if self.params.flags & DirectFlags::FALLBACK == 0 {
                self.counters.fallbacks += 1;
                tracing::info!(
                    through = self.t - 1,
                    "direct model worse than hold: fallback"
                );
            }
        }
        self.params.flags = flags;
    }

    /// Variable forgetting after a change of sea state (see CHANGE_RATIO).
    ///
    /// Why the long bank is frozen and restarted rather than made to forget fast: for a
    /// span (100 s) after the change its kernels mix the old sea's past with the new
    /// sea's present, so every sample of that time is inconsistent data; fitted with any
    /// weight, they kept the long bank 1.5× off the limit 350 s after a change of Hs
    /// alone (measured). The short bank's span (10 s) is clean after its spell of fast
    /// forgetting; it alone is published until the long bank, restarted on clean data,
    /// has had RELEARN_S, then the combination weights decide.
    fn detect_change(&mut self, quick: f64, slow: f64) {
        self.relearn_left = self.relearn_left.saturating_sub(1);
        self.frozen_left = self.frozen_left.saturating_sub(1);
        if self.quarantine_left > 0 {
            self.quarantine_left -= 1;
            if self.quarantine_left == 0 {
                self.rls.reset();
                for b in self.beta_long.iter_mut() {
                    b.fill(0.0);
                }
                for c in self.combine.iter_mut() {
                    *c = Combination::new(c.s11.alpha);
                }
                self.long_from = self.t.max(self.broken_until);
                self.relearn_left = (RELEARN_S / self.spec.dt) as u64;
            }
        }
        // The 20 s statistics restart when the model settles: compare against them only
        // once they hold a full time constant.
        let ready = self.settle + (self.spec.residual_tau_s / self.spec.dt) as u64;
        if self.t < ready {
            return;
        }
        if self.missing > 0 {
            // imputing: the statistics are those before the gap, nothing new to detect
            return;
        }
        let family_change = self.family_watch();
        if (quick > CHANGE_RATIO * slow || family_change) && self.change_left == 0 {
            self.counters.changes += 1;
            tracing::info!(
                through = self.t - 1,
                by_family_bank = family_change,
                "direct model: change of sea state detected"
            );
            self.change_left = (CHANGE_HOLD_S / self.spec.dt) as u64;
            let serving = self.family_ready;
            self.new_sea(self.t + (FAMILY_SETTLE_S / self.spec.dt) as u64);
            if serving && !self.spec.circular {
                self.rescale_family();
            }
            let fast = 1.0 - self.spec.dt / CHANGE_FORGETTING_TAU_S;
            self.rls_short
                .set_forgetting(fast.min(self.spec.forgetting));
            self.restart.set_forgetting(fast.min(self.spec.forgetting));
            if self.n_short < self.n {
                // An established long bank becomes the frozen candidate (during an
                // earlier change's quarantine or relearning the frozen one is older and
                // stays). Not for a heading: its change of regime is a turn, and the old
                // β's constant carries the old rate of turn (measured: a 2 °/s turn
                // 15–60 s after its onset, 1 s ahead, 0.03° rms without the candidate,
                // 0.14° with it).
                let established = self.quarantine_left == 0 && self.relearn_left == 0;
                if self.spec.circular {
                    self.frozen_left = 0;
                } else if established {
                    *self.beta_frozen = *self.beta_long;
                    for c in self.combine_frozen.iter_mut() {
                        *c = Combination::new(c.s11.alpha);
                    }
                }
                if !self.spec.circular && (self.frozen_left > 0 || established) {
                    self.frozen_left = self.layout.span as u64 + (RELEARN_S / self.spec.dt) as u64;
                }
                self.quarantine_left = self.layout.span as u64;
            } else {
                self.rls.set_forgetting(fast.min(self.spec.forgetting));
            }
        } else if self.change_left > 0 {
            self.change_left -= 1;
            if self.change_left == 0 {
                self.rls.set_forgetting(self.spec.forgetting);
                self.rls_short.set_forgetting(self.spec.forgetting);
                self.restart.set_forgetting(self.spec.forgetting);
            }
        }
    }

    /// Starts the rescale of the family bank's last fit to the variance of the newest
    /// RESCALE_S of samples less the noise (see RESCALE_S).
    fn rescale_family(&mut self) {
        let k = (RESCALE_S / self.spec.dt).round() as usize;
        let Some(bank) = self.family.as_mut() else {
            return;
        };
        if k < 2 || !self.regs.filled(k) {
            return;
        }
        let (mut m1, mut m2) = (0.0, 0.0);
        for j in 0..k {
            let z = self.regs.lag(j);
            m1 += z;
            m2 += z * z;
        }
        let noise = self.noise.variance();
        let mean = m1 / k as f64;
        let var = m2 / k as f64 - mean * mean - noise;
        if var > 0.0 && bank.begin_rescale(self.t, var, noise) {
            tracing::debug!(
                through = self.t,
                var,
                "family bank: last fit rescaled to the new sea"
            );
        }
    }

    /// The family bank's change detection (see FAMILY_WATCH_S): true when its errors,
    /// consistent with its fit until now, have risen to FAMILY_CHANGE_RATIO × the fit's.
    fn family_watch(&mut self) -> bool {
        let r = self.family_ratio;
        if r.weight < 1.0 - (-1.0f64).exp() || !r.mean.is_finite() {
            return false;
        }
        // Armed only once the record of the current sea is as long as the longest stage.
        // Why: a fit of 40–90 s misjudges the sea's scale as often as its shape (a quiet
        // spell of wave groups), and the next group then reads as a change: moderate →
        // rough at 250 s, seed 44, roll: the 50 s fit's scale was half the sea's, the
        // bank "detected" a second change 60 s after the first, restarted its record, and
        // the scored minute was the short bank's (1.40/1.73× the limit at 0.5/1.0 s).
        let mature = self.family.as_ref().is_some_and(|b| {
            ((self.t + 1).saturating_sub(self.clean_from) as usize) >= b.longest_window()
        });
        if mature && r.mean <= FAMILY_CONSISTENT {
            self.family_consistent = true;
        }
        self.family_consistent && r.mean > FAMILY_CHANGE_RATIO
    }

    fn publish_sd(&mut self) {
        let nv = self.noise.variance();
        self.params.noise_sd = nv.sqrt();
        let hold = self.params.uses_fallback();
        for h in 1..=self.steps {
            let i = h - 1;
            let (v, r, a) = if hold {
                (self.hold_var[i], self.hold_rate[i], self.hold_accel[i])
            } else if self.params.flags & DirectFlags::RESTART != 0 {
                (
                    self.restart.var[i],
                    self.restart.rate[i],
                    self.restart.accel[i],
                )
            } else if self.serving_short {
                (self.short_var[i], self.short_rate[i], self.short_accel[i])
            } else {
                (self.model_var[i], self.model_rate[i], self.model_accel[i])
            };
            let (tr, ta) = (self.stencils.rate(h), self.stencils.accel(h));
            let sd = |e: Ewma, noise: f64| clean_sd(&e, noise);
            self.params.sd_angle[i] = sd(v, nv);
            // Noise in the measured error path: n_{t+h±k} (and n_{t+h}).
            self.params.sd_rate[i] = sd(r, stencil::noise_gain(tr) * nv);
            self.params.sd_accel[i] = sd(a, stencil::noise_gain(ta) * nv);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Errors e₁ = e₂ + d with d independent of e₂: the Bates–Granger weight of the
    /// first is −Cov(e₂, d)/Var d, which a short sample leaves away from 0; the cut makes
    /// it 0 while the first's mean square error is above FROZEN_CUT × the second's, and
    /// 1 the other way round.
    #[test]
    fn a_much_worse_member_gets_no_weight() {
        // Two deterministic, unrelated uniform(0, 1) sequences (a 64-bit LCG each).
        let noise = |k: usize, seed: f64| {
            let mut x = (k as u64)
                .wrapping_mul(2)
                .wrapping_add((seed as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
            for _ in 0..3 {
                x = x
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
            }
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut c = Combination::new(1.0 / 600.0);
        for k in 0..200 {
            let e2 = noise(k, 1.0) - 0.5;
            // d leans a little against e₂, as a sample's scatter does: w ≈ 0.3/9.
            let d = 3.0 * (noise(k, 7.0) - 0.5) - 0.3 * e2;
            c.push(e2 + d, e2);
        }
        let w = c.weight_after(0.0);
        assert!(w > 0.01, "Bates–Granger weight {w}");
        assert_eq!(c.weight_cut(0.0, FROZEN_CUT), 0.0);
        let mut swapped = Combination::new(1.0 / 600.0);
        for k in 0..200 {
            let e2 = noise(k, 1.0) - 0.5;
            let d = 3.0 * (noise(k, 7.0) - 0.5);
            swapped.push(e2, e2 + d);
        }
        assert_eq!(swapped.weight_cut(0.0, FROZEN_CUT), 1.0);
        // Members of similar error keep their Bates–Granger weight.
        let mut close = Combination::new(1.0 / 600.0);
        for k in 0..200 {
            let e2 = noise(k, 1.0) - 0.5;
            close.push(e2 + 0.3 * (noise(k, 7.0) - 0.5), e2);
        }
        assert_eq!(close.weight_cut(0.0, FROZEN_CUT), close.weight_after(0.0));
        // Without evidence, no weight at all.
        assert_eq!(Combination::new(0.01).weight_cut(0.5, FROZEN_CUT), 0.0);
    }
}
