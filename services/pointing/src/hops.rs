//! Where the end-to-end latency goes: one histogram per hop of the `Stamps` chain
//! (source → ingest → predictor → pointing receive), so a tail can be pinned on the hop
//! that carries it instead of guessed at.

use crate::latency::Latency;
use swellcast_wire::Stamps;

/// Per-hop latency histograms (preallocated: recording never allocates).
#[derive(Default)]
pub struct Hops {
    /// Source stamp → ingest published the attitude frame.
    pub ingest: Latency,
    /// Ingest published → predictor published (includes any wait for parameters).
    pub predictor: Latency,
    /// Predictor published → pointing received.
    pub pointing: Latency,
}

impl Hops {
    pub fn new() -> Self {
        Self::default()
    }

    /// Records the hops of one sample received at `now_ns`.
    pub fn record(&mut self, s: &Stamps, now_ns: u64) {
        self.ingest.record(s.source_ns, s.ingest_ns);
        self.predictor.record(s.ingest_ns, s.predicted_ns);
        self.pointing.record(s.predicted_ns, now_ns);
    }

    /// Logs every hop's p50/p99/max (µs) under `label`.
    pub fn log(&self, label: &str) {
        for (hop, l) in [
            ("source → ingest", &self.ingest),
            ("ingest → predictor", &self.predictor),
            ("predictor → pointing", &self.pointing),
        ] {
            tracing::info!(
                hop,
                samples = l.count(),
                p50_us = l.p50() as f64 / 1e3,
                p99_us = l.p99() as f64 / 1e3,
                max_us = l.max() as f64 / 1e3,
                "hop latency, {label}"
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_hop_gets_its_own_difference() {
        let mut h = Hops::new();
        let s = Stamps {
            source_ns: 1_000_000,
            ingest_ns: 1_100_000,     // +100 µs
            predicted_ns: 11_100_000, // +10 ms
            pointed_ns: 0,
        };
        h.record(&s, 11_400_000); // +300 µs
        let close = |v: u64, want: f64| (v as f64 - want).abs() / want < 0.01;
        assert!(close(h.ingest.p50(), 100_000.0), "{}", h.ingest.p50());
        assert!(close(h.predictor.p50(), 10_000_000.0));
        assert!(close(h.pointing.p50(), 300_000.0));
        assert_eq!(h.ingest.count(), 1);
    }
}
