//! The heading limit against simulated headings (its covariances must be the generator's)
//! and against the stationary limit when the drift vanishes.

use super::*;
use crate::generator::unwrapped;
use crate::limit::prediction_limit_with_past;
use std::path::Path;

fn heading_sea(drift_sigma: f64, noise: f64) -> SeaConfig {
    let toml = format!(
        "dt = 0.05\n[[channel]]\nname = \"yaw\"\nnoise_sd = {noise}\n\
         correlation = {{ kind = \"gauss-cos\", sigma = 0.3, alpha = 0.2, period = 5.0 }}\n\
         [channel.heading]\ncourse = 10.0\n\
         drift = {{ kind = \"gauss-cos\", sigma = {drift_sigma}, alpha = 0.05 }}\n"
    );
    SeaConfig::from_toml_str(&toml, Path::new(".")).unwrap()
}

/// Unwrapped noise-free and measured headings, and the true rate and acceleration.
fn simulate(cfg: &SeaConfig, seed: u64, n: usize) -> [Vec<f64>; 4] {
    let samples = crate::generator::simulated(cfg, seed, n);
    [
        unwrapped(samples.iter().map(|s| s.truth[0].angle)),
        unwrapped(samples.iter().map(|s| s.measured[0])),
        samples.iter().map(|s| s.truth[0].rate).collect(),
        samples.iter().map(|s| s.truth[0].accel).collect(),
    ]
}

#[test]
fn optimal_weights_achieve_the_limit_on_simulated_headings() {
    // the empirical error of the limit's own weights equals the limit only if Γ and c are
    // the generator's covariances (a wrong c gives a larger error, a wrong Γ a different one)
    let cfg = heading_sea(0.05, 0.005);
    let (past, l) = (300, 20); // 1 s ahead
    let (w, rms) = optimal_weights(&cfg, 0, l as f64 * 0.05, past);
    let [truth, y, rate, accel] = simulate(&cfg, 7, 120_000);
    let mut sse = [0.0; 3];
    let mut hold = 0.0;
    let ks = past + 1..y.len() - l;
    let count = ks.len() as f64;
    for k in ks {
        let pred =
            |m: usize| -> f64 { (0..past).map(|s| w[m][s] * (y[k - s] - y[k - s - 1])).sum() };
        let target = [truth[k + l] - y[k], rate[k + l], accel[k + l]];
        for m in 0..3 {
            sse[m] += (target[m] - pred(m)).powi(2);
        }
        hold += target[0].powi(2);
    }
    for m in 0..3 {
        let empirical = (sse[m] / count).sqrt();
        assert!(
            (empirical / rms[m] - 1.0).abs() < 0.04,
            "target {m}: empirical {empirical} vs limit {}",
            rms[m]
        );
    }
    // the hold (predict no change) is far worse: the limit is not trivially large
    let hold = (hold / count).sqrt();
    assert!(hold > 2.0 * rms[0], "hold {hold} vs limit {}", rms[0]);
}

#[test]
fn without_drift_the_limit_is_the_stationary_one() {
    // a vanishing turn rate leaves the stationary wave part; the increments' predictor
    // (weights summing to 1) loses only O(1/n) against the unconstrained one
    let cfg = heading_sea(1e-7, 0.005);
    for h in [0.25, 1.0] {
        let inc = heading_prediction_limit_with_past(&cfg, 0, h, Some(1500)).unwrap();
        let stat = prediction_limit_with_past(&cfg, 0, h, Some(1500)).unwrap();
        for (a, b) in [
            (inc.angle_rms, stat.angle_rms),
            (inc.rate_rms, stat.rate_rms),
            (inc.accel_rms, stat.accel_rms),
        ] {
            assert!(
                a >= b * (1.0 - 1e-6),
                "h = {h}: {a} below the unconstrained {b}"
            );
            assert!(a < b * 1.01, "h = {h}: {a} vs stationary {b}");
        }
    }
}

#[test]
fn drift_raises_the_limit_and_derivatives_follow_the_turn_rate() {
    let calm = heading_prediction_limit(&heading_sea(1e-7, 0.005), 0, 1.0).unwrap();
    let drifting = heading_prediction_limit(&heading_sea(0.05, 0.005), 0, 1.0).unwrap();
    assert!(drifting.angle_rms > calm.angle_rms);
    assert!(drifting.rate_rms > calm.rate_rms);
    assert!(drifting.accel_rms.is_finite() && drifting.correction == 0.0);
    // at h = 0 the filtered angle beats the raw sample's noise
    let now = heading_prediction_limit(&heading_sea(0.05, 0.005), 0, 0.0).unwrap();
    assert!(now.angle_rms < 0.005, "{}", now.angle_rms);
}

#[test]
fn not_a_heading_is_an_error() {
    let cfg = SeaConfig::from_toml_str(
        "dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"gauss-cos\", sigma = 2.0, alpha = 0.02, period = 6.0 }\n",
        Path::new("."),
    )
    .unwrap();
    assert!(heading_prediction_limit(&cfg, 0, 1.0).is_err());
    assert!(heading_prediction_limit(&heading_sea(0.05, 0.0), 1, 1.0).is_err());
}
