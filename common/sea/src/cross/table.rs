//! The R_s table CSV of a `[[cross]]` group of kind `table`.
//!
//! Long format, one entry per row: `lag,row,column,r` with `row`, `column` channel names
//! of the group and r = R_s[row][column] = E[x_row(K) x_column(K+s)] (deg², the paper's
//! R_s). Every lag 0..=max must give all p² entries, in any order.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;
use swellcast_csv::InputError;

/// Reads the table for the channels `names` (the group's order); returns Γ(s) = R_sᵀ,
/// s = 0..=max lag, p×p row-major per lag.
pub fn read_cross_table(path: &Path, names: &[String]) -> Result<Vec<f64>, InputError> {
    let p = names.len();
    let file = File::open(path).map_err(|e| InputError::new(path, None, e.to_string()))?;
    let mut lines = BufReader::new(file).lines();
    let header = match lines.next() {
        Some(l) => l.map_err(|e| InputError::new(path, Some(1), e.to_string()))?,
        None => {
            return Err(InputError::new(
                path,
                None,
                "empty file, expected header `lag,row,column,r`",
            ))
        }
    };
    let cols: Vec<&str> = header.trim().split(',').map(str::trim).collect();
    if cols != ["lag", "row", "column", "r"] {
        return Err(InputError::new(
            path,
            Some(1),
            format!(
                "header must be `lag,row,column,r`, found `{}`",
                header.trim()
            ),
        ));
    }
    // entries[s][b*p + a] = R_s[a][b] (Γ(s)[b][a]); NaN = not given yet
    let mut entries: Vec<Vec<f64>> = Vec::new();
    let index = |name: &str, n: u64| -> Result<usize, InputError> {
        names.iter().position(|c| c == name).ok_or_else(|| {
            InputError::new(
                path,
                Some(n),
                format!(
                    "`{name}` is not a channel of this group ({})",
                    names.join(", ")
                ),
            )
        })
    };
    for (i, line) in lines.enumerate() {
        let n = i as u64 + 2;
        let line = line.map_err(|e| InputError::new(path, Some(n), e.to_string()))?;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.trim().split(',').map(str::trim).collect();
        if f.len() != 4 {
            return Err(InputError::new(
                path,
                Some(n),
                format!("expected 4 fields, found {}", f.len()),
            ));
        }
        let lag: usize = f[0].parse().map_err(|_| {
            InputError::new(
                path,
                Some(n),
                format!("lag `{}` is not a whole number ≥ 0", f[0]),
            )
        })?;
        if lag > crate::config::LAG_CEILING {
            return Err(InputError::new(
                path,
                Some(n),
                format!(
                    "lag {lag} is beyond the ceiling {}",
                    crate::config::LAG_CEILING
                ),
            ));
        }
        let (a, b) = (index(f[1], n)?, index(f[2], n)?);
        let r: f64 = f[3]
            .parse()
            .map_err(|_| InputError::new(path, Some(n), format!("`{}` is not a number", f[3])))?;
        if !r.is_finite() {
            return Err(InputError::new(path, Some(n), "correlation must be finite"));
        }
        if entries.len() <= lag {
            entries.resize(lag + 1, vec![f64::NAN; p * p]);
        }
        let slot = &mut entries[lag][b * p + a];
        if !slot.is_nan() {
            return Err(InputError::new(
                path,
                Some(n),
                format!("R_{lag}[{}][{}] is given twice", f[1], f[2]),
            ));
        }
        *slot = r;
    }
    if entries.is_empty() {
        return Err(InputError::new(path, None, "no rows: need at least lag 0"));
    }
    for (s, m) in entries.iter().enumerate() {
        if let Some(k) = m.iter().position(|v| v.is_nan()) {
            let (b, a) = (k / p, k % p);
            return Err(InputError::new(
                path,
                None,
                format!(
                    "R_{s}[{}][{}] is missing: every lag 0..={} needs all {} entries",
                    names[a],
                    names[b],
                    entries.len() - 1,
                    p * p
                ),
            ));
        }
    }
    Ok(entries.concat())
}
