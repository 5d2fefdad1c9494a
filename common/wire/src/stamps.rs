//! Per-hop timestamps, on the machine-wide monotonic clock.
//!
//! `CLOCK_MONOTONIC` is one clock for every process on the host, so a stamp taken in the
//! simulator can be subtracted from one taken in the pointing service: that difference is
//! the end-to-end latency. Every message carries the whole set and each hop fills its own
//! slot, so later hops (an INS parser, an MCAP recorder) add a slot, not a message.

use iceoryx2::prelude::ZeroCopySend;

/// Nanoseconds on `CLOCK_MONOTONIC` (0 = hop not taken).
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    if rc != 0 {
        return 0;
    }
    (ts.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(ts.tv_nsec as u64)
}

/// When a sample passed each hop (ns, [`now_ns`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
#[type_name("swellcast.Stamps.v1")]
pub struct Stamps {
    /// The source produced the sample (simulator publish, or the ingest read the CSV row /
    /// later: the INS datagram arrived).
    pub source_ns: u64,
    /// The ingest validated and published the attitude frame.
    pub ingest_ns: u64,
    /// The predictor published the predictions of this frame.
    pub predicted_ns: u64,
    /// The pointing service published its solution for this frame.
    pub pointed_ns: u64,
}

const _: () = assert!(core::mem::size_of::<Stamps>() == 32);
const _: () = assert!(core::mem::align_of::<Stamps>() == 8);
