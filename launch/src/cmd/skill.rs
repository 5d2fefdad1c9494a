//! `swellcast skill`: score prediction models against the noise-free truth and the
//! Wiener limit (issue 5; docs/skill.md).
//!
//! Simulates the sea with truth (swellcast-sea), runs each model on every channel
//! exactly as `swellcast predict` would (same library types, same order: predict from
//! sample K with parameters through K − 1, then update), and compares each prediction
//! of K + l with the truth at K + l. The Wiener limit is the sea's own best linear
//! predictor from noisy samples (`prediction_limit`); for a heading, whose increments
//! are stationary, the best linear predictor from its noisy past increments, drift and
//! all (`heading_prediction_limit`). The paper model is always scored, as the baseline.

mod change;
mod runner;
mod score;

use crate::error::{emit, CliError, CliResult};
use change::{Source, FADE_S};
use runner::{Runner, Scored, Setup, ALL, MODELS};
use score::{Row, Score};
use swellcast_csv::is_circular;
use swellcast_model::carry::CarrySet;
use swellcast_model::MAX_HORIZONS;
use swellcast_sea::{
    heading_prediction_limit, joint_prediction_limits, prediction_limit, JointTarget, SeaConfig,
    SeaError, SeaGenerator, SeaSample, WienerLimit,
};

/// Score models on a simulated sea (see docs/skill.md).
#[derive(clap::Args, Debug)]
#[command(after_long_help = AFTER_HELP)]
pub struct Args {
    /// Sea: a preset name (calm, moderate, rough) or a SEA.toml path.
    #[arg(long, value_name = "SEA")]
    pub sea: String,
    /// Simulated time in seconds (scoring starts after --skip).
    #[arg(long, value_name = "S", default_value_t = 600.0)]
    pub duration: f64,
    /// Seed of the simulation.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
    /// Horizons in seconds, comma-separated (at most 16).
    #[arg(long, value_name = "H[,H…]", default_value = "0.25,0.5,1.0")]
    pub horizon: String,
    /// Model to score besides the paper baseline: `direct`, `paper`, `oracle`,
    /// `joint-oracle` or `all` (= direct and oracle; comma-separated). `oracle` is not a
    /// model: it is the sea's own Wiener predictor, which knows the sea, from at most the
    /// samples before the scored window (after a change, the new sea's only). Its realised
    /// error shows how far a window's luck moves even the ideal predictor from the limit.
    /// `joint-oracle` is the same from every channel's samples (the joint limit's
    /// predictor, `swellcast simulate --joint`); it adds ~40 s to a preset's run at its
    /// full past, ~2 s after a change (55 s of past).
    #[arg(long, value_name = "NAME", default_value = "all")]
    pub model: String,
    /// Only these channels (comma-separated names); default all.
    #[arg(long, value_name = "C[,C…]")]
    pub channel: Option<String>,
    /// Seconds at the start that are not scored (warm-up and convergence).
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    pub skip: f64,
    /// Override fields of the direct model's spec, KEY=VALUE[,…] (rate_window, accel_window,
    /// dense, knot_start, knot_first, knot_growth, knot_cap, span_s, short_span_s, forgetting, residual_tau_s, warmup_s, safe_trend_s, family_s): for
    /// experiments; the defaults are the measured choice.
    #[arg(long, value_name = "K=V[,…]")]
    pub tune: Option<String>,
    /// A sudden change of sea state: after --change-at the samples come from this sea
    /// (preset or SEA.toml with the same channels; seed + 1), joined by a 5 s crossfade.
    /// The rows then score the window [change-at + skip, change-at + skip + window]
    /// against this sea's limits.
    #[arg(long, value_name = "SEA", requires = "change_at")]
    pub change_to: Option<String>,
    /// Time of the change of sea state, seconds.
    #[arg(long, value_name = "S", requires = "change_to")]
    pub change_at: Option<f64>,
    /// Length of the scored window after a change, seconds.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    pub window: f64,
    /// Carried channels for the direct model, `CHANNEL=CARRIER:GAIN[+CARRIER:GAIN…][,…]`
    /// (as `swellcast predict --carry`; gains from `swellcast fit --carry`): each carried
    /// channel's model sees its samples less the gains × its carriers', and predicts as
    /// that residual's prediction plus the gains × the carriers' predictions, its limits
    /// scored on those combined predictions. Every channel of the sea then runs the
    /// direct model, whichever --channel are scored. The limit column stays each
    /// channel's own (univariate) limit, which a carried channel may go below: compare
    /// with `--model joint-oracle` (docs/skill.md, *Carried channels*).
    #[arg(long, value_name = "C=K:G[+K:G…][,…]")]
    pub carry: Option<String>,
    /// Also score every row against the joint limit: the best linear predictor of the
    /// channel from every channel's noisy past (`swellcast simulate --joint`), the fair
    /// yardstick of a model that uses other channels (--carry). Adds `j_ang j_rate
    /// j_acc` (ratios to it) to the table and `joint_limit`/`joint_ratio` to the JSON;
    /// ~30 s for a preset. Seas with `[[cross]]` groups are refused.
    #[arg(long)]
    pub joint_limit: bool,
    /// Print JSON (one array of rows) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Print a Markdown table (for docs/skill-table.md) instead of the plain table.
    #[arg(long, conflicts_with = "json")]
    pub markdown: bool,
}

const AFTER_HELP: &str = "\
Columns: RMSE of angle (deg), rate (deg/s) and acceleration (deg/s²) against the
noise-free truth; the Wiener limit of each (the best linear predictor from the noisy
past); ratio = RMSE / limit; cov95/cov50 = share of outcomes inside the 95 %/50 %
limits; fb = share of predictions made by the model's safe fallback. A row with no
scored outcome (a model still warming up in the window) is NaN throughout.

Example:
  swellcast skill --sea moderate --duration 600 --seed 1 --horizon 0.25,0.5,1.0";

pub fn run(args: Args) -> CliResult {
    let horizons = parse_horizons(&args.horizon)?;
    let models = parse_models(&args.model)?;
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(CliError::input(format!(
            "--duration: {} is not a positive number of seconds",
            args.duration
        )));
    }
    if !(args.skip.is_finite() && args.skip >= 0.0 && args.skip < args.duration) {
        return Err(CliError::input(format!(
            "--skip: {} is not in [0, duration)",
            args.skip
        )));
    }
    let cfg = SeaConfig::load(&args.sea).map_err(|e| CliError::input(format!("--sea: {e}")))?;
    let channels = select_channels(&cfg, args.channel.as_deref())?;
    let tune = parse_tune(args.tune.as_deref())?;
    let change = match (&args.change_to, args.change_at) {
        (Some(sea), Some(at)) => {
            let to =
                SeaConfig::load(sea).map_err(|e| CliError::input(format!("--change-to: {e}")))?;
            Source::compatible(&cfg, &to)
                .map_err(|e| CliError::input(format!("--change-to: {e}")))?;
            if !(at.is_finite() && at > 0.0 && at + args.skip + args.window <= args.duration) {
                return Err(CliError::input(format!(
                    "--change-at: {at} s + skip + window must lie within the duration"
                )));
            }
            Some((to, at))
        }
        _ => None,
    };
    let (first_s, last_s) = match &change {
        Some((_, at)) => (at + args.skip, at + args.skip + args.window),
        None => (args.skip, args.duration),
    };
    let plan = Plan {
        cfg: &cfg,
        change: change.as_ref().map(|(c, at)| (c, *at)),
        seed: args.seed,
        duration: args.duration,
        first_s,
        last_s,
        horizons: &horizons,
        models: &models,
        channels: &channels,
        tune: &tune,
        carry: args.carry.as_deref(),
        joint_limit: args.joint_limit,
    };
    let rows = simulate_and_score(&plan)?;
    if args.json {
        let s =
            serde_json::to_string_pretty(&rows).map_err(|e| CliError::runtime(e.to_string()))?;
        emit(&format!("{s}\n"))
    } else if args.markdown {
        emit(&markdown(&cfg.name, args.seed, args.duration, &rows))
    } else {
        emit(&table(&rows))
    }
}

fn parse_horizons(s: &str) -> Result<Vec<f64>, CliError> {
    let mut out = Vec::new();
    for part in s.split(',') {
        let h: f64 = part
            .trim()
            .parse()
            .map_err(|_| CliError::input(format!("--horizon: `{part}` is not a number")))?;
        if !(h.is_finite() && h > 0.0) {
            return Err(CliError::input(format!(
                "--horizon: {h} is not a positive horizon"
            )));
        }
        out.push(h);
    }
    if out.len() > MAX_HORIZONS {
        return Err(CliError::input(format!(
            "--horizon: {} horizons, at most {MAX_HORIZONS}",
            out.len()
        )));
    }
    Ok(out)
}

/// The paper baseline first, then the requested models.
fn parse_models(s: &str) -> Result<Vec<&'static str>, CliError> {
    let mut out = vec!["paper"];
    for part in s.split(',').map(str::trim) {
        if part.eq_ignore_ascii_case("all") {
            out.extend(ALL.iter().filter(|m| !out.contains(m)).collect::<Vec<_>>());
            continue;
        }
        let m = MODELS
            .iter()
            .find(|m| m.eq_ignore_ascii_case(part))
            .ok_or_else(|| {
                CliError::input(format!(
                    "--model: unknown model `{part}` (have {}, all)",
                    MODELS.join(", ")
                ))
            })?;
        if !out.contains(m) {
            out.push(m);
        }
    }
    Ok(out)
}

fn parse_tune(s: Option<&str>) -> Result<Vec<(String, f64)>, CliError> {
    let Some(s) = s else { return Ok(Vec::new()) };
    s.split(',')
        .map(|kv| {
            let (k, v) = kv
                .split_once('=')
                .ok_or_else(|| CliError::input(format!("--tune: `{kv}` is not KEY=VALUE")))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| CliError::input(format!("--tune: `{v}` is not a number")))?;
            Ok((k.trim().to_string(), v))
        })
        .collect()
}

fn select_channels(cfg: &SeaConfig, filter: Option<&str>) -> Result<Vec<usize>, CliError> {
    match filter {
        None => Ok((0..cfg.channels.len()).collect()),
        Some(list) => list
            .split(',')
            .map(|c| {
                cfg.channel_index(c.trim()).ok_or_else(|| {
                    CliError::input(format!("--channel: the sea has no channel `{}`", c.trim()))
                })
            })
            .collect(),
    }
}

/// Error of a prediction of a circular channel, in (−180, 180].
fn angle_error(pred: f64, truth: f64, circular: bool) -> f64 {
    let e = pred - truth;
    if circular {
        change::wrap180(e)
    } else {
        e
    }
}

/// One harness run: the sea (and an optional change of sea state at a time), the
/// scored window [first_s, last_s), horizons, models and channels.
struct Plan<'a> {
    cfg: &'a SeaConfig,
    change: Option<(&'a SeaConfig, f64)>,
    seed: u64,
    duration: f64,
    first_s: f64,
    last_s: f64,
    horizons: &'a [f64],
    models: &'a [&'static str],
    channels: &'a [usize],
    tune: &'a [(String, f64)],
    carry: Option<&'a str>,
    joint_limit: bool,
}

fn simulate_and_score(plan: &Plan) -> Result<Vec<Row>, CliError> {
    let Plan {
        cfg,
        seed,
        duration,
        horizons,
        models,
        channels,
        tune,
        ..
    } = *plan;
    let dt = cfg.dt;
    let steps: Vec<usize> = horizons
        .iter()
        .map(|h| ((h / dt).round() as usize).max(1))
        .collect();
    let ring = steps.iter().copied().max().unwrap_or(1) + 1;
    let gen = SeaGenerator::new(cfg, seed).map_err(|e| CliError::input(format!("--sea: {e}")))?;
    let names: Vec<String> = gen.channels().to_vec();
    let circular: Vec<bool> = names.iter().map(|n| is_circular(n)).collect();
    let second = match plan.change {
        Some((to, at)) => Some((
            SeaGenerator::new(to, seed.wrapping_add(1))
                .map_err(|e| CliError::input(format!("--change-to: {e}")))?,
            at,
        )),
        None => None,
    };
    let mut source = Source::new(gen, second, &circular);
    // The direct model of every channel as one ship when channels are carried.
    let mut ship = match plan.carry {
        Some(_) if !models.contains(&"direct") => {
            return Err(CliError::input(
                "--carry: carries the direct model's channels, and --model has no `direct`",
            ))
        }
        Some(text) => {
            let carry = CarrySet::parse(text, &names, &circular)
                .map_err(|e| CliError::input(format!("--carry: {e}")))?;
            Some(runner::carried_ship(dt, &circular, horizons, tune, carry)?)
        }
        _ => None,
    };
    // Limits of the sea in force during the scored window.
    let limit_cfg = plan.change.map_or(cfg, |(to, _)| to);

    // The oracle's past: the samples before the first scored origin, and after a change
    // only the new sea's (after its fade).
    let since = plan.change.map_or(0.0, |(_, at)| at + FADE_S);
    let oracle_past = ((plan.first_s - since) / dt).max(1.0) as usize;
    // runners[m][c], predictions ring[m][c][slot], scores[m][c][h]
    // The joint oracle's predictors for all channels from one block recursion.
    let joint = if models.contains(&"joint-oracle") {
        Some(
            runner::joint_predictors(limit_cfg, channels, horizons, dt, oracle_past)
                .map_err(CliError::input)?,
        )
    } else {
        None
    };
    let mut runners = Vec::new();
    for m in models {
        let mut per = Vec::new();
        for &c in channels {
            let setup = Setup {
                dt,
                circular: circular[c],
                horizons,
                tune,
                sea: limit_cfg,
                channel: c,
                oracle_past,
                joint: joint.as_ref().and_then(|j| {
                    channels
                        .iter()
                        .position(|&x| x == c)
                        .map(|i| j[i].as_slice())
                }),
            };
            per.push(match &ship {
                Some(_) if *m == "direct" => Runner::Ship(c),
                _ => Runner::new(m, &setup).map_err(CliError::input)?,
            });
        }
        runners.push(per);
    }
    let mut ring_buf =
        vec![vec![vec![[Scored::default(); MAX_HORIZONS]; ring]; channels.len()]; models.len()];
    let mut scores =
        vec![vec![vec![Score::default(); horizons.len()]; channels.len()]; models.len()];

    let n = (duration / dt).round() as u64;
    let first = (plan.first_s / dt).round() as u64;
    let last = (plan.last_s / dt).round() as u64;
    let mut sample = SeaSample::default();
    for k in 0..n {
        source.next(&mut sample);
        if let Some(ship) = ship.as_mut() {
            ship.step(&sample.measured[..names.len()]);
        }
        let slot = (k as usize) % ring;
        for (mi, per) in runners.iter_mut().enumerate() {
            for (ci, runner) in per.iter_mut().enumerate() {
                let c = channels[ci];
                // Score the predictions made l samples ago for this sample.
                for (hi, &l) in steps.iter().enumerate() {
                    // Score outcomes in [first, last) (predictions made l samples ago).
                    if k < first + l as u64 || k >= last {
                        continue;
                    }
                    let p = ring_buf[mi][ci][(k as usize - l) % ring][hi];
                    if !p.warm {
                        continue;
                    }
                    let truth = sample.truth[c];
                    let e = angle_error(p.angle, truth.angle, circular[c]);
                    scores[mi][ci][hi].add(
                        e,
                        p.rate - truth.rate,
                        p.accel - truth.accel,
                        p.half95,
                        p.half50,
                        p.fallback,
                    );
                }
                match (runner, ship.as_ref()) {
                    (Runner::Ship(c), Some(ship)) => {
                        runner::from_ship(ship, *c, &mut ring_buf[mi][ci][slot])
                    }
                    (runner, _) => runner.step(
                        sample.measured[c],
                        &sample.measured[..names.len()],
                        &mut ring_buf[mi][ci][slot],
                    ),
                }
            }
        }
    }

    // The joint limits of every scored channel and horizon, from one recursion.
    let joint = if plan.joint_limit {
        let targets: Vec<JointTarget> = channels
            .iter()
            .flat_map(|&channel| {
                steps.iter().map(move |&l| JointTarget {
                    channel,
                    horizon_s: l as f64 * dt,
                })
            })
            .collect();
        let lims = joint_prediction_limits(limit_cfg, &targets, None)
            .map_err(|e| CliError::input(format!("--joint-limit: {e}")))?;
        Some(lims)
    } else {
        None
    };
    let mut rows = Vec::new();
    for &c in channels {
        let ci = channels.iter().position(|&x| x == c).unwrap_or(0);
        for (hi, &h) in horizons.iter().enumerate() {
            let lim = limit_of(limit_cfg, c, steps[hi] as f64 * dt).map_err(|e| {
                CliError::runtime(format!("Wiener limit of {} at {h} s: {e}", names[c]))
            })?;
            let limit = [lim.angle_rms, lim.rate_rms, lim.accel_rms];
            let j = joint
                .as_ref()
                .and_then(|l| l.get(ci * horizons.len() + hi))
                .map(|l| [l.angle_rms, l.rate_rms, l.accel_rms]);
            for (mi, m) in models.iter().enumerate() {
                let row = scores[mi][ci][hi].row(m, &names[c], h, limit);
                rows.push(match j {
                    Some(j) => row.with_joint(j),
                    None => row,
                });
            }
        }
    }
    Ok(rows)
}

/// The Wiener limit of channel `c`: a heading's from its increments (wave part, integrated
/// turn rate and noise), any other channel's from its samples.
fn limit_of(cfg: &SeaConfig, c: usize, horizon_s: f64) -> Result<WienerLimit, SeaError> {
    if cfg.channels[c].heading.is_some() {
        heading_prediction_limit(cfg, c, horizon_s)
    } else {
        prediction_limit(cfg, c, horizon_s)
    }
}

fn table(rows: &[Row]) -> String {
    let mut s = format!(
        "{:<12} {:<15} {:>5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>6} {:>6} {:>6} {:>6} {:>6} {:>5}\n",
        "model", "channel", "h_s", "rmse_ang", "rmse_rate", "rmse_acc", "lim_ang", "lim_rate", "lim_acc",
        "r_ang", "r_rate", "r_acc", "cov95", "cov50", "fb"
    );
    let joint = rows.iter().any(|r| r.joint_ratio.is_some());
    if joint {
        s.pop();
        s += &format!(" {:>6} {:>6} {:>6}\n", "j_ang", "j_rate", "j_acc");
    }
    for r in rows {
        s += &format!(
            "{:<12} {:<15} {:>5} {:>10.3e} {:>10.3e} {:>10.3e} {:>10.3e} {:>10.3e} {:>10.3e} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>5.2}",
            r.model, r.channel, r.horizon_s, r.rmse[0], r.rmse[1], r.rmse[2], r.limit[0], r.limit[1],
            r.limit[2], r.ratio[0], r.ratio[1], r.ratio[2], r.cover95, r.cover50, r.fallback
        );
        if let Some(j) = r.joint_ratio {
            s += &format!(" {:>6.3} {:>6.3} {:>6.3}", j[0], j[1], j[2]);
        }
        s.push('\n');
    }
    s
}

/// The targets for horizons ≥ 0.5 s (angle ≤ 1.15, rate ≤ 1.25, accel ≤ 1.5 of the
/// limit) and at every horizon (95 % limits cover 93–97 %, 50 % limits 47–53 %): the
/// failed ones, by name ("" when all are met).
fn missed_targets(r: &Row) -> String {
    let mut miss = Vec::new();
    if r.horizon_s >= 0.5 - 1e-9 {
        let bounds = [("angle", 1.15), ("rate", 1.25), ("accel", 1.5)];
        for (i, (name, max)) in bounds.iter().enumerate() {
            // NaN (no derivative truth) is not a miss; a ratio above the bound is.
            if r.ratio[i] > *max {
                miss.push(name.to_string());
            }
        }
        // The same bounds against the joint limit, when it is scored.
        for (i, (name, max)) in bounds.iter().enumerate() {
            if r.joint_ratio.is_some_and(|j| j[i] > *max) {
                miss.push(format!("joint-{name}"));
            }
        }
    }
    if !(0.93..=0.97).contains(&r.cover95) {
        miss.push("cov95".into());
    }
    if !(0.47..=0.53).contains(&r.cover50) {
        miss.push("cov50".into());
    }
    miss.join(" ")
}

fn markdown(sea: &str, seed: u64, duration: f64, rows: &[Row]) -> String {
    let joint = rows.iter().any(|r| r.joint_ratio.is_some());
    let mut s = format!("\n### {sea} (seed {seed}, {duration} s)\n\n");
    if joint {
        s += "| model | channel | h (s) | angle / limit | rate / limit | accel / limit | angle / joint | rate / joint | accel / joint | cov95 | cov50 | fallback | missed targets |\n";
        s += "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
    } else {
        s += "| model | channel | h (s) | angle / limit | rate / limit | accel / limit | cov95 | cov50 | fallback | missed targets |\n";
        s += "|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
    }
    for r in rows {
        let miss = if r.model == "direct" {
            missed_targets(r)
        } else {
            String::new()
        };
        let j = match r.joint_ratio {
            Some(j) if joint => format!("{:.3} | {:.3} | {:.3} | ", j[0], j[1], j[2]),
            _ if joint => "| | | ".into(),
            _ => String::new(),
        };
        s += &format!(
            "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {j}{:.3} | {:.3} | {:.2} | {} |\n",
            r.model,
            r.channel,
            r.horizon_s,
            r.ratio[0],
            r.ratio[1],
            r.ratio[2],
            r.cover95,
            r.cover50,
            r.fallback,
            miss
        );
    }
    s
}
