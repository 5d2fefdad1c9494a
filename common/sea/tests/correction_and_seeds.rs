//! The paper's Gaussian roll correlation at Δt = 0.05 s over thousands of lags needs the
//! diagonal correction; the output is still correct. Same seed ⇒ same bytes; different
//! seeds ⇒ independent series.

mod common;
use common::*;
use std::path::Path;
use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};

const PAPER_ROLL: &str = "dt = 0.05\n[[channel]]\nname = \"roll\"\nlag = 2000\ncorrelation = { kind = \"gauss-cos\", sigma = 2.0, alpha = 0.02, period = 6.0 }\n";

#[test]
fn gaussian_roll_over_2000_lags_is_corrected_and_still_correct() {
    let c = SeaConfig::from_toml_str(PAPER_ROLL, Path::new(".")).unwrap();
    let n = 80_000;
    let (run, g) = run(&c, 21, n);
    let rep = &g.report().latents[0];
    assert_eq!(rep.order, 2000);
    assert!(
        rep.lost_pd_at.is_some(),
        "uncorrected recursion should lose positive definiteness"
    );
    assert!(
        rep.correction > 0.0 && rep.correction < 1e-6,
        "correction {:e}",
        rep.correction
    );
    // the correction is a white noise of variance ε·σ²: far below the statistical error
    let r: Vec<f64> = c.channels[0]
        .correlation
        .lag_table(0.0, 0.05, 1000)
        .iter()
        .map(|v| v[0])
        .collect();
    let se = bartlett_se(&r, &r, &r.iter().map(|v| v.abs()).collect::<Vec<_>>(), n);
    assert!(rep.correction * r[0] < 0.01 * se);
    for s in [0usize, 1, 30, 60, 120, 200] {
        let est = cross_cov(&run.angle[0], &run.angle[0], s);
        assert!(
            (est - r[s]).abs() < K_SIGMA * se,
            "lag {s}: {est} vs {}",
            r[s]
        );
    }
}

fn bytes(toml: &str, seed: u64, n: usize) -> Vec<u64> {
    let c = SeaConfig::from_toml_str(toml, Path::new(".")).unwrap();
    let mut g = SeaGenerator::new(&c, seed).unwrap();
    let mut s = SeaSample::default();
    let mut out = Vec::new();
    for _ in 0..n {
        g.next(&mut s);
        for i in 0..g.channel_count() {
            out.extend(
                [
                    s.measured[i],
                    s.truth[i].angle,
                    s.truth[i].rate,
                    s.truth[i].accel,
                ]
                .map(f64::to_bits),
            );
        }
    }
    out
}

#[test]
fn same_seed_same_bytes_different_seed_independent() {
    let toml = "dt = 0.1\n[[channel]]\nname = \"roll\"\nnoise_sd = 0.01\nquantum = 0.001\ncorrelation = { kind = \"gauss-cos\", sigma = 2.0, alpha = 0.05, period = 6.0 }\n";
    assert_eq!(bytes(toml, 7, 3000), bytes(toml, 7, 3000));
    let c = SeaConfig::from_toml_str(toml, Path::new(".")).unwrap();
    let n = 50_000;
    let (a, _) = run(&c, 1, n);
    let (b, _) = run(&c, 2, n);
    let r: Vec<f64> = c.channels[0]
        .correlation
        .lag_table(0.0, 0.1, 300)
        .iter()
        .map(|v| v[0])
        .collect();
    // independent: E[a b] = 0, Bartlett Var = (1/N) Σ r(m)²
    let se = bartlett_se(&r, &r, &[0.0], n);
    for s in [0usize, 5, 17] {
        let x = cross_cov(&a.angle[0], &b.angle[0], s);
        assert!(
            x.abs() < K_SIGMA * se,
            "lag {s}: cross-cov of seeds 1 and 2 = {x} (5σ {})",
            K_SIGMA * se
        );
    }
    assert_ne!(a.angle[0][..10], b.angle[0][..10]);
}

/// Golden values: the first samples of a fixed sea and seed, as bits. They pin the
/// ChaCha20 stream, the portable Gaussian transform and the recursion's arithmetic; CI on
/// another machine or OS checks the "same bytes everywhere" promise against them.
#[test]
fn golden_first_samples() {
    let toml = "dt = 0.05\n[[channel]]\nname = \"roll\"\nnoise_sd = 0.003\ncorrelation = { kind = \"gauss-cos\", sigma = 2.0, alpha = 0.02, period = 6.0 }\n[[channel]]\nname = \"pitch\"\ncorrelation = { kind = \"jonswap\", hs = 2.5, tp = 8.0, natural_period = 5.5, damping = 0.3, gain = 0.5 }\n";
    let got = bytes(toml, 42, 3);
    let want: Vec<u64> = include_str!("fixtures/golden_seed42.txt")
        .split_whitespace()
        .map(|h| u64::from_str_radix(h, 16).unwrap())
        .collect();
    if want.is_empty() {
        panic!(
            "fixture empty; values are: {}",
            got.iter()
                .map(|b| format!("{b:016x}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    assert_eq!(got, want);
}
