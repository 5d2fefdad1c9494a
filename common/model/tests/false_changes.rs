//! A stationary sea has no change of sea state: the direct model must not declare one.
//! Each false alarm restarts the family bank's record and hands the prediction to the
//! short bank for a minute or two (`examples/false_changes.rs` counts them over longer
//! runs; docs/research/adaptation/README.md, *Session 16*).

use swellcast_csv::is_circular;
use swellcast_model::direct::{DirectChannel, DirectSpec};
use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};

/// Changes the direct model declares on `duration_s` of a simulated preset's channel.
fn changes(preset: &str, seed: u64, channel: &str, duration_s: f64) -> u64 {
    let cfg = SeaConfig::preset(preset).expect("preset");
    let mut sea = SeaGenerator::new(&cfg, seed).expect("sea");
    let index = cfg.channel_index(channel).expect("channel");
    let spec = DirectSpec::default_for(sea.dt(), is_circular(channel), 1.0);
    let mut model = DirectChannel::new(&spec, &[0.5, 1.0]).expect("model");
    let mut sample = SeaSample::default();
    for _ in 0..(duration_s / sea.dt()).round() as u64 {
        sea.next(&mut sample);
        model.step(sample.measured[index]);
    }
    model.estimator().counters().changes
}

/// The moderate preset's yaw, seed 1: before a heading's detector referred to the larger
/// of its last two fits' expectations it declared changes at 1035 s and 3868 s, each
/// 7–15 s after a refit that expected 25–35 % less error than the one before.
#[test]
fn a_heading_on_a_stationary_sea_declares_no_change() {
    assert_eq!(changes("moderate", 1, "yaw", 4000.0), 0);
}

/// A level channel of the same sea (none declared with the rule or without it).
#[test]
fn a_level_channel_on_a_stationary_sea_declares_no_change() {
    assert_eq!(changes("moderate", 1, "roll", 4000.0), 0);
}
