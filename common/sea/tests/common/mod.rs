//! Shared helpers of the statistical tests.
#![allow(dead_code)]

use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};

/// Per channel: the truth (angle, rate, accel) and the measured series.
pub struct Run {
    pub angle: Vec<Vec<f64>>,
    pub rate: Vec<Vec<f64>>,
    pub accel: Vec<Vec<f64>>,
    pub measured: Vec<Vec<f64>>,
}

pub fn run(cfg: &SeaConfig, seed: u64, n: usize) -> (Run, SeaGenerator) {
    let mut g = SeaGenerator::new(cfg, seed).expect("generator");
    let c = g.channel_count();
    let mut r = Run {
        angle: vec![Vec::with_capacity(n); c],
        rate: vec![Vec::with_capacity(n); c],
        accel: vec![Vec::with_capacity(n); c],
        measured: vec![Vec::with_capacity(n); c],
    };
    let mut s = SeaSample::default();
    for _ in 0..n {
        g.next(&mut s);
        for i in 0..c {
            r.angle[i].push(s.truth[i].angle);
            r.rate[i].push(s.truth[i].rate);
            r.accel[i].push(s.truth[i].accel);
            r.measured[i].push(s.measured[i]);
        }
    }
    (r, g)
}

/// Sample cross-covariance E[a_{k+s} b_k] (the means are known to be zero).
pub fn cross_cov(a: &[f64], b: &[f64], s: usize) -> f64 {
    let n = a.len();
    a[s..]
        .iter()
        .zip(&b[..n - s])
        .map(|(x, y)| x * y)
        .sum::<f64>()
        / (n - s) as f64
}

/// Bartlett's large-sample standard error of a sample cross-covariance of two jointly
/// Gaussian series: Var ≈ (1/N) Σ_m [r_a(m) r_b(m) + r_ab(m+s) r_ab(s−m)]. We bound it
/// from above by (1/N) Σ_m [|r_a(m) r_b(m)| + max|r_ab| · |r_ab(m)|] over m ∈ (−M, M).
pub fn bartlett_se(ra: &[f64], rb: &[f64], rab_abs: &[f64], n: usize) -> f64 {
    let rmax = rab_abs.iter().cloned().fold(0.0, f64::max);
    let mut v = (ra[0] * rb[0]).abs() + rmax * rab_abs[0];
    for m in 1..ra.len().min(rb.len()) {
        v += 2.0 * (ra[m] * rb[m]).abs();
        v += 2.0 * rmax * rab_abs.get(m).copied().unwrap_or(0.0);
    }
    (v / n as f64).sqrt()
}

/// The number of standard errors we allow: 5σ, so a correct generator fails with
/// probability < 1e-6 per comparison (and the seeds are fixed, so the tests are
/// deterministic anyway).
pub const K_SIGMA: f64 = 5.0;

pub fn temp_path(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("swellcast-sea-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}
