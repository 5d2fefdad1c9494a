//! One channel's model, as `swellcast predict` runs it, behind one interface so the
//! harness can score every model on the same samples.

use crate::error::CliError;
use swellcast_model::carry::CarrySet;
use swellcast_model::direct::{DirectChannel, DirectFlags, DirectSpec};
use swellcast_model::{ChannelModel, ModelSpec, ShipModel, MAX_HORIZONS};
use swellcast_sea::{JointTarget, JointWienerPredictor, SeaConfig, WienerPredictor};

/// Models the harness knows, by command-line name. `paper` is always scored; `oracle`
/// is the sea's own Wiener predictor (it knows the sea: a reference, not a model), and
/// `joint-oracle` its joint one, from every channel's samples.
pub const MODELS: &[&str] = &["paper", "direct", "oracle", "joint-oracle"];

/// The models `--model all` stands for: not the joint oracle, which adds ~40 s to a
/// preset's run at its full past (one block recursion over all channels).
pub const ALL: &[&str] = &["direct", "oracle"];

/// What a runner is built from besides its model's name.
pub struct Setup<'a> {
    pub dt: f64,
    pub circular: bool,
    pub horizons: &'a [f64],
    pub tune: &'a [(String, f64)],
    /// The sea in force where the rows are scored, and the channel's index in it
    /// (the oracle's predictor is this sea's).
    pub sea: &'a SeaConfig,
    pub channel: usize,
    /// Most past samples the oracle may use: those before the first scored origin (of
    /// the scored sea only, after a change). It uses the limit's own past if shorter.
    pub oracle_past: usize,
    /// The joint oracle's predictors of this channel at each horizon, built for all
    /// channels in one block recursion ([`joint_predictors`]); `None` if not wanted.
    pub joint: Option<&'a [JointWienerPredictor]>,
}

/// The joint predictors of every channel in `channels` at every horizon (rounded to whole
/// samples, as the oracles predict), from one block recursion: `[channel][horizon]`.
pub fn joint_predictors(
    sea: &SeaConfig,
    channels: &[usize],
    horizons: &[f64],
    dt: f64,
    most: usize,
) -> Result<Vec<Vec<JointWienerPredictor>>, String> {
    let targets: Vec<JointTarget> = channels
        .iter()
        .flat_map(|&channel| {
            horizons.iter().map(move |&h| JointTarget {
                channel,
                horizon_s: whole_samples(h, dt),
            })
        })
        .collect();
    let mut all = JointWienerPredictor::for_targets(sea, &targets, most)
        .map_err(|e| format!("joint oracle: {e}"))?
        .into_iter();
    Ok(channels
        .iter()
        .map(|_| all.by_ref().take(horizons.len()).collect())
        .collect())
}

/// A horizon rounded to whole samples (at least one): where the oracles predict.
fn whole_samples(h: f64, dt: f64) -> f64 {
    ((h / dt).round()).max(1.0) * dt
}

/// One horizon's prediction reduced to what is scored.
#[derive(Debug, Clone, Copy, Default)]
pub struct Scored {
    pub angle: f64,
    pub rate: f64,
    pub accel: f64,
    pub half95: f64,
    pub half50: f64,
    /// Predictions made past the model's warm-up.
    pub warm: bool,
    /// The model's safe fallback made this prediction.
    pub fallback: bool,
}

impl Scored {
    /// A model's prediction: its half-widths, and warm and fallback as its flags say (the
    /// direct model's flags; the paper model's WARMING_UP is its own, see `Runner::step`).
    fn of(p: &swellcast_model::Prediction) -> Self {
        Scored {
            angle: p.angle,
            rate: p.rate,
            accel: p.accel,
            half95: 0.5 * (p.hi95 - p.lo95),
            half50: 0.5 * (p.hi50 - p.lo50),
            warm: p.flags & DirectFlags::WARMING_UP == 0,
            fallback: p.flags & DirectFlags::FALLBACK != 0,
        }
    }

    /// An oracle's prediction: its limits are ±1.96σ and ±0.674σ of its known error σ.
    fn known_error([angle, rate, accel]: [f64; 3], sd: f64, warm: bool) -> Self {
        Scored {
            angle,
            rate,
            accel,
            half95: 1.959_964 * sd,
            half50: 0.674_490 * sd,
            warm,
            fallback: false,
        }
    }
}

pub enum Runner {
    /// Channel `c` of the harness's [`ShipModel`], stepped once per sample for all
    /// channels (the direct model with carried channels).
    Ship(usize),
    Paper(Box<ChannelModel>),
    Direct(Box<DirectChannel>),
    Oracle(Box<Oracle>),
    JointOracle(Box<JointOracle>),
}

impl Runner {
    pub fn new(model: &str, setup: &Setup) -> Result<Self, String> {
        let Setup {
            dt,
            circular,
            horizons,
            tune,
            ..
        } = *setup;
        match model {
            "paper" => ChannelModel::new(&ModelSpec::paper(dt, circular), horizons)
                .map(|m| Runner::Paper(Box::new(m)))
                .map_err(|e| e.to_string()),
            "direct" => DirectChannel::new(
                &tuned(
                    DirectSpec::default_for_horizons(dt, circular, horizons),
                    tune,
                )?,
                horizons,
            )
            .map(|m| Runner::Direct(Box::new(m)))
            .map_err(|e| e.to_string()),
            "oracle" => Oracle::new(setup).map(|o| Runner::Oracle(Box::new(o))),
            "joint-oracle" => JointOracle::new(setup).map(|o| Runner::JointOracle(Box::new(o))),
            other => Err(format!(
                "unknown model `{other}` (have {})",
                MODELS.join(", ")
            )),
        }
    }

    /// Steps the model with sample K (`z`, its channel's; `all`, every channel's) and
    /// writes its predictions into `out`.
    pub fn step(&mut self, z: f64, all: &[f64], out: &mut [Scored; MAX_HORIZONS]) {
        match self {
            Runner::Paper(m) => {
                for (o, p) in out.iter_mut().zip(m.step(z)) {
                    // the paper model's warm state is the model's, set below
                    *o = Scored::of(p);
                    o.fallback = false;
                }
                let warm = m.is_warm();
                for o in out.iter_mut() {
                    o.warm = warm;
                }
            }
            Runner::Direct(m) => {
                for (o, p) in out.iter_mut().zip(m.step(z)) {
                    *o = Scored::of(&p.into());
                }
            }
            Runner::Ship(_) => {} // stepped by the harness with every channel
            Runner::Oracle(o) => o.step(z, out),
            Runner::JointOracle(o) => o.step(all, out),
        }
    }
}

/// The direct model (tuned as `--tune` says) on every channel, carried as `carry` says.
pub fn carried_ship(
    dt: f64,
    circular: &[bool],
    horizons: &[f64],
    tune: &[(String, f64)],
    carry: CarrySet,
) -> Result<ShipModel, CliError> {
    let specs = circular
        .iter()
        .map(|&c| tuned(DirectSpec::default_for_horizons(dt, c, horizons), tune))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CliError::input)?;
    ShipModel::direct(&specs, horizons, carry).map_err(|e| CliError::input(format!("--carry: {e}")))
}

/// Channel `c`'s predictions from the ship at the last sample, as the direct runner
/// reduces them.
pub fn from_ship(ship: &ShipModel, c: usize, out: &mut [Scored; MAX_HORIZONS]) {
    for (o, p) in out.iter_mut().zip(ship.predictions(c)) {
        *o = Scored::of(p);
    }
}

/// Sample `z` as an oracle stores it after `newest`: a heading unwrapped (shortest turn),
/// a missing sample as a repeat of the last one (the simulator has none).
fn continued(newest: Option<f64>, z: f64, circular: bool) -> f64 {
    match newest {
        _ if !z.is_finite() => newest.unwrap_or(0.0),
        Some(q) if circular => q + super::change::wrap180(z - q),
        _ => z,
    }
}

/// The sea's joint Wiener predictor ([`JointWienerPredictor`]) at each horizon, on every
/// channel's samples; its limits are ±1.96 and ±0.674 of its known error. The scored
/// window's luck and the information of the neighbours, together, as a yardstick.
pub struct JointOracle {
    predictors: Vec<JointWienerPredictor>,
    /// Which channels are headings (unwrapped before their increments).
    heading: Vec<bool>,
    /// The last `span` instants of all p channels, newest first at
    /// `past[at·p..(at + span)·p]`, each written twice as in [`Oracle`].
    past: Vec<f64>,
    span: usize,
    at: usize,
    seen: usize,
}

impl JointOracle {
    fn new(setup: &Setup) -> Result<Self, String> {
        let predictors = match setup.joint {
            Some(built) => built.to_vec(),
            None => joint_predictors(
                setup.sea,
                &[setup.channel],
                setup.horizons,
                setup.dt,
                setup.oracle_past,
            )?
            .pop()
            .unwrap_or_default(),
        };
        let span = predictors.iter().map(|p| p.span()).max().unwrap_or(1);
        let heading: Vec<bool> = setup
            .sea
            .channels
            .iter()
            .map(|c| c.heading.is_some())
            .collect();
        let p = heading.len();
        Ok(JointOracle {
            predictors,
            heading,
            past: vec![0.0; 2 * span * p],
            span,
            at: 0,
            seen: 0,
        })
    }

    fn step(&mut self, all: &[f64], out: &mut [Scored; MAX_HORIZONS]) {
        let p = self.heading.len();
        let prev = self.at;
        self.at = (self.at + self.span - 1) % self.span;
        for b in 0..p {
            let newest = (self.seen > 0).then(|| self.past[prev * p + b]);
            let z = all.get(b).copied().unwrap_or(f64::NAN);
            let y = continued(newest, z, self.heading[b]);
            self.past[self.at * p + b] = y;
            self.past[(self.at + self.span) * p + b] = y;
        }
        self.seen += 1;
        let warm = self.seen >= self.span;
        let window = &self.past[self.at * p..(self.at + self.span) * p];
        for (o, pr) in out.iter_mut().zip(&self.predictors) {
            *o = Scored::known_error(pr.predict(window), pr.limit.angle_rms, warm);
        }
    }
}

/// The sea's own finite-past Wiener predictor at each horizon, applied to the measured
/// samples ([`WienerPredictor`]); its limits are ±1.96 and ±0.674 of its known error.
pub struct Oracle {
    predictors: Vec<WienerPredictor>,
    circular: bool,
    /// The last `span` samples (unwrapped for a heading), newest first at
    /// `past[at..at + span]`: each sample is written twice, at `at` and `at + span`, so
    /// that window is always contiguous without shifting the buffer.
    past: Vec<f64>,
    span: usize,
    at: usize,
    seen: usize,
}

impl Oracle {
    fn new(setup: &Setup) -> Result<Self, String> {
        let predictors = setup
            .horizons
            .iter()
            .map(|&h| {
                let h = whole_samples(h, setup.dt);
                WienerPredictor::with_past_at_most(setup.sea, setup.channel, h, setup.oracle_past)
                    .map_err(|e| format!("oracle at {h} s: {e}"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let span = predictors.iter().map(|p| p.span()).max().unwrap_or(1);
        Ok(Oracle {
            predictors,
            circular: setup.circular,
            past: vec![0.0; 2 * span],
            span,
            at: 0,
            seen: 0,
        })
    }

    fn step(&mut self, z: f64, out: &mut [Scored; MAX_HORIZONS]) {
        let newest = (self.seen > 0).then(|| self.past[self.at]);
        let y = continued(newest, z, self.circular);
        self.at = (self.at + self.span - 1) % self.span;
        self.past[self.at] = y;
        self.past[self.at + self.span] = y;
        self.seen += 1;
        let warm = self.seen >= self.span;
        let window = &self.past[self.at..self.at + self.span];
        for (o, p) in out.iter_mut().zip(&self.predictors) {
            *o = Scored::known_error(p.predict(window), p.limit.angle_rms, warm);
        }
    }
}

/// The direct spec with `--tune` overrides applied (experiments only).
fn tuned(mut spec: DirectSpec, tune: &[(String, f64)]) -> Result<DirectSpec, String> {
    let max_h = spec.steps - spec.reach();
    for (key, v) in tune {
        match key.as_str() {
            "rate_window" => spec.rate_window = *v as usize,
            "accel_window" => spec.accel_window = *v as usize,
            "dense" => spec.dense = *v as usize,
            "knot_start" => spec.knot_start = *v as usize,
            "knot_first" => spec.knot_first = *v as usize,
            "knot_growth" => spec.knot_growth = *v,
            "knot_cap" => spec.knot_cap = *v as usize,
            "span_s" => spec.span_s = *v,
            "short_span_s" => spec.short_span_s = *v,
            "forgetting" => spec.forgetting = *v,
            "residual_tau_s" => spec.residual_tau_s = *v,
            "warmup_s" => spec.warmup_s = *v,
            "safe_trend_s" => spec.safe_trend_s = *v,
            "family_s" => spec.family_s = *v,
            other => return Err(format!("--tune: unknown key `{other}`")),
        }
    }
    spec.steps = spec.steps_for(max_h);
    Ok(spec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use swellcast_sea::{SeaGenerator, SeaSample};

    /// A level channel and a heading that crosses north (course 359.8°, drifting), the
    /// heading holding 0.2 of the level channel's latent.
    const WRAPPING: &str = "dt = 0.05\nmixing = [[1.0, 0.0], [0.2, 1.0]]\n\
        [[channel]]\nname = \"roll\"\nnoise_sd = 0.01\nmean = 0.5\n\
        correlation = { kind = \"gauss-cos\", sigma = 1.0, alpha = 0.2, period = 5.0 }\n\
        [[channel]]\nname = \"yaw\"\nnoise_sd = 0.01\n\
        correlation = { kind = \"gauss-cos\", sigma = 0.3, alpha = 0.2, period = 7.0 }\n\
        [channel.heading]\ncourse = 359.8\n\
        drift = { kind = \"gauss-cos\", sigma = 0.2, alpha = 0.05 }\n";

    #[test]
    fn the_joint_oracle_predicts_as_its_predictor_on_the_unwrapped_window() {
        // Its ring buffer and per-channel unwrapping against a window built by hand.
        let sea = SeaConfig::from_toml_str(WRAPPING, std::path::Path::new(".")).unwrap();
        let horizons = [0.5, 1.0];
        let mut oracles: Vec<JointOracle> = (0..2)
            .map(|channel| {
                let setup = Setup {
                    dt: 0.05,
                    circular: channel == 1,
                    horizons: &horizons,
                    tune: &[],
                    sea: &sea,
                    channel,
                    oracle_past: 60,
                    joint: None,
                };
                JointOracle::new(&setup).unwrap()
            })
            .collect();
        let predictors: Vec<Vec<JointWienerPredictor>> =
            joint_predictors(&sea, &[0, 1], &horizons, 0.05, 60).unwrap();
        let span = predictors[0][0].span();
        let mut gen = SeaGenerator::new(&sea, 7).unwrap();
        let mut s = SeaSample::default();
        let mut unwrapped: Vec<[f64; 2]> = Vec::new();
        let (mut crossed, mut out) = (false, [Scored::default(); MAX_HORIZONS]);
        for k in 0..400 {
            gen.next(&mut s);
            let yaw = match unwrapped.last() {
                Some(q) => q[1] + (s.measured[1] - q[1] + 180.0).rem_euclid(360.0) - 180.0,
                None => s.measured[1],
            };
            crossed |= !(0.0..360.0).contains(&yaw);
            unwrapped.push([s.measured[0], yaw]);
            for (c, oracle) in oracles.iter_mut().enumerate() {
                oracle.step(&s.measured[..2], &mut out);
                if k + 1 < span {
                    assert!(!out[0].warm);
                    continue;
                }
                assert!(out[0].warm);
                let window: Vec<f64> = (0..span).flat_map(|i| unwrapped[k - i]).collect();
                for (h, p) in predictors[c].iter().enumerate() {
                    let want = p.predict(&window);
                    let got = [out[h].angle, out[h].rate, out[h].accel];
                    for m in 0..3 {
                        assert!(
                            (got[m] - want[m]).abs() <= 1e-9 * want[m].abs().max(1.0),
                            "sample {k}, channel {c}, horizon {h}, derivative {m}: {} vs {}",
                            got[m],
                            want[m]
                        );
                    }
                }
            }
        }
        assert!(crossed, "the test heading must cross north");
    }
}
