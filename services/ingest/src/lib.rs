//! The ingest's cycle: one source (the simulator's raw frames, or a CSV replay) in;
//! validated, sequenced, timestamped attitude frames out.
//!
//! The ingest is the authority for the stream index `seq` (the model's K): later
//! sources (INS parsers) and the ingest's replay history for restarted estimators build
//! on it.

use std::path::Path;
use swellcast_csv::{InputError, SeriesReader};
use swellcast_wire::{frame_status, now_ns, AttitudeFrame, Source, MAX_CHANNELS};

/// Which occurrences of a repeated warning are logged: the first FIRST, then one in
/// EVERY, each with the running count. Why: a dead sensor at 20 Hz (or a long stretch of
/// bad rows) logged a line per sample; every occurrence is still counted in the
/// heartbeat's counters.
#[derive(Debug, Default, Clone, Copy)]
pub struct Throttle {
    seen: u64,
}

impl Throttle {
    pub const FIRST: u64 = 10;
    pub const EVERY: u64 = 1000;

    /// Counts one occurrence; true if it is to be logged.
    pub fn note(&mut self) -> bool {
        self.seen += 1;
        self.seen <= Self::FIRST || self.seen.is_multiple_of(Self::EVERY)
    }

    /// Occurrences so far.
    pub fn seen(&self) -> u64 {
        self.seen
    }
}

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
    invalid_log: Throttle,
}

impl Validator {
    pub fn new(channels: usize) -> Self {
        Self {
            channels,
            seq: 0,
            last_source_seq: None,
            rejected: 0,
            gaps: 0,
            invalid_log: Throttle::default(),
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
        self.head(t, source, out);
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
                    if self.invalid_log.note() {
                        tracing::warn!(
                            seq = self.seq,
                            channel = c,
                            occurrences = self.invalid_log.seen(),
                            "non-finite value: sample marked invalid (the first {} logged, then one in {})",
                            Throttle::FIRST,
                            Throttle::EVERY
                        );
                    }
                }
            }
        }
        self.stamp(source_seq, out);
    }

    /// Writes the frame of a slot the source has no sample for (a replay's missing or
    /// skipped row): every channel invalid, its place in the stream kept.
    pub fn absent(
        &mut self,
        t: f64,
        source: Source,
        source_seq: Option<u64>,
        out: &mut AttitudeFrame,
    ) {
        self.head(t, source, out);
        out.valid = 0;
        self.stamp(source_seq, out);
    }

    /// The frame's sequence number, time, source and channel count.
    fn head(&self, t: f64, source: Source, out: &mut AttitudeFrame) {
        out.seq = self.seq;
        out.sample_time = t;
        out.source = source as u16;
        out.channel_count = self.channels as u16;
    }

    /// The source sequence's gap check, the ingest stamp, and the next `seq`.
    fn stamp(&mut self, source_seq: Option<u64>, out: &mut AttitudeFrame) {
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
    /// A row, in slot `slot` of the sampling grid, its values in [`CsvSource::values`]
    /// (NaN where a field was bad).
    Row {
        t: f64,
        slot: u64,
    },
    /// A slot of the grid that the file has no row for (rows missing or skipped): a
    /// frame with every channel invalid keeps its place in the stream.
    Absent {
        t: f64,
        slot: u64,
    },
    /// A row that was skipped (unreadable time, wrong field count, time not after the
    /// last row's slot).
    Bad,
    End,
}

/// The longest run of absent slots a replay fills with invalid frames (60 s at 20 Hz).
/// A longer jump ahead starts the grid afresh at the new row, as a new recording: filling
/// it would replay hours of nothing (at real-time speed, for hours).
pub const MAX_FILL: u64 = 1200;

/// Invalid frames published before a restarted grid, so the models see a gap longer than
/// any predicted path (the direct model's is at most 64 steps) and recover from it as from
/// any long gap, rather than join two recordings as one.
pub const RESTART_GAP: u64 = 65;

/// A row read but not yet placed: its time and line (for the log).
#[derive(Debug, Clone, Copy)]
struct Read {
    t: f64,
    line: u64,
}

/// A CSV file replayed row by row (constant memory), each row placed on the sampling
/// grid `t0 + k·dt` of the file's first row and the plan's interval.
///
/// Why a grid: the stream index `seq` is the model's sample index, one per interval. A
/// bad row is counted, logged and skipped, and the rows after it keep their slots; the
/// slots the file has no row for are published as frames with every channel invalid (the
/// models impute them), so nothing after a bad row is lost. (Until session 25 each row's
/// interval was checked against the last good row's, so one skipped row made every later
/// interval "irregular" and the rest of the replay was skipped.) A field that is not a
/// finite number costs only its channel: its value is NaN and the validator marks it
/// invalid. A row off the grid by more than INTERVAL_TOLERANCE of the interval is placed
/// in its nearest slot, and logged. A row that jumps ahead is placed only once the next
/// row follows it (or the file ends): a single corrupt time is a bad row, not a gap.
pub struct CsvSource {
    reader: SeriesReader,
    /// The last published row's values; the row waiting for its absent predecessors; a
    /// row that jumps ahead, waiting for the next to confirm it; the row read after a
    /// candidate, to be placed next; the reader's buffer.
    values: Vec<f64>,
    pending: Vec<f64>,
    candidate_values: Vec<f64>,
    ahead_values: Vec<f64>,
    scratch: Vec<f64>,
    pending_row: Option<(f64, u64)>,
    candidate: Option<(Read, u64)>,
    ahead: Option<Read>,
    dt: f64,
    /// The grid's origin (the first row's time, or the row a restarted grid starts at)
    /// and the slot of its origin.
    origin: Option<(f64, u64)>,
    /// The next slot to publish.
    next_slot: u64,
    last_error_line: Option<u64>,
    field_log: Throttle,
    row_log: Throttle,
    pub bad_rows: u64,
    /// Slots published absent (no row in the file for them).
    pub absent: u64,
    /// Rows placed off their exact time (beyond INTERVAL_TOLERANCE of the interval).
    pub off_grid: u64,
}

impl CsvSource {
    /// Opens a replay of `path`, whose channels must be `expected`, on a grid of `dt`
    /// seconds (the plan's interval).
    pub fn open(path: &Path, expected: &[String], dt: f64) -> Result<Self, InputError> {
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
        if !(dt.is_finite() && dt > 0.0) {
            return Err(InputError::new(
                path,
                None,
                format!("sampling interval {dt} s is not positive"),
            ));
        }
        let n = reader.channels().len();
        Ok(Self {
            reader,
            values: vec![0.0; n],
            pending: vec![0.0; n],
            candidate_values: vec![0.0; n],
            ahead_values: vec![0.0; n],
            scratch: vec![0.0; n],
            pending_row: None,
            candidate: None,
            ahead: None,
            dt,
            origin: None,
            next_slot: 0,
            last_error_line: None,
            field_log: Throttle::default(),
            row_log: Throttle::default(),
            bad_rows: 0,
            absent: 0,
            off_grid: 0,
        })
    }

    /// The next frame's worth of the file: a row in its slot, an absent slot before it,
    /// a skipped row, or the end. A bad row is counted and logged and the replay goes on;
    /// an error that does not advance the file (I/O) ends it.
    pub fn next_step(&mut self) -> CsvStep {
        loop {
            if let Some((t, slot)) = self.pending_row {
                if self.next_slot < slot {
                    return self.absent_slot();
                }
                self.pending_row = None;
                std::mem::swap(&mut self.values, &mut self.pending);
                self.next_slot = slot + 1;
                return CsvStep::Row { t, slot };
            }
            let row = match self.ahead.take() {
                Some(r) => {
                    std::mem::swap(&mut self.scratch, &mut self.ahead_values);
                    r
                }
                None => match self.reader.next_row_lenient(&mut self.scratch) {
                    Ok(Some(row)) => {
                        let line = self.reader.line();
                        if let Some(why) = &row.first_complaint {
                            if self.field_log.note() {
                                tracing::warn!(
                                    occurrences = self.field_log.seen(),
                                    "{}:{line}: {why}: channel marked invalid ({} bad field(s))",
                                    self.reader.path().display(),
                                    row.bad_fields.count_ones()
                                );
                            }
                        }
                        Read { t: row.t, line }
                    }
                    Ok(None) => match self.candidate.take() {
                        // the end confirms a row that jumped ahead
                        Some((c, _)) => {
                            self.place_jump(c);
                            continue;
                        }
                        None => return CsvStep::End,
                    },
                    Err(e) => return self.bad(e.line, format_args!("{e}")),
                },
            };
            let Some((slot, off)) = self.slot_of(row.t) else {
                let path = self.reader.path().display().to_string();
                return self.bad(
                    Some(row.line),
                    format_args!(
                        "{path}:{}: t = {} s is off the recording's time",
                        row.line, row.t
                    ),
                );
            };
            if let Some((c, c_slot)) = self.candidate.take() {
                if slot > c_slot {
                    // confirmed: the candidate first, then this row
                    std::mem::swap(&mut self.scratch, &mut self.ahead_values);
                    self.ahead = Some(row);
                    self.place_jump(c);
                    continue;
                }
                self.bad_rows += 1;
                tracing::warn!(
                    "{}:{}: t = {} s jumps ahead and the next row does not follow it: row skipped",
                    self.reader.path().display(),
                    c.line,
                    c.t
                );
            }
            if slot < self.next_slot {
                let path = self.reader.path().display().to_string();
                return self.bad(
                    Some(row.line),
                    format_args!(
                        "{path}:{}: time not after the last row's (t = {} s)",
                        row.line, row.t
                    ),
                );
            }
            if slot == self.next_slot {
                self.note_off_grid(row, off);
                std::mem::swap(&mut self.scratch, &mut self.pending);
                self.pending_row = Some((row.t, slot));
            } else {
                std::mem::swap(&mut self.scratch, &mut self.candidate_values);
                self.candidate = Some((row, slot));
            }
        }
    }

    /// The slot of time `t` on the grid (the first row's time its origin) and its
    /// distance from the slot's exact time; None for a time before the grid's origin or
    /// too far from it to count in samples.
    fn slot_of(&mut self, t: f64) -> Option<(u64, f64)> {
        let (t0, k0) = *self.origin.get_or_insert((t, 0));
        let k = ((t - t0) / self.dt).round();
        if !(k.is_finite() && (0.0..1e15).contains(&k)) {
            return None;
        }
        let off = (t - t0 - k * self.dt).abs();
        k0.checked_add(k as u64).map(|slot| (slot, off))
    }

    /// Places a confirmed row that jumped ahead: after the absent slots before it, or, past
    /// MAX_FILL, after RESTART_GAP of them on a grid restarted at it.
    fn place_jump(&mut self, c: Read) {
        let next = self.next_slot;
        let slot = match self.slot_of(c.t) {
            Some((slot, off)) if slot >= next && slot - next <= MAX_FILL => {
                self.note_off_grid(c, off);
                tracing::warn!(
                    "{}:{}: {} sample(s) missing before t = {} s: published invalid",
                    self.reader.path().display(),
                    c.line,
                    slot - next,
                    c.t
                );
                slot
            }
            _ => {
                let slot = next + RESTART_GAP;
                tracing::warn!(
                    "{}:{}: t = {} s jumps far ahead: the grid starts afresh here, after {RESTART_GAP} invalid frames",
                    self.reader.path().display(),
                    c.line,
                    c.t
                );
                self.origin = Some((c.t, slot));
                slot
            }
        };
        std::mem::swap(&mut self.candidate_values, &mut self.pending);
        self.pending_row = Some((c.t, slot));
    }

    /// Counts and logs a row placed more than INTERVAL_TOLERANCE of the interval from its
    /// slot's exact time.
    fn note_off_grid(&mut self, row: Read, off: f64) {
        if off > swellcast_csv::INTERVAL_TOLERANCE * self.dt {
            self.off_grid += 1;
            tracing::warn!(
                "{}:{}: t = {} s is {off:.4} s off the {} s sampling grid: placed in its nearest slot",
                self.reader.path().display(),
                row.line,
                row.t,
                self.dt
            );
        }
    }

    fn absent_slot(&mut self) -> CsvStep {
        let slot = self.next_slot;
        let (t0, k0) = self.origin.unwrap_or((0.0, 0));
        self.next_slot += 1;
        self.absent += 1;
        CsvStep::Absent {
            t: t0 + (slot as f64 - k0 as f64) * self.dt,
            slot,
        }
    }

    fn bad(&mut self, line: Option<u64>, what: std::fmt::Arguments<'_>) -> CsvStep {
        self.bad_rows += 1;
        if self.row_log.note() {
            tracing::warn!(occurrences = self.row_log.seen(), "{what}: row skipped");
        }
        if line.is_some() && self.last_error_line == line {
            tracing::error!("{what}: the file does not advance; replay ends");
            return CsvStep::End;
        }
        self.last_error_line = line;
        CsvStep::Bad
    }

    /// The last row's values (NaN where a field was bad).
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

    fn replay(name: &str, text: &str, channels: &[&str]) -> (CsvSource, std::path::PathBuf) {
        let dir =
            std::env::temp_dir().join(format!("swellcast-ingest-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("tmp");
        let p = dir.join("a.csv");
        std::fs::write(&p, text).expect("write");
        let names: Vec<String> = channels.iter().map(|c| c.to_string()).collect();
        (CsvSource::open(&p, &names, 0.05).expect("open"), dir)
    }

    /// Every step until the end, as (slot, Some(values) for a row / None for an absent
    /// slot); bad rows leave no step.
    fn drain(s: &mut CsvSource) -> Vec<(u64, Option<Vec<f64>>)> {
        let mut out = Vec::new();
        loop {
            match s.next_step() {
                CsvStep::Row { t, slot } => {
                    assert!((t - slot as f64 * 0.05).abs() < 0.025, "{t} in slot {slot}");
                    out.push((slot, Some(s.values().to_vec())));
                }
                CsvStep::Absent { t, slot } => {
                    assert!((t - slot as f64 * 0.05).abs() < 1e-9, "{t} in slot {slot}");
                    out.push((slot, None));
                }
                CsvStep::Bad => {}
                CsvStep::End => return out,
            }
        }
    }

    /// A bad field costs only its channel's sample; the row keeps its slot.
    #[test]
    fn csv_bad_fields_are_invalid_samples_not_lost_rows() {
        let (mut s, dir) = replay(
            "fields",
            "t,roll,pitch\n0,1,2\n0.05,x,2\n0.1,NaN,\n0.15,4,5\n",
            &["roll", "pitch"],
        );
        let steps = drain(&mut s);
        assert_eq!(steps.len(), 4);
        for (k, (slot, v)) in steps.iter().enumerate() {
            assert_eq!(*slot, k as u64);
            let v = v.as_ref().expect("a row");
            match k {
                1 => assert!(v[0].is_nan() && v[1] == 2.0),
                2 => assert!(v[0].is_nan() && v[1].is_nan()),
                3 => assert_eq!(v, &[4.0, 5.0]),
                _ => {}
            }
        }
        assert_eq!((s.bad_rows, s.absent), (0, 0));
        let names = ["pitch".to_string()];
        assert!(CsvSource::open(&dir.join("a.csv"), &names, 0.05).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Bad rows, missing rows, a duplicate and a row off the grid: every slot of the
    /// grid is published once and in order, the rows after the trouble in their own
    /// slots (session 25: one skipped row used to make every later interval irregular,
    /// and the rest of the replay was skipped).
    #[test]
    fn csv_rows_after_bad_and_missing_rows_keep_their_slots() {
        let mut text = String::from("t,roll\n");
        for k in 0..40u64 {
            let t = k as f64 * 0.05;
            match k {
                10 => text.push_str("abc,1\n"),    // time unreadable: skipped
                11 => text.push_str("0.55,1,2\n"), // a field too many: skipped
                14..=16 => {}                      // missing
                20 => text.push_str(&format!("{},{k}\n{},{k}\n", t, t)), // duplicated
                25 => text.push_str(&format!("{},{k}\n", t + 0.012)), // off the grid
                _ => text.push_str(&format!("{t},{k}\n")),
            }
        }
        let (mut s, dir) = replay("rows", &text, &["roll"]);
        let steps = drain(&mut s);
        assert_eq!(steps.len(), 40, "{steps:?}");
        for (k, (slot, v)) in steps.iter().enumerate() {
            assert_eq!(*slot, k as u64);
            match k {
                10 | 11 | 14..=16 => assert!(v.is_none(), "slot {k} absent"),
                _ => assert_eq!(v.as_deref(), Some(&[k as f64][..]), "slot {k}"),
            }
        }
        assert_eq!((s.bad_rows, s.absent, s.off_grid), (3, 5, 1));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A jump ahead beyond MAX_FILL, confirmed by the next row, starts the grid afresh
    /// after RESTART_GAP invalid frames (not hours of them).
    #[test]
    fn csv_a_long_jump_starts_the_grid_afresh() {
        let (mut s, dir) = replay(
            "jump",
            "t,roll\n0,1\n0.05,2\n3600.013,3\n3600.063,4\n",
            &["roll"],
        );
        let (mut rows, mut absent) = (Vec::new(), 0);
        loop {
            match s.next_step() {
                CsvStep::Row { t, slot } => rows.push((slot, t)),
                CsvStep::Absent { slot, .. } => {
                    assert_eq!(slot, 2 + absent);
                    absent += 1;
                }
                CsvStep::Bad => panic!("no row is bad"),
                CsvStep::End => break,
            }
        }
        let at = 2 + RESTART_GAP;
        assert_eq!(
            rows,
            vec![(0, 0.0), (1, 0.05), (at, 3600.013), (at + 1, 3600.063)]
        );
        assert_eq!((s.bad_rows, s.absent, s.off_grid), (0, RESTART_GAP, 0));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// One corrupt time far or a little ahead, and one absurd: each is a bad row, and
    /// every row after it keeps its slot.
    #[test]
    fn csv_a_corrupt_time_is_a_bad_row_not_a_gap() {
        for (name, corrupt) in [("far", "10000"), ("near", "30.05"), ("absurd", "1e300")] {
            let mut text = String::from("t,roll\n");
            for k in 0..20u64 {
                let t = if k == 5 {
                    corrupt.to_string()
                } else {
                    format!("{}", k as f64 * 0.05)
                };
                text.push_str(&format!("{t},{k}\n"));
            }
            let (mut s, dir) = replay(name, &text, &["roll"]);
            let steps = drain(&mut s);
            assert_eq!(steps.len(), 20, "{name}: {steps:?}");
            for (k, (slot, v)) in steps.iter().enumerate() {
                assert_eq!(*slot, k as u64, "{name}");
                if k == 5 {
                    assert!(v.is_none(), "{name}: slot 5 absent");
                } else {
                    assert_eq!(v.as_deref(), Some(&[k as f64][..]), "{name}: slot {k}");
                }
            }
            assert_eq!((s.bad_rows, s.absent), (1, 1), "{name}");
            let _ = std::fs::remove_dir_all(&dir);
        }
    }

    /// The file's last row may jump ahead: the end confirms it.
    #[test]
    fn csv_a_last_row_after_a_gap_is_placed() {
        let (mut s, dir) = replay("last", "t,roll\n0,0\n0.05,1\n0.2,4\n", &["roll"]);
        let steps = drain(&mut s);
        let slots: Vec<(u64, bool)> = steps.iter().map(|(k, v)| (*k, v.is_some())).collect();
        assert_eq!(
            slots,
            vec![(0, true), (1, true), (2, false), (3, false), (4, true)]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_repeated_warning_is_logged_first_then_one_in_every() {
        let mut t = Throttle::default();
        let logged: Vec<u64> = (1..=3000).filter(|_| t.note()).collect();
        let mut want: Vec<u64> = (1..=Throttle::FIRST).collect();
        want.extend([1000, 2000, 3000]);
        assert_eq!(logged, want);
        assert_eq!(t.seen(), 3000);
    }
}
