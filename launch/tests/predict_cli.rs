//! `swellcast predict` end to end: the output contract, agreement with the library bit for
//! bit, and every kind of bad input (exit 2, one-line located error, no output file).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use swellcast_model::{ChannelModel, ModelSpec};

const DT: f64 = 0.05;

fn dir(test: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("predict_cli_{test}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn swellcast(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swellcast"))
        .args(args)
        .output()
        .expect("run swellcast")
}

fn roll(k: usize) -> f64 {
    let t = k as f64 * DT;
    5.0 * (t * 0.8).sin() + 1.5 * (t * 1.3 + 0.5).sin()
}

fn heading(k: usize) -> f64 {
    (355.0 + 2.0 * k as f64 * DT + (k as f64 * DT).sin()).rem_euclid(360.0)
}

/// `t,roll,heading` for `n` samples, values printed in shortest round-trip form.
fn write_input(path: &Path, n: usize) {
    let mut s = String::from("t,roll,heading\n");
    for k in 0..n {
        s += &format!("{},{},{}\n", k as f64 * DT, roll(k), heading(k));
    }
    std::fs::write(path, s).unwrap();
}

fn run_predict(input: &Path, output: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "predict",
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ];
    if !extra.contains(&"--horizon") {
        args.extend_from_slice(&["--horizon", "0.25,1.0,0.5"]);
    }
    args.extend_from_slice(extra);
    swellcast(&args)
}

#[test]
fn output_follows_the_contract_and_equals_the_library() {
    let d = dir("contract");
    let (input, output) = (d.join("in.csv"), d.join("out.csv"));
    let n = 1200;
    write_input(&input, n);
    let r = run_predict(&input, &output, &["--model", "paper"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&output).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,channel,horizon,angle,rate,accel,lo95,hi95,lo50,hi50,reliable_s")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();

    // The same computation through the library: rows from the end of warm-up on, ordered
    // by t, then channel (input order), then horizon (given order), numbers bit-exact.
    let horizons = [0.25, 1.0, 0.5];
    let mut models = [
        ChannelModel::new(&ModelSpec::paper(DT, false), &horizons).unwrap(),
        ChannelModel::new(&ModelSpec::paper(DT, true), &horizons).unwrap(),
    ];
    let mut expected = Vec::new();
    let mut first_t = None;
    for k in 0..n {
        let t = k as f64 * DT;
        for (c, (model, name)) in models.iter_mut().zip(["roll", "heading"]).enumerate() {
            let z = if c == 0 { roll(k) } else { heading(k) };
            let preds = model.step(z).to_vec();
            if model.is_warm() {
                first_t.get_or_insert(t);
                let reliable = swellcast_model::reliable_horizon_s(&preds, 0.05);
                for p in preds {
                    expected.push((t, name, p, reliable));
                }
            }
        }
    }
    let first_t = first_t.unwrap();
    assert!(first_t <= 30.0, "warm-up ends at {first_t} s");
    assert_eq!(rows.len(), expected.len());
    assert_eq!(rows.len(), (n - (first_t / DT).round() as usize) * 2 * 3);
    let mut reliable_seen = 0;
    for (row, (t, name, p, reliable)) in rows.iter().zip(&expected) {
        let num = |i: usize| row[i].parse::<f64>().unwrap();
        assert_eq!(row.len(), 11);
        assert_eq!(num(10), *reliable, "reliability horizon, row {row:?}");
        reliable_seen += usize::from(*reliable > 0.0);
        assert_eq!((num(0), row[1], num(2)), (*t, *name, p.horizon_s));
        let got = [num(3), num(4), num(5), num(6), num(7), num(8), num(9)];
        let want = [p.angle, p.rate, p.accel, p.lo95, p.hi95, p.lo50, p.hi50];
        assert_eq!(got, want, "row {row:?}");
        if *name == "heading" {
            assert!((0.0..360.0).contains(&got[0]));
        }
    }
    assert!(reliable_seen > 0, "some rows are reliable at 0.05°");
    // And the predictions are predictions: the 0.25 s roll forecast tracks the truth.
    let mut se = 0.0;
    let mut count = 0;
    for (t, name, p, _) in &expected {
        let k = (t / DT).round() as usize + 5;
        if *name == "roll" && p.horizon_s == 0.25 && k < n {
            se += (p.angle - roll(k)).powi(2);
            count += 1;
        }
    }
    let rms = (se / count as f64).sqrt();
    assert!(rms < 0.05, "0.25 s roll RMS error {rms}°");
}

#[test]
fn options_change_the_model() {
    let d = dir("options");
    let input = d.join("in.csv");
    write_input(&input, 700);
    let (a, b) = (d.join("a.csv"), d.join("b.csv"));
    assert!(run_predict(&input, &a, &["--model", "paper"])
        .status
        .success());
    let r = run_predict(
        &input,
        &b,
        &[
            "--model",
            "paper",
            "--diff",
            "2",
            "--ar-order",
            "8",
            "--ma-order",
            "3",
            "--forgetting",
            "0.999",
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (ta, tb) = (
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap(),
    );
    assert_eq!(ta.lines().count(), tb.lines().count());
    assert_ne!(ta, tb);
}

/// Runs predict on `content` and checks the bad-input contract; returns stderr.
fn expect_input_error(test: &str, content: &str, extra: &[&str], needle: &str) -> String {
    let d = dir(test);
    let (input, output) = (d.join("in.csv"), d.join("out.csv"));
    std::fs::write(&input, content).unwrap();
    let r = run_predict(&input, &output, extra);
    let err = String::from_utf8_lossy(&r.stderr).to_string();
    assert_eq!(r.status.code(), Some(2), "{test}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{test}: not one line: {err}"
    );
    assert!(err.contains(needle), "{test}: `{needle}` not in {err}");
    assert!(!output.exists(), "{test}: partial output left behind");
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n != "in.csv")
        .collect();
    assert!(leftovers.is_empty(), "{test}: left {leftovers:?}");
    err
}

/// A valid file of `n` rows with line `bad_line` (1-based, header = 1) replaced.
fn with_bad_line(n: usize, bad_line: usize, replacement: &str) -> String {
    let mut s = String::from("t,roll\n");
    for k in 0..n {
        if k + 2 == bad_line {
            s += replacement;
            s.push('\n');
        } else {
            s += &format!("{},{}\n", k as f64 * DT, roll(k));
        }
    }
    s
}

#[test]
fn bad_files_name_file_and_line_exit_2_and_write_nothing() {
    // Errors late in the file (line 900, after output rows would have been written)
    // prove that no partial output survives.
    let cases = [
        (
            "missing_header",
            "0,1.0\n0.05,1.1\n".to_string(),
            "in.csv:1:",
        ),
        ("empty_file", String::new(), "in.csv:1:"),
        (
            "non_numeric",
            with_bad_line(1000, 900, "44.9,abc"),
            "in.csv:900:",
        ),
        (
            "empty_field",
            with_bad_line(1000, 900, "44.9,"),
            "in.csv:900:",
        ),
        ("nan", with_bad_line(1000, 900, "44.9,NaN"), "in.csv:900:"),
        ("inf", with_bad_line(1000, 900, "44.9,inf"), "in.csv:900:"),
        (
            "time_not_increasing",
            with_bad_line(1000, 900, "10.0,1.0"),
            "in.csv:900:",
        ),
        (
            "irregular",
            with_bad_line(1000, 900, "44.93,1.0"),
            "in.csv:900:",
        ),
        (
            "field_count",
            with_bad_line(1000, 900, "44.9,1.0,2.0"),
            "in.csv:900:",
        ),
        ("one_row", "t,roll\n0,1.0\n".to_string(), "in.csv"),
    ];
    for (name, content, needle) in cases {
        expect_input_error(name, &content, &[], needle);
    }
}

/// `--carry`: the carried heading's rows are its residual's prediction plus the gain ×
/// the roll's, as `ShipModel` computes them (bit for bit); the roll's rows are the
/// uncarried model's; and the carried heading, which holds 0.3 × the roll, is predicted
/// better than without the carry.
#[test]
fn a_carried_channel_is_predicted_with_its_carrier() {
    let d = dir("carry");
    let (input, plain, carried) = (d.join("in.csv"), d.join("plain.csv"), d.join("carried.csv"));
    let n = 4000;
    let mut s = String::from("t,roll,heading\n");
    for k in 0..n {
        let h = (heading(k) + 0.3 * roll(k)).rem_euclid(360.0);
        s += &format!("{},{},{}\n", k as f64 * DT, roll(k), h);
    }
    std::fs::write(&input, s).unwrap();
    let horizon = ["--horizon", "1.0"];
    let r = run_predict(&input, &plain, &horizon);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let mut extra = horizon.to_vec();
    extra.extend(["--carry", "heading=roll:0.3"]);
    let r = run_predict(&input, &carried, &extra);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let read = |p: &Path| -> Vec<(f64, String, f64)> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (
                    f[0].parse().unwrap(),
                    f[1].to_string(),
                    f[3].parse().unwrap(),
                )
            })
            .collect()
    };
    let (p, c) = (read(&plain), read(&carried));
    let roll_rows = |v: &[(f64, String, f64)]| -> Vec<(f64, f64)> {
        v.iter()
            .filter(|r| r.1 == "roll")
            .map(|r| (r.0, r.2))
            .collect()
    };
    assert_eq!(roll_rows(&p), roll_rows(&c), "the carrier is not changed");
    // The library's ShipModel with the same carry, bit for bit.
    let names = vec!["roll".to_string(), "heading".to_string()];
    let carry = swellcast_model::carry::CarrySet::parse("heading=roll:0.3", &names, &[false, true])
        .unwrap();
    let specs = [
        ModelSpec::for_kind(swellcast_model::ModelKind::Direct, DT, false),
        ModelSpec::for_kind(swellcast_model::ModelKind::Direct, DT, true),
    ];
    let mut ship = swellcast_model::ShipModel::new(&specs, &[1.0], carry).unwrap();
    let mut want = Vec::new();
    let (mut se_p, mut se_c, mut m) = (0.0, 0.0, 0);
    for k in 0..n {
        let h = (heading(k) + 0.3 * roll(k)).rem_euclid(360.0);
        ship.step(&[roll(k), h]);
        if ship.is_warm(1) {
            want.push((k as f64 * DT, ship.predictions(1)[0].angle));
        }
    }
    let heading_rows: Vec<(f64, f64)> = c
        .iter()
        .filter(|r| r.1 == "heading")
        .map(|r| (r.0, r.2))
        .collect();
    assert_eq!(heading_rows.len(), want.len());
    for (got, w) in heading_rows.iter().zip(&want) {
        assert_eq!(got.0, w.0);
        assert_eq!(format!("{}", got.1), format!("{}", w.1), "at t {}", w.0);
    }
    // Scored over the last 2000 samples at 1.0 s (20 samples ahead).
    let truth = |t: f64| {
        let k = (t / DT).round() as usize + 20;
        (k < n).then(|| (heading(k) + 0.3 * roll(k)).rem_euclid(360.0))
    };
    let err = |a: f64, b: f64| ((a - b + 540.0).rem_euclid(360.0) - 180.0).powi(2);
    let plain_heading: std::collections::HashMap<u64, f64> = p
        .iter()
        .filter(|r| r.1 == "heading")
        .map(|r| ((r.0 / DT).round() as u64, r.2))
        .collect();
    for (t, a) in heading_rows
        .iter()
        .filter(|r| r.0 >= (n - 2000) as f64 * DT)
    {
        if let (Some(y), Some(b)) = (truth(*t), plain_heading.get(&((t / DT).round() as u64))) {
            se_c += err(*a, y);
            se_p += err(*b, y);
            m += 1;
        }
    }
    assert!(m > 1900);
    assert!(se_c < 0.9 * se_p, "carried {se_c} vs plain {se_p}");
}

#[test]
fn bad_option_values_are_one_line_errors_with_exit_2() {
    let good = with_bad_line(100, 0, "");
    let cases: [(&str, &[&str], &str); 12] = [
        ("carry_name", &["--carry", "heading=rol:0.1"], "--carry"),
        ("carry_heading", &["--carry", "roll=heading:0.1"], "--carry"),
        (
            "carry_paper",
            &["--carry", "heading=roll:0.1", "--model", "paper"],
            "--carry",
        ),
        ("model", &["--model", "nonsense"], "--model"),
        ("diff_range", &["--diff", "4"], "--diff"),
        ("diff_text", &["--diff", "x"], "--diff"),
        ("ar_zero", &["--ar-order", "0"], "--ar-order"),
        ("ma_big", &["--ma-order", "9"], "--ma-order"),
        ("forgetting_big", &["--forgetting", "1.5"], "--forgetting"),
        ("forgetting_zero", &["--forgetting", "0"], "--forgetting"),
        ("horizon_sub_sample", &["--horizon", "0.01"], "--horizon"),
        ("horizon_text", &["--horizon", "0.5,soon"], "--horizon"),
    ];
    for (name, extra, needle) in cases {
        expect_input_error(name, &good, extra, needle);
    }
}

#[test]
fn help_explains_every_option_with_defaults() {
    let r = swellcast(&["predict", "--help"]);
    assert!(r.status.success());
    let help = String::from_utf8_lossy(&r.stdout);
    for needle in [
        "--input",
        "--horizon",
        "--output",
        "--model",
        "--diff",
        "--ar-order",
        "--ma-order",
        "--forgetting",
        "[default: direct]",
        "paper: 3",
        "paper: 5",
        "paper: 2",
        "[default: 1]",
    ] {
        assert!(
            help.contains(needle),
            "`{needle}` missing from help:\n{help}"
        );
    }
}
