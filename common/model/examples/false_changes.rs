//! Changes of sea state the direct model declares on a *stationary* simulated sea: each
//! is a false alarm, which restarts the family bank's record and hands the prediction to
//! the short bank for a minute or two. Prints the time of each and the count per channel.
//!
//!   cargo run --release -p swellcast-model --example false_changes -- moderate 1 yaw
//!
//! Arguments: preset (calm, moderate, rough), seed, channel, duration in seconds
//! (default 10 200, the bench's sea report).

use std::process::ExitCode;
use swellcast_csv::is_circular;
use swellcast_model::direct::{DirectChannel, DirectSpec};
use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("false_changes: {e}");
            eprintln!("usage: false_changes PRESET SEED CHANNEL [DURATION_S]");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let preset = args.first().map_or("moderate", String::as_str);
    let seed: u64 = match args.get(1) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("seed {s:?} is not an integer"))?,
        None => 1,
    };
    let channel = args.get(2).map_or("yaw", String::as_str);
    let duration: f64 = match args.get(3) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("duration {s:?} is not a number"))?,
        None => 10_200.0,
    };
    if !(duration.is_finite() && duration > 0.0) {
        return Err(format!(
            "duration {duration} must be a positive number of seconds"
        ));
    }
    let cfg = SeaConfig::preset(preset).map_err(|e| e.to_string())?;
    let mut sea = SeaGenerator::new(&cfg, seed).map_err(|e| e.to_string())?;
    let index = cfg
        .channel_index(channel)
        .ok_or_else(|| format!("the {preset} sea has no channel {channel:?}"))?;
    let dt = sea.dt();
    let spec = DirectSpec::default_for(dt, is_circular(channel), 1.0);
    let mut model = DirectChannel::new(&spec, &[0.5, 1.0]).map_err(|e| e.to_string())?;
    let mut sample = SeaSample::default();
    let n = (duration / dt).round() as u64;
    let mut seen = 0;
    for k in 0..n {
        sea.next(&mut sample);
        model.step(sample.measured[index]);
        let changes = model.estimator().counters().changes;
        if changes != seen {
            seen = changes;
            println!(
                "{preset} seed {seed} {channel}: change {changes} at {:.1} s",
                k as f64 * dt
            );
        }
    }
    let fits = model.estimator().counters().family_fits;
    println!(
        "{preset} seed {seed} {channel}: {seen} changes in {duration:.0} s, {fits} family fits"
    );
    Ok(())
}
