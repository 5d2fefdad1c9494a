//! Command line common to the services: the plan the launcher wrote, and a channel.

use std::path::PathBuf;
use swellcast_wire::Plan;

/// `swellcast-<service> --plan FILE [--channel N]`. The iceoryx2 prefix is the plan's
/// (the launcher also exports it as `SWELLCAST_PREFIX`).
#[derive(clap::Parser, Debug)]
pub struct ServiceArgs {
    /// The resolved pipeline plan (JSON) written by `swellcast run`.
    #[arg(long)]
    pub plan: PathBuf,
    /// Channel index (estimator only).
    #[arg(long)]
    pub channel: Option<usize>,
}

impl ServiceArgs {
    pub fn load_plan(&self) -> Result<Plan, Box<dyn std::error::Error>> {
        Ok(Plan::load(&self.plan)?)
    }
}
