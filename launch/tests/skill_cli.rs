//! `swellcast skill` and the default model: CI regression tests on short fixed-seed seas.
//!
//! Each test runs the real binary on a simulated sea and fails when the direct model's
//! skill (RMSE / Wiener limit) or calibration (coverage of its 50 % and 95 % limits)
//! misses the issue's targets (docs/skill.md). The seas are short (10 minutes, scored
//! over the last 5) so the suite stays fast in --release.

use std::process::Command;

fn skill(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_swellcast"))
        .arg("skill")
        .args(args)
        .arg("--json")
        .output()
        .expect("run swellcast");
    assert!(
        out.status.success(),
        "swellcast skill failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON output")
}

fn rows<'a>(v: &'a serde_json::Value, model: &str) -> Vec<&'a serde_json::Value> {
    v.as_array()
        .expect("array")
        .iter()
        .filter(|r| r["model"] == model)
        .collect()
}

/// A steady sea of 600 s scored after 300 s (the skip covers the model's start: the short
/// bank from ~22 s, the long bank from ~126 s, and some learning after it).
fn steady(sea: &str, seed: &str, horizons: &str, channels: &str, model: &str) -> serde_json::Value {
    skill(&[
        "--sea",
        sea,
        "--duration",
        "600",
        "--skip",
        "300",
        "--seed",
        seed,
        "--horizon",
        horizons,
        "--channel",
        channels,
        "--model",
        model,
    ])
}

fn num(r: &serde_json::Value, key: &str, i: Option<usize>) -> f64 {
    match i {
        Some(i) => r[key][i].as_f64().unwrap_or(f64::NAN),
        None => r[key].as_f64().unwrap_or(f64::NAN),
    }
}

/// The issue's skill and calibration targets, for every direct row of a run.
/// Measured on these seeds (300 s scored after 300 s, so a ratio may fall below 1 by
/// sampling): angle/limit 0.95–1.078, rate/limit ≤ 1.104, acceleration/limit at
/// h ≥ 0.5 s ≤ 1.082, cov95 0.939–0.953, cov50 0.486–0.521. (The skip must cover the
/// ~110 s before the model is used and some learning after it.)
fn meets_targets(v: &serde_json::Value) {
    let (max_angle, max_rate, max_accel) = (1.15, 1.25, 1.5);
    let (cover95, cover50) = ((0.93, 0.97), (0.47, 0.53));
    let direct = rows(v, "direct");
    assert!(!direct.is_empty());
    for r in direct {
        let what = format!("{} at {} s", r["channel"], r["horizon_s"]);
        let (a, rt) = (num(r, "ratio", Some(0)), num(r, "ratio", Some(1)));
        assert!(a <= max_angle, "{what}: angle/limit {a} > {max_angle}");
        assert!(rt <= max_rate, "{what}: rate/limit {rt} > {max_rate}");
        let ac = num(r, "ratio", Some(2));
        if num(r, "horizon_s", None) >= 0.5 {
            assert!(ac <= max_accel, "{what}: accel/limit {ac} > {max_accel}");
        }
        let (c95, c50) = (num(r, "cover95", None), num(r, "cover50", None));
        assert!(
            (cover95.0..=cover95.1).contains(&c95),
            "{what}: cov95 {c95}"
        );
        assert!(
            (cover50.0..=cover50.1).contains(&c50),
            "{what}: cov50 {c50}"
        );
    }
}

#[test]
fn moderate_sea_direct_model_near_the_limit_and_calibrated() {
    let v = steady("moderate", "3", "0.5,1.0", "pitch,roll,def_bow", "all");
    meets_targets(&v);
    // The paper baseline is always in the table, and is much worse.
    for (d, p) in rows(&v, "direct").iter().zip(rows(&v, "paper")) {
        assert_eq!(d["channel"], p["channel"]);
        assert!(num(p, "ratio", Some(0)) > 2.0 * num(d, "ratio", Some(0)));
    }
}

#[test]
fn calm_sea_direct_model_near_the_limit_and_calibrated() {
    let v = steady("calm", "5", "0.25,1.0", "roll,def_mast", "direct");
    meets_targets(&v);
}

/// A heading against its own limit (the best linear predictor from its noisy increments,
/// drift included). Measured (seed 3): angle/limit 1.019/1.031, rate/limit 1.031/1.047 at
/// 0.5/1.0 s. The lower bound checks the limit is one: no predictor beats it beyond the
/// sampling error of a 300 s window.
#[test]
fn heading_near_its_increment_limit_and_calibrated() {
    let v = steady("moderate", "3", "0.5,1.0", "yaw", "direct");
    meets_targets(&v);
    for r in rows(&v, "direct") {
        let a = num(r, "ratio", Some(0));
        assert!(
            a >= 0.95,
            "yaw at {} s: angle/limit {a} below the limit",
            r["horizon_s"]
        );
    }
}

/// The sea's own Wiener predictor (`--model oracle`) scores its limit: the simulator's
/// samples, the limits (stationary, Gaussian and heading channels) and the harness's
/// scoring agree with one another — a check of the yardstick every other test uses.
/// Measured (seed 3, 300 s scored): angle/limit 0.944–0.989, rate 0.915–0.986,
/// acceleration 0.898–0.990, cov95 0.954–0.963, cov50 0.491–0.525; the bounds allow the
/// sampling error of a 300 s window and reject a wrong mean, weight or limit.
#[test]
fn the_seas_own_predictor_scores_its_limit() {
    let v = steady("moderate", "3", "0.5,1.0", "pitch,yaw,def_bow", "oracle");
    let oracle = rows(&v, "oracle");
    assert_eq!(oracle.len(), 6);
    for r in oracle {
        let what = format!("{} at {} s", r["channel"], r["horizon_s"]);
        for i in 0..3 {
            let q = num(r, "ratio", Some(i));
            assert!((0.85..=1.15).contains(&q), "{what}: ratio[{i}] {q}");
        }
        let (c95, c50) = (num(r, "cover95", None), num(r, "cover50", None));
        assert!((0.93..=0.97).contains(&c95), "{what}: cov95 {c95}");
        assert!((0.46..=0.54).contains(&c50), "{what}: cov50 {c50}");
    }
}

/// `swellcast skill` of a moderate → rough change (Hs 2.5 → 5 m, Tp 8 → 11 s) at
/// `change_at` s, scored on the 60–120 s after it (the issue's "within 1.2× in ≤ 60 s"):
/// the direct rows of `channels` as (channel, horizon, angle/limit, cov95).
fn adaptation(change_at: u32, seed: &str, channels: &str) -> Vec<(String, f64, f64, f64)> {
    let (at, duration) = (change_at.to_string(), (change_at + 120).to_string());
    let v = skill(&[
        "--sea",
        "moderate",
        "--change-to",
        "rough",
        "--change-at",
        &at,
        "--skip",
        "60",
        "--window",
        "60",
        "--duration",
        &duration,
        "--horizon",
        "0.5,1.0",
        "--channel",
        channels,
        "--model",
        "direct",
        "--seed",
        seed,
    ]);
    rows(&v, "direct")
        .into_iter()
        .map(|r| {
            (
                r["channel"].as_str().unwrap_or("?").to_string(),
                r["horizon_s"].as_f64().unwrap_or(f64::NAN),
                num(r, "ratio", Some(0)),
                num(r, "cover95", None),
            )
        })
        .collect()
}

/// Each adaptation row's angle/limit is below its channel's `bound`, and its 95 % limits
/// cover at least 90 % (they may be wide right after a change, never narrow).
fn assert_adapted(rows: &[(String, f64, f64, f64)], bound: impl Fn(&str) -> f64) {
    for (channel, h, a, c95) in rows {
        let bound = bound(channel);
        assert!(
            *a < bound,
            "{channel} at {h} s: angle/limit {a} (bound {bound})"
        );
        assert!(*c95 >= 0.9, "{channel} at {h} s: cov95 {c95}");
    }
}

/// Adaptation, seed 1, where the model's own detector sees the change. Measured
/// (0.5/1.0 s): pitch 1.06/1.12, roll 1.12/1.18, yaw 1.12/1.18, def_bow 1.03/1.04;
/// without the family bank 1.30/1.57, 1.46/1.80, 1.50/1.61 and 1.10/1.15, def_bow
/// without the bank's Gaussian members 1.14/1.20, yaw without the heading's bank
/// 1.46/1.49 and without its share of roll 1.16/1.24 — which these regression bounds
/// reject. The limits may be wide right after
/// a change (their 20 s memory still holds the first minute's errors), never narrow.
#[test]
fn change_of_sea_state_is_followed_within_a_minute() {
    let rows = adaptation(250, "1", "pitch,roll,yaw,def_bow");
    assert_eq!(rows.len(), 8);
    assert_adapted(&rows, |channel| match channel {
        "pitch" => 1.2,
        "roll" => 1.25,
        "yaw" => 1.22,
        _ => 1.12,
    });
}

/// Adaptation, seed 5: the model's 3 s/20 s detector misses the change on pitch and the
/// family bank's own detector (its errors against its fit's expected error) finds it.
/// Measured 1.03/1.05 (0.5/1.0 s); without that detector 1.28/1.55, which the bound
/// rejects.
#[test]
fn a_change_the_models_detector_misses_is_found_by_the_family_bank() {
    let rows = adaptation(250, "5", "pitch");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.32);
}

/// Adaptation, seed 1, change at 200 s, pitch: the old sea's long bank (the frozen
/// candidate) kept a Bates–Granger weight of 0.05–0.1 that its errors on the new sea
/// made expensive, the family bank waited ~4 s for live errors, and it projected onto
/// 50 s of φ only. Measured 0.99/1.02 (0.5/1.0 s); with only the frozen candidate's cut
/// 1.06/1.15, with the cut and the primed weighing 1.03/1.12, with none of the three
/// 1.10/1.28.
#[test]
fn the_old_seas_bank_gets_no_weight_in_the_new_sea() {
    let rows = adaptation(200, "1", "pitch");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.12);
}

/// Adaptation, seed 2, change at 200 s, roll: a level channel's first fit of the new sea
/// needs 40 s of it, and its record grows in 10 s stages (docs/skill.md, *Family bank*).
/// Measured 1.02/1.04 (0.5/1.0 s); with the first fit at 50 s and stages of 50, 75 and
/// 100 s 1.08/1.15, which the bound rejects.
#[test]
fn a_level_channels_first_fit_of_a_new_sea_needs_forty_seconds() {
    let rows = adaptation(200, "2", "roll");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.10);
}

/// Adaptation, seed 7 (one of the held-out seeds), change at 200 s, def_transverse: the
/// first fit of the run took a 17.8 s JONSWAP response for the 9 s Gaussian sea, and
/// refits that climbed from it stayed in its basin at weight ~0, so the change was never
/// detected. A refit after a rejected fit searches the whole grid. Measured 1.20/1.23
/// (0.5/1.0 s); climbing from rejected fits 1.27/1.33, which the bound rejects.
#[test]
fn a_rejected_fit_does_not_hold_the_refits_in_its_basin() {
    let rows = adaptation(200, "7", "def_transverse");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.27);
}

/// Adaptation, seed 1, change at 200 s, yaw: a single response shape with a sharp
/// resonance fitted the Gaussian wave part plus the roll's share, and the share was only
/// searched for it; the share is now searched for the best Gaussian shape too. Measured
/// 1.00/0.97 (0.5/1.0 s; 0.91/0.87 with the turn-rate prior and the finer record stages
/// since); without 1.13/1.16, which the bound rejects.
#[test]
fn a_headings_share_of_roll_is_searched_beside_a_gaussian_wave_part() {
    let rows = adaptation(200, "1", "yaw");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.08);
}

/// Adaptation, seed 12 (held out), change at 250 s, yaw: the first fits of the new sea,
/// on 50–70 s of record, estimated the turn rate alone; it now carries a prior from the
/// fits before (the ship's steering does not change with the sea). Measured 1.11/1.15
/// (0.5/1.0 s; 1.10/1.12 with the heading's finer record stages since); without the
/// prior 1.17/1.23, which the bound rejects.
#[test]
fn a_headings_turn_rate_is_kept_across_a_change_of_sea_state() {
    let rows = adaptation(250, "12", "yaw");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.19);
}

/// Adaptation, seed 30, change at 200 s, yaw: the first fits of the run (50 s records)
/// saw almost none of the turn rate's variance (1/300 of it), and the prior's centre, a
/// geometric mean then, stayed at a fraction of the truth long after the records showed
/// it, so the fits after the change were held at too quiet a turn rate. The centre is now
/// the arithmetic mean of the fits' σ_u² times `heading::DRIFT_VAR_BIAS`. Measured
/// 1.06/1.09 (0.5/1.0 s); with the geometric mean 1.18/1.28 and with the arithmetic mean
/// alone 1.10/1.15, which the bound rejects.
#[test]
fn a_headings_turn_rate_prior_is_not_held_down_by_quiet_records() {
    let rows = adaptation(200, "30", "yaw");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.14);
}

/// Adaptation, seed 44 (one of the held-out seeds 37–48), change at 250 s, roll: the 50 s
/// fit of the new sea took half its scale from a quiet spell, the next wave group read as
/// a second change to the family bank's detector, and the bank's record restarted, so the
/// scored minute was the short bank's. The detector now arms only once the record is as
/// long as the longest stage. Measured 1.08/1.15 (0.5/1.0 s); armed from the first fit
/// 1.40/1.73, which the bound rejects.
#[test]
fn the_family_banks_detector_waits_for_a_full_record() {
    let rows = adaptation(250, "44", "roll");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.25);
}

/// Adaptation, seed 9 (held out when it was first measured), change at 200 s, def_mast:
/// its sea changes only in scale, found 38 s late, and the first fits of the new sea took
/// a JONSWAP response (Tp 16 s) for the Gaussian sea. A level channel's fits now carry a
/// prior on their shape from the fits before (`family/shape_prior.rs`, capped at 3
/// nats). Measured 1.12/1.16 (0.5/1.0 s); without the prior 1.22/1.34, which the bound
/// rejects.
#[test]
fn a_level_channels_shape_is_kept_across_a_change_of_sea_state() {
    let rows = adaptation(200, "9", "def_mast");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.25);
}

/// Adaptation, seed 38 (held out when it was first measured), change at 200 s, def_bow:
/// the new sea's first 40 s were quiet, so the change was detected 47 s late and its
/// first fit came 92 s after it. Until then a level channel's bank now serves its last
/// fit rescaled to the newest 10 s's variance (the estimator's `RESCALE_S`). Measured
/// 1.05/1.07 (0.5/1.0 s); without the stand-in 1.14/1.22, which the bound rejects.
#[test]
fn a_level_channels_last_fit_stands_in_rescaled_until_the_first_fit() {
    let rows = adaptation(200, "38", "def_bow");
    assert_eq!(rows.len(), 2);
    assert_adapted(&rows, |_| 1.15);
}

#[test]
fn bad_arguments_are_input_errors() {
    for args in [
        &["skill", "--sea", "nonsense-sea"][..],
        &["skill", "--sea", "calm", "--model", "kalman"][..],
        &["skill", "--sea", "calm", "--horizon", "0.5,x"][..],
        &["skill", "--sea", "calm", "--channel", "mast"][..],
        &["skill", "--sea", "calm", "--duration=-1"][..],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_swellcast"))
            .args(args)
            .output()
            .expect("run swellcast");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
}

/// A reader that goes away (`swellcast skill … | head`) ends the command quietly: exit 0,
/// nothing on stderr (it panicked on the closed pipe before).
#[test]
fn a_closed_stdout_is_not_a_panic() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_swellcast"))
        .args([
            "skill",
            "--sea",
            "calm",
            "--duration",
            "70",
            "--skip",
            "60",
            "--channel",
            "roll",
            "--model",
            "direct",
            "--json",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run swellcast");
    // Close the reading end before the command writes anything.
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait for swellcast");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "stderr: {err}");
    assert!(!err.contains("panicked"), "stderr: {err}");
}

/// A roll and a heading whose wave part holds 0.1 of the roll's latent, its course near
/// north so that it crosses 360°.
const MIXED: &str = r#"
dt = 0.05
mixing = [[1.0, 0.0], [0.1, 1.0]]
[[channel]]
name = "roll"
correlation = { kind = "gauss-cos", sigma = 2.0, alpha = 0.05, period = 6.0 }
noise_sd = 0.003
[[channel]]
name = "yaw"
correlation = { kind = "gauss-cos", sigma = 0.2, alpha = 0.05, period = 8.0 }
noise_sd = 0.005
[channel.heading]
course = 359.5
drift = { kind = "gauss-cos", sigma = 0.05, alpha = 0.01 }
"#;

/// `--model joint-oracle` runs the sea's joint Wiener predictor on every channel's
/// samples: over 300 s its error is its joint limit (`swellcast simulate --joint`, within
/// the window's luck), and on the heading it beats the channel's own oracle by the share
/// of roll that the roll's samples reveal.
#[test]
fn the_joint_oracle_scores_the_joint_limit() {
    let d = std::env::temp_dir().join(format!("swellcast-skill-joint-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let sea = d.join("mixed.toml");
    std::fs::write(&sea, MIXED).unwrap();
    let sea = sea.to_str().unwrap();
    let limits = d.join("limits.json");
    let st = Command::new(env!("CARGO_BIN_EXE_swellcast"))
        .args([
            "simulate",
            "--sea",
            sea,
            "--duration",
            "1",
            "--horizon",
            "0.5,1.0",
            "--joint",
        ])
        .args(["--output", d.join("s.csv").to_str().unwrap()])
        .args(["--limits", limits.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let lim: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&limits).unwrap()).unwrap();
    let joint_limit = |ch: &str, h: f64| {
        lim["limits"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["channel"] == ch && e["limit"]["horizon_s"].as_f64() == Some(h))
            .map(|e| e["joint"]["angle_rms"].as_f64().unwrap())
            .unwrap()
    };
    let v = steady(sea, "3", "0.5,1.0", "roll,yaw", "oracle,joint-oracle");
    let joint = rows(&v, "joint-oracle");
    let own = rows(&v, "oracle");
    assert_eq!(joint.len(), 4);
    for (j, o) in joint.iter().zip(&own) {
        let (ch, h) = (
            j["channel"].as_str().unwrap(),
            j["horizon_s"].as_f64().unwrap(),
        );
        let what = format!("{ch} at {h} s");
        let q = num(j, "rmse", Some(0)) / joint_limit(ch, h);
        assert!(
            (0.85..=1.15).contains(&q),
            "{what}: joint oracle over joint limit {q}"
        );
        let c95 = num(j, "cover95", None);
        assert!((0.93..=0.97).contains(&c95), "{what}: cov95 {c95}");
        let gain = num(j, "rmse", Some(0)) / num(o, "rmse", Some(0));
        if ch == "yaw" {
            assert!(gain < 0.9, "{what}: joint oracle over own oracle {gain}");
        } else {
            assert!(
                (0.97..=1.01).contains(&gain),
                "{what}: joint oracle over own oracle {gain}"
            );
        }
    }
}

/// The carry of the pipeline's default config (launch/config/simulator.toml): the gains
/// `swellcast fit --carry` found on an hour of the moderate preset with another seed.
fn shipped_carry() -> String {
    let cfg = include_str!("../config/simulator.toml");
    let line = cfg
        .lines()
        .find(|l| l.starts_with("carry = "))
        .expect("the default config carries channels");
    line.trim_start_matches("carry = ")
        .trim_matches('"')
        .to_string()
}

/// Carried channels (`--carry`, the default config's gains) on a sea they were not fitted
/// on (seed 1; they were fitted on seed 1001): every row meets the targets against the own
/// limit and against the joint limit, and the carried yaw and deformations are well below
/// their uncarried errors. Measured (300 s scored): angle over the joint limit 0.995–1.042
/// at 0.5/1.0 s; over the uncarried model's error yaw 0.863/0.836, def_transverse
/// 0.955/0.932, def_mast 0.932/0.917. (Seed 3's window has def_mast's cov50 at 0.536,
/// the uncarried model's 0.516; at 900 s 0.509.)
#[test]
fn carried_channels_are_near_the_joint_limit_and_calibrated() {
    let carry = shipped_carry();
    let chans = "pitch,yaw,def_transverse,def_mast";
    let common = [
        "--sea",
        "moderate",
        "--duration",
        "600",
        "--skip",
        "300",
        "--seed",
        "1",
        "--horizon",
        "0.5,1.0",
        "--channel",
        chans,
        "--model",
        "direct",
    ];
    let mut args = common.to_vec();
    args.extend(["--carry", carry.as_str(), "--joint-limit"]);
    let carried = skill(&args);
    meets_targets(&carried);
    let plain = skill(&common);
    for (c, p) in rows(&carried, "direct").iter().zip(rows(&plain, "direct")) {
        let what = format!("{} at {} s", c["channel"], c["horizon_s"]);
        let j = num(c, "joint_ratio", Some(0));
        assert!(j <= 1.15, "{what}: angle/joint limit {j}");
        assert!(j >= 0.9, "{what}: below the joint limit: {j}");
        let gain = num(c, "rmse", Some(0)) / num(p, "rmse", Some(0));
        if c["channel"] == "pitch" {
            assert_eq!(gain, 1.0, "{what}: an uncarried channel is the same model");
        } else {
            let most = if c["channel"] == "yaw" { 0.92 } else { 0.98 };
            assert!(gain < most, "{what}: carried over plain {gain}");
        }
    }
}
