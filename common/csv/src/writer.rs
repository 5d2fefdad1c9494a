//! Writers of swellcast's CSV outputs. Each writes to a temporary file beside the
//! target and renames it on [`finish`](CsvFile::finish), so a run that fails half-way
//! leaves no partial output (dropping an unfinished writer removes the temporary).
//!
//! Numbers use Rust's shortest round-trip `{}` form: the same `f64` always prints the
//! same bytes, which is what lets the pipeline's recorded predictions be compared byte
//! for byte with `swellcast predict`.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The exact header of prediction files.
pub const PREDICTION_HEADER: &str =
    "t,channel,horizon,angle,rate,accel,lo95,hi95,lo50,hi50,reliable_s";
/// The exact header of truth files.
pub const TRUTH_HEADER: &str = "t,channel,angle,rate,accel";

/// A CSV file being written through a temporary sibling.
struct CsvFile {
    target: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
}

impl CsvFile {
    fn create(target: &Path, header: &str) -> io::Result<Self> {
        let name = target.file_name().ok_or_else(|| {
            io::Error::new(io::ErrorKind::InvalidInput, "output path has no file name")
        })?;
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".tmp{}", std::process::id()));
        let tmp = target.with_file_name(tmp_name);
        let mut out = BufWriter::with_capacity(1 << 16, File::create(&tmp)?);
        writeln!(out, "{header}")?;
        Ok(CsvFile {
            target: target.to_path_buf(),
            tmp,
            out: Some(out),
        })
    }

    fn out(&mut self) -> &mut BufWriter<File> {
        self.out.as_mut().expect("writer used after finish")
    }

    fn finish(mut self) -> io::Result<()> {
        if let Some(out) = self.out.take() {
            let file = out.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            fs::rename(&self.tmp, &self.target)?;
        }
        Ok(())
    }
}

impl Drop for CsvFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Formats an `f64` so that it reads back to the same value and stays short: plain
/// decimal in the usual range, scientific (`1e-300`) for very small or large magnitudes,
/// where Rust's `{}` would print hundreds of digits.
#[derive(Clone, Copy)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// One row of a prediction file: the prediction made at `t` for `t + horizon`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictionRow<'a> {
    pub t: f64,
    pub channel: &'a str,
    pub horizon: f64,
    pub angle: f64,
    pub rate: f64,
    pub accel: f64,
    pub lo95: f64,
    pub hi95: f64,
    pub lo50: f64,
    pub hi50: f64,
    /// The channel's reliability horizon at `t` (s): the longest horizon whose 95 %
    /// half-width stays within the tolerance (the same on every horizon's row).
    pub reliable_s: f64,
}

/// Writer of `t,channel,horizon,angle,rate,accel,lo95,hi95,lo50,hi50,reliable_s` files.
pub struct PredictionWriter(CsvFile);

impl PredictionWriter {
    pub fn create(path: &Path) -> io::Result<Self> {
        CsvFile::create(path, PREDICTION_HEADER).map(PredictionWriter)
    }

    pub fn write(&mut self, r: &PredictionRow) -> io::Result<()> {
        writeln!(
            self.0.out(),
            "{},{},{},{},{},{},{},{},{},{},{}",
            Num(r.t),
            r.channel,
            Num(r.horizon),
            Num(r.angle),
            Num(r.rate),
            Num(r.accel),
            Num(r.lo95),
            Num(r.hi95),
            Num(r.lo50),
            Num(r.hi50),
            Num(r.reliable_s)
        )
    }

    pub fn finish(self) -> io::Result<()> {
        self.0.finish()
    }
}

/// Writer of angle-series files (`t,<channel>…`), the input format of `swellcast predict`.
pub struct SeriesWriter {
    file: CsvFile,
    width: usize,
}

impl SeriesWriter {
    pub fn create(path: &Path, channels: &[&str]) -> io::Result<Self> {
        let header = std::iter::once("t")
            .chain(channels.iter().copied())
            .collect::<Vec<_>>()
            .join(",");
        Ok(SeriesWriter {
            file: CsvFile::create(path, &header)?,
            width: channels.len(),
        })
    }

    pub fn write(&mut self, t: f64, values: &[f64]) -> io::Result<()> {
        if values.len() != self.width {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("row has {} values, header has {}", values.len(), self.width),
            ));
        }
        let out = self.file.out();
        write!(out, "{}", Num(t))?;
        for &v in values {
            write!(out, ",{}", Num(v))?;
        }
        writeln!(out)
    }

    pub fn finish(self) -> io::Result<()> {
        self.file.finish()
    }
}

/// Writer of truth files (`t,channel,angle,rate,accel`): the noise-free angle and its
/// exact time derivatives, for scoring predictions.
pub struct TruthWriter(CsvFile);

impl TruthWriter {
    pub fn create(path: &Path) -> io::Result<Self> {
        CsvFile::create(path, TRUTH_HEADER).map(TruthWriter)
    }

    pub fn write(
        &mut self,
        t: f64,
        channel: &str,
        angle: f64,
        rate: f64,
        accel: f64,
    ) -> io::Result<()> {
        writeln!(
            self.0.out(),
            "{},{channel},{},{},{}",
            Num(t),
            Num(angle),
            Num(rate),
            Num(accel)
        )
    }

    pub fn finish(self) -> io::Result<()> {
        self.0.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmpdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("swellcast-csv-{name}-{}", std::process::id()));
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn prediction_file_has_exact_header_and_round_trip_numbers() {
        let d = tmpdir("pred");
        let p = d.join("out.csv");
        let mut w = PredictionWriter::create(&p).unwrap();
        assert!(!p.exists(), "target appears only on finish");
        w.write(&PredictionRow {
            t: 0.1 + 0.2,
            channel: "roll",
            horizon: 0.5,
            angle: -1.0 / 3.0,
            rate: 0.0,
            accel: 1e-300,
            lo95: -2.0,
            hi95: 2.0,
            lo50: -1.0,
            hi50: 1.0,
            reliable_s: 0.75,
        })
        .unwrap();
        w.finish().unwrap();
        let text = fs::read_to_string(&p).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(PREDICTION_HEADER));
        let row = lines.next().unwrap();
        assert_eq!(
            row,
            "0.30000000000000004,roll,0.5,-0.3333333333333333,0,1e-300,-2,2,-1,1,0.75"
        );
        let angle: f64 = row.split(',').nth(3).unwrap().parse().unwrap();
        assert_eq!(angle, -1.0 / 3.0);
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1, "no temporary left");
        fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn numbers_round_trip_in_both_forms() {
        for v in [
            0.0, -0.0, 1.0, 0.05, 123.456, 1e-5, 9.99e-6, 1e-300, -4.9e-324, 1e16, 1.5e300,
        ] {
            let s = Num(v).to_string();
            assert_eq!(
                s.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{v} -> {s}"
            );
            assert!(s.len() < 26, "{s}");
        }
    }

    #[test]
    fn dropped_writer_leaves_nothing() {
        let d = tmpdir("drop");
        let p = d.join("out.csv");
        {
            let mut w = SeriesWriter::create(&p, &["pitch", "roll"]).unwrap();
            w.write(0.0, &[1.0, 2.0]).unwrap();
            assert!(w.write(0.05, &[1.0]).is_err());
        }
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
        fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn series_and_truth_formats() {
        let d = tmpdir("series");
        let s = d.join("sea.csv");
        let mut w = SeriesWriter::create(&s, &["pitch", "yaw"]).unwrap();
        w.write(0.05, &[1.5, 359.25]).unwrap();
        w.finish().unwrap();
        assert_eq!(
            fs::read_to_string(&s).unwrap(),
            "t,pitch,yaw\n0.05,1.5,359.25\n"
        );
        let t = d.join("truth.csv");
        let mut w = TruthWriter::create(&t).unwrap();
        w.write(0.0, "roll", 1.0, -0.5, 0.25).unwrap();
        w.finish().unwrap();
        assert_eq!(
            fs::read_to_string(&t).unwrap(),
            "t,channel,angle,rate,accel\n0,roll,1,-0.5,0.25\n"
        );
        fs::remove_dir_all(d).unwrap();
    }
}
