//! Correlation tables: R_s read from a CSV, or estimated from a recorded series — the
//! paper's way ("the correlation functions are computed from measured data", §6).

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;
use swellcast_csv::{InputError, SeriesReader};

/// Reads `lag,r` rows (header required, lags 0, 1, 2, … in order, r in deg²).
pub fn read_table(path: &Path) -> Result<Vec<f64>, InputError> {
    let file = File::open(path).map_err(|e| InputError::new(path, None, e.to_string()))?;
    let mut lines = BufReader::new(file).lines();
    let header = match lines.next() {
        Some(l) => l.map_err(|e| InputError::new(path, Some(1), e.to_string()))?,
        None => {
            return Err(InputError::new(
                path,
                None,
                "empty file, expected header `lag,r`",
            ))
        }
    };
    let cols: Vec<&str> = header.trim().split(',').map(str::trim).collect();
    if cols.len() != 2 || cols[0] != "lag" {
        return Err(InputError::new(
            path,
            Some(1),
            format!("header must be `lag,r`, found `{}`", header.trim()),
        ));
    }
    let mut r = Vec::new();
    for (i, line) in lines.enumerate() {
        let n = i as u64 + 2;
        let line = line.map_err(|e| InputError::new(path, Some(n), e.to_string()))?;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.trim().split(',').map(str::trim).collect();
        if fields.len() != 2 {
            return Err(InputError::new(
                path,
                Some(n),
                format!("expected 2 fields, found {}", fields.len()),
            ));
        }
        let lag: usize = fields[0].parse().map_err(|_| {
            InputError::new(
                path,
                Some(n),
                format!("lag `{}` is not a whole number", fields[0]),
            )
        })?;
        if lag != r.len() {
            return Err(InputError::new(
                path,
                Some(n),
                format!("expected lag {}, found {lag}", r.len()),
            ));
        }
        let v: f64 = fields[1].parse().map_err(|_| {
            InputError::new(path, Some(n), format!("`{}` is not a number", fields[1]))
        })?;
        if !v.is_finite() {
            return Err(InputError::new(path, Some(n), "correlation must be finite"));
        }
        if lag == 0 && v <= 0.0 {
            return Err(InputError::new(
                path,
                Some(n),
                "R_0 (the variance) must be positive",
            ));
        }
        r.push(v);
    }
    if r.is_empty() {
        return Err(InputError::new(path, None, "no rows: need at least lag 0"));
    }
    Ok(r)
}

/// The biased sample autocovariance r_s = (1/N) Σ (y_k − ȳ)(y_{k+s} − ȳ), s = 0..=max_lag,
/// of column `column` of a recorded `t,<channel>…` file sampled at `dt`.
///
/// *Why biased*: the 1/N estimator is always a positive semidefinite sequence, so the
/// simulator can use it; the 1/(N−s) one is not.
pub fn estimate_autocovariance(
    path: &Path,
    column: &str,
    dt: f64,
    max_lag: usize,
) -> Result<Vec<f64>, InputError> {
    let mut reader = SeriesReader::open(path)?;
    let idx = reader
        .channels()
        .iter()
        .position(|c| c == column)
        .ok_or_else(|| InputError::new(path, Some(1), format!("no column `{column}`")))?;
    let mut row = vec![0.0; reader.channels().len()];
    let mut y = Vec::new();
    while reader.next_row(&mut row)?.is_some() {
        y.push(row[idx]);
    }
    if let Some(file_dt) = reader.dt() {
        if (file_dt - dt).abs() > 0.01 * dt {
            return Err(InputError::new(
                path,
                None,
                format!("sampled every {file_dt} s but the sea has dt = {dt} s"),
            ));
        }
    }
    if y.len() < 2 * (max_lag + 1) {
        return Err(InputError::new(
            path,
            None,
            format!(
                "{} samples are too few to estimate {} lags (need ≥ {})",
                y.len(),
                max_lag + 1,
                2 * (max_lag + 1)
            ),
        ));
    }
    let n = y.len();
    let mean = y.iter().sum::<f64>() / n as f64;
    for v in &mut y {
        *v -= mean;
    }
    let r: Vec<f64> = (0..=max_lag)
        .map(|s| {
            y[..n - s]
                .iter()
                .zip(&y[s..])
                .map(|(a, b)| a * b)
                .sum::<f64>()
                / n as f64
        })
        .collect();
    if r[0] <= 0.0 {
        return Err(InputError::new(
            path,
            None,
            format!("column `{column}` is constant"),
        ));
    }
    Ok(r)
}
