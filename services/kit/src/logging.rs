//! Logging of a service: `tracing` to stderr (the supervisor forwards it), `RUST_LOG`
//! filters (default `info`); iceoryx2's own filter from `IOX2_LOG_LEVEL` (default warn).

use iceoryx2::prelude::{set_log_level_from_env_or, LogLevel};

pub fn init(service: &str) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .try_init();
    set_log_level_from_env_or(LogLevel::Warn);
    tracing::debug!(service, "logging initialised");
}
