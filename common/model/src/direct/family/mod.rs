//! The family bank: a third source of β for the direct model, derived from a parametric
//! sea-response spectrum fitted to the last 50 s instead of learnt coefficient by
//! coefficient.
//!
//! Why: after a change of sea state the direct model's banks must relearn 29–54 free
//! coefficients per horizon from a minute of a narrow-band sea — a few wave groups — and
//! stayed 1.3–1.8× off the new limit 60–120 s after the change (docs/skill.md,
//! *Adaptation*). The information is there for a model with few parameters: the
//! posterior over this family's grid, computed with the exact likelihood of 60 s,
//! predicts at 1.02–1.03× the true sea's own predictor on the same 60 s
//! (docs/research/adaptation/bayes_bound.py). The bank fits the family by maximum
//! likelihood ([`likelihood`]) and projects the fitted spectrum onto a 50 s prefix of φ
//! ([`project`]: the prefix's best β for that sea, 1.02/1.04× the limit on the rough
//! preset's pitch and 1.05/1.08× on its roll, docs/research/adaptation/basis.py), so the
//! wire and the forecaster do not change. The estimator weighs it against the learnt
//! banks by their out-of-sample errors, so a sea outside the family costs nothing but
//! the fit. A heading's bank fits the increments of its record with the sea family plus
//! a drifting turn rate ([`heading`]) and projects onto the heading's φ, which has no
//! level.

pub mod cells;
pub mod deferred;
pub mod heading;
pub mod likelihood;
pub mod project;
pub mod shape_prior;
pub mod spectrum;

use super::regressors::Regressors;
use super::{DirectSpec, MAX_REGRESSORS, MAX_SPAN, MAX_STEPS};
use heading::IncrementFit;
use likelihood::{BlockFit, Fit};
use project::Projector;

/// Block length of the likelihood's block means (see [`likelihood`]).
pub const BLOCK_S: f64 = 0.5;

/// Every COLD_EVERY-th fit of a sea searches the whole grid again (~20 ms); the others
/// climb from the previous fit (~2 ms).
const COLD_EVERY: u32 = 30;

/// The records a level channel's fits use, in tenths of `family_s`, shortest first: the
/// fit of a record of `family_s` · k / 10 has blocks of `BLOCK_S` · k / 10, so every fit
/// has the same number of block means and costs the same. A refit uses the longest stage
/// the clean record holds.
///
/// Why a growing record: the shape's estimate from 50 s is the bank's main error after a
/// change of sea state (the true shape projected the same way was at 1.06/1.09× the
/// rough roll's limit, the 50 s fits at 1.14/1.22×), and each refit after the first has
/// more of the new sea to see. Why a stage every 10 s (the adapting refit interval) and
/// a first one at 40 s: with stages of 50, 75 and 100 s a refit used the newest 50 s of a
/// 70 s record, and the first fit arrived ~60 s after a change, when the window
/// begins. Measured in the adaptation table (launch/adaptation-table.sh, 144 ratios,
/// seeds 1–6; and seeds 7–12, which none of the bank's choices were tuned on): stages
/// 50/75/100 s 141 and 134 within 1.2× the limit; 50, 60 … 100 s 141 (roll pooled 1.099
/// → 1.069); 40, 50 … 100 s 143 and 136 (pitch, roll and def_bow pooled −0.01 … −0.03,
/// def_transverse on seeds 7–12 +0.02). A first stage of 30 s gave 142, of 35 s 139.
const LEVEL_STAGES: [usize; 7] = [8, 10, 12, 14, 16, 18, 20];
/// A heading's stages (tenths of `family_s`): 50, 60 … 100 s. Before the turn-rate prior
/// ([`heading::DriftPrior`]) the finer stages cost the yaw (pooled 1.082 → 1.093, 24 → 20
/// of its 24 ratios within 1.2×, seeds 1–6); with it, over seeds 1–12 (48 ratios):
/// 50/75/100 s 1.050 and 48 within, 50, 60 … 100 s 1.043 and 48, 40, 50, 75, 100 s
/// 1.059 and 46. A heading has no 40 s stage: its drift needs the longer record.
const HEADING_STAGES: [usize; 6] = [10, 12, 14, 16, 18, 20];

/// One fit per stage, shortest first: of the block means for a level channel, of their
/// increments for a heading ([`heading`]).
enum Stages {
    Level(Vec<BlockFit>),
    Heading(Vec<IncrementFit>),
}

pub struct FamilyBank {
    stages: Stages,
    /// A level channel's stage k projects onto `projectors[k]`, the prefix of φ as long
    /// as its record (capped at φ's span); a heading's stages all onto `projectors[0]`,
    /// the `family_s` prefix.
    ///
    /// Why the longer prefixes: a 50 s prefix costs the true rough sea 1.05/1.08× the
    /// limit on the roll at 0.5/1.0 s against 1.02/1.03× for 100 s (known mean, more with
    /// the mean estimated; docs/research/adaptation, `basis.py`), and from 80 s after a
    /// change the record is longer than 50 s. Measured in the adaptation table (with the
    /// primed combination and the frozen candidate's cut, see the estimator): pooled
    /// pitch 1.099 → 1.051, roll 1.120 → 1.099. Not for a heading: before its family held
    /// the yaw's share of roll the longer prefix fitted that misfit more closely (yaw
    /// pooled 1.109 → 1.113), and with the share it gained nothing (1.090 → 1.088, one
    /// more ratio above 1.2×) at more cost.
    projectors: Vec<Projector>,
    /// The projector of the last fit (its expected error variances).
    used: usize,
    last: Option<Fit>,
    /// A level channel's last fit's mean in the samples' units (its record's origin
    /// added), for [`Self::rescale`].
    last_mean: f64,
    fits: u32,
    /// A heading's turn rate over its fits, kept across changes of sea state
    /// ([`heading::DriftPrior`]).
    drift: heading::DriftRecord,
    /// A level channel's shape over its fits, kept across changes of sea state
    /// ([`shape_prior`]).
    shape: shape_prior::ShapePrior,
}

impl FamilyBank {
    /// The bank whose stages are scaled by `spec.family_s` (level channels 0.8–2×, a
    /// heading 1–2×), each projecting onto a prefix of φ no deeper than its record, so
    /// the bank can serve as soon as the record is clean. None when off (0) or when
    /// `family_s` does not fit the history ring.
    pub fn new(spec: &DirectSpec) -> Option<Self> {
        if spec.family_s <= 0.0 {
            return None;
        }
        let d = ((BLOCK_S / spec.dt).round() as usize).max(1);
        let blocks = (spec.family_s / (d as f64 * spec.dt)).round() as usize;
        let layout = spec.prefix_layout(spec.family_s);
        if blocks < 8 || blocks * d >= MAX_SPAN || layout.span > blocks * d {
            return None;
        }
        let tenths: &[usize] = if layout.level {
            &LEVEL_STAGES
        } else {
            &HEADING_STAGES
        };
        let mut ds: Vec<usize> = tenths
            .iter()
            .map(|k| (d * k / 10).max(1))
            .filter(|dk| blocks * dk < MAX_SPAN)
            .collect();
        ds.dedup();
        let tables = likelihood::block_correlation_stages(spec.dt, &ds, blocks, !layout.level);
        let stages = ds.iter().zip(tables);
        let stages = if layout.level {
            Stages::Level(
                stages
                    .map(|(dk, t)| BlockFit::with_tables(*dk, blocks, t))
                    .collect(),
            )
        } else {
            Stages::Heading(
                stages
                    .map(|(dk, t)| IncrementFit::with_tables(spec.dt, *dk, blocks, t))
                    .collect(),
            )
        };
        let projectors = if layout.level {
            ds.iter()
                .map(|dk| {
                    let record_s = (blocks * dk) as f64 * spec.dt;
                    Projector::new(spec.prefix_layout(record_s), spec.steps, spec.dt)
                })
                .collect()
        } else {
            vec![Projector::new(layout, spec.steps, spec.dt)]
        };
        Some(FamilyBank {
            stages,
            projectors,
            used: 0,
            last: None,
            last_mean: 0.0,
            fits: 0,
            drift: heading::DriftRecord::default(),
            shape: shape_prior::ShapePrior::default(),
        })
    }

    /// Samples of clean record the first fit needs.
    pub fn window(&self) -> usize {
        match &self.stages {
            Stages::Level(s) => s.first().map_or(usize::MAX, BlockFit::window),
            Stages::Heading(s) => s.first().map_or(usize::MAX, IncrementFit::window),
        }
    }

    /// Samples of record the longest stage fits (what a copy of the record must hold).
    pub fn longest_window(&self) -> usize {
        match &self.stages {
            Stages::Level(s) => s.iter().map(BlockFit::window).max().unwrap_or(0),
            Stages::Heading(s) => s.iter().map(IncrementFit::window).max().unwrap_or(0),
        }
    }

    /// Regressors of φ's prefix that the bank's β covers (the longest stage's; a
    /// shorter stage's β is 0 beyond its own prefix).
    pub fn regressors(&self) -> usize {
        self.projectors
            .iter()
            .map(Projector::regressors)
            .max()
            .unwrap_or(0)
    }

    /// The stage a refit of `clean` samples of record uses: the longest that fits.
    fn stage_for(&self, clean: usize) -> Option<usize> {
        match &self.stages {
            Stages::Level(s) => s.iter().rposition(|f| f.window() <= clean),
            Stages::Heading(s) => s.iter().rposition(|f| f.window() <= clean),
        }
    }

    /// The index in `projectors` a refit of `clean` samples of record would use (tests).
    #[cfg(test)]
    fn projector_for(&self, clean: usize) -> usize {
        self.projector_of(self.stage_for(clean).unwrap_or(0))
    }

    /// The index in `projectors` of stage `k`'s projector.
    fn projector_of(&self, k: usize) -> usize {
        k.min(self.projectors.len() - 1)
    }

    /// A new sea: the next fit searches the whole grid (a heading's turn-rate prior and
    /// a level channel's shape prior stay: the ship's steering and what the channel does
    /// with the waves do not change with the sea).
    pub fn forget(&mut self) {
        self.last = None;
        self.fits = 0;
    }

    /// The error variance of the last fit's β at horizon h on the measured target, if
    /// the sea is the fitted one ([`Projector::expected_error_var`]).
    pub fn expected_error_var(&self, h: usize) -> f64 {
        self.projectors[self.used].expected_error_var(h)
    }

    /// The last fit, if any.
    pub fn last(&self) -> Option<Fit> {
        self.last
    }

    /// Re-projects a level channel's last fit — its shape, mean and prefix — at the scale
    /// that gives the sea variance `var`, and makes that the last fit. False (β
    /// untouched) for a heading, before a fit, for a `var` that is not positive, or if
    /// the projection fails. What a change of sea state serves until its first fit
    /// (`DirectEstimator`, RESCALE_S).
    pub fn rescale(
        &mut self,
        var: f64,
        noise_var: f64,
        beta: &mut [[f64; MAX_REGRESSORS]; MAX_STEPS],
    ) -> bool {
        let Some(mut fit) = self.last.filter(|f| f.drift.is_none()) else {
            return false;
        };
        let projector = &mut self.projectors[self.used];
        let unit = projector.shape_variance(&fit.shape);
        if !(var > 0.0 && var.is_finite() && unit > 0.0) {
            return false;
        }
        fit.scale2 = var / unit;
        let ok = projector.project(
            &fit.shape,
            fit.scale2,
            noise_var,
            self.last_mean,
            fit.mean_var,
            beta,
        );
        if ok {
            self.last = Some(fit);
        }
        ok
    }

    /// Fits the newest samples of `regs` — the longest stage's record within the
    /// `clean` samples of the current sea — and writes the fitted sea's β into `beta`
    /// (regressors beyond the prefix 0). False (β untouched) if the record is too short
    /// or flat, or the projection failed.
    pub fn refit(
        &mut self,
        regs: &Regressors,
        clean: usize,
        noise_var: f64,
        beta: &mut [[f64; MAX_REGRESSORS]; MAX_STEPS],
    ) -> bool {
        self.refit_from(|k| regs.lag(k), regs.origin(), clean, noise_var, beta)
    }

    /// [`Self::refit`] of a record given as `lag(k)`, the sample k steps back (0 = newest),
    /// and the regressors' origin (a copy of the record: [`deferred`]).
    pub fn refit_from(
        &mut self,
        lag: impl Fn(usize) -> f64,
        origin: f64,
        clean: usize,
        noise_var: f64,
        beta: &mut [[f64; MAX_REGRESSORS]; MAX_STEPS],
    ) -> bool {
        let warm = self
            .last
            .filter(|_| !self.fits.is_multiple_of(COLD_EVERY))
            .map(|f| f.index);
        self.fits = self.fits.wrapping_add(1);
        enum Fitted {
            Level(Fit),
            Heading(Fit, f64),
        }
        let Some(k) = self.stage_for(clean) else {
            return false;
        };
        let fitted = match &mut self.stages {
            Stages::Level(s) => {
                s[k].set_prior(self.shape);
                let Some(fit) = s[k].fit(&lag, noise_var, warm) else {
                    return false;
                };
                if let Some(free) = s[k].free_shape() {
                    self.shape.push(&free);
                }
                Fitted::Level(fit)
            }
            Stages::Heading(s) => {
                s[k].set_prior(self.drift.prior());
                let Some(fit) = s[k].fit(&lag, noise_var, warm) else {
                    return false;
                };
                if let Some((alpha, var)) = s[k].free_drift() {
                    self.drift.push(alpha, var);
                }
                // The mean increment of the block means is the mean turn rate × d.
                Fitted::Heading(fit, s[k].block() as f64)
            }
        };
        let p = self.projector_of(k);
        let projector = &mut self.projectors[p];
        let projected = match fitted {
            Fitted::Level(fit) => {
                let mean = fit.mean + origin;
                self.last_mean = mean;
                projector
                    .project(&fit.shape, fit.scale2, noise_var, mean, fit.mean_var, beta)
                    .then_some(fit)
            }
            Fitted::Heading(fit, d) => fit
                .drift
                .is_some_and(|drift| {
                    projector.project_heading(
                        &fit.shape,
                        fit.share,
                        fit.scale2,
                        drift,
                        noise_var,
                        fit.mean / d,
                        fit.mean_var / (d * d),
                        beta,
                    )
                })
                .then_some(fit),
        };
        let Some(fit) = projected else {
            return false;
        };
        self.used = p;
        self.last = Some(fit);
        true
    }
}

#[cfg(test)]
mod tests;
