//! `swellcast`: the operator's command-line program.
//!
//! Each subcommand lives in its own module under `cmd/` and owns its `Args`; this file
//! only dispatches and maps errors to exit statuses (2 = bad input or usage, 1 = runtime
//! failure), so scripts can tell "your file is wrong" from "the machine is wrong".

mod cmd;
mod error;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Real-time ship-attitude prediction: estimate, predict and simulate pitch, roll, yaw
/// and hull-deformation angles.
#[derive(Parser, Debug)]
#[command(name = "swellcast", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Predict angle, rate and acceleration with confidence limits for every sample of a CSV file.
    Predict(cmd::predict::Args),
    /// Offline order selection (FPE/AIC/BIC) and batch-vs-RLS comparison for a CSV file;
    /// with --carry, the gains of carried channels.
    Fit(cmd::fit::Args),
    /// Simulate a sea with a given correlation (block-Toeplitz / multivariate Levinson).
    Simulate(cmd::simulate::Args),
    /// Score prediction models against the noise-free truth and the Wiener limit.
    Skill(cmd::skill::Args),
    /// Start the shared-memory pipeline (simulator or replay → estimators → predictor → pointing).
    Run(cmd::run::Args),
    /// Record a running pipeline's predictions in the `swellcast predict` output format.
    Record(cmd::record::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    error::init_logging();
    let result = match cli.command {
        Command::Predict(a) => cmd::predict::run(a),
        Command::Fit(a) => cmd::fit::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Skill(a) => cmd::skill::run(a),
        Command::Run(a) => cmd::run::run(a),
        Command::Record(a) => cmd::record::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("swellcast: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
