//! [`Combiner`]: a carried channel's predictions, the residual's predicted path plus
//! each carrier's times its gain, and limits scored on those combined predictions.
//!
//! Why the limits are scored here and not added from the parts: the parts' errors are
//! not independent. A carried deformation's residual holds −gain × its carrier's sensor
//! noise, which the carrier's own error holds too; adding the parts' limits in
//! quadrature left def_mast's 50 % limits covering 53–58 % (docs/research/cross-channel).
//! So the combiner keeps every origin's combined path, scores it against the carried
//! channel's own samples as they arrive, and publishes the sd of those errors less the
//! target's sensor noise, as the direct estimator does for one channel
//! (`DirectEstimator::publish_sd`: a 20 s mean of out-of-sample squared errors, the same
//! noise estimate and the same derivative stencils). Three differences: an origin's
//! errors enter the mean when its last step has arrived (up to `steps` samples later than
//! the estimator's per-step scoring); a missing sample of the channel drops the origins in
//! flight rather than skipping that sample; and there is one mean for the model and its
//! residual's fallback, where the estimator keeps the hold's errors apart.
//!
//! **A carrier out, the channel in.** When the residual or a carrier cannot be predicted
//! but the channel's own sample is good (a carrier's sensor out, while the channel's own
//! reads on: the INS down and the hull-deformation system up), the channel falls back
//! to the safe predictor on its own samples ([`SafePredictor`]: the hold for a level
//! channel, the rate of turn carried forward for a heading) and flags its predictions
//! FALLBACK, with limits from that predictor's own scored errors. Why not repeat the last
//! combined prediction: its origin falls further behind with every sample, so a
//! carrier's outage froze the channel, and the safe predictor is what the direct model
//! itself falls back to. The safe predictor is scored on every origin that has a sample,
//! apart from the combined predictions, so its limits are ready when an outage starts.
//!
//! **A part restarting.** After a long gap a direct part serves its restart bank
//! (RESTART): its path is a model's and is combined, but the limits are the parts' sds in
//! quadrature and those origins are not scored ([`Combiner::restart_sd`]).
//!
//! Allocation-free per sample: every buffer is sized at construction.

use crate::direct::ewma::{clean_sd, Ewma, NoiseEstimate};
use crate::direct::forecast::{reliable_horizon, reported_steps, Z50, Z95};
use crate::direct::safe::{SafePredictor, MAX_TREND};
use crate::direct::stencil::{self, Stencils};
use crate::direct::unwrap::{wrap_360, Unwrapper};
use crate::direct::{
    DirectFlags, DirectPrediction, DirectSpec, DirectSpecError, MAX_REPORTED, MAX_STEPS,
};

use super::{Carry, MAX_CARRIERS};

const RING: usize = MAX_STEPS + 1;

/// A carried channel is flagged WARMING_UP until this many seconds of origins, made
/// since its parts were all warm, have been scored at every step: one origin's errors
/// are no limit (measured: the first published sd at 1.0 s was 5× the steady one), and
/// the direct estimator has ~7 s of scored origins when its own flag clears.
const MIN_SCORED_S: f64 = 10.0;

/// The flags a carried channel's predictions inherit from its parts.
const INHERITED: u32 =
    DirectFlags::WARMING_UP | DirectFlags::RESET | DirectFlags::FALLBACK | DirectFlags::RESTART;

/// Counters of a carried channel.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
pub struct CombinerCounters {
    /// Samples of the channel itself that were not finite.
    pub rejected: u64,
    /// Samples whose residual could not be formed or predicted (a carrier's sample or
    /// prediction missing) while the channel's own was finite: each was predicted by the
    /// safe predictor on the channel's own samples, flagged FALLBACK.
    pub carrier_missing: u64,
    /// Samples predicted the same way because a carrier was on its own safe predictor
    /// (its start, after its long gap, or its own fallback).
    pub carrier_fallback: u64,
}

/// Error moments of one predictor per step: angle, rate and acceleration (the rate's and
/// acceleration's from the stencils applied to an origin's error path).
#[derive(Debug, Clone, Copy)]
struct ErrorStats {
    var: [Ewma; MAX_STEPS],
    rate: [Ewma; MAX_STEPS],
    accel: [Ewma; MAX_STEPS],
}

impl ErrorStats {
    fn new(alpha: f64) -> Self {
        let e = Ewma::new(alpha);
        ErrorStats {
            var: [e; MAX_STEPS],
            rate: [e; MAX_STEPS],
            accel: [e; MAX_STEPS],
        }
    }

    /// Adds one origin's errors `e[m]` at steps m = 1..=steps (`e[0]` = 0).
    fn push(&mut self, e: &[f64], spec: &DirectSpec, stencils: &Stencils) {
        let steps = spec.steps;
        for (v, x) in self.var.iter_mut().zip(&e[1..=steps]) {
            v.push(x * x);
        }
        for h in 1..=steps - spec.reach() {
            let er = stencil::apply_slice(stencils.rate(h), &e[..=steps]);
            let ea = stencil::apply_slice(stencils.accel(h), &e[..=steps]);
            self.rate[h - 1].push(er * er);
            self.accel[h - 1].push(ea * ea);
        }
    }
}

/// One part's contribution at sample K: its predicted path (offsets from its sample K,
/// steps 0..=steps), the angle sd of its steps (index h − 1) and its predictions' flags.
#[derive(Debug, Clone, Copy)]
pub struct Part<'a> {
    pub path: &'a [f64],
    pub sd: &'a [f64],
    pub flags: u32,
    /// The path is a safe predictor's (a direct channel warming up or in fallback), not a
    /// model's: a channel it carries then falls back to its own (see [`Combiner::step`]).
    pub safe: bool,
}

impl<'a> Part<'a> {
    /// A direct channel's part from its path and its predictions' flags, unless their
    /// sample was rejected (its path is then the previous sample's, not this one's). Its
    /// forecaster predicts with the safe predictor exactly while the flags say WARMING_UP
    /// or FALLBACK (on its restart bank, RESTART, its path is a model's).
    pub fn accepted(path: &'a [f64], sd: &'a [f64], flags: u32) -> Option<Self> {
        (flags & DirectFlags::REJECTED == 0).then_some(Part {
            path,
            sd,
            flags,
            safe: flags & (DirectFlags::WARMING_UP | DirectFlags::FALLBACK) != 0,
        })
    }
}

pub struct Combiner {
    spec: DirectSpec,
    gains: [f64; MAX_CARRIERS],
    carriers: usize,
    stencils: Box<Stencils>,
    unwrap: Unwrapper,
    /// Unwrapped samples by t mod RING (NaN where rejected).
    z: [f64; RING],
    /// Each origin's combined path, by origin mod RING, and whether it is scored (it was
    /// predicted, and no part was restarting: see [`Self::restart_sd`]).
    paths: Box<[[f64; RING]; RING]>,
    valid: [bool; RING],
    /// The parts' sds in quadrature at each step (index h − 1), while one is on its
    /// restart bank.
    sd_restart: [f64; MAX_STEPS],
    /// The last published angle sd of each step (index h − 1): a channel this one
    /// carries combines it ([`Self::part`]).
    sd_steps: [f64; MAX_STEPS],
    /// The channel's own samples missing in a row, and whether the last such run was a
    /// long gap (longer than the path) whose parts have not yet left their safe
    /// predictors and restart banks.
    own_missing: usize,
    after_gap: bool,
    /// The last step's limits are the parts' in quadrature ([`Self::restart_sd`]).
    restarting: bool,
    /// The combined predictions' errors.
    stats: ErrorStats,
    /// The safe predictor on the channel's own samples (see the module's doc), its slope
    /// at each origin by origin mod RING (NaN where the sample was rejected), the last
    /// MAX_TREND accepted samples by count mod MAX_TREND, and its errors.
    safe: SafePredictor,
    safe_slope: [f64; RING],
    own: Box<[f64; MAX_TREND]>,
    own_count: usize,
    safe_stats: ErrorStats,
    safe_scored: u64,
    /// The last step's predictions are the safe predictor's.
    fallback: bool,
    noise: NoiseEstimate,
    path: [f64; RING],
    /// Step 1's sd (the one-sample-ahead error, the wire's `sigma_a`).
    sd1: f64,
    /// The last predicted sample's flags from its parts alone (before this channel's own
    /// warm-up): what a channel it carries inherits.
    parts_flags: u32,
    t: u64,
    /// First origin scored since the parts were last warm (None while warming up), and
    /// how many origins since then have been scored at every step.
    scoring_from: Option<u64>,
    scored: u64,
    min_scored: u64,
    reported: [usize; MAX_REPORTED],
    horizons: [f64; MAX_REPORTED],
    count: usize,
    out: [DirectPrediction; MAX_REPORTED],
    counters: CombinerCounters,
}

impl Combiner {
    /// The combiner of `carry` (the gains in its carriers' order) for a channel with
    /// direct spec `spec`, reporting `horizons_s` (as its forecaster would).
    pub fn new(
        spec: &DirectSpec,
        carry: &Carry,
        horizons_s: &[f64],
    ) -> Result<Self, DirectSpecError> {
        spec.validate()?;
        let bad = |msg: String| DirectSpecError {
            field: "carry",
            msg,
        };
        if carry.carriers.is_empty() || carry.carriers.len() > MAX_CARRIERS {
            return Err(bad(format!(
                "{} carriers, need 1..={MAX_CARRIERS}",
                carry.carriers.len()
            )));
        }
        if let Some((_, g)) = carry.carriers.iter().find(|(_, g)| !g.is_finite()) {
            return Err(bad(format!("gain {g} is not finite")));
        }
        let (reported, horizons) = reported_steps(spec, horizons_s)?;
        let mut gains = [0.0; MAX_CARRIERS];
        for (g, &(_, k)) in gains.iter_mut().zip(&carry.carriers) {
            *g = k;
        }
        let alpha = (spec.dt / spec.residual_tau_s).min(1.0);
        let mut c = Combiner {
            spec: *spec,
            gains,
            carriers: carry.carriers.len(),
            stencils: Stencils::for_spec(spec),
            unwrap: Unwrapper::default(),
            z: [f64::NAN; RING],
            paths: Box::new([[0.0; RING]; RING]),
            valid: [false; RING],
            sd_restart: [f64::INFINITY; MAX_STEPS],
            sd_steps: [f64::INFINITY; MAX_STEPS],
            own_missing: 0,
            after_gap: false,
            restarting: false,
            stats: ErrorStats::new(alpha),
            safe: SafePredictor::new(spec),
            safe_slope: [f64::NAN; RING],
            own: Box::new([0.0; MAX_TREND]),
            own_count: 0,
            safe_stats: ErrorStats::new(alpha),
            safe_scored: 0,
            fallback: false,
            noise: NoiseEstimate::new(alpha),
            path: [0.0; RING],
            sd1: f64::INFINITY,
            parts_flags: DirectFlags::WARMING_UP,
            t: 0,
            scoring_from: None,
            scored: 0,
            min_scored: (MIN_SCORED_S / spec.dt).round() as u64,
            reported,
            horizons,
            count: horizons_s.len(),
            out: [DirectPrediction::default(); MAX_REPORTED],
            counters: CombinerCounters::default(),
        };
        for p in c.out.iter_mut() {
            p.flags = DirectFlags::WARMING_UP;
        }
        Ok(c)
    }

    pub fn counters(&self) -> CombinerCounters {
        self.counters
    }

    /// The last accepted sample's combined path (offsets z_{K+m} − z_K, m = 0..=steps):
    /// what a channel this one carries adds in its turn.
    pub fn path(&self) -> &[f64] {
        &self.path[..=self.spec.steps]
    }

    /// The last step's predictions.
    pub fn predictions(&self) -> &[DirectPrediction] {
        &self.out[..self.count]
    }

    /// This channel as a part of a channel it carries: its path and its parts' flags,
    /// unless its last sample could not be predicted (REJECTED) or was predicted by its
    /// own safe predictor (then the channel it carries falls back too, with its own safe
    /// predictor's limits, rather than combine a hold with limits scored on the model's
    /// combined errors). Its own warm-up (the
    /// scoring of its limits) is not passed on: the path is valid once its parts are
    /// warm, and the channel it carries scores its own limits, so the two warm up
    /// together rather than one after the other.
    pub fn part(&self) -> Option<Part<'_>> {
        if self.fallback {
            return None;
        }
        // (its path combines models' paths even where a part is flagged FALLBACK: not safe)
        let sd = &self.sd_steps[..self.spec.steps];
        Part::accepted(self.path(), sd, self.out[0].flags).map(|p| Part {
            flags: self.parts_flags,
            safe: false,
            ..p
        })
    }

    /// The one-sample-ahead error sd of the last step's predictions (the wire's
    /// `sigma_a`; infinite before any origin is scored).
    pub fn sd1(&self) -> f64 {
        self.sd1
    }

    /// The last step's predictions are the safe predictor's on the channel's own samples
    /// (its residual or a carrier could not be predicted): they owe nothing to the
    /// carriers, so nothing of theirs (staleness, an invalid sample) is inherited.
    pub fn is_fallback(&self) -> bool {
        self.fallback
    }

    /// Takes the carried channel's own sample K (as measured), the residual's part (None
    /// if its forecaster rejected sample K) and each carrier's part in the carry's order
    /// (None if missing), and predicts K + l. Without the residual's or a carrier's part
    /// the safe predictor on the channel's own samples predicts, flagged FALLBACK; a
    /// non-finite sample of its own leaves the previous predictions, flagged REJECTED.
    pub fn step(
        &mut self,
        z_deg: f64,
        residual: Option<Part<'_>>,
        carriers: &[Option<Part<'_>>],
    ) -> &[DirectPrediction] {
        let slot = (self.t % RING as u64) as usize;
        let z = if z_deg.is_finite() {
            let u = if self.spec.circular {
                self.unwrap.unwrap(z_deg)
            } else {
                z_deg
            };
            self.noise.push(u);
            self.after_gap |= self.own_missing > self.spec.steps;
            self.own_missing = 0;
            u
        } else {
            self.counters.rejected += 1;
            self.own_missing += 1;
            self.noise.gap();
            // the trend window spans consecutive samples only
            self.own_count = 0;
            f64::NAN
        };
        self.z[slot] = z;
        self.safe_slope[slot] = if z.is_finite() {
            self.own[self.own_count % MAX_TREND] = z;
            self.own_count += 1;
            let n = self.own_count;
            let own = &self.own;
            self.safe
                .slope_of(n >= self.safe.window(), |j| own[(n - 1 - j) % MAX_TREND])
        } else {
            f64::NAN
        };
        self.score();
        debug_assert!(carriers.len() >= self.carriers, "a part for every carrier");
        // the parts' warm-up, which a fall-back keeps (the channel is not warm before them)
        let warming = residual
            .iter()
            .chain(carriers.iter().flatten())
            .fold(0, |f, p| f | p.flags)
            & DirectFlags::WARMING_UP;
        // A carrier on its safe predictor: its hold in the combination, with limits scored
        // on the model's combined errors, was 4x too narrow for the yaw after the roll's
        // 10 s outage (launch/gap-replay.sh 200), and worse than the yaw's own safe
        // predictor.
        let carrier_fallback = carriers
            .iter()
            .take(self.carriers)
            .flatten()
            .any(|c| c.safe);
        let parts = residual
            .filter(|_| z.is_finite() && !carrier_fallback)
            .and_then(|r| {
                let mut flags = r.flags;
                let steps = self.spec.steps;
                if r.path.len() <= steps {
                    return None;
                }
                self.path[..=steps].copy_from_slice(&r.path[..=steps]);
                for (i, c) in carriers.iter().take(self.carriers).enumerate() {
                    let c = (*c)?;
                    if c.path.len() <= steps {
                        return None;
                    }
                    flags |= c.flags;
                    let g = self.gains[i];
                    for (p, q) in self.path[..=steps].iter_mut().zip(&c.path[..=steps]) {
                        *p += g * q;
                    }
                }
                (carriers.len() >= self.carriers).then_some(flags & INHERITED)
            });
        let Some(flags) = parts else {
            self.valid[slot] = false;
            if z.is_finite() {
                if carrier_fallback {
                    self.counters.carrier_fallback += 1;
                } else {
                    self.counters.carrier_missing += 1;
                }
                self.fall_back(z, slot, warming);
            } else {
                for p in self.out.iter_mut() {
                    p.flags |= DirectFlags::REJECTED;
                }
            }
            self.t += 1;
            return &self.out[..self.count];
        };
        self.fallback = false;
        // after the channel's own long gap its residual had the gap too: its safe
        // predictor, then its restart bank
        self.after_gap &= flags & (DirectFlags::FALLBACK | DirectFlags::RESTART) != 0;
        self.restarting = flags & DirectFlags::RESTART != 0 || self.after_gap;
        if self.restarting {
            self.restart_sd(residual, carriers);
        }
        self.paths[slot][..=self.spec.steps].copy_from_slice(&self.path[..=self.spec.steps]);
        // a restarting part's errors are not the model's: not scored
        self.valid[slot] = !self.restarting;
        self.parts_flags = flags;
        let flags = self.warm_up(flags);
        self.publish(z, flags);
        self.t += 1;
        &self.out[..self.count]
    }

    /// A part is on its restart bank (RESTART: the second after its long gap until its
    /// history has refilled), or the residual on its safe predictor or restart bank after
    /// the channel's own long gap: the limits are the parts' sds in quadrature, not the
    /// combined model's scored errors, and those origins are not scored. Why: the
    /// combination's errors before the gap, with a 20 s memory, are not those of a
    /// restart bank or a hold; scored on them the yaw's limits covered 76 % at 95 % 0–5 s
    /// after the roll's 10 s outage, and after the yaw's own 10 s outage 50 % (the
    /// residual's hold), then, the hold's errors scored, 100 % for a minute
    /// (`examples/outages.rs`). The parts' errors are nearly independent here (the
    /// carried share of a carrier is small).
    fn restart_sd(&mut self, residual: Option<Part<'_>>, carriers: &[Option<Part<'_>>]) {
        let sd_of = |p: Option<Part<'_>>, m: usize| {
            p.and_then(|p| p.sd.get(m).copied())
                .unwrap_or(f64::INFINITY)
        };
        for (m, q) in self.sd_restart[..self.spec.steps].iter_mut().enumerate() {
            let mut v = sd_of(residual, m).powi(2);
            for (g, c) in self.gains.iter().zip(carriers).take(self.carriers) {
                if *g != 0.0 {
                    v += (g * sd_of(*c, m)).powi(2);
                }
            }
            *q = v.sqrt();
        }
    }

    /// Predicts sample `slot`'s own value `z` forward with the safe predictor (see the
    /// module's doc), flagged FALLBACK, and WARMING_UP until MIN_SCORED_S of its origins
    /// have been scored. A channel this one carries falls back too ([`Self::part`]).
    fn fall_back(&mut self, z: f64, slot: usize, warming: u32) {
        let slope = self.safe_slope[slot];
        for (m, p) in self.path[..=self.spec.steps].iter_mut().enumerate() {
            *p = m as f64 * slope;
        }
        self.fallback = true;
        let flags = if self.safe_scored < self.min_scored {
            DirectFlags::FALLBACK | DirectFlags::WARMING_UP
        } else {
            DirectFlags::FALLBACK | warming
        };
        self.publish(z, flags);
    }

    /// While any part warms up the combined errors are not scored; once all are warm the
    /// statistics start afresh, and the predictions stay flagged WARMING_UP until
    /// MIN_SCORED_S of origins since then have been scored at every step (origins dropped
    /// by a missing sample do not count).
    fn warm_up(&mut self, flags: u32) -> u32 {
        if flags & DirectFlags::WARMING_UP != 0 {
            self.scoring_from = None;
            return flags;
        }
        if self.scoring_from.is_none() {
            self.stats = ErrorStats::new(self.stats.var[0].alpha);
            self.scoring_from = Some(self.t);
            self.scored = 0;
        }
        if self.scored < self.min_scored {
            flags | DirectFlags::WARMING_UP
        } else {
            flags
        }
    }

    /// Scores the origin whose last step has just arrived (`steps` samples ago): the safe
    /// predictor's errors if the origin had a sample, and the combined path's if it was
    /// predicted, made since the parts were warm, and every sample of its window is here.
    /// The errors are derived from the ring of samples, which reaches back `steps`
    /// samples (RING = MAX_STEPS + 1).
    fn score(&mut self) {
        let steps = self.spec.steps;
        let Some(s) = self.t.checked_sub(steps as u64) else {
            return;
        };
        let o = (s % RING as u64) as usize;
        let mut e = [0.0; RING];
        let slope = self.safe_slope[o];
        if slope.is_finite() && self.errors(s, |m| m as f64 * slope, &mut e) {
            self.safe_scored += 1;
            self.safe_stats.push(&e, &self.spec, &self.stencils);
        }
        if !self.valid[o] || self.scoring_from.is_none_or(|from| s < from) {
            return;
        }
        let paths = &self.paths;
        if self.errors(s, |m| paths[o][m], &mut e) {
            self.scored += 1;
            self.stats.push(&e, &self.spec, &self.stencils);
        }
    }

    /// Origin `s`'s errors `e[m]`, m = 1..=steps, of a predicted path (offsets from its
    /// sample); false if a sample of its window is missing.
    fn errors(&self, s: u64, path: impl Fn(usize) -> f64, e: &mut [f64; RING]) -> bool {
        let z0 = self.z[(s % RING as u64) as usize];
        for (m, e) in e.iter_mut().enumerate().take(self.spec.steps + 1).skip(1) {
            let z = self.z[((s + m as u64) % RING as u64) as usize];
            *e = (z - z0) - path(m);
            if !e.is_finite() {
                return false;
            }
        }
        true
    }

    fn publish(&mut self, z: f64, flags: u32) {
        let nv = self.noise.variance();
        let max = self.spec.steps - self.spec.reach();
        let stats = if self.fallback {
            &self.safe_stats
        } else {
            &self.stats
        };
        let restart = !self.fallback && self.restarting;
        let mut sd_angle = [f64::INFINITY; MAX_STEPS];
        // the restart limits' rate and acceleration: the scored ones, scaled as the angle's
        let mut scale = [1.0; MAX_STEPS];
        for (h, (sd, v)) in sd_angle.iter_mut().zip(&stats.var).take(max).enumerate() {
            *sd = clean_sd(v, nv);
            if restart {
                scale[h] = self.sd_restart[h] / *sd;
                *sd = self.sd_restart[h];
            }
        }
        self.sd1 = sd_angle[0];
        self.sd_steps = sd_angle;
        let reliable_s = if flags & DirectFlags::WARMING_UP == 0 {
            reliable_horizon(&sd_angle[..max], self.spec.tolerance_deg, self.spec.dt)
        } else {
            0.0
        };
        for i in 0..self.count {
            let h = self.reported[i];
            let (tr, ta) = (self.stencils.rate(h), self.stencils.accel(h));
            let mut angle = z + self.path[h];
            if self.spec.circular {
                angle = wrap_360(angle);
            }
            let sd = sd_angle[h - 1];
            self.out[i] = DirectPrediction {
                horizon_s: self.horizons[i],
                angle,
                rate: stencil::apply_slice(tr, &self.path),
                accel: stencil::apply_slice(ta, &self.path),
                sd,
                sd_rate: scale[h - 1] * clean_sd(&stats.rate[h - 1], stencil::noise_gain(tr) * nv),
                sd_accel: scale[h - 1]
                    * clean_sd(&stats.accel[h - 1], stencil::noise_gain(ta) * nv),
                lo95: angle - Z95 * sd,
                hi95: angle + Z95 * sd,
                lo50: angle - Z50 * sd,
                hi50: angle + Z50 * sd,
                flags,
                reliable_s,
            };
        }
    }
}
