//! prediction_limit: closed forms, limits h → 0 and h → ∞, and the scipy oracle.

use std::path::Path;
use swellcast_sea::{prediction_limit, prediction_limit_with_past, SeaConfig};

fn cfg(toml: &str) -> SeaConfig {
    SeaConfig::from_toml_str(toml, Path::new(".")).unwrap()
}

#[test]
fn exponential_correlation_matches_the_ar1_closed_form() {
    // R(τ) = σ² e^{−τ/T} sampled at Δt is AR(1), φ = e^{−Δt/T}: MSE(h = lΔt) = σ²(1 − φ^{2l})
    let c = cfg("dt = 0.1\n[[channel]]\nname = \"x\"\ncorrelation = { kind = \"exponential\", sigma = 1.5, time_constant = 2.0 }\n");
    let phi = (-0.1f64 / 2.0).exp();
    for l in [1u32, 2, 5, 10, 40] {
        let lim = prediction_limit(&c, 0, l as f64 * 0.1).unwrap();
        let want = (2.25 * (1.0 - phi.powi(2 * l as i32))).sqrt();
        assert!(
            (lim.angle_rms - want).abs() < 1e-9,
            "l = {l}: {} vs {want}",
            lim.angle_rms
        );
        assert!(lim.rate_rms.is_nan(), "no rate for a rough model");
    }
}

#[test]
fn limit_vanishes_as_h_goes_to_zero_and_tends_to_the_variance() {
    let c = cfg("dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"jonswap\", hs = 2.5, tp = 8.0, natural_period = 9.0, damping = 0.15, gain = 2.0 }\n");
    let var = c.channels[0].correlation.variance();
    let d = c.channels[0].correlation.lag_table(0.0, 0.05, 1)[0];
    let mut prev = 0.0;
    for h in [0.0, 0.01, 0.05, 0.25, 1.0, 3.0] {
        let l = prediction_limit_with_past(&c, 0, h, Some(400)).unwrap();
        assert!(l.angle_rms >= prev - 1e-12, "non-decreasing in h");
        prev = l.angle_rms;
        if h == 0.0 {
            assert!(
                l.angle_rms < 1e-3 * var.sqrt(),
                "h = 0 without noise: {}",
                l.angle_rms
            );
        }
    }
    assert!(
        prediction_limit_with_past(&c, 0, 0.01, Some(400))
            .unwrap()
            .angle_rms
            < 1e-3 * var.sqrt()
    );
    let far = prediction_limit(&c, 0, 600.0).unwrap();
    assert!(
        (far.angle_rms / var.sqrt() - 1.0).abs() < 0.01,
        "h → ∞: {} vs σ {}",
        far.angle_rms,
        var.sqrt()
    );
    assert!((far.rate_rms / (-d[2]).sqrt() - 1.0).abs() < 0.01);
    assert!((far.accel_rms / d[4].sqrt() - 1.0).abs() < 0.01);
}

#[test]
fn noise_floor_at_h_zero_is_below_the_noise() {
    // with white noise σ_e the filtered estimate of x(t_K) beats the raw sample
    let c = cfg("dt = 0.05\n[[channel]]\nname = \"roll\"\nnoise_sd = 0.05\ncorrelation = { kind = \"gauss-cos\", sigma = 2.0, alpha = 0.02, period = 6.0 }\n");
    let l = prediction_limit(&c, 0, 0.0).unwrap();
    assert!(l.angle_rms > 0.0 && l.angle_rms < 0.05, "{}", l.angle_rms);
}

/// Fixtures from common/sea/oracle/limits_oracle.py (numpy dense solves, scipy quad).
#[test]
fn matches_the_numpy_oracle() {
    let text = include_str!("fixtures/limits_oracle.csv");
    let c = cfg("dt = 0.05\n[[channel]]\nname = \"roll\"\nnoise_sd = 0.01\ncorrelation = { kind = \"gauss-cos\", sigma = 2.0, alpha = 0.05, period = 6.0 }\n");
    let mut rows = 0;
    for line in text.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        let (h, past) = (f[0], f[1] as usize);
        let l = prediction_limit_with_past(&c, 0, h, Some(past)).unwrap();
        for (got, want, what) in [
            (l.angle_rms, f[2], "angle"),
            (l.rate_rms, f[3], "rate"),
            (l.accel_rms, f[4], "accel"),
        ] {
            assert!(
                (got - want).abs() < 1e-6 * want.max(1e-3),
                "h = {h}: {what} {got} vs oracle {want}"
            );
        }
        rows += 1;
    }
    assert!(rows >= 3);
}

#[test]
fn the_half_past_figure_of_a_two_sample_past_is_the_newest_samples() {
    // n = 2 and 3: the newest half is the newest sample alone, whose limit is that of a
    // one-sample past (the Levinson loop starts after it).
    let cfg = swellcast_sea::SeaConfig::preset("moderate").unwrap();
    let one = swellcast_sea::prediction_limit_with_past(&cfg, 1, 0.5, Some(1)).unwrap();
    for n in [2, 3] {
        let l = swellcast_sea::prediction_limit_with_past(&cfg, 1, 0.5, Some(n)).unwrap();
        assert!(
            (l.angle_rms_half_past - one.angle_rms).abs() <= 1e-12 * one.angle_rms,
            "n = {n}: half past {} vs one sample {}",
            l.angle_rms_half_past,
            one.angle_rms
        );
        assert!(l.angle_rms < one.angle_rms);
    }
}
