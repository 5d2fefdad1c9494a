//! Streaming reader of angle-series files: header `t,<channel>[,<channel>…]`, one row per
//! sample, `t` in seconds, angles in degrees.
//!
//! Constant memory: one line buffer, reused. The sampling interval Δt is inferred from
//! the first interval and every later interval must agree within 1 % (the model's
//! differencing and horizons assume a fixed Δt; a silent gap would corrupt Δᵖz).

use crate::InputError;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Relative tolerance on each sampling interval against the inferred Δt.
pub const INTERVAL_TOLERANCE: f64 = 0.01;

/// A row as a replay reads it ([`SeriesReader::next_row_lenient`]): its time, and the
/// channels whose field was empty, non-numeric or non-finite (their values NaN) as bits,
/// with the first such field's complaint.
#[derive(Debug, Clone, PartialEq)]
pub struct LenientRow {
    pub t: f64,
    pub bad_fields: u64,
    pub first_complaint: Option<String>,
}

/// A streaming reader of one angle-series CSV file.
pub struct SeriesReader {
    path: PathBuf,
    lines: Box<dyn BufRead>,
    buf: String,
    line: u64,
    channels: Vec<String>,
    first_t: Option<f64>,
    last_t: Option<f64>,
    dt: Option<f64>,
    rows: u64,
}

impl std::fmt::Debug for SeriesReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SeriesReader")
            .field("path", &self.path)
            .field("line", &self.line)
            .field("channels", &self.channels)
            .field("dt", &self.dt)
            .finish()
    }
}

impl SeriesReader {
    /// Opens `path` and reads its header.
    pub fn open(path: &Path) -> Result<Self, InputError> {
        let file = File::open(path)
            .map_err(|e| InputError::new(path, None, format!("cannot open: {e}")))?;
        Self::from_reader(path, Box::new(BufReader::with_capacity(1 << 16, file)))
    }

    /// Reads from any buffered source; `path` is only used to name it in errors.
    pub fn from_reader(path: &Path, lines: Box<dyn BufRead>) -> Result<Self, InputError> {
        let mut r = SeriesReader {
            path: path.to_path_buf(),
            lines,
            buf: String::new(),
            line: 0,
            channels: Vec::new(),
            first_t: None,
            last_t: None,
            dt: None,
            rows: 0,
        };
        if !r.read_line()? {
            return Err(InputError::new(
                path,
                Some(1),
                "missing header `t,<channel>[,<channel>…]` (file is empty)",
            ));
        }
        let header: Vec<String> = r.buf.split(',').map(|s| s.trim().to_string()).collect();
        if header.first().map(String::as_str) != Some("t") {
            return Err(r.err(format!(
                "missing header: the first line must be `t,<channel>[,<channel>…]`, found `{}`",
                r.buf
            )));
        }
        if header.len() < 2 {
            return Err(r.err("header names no channel after `t`"));
        }
        for (i, name) in header.iter().enumerate().skip(1) {
            if name.is_empty() {
                return Err(r.err(format!("header column {} has an empty channel name", i + 1)));
            }
            if header[1..i].contains(name) {
                return Err(r.err(format!("channel `{name}` appears twice in the header")));
            }
        }
        r.channels = header.into_iter().skip(1).collect();
        Ok(r)
    }

    /// The file's path, as given.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Channel names in file order (the header without `t`).
    pub fn channels(&self) -> &[String] {
        &self.channels
    }

    /// The sampling interval, known once two rows have been read.
    pub fn dt(&self) -> Option<f64> {
        self.dt
    }

    /// The 1-based line number of the last line read.
    pub fn line(&self) -> u64 {
        self.line
    }

    /// Number of data rows read so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Reads the next row into `values` (length = number of channels).
    /// Returns `Ok(Some(t))`, or `Ok(None)` at the end of the file.
    pub fn next_row(&mut self, values: &mut [f64]) -> Result<Option<f64>, InputError> {
        if values.len() != self.channels.len() {
            return Err(self.err(format!(
                "internal: value buffer holds {} channels, file has {}",
                values.len(),
                self.channels.len()
            )));
        }
        let Some(row) = self.parse_row(values, true)? else {
            return Ok(None);
        };
        self.check_time(row.t)?;
        self.rows += 1;
        Ok(Some(row.t))
    }

    /// Reads the next data row as a replay of a recording does: a field that is empty,
    /// non-numeric or non-finite is NaN in `values` and named in the result, not an
    /// error, so one bad channel does not cost the others their sample; and the time is
    /// not checked against the sampling interval (the caller places the row on its own
    /// grid, `swellcast-ingest`). A row whose time cannot be read, or whose field count
    /// is wrong, is an error as in [`Self::next_row`].
    pub fn next_row_lenient(
        &mut self,
        values: &mut [f64],
    ) -> Result<Option<LenientRow>, InputError> {
        let row = self.parse_row(values, false)?;
        if row.is_some() {
            self.rows += 1;
        }
        Ok(row)
    }

    /// The next non-blank line parsed into `values`; `strict` makes the first bad field
    /// an error, else it is NaN and named in the result.
    fn parse_row(
        &mut self,
        values: &mut [f64],
        strict: bool,
    ) -> Result<Option<LenientRow>, InputError> {
        if values.len() != self.channels.len() {
            return Err(self.err(format!(
                "internal: value buffer holds {} channels, file has {}",
                values.len(),
                self.channels.len()
            )));
        }
        loop {
            if !self.read_line()? {
                return Ok(None);
            }
            if !self.buf.trim().is_empty() {
                break;
            }
        }
        let expected = self.channels.len() + 1;
        let mut fields = self.buf.split(',');
        let t = parse_field(fields.next(), "t")
            .map_err(|m| InputError::new(&self.path, Some(self.line), m))?;
        let mut row = LenientRow {
            t,
            bad_fields: 0,
            first_complaint: None,
        };
        let mut n = 1;
        for (i, v) in values.iter_mut().enumerate() {
            let field = fields.next();
            if field.is_none() {
                return Err(self.err(format!("missing field `{}`", self.channels[i])));
            }
            match parse_field(field, &self.channels[i]) {
                Ok(x) => *v = x,
                Err(m) if strict => return Err(InputError::new(&self.path, Some(self.line), m)),
                Err(m) => {
                    *v = f64::NAN;
                    row.bad_fields |= 1u64.checked_shl(i as u32).unwrap_or(0);
                    row.first_complaint.get_or_insert(m);
                }
            }
            n += 1;
        }
        let extra = fields.count();
        if extra > 0 {
            return Err(self.err(format!(
                "row has {} fields, the header has {expected}",
                n + extra
            )));
        }
        Ok(Some(row))
    }

    fn check_time(&mut self, t: f64) -> Result<(), InputError> {
        if let Some(last) = self.last_t {
            if t <= last {
                return Err(self.err(format!("time not increasing: t = {t} after t = {last}")));
            }
            let step = t - last;
            match self.dt {
                None => self.dt = Some(step),
                Some(dt) => {
                    // Compare against the grid from the first sample as well as the step,
                    // so slow drift cannot accumulate unnoticed.
                    let first = self.first_t.unwrap_or(last);
                    let k = ((t - first) / dt).round();
                    let grid_err = (t - first - k * dt).abs();
                    if (step - dt).abs() > INTERVAL_TOLERANCE * dt
                        || grid_err > INTERVAL_TOLERANCE * dt
                    {
                        return Err(self.err(format!(
                            "irregular sampling: interval {step} s differs from the inferred {dt} s by more than 1 %"
                        )));
                    }
                }
            }
        } else {
            self.first_t = Some(t);
        }
        self.last_t = Some(t);
        Ok(())
    }

    /// Reads one line into `buf` without its line ending; false at end of file.
    fn read_line(&mut self) -> Result<bool, InputError> {
        self.buf.clear();
        let n = self.lines.read_line(&mut self.buf).map_err(|e| {
            InputError::new(&self.path, Some(self.line + 1), format!("read failed: {e}"))
        })?;
        if n == 0 {
            return Ok(false);
        }
        self.line += 1;
        while self.buf.ends_with('\n') || self.buf.ends_with('\r') {
            self.buf.pop();
        }
        Ok(true)
    }

    fn err(&self, message: impl Into<String>) -> InputError {
        InputError::new(&self.path, Some(self.line), message)
    }
}

/// Parses one numeric field; the error message names the column.
fn parse_field(field: Option<&str>, column: &str) -> Result<f64, String> {
    let raw = field.ok_or_else(|| format!("missing field `{column}`"))?;
    let s = raw.trim();
    if s.is_empty() {
        return Err(format!("empty field `{column}`"));
    }
    let v: f64 = s
        .parse()
        .map_err(|_| format!("non-numeric field `{column}`: `{s}`"))?;
    if !v.is_finite() {
        return Err(format!("non-finite value in `{column}`: `{s}`"));
    }
    Ok(v)
}

/// True for channels whose angle is a heading: they wrap at 360° and are unwrapped
/// before differencing.
pub fn is_circular(channel: &str) -> bool {
    channel.eq_ignore_ascii_case("yaw") || channel.eq_ignore_ascii_case("heading")
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    fn reader(text: &str) -> Result<SeriesReader, InputError> {
        SeriesReader::from_reader(
            Path::new("in.csv"),
            Box::new(Cursor::new(text.as_bytes().to_vec())),
        )
    }

    fn read_all(text: &str) -> Result<Vec<(f64, Vec<f64>)>, InputError> {
        let mut r = reader(text)?;
        let mut v = vec![0.0; r.channels().len()];
        let mut out = Vec::new();
        while let Some(t) = r.next_row(&mut v)? {
            out.push((t, v.clone()));
        }
        Ok(out)
    }

    #[test]
    fn reads_rows_and_infers_dt() {
        let mut r = reader("t,pitch,roll\n0,1,2\n0.05,1.5,2.5\r\n0.1,2,3\n").unwrap();
        assert_eq!(r.channels(), ["pitch", "roll"]);
        let mut v = [0.0; 2];
        assert_eq!(r.next_row(&mut v).unwrap(), Some(0.0));
        assert_eq!(r.dt(), None);
        assert_eq!(r.next_row(&mut v).unwrap(), Some(0.05));
        assert_eq!(v, [1.5, 2.5]);
        assert!((r.dt().unwrap() - 0.05).abs() < 1e-15);
        assert_eq!(r.next_row(&mut v).unwrap(), Some(0.1));
        assert_eq!(r.next_row(&mut v).unwrap(), None);
        assert_eq!(r.rows(), 3);
    }

    #[test]
    fn errors_name_file_and_line() {
        let cases = [
            ("", "in.csv:1:", "missing header"),
            ("pitch,roll\n1,2\n", "in.csv:1:", "missing header"),
            ("t\n0\n", "in.csv:1:", "no channel"),
            ("t,a,a\n", "in.csv:1:", "twice"),
            ("t,a\n0,1\n0.05,x\n", "in.csv:3:", "non-numeric field `a`"),
            ("t,a\n0,1\n0.05,\n", "in.csv:3:", "empty field `a`"),
            ("t,a\n0,NaN\n", "in.csv:2:", "non-finite"),
            ("t,a\n0,1\n0.05,inf\n", "in.csv:3:", "non-finite"),
            ("t,a\n0,1\n0.05,1,2\n", "in.csv:3:", "3 fields"),
            ("t,a,b\n0,1\n", "in.csv:2:", "missing field `b`"),
            ("t,a\n0,1\n0.05,1\n0.05,1\n", "in.csv:4:", "not increasing"),
            ("t,a\n0,1\n0.05,1\n0.04,1\n", "in.csv:4:", "not increasing"),
            ("t,a\n0,1\n0.05,1\n0.11,1\n", "in.csv:4:", "irregular"),
        ];
        for (text, loc, what) in cases {
            let e = read_all(text).expect_err(text).to_string();
            assert!(e.starts_with(loc), "{text:?}: {e}");
            assert!(e.contains(what), "{text:?}: {e}");
            assert!(!e.contains('\n'), "one line: {e}");
        }
    }

    #[test]
    fn tolerates_jitter_within_one_percent_but_not_drift() {
        assert!(read_all("t,a\n0,1\n0.05,1\n0.1004,1\n0.15,1\n").is_ok());
        // Each step is within 1 % but the grid drifts by 0.8 % per step.
        let mut text = String::from("t,a\n");
        let mut t = 0.0;
        for k in 0..10 {
            text.push_str(&format!("{t},1\n"));
            t += if k == 0 { 0.05 } else { 0.0504 };
        }
        let e = read_all(&text).unwrap_err().to_string();
        assert!(e.contains("irregular"), "{e}");
    }

    #[test]
    fn blank_lines_are_skipped() {
        let rows = read_all("t,a\n0,1\n\n0.05,2\n").unwrap();
        assert_eq!(rows.len(), 2);
    }

    #[test]
    fn circular_channels() {
        assert!(is_circular("yaw"));
        assert!(is_circular("Heading"));
        assert!(!is_circular("roll"));
    }
}
