use super::*;
use crate::config::SeaConfig;
use crate::correlation::DERIVATIVES;
use crate::limit::prediction_limit_with_past;
use crate::limit_increments::heading_prediction_limit_with_past;
use crate::matrix;

fn rough() -> SeaConfig {
    SeaConfig::preset("rough").expect("the rough preset parses")
}

fn target(channel: usize, horizon_s: f64) -> JointTarget {
    JointTarget { channel, horizon_s }
}

/// Var Z − cᵀ T⁻¹ c by a dense Cholesky solve of the block Toeplitz matrix T of the past
/// (Y_{K−i}, i = 0..n−1): block (i, j) is Cov(Y_{K−i}, Y_{K−j}) = Γ(j − i), and
/// Γ(−s) = Γ(s)ᵀ. Independent of the recursion; shares only the covariances.
fn dense_mse(cfg: &SeaConfig, t: JointTarget, n: usize) -> [f64; 3] {
    let (l, dim, tp) = dense_system(cfg, t, n);
    [0, 1, 2].map(|k| tp.variance[k] - quadratic_form(&l, dim, &tp.rhs[k]))
}

/// The Cholesky factor of the dense T, its dimension and the target's problem.
fn dense_system(cfg: &SeaConfig, t: JointTarget, n: usize) -> (Vec<f64>, usize, TargetProblem) {
    let p = cfg.channels.len();
    let lags = LatentTables::new(cfg, 0.0, n + 1);
    let at_h = LatentTables::new(cfg, t.horizon_s, n + 1);
    let blocks = Blocks::build(cfg, &lags, n).unwrap();
    let tp = TargetProblem::build(cfg, &blocks, &lags, &at_h, t, n).unwrap();
    let dim = n * p;
    let g = |s: usize, a: usize, b: usize| blocks.gamma[(s * p + a) * p + b];
    let mut m = vec![0.0; dim * dim];
    for i in 0..n {
        for j in 0..n {
            for a in 0..p {
                for b in 0..p {
                    m[(i * p + a) * dim + j * p + b] = if j >= i {
                        g(j - i, a, b)
                    } else {
                        g(i - j, b, a)
                    };
                }
            }
        }
    }
    (cholesky(&m, dim), dim, tp)
}

/// T⁻¹ c by forward and back substitution.
fn dense_solve(l: &[f64], dim: usize, c: &[f64]) -> Vec<f64> {
    let mut w = vec![0.0; dim];
    for r in 0..dim {
        let v: f64 = c[r] - (0..r).map(|k| l[r * dim + k] * w[k]).sum::<f64>();
        w[r] = v / l[r * dim + r];
    }
    let mut x = vec![0.0; dim];
    for r in (0..dim).rev() {
        let v: f64 = w[r] - (r + 1..dim).map(|k| l[k * dim + r] * x[k]).sum::<f64>();
        x[r] = v / l[r * dim + r];
    }
    x
}

#[test]
fn the_predictors_weights_are_the_dense_solution() {
    // The weights the recursion accumulates (for JointWienerPredictor) against T⁻¹c, in
    // the channels' own units (the recursion works standardised).
    let cfg = SeaConfig::from_toml_str(FOUR, std::path::Path::new(".")).unwrap();
    let n = 30;
    for c in 0..4 {
        let t = target(c, 0.5);
        let (_, w) = joint_limits_and_weights(&cfg, &[t], n).unwrap().remove(0);
        let (l, dim, tp) = dense_system(&cfg, t, n);
        for (m, (wm, rhs)) in w.iter().zip(&tp.rhs).enumerate() {
            let want = dense_solve(&l, dim, rhs);
            let scale = want.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for (i, (got, want)) in wm.iter().zip(&want).enumerate() {
                assert!(
                    (got - want).abs() <= 1e-6 * scale,
                    "{} derivative {m}, weight {i}: {got} vs dense {want}",
                    cfg.channels[c].name
                );
            }
        }
    }
}

/// The lower Cholesky factor of a dense positive definite `dim` × `dim` matrix.
fn cholesky(m: &[f64], dim: usize) -> Vec<f64> {
    let mut l = vec![0.0; dim * dim];
    matrix::cholesky(m, dim, 1e-300, &mut l).expect("T is positive definite");
    l
}

/// cᵀ T⁻¹ c = |L⁻¹ c|² for T = L Lᵀ.
fn quadratic_form(l: &[f64], dim: usize, c: &[f64]) -> f64 {
    let mut w = vec![0.0; dim];
    for r in 0..dim {
        let mut v = c[r];
        for k in 0..r {
            v -= l[r * dim + k] * w[k];
        }
        w[r] = v / l[r * dim + r];
    }
    w.iter().map(|x| x * x).sum()
}

#[test]
fn the_recursion_agrees_with_a_dense_solve() {
    // Every kind of block (level–level, heading–level both ways, a heading's own) and of
    // right-hand side (a level target, a heading target) on the rough preset.
    let cfg = rough();
    let n = 30;
    for (c, h) in [(4, 0.5), (5, 1.0), (2, 0.5), (2, 1.0), (1, 0.25)] {
        let joint = joint_prediction_limits(&cfg, &[target(c, h)], Some(n)).unwrap()[0];
        let dense = dense_mse(&cfg, target(c, h), n);
        let got = [joint.angle_rms, joint.rate_rms, joint.accel_rms];
        for k in 0..3 {
            let want = dense[k].max(0.0).sqrt();
            assert!(
                (got[k] - want).abs() <= 1e-7 * want,
                "channel {c} at {h} s, derivative {k}: recursion {} vs dense {want}",
                got[k]
            );
        }
    }
}

#[test]
fn independent_channels_give_the_univariate_limits() {
    // With the identity mixing no channel holds another's latent: the other pasts are
    // independent of the target, and the joint limit must be the channel's own.
    let mut cfg = rough();
    let p = cfg.channels.len();
    cfg.mixing = (0..p)
        .map(|i| (0..p).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    let n = 400;
    let targets: Vec<JointTarget> = (0..p).map(|c| target(c, 0.5)).collect();
    let joint = joint_prediction_limits(&cfg, &targets, Some(n)).unwrap();
    for (c, j) in joint.iter().enumerate() {
        let own = if cfg.channels[c].heading.is_some() {
            heading_prediction_limit_with_past(&cfg, c, 0.5, Some(n)).unwrap()
        } else {
            prediction_limit_with_past(&cfg, c, 0.5, Some(n)).unwrap()
        };
        for (got, want) in [
            (j.angle_rms, own.angle_rms),
            (j.rate_rms, own.rate_rms),
            (j.accel_rms, own.accel_rms),
        ] {
            assert!(
                (got - want).abs() <= 1e-6 * want,
                "{}: joint {got} vs own {want}",
                cfg.channels[c].name
            );
        }
    }
}

/// Two channels: `a` (level or heading) and `b`, each measuring latent 0 alone, white
/// noise of the same standard deviation, no quantisation.
fn two_sensors(heading: bool, noise_sd: f64) -> SeaConfig {
    let head = if heading {
        "[channel.heading]\ncourse = 45.0\ndrift = { kind = \"gauss-cos\", sigma = 1e-6, alpha = 0.002 }\n"
    } else {
        ""
    };
    let toml = format!(
        "dt = 0.05\nmixing = [[1.0, 0.0], [1.0, 0.0]]\n\
         [[channel]]\nname = \"a\"\ncorrelation = {{ kind = \"gauss-cos\", sigma = 0.6, alpha = 0.02, period = 8.0 }}\nnoise_sd = {noise_sd}\n{head}\
         [[channel]]\nname = \"b\"\ncorrelation = {{ kind = \"gauss-cos\", sigma = 0.1, alpha = 0.05 }}\nnoise_sd = {noise_sd}\n"
    );
    SeaConfig::from_toml_str(&toml, std::path::Path::new(".")).expect("the test sea parses")
}

#[test]
fn two_sensors_of_one_latent_halve_its_noise() {
    // Their mean is a sufficient statistic (their difference is pure noise, independent
    // of the signal and of the mean), so the joint limit of `a` is the limit of one sensor
    // with half the noise variance. This checks the cross blocks' formulas, which the
    // dense solve shares with the recursion.
    let sd = 0.02;
    let n = 400;
    let joint =
        joint_prediction_limits(&two_sensors(false, sd), &[target(0, 1.0)], Some(n)).unwrap()[0];
    let mut one = two_sensors(false, sd / 2f64.sqrt());
    one.mixing = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
    let half = prediction_limit_with_past(&one, 0, 1.0, Some(n)).unwrap();
    assert!(
        (joint.angle_rms - half.angle_rms).abs() <= 1e-6 * half.angle_rms,
        "joint {} vs half-noise limit {}",
        joint.angle_rms,
        half.angle_rms
    );
    assert!((joint.rate_rms - half.rate_rms).abs() <= 1e-6 * half.rate_rms);
}

#[test]
fn a_heading_with_a_level_sensor_of_its_wave_part() {
    // The heading–level blocks: a heading whose turn rate all but vanishes and a level
    // channel measuring its wave part. Their joint limit is the half-noise stationary
    // limit but for the heading's unknown course (one degree of freedom of n), and it must
    // be well below the heading's own.
    let sd = 0.02;
    let n = 400;
    let cfg = two_sensors(true, sd);
    let joint = joint_prediction_limits(&cfg, &[target(0, 1.0)], Some(n)).unwrap()[0];
    let own = heading_prediction_limit_with_past(&cfg, 0, 1.0, Some(n)).unwrap();
    let mut one = two_sensors(false, sd / 2f64.sqrt());
    one.mixing = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
    let half = prediction_limit_with_past(&one, 0, 1.0, Some(n)).unwrap();
    let ratio = joint.angle_rms / half.angle_rms;
    assert!(
        (ratio - 1.0).abs() < 0.01,
        "joint {} vs half-noise {} (own {}): ratio {ratio}",
        joint.angle_rms,
        half.angle_rms,
        own.angle_rms
    );
    assert!(joint.angle_rms < 0.9 * own.angle_rms);
}

#[test]
fn the_joint_limit_is_never_above_the_channels_own() {
    let cfg = rough();
    let n = 400;
    let targets: Vec<JointTarget> = (0..cfg.channels.len()).map(|c| target(c, 1.0)).collect();
    let joint = joint_prediction_limits(&cfg, &targets, Some(n)).unwrap();
    for (c, j) in joint.iter().enumerate() {
        let own = if cfg.channels[c].heading.is_some() {
            heading_prediction_limit_with_past(&cfg, c, 1.0, Some(n)).unwrap()
        } else {
            prediction_limit_with_past(&cfg, c, 1.0, Some(n)).unwrap()
        };
        // and not absurdly below it: the neighbours hold at most a share of each channel
        // (the yaw's and the deformations' 0.86-0.98 at the full past)
        assert!(
            j.angle_rms <= own.angle_rms * (1.0 + 1e-9) && j.angle_rms >= 0.8 * own.angle_rms,
            "{}: joint {} against own {}",
            cfg.channels[c].name,
            j.angle_rms,
            own.angle_rms
        );
    }
}

#[test]
fn cross_groups_are_refused_with_a_clear_error() {
    let mut cfg = rough();
    cfg.cross.push(crate::cross::CrossSpec {
        channels: vec![0, 1],
        gamma: vec![1.0, 0.0, 0.0, 1.0],
        lag: None,
    });
    let err = joint_prediction_limits(&cfg, &[target(0, 1.0)], Some(10)).unwrap_err();
    assert!(err.to_string().contains("[[cross]]"), "{err}");
}

/// Two headings and two level channels, every pair mixed.
const FOUR: &str = r#"
dt = 0.05
mixing = [[1.0, 0.3, 0.0, 0.0], [0.2, 1.0, 0.4, 0.0], [0.5, 0.0, 1.0, 0.1], [0.0, 0.0, 0.3, 1.0]]
[[channel]]
name = "h1"
correlation = { kind = "gauss-cos", sigma = 0.6, alpha = 0.02, period = 8.0 }
noise_sd = 0.02
[channel.heading]
course = 45.0
drift = { kind = "gauss-cos", sigma = 1e-6, alpha = 0.002 }
[[channel]]
name = "lv"
correlation = { kind = "gauss-cos", sigma = 0.5, alpha = 0.05, period = 6.0 }
noise_sd = 0.01
[[channel]]
name = "h2"
correlation = { kind = "gauss-cos", sigma = 0.3, alpha = 0.04, period = 7.0 }
noise_sd = 0.015
[channel.heading]
course = 100.0
drift = { kind = "gauss-cos", sigma = 1e-6, alpha = 0.002 }
[[channel]]
name = "lv2"
correlation = { kind = "gauss-cos", sigma = 0.2, alpha = 0.03 }
noise_sd = 0.01
"#;

/// An oracle that shares nothing with the code under test but the latents' lag tables:
/// the dense covariance of the raw samples y_a(K − i), i = 0..n (the turn rates, 10⁻⁶
/// deg/s, neglected), a matrix A that forms each heading's increments, T = A C Aᵀ, and
/// the targets' covariances with the raw samples mapped by A. Var Z − cᵀT⁻¹c per
/// derivative, for the past n.
fn raw_sample_oracle(cfg: &SeaConfig, c: usize, h: f64, n: usize) -> [f64; 3] {
    let p = cfg.channels.len();
    let dt = cfg.dt;
    let table = |offset: f64| -> Vec<Vec<[f64; DERIVATIVES]>> {
        cfg.channels
            .iter()
            .map(|ch| ch.correlation.lag_table(offset, dt, n + 3))
            .collect()
    };
    let (lat0, lath) = (table(0.0), table(h));
    let s = |a: usize, b: usize, k: i64, m: usize| -> f64 {
        (0..p)
            .map(|l| cfg.mixing[a][l] * cfg.mixing[b][l] * lat0[l][k.unsigned_abs() as usize][m])
            .sum()
    };
    let sh = |a: usize, b: usize, i: usize, m: usize| -> f64 {
        (0..p)
            .map(|l| cfg.mixing[a][l] * cfg.mixing[b][l] * lath[l][i][m])
            .sum()
    };
    let noise = |a: usize| {
        let ch = &cfg.channels[a];
        ch.noise_sd * ch.noise_sd + ch.quantum * ch.quantum / 12.0
    };
    let head = |a: usize| cfg.channels[a].heading.is_some();
    let dr = (n + 1) * p;
    let mut raw = vec![0.0; dr * dr];
    for i in 0..=n {
        for a in 0..p {
            for j in 0..=n {
                for b in 0..p {
                    let mut v = s(a, b, j as i64 - i as i64, 0);
                    if i == j && a == b {
                        v += noise(a);
                    }
                    raw[(i * p + a) * dr + j * p + b] = v;
                }
            }
        }
    }
    let dy = n * p;
    let mut am = vec![0.0; dy * dr];
    for j in 0..n {
        for a in 0..p {
            am[(j * p + a) * dr + j * p + a] = 1.0;
            if head(a) {
                am[(j * p + a) * dr + (j + 1) * p + a] = -1.0;
            }
        }
    }
    let mut ac = vec![0.0; dy * dr];
    for r in 0..dy {
        for k in 0..dr {
            let x = am[r * dr + k];
            if x != 0.0 {
                for col in 0..dr {
                    ac[r * dr + col] += x * raw[k * dr + col];
                }
            }
        }
    }
    let mut t = vec![0.0; dy * dy];
    for r in 0..dy {
        for col in 0..dy {
            t[r * dy + col] = (0..dr).map(|k| ac[r * dr + k] * am[col * dr + k]).sum();
        }
    }
    let l = cholesky(&t, dy);
    let var = [
        if head(c) {
            2.0 * s(c, c, 0, 0) - 2.0 * sh(c, c, 0, 0) + noise(c)
        } else {
            s(c, c, 0, 0)
        },
        -s(c, c, 0, 2),
        s(c, c, 0, 4),
    ];
    [0, 1, 2].map(|m| {
        let mut cr = vec![0.0; dr];
        for i in 0..=n {
            for b in 0..p {
                let mut v = sh(c, b, i, m);
                // a heading's angle target is z(t+h) − y_K
                if head(c) && m == 0 {
                    v -= s(c, b, i as i64, 0);
                    if b == c && i == 0 {
                        v -= noise(c);
                    }
                }
                cr[i * p + b] = v;
            }
        }
        let cy: Vec<f64> = (0..dy)
            .map(|r| (0..dr).map(|k| am[r * dr + k] * cr[k]).sum())
            .collect();
        var[m] - quadratic_form(&l, dy, &cy)
    })
}

#[test]
fn the_joint_limit_agrees_with_a_raw_sample_oracle_on_two_headings() {
    // Every block kind, heading–heading included, every target kind, a horizon between
    // samples, and the newest half of the past (the oracle run on n/2).
    let cfg = SeaConfig::from_toml_str(FOUR, std::path::Path::new(".")).unwrap();
    let n = 40;
    for c in 0..4 {
        for h in [0.0, 0.37, 1.0] {
            let j = joint_prediction_limits(&cfg, &[target(c, h)], Some(n)).unwrap()[0];
            let full = raw_sample_oracle(&cfg, c, h, n);
            let got = [j.angle_rms, j.rate_rms, j.accel_rms];
            for k in 0..3 {
                let want = full[k].max(0.0).sqrt();
                assert!(
                    (got[k] - want).abs() <= 1e-6 * want,
                    "{} at {h} s, derivative {k}: {} vs oracle {want}",
                    cfg.channels[c].name,
                    got[k]
                );
            }
            let half = raw_sample_oracle(&cfg, c, h, n / 2)[0].max(0.0).sqrt();
            assert!(
                (j.angle_rms_half_past - half).abs() <= 1e-6 * half,
                "{} at {h} s, half past: {} vs oracle {half}",
                cfg.channels[c].name,
                j.angle_rms_half_past
            );
        }
    }
}

#[test]
fn noise_free_channels_get_the_diagonal_correction() {
    // Smooth noise-free channels make Γ numerically singular; the own limits then add
    // the smallest diagonal correction that works, and so does the joint one.
    let mut cfg = rough();
    for ch in cfg.channels.iter_mut() {
        ch.noise_sd = 0.0;
        ch.quantum = 0.0;
    }
    let j = joint_prediction_limits(&cfg, &[target(3, 0.5)], Some(60)).unwrap()[0];
    assert!(j.correction > 0.0 && j.correction <= 1e-4, "{j:?}");
    assert!(j.angle_rms.is_finite() && j.angle_rms >= 0.0, "{j:?}");
}
