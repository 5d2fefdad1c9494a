//! End-to-end latency (source stamp → pointing), in a preallocated HDR histogram.

use hdrhistogram::Histogram;

pub struct Latency {
    hist: Histogram<u64>,
    /// Samples out of range (clock oddities), counted not recorded.
    pub out_of_range: u64,
}

/// Highest latency recorded, ns (60 s): anything above is a stalled pipeline.
const MAX_NS: u64 = 60_000_000_000;

impl Latency {
    pub fn new() -> Self {
        // 3 significant digits over 1 ns … 60 s; fixed size, so recording never allocates
        let hist = Histogram::new_with_bounds(1, MAX_NS, 3).expect("constant bounds are valid");
        Self {
            hist,
            out_of_range: 0,
        }
    }

    /// Records `now − source` (ns).
    pub fn record(&mut self, source_ns: u64, now_ns: u64) {
        match now_ns.checked_sub(source_ns) {
            Some(d) if source_ns != 0 && d <= MAX_NS => {
                if self.hist.record(d.max(1)).is_err() {
                    self.out_of_range += 1;
                }
            }
            _ => self.out_of_range += 1,
        }
    }

    pub fn count(&self) -> u64 {
        self.hist.len()
    }
    pub fn p50(&self) -> u64 {
        self.hist.value_at_quantile(0.5)
    }
    pub fn p99(&self) -> u64 {
        self.hist.value_at_quantile(0.99)
    }
    pub fn max(&self) -> u64 {
        self.hist.max()
    }
}

impl Default for Latency {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_known_latencies() {
        let mut l = Latency::new();
        for us in 1..=100u64 {
            l.record(1_000_000, 1_000_000 + us * 1000);
        }
        l.record(0, 5); // no source stamp
        l.record(10, 5); // clock went backwards
        assert_eq!(l.count(), 100);
        assert_eq!(l.out_of_range, 2);
        let p50 = l.p50() as f64;
        assert!((p50 - 50_000.0).abs() / 50_000.0 < 0.01, "{p50}");
        assert!((l.p99() as f64 - 99_000.0).abs() / 99_000.0 < 0.01);
    }
}
