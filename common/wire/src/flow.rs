//! Flow control of a run: lossless (replay, benchmarks) or real time.

use serde::{Deserialize, Serialize};
use std::time::Duration;

/// How publishers treat a subscriber whose buffer is full.
///
/// - `Lossless`: no safe overflow, `RetryUntilDelivered`: the publisher waits for the
///   slowest subscriber (back-pressure up to the source). A replay at maximum speed then
///   drops nothing and the predictor waits for the parameters through k − 1, so the
///   output equals `swellcast predict`. A subscriber that stops draining for longer than
///   [`STALL_LIMIT`] (a crashed estimator not yet cleaned up) is skipped for that sample
///   and the skip is logged, so a crash cannot wedge the pipeline forever.
/// - `Realtime`: safe overflow: a slow subscriber loses its oldest samples; publishers
///   never block; the predictor's deadline turns late parameters into stale flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Flow {
    Lossless,
    #[default]
    Realtime,
}

/// How long a lossless publisher retries one full subscriber buffer before it skips it.
pub const STALL_LIMIT: Duration = Duration::from_secs(2);
