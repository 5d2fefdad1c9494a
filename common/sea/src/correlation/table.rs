//! Correlation tables: R_s read from a CSV, or estimated from a recorded series — the
//! paper's way ("the correlation functions are computed from measured data", §6).

use crate::table_csv::read_rows;
use std::path::Path;
use swellcast_csv::{InputError, SeriesReader};

/// Reads `lag,r` rows (header required, lags 0, 1, 2, … in order, r in deg²).
pub fn read_table(path: &Path) -> Result<Vec<f64>, InputError> {
    let mut r = Vec::new();
    read_rows(
        path,
        "lag,r",
        |cols| cols.len() == 2 && cols[0] == "lag",
        2,
        |row| {
            let lag = row.lag(0)?;
            if lag != r.len() {
                return Err(row.error(format!("expected lag {}, found {lag}", r.len())));
            }
            let v = row.correlation(1)?;
            if lag == 0 && v <= 0.0 {
                return Err(row.error("R_0 (the variance) must be positive"));
            }
            r.push(v);
            Ok(())
        },
    )?;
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
