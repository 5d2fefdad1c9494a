//! `swellcast-wire`: the pipeline's wire layout and IPC plumbing.
//!
//! Every message is `#[repr(C)]`, `ZeroCopySend`, fixed-size, with a versioned type
//! name (`swellcast.<Type>.v<N>`) and compile-time size/alignment asserts: a process
//! built against another layout fails to open the service (`IncompatibleTypes`) instead
//! of misreading memory. Change a layout ⇒ bump its version.
//!
//! Data path: loan a sample in shared memory, write it in place, send, notify
//! ([`ipc::Outlet::publish`]). Topics and QoS live in [`topics`], never repeated.

pub mod direct_params;
pub mod flow;
pub mod frame;
pub mod heartbeat;
pub mod ipc;
pub mod limits;
pub mod name;
pub mod params;
pub mod plan;
pub mod pointing;
pub mod prediction;
pub mod stamps;
pub mod topics;

pub use direct_params::DirectChannelParams;
pub use flow::Flow;
pub use frame::{frame_status, AttitudeFrame, Source};
pub use heartbeat::{beat_flags, Heartbeat, Role};
pub use limits::*;
pub use params::ChannelParams;
pub use plan::Plan;
pub use pointing::PointingSolution;
pub use prediction::{
    model_kind, quality, set_status, ChannelForecast, HorizonForecast, PredictionSet,
};
pub use stamps::{now_ns, Stamps};
