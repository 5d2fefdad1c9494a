//! The R_s table CSV of a `[[cross]]` group of kind `table`.
//!
//! Long format, one entry per row: `lag,row,column,r` with `row`, `column` channel names
//! of the group and r = R_s[row][column] = E[x_row(K) x_column(K+s)] (deg², the paper's
//! R_s). Every lag 0..=max must give all p² entries, in any order.

use crate::table_csv::{read_rows, Row};
use std::path::Path;
use swellcast_csv::InputError;

/// Reads the table for the channels `names` (the group's order); returns Γ(s) = R_sᵀ,
/// s = 0..=max lag, p×p row-major per lag.
pub fn read_cross_table(path: &Path, names: &[String]) -> Result<Vec<f64>, InputError> {
    let p = names.len();
    // entries[s][b*p + a] = R_s[a][b] (Γ(s)[b][a]); NaN = not given yet
    let mut entries: Vec<Vec<f64>> = Vec::new();
    let index = |name: &str, row: &Row<'_>| -> Result<usize, InputError> {
        names.iter().position(|c| c == name).ok_or_else(|| {
            row.error(format!(
                "`{name}` is not a channel of this group ({})",
                names.join(", ")
            ))
        })
    };
    read_rows(
        path,
        "lag,row,column,r",
        |cols| cols == ["lag", "row", "column", "r"],
        4,
        |row| {
            let f = row.fields;
            let lag = row.lag(0)?;
            if lag > crate::config::LAG_CEILING {
                return Err(row.error(format!(
                    "lag {lag} is beyond the ceiling {}",
                    crate::config::LAG_CEILING
                )));
            }
            let (a, b) = (index(f[1], row)?, index(f[2], row)?);
            let r = row.correlation(3)?;
            if entries.len() <= lag {
                entries.resize(lag + 1, vec![f64::NAN; p * p]);
            }
            let slot = &mut entries[lag][b * p + a];
            if !slot.is_nan() {
                return Err(row.error(format!("R_{lag}[{}][{}] is given twice", f[1], f[2])));
            }
            *slot = r;
            Ok(())
        },
    )?;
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
