//! `swellcast fit`: the paper's offline "multiple regression analysis" (§3) on a recorded
//! angle file: per channel, AR(1..Mmax) order selection on W = Δᵖz by FPE (the paper's
//! criterion, Akaike 1969), AIC and BIC; the chosen AR(M) with standard errors; its MA(q)
//! forms (eq. 9, σ_a by eq. 10) as in the paper's tables; and the real-time RLS estimate
//! after the whole file against the batch one. Definitions: docs/fit.md.
//!
//! The file is read whole (this is an offline command; memory is 16 bytes per sample and
//! channel). Any bad line ends the command with exit 2 and a `FILE:LINE: message` error:
//! an order selection on silently patched data would be worse than none.
//!
//! With `--carry PATTERN` the command estimates instead the fixed gains of carried
//! channels on their carriers ([`carry`], docs/fit.md, *--carry*): the same file, read
//! the same way, a different question, so the order-selection options are refused with it.

mod analysis;
mod carry;
mod render;

use crate::error::{CliError, CliResult};
use analysis::{fit_channel, ChannelFit, FitOptions};
use serde::Serialize;
use std::path::PathBuf;
use swellcast_csv::{is_circular, SeriesReader};
use swellcast_model::order::Criterion;
use swellcast_model::{Unwrapper, MAX_AR_ORDER, MAX_MA_ORDER};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Angle series CSV (`t,<channel>[,<channel>…]`, degrees, uniform sampling).
    #[arg(long)]
    pub input: PathBuf,
    /// Largest AR order M tried (1..=64).
    #[arg(long, default_value_t = 12)]
    pub max_order: usize,
    /// Differencing order p of W = Δᵖz (1..=3; the paper uses 3).
    #[arg(long, default_value_t = 3)]
    pub diff: usize,
    /// MA orders q of the prediction forms to print (comma-separated, 1..=8).
    #[arg(long, value_delimiter = ',', default_value = "2,3")]
    pub ma_order: Vec<usize>,
    /// Criterion that chooses M: fpe (the paper's), aic or bic.
    #[arg(long, default_value = "fpe", value_parser = parse_criterion)]
    pub criterion: Criterion,
    /// Estimate the gains of carried channels instead of selecting orders, e.g.
    /// `yaw=roll,def_mast=def_transverse+roll`.
    ///
    /// A carried channel holds a fixed share of other channels' motion (the yaw holds a
    /// share of the roll, def_mast about half of def_transverse). PATTERN names each
    /// carried channel and its carriers (level channels, not headings), without gains:
    /// `CHANNEL=CARRIER[+CARRIER…][,CHANNEL=…]`. Each carried channel is regressed on its
    /// carriers by least squares with a constant over the whole file; a heading (yaw,
    /// heading), whose level wanders, on its increments over 1 s against the carriers'
    /// increments over the same span. Printed per channel: the gains, their standard
    /// errors, R² and the rows used; then a line `carry: …` with the gains in the form
    /// `--carry` of `swellcast predict` and `swellcast skill` takes.
    ///
    /// The gains are a property of the ship and its mounting, not of the sea: fit them
    /// once on a recording of normal operation and hold them fixed. Not with
    /// --max-order, --diff, --ma-order or --criterion (they belong to the order selection).
    #[arg(
        long,
        value_name = "PATTERN",
        conflicts_with_all = ["max_order", "diff", "ma_order", "criterion"]
    )]
    pub carry: Option<String>,
    /// Print one JSON document instead of the text report.
    #[arg(long)]
    pub json: bool,
}

fn parse_criterion(s: &str) -> Result<Criterion, String> {
    match s.to_ascii_lowercase().as_str() {
        "fpe" => Ok(Criterion::Fpe),
        "aic" => Ok(Criterion::Aic),
        "bic" => Ok(Criterion::Bic),
        _ => Err(format!("`{s}` is not one of fpe, aic, bic")),
    }
}

/// One channel's outcome: a fit, or why it could not be made (the others still are).
#[derive(Debug, Serialize)]
#[serde(untagged)]
enum ChannelOutcome {
    Fitted(Box<ChannelFit>),
    Failed { channel: String, error: String },
}

#[derive(Debug, Serialize)]
struct Report {
    input: String,
    dt: f64,
    samples: usize,
    max_order: usize,
    diff: usize,
    criterion: &'static str,
    channels: Vec<ChannelOutcome>,
}

/// The raw and unwrapped samples of every channel, in file order.
struct Series {
    names: Vec<String>,
    raw: Vec<Vec<f64>>,
    unwrapped: Vec<Vec<f64>>,
    dt: Option<f64>,
}

fn read_series(path: &std::path::Path) -> Result<Series, CliError> {
    let mut reader = SeriesReader::open(path).map_err(|e| CliError::input(e.to_string()))?;
    let names = reader.channels().to_vec();
    let mut unwrappers: Vec<Unwrapper> = names
        .iter()
        .map(|n| Unwrapper::new(is_circular(n)))
        .collect();
    let mut row = vec![0.0; names.len()];
    let mut raw = vec![Vec::new(); names.len()];
    let mut unwrapped = vec![Vec::new(); names.len()];
    while reader
        .next_row(&mut row)
        .map_err(|e| CliError::input(e.to_string()))?
        .is_some()
    {
        for (c, &v) in row.iter().enumerate() {
            raw[c].push(v);
            unwrapped[c].push(unwrappers[c].unwrap(v));
        }
    }
    Ok(Series {
        names,
        raw,
        unwrapped,
        dt: reader.dt(),
    })
}

/// The number of samples per channel and the sampling interval, which needs two samples.
fn samples_and_dt(series: &Series, path: &std::path::Path) -> Result<(usize, f64), CliError> {
    let samples = series.raw.first().map_or(0, Vec::len);
    match series.dt {
        Some(dt) => Ok((samples, dt)),
        None => Err(CliError::input(format!(
            "{}: needs at least two samples to infer Δt, has {samples}",
            path.display()
        ))),
    }
}

fn validate(args: &Args) -> Result<(), CliError> {
    if !(1..=MAX_AR_ORDER).contains(&args.max_order) {
        return Err(CliError::input(format!(
            "--max-order {} is not in 1..={MAX_AR_ORDER}",
            args.max_order
        )));
    }
    if !(1..=3).contains(&args.diff) {
        return Err(CliError::input(format!(
            "--diff {} is not in 1..=3",
            args.diff
        )));
    }
    if let Some(q) = args
        .ma_order
        .iter()
        .find(|q| !(1..=MAX_MA_ORDER).contains(*q))
    {
        return Err(CliError::input(format!(
            "--ma-order {q} is not in 1..={MAX_MA_ORDER}"
        )));
    }
    Ok(())
}

pub fn run(args: Args) -> CliResult {
    if let Some(pattern) = &args.carry {
        return carry::run(&args.input, pattern, args.json);
    }
    validate(&args)?;
    let series = read_series(&args.input)?;
    let (samples, dt) = samples_and_dt(&series, &args.input)?;
    let opts = FitOptions {
        max_order: args.max_order,
        diff: args.diff,
        ma_orders: args.ma_order.clone(),
        criterion: args.criterion,
        dt,
    };
    let mut channels = Vec::with_capacity(series.names.len());
    for (c, name) in series.names.iter().enumerate() {
        let outcome = match fit_channel(
            name,
            &series.raw[c],
            &series.unwrapped[c],
            is_circular(name),
            &opts,
        ) {
            Ok(fit) => ChannelOutcome::Fitted(Box::new(fit)),
            Err(error) => {
                tracing::warn!(channel = %name, %error, "channel not fitted");
                ChannelOutcome::Failed {
                    channel: name.clone(),
                    error,
                }
            }
        };
        channels.push(outcome);
    }
    let fitted = channels
        .iter()
        .filter(|c| matches!(c, ChannelOutcome::Fitted(_)))
        .count();
    let report = Report {
        input: args.input.display().to_string(),
        dt,
        samples,
        max_order: args.max_order,
        diff: args.diff,
        criterion: args.criterion.name(),
        channels,
    };
    print_report(&report, args.json)?;
    if fitted == 0 {
        return Err(CliError::input(format!(
            "{}: no channel could be fitted",
            args.input.display()
        )));
    }
    Ok(())
}

fn print_report(report: &Report, json: bool) -> CliResult {
    use std::io::Write;
    let text = if json {
        serde_json::to_string_pretty(report)
            .map_err(|e| CliError::runtime(format!("cannot encode the report: {e}")))?
    } else {
        let mut s = String::new();
        for ch in &report.channels {
            match ch {
                ChannelOutcome::Fitted(f) => s.push_str(&render::channel_report(f, report.dt)),
                ChannelOutcome::Failed { channel, error } => {
                    s.push_str(&format!("channel {channel}: not fitted: {error}\n"))
                }
            }
            s.push('\n');
        }
        s
    };
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", text.trim_end())
        .map_err(|e| CliError::runtime(format!("cannot write the report: {e}")))
}
