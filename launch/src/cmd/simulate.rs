//! `swellcast simulate` (not built yet).

use crate::error::{CliError, CliResult};

#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> CliResult {
    Err(CliError::runtime(
        "`swellcast simulate` is not implemented yet",
    ))
}
