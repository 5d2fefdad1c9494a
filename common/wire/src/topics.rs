//! Service names and QoS, shared by every publisher and subscriber so that nobody
//! repeats a literal. Each topic is a publish-subscribe service plus an event service of
//! the same name: the publisher notifies after `send()`, subscribers wake on it.

use crate::limits::MAX_CHANNELS;

/// Raw frames from the simulator (later: from INS parsers) to the ingest.
pub const RAW: &str = "swellcast/raw";
/// Validated, sequenced attitude frames from the ingest.
pub const ATTITUDE: &str = "swellcast/attitude";
/// Per-channel model parameters; the channel index is appended (`swellcast/params/3`).
pub const PARAMS_PREFIX: &str = "swellcast/params/";
/// The direct model's parameters (`DirectChannelParams`, a separate type and topic from
/// the paper model's); the channel index is appended.
pub const DIRECT_PARAMS_PREFIX: &str = "swellcast/direct_params/";
/// Predictions of every channel and horizon, one set per frame.
pub const PREDICTIONS: &str = "swellcast/predictions";
/// The pointing consumer's deck-frame solutions.
pub const POINTING: &str = "swellcast/pointing";
/// Heartbeats of every service.
pub const HEARTBEAT: &str = "swellcast/heartbeat";

/// The parameter topic of channel `c`.
pub fn params_topic(c: usize) -> String {
    format!("{PARAMS_PREFIX}{c}")
}

/// The direct parameter topic of channel `c`.
pub fn direct_params_topic(c: usize) -> String {
    format!("{DIRECT_PARAMS_PREFIX}{c}")
}

/// QoS of a data topic. Opening ports give these as minimum requirements, so every
/// process in a run agrees without repeating numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Subscriber buffer: in lossless flow, how far a publisher may run ahead of its
    /// slowest subscriber before it blocks (the back-pressure window).
    pub buffer: usize,
    pub history: usize,
    pub max_publishers: usize,
    pub max_subscribers: usize,
    pub max_nodes: usize,
}

/// Frames (RAW and ATTITUDE). Subscribers: one estimator per channel, the predictor,
/// the supervisor's monitor, recorders, and room for a restarted process whose dead
/// predecessor has not been cleaned yet.
pub const FRAMES_QOS: Qos = Qos {
    buffer: 32,
    history: 0,
    max_publishers: 4,
    max_subscribers: 2 * MAX_CHANNELS + 8,
    max_nodes: 3 * MAX_CHANNELS + 16,
};

/// Parameters of one channel: one estimator (plus a restarted one) to the predictor.
pub const PARAMS_QOS: Qos = Qos {
    buffer: 32,
    history: 0,
    max_publishers: 4,
    max_subscribers: 8,
    max_nodes: 3 * MAX_CHANNELS + 16,
};

/// The direct model's parameters (~34 KB each): a shorter buffer and fewer subscribers
/// than [`PARAMS_QOS`] keep the publisher's shared-memory segment near 2 MB per channel.
/// The predictor drains parameters whenever it wakes, so 16 is ample.
pub const DIRECT_PARAMS_QOS: Qos = Qos {
    buffer: 16,
    history: 0,
    max_publishers: 4,
    max_subscribers: 4,
    max_nodes: 3 * MAX_CHANNELS + 16,
};

/// Predictions and pointing solutions: pointing, recorders, the supervisor, tests.
pub const OUTPUT_QOS: Qos = Qos {
    buffer: 32,
    history: 0,
    max_publishers: 4,
    max_subscribers: 16,
    max_nodes: 3 * MAX_CHANNELS + 16,
};

/// Heartbeats: every service publishes, the supervisor (and tests) subscribe. Always
/// overflowing: a slow supervisor must never stall the data path.
pub const HEARTBEAT_QOS: Qos = Qos {
    buffer: 64,
    history: 0,
    max_publishers: 4 * MAX_CHANNELS + 16,
    max_subscribers: 8,
    max_nodes: 3 * MAX_CHANNELS + 16,
};

/// Event services next to each topic: notifiers and listeners per topic.
pub const MAX_NOTIFIERS: usize = 4 * MAX_CHANNELS + 16;
pub const MAX_LISTENERS: usize = 4 * MAX_CHANNELS + 16;

/// Parameter history the predictor keeps per channel, indexed by `through`. Must exceed
/// the frames and params buffers together (see docs/pipeline.md, "Back-pressure"), so
/// the parameters through k − 1 are never evicted before frame k is predicted.
pub const PARAMS_RING: usize = 128;
const _: () = assert!(PARAMS_RING > FRAMES_QOS.buffer + PARAMS_QOS.buffer + 2);
const _: () = assert!(PARAMS_RING > 2 * FRAMES_QOS.buffer + 2);

/// The predictor's ring of direct parameters per channel (34 KB an entry, so smaller than
/// [`PARAMS_RING`]). The estimate through k − 1 must survive until frame k is predicted:
/// the newest estimate is at most one frames buffer (in the subscriber) plus one queue
/// of pending frames (the predictor holds at most `FRAMES_QOS.buffer`) ahead of it.
pub const DIRECT_PARAMS_RING: usize = 80;
const _: () = assert!(DIRECT_PARAMS_RING > 2 * FRAMES_QOS.buffer + 2);
