//! `swellcast simulate` end to end: files, determinism, limits JSON, exit statuses.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_swellcast"))
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swellcast-simulate-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SMALL: &str = r#"
dt = 0.05
[[channel]]
name = "roll"
correlation = { kind = "gauss-cos", sigma = 2.0, alpha = 0.05, period = 6.0 }
noise_sd = 0.003
[[channel]]
name = "yaw"
correlation = { kind = "gauss-cos", sigma = 0.2, alpha = 0.05, period = 8.0 }
[channel.heading]
course = 10.0
drift = { kind = "gauss-cos", sigma = 0.05, alpha = 0.01 }
"#;

#[test]
fn writes_series_truth_and_limits_deterministically() {
    let d = dir("ok");
    let sea = d.join("sea.toml");
    std::fs::write(&sea, SMALL).unwrap();
    let run = |out: &str| {
        let st = bin()
            .args([
                "simulate",
                "--sea",
                sea.to_str().unwrap(),
                "--duration",
                "10",
                "--seed",
                "3",
            ])
            .args(["--output", d.join(out).to_str().unwrap()])
            .args(["--truth", d.join("truth.csv").to_str().unwrap()])
            .args([
                "--limits",
                d.join("limits.json").to_str().unwrap(),
                "--horizon",
                "0.25,0.5",
                "-v",
            ])
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        String::from_utf8(st.stderr).unwrap()
    };
    let stderr = run("a.csv");
    assert!(stderr.contains("latent roll: order L ="), "{stderr}");
    // figures are formatted for people: "(98.1 s)", "correction 3.65e-10", no binary noise
    for line in stderr.lines().filter(|l| l.contains("order L =")) {
        let secs = line
            .split(" lags (")
            .nth(1)
            .and_then(|r| r.split(" s)").next());
        let secs = secs.unwrap_or_else(|| panic!("no seconds in {line}"));
        assert!(
            secs.parse::<f64>().is_ok() && secs.split('.').nth(1).is_none_or(|d| d.len() <= 3),
            "{line}"
        );
        let eps = line.split("diagonal correction ").nth(1).unwrap_or("");
        let eps = eps.split(' ').next().unwrap_or("");
        assert!(
            eps == "0" || (eps.len() <= 9 && eps.parse::<f64>().is_ok()),
            "{line}"
        );
    }
    run("b.csv");
    let a = std::fs::read(d.join("a.csv")).unwrap();
    assert_eq!(
        a,
        std::fs::read(d.join("b.csv")).unwrap(),
        "same seed, same bytes"
    );
    let text = String::from_utf8(a).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,roll,yaw");
    assert_eq!(lines.len(), 201);
    let truth = std::fs::read_to_string(d.join("truth.csv")).unwrap();
    assert_eq!(truth.lines().next().unwrap(), "t,channel,angle,rate,accel");
    assert_eq!(truth.lines().count(), 401);
    let lim: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("limits.json")).unwrap()).unwrap();
    assert_eq!(lim["limits"].as_array().unwrap().len(), 4);
    assert!(lim["build"]["latents"][0]["order"].as_u64().unwrap() > 0);
    assert!(lim["limits"][0]["limit"]["angle_rms"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_configuration_exits_2_naming_the_key_and_leaves_no_output() {
    let d = dir("bad");
    for (toml, key) in [
        ("dt = 0\n[[channel]]\nname = \"r\"\ncorrelation = { kind = \"gauss-cos\", sigma = 1.0, alpha = 0.1 }\n", "dt"),
        ("dt = 0.05\n[[channel]]\nname = \"r\"\ncorrelation = { kind = \"wobble\" }\n", "channel[0].correlation.kind"),
        ("dt = 0.05\n[[channel]]\nname = \"r\"\ncorrelation = { kind = \"gauss-cos\", sigma = -1.0, alpha = 0.1 }\n", "channel[0].correlation.sigma"),
    ] {
        let sea = d.join("sea.toml");
        std::fs::write(&sea, toml).unwrap();
        let out = d.join("out.csv");
        let st = bin()
            .args(["simulate", "--sea", sea.to_str().unwrap(), "--duration", "1", "--output", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(st.status.code(), Some(2));
        let e = String::from_utf8_lossy(&st.stderr);
        assert!(e.contains(key), "{e}");
        assert!(!out.exists());
    }
    let st = bin()
        .args([
            "simulate",
            "--sea",
            "stormy",
            "--duration",
            "1",
            "--output",
            "/dev/null",
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
}

/// A positive definite R_s table for two jointly generated channels a, b (lags 0 and 1).
const PD_TABLE: &str = "lag,row,column,r\n0,a,a,1\n0,b,b,1\n0,a,b,0.3\n0,b,a,0.3\n1,a,a,0.5\n1,a,b,0.2\n1,b,a,0.1\n1,b,b,0.4\n";

/// A SEA.toml in `d` whose channels a and b form one `[[cross]]` group with table R.csv.
fn cross_sea(d: &std::path::Path, table: &str) -> PathBuf {
    std::fs::write(d.join("R.csv"), table).unwrap();
    let sea = d.join("sea.toml");
    std::fs::write(
        &sea,
        "dt = 0.05\n[[channel]]\nname = \"a\"\n[[channel]]\nname = \"b\"\n[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"b\"]\npath = \"R.csv\"\n",
    )
    .unwrap();
    sea
}

#[test]
fn non_positive_definite_cross_table_exits_2_naming_the_key() {
    let d = dir("npd");
    // R_0 = I, R_1 = 0.9·(1 1; 1 1): the block Toeplitz matrix of order 1 is indefinite
    let mut table = String::from("lag,row,column,r\n0,a,a,1\n0,b,b,1\n0,a,b,0\n0,b,a,0\n");
    for (r, c) in [("a", "a"), ("a", "b"), ("b", "a"), ("b", "b")] {
        table.push_str(&format!("1,{r},{c},0.9\n"));
    }
    let sea = cross_sea(&d, &table);
    let out = d.join("out.csv");
    let st = bin()
        .args([
            "simulate",
            "--sea",
            sea.to_str().unwrap(),
            "--duration",
            "1",
        ])
        .args(["--output", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let e = String::from_utf8_lossy(&st.stderr);
    assert!(
        e.contains("cross[0]: correlation is not positive definite"),
        "{e}"
    );
    assert!(!out.exists());
    // a positive definite table of the same shape runs, and its channels have no derivatives
    std::fs::write(d.join("R.csv"), PD_TABLE).unwrap();
    let truth = d.join("truth.csv");
    let st = bin()
        .args([
            "simulate",
            "--sea",
            sea.to_str().unwrap(),
            "--duration",
            "1",
        ])
        .args(["--output", out.to_str().unwrap()])
        .args(["--truth", truth.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let t = std::fs::read_to_string(truth).unwrap();
    assert!(t.lines().nth(1).unwrap().ends_with(",NaN,NaN"), "{t}");
}

/// SMALL with the yaw's wave part holding 0.1 of the roll's latent, and a noisy yaw (a
/// noise-free one would tell the roll's predictor its own share exactly).
fn mixed() -> String {
    SMALL
        .replacen(
            "dt = 0.05\n",
            "dt = 0.05\nmixing = [[1.0, 0.0], [0.1, 1.0]]\n",
            1,
        )
        .replacen(
            "[channel.heading]",
            "noise_sd = 0.005\n[channel.heading]",
            1,
        )
}

#[test]
fn joint_limits_sit_beside_each_channels_own() {
    let d = dir("joint");
    let sea = d.join("sea.toml");
    std::fs::write(&sea, mixed()).unwrap();
    let limits = d.join("limits.json");
    let st = bin()
        .args([
            "simulate",
            "--sea",
            sea.to_str().unwrap(),
            "--duration",
            "1",
        ])
        .args(["--output", d.join("s.csv").to_str().unwrap()])
        .args([
            "--limits",
            limits.to_str().unwrap(),
            "--horizon",
            "0.5,1.0",
            "--joint",
        ])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let lim: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&limits).unwrap()).unwrap();
    let rows = lim["limits"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for row in rows {
        let own = row["own"]["angle_rms"].as_f64().unwrap();
        let joint = row["joint"]["angle_rms"].as_f64().unwrap();
        let ratio = joint / own;
        match row["channel"].as_str().unwrap() {
            // The roll's past is nearly all it needs; the yaw's share of roll is seen by
            // the roll at ten times the amplitude.
            "roll" => assert!((0.99..=1.0 + 1e-9).contains(&ratio), "roll {ratio}"),
            "yaw" => assert!(ratio < 0.97, "yaw {ratio}"),
            other => panic!("unexpected channel {other}"),
        }
        // a heading's own limit is its increments' (as `swellcast skill` scores it), above
        // the wave part's lower bound in `limit`
        if row["channel"] == "yaw" {
            assert!(own > row["limit"]["angle_rms"].as_f64().unwrap());
        }
    }
    // without --limits, --joint is refused
    let st = bin()
        .args([
            "simulate",
            "--sea",
            sea.to_str().unwrap(),
            "--duration",
            "1",
            "--joint",
        ])
        .args(["--output", d.join("t.csv").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
}

#[test]
fn joint_limits_of_a_cross_group_are_refused_before_any_output() {
    let d = dir("joint-cross");
    let sea = cross_sea(&d, PD_TABLE);
    let out = d.join("out.csv");
    let limits = d.join("limits.json");
    let st = bin()
        .args([
            "simulate",
            "--sea",
            sea.to_str().unwrap(),
            "--duration",
            "1",
        ])
        .args(["--output", out.to_str().unwrap()])
        .args([
            "--limits",
            limits.to_str().unwrap(),
            "--horizon",
            "0.5",
            "--joint",
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let e = String::from_utf8_lossy(&st.stderr);
    assert!(e.contains("[[cross]]"), "{e}");
    assert!(!out.exists() && !limits.exists());
}
