use super::*;
use crate::config::SeaConfig;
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
    let mut l = vec![0.0; dim * dim];
    matrix::cholesky(&m, dim, 1e-300, &mut l).expect("T is positive definite");
    let quad = |c: &[f64]| {
        let mut w = vec![0.0; dim];
        for r in 0..dim {
            let mut v = c[r];
            for k in 0..r {
                v -= l[r * dim + k] * w[k];
            }
            w[r] = v / l[r * dim + r];
        }
        w.iter().map(|x| x * x).sum::<f64>()
    };
    [0, 1, 2].map(|k| tp.variance[k] - quad(&tp.rhs[k]))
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
    let own = prediction_limit_with_past(&one, 0, 1.0, Some(n)).unwrap();
    assert!(
        (joint.angle_rms - half.angle_rms).abs() <= 1e-6 * half.angle_rms,
        "joint {} vs half-noise limit {} (own {})",
        joint.angle_rms,
        half.angle_rms,
        own.angle_rms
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
        assert!(
            j.angle_rms <= own.angle_rms * (1.0 + 1e-9),
            "{}: joint {} above own {}",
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
