//! One module per subcommand; each owns its `Args` and a `run(Args) -> CliResult`.

pub mod fit;
pub mod predict;
pub mod record;
pub mod run;
pub mod simulate;
pub mod skill;
