//! `swellcast fit` (not built yet).

use crate::error::{CliError, CliResult};

#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> CliResult {
    Err(CliError::runtime("`swellcast fit` is not implemented yet"))
}
