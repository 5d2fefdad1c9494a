//! `swellcast predict`: run the model over a recorded angle file and write, for every
//! sample after the warm-up, channel and horizon, the predicted angle, rate and
//! acceleration with 95 % and 50 % limits (docs/model.md, "The predict command").
//!
//! Streaming and constant memory: one row in, one model step per channel, rows out. The
//! output is written to a temporary file and renamed at the end, so any error (bad line,
//! bad option) leaves no partial output. Every error names the option, or the file and
//! line, on one line, and exits 2.

use crate::error::{CliError, CliResult};
use std::path::{Path, PathBuf};
use swellcast_csv::{is_circular, PredictionRow, PredictionWriter, SeriesReader};
use swellcast_model::carry::CarrySet;
use swellcast_model::{
    horizon_steps, ModelError, ModelKind, ModelSpec, ShipModel, MAX_AR_ORDER, MAX_DIFF,
    MAX_HORIZONS, MAX_MA_ORDER,
};

/// Predict every sample of an angle file (see docs/model.md).
#[derive(clap::Args, Debug)]
#[command(after_long_help = AFTER_HELP)]
pub struct Args {
    /// Input angle series: header `t,<channel>[,<channel>…]`, t in seconds, uniformly
    /// sampled (Δt from the first interval; any interval off by more than 1 % is an
    /// error), angles in degrees. Channels named `yaw` or `heading` are circular.
    #[arg(long, value_name = "IN.csv")]
    pub input: PathBuf,
    /// Horizons in seconds, comma-separated, at most 16 (e.g. 0.25,0.5,1.0). Each is
    /// rounded to whole samples, l = round(h/Δt), which must be ≥ 1.
    #[arg(long, value_name = "H[,H…]")]
    pub horizon: String,
    /// Output file: header `t,channel,horizon,angle,rate,accel,lo95,hi95,lo50,hi50,reliable_s`,
    /// one row per sample after the warm-up (paper 20 s, direct 30 s), channel (input order)
    /// and horizon (given order); each row predicts t + horizon from the samples up to and
    /// including t.
    #[arg(long, value_name = "OUT.csv")]
    pub output: PathBuf,
    /// Model: `direct` = direct multi-horizon RLS regressions (issue 5, docs/skill.md);
    /// `paper` = ARIMA(0,p,q) from the RLS AR(M) on Δᵖz (Liu Feng-qi §2–4). The
    /// --diff/--ar-order/--ma-order/--forgetting options apply to `paper` only.
    #[arg(long, value_name = "NAME", default_value = "direct")]
    pub model: String,
    /// Differencing order p of W = Δᵖz, 1..=3 [default: the model's; paper: 3].
    #[arg(long, value_name = "P")]
    pub diff: Option<String>,
    /// AR order M of the RLS model on W, 1..=64 [default: the model's; paper: 5].
    #[arg(long, value_name = "M")]
    pub ar_order: Option<String>,
    /// MA order q of the prediction form (eq. 9), 1..=8 [default: the model's; paper: 2].
    #[arg(long, value_name = "Q")]
    pub ma_order: Option<String>,
    /// RLS forgetting factor λ in (0, 1]; 1 is the paper's growing memory, 0.999 at
    /// 20 Hz remembers ~50 s [default: 1].
    #[arg(long, value_name = "L")]
    pub forgetting: Option<String>,
    /// Tolerance (degrees) of the reliability horizon, the `reliable_s` column: the
    /// longest horizon whose 95 % half-width stays within it at every shorter horizon
    /// (direct: over every whole-sample step; paper: over the given horizons) [default:
    /// 0.05, as the pipeline's `[model] tolerance_deg`].
    #[arg(long, value_name = "DEG")]
    pub tolerance: Option<String>,
    /// Carried channels (direct model only): `CHANNEL=CARRIER:GAIN[+CARRIER:GAIN…][,…]`,
    /// e.g. `yaw=roll:0.0477,def_mast=def_transverse:0.4938+roll:0.00114`, the gains
    /// fitted on a recording of the same ship by `swellcast fit --carry`. A carried
    /// channel's model sees its samples less the gains × its carriers'; its predictions
    /// are that residual's plus the gains × the carriers' predictions, with limits scored
    /// on those combined predictions (docs/skill.md, *Carried channels*). A carrier must
    /// be a level channel (not yaw/heading). [default: none]
    #[arg(long, value_name = "C=K:G[+K:G…][,…]")]
    pub carry: Option<String>,
}

const AFTER_HELP: &str = "\
Columns: angle in degrees (wrapped into [0, 360) for yaw/heading), rate in °/s, accel in
°/s², lo/hi = angle ∓ 1.96·sd (95 %) and ∓ 0.674·sd (50 %) with sd = √V(l) (eqs. 17, 18;
limits are not wrapped). Rate and acceleration are the derivatives of the forecast's
eventual polynomial (eq. 14) at the horizon: zero acceleration for p = 2, zero rate for
p = 1 (paper model; the direct model's are derivatives of its predicted path, and its sd
its own out-of-sample error, docs/skill.md). reliable_s: the channel's reliability horizon
at t (see --tolerance), the same on each of its rows. Bad input exits 2 with
`FILE:LINE: message` and writes nothing.

Example:
  swellcast predict --input ship.csv --horizon 0.25,0.5,1.0 --output pred.csv";

/// The model options as given, before Δt is known.
struct Options {
    kind: ModelKind,
    horizons: Vec<f64>,
    diff: Option<usize>,
    ar_order: Option<usize>,
    ma_order: Option<usize>,
    forgetting: Option<f64>,
    tolerance: Option<f64>,
}

pub fn run(args: Args) -> CliResult {
    let opts = parse_options(&args)?;
    // Check the model options once, independent of the file (Δt = 1 s placeholder).
    spec_for(&opts, 1.0, false)
        .validate()
        .map_err(option_error)?;

    let input = &args.input;
    let mut reader = SeriesReader::open(input).map_err(|e| CliError::input(e.to_string()))?;
    let channels: Vec<String> = reader.channels().to_vec();
    let mut first = vec![0.0; channels.len()];
    let mut second = vec![0.0; channels.len()];
    let read = |r: &mut SeriesReader, v: &mut [f64]| {
        r.next_row(v).map_err(|e| CliError::input(e.to_string()))
    };
    let (Some(t0), Some(t1)) = (
        read(&mut reader, &mut first)?,
        read(&mut reader, &mut second)?,
    ) else {
        return Err(CliError::input(format!(
            "{}: need at least 2 samples to infer the sampling interval, found {}",
            input.display(),
            reader.rows()
        )));
    };
    let dt = reader.dt().unwrap_or(t1 - t0);
    for &h in &opts.horizons {
        horizon_steps(h, dt).map_err(|e| {
            CliError::input(format!(
                "--horizon: {e} (Δt = {dt} s in {})",
                input.display()
            ))
        })?;
    }
    let circular: Vec<bool> = channels.iter().map(|n| is_circular(n)).collect();
    let carry = match &args.carry {
        Some(text) => CarrySet::parse(text, &channels, &circular)
            .map_err(|e| CliError::input(format!("--carry: {e}")))?,
        None => CarrySet::none(channels.len()),
    };
    if !carry.is_empty() && opts.kind != ModelKind::Direct {
        return Err(CliError::input(
            "--carry: applies to --model direct only (the paper model has no predicted path to combine)",
        ));
    }
    let specs: Vec<ModelSpec> = circular.iter().map(|&c| spec_for(&opts, dt, c)).collect();
    let mut models = ShipModel::new(&specs, &opts.horizons, carry).map_err(option_error)?;

    let mut out = PredictionWriter::create(&args.output)
        .map_err(|e| CliError::runtime(format!("{}: cannot create: {e}", args.output.display())))?;
    let write_err = |e: std::io::Error| {
        CliError::runtime(format!("{}: write failed: {e}", args.output.display()))
    };
    let mut rows_out: u64 = 0;
    let mut step_row = |t: f64, values: &[f64], out: &mut PredictionWriter| -> CliResult {
        models.step(values);
        for (c, name) in channels.iter().enumerate() {
            if !models.is_warm(c) {
                continue;
            }
            let reliable_s = models.reliable_horizon_s(c);
            for p in models.predictions(c) {
                out.write(&PredictionRow {
                    t,
                    channel: name,
                    horizon: p.horizon_s,
                    angle: p.angle,
                    rate: p.rate,
                    accel: p.accel,
                    lo95: p.lo95,
                    hi95: p.hi95,
                    lo50: p.lo50,
                    hi50: p.hi50,
                    reliable_s,
                })
                .map_err(write_err)?;
                rows_out += 1;
            }
        }
        Ok(())
    };
    step_row(t0, &first, &mut out)?;
    step_row(t1, &second, &mut out)?;
    let mut values = first;
    while let Some(t) = read(&mut reader, &mut values)? {
        step_row(t, &values, &mut out)?;
    }
    out.finish().map_err(write_err)?;
    report(
        input,
        &args.output,
        &channels,
        &models,
        reader.rows(),
        rows_out,
    );
    Ok(())
}

/// Logs what the models survived (repairs, resets) so a run's numerics can be audited.
fn report(
    input: &Path,
    output: &Path,
    channels: &[String],
    models: &ShipModel,
    rows_in: u64,
    rows_out: u64,
) {
    for (c, name) in channels.iter().enumerate() {
        if let Some(k) = models.carry_counters(c) {
            tracing::info!(
                channel = %name,
                carrier_missing = k.carrier_missing,
                carrier_fallback = k.carrier_fallback,
                "carried channel: samples without a carrier, or with one on its safe predictor"
            );
        }
        let (e, f) = models.counters(c);
        tracing::info!(
            channel = %name,
            repairs = e.repairs,
            resets = e.resets + f.resets,
            fallbacks = e.fallbacks,
            "model events"
        );
    }
    tracing::info!(
        input = %input.display(),
        output = %output.display(),
        rows_in,
        rows_out,
        "predict done"
    );
}

fn spec_for(opts: &Options, dt: f64, circular: bool) -> ModelSpec {
    let mut spec = ModelSpec::for_kind(opts.kind, dt, circular);
    if let Some(p) = opts.diff {
        spec.diff = p;
    }
    if let Some(m) = opts.ar_order {
        spec.ar_order = m;
    }
    if let Some(q) = opts.ma_order {
        spec.ma_order = q;
    }
    if let Some(l) = opts.forgetting {
        spec.forgetting = l;
    }
    if let Some(t) = opts.tolerance {
        spec.tolerance_deg = t;
    }
    spec
}

/// A model error caused by an option value, named by its command-line flag.
fn option_error(e: ModelError) -> CliError {
    match e {
        ModelError::Spec { field, msg } => {
            let flag = match field {
                "diff" => "--diff",
                "ar_order" => "--ar-order",
                "ma_order" => "--ma-order",
                "forgetting" => "--forgetting",
                "carry" => "--carry",
                other => other,
            };
            CliError::input(format!("{flag}: {msg}"))
        }
        other => CliError::input(format!("--horizon: {other}")),
    }
}

fn parse_options(args: &Args) -> Result<Options, CliError> {
    let kind = ModelKind::from_name(&args.model).ok_or_else(|| {
        let known: Vec<&str> = ModelKind::ALL.iter().map(|(n, _)| *n).collect();
        CliError::input(format!(
            "--model: unknown model `{}` (known: {})",
            args.model,
            known.join(", ")
        ))
    })?;
    let horizons = parse_horizons(&args.horizon)?;
    if kind == ModelKind::Direct {
        let paper_only = [
            ("--diff", args.diff.is_some()),
            ("--ar-order", args.ar_order.is_some()),
            ("--ma-order", args.ma_order.is_some()),
            ("--forgetting", args.forgetting.is_some()),
        ];
        if let Some((flag, _)) = paper_only.iter().find(|(_, given)| *given) {
            return Err(CliError::input(format!(
                "{flag}: applies to --model paper only (the direct model has no such parameter)"
            )));
        }
    }
    Ok(Options {
        kind,
        horizons,
        diff: parse_int(&args.diff, "--diff", MAX_DIFF)?,
        ar_order: parse_int(&args.ar_order, "--ar-order", MAX_AR_ORDER)?,
        ma_order: parse_int(&args.ma_order, "--ma-order", MAX_MA_ORDER)?,
        forgetting: parse_real(
            &args.forgetting,
            "--forgetting",
            "a number in (0, 1]",
            |l| l > 0.0 && l <= 1.0,
        )?,
        tolerance: parse_real(
            &args.tolerance,
            "--tolerance",
            "a positive angle in degrees",
            |t| t.is_finite() && t > 0.0,
        )?,
    })
}

/// An optional real option value that must satisfy `ok` (described by `what`).
fn parse_real(
    v: &Option<String>,
    flag: &str,
    what: &str,
    ok: impl Fn(f64) -> bool,
) -> Result<Option<f64>, CliError> {
    match v {
        None => Ok(None),
        Some(s) => s
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|&x| ok(x))
            .map(Some)
            .ok_or_else(|| CliError::input(format!("{flag}: `{s}` is not {what}"))),
    }
}

fn parse_int(v: &Option<String>, flag: &str, max: usize) -> Result<Option<usize>, CliError> {
    match v {
        None => Ok(None),
        Some(s) => s
            .trim()
            .parse::<usize>()
            .ok()
            .filter(|n| (1..=max).contains(n))
            .map(Some)
            .ok_or_else(|| {
                CliError::input(format!("{flag}: `{s}` is not an integer in 1..={max}"))
            }),
    }
}

fn parse_horizons(s: &str) -> Result<Vec<f64>, CliError> {
    let bad = |msg: String| CliError::input(format!("--horizon: {msg}"));
    let mut out = Vec::new();
    for part in s.split(',') {
        let h: f64 = part
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{}` is not a number of seconds", part.trim())))?;
        if !(h.is_finite() && h > 0.0) {
            return Err(bad(format!(
                "`{}` is not a positive number of seconds",
                part.trim()
            )));
        }
        out.push(h);
    }
    if out.len() > MAX_HORIZONS {
        return Err(bad(format!(
            "{} horizons given, at most {MAX_HORIZONS}",
            out.len()
        )));
    }
    Ok(out)
}
