//! Heartbeats: every service's sign of life and its counters, once per period.

use iceoryx2::prelude::ZeroCopySend;

/// Which service sent a heartbeat.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u16)]
pub enum Role {
    Simulator = 1,
    Ingest = 2,
    Estimator = 3,
    Predictor = 4,
    Pointing = 5,
}

impl Role {
    pub fn from_wire(v: u16) -> Option<Self> {
        Some(match v {
            1 => Role::Simulator,
            2 => Role::Ingest,
            3 => Role::Estimator,
            4 => Role::Predictor,
            5 => Role::Pointing,
            _ => return None,
        })
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Simulator => "simulator",
            Role::Ingest => "ingest",
            Role::Estimator => "estimator",
            Role::Predictor => "predictor",
            Role::Pointing => "pointing",
        }
    }
}

/// `Heartbeat::flags` bits.
pub mod beat_flags {
    /// The service has seen (or, for a source, sent) the end of the stream.
    pub const END_OF_STREAM: u32 = 1 << 0;
    /// The service is stopping (last heartbeat).
    pub const STOPPING: u32 = 1 << 1;
}

/// Counters of one service instance. Counter meanings are per role and documented in
/// docs/pipeline.md; unused ones are 0.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
#[type_name("swellcast.Heartbeat.v1")]
pub struct Heartbeat {
    pub beat: u64,
    pub uptime_ns: u64,
    pub sent_ns: u64,
    /// Messages taken in (frames, prediction sets).
    pub received: u64,
    /// Messages published on the data path.
    pub published: u64,
    /// Inputs rejected (bad rows, non-finite values, wrong channel count).
    pub rejected: u64,
    /// Predictions made with stale parameters (predictor).
    pub stale: u64,
    /// Send/receive failures, sequence gaps.
    pub errors: u64,
    /// Last sequence number handled (`u64::MAX`: none).
    pub last_seq: u64,
    /// End-to-end latency histogram summary (pointing), ns; 0 elsewhere.
    pub latency_p50_ns: u64,
    pub latency_p99_ns: u64,
    pub latency_max_ns: u64,
    pub latency_count: u64,
    pub pid: u32,
    pub flags: u32,
    /// [`Role`] as u16.
    pub role: u16,
    /// Channel index for estimators, 0 otherwise.
    pub instance: u16,
    pub generation: u32,
}

const _: () = assert!(core::mem::size_of::<Heartbeat>() == 13 * 8 + 16);
const _: () = assert!(core::mem::align_of::<Heartbeat>() == 8);
