//! `swellcast simulate`: write a simulated sea (paper §5) as a `swellcast predict` input
//! file, optionally the noise-free truth with exact rates and accelerations, and the
//! theoretical prediction limits. See docs/simulate.md.

use crate::error::{CliError, CliResult};
use std::path::PathBuf;
use swellcast_csv::{SeriesWriter, TruthWriter};
use swellcast_sea::{
    heading_prediction_limit, joint_prediction_limits, prediction_limit, JointTarget, SeaConfig,
    SeaError, SeaGenerator, SeaSample,
};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A preset (`calm`, `moderate`, `rough`) or the path of a SEA.toml.
    #[arg(long, default_value = "moderate")]
    pub sea: String,
    /// Seconds of sea to generate (samples = duration / dt, rounded).
    #[arg(long)]
    pub duration: f64,
    /// Seed of the ChaCha20 streams: the same seed gives the same bytes on every machine.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Measured series, `t,<channel>…` in degrees (the `swellcast predict` input format).
    #[arg(long)]
    pub output: PathBuf,
    /// Noise-free truth, `t,channel,angle,rate,accel`.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Prediction limits (JSON) at the horizons of `--horizon`, with the build report.
    #[arg(long)]
    pub limits: Option<PathBuf>,
    /// Horizons (s) for `--limits`, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.25,0.5,1.0")]
    pub horizon: Vec<f64>,
    /// With `--limits`: also each channel's joint limit, from the noisy pasts of every
    /// channel (`joint`), beside its own limit as `swellcast skill` scores it (`own`: a
    /// heading's from its increments). A block-Toeplitz solve over all channels: seconds
    /// to a minute for the presets.
    #[arg(long, requires = "limits")]
    pub joint: bool,
    /// Print the build report (order L and diagonal correction per latent) on stderr.
    #[arg(short, long)]
    pub verbose: bool,
}

/// Seconds for people: at most 3 decimals, no trailing zeros (2215 × 0.05 is
/// 110.75000000000001 in binary; the report says 110.75 s).
fn seconds(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// The relative diagonal correction ε, three significant digits (`3.65e-10`), or `0`.
fn correction(eps: f64) -> String {
    if eps == 0.0 {
        "0".into()
    } else {
        format!("{eps:.2e}")
    }
}

fn sea_error(e: SeaError) -> CliError {
    CliError::input(format!("sea: {e}"))
}

pub fn run(args: Args) -> CliResult {
    if !(args.duration > 0.0 && args.duration.is_finite()) {
        return Err(CliError::input(format!(
            "--duration must be positive (got {})",
            args.duration
        )));
    }
    if args.horizon.iter().any(|h| !(*h >= 0.0 && h.is_finite())) {
        return Err(CliError::input("--horizon values must be ≥ 0 seconds"));
    }
    let cfg = SeaConfig::load(&args.sea).map_err(sea_error)?;
    let samples = (args.duration / cfg.dt).round();
    if !(1.0..=1e10).contains(&samples) {
        return Err(CliError::input(format!(
            "--duration {} s gives {samples} samples at dt = {} s",
            args.duration, cfg.dt
        )));
    }
    let mut generator = SeaGenerator::new(&cfg, args.seed).map_err(sea_error)?;
    let report = generator.report().clone();
    if args.verbose {
        for l in &report.latents {
            eprintln!(
                "swellcast simulate: sea {} latent {}: order L = {} lags ({} s), components {}, diagonal correction {}{}",
                report.sea,
                l.name,
                l.order,
                seconds(l.order as f64 * cfg.dt),
                l.components,
                correction(l.correction),
                l.lost_pd_at.map(|k| format!(" (positive definiteness lost at lag {k})")).unwrap_or_default()
            );
        }
    }
    let owned: Vec<String> = generator.channels().to_vec();
    let names: Vec<&str> = owned.iter().map(String::as_str).collect();
    let n = names.len();
    let io = |what: &str, p: &PathBuf, e: std::io::Error| {
        CliError::runtime(format!("{what} {}: {e}", p.display()))
    };
    // The limits first: a sea they cannot be computed for fails before any output.
    let limits_doc = match &args.limits {
        Some(_) => Some(limits_document(&cfg, &args, &names)?),
        None => None,
    };
    let mut series = SeriesWriter::create(&args.output, &names)
        .map_err(|e| io("cannot create", &args.output, e))?;
    let mut truth = match &args.truth {
        Some(p) => Some(TruthWriter::create(p).map_err(|e| io("cannot create", p, e))?),
        None => None,
    };
    let mut s = SeaSample::default();
    for _ in 0..samples as u64 {
        generator.next(&mut s);
        series
            .write(s.t, &s.measured[..n])
            .map_err(|e| io("cannot write", &args.output, e))?;
        if let (Some(w), Some(p)) = (truth.as_mut(), args.truth.as_ref()) {
            for (i, name) in names.iter().enumerate() {
                let t = s.truth[i];
                w.write(s.t, name, t.angle, t.rate, t.accel)
                    .map_err(|e| io("cannot write", p, e))?;
            }
        }
    }
    if let (Some(p), Some(limits)) = (&args.limits, limits_doc) {
        let doc = serde_json::json!({
            "sea": report.sea, "dt": cfg.dt, "seed": args.seed, "samples": samples as u64,
            "build": report, "limits": limits,
        });
        let text =
            serde_json::to_string_pretty(&doc).map_err(|e| CliError::runtime(e.to_string()))?;
        let tmp = p.with_extension("json.tmp");
        std::fs::write(&tmp, text + "\n").map_err(|e| io("cannot write", p, e))?;
        std::fs::rename(&tmp, p).map_err(|e| io("cannot write", p, e))?;
    }
    series
        .finish()
        .map_err(|e| io("cannot finish", &args.output, e))?;
    if let (Some(w), Some(p)) = (truth, args.truth.as_ref()) {
        w.finish().map_err(|e| io("cannot finish", p, e))?;
    }
    Ok(())
}

/// Every channel's limit at every horizon; with `--joint` also its own limit as
/// `swellcast skill` scores it and its joint limit.
fn limits_document(
    cfg: &SeaConfig,
    args: &Args,
    names: &[&str],
) -> Result<Vec<serde_json::Value>, CliError> {
    let targets: Vec<JointTarget> = (0..names.len())
        .flat_map(|channel| {
            args.horizon
                .iter()
                .map(move |&horizon_s| JointTarget { channel, horizon_s })
        })
        .collect();
    let joint = if args.joint {
        Some(joint_prediction_limits(cfg, &targets, None).map_err(sea_error)?)
    } else {
        None
    };
    let mut limits = Vec::new();
    for (k, t) in targets.iter().enumerate() {
        let (i, h) = (t.channel, t.horizon_s);
        let l = prediction_limit(cfg, i, h).map_err(sea_error)?;
        let mut entry = serde_json::json!({ "channel": names[i], "limit": l });
        if let Some(joint) = &joint {
            let own = if cfg.channels[i].heading.is_some() {
                heading_prediction_limit(cfg, i, h).map_err(sea_error)?
            } else {
                l
            };
            entry["own"] = serde_json::json!(own);
            entry["joint"] = serde_json::json!(joint[k]);
        }
        limits.push(entry);
    }
    Ok(limits)
}
