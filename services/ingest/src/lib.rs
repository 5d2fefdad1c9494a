//! The ingest's cycle: one source (the simulator's raw frames, or a CSV replay) in;
//! validated, sequenced, timestamped attitude frames out.
//!
//! The ingest is the authority for the stream index `seq` (the model's K): later
//! sources (INS parsers) and the ingest's replay history for restarted estimators build
//! on it.

use std::path::Path;
use swellcast_csv::{InputError, SeriesReader};
use swellcast_wire::{frame_status, now_ns, AttitudeFrame, Source, MAX_CHANNELS};

/// Validation and sequencing, whatever the source.
#[derive(Debug)]
pub struct Validator {
    channels: usize,
    seq: u64,
    last_source_seq: Option<u64>,
    /// Samples rejected (non-finite values, wrong channel count).
    pub rejected: u64,
    /// Source sequence gaps seen.
    pub gaps: u64,
}

impl Validator {
    pub fn new(channels: usize) -> Self {
        Self {
            channels,
            seq: 0,
            last_source_seq: None,
            rejected: 0,
            gaps: 0,
        }
    }

    /// Frames published so far (the next `seq`).
    pub fn published(&self) -> u64 {
        self.seq
    }

    /// Validates `values` (one per channel, degrees) taken at `t` into `out`. Bad
    /// values are marked invalid (the model rejects them and keeps its state), never
    /// dropped silently: every frame keeps its slot in the stream.
    pub fn accept(
        &mut self,
        t: f64,
        values: &[f64],
        source: Source,
        source_seq: Option<u64>,
        out: &mut AttitudeFrame,
    ) {
        out.seq = self.seq;
        out.sample_time = t;
        out.source = source as u16;
        out.channel_count = self.channels as u16;
        if values.len() != self.channels {
            self.rejected += 1;
            tracing::warn!(
                seq = self.seq,
                got = values.len(),
                want = self.channels,
                "wrong channel count: frame marked invalid"
            );
        } else {
            for (c, &v) in values.iter().enumerate().take(MAX_CHANNELS) {
                if v.is_finite() {
                    out.values[c] = v;
                    out.valid |= 1 << c;
                } else {
                    self.rejected += 1;
                    tracing::warn!(
                        seq = self.seq,
                        channel = c,
                        "non-finite value: sample marked invalid"
                    );
                }
            }
        }
        if let Some(s) = source_seq {
            if let Some(last) = self.last_source_seq {
                if s != last.wrapping_add(1) {
                    self.gaps += 1;
                    out.status |= frame_status::GAP_BEFORE;
                    tracing::warn!(from = last, to = s, "source sequence gap");
                }
            }
            self.last_source_seq = Some(s);
        }
        out.stamps.ingest_ns = now_ns();
        self.seq += 1;
    }

    /// Writes the end-of-stream frame.
    pub fn end(&self, source: Source, out: &mut AttitudeFrame) {
        out.seq = self.seq;
        out.source = source as u16;
        out.channel_count = self.channels as u16;
        out.status = frame_status::END_OF_STREAM;
        out.stamps.ingest_ns = now_ns();
    }
}

/// What the CSV source produced on one call.
#[derive(Debug, PartialEq)]
pub enum CsvStep {
    Row(f64),
    Bad,
    End,
}

/// A CSV file replayed row by row (constant memory).
pub struct CsvSource {
    reader: SeriesReader,
    values: Vec<f64>,
    last_error_line: Option<u64>,
    pub bad_rows: u64,
}

impl CsvSource {
    pub fn open(path: &Path, expected: &[String]) -> Result<Self, InputError> {
        let reader = SeriesReader::open(path)?;
        if reader.channels() != expected {
            return Err(InputError::new(
                path,
                Some(1),
                format!(
                    "channels {:?} differ from the plan's {:?}",
                    reader.channels(),
                    expected
                ),
            ));
        }
        let n = reader.channels().len();
        Ok(Self {
            reader,
            values: vec![0.0; n],
            last_error_line: None,
            bad_rows: 0,
        })
    }

    /// Reads the next row into [`CsvSource::values`]. A bad row is counted and logged
    /// and the replay goes on; an error that does not advance the file (I/O) ends it.
    pub fn next_step(&mut self) -> CsvStep {
        match self.reader.next_row(&mut self.values) {
            Ok(Some(t)) => CsvStep::Row(t),
            Ok(None) => CsvStep::End,
            Err(e) => {
                self.bad_rows += 1;
                tracing::warn!("{e}: row skipped");
                if self.last_error_line == e.line {
                    tracing::error!("{e}: the file does not advance; replay ends");
                    return CsvStep::End;
                }
                self.last_error_line = e.line;
                CsvStep::Bad
            }
        }
    }

    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swellcast_wire::ipc::zeroed;

    #[test]
    fn validator_marks_bad_values_and_gaps_and_keeps_the_slot() {
        let mut v = Validator::new(2);
        let mut f: AttitudeFrame = zeroed();
        v.accept(0.0, &[1.0, 2.0], Source::Simulator, Some(10), &mut f);
        assert_eq!((f.seq, f.valid, f.status), (0, 0b11, 0));
        let mut f: AttitudeFrame = zeroed();
        v.accept(0.05, &[f64::NAN, 2.0], Source::Simulator, Some(12), &mut f);
        assert_eq!((f.seq, f.valid), (1, 0b10));
        assert!(f.value(0).is_nan());
        assert_ne!(f.status & frame_status::GAP_BEFORE, 0);
        assert_eq!((v.rejected, v.gaps), (1, 1));
        let mut f: AttitudeFrame = zeroed();
        v.accept(0.1, &[1.0], Source::Simulator, Some(13), &mut f);
        assert_eq!((f.seq, f.valid), (2, 0));
        let mut e: AttitudeFrame = zeroed();
        v.end(Source::Simulator, &mut e);
        assert!(e.is_end_of_stream());
        assert_eq!(e.seq, 3);
    }

    #[test]
    fn csv_bad_rows_are_skipped_and_counted() {
        let dir = std::env::temp_dir().join(format!("swellcast-ingest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("tmp");
        let p = dir.join("a.csv");
        std::fs::write(&p, "t,roll\n0,1\n0.05,x\n0.1,3\n").expect("write");
        let mut s = CsvSource::open(&p, &["roll".to_string()]).expect("open");
        assert_eq!(s.next_step(), CsvStep::Row(0.0));
        assert_eq!(s.next_step(), CsvStep::Bad);
        assert_eq!(s.next_step(), CsvStep::Row(0.1));
        assert_eq!(s.values(), &[3.0]);
        assert_eq!(s.next_step(), CsvStep::End);
        assert_eq!(s.bad_rows, 1);
        assert!(CsvSource::open(&p, &["pitch".to_string()]).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
