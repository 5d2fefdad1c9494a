//! Where a frame's time goes inside the predictor, split at its arrival: the wake-up
//! (ingest publish → the predictor took the frame) and the wait for the parameters
//! through k − 1 plus the forecast (taken → published). The wire's `Stamps` only show the
//! sum (ingest → predicted); these two are logged at exit to pin a tail on one side.

use hdrhistogram::Histogram;

/// Highest figure recorded, ns (60 s).
const MAX_NS: u64 = 60_000_000_000;

pub struct FrameTiming {
    /// Ingest published → predictor received the frame.
    pub wake: Histogram<u64>,
    /// Predictor received the frame → its predictions were published.
    pub queued: Histogram<u64>,
}

impl FrameTiming {
    pub fn new() -> Self {
        // fixed bounds and 3 digits: recording never allocates
        let h = || Histogram::new_with_bounds(1, MAX_NS, 3).expect("constant bounds are valid");
        Self {
            wake: h(),
            queued: h(),
        }
    }

    /// The frame's wake-up: `ingest_ns` (its stamp) to `received_ns` ([`now_ns`] clock;
    /// a missing or later stamp is skipped, never a panic).
    ///
    /// [`now_ns`]: swellcast_wire::now_ns
    pub fn record_wake(&mut self, ingest_ns: u64, received_ns: u64) {
        if ingest_ns != 0 {
            if let Some(d) = received_ns.checked_sub(ingest_ns) {
                let _ = self.wake.record(d.clamp(1, MAX_NS));
            }
        }
    }

    /// The frame's time in the queue, taken to published.
    pub fn record_queued(&mut self, d: std::time::Duration) {
        let ns = u64::try_from(d.as_nanos()).unwrap_or(MAX_NS);
        let _ = self.queued.record(ns.clamp(1, MAX_NS));
    }

    pub fn log(&self) {
        for (part, h) in [
            ("wake (ingest → taken)", &self.wake),
            ("queued (taken → published)", &self.queued),
        ] {
            tracing::info!(
                part,
                samples = h.len(),
                p50_us = h.value_at_quantile(0.5) as f64 / 1e3,
                p99_us = h.value_at_quantile(0.99) as f64 / 1e3,
                max_us = h.max() as f64 / 1e3,
                "predictor frame timing, all samples"
            );
        }
    }
}

impl Default for FrameTiming {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_at_arrival_and_skips_missing_stamps() {
        let mut t = FrameTiming::new();
        t.record_wake(1_000, 101_000);
        t.record_wake(0, 5_000); // no ingest stamp
        t.record_wake(9_000, 5_000); // out of order
        t.record_queued(std::time::Duration::from_millis(10));
        assert_eq!(t.wake.len(), 1);
        assert_eq!(t.queued.len(), 1);
        let near = |v: u64, want: f64| (v as f64 - want).abs() / want < 0.01;
        assert!(near(t.wake.max(), 100_000.0));
        assert!(near(t.queued.max(), 10_000_000.0));
    }
}
