//! The small headed CSV tables of a sea configuration (a correlation table, a
//! `[[cross]]` table): the required header, the data rows with their line numbers, and
//! located errors for their fields. One reader for both, so both report alike.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;
use swellcast_csv::InputError;

/// One data row: its 1-based line number and its fields (trimmed).
pub(crate) struct Row<'a> {
    path: &'a Path,
    pub line: u64,
    pub fields: &'a [&'a str],
}

impl Row<'_> {
    /// An error located at this row.
    pub fn error(&self, message: impl Into<String>) -> InputError {
        InputError::new(self.path, Some(self.line), message)
    }

    /// Field `i` as a lag (a whole number ≥ 0).
    pub fn lag(&self, i: usize) -> Result<usize, InputError> {
        self.fields[i].parse().map_err(|_| {
            self.error(format!(
                "lag `{}` is not a whole number ≥ 0",
                self.fields[i]
            ))
        })
    }

    /// Field `i` as a finite correlation value.
    pub fn correlation(&self, i: usize) -> Result<f64, InputError> {
        let v: f64 = self.fields[i]
            .parse()
            .map_err(|_| self.error(format!("`{}` is not a number", self.fields[i])))?;
        if !v.is_finite() {
            return Err(self.error("correlation must be finite"));
        }
        Ok(v)
    }
}

/// Reads `path`: its first line must be a header that `header_ok` accepts (`header` is
/// how the error message spells it); every further non-empty line must have `fields`
/// comma-separated fields and goes to `row`, in order.
pub(crate) fn read_rows(
    path: &Path,
    header: &str,
    header_ok: impl Fn(&[&str]) -> bool,
    fields: usize,
    mut row: impl FnMut(&Row<'_>) -> Result<(), InputError>,
) -> Result<(), InputError> {
    let file = File::open(path).map_err(|e| InputError::new(path, None, e.to_string()))?;
    let mut lines = BufReader::new(file).lines();
    let first = match lines.next() {
        Some(l) => l.map_err(|e| InputError::new(path, Some(1), e.to_string()))?,
        None => {
            return Err(InputError::new(
                path,
                None,
                format!("empty file, expected header `{header}`"),
            ))
        }
    };
    let cols: Vec<&str> = first.trim().split(',').map(str::trim).collect();
    if !header_ok(&cols) {
        return Err(InputError::new(
            path,
            Some(1),
            format!("header must be `{header}`, found `{}`", first.trim()),
        ));
    }
    for (i, line) in lines.enumerate() {
        let n = i as u64 + 2;
        let line = line.map_err(|e| InputError::new(path, Some(n), e.to_string()))?;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.trim().split(',').map(str::trim).collect();
        if f.len() != fields {
            return Err(InputError::new(
                path,
                Some(n),
                format!("expected {fields} fields, found {}", f.len()),
            ));
        }
        row(&Row {
            path,
            line: n,
            fields: &f,
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::correlation::read_table;

    /// Every malformed correlation table is an error at its line, with what was wrong.
    #[test]
    fn correlation_table_errors_are_located() {
        let dir = std::env::temp_dir().join(format!("swellcast-table-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cases = [
            ("", "empty file, expected header `lag,r`"),
            ("s,r\n0,1\n", ".csv:1: header must be `lag,r`, found `s,r`"),
            ("lag,r\n0,1\n1\n", ".csv:3: expected 2 fields, found 1"),
            ("lag,r\n0,1\n2,0.5\n", ".csv:3: expected lag 1, found 2"),
            (
                "lag,r\n-1,1\n",
                ".csv:2: lag `-1` is not a whole number ≥ 0",
            ),
            ("lag,r\n0,x\n", ".csv:2: `x` is not a number"),
            ("lag,r\n0,inf\n", ".csv:2: correlation must be finite"),
            (
                "lag,r\n0,0\n",
                ".csv:2: R_0 (the variance) must be positive",
            ),
            ("lag,r\n\n", "no rows: need at least lag 0"),
        ];
        for (i, (text, want)) in cases.iter().enumerate() {
            let path = dir.join(format!("t{i}.csv"));
            std::fs::write(&path, text).unwrap();
            let e = read_table(&path).expect_err(text).to_string();
            assert!(e.contains(want), "{text:?}: {e}");
        }
        let path = dir.join("good.csv");
        std::fs::write(&path, "lag, r\n0, 2\n\n1, 0.5\n").unwrap();
        assert_eq!(read_table(&path).unwrap(), vec![2.0, 0.5]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
