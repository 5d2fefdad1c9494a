//! Long runs reproduce the prescribed correlation, within Bartlett's standard error ×5,
//! for every correlation kind, across channels (mixing) and between angle, rate and
//! acceleration; the truth derivatives are the derivatives of the truth path.

mod common;
use common::*;
use std::path::Path;
use swellcast_sea::correlation::DERIVATIVES;
use swellcast_sea::SeaConfig;

fn cfg(toml: &str) -> SeaConfig {
    SeaConfig::from_toml_str(toml, Path::new(".")).expect("config")
}

/// R⁽ᵏ⁾ of channel 0 at lags 0..m (single channel, identity mixing).
fn model(c: &SeaConfig, m: usize) -> Vec<[f64; DERIVATIVES]> {
    c.channels[0].correlation.lag_table(0.0, c.dt, m)
}

/// Checks the autocovariance of the angle at a few lags.
fn check_autocov(name: &str, c: &SeaConfig, n: usize, lags: &[usize]) {
    let (run, g) = run(c, 11, n);
    let order = g.report().latents[0].order;
    let r = model(c, 2 * order + 2);
    let r0: Vec<f64> = r.iter().map(|v| v[0]).collect();
    let se = bartlett_se(&r0, &r0, &r0.iter().map(|v| v.abs()).collect::<Vec<_>>(), n);
    for &s in lags {
        let est = cross_cov(&run.angle[0], &run.angle[0], s);
        let want = r0[s];
        assert!(
            (est - want).abs() < K_SIGMA * se,
            "{name}: lag {s}: sample {est:.5} vs R_s {want:.5} (5σ = {:.5}, L = {order})",
            K_SIGMA * se
        );
    }
}

#[test]
fn gauss_cos_autocovariance() {
    let c = cfg("dt = 0.1\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"gauss-cos\", sigma = 2.0, alpha = 0.05, period = 6.0 }\n");
    check_autocov("gauss-cos", &c, 100_000, &[0, 1, 5, 15, 30, 60]);
}

#[test]
fn jonswap_and_pm_autocovariance() {
    let c = cfg("dt = 0.2\nmax_lag = 800\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"jonswap\", hs = 2.5, tp = 8.0, gamma = 3.3, natural_period = 9.0, damping = 0.15, gain = 2.0 }\n");
    check_autocov("jonswap", &c, 100_000, &[0, 1, 5, 20, 45, 100]);
    let c = cfg("dt = 0.2\nmax_lag = 800\n[[channel]]\nname = \"pitch\"\ncorrelation = { kind = \"pierson-moskowitz\", hs = 2.5, tp = 8.0, natural_period = 5.0, damping = 0.3, gain = 0.5 }\n");
    check_autocov("pierson-moskowitz", &c, 100_000, &[0, 1, 5, 20, 45]);
}

#[test]
fn exponential_table_and_recorded_autocovariance() {
    let c = cfg("dt = 0.1\n[[channel]]\nname = \"x\"\ncorrelation = { kind = \"exponential\", sigma = 1.5, time_constant = 2.0 }\n");
    check_autocov("exponential", &c, 100_000, &[0, 1, 5, 20]);

    // a damped cosine ρ^s cos ωs is positive definite (its spectrum is a shifted Poisson kernel)
    let table = temp_path("table.csv");
    let mut text = String::from("lag,r\n");
    for s in 0..200 {
        text.push_str(&format!(
            "{s},{}\n",
            3.0 * 0.95f64.powi(s) * (0.4 * s as f64).cos()
        ));
    }
    std::fs::write(&table, text).unwrap();
    let c = SeaConfig::from_toml_str(
        "dt = 0.05\n[[channel]]\nname = \"t\"\ncorrelation = { kind = \"table\", path = \"table.csv\" }\n",
        table.parent().unwrap(),
    )
    .unwrap();
    check_autocov("table", &c, 100_000, &[0, 1, 3, 8, 30]);

    // recorded: estimate the table from a long exponential run written as CSV, then
    // the generated sea reproduces the estimate
    let (rec, _) = run(&cfg("dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"exponential\", sigma = 1.0, time_constant = 0.5 }\n"), 5, 50_000);
    let path = temp_path("recorded.csv");
    let mut w = swellcast_csv::SeriesWriter::create(&path, &["roll"]).unwrap();
    for (k, v) in rec.angle[0].iter().enumerate() {
        w.write(k as f64 * 0.05, &[*v]).unwrap();
    }
    w.finish().unwrap();
    let c = SeaConfig::from_toml_str(
        "dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"recorded\", path = \"recorded.csv\", max_lag = 100 }\n",
        path.parent().unwrap(),
    )
    .unwrap();
    check_autocov("recorded", &c, 100_000, &[0, 1, 5, 20]);
    // and the estimate itself is close to the exponential it came from (e^{−0.05/0.5 s})
    let est = c.channels[0].correlation.lag_table(0.0, 0.05, 11);
    assert!(
        (est[10][0] - (-1.0f64).exp()).abs() < 0.1,
        "recorded lag 10: {}",
        est[10][0]
    );
}

#[test]
fn mixing_gives_the_prescribed_cross_correlation() {
    let c = cfg(r#"
dt = 0.1
mixing = [[1.0, 0.0], [0.5, 1.0]]
[[channel]]
name = "pitch"
correlation = { kind = "gauss-cos", sigma = 1.0, alpha = 0.05, period = 5.0 }
[[channel]]
name = "roll"
correlation = { kind = "gauss-cos", sigma = 2.0, alpha = 0.03, period = 8.0 }
"#);
    let n = 100_000;
    let (run, _) = run(&c, 3, n);
    let r1: Vec<f64> = c.channels[0]
        .correlation
        .lag_table(0.0, 0.1, 200)
        .iter()
        .map(|v| v[0])
        .collect();
    let r2: Vec<f64> = c.channels[1]
        .correlation
        .lag_table(0.0, 0.1, 200)
        .iter()
        .map(|v| v[0])
        .collect();
    let rb: Vec<f64> = r1.iter().zip(&r2).map(|(a, b)| 0.25 * a + b).collect();
    let rab: Vec<f64> = r1.iter().map(|a| (0.5 * a).abs()).collect();
    let se = bartlett_se(&r1, &rb, &rab, n);
    for s in [0usize, 3, 10, 25] {
        // E[roll_{k+s} pitch_k] = 0.5 R_pitch(s) and E[pitch_{k+s} roll_k] = 0.5 R_pitch(s)
        let a = cross_cov(&run.angle[1], &run.angle[0], s);
        let b = cross_cov(&run.angle[0], &run.angle[1], s);
        for est in [a, b] {
            assert!(
                (est - 0.5 * r1[s]).abs() < K_SIGMA * se,
                "lag {s}: {est} vs {}",
                0.5 * r1[s]
            );
        }
    }
    let var_roll = cross_cov(&run.angle[1], &run.angle[1], 0);
    let se_b = bartlett_se(&rb, &rb, &rb.iter().map(|v| v.abs()).collect::<Vec<_>>(), n);
    assert!((var_roll - rb[0]).abs() < K_SIGMA * se_b);
}

#[test]
fn rate_and_acceleration_are_the_derivatives_of_the_angle() {
    let c = cfg("dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"jonswap\", hs = 2.5, tp = 8.0, gamma = 3.3, natural_period = 9.0, damping = 0.2, gain = 2.0 }\n");
    let n = 60_000;
    let (run, _) = run(&c, 9, n);
    let (x, v, a) = (&run.angle[0], &run.rate[0], &run.accel[0]);
    let r = model(&c, 3000);
    // 1. the joint covariances: Var x′ = −R″(0), Cov(x″, x) = R″(0), Cov(x′_{k+s}, x_k) = R′(sΔt)
    let col = |k: usize, sign: f64| -> Vec<f64> { r.iter().map(|t| sign * t[k]).collect() };
    let (r0, r2n, r4) = (col(0, 1.0), col(2, -1.0), col(4, 1.0));
    let abs = |v: &[f64]| v.iter().map(|x| x.abs()).collect::<Vec<_>>();
    let se_vv = bartlett_se(&r2n, &r2n, &abs(&r2n), n);
    assert!(
        (cross_cov(v, v, 0) - r2n[0]).abs() < K_SIGMA * se_vv,
        "Var x′"
    );
    let se_ax = bartlett_se(&r4, &r0, &abs(&col(2, 1.0)), n);
    assert!(
        (cross_cov(a, x, 0) - r[0][2]).abs() < K_SIGMA * se_ax,
        "Cov(x″, x)"
    );
    let se_vx = bartlett_se(&r2n, &r0, &abs(&col(1, 1.0)), n);
    for s in [0usize, 10, 40] {
        assert!(
            (cross_cov(v, x, s) - r[s][1]).abs() < K_SIGMA * se_vx,
            "Cov(x′_(k+{s}), x_k)"
        );
    }
    // 2. pathwise: central differences of the angle track the rate to O(Δt²)
    let dt = c.dt;
    let mut err2 = 0.0;
    let mut err2a = 0.0;
    for k in 1..n - 1 {
        let fd = (x[k + 1] - x[k - 1]) / (2.0 * dt);
        err2 += (fd - v[k]).powi(2);
        let fda = (v[k + 1] - v[k - 1]) / (2.0 * dt);
        err2a += (fda - a[k]).powi(2);
    }
    let rel = (err2 / n as f64).sqrt() / r2n[0].sqrt();
    let rela = (err2a / n as f64).sqrt() / r4[0].sqrt();
    assert!(
        rel < 2e-3,
        "central difference of angle vs rate: relative RMS {rel:e}"
    );
    assert!(
        rela < 2e-2,
        "central difference of rate vs accel: relative RMS {rela:e}"
    );
}

#[test]
fn heading_is_wrapped_and_its_rate_is_the_unwrapped_derivative() {
    let c = cfg(r#"
dt = 0.05
[[channel]]
name = "yaw"
correlation = { kind = "gauss-cos", sigma = 0.3, alpha = 0.02, period = 8.0 }
noise_sd = 0.005
[channel.heading]
course = 355.0
drift = { kind = "gauss-cos", sigma = 0.5, alpha = 0.002 }
"#);
    let n = 20_000;
    let (run, _) = run(&c, 4, n);
    let (x, v) = (&run.angle[0], &run.rate[0]);
    assert!(x
        .iter()
        .chain(&run.measured[0])
        .all(|a| (0.0..360.0).contains(a)));
    assert!(
        x.iter().any(|a| *a < 10.0) && x.iter().any(|a| *a > 350.0),
        "crosses north"
    );
    let mut worst: f64 = 0.0;
    for k in 1..n - 1 {
        let mut d = x[k + 1] - x[k - 1];
        d -= 360.0 * (d / 360.0).round();
        worst = worst.max((d / (2.0 * c.dt) - v[k]).abs());
    }
    assert!(
        worst < 1e-3,
        "unwrapped central difference vs rate: {worst}"
    );
}
