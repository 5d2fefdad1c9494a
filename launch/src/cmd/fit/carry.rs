//! `swellcast fit --carry PATTERN`: the fixed gains of carried channels on their carriers,
//! by least squares over the whole file (docs/fit.md, *--carry*).
//!
//! Why offline and whole-file: the gains are a property of the ship and its mounting,
//! not of the sea (`swellcast_model::carry`). Estimated online from a run's first
//! minutes they followed the sea state and ruined the yaw after a change of sea; fitted
//! once on a recording of normal operation and held fixed they do not.
//!
//! - A level channel is regressed on its carriers' samples, both with their means
//!   removed (least squares with a constant; only the slopes are reported).
//! - A heading's level is not stationary (course changes and drift dominate it), so it
//!   is regressed through its unwrapped increments over [`HEADING_SPAN_S`] on the
//!   carriers' increments over the same span, means removed likewise. The gain of a
//!   level on a level is the gain of their increments, so the result pastes into
//!   `--carry` the same way.
//!
//! One Householder QR of the centred columns per channel (nalgebra): no normal
//! equations, so carriers that move together (def_transverse holds a share of the roll)
//! lose nothing to squaring the condition number.

use super::{read_series, samples_and_dt, Series};
use crate::error::{emit, CliError, CliResult};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::path::Path;
use swellcast_csv::is_circular;
use swellcast_model::carry::{parse_pattern, Carry, CarrySet};

/// Span of a heading's increments, seconds: long enough that the wave-induced part of
/// the yaw (periods of 6–10 s) moves well above the sensor's quantisation and noise,
/// short enough that the drift and course changes stay a small part of each increment.
const HEADING_SPAN_S: f64 = 1.0;

/// Rows needed per estimated parameter (each gain and the mean). Below it the gains
/// are mostly sampling noise and the standard errors themselves unreliable.
const ROWS_PER_PARAMETER: usize = 10;

/// A column whose centred part (the QR's diagonal entry for it) is below this share of
/// its raw size is constant, or a combination of the columns before it, to the
/// precision of the data: rounding of the mean leaves ~n·ε of the size, far below.
const RANK_TOLERANCE: f64 = 1e-9;

/// Significant digits of the gains in the text report and the `carry:` line. The
/// standard errors are 1e-3..1e-2 of the gains on a few minutes of sea, so six digits
/// lose nothing while staying readable.
const GAIN_DIGITS: usize = 6;

/// One carried channel's regression.
#[derive(Debug, Clone, Serialize)]
pub struct CarryFit {
    pub channel: String,
    /// True for a heading: the regression is on increments over `lag` samples.
    pub heading: bool,
    /// Samples spanned by each increment (headings only; `null` for a level channel).
    pub lag: Option<usize>,
    pub carriers: Vec<String>,
    /// Least-squares slope on each carrier (same order as `carriers`).
    pub gains: Vec<f64>,
    /// Classical OLS standard errors: √(s² [(XᵀX)⁻¹]_jj), s² = SSR / (n − p − 1), X the
    /// centred carriers. They assume independent rows (docs/fit.md).
    pub std_err: Vec<f64>,
    /// Share of the target's variance (over the rows used) the carriers explain.
    pub r2: f64,
    /// Rows of the regression: the samples, or the increments for a heading.
    pub nobs: usize,
}

#[derive(Debug, Serialize)]
struct CarryReport {
    input: String,
    dt: f64,
    samples: usize,
    fits: Vec<CarryFit>,
    /// The gains in the text form of `--carry` (`CHANNEL=CARRIER:GAIN…`), rounded to
    /// [`GAIN_DIGITS`] significant digits.
    carry: String,
}

fn carry_err(msg: impl std::fmt::Display) -> CliError {
    CliError::input(format!("--carry: {msg}"))
}

/// Reads `input`, fits every carried channel of `pattern` and prints the report.
pub fn run(input: &Path, pattern: &str, json: bool) -> CliResult {
    let series = read_series(input)?;
    let (samples, dt) = samples_and_dt(&series, input)?;
    let circular: Vec<bool> = series.names.iter().map(|n| is_circular(n)).collect();
    let carries = parse_pattern(pattern, &series.names, &circular).map_err(carry_err)?;
    if carries.is_empty() {
        return Err(carry_err(format!(
            "`{pattern}` names no carried channel (CHANNEL=CARRIER[+CARRIER…])"
        )));
    }
    let lag = heading_lag(dt);
    let fits = carries
        .iter()
        .map(|(c, carriers)| fit_carry(&series, *c, carriers, circular[*c].then_some(lag)))
        .collect::<Result<Vec<_>, _>>()?;
    let carry = carry_text(&fits, &carries, &series.names, &circular)?;
    let report = CarryReport {
        input: input.display().to_string(),
        dt,
        samples,
        fits,
        carry,
    };
    let text = if json {
        let mut s = serde_json::to_string_pretty(&report)
            .map_err(|e| CliError::runtime(format!("cannot encode the report: {e}")))?;
        s.push('\n');
        s
    } else {
        render(&report)
    };
    emit(&text)
}

/// Samples spanned by a heading's increment: [`HEADING_SPAN_S`] rounded to the grid, at
/// least one sample (a file sampled slower than every 2 s has no finer increment).
fn heading_lag(dt: f64) -> usize {
    let k = (HEADING_SPAN_S / dt).round();
    if k >= 1.0 {
        // dt > 0 (the reader's times increase), so k is finite; a huge k saturates and
        // leaves no increment, which the row count then refuses.
        k as usize
    } else {
        1
    }
}

/// The regression's values of one channel: its unwrapped samples, or their increments
/// over `lag` samples (z_t − z_{t−lag}, t ≥ lag).
fn column(unwrapped: &[f64], lag: Option<usize>) -> Vec<f64> {
    match lag {
        None => unwrapped.to_vec(),
        Some(k) => unwrapped
            .iter()
            .skip(k)
            .zip(unwrapped)
            .map(|(a, b)| a - b)
            .collect(),
    }
}

/// `values` less their mean, or which row is not finite. The reader refuses non-finite
/// values, but an increment or a mean of values near the f64 limit can overflow: a fit on
/// an overflowed row would be silently wrong.
fn centred(values: &[f64]) -> Result<Vec<f64>, String> {
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(format!("row {} of the regression", i + 1));
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    if !mean.is_finite() {
        return Err("the mean (values too large)".into());
    }
    Ok(values.iter().map(|v| v - mean).collect())
}

fn norm(values: &[f64]) -> f64 {
    values.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Regresses channel `c` on `carriers` (indices into `series`); `lag` is `Some` for a
/// heading, whose increments are regressed.
fn fit_carry(
    series: &Series,
    c: usize,
    carriers: &[usize],
    lag: Option<usize>,
) -> Result<CarryFit, CliError> {
    let name = &series.names[c];
    let carrier_names: Vec<String> = carriers.iter().map(|&k| series.names[k].clone()).collect();
    let what = format!("`{name}` on {}", carrier_names.join("+"));
    let p = carriers.len();
    let y_raw = column(&series.unwrapped[c], lag);
    let n = y_raw.len();
    let needed = ROWS_PER_PARAMETER * (p + 1);
    if n < needed {
        let rows = match lag {
            Some(k) => format!("{n} rows (increments over {k} samples)"),
            None => format!("{n} rows"),
        };
        return Err(carry_err(format!(
            "{what}: {rows}, need at least {needed} ({ROWS_PER_PARAMETER} per gain and for the mean)"
        )));
    }
    let not_finite =
        |channel: &str, e: String| carry_err(format!("{what}: `{channel}` is not finite at {e}"));
    let y = centred(&y_raw).map_err(|e| not_finite(name, e))?;
    let mut x_raw = Vec::with_capacity(p);
    let mut x = Vec::with_capacity(p);
    for &k in carriers {
        let raw = column(&series.unwrapped[k], lag);
        x.push(centred(&raw).map_err(|e| not_finite(&series.names[k], e))?);
        x_raw.push(raw);
    }
    let sst = norm(&y).powi(2);
    if sst <= (RANK_TOLERANCE * norm(&y_raw)).powi(2) {
        return Err(carry_err(format!(
            "{what}: `{name}` is constant over the {n} rows used: there is nothing to explain"
        )));
    }
    // One factor of [X | y]: R's leading p×p block solves for the gains, its column p
    // holds Qᵀy, and its last diagonal entry squared is the residual sum of squares, so
    // nothing is subtracted from nearly equal sums (as in common/model/src/order.rs).
    let xy = DMatrix::from_fn(n, p + 1, |i, j| if j < p { x[j][i] } else { y[i] });
    let full = xy.qr().r();
    for (j, raw) in x_raw.iter().enumerate() {
        let size = norm(raw);
        if size == 0.0 || full[(j, j)].abs() <= RANK_TOLERANCE * size {
            return Err(carry_err(format!(
                "{what}: the regression is singular: `{}` is constant over the rows used, or a combination of the carriers before it",
                carrier_names[j]
            )));
        }
    }
    let r = full.view((0, 0), (p, p)).into_owned();
    let qty = DVector::from_fn(p, |j, _| full[(j, p)]);
    let singular = || carry_err(format!("{what}: the regression is singular"));
    let beta = r.solve_upper_triangular(&qty).ok_or_else(singular)?;
    let ssr = full[(p, p)].powi(2);
    let r_inv = r
        .solve_upper_triangular(&DMatrix::identity(p, p))
        .ok_or_else(singular)?;
    let s2 = ssr / (n - p - 1) as f64;
    // (XᵀX)⁻¹ = R⁻¹R⁻ᵀ: its diagonal is the squared row norms of R⁻¹.
    let std_err: Vec<f64> = (0..p)
        .map(|j| (s2 * r_inv.row(j).norm_squared()).sqrt())
        .collect();
    let gains: Vec<f64> = beta.iter().copied().collect();
    let r2 = 1.0 - ssr / sst;
    if gains.iter().chain(&std_err).any(|v| !v.is_finite()) || !r2.is_finite() {
        return Err(carry_err(format!(
            "{what}: the fit is not finite (values too large for the sums of squares)"
        )));
    }
    Ok(CarryFit {
        channel: name.clone(),
        heading: lag.is_some(),
        lag,
        carriers: carrier_names,
        gains,
        std_err,
        r2,
        nobs: n,
    })
}

/// `v` rounded to `digits` significant digits (`v` itself if it cannot be).
fn round_sig(v: f64, digits: usize) -> f64 {
    let prec = digits.saturating_sub(1);
    format!("{v:.prec$e}").parse().unwrap_or(v)
}

/// `v` to `digits` significant digits, written without an exponent (Rust's shortest
/// decimal form of the rounded value, which `CarrySet::parse` reads back exactly).
fn sig(v: f64, digits: usize) -> String {
    round_sig(v, digits).to_string()
}

/// The `--carry` text of the fitted gains, checked to parse back to the same set: a line
/// the operator pastes must be one `swellcast predict` accepts.
fn carry_text(
    fits: &[CarryFit],
    carries: &[(usize, Vec<usize>)],
    names: &[String],
    circular: &[bool],
) -> Result<String, CliError> {
    let set: Vec<Carry> = fits
        .iter()
        .zip(carries)
        .map(|(f, (c, carriers))| Carry {
            channel: *c,
            carriers: carriers
                .iter()
                .zip(&f.gains)
                .map(|(&k, &g)| (k, round_sig(g, GAIN_DIGITS)))
                .collect(),
        })
        .collect();
    let internal = |e: String| CliError::runtime(format!("internal: the carry line: {e}"));
    let set = CarrySet::new(set, names, circular).map_err(|e| internal(e.to_string()))?;
    let text = set.display(names).to_string();
    match CarrySet::parse(&text, names, circular) {
        Ok(back) if back == set => Ok(text),
        Ok(_) => Err(internal(format!("`{text}` parses to other gains"))),
        Err(e) => Err(internal(format!("`{text}`: {e}"))),
    }
}

/// One line per carried channel, as an equation, then the paste line.
fn render(report: &CarryReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    // Writing to a String cannot fail; `let _` keeps clippy quiet without unwraps.
    let _ = writeln!(
        s,
        "carried-channel gains: {}, {} samples, Δt = {} s; least squares with a constant (headings: on increments over {} s)",
        report.input, report.samples, report.dt, HEADING_SPAN_S
    );
    for f in &report.fits {
        let terms: Vec<String> = f
            .carriers
            .iter()
            .zip(f.gains.iter().zip(&f.std_err))
            .map(|(k, (g, e))| format!("{} (s.e. {}) × {k}", sig(*g, GAIN_DIGITS), sig(*e, 3)))
            .collect();
        let rows = match f.lag {
            Some(k) => format!("n = {} increments over {k} samples", f.nobs),
            None => format!("n = {}", f.nobs),
        };
        let lhs = if f.heading {
            format!("Δ{}", f.channel)
        } else {
            f.channel.clone()
        };
        let _ = writeln!(
            s,
            "{lhs} = {}; R^2 = {:.4}, {rows}",
            terms.join(" + "),
            f.r2
        );
    }
    let _ = writeln!(s, "carry: {}", report.carry);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_keeps_significant_digits_and_parses_back() {
        assert_eq!(sig(0.049_893_127, 6), "0.0498931");
        assert_eq!(sig(0.5, 6), "0.5");
        assert_eq!(sig(-0.001_012_345_6, 6), "-0.00101235");
        assert_eq!(sig(1.234_567e-9, 4), "0.000000001235");
        assert_eq!(sig(0.0, 6), "0");
    }

    #[test]
    fn heading_lag_is_one_second_on_the_grid() {
        assert_eq!(heading_lag(0.05), 20);
        assert_eq!(heading_lag(0.1), 10);
        assert_eq!(heading_lag(0.3), 3);
        assert_eq!(heading_lag(5.0), 1);
    }

    #[test]
    fn increments_span_lag_samples() {
        assert_eq!(column(&[1.0, 2.0, 4.0, 7.0], Some(2)), vec![3.0, 5.0]);
        assert_eq!(column(&[1.0, 2.0], Some(3)), Vec::<f64>::new());
    }

    fn series(names: &[&str], cols: Vec<Vec<f64>>) -> Series {
        Series {
            names: names.iter().map(|s| s.to_string()).collect(),
            raw: cols.clone(),
            unwrapped: cols,
            dt: Some(0.05),
        }
    }

    /// An exact linear relation with a constant is recovered exactly (R² = 1).
    #[test]
    fn exact_relation_is_recovered() {
        let a: Vec<f64> = (0..200).map(|i| (i as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = (0..200).map(|i| (i as f64 * 0.11).cos()).collect();
        let y: Vec<f64> = a
            .iter()
            .zip(&b)
            .enumerate()
            .map(|(i, (a, b))| 3.0 + 0.5 * a - 0.25 * b + 1e-3 * (i as f64 * 1.7).sin())
            .collect();
        let s = series(&["a", "b", "y"], vec![a, b, y]);
        let f = fit_carry(&s, 2, &[0, 1], None).expect("fit");
        assert!((f.gains[0] - 0.5).abs() < 1e-3, "{:?}", f.gains);
        assert!((f.gains[1] + 0.25).abs() < 1e-3, "{:?}", f.gains);
        assert!(f.r2 > 0.999_99);
        assert_eq!(f.nobs, 200);
    }

    #[test]
    fn constant_carrier_is_singular() {
        let a: Vec<f64> = (0..200).map(|i| (i as f64 * 0.37).sin()).collect();
        let s = series(&["a", "c", "y"], vec![a.clone(), vec![0.1; 200], a]);
        let e = fit_carry(&s, 2, &[0, 1], None).expect_err("singular");
        assert!(e.to_string().contains("singular"), "{e}");
        assert!(e.to_string().contains("`c`"), "{e}");
    }
}
