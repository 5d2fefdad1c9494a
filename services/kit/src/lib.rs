//! `swellcast-service-kit`: the scaffolding every service binary shares, so each
//! `main.rs` is only config, ports and its cycle.

pub mod args;
pub mod beat;
pub mod direct;
pub mod gate;
pub mod logging;
pub mod model;
pub mod pacer;

pub use args::ServiceArgs;
pub use beat::HeartbeatSender;

/// A service's fatal start-up or runtime error, printed by `main` (exit 1).
pub type ServiceResult = Result<(), Box<dyn std::error::Error>>;
