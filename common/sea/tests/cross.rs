//! `[[cross]]` groups: a full R_s table (p × p per lag) generated jointly by the block
//! recursion, or estimated from a recorded multi-channel file. Long runs reproduce the
//! given auto- and cross-covariances within Bartlett's standard error ×5; a table that is
//! not positive definite is rejected naming its key; the estimator matches numpy.

mod common;
use common::*;
use std::path::Path;
use swellcast_sea::{prediction_limit_with_past, SeaConfig, SeaError, SeaGenerator};

/// r1: a damped cosine (positive definite), r2: an AR(1)-like ρ^|s|.
fn r1(s: i64) -> f64 {
    3.0 * 0.95f64.powi(s.abs() as i32) * (0.4 * s as f64).cos()
}
fn r2(s: i64) -> f64 {
    0.8f64.powi(s.abs() as i32)
}

/// The pair a = z1, b = 0.6 z1(t − 3) + z2 (b lags a by 3 samples):
/// Γ(s)[i][j] = E[x_i(t+s) x_j(t)].
fn gamma(s: i64, i: usize, j: usize) -> f64 {
    match (i, j) {
        (0, 0) => r1(s),
        (1, 1) => 0.36 * r1(s) + r2(s),
        (1, 0) => 0.6 * r1(s - 3),
        (0, 1) => 0.6 * r1(s + 3),
        _ => unreachable!(),
    }
}

const NAMES: [&str; 2] = ["a", "b"];

/// The table in the paper's convention, R_s[row][column] = E[x_row(K) x_column(K+s)]
/// = Γ(s)[column][row], rows in a scrambled order (the reader must not care).
fn write_table(path: &Path, lags: i64, gamma: impl Fn(i64, usize, usize) -> f64) {
    let mut text = String::from("lag,row,column,r\n");
    for s in (0..=lags).rev() {
        for (row, col) in [(1, 0), (0, 0), (1, 1), (0, 1)] {
            text.push_str(&format!(
                "{s},{},{},{:e}\n",
                NAMES[row],
                NAMES[col],
                gamma(s, col, row)
            ));
        }
    }
    std::fs::write(path, text).unwrap();
}

fn sea(dir: &Path, cross: &str) -> Result<SeaConfig, SeaError> {
    let toml = format!(
        "dt = 0.05\n[[channel]]\nname = \"a\"\n[[channel]]\nname = \"other\"\ncorrelation = {{ kind = \"gauss-cos\", sigma = 1.0, alpha = 0.05, period = 6.0 }}\n[[channel]]\nname = \"b\"\n{cross}"
    );
    SeaConfig::from_toml_str(&toml, dir)
}

/// Bartlett bound for Γ̂_ij, with |Γ_ij| taken over both signs of the lag.
fn se(i: usize, j: usize, n: usize) -> f64 {
    let m = 400;
    let ri: Vec<f64> = (0..m).map(|s| gamma(s, i, i)).collect();
    let rj: Vec<f64> = (0..m).map(|s| gamma(s, j, j)).collect();
    let rij: Vec<f64> = (0..m)
        .map(|s| gamma(s, i, j).abs().max(gamma(-s, i, j).abs()))
        .collect();
    bartlett_se(&ri, &rj, &rij, n)
}

#[test]
fn table_group_reproduces_auto_and_cross_covariances() {
    let path = temp_path("cross_table.csv");
    write_table(&path, 200, gamma);
    let c = sea(
        path.parent().unwrap(),
        "[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"b\"]\npath = \"cross_table.csv\"\n",
    )
    .expect("config");
    // the channels' own correlation is the table's diagonal
    assert_eq!(
        c.channels[2].correlation.lag_table(0.0, 0.05, 4)[3][0],
        gamma(3, 1, 1)
    );
    let n = 100_000;
    let (run, g) = run(&c, 17, n);
    let rep = g
        .report()
        .latents
        .iter()
        .find(|l| l.name == "a+b")
        .expect("group latent");
    assert_eq!(rep.components, 2);
    assert!(rep.order > 50 && rep.order <= 201, "L = {}", rep.order);
    assert!(rep.correction <= 1e-9);
    let x = [&run.angle[0], &run.angle[2]];
    for (i, j) in [(0, 0), (1, 1), (1, 0), (0, 1)] {
        let bound = K_SIGMA * se(i, j, n);
        for s in [0usize, 1, 3, 5, 10, 25, 60] {
            let est = cross_cov(x[i], x[j], s);
            let want = gamma(s as i64, i, j);
            assert!(
                (est - want).abs() < bound,
                "Γ_{i}{j}({s}): sample {est:.4} vs table {want:.4} (5σ = {bound:.4})"
            );
        }
    }
    // the asymmetry is real and reproduced: b follows a by 3 samples
    assert!(cross_cov(x[1], x[0], 3) > 1.5 && cross_cov(x[0], x[1], 3).abs() < 1.2);
    // the other channel is independent of the group
    let ro: Vec<f64> = c.channels[1]
        .correlation
        .lag_table(0.0, 0.05, 400)
        .iter()
        .map(|v| v[0])
        .collect();
    let ra: Vec<f64> = (0..400).map(|s| gamma(s, 0, 0)).collect();
    let bound = K_SIGMA * bartlett_se(&ro, &ra, &[0.0], n);
    assert!(cross_cov(&run.angle[1], x[0], 2).abs() < bound);
    // rough: no derivative truth
    assert!(run.rate[0].iter().all(|v| v.is_nan()) && run.accel[2].iter().all(|v| v.is_nan()));
    assert!(run.rate[1].iter().all(|v| v.is_finite()));
}

#[test]
fn non_positive_definite_table_is_rejected_naming_the_key() {
    let dir = temp_path("npd").parent().unwrap().to_path_buf();
    // R_0 = I, R_1 = 0.9·(1 1; 1 1): ‖R_1‖ = 1.8 > 1, not a correlation at lag 1
    write_table(
        &dir.join("npd1.csv"),
        1,
        |s, _, _| {
            if s == 0 {
                0.0
            } else {
                0.9
            }
        },
    );
    let text = std::fs::read_to_string(dir.join("npd1.csv")).unwrap();
    let text = text
        .replace("0,a,a,0e0", "0,a,a,1")
        .replace("0,b,b,0e0", "0,b,b,1");
    std::fs::write(dir.join("npd1.csv"), text).unwrap();
    let c = sea(
        &dir,
        "[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"b\"]\npath = \"npd1.csv\"\n",
    )
    .expect("the table itself is well formed");
    match SeaGenerator::new(&c, 1) {
        Err(e @ SeaError::NotPositiveDefinite { .. }) => {
            let m = e.to_string();
            assert!(
                m.starts_with("cross[0]:")
                    && m.contains("not positive definite")
                    && m.contains("lag 1"),
                "{m}"
            );
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("accepted a non-positive-definite table"),
    }
    // |R_0[a][b]| > √(R_0[a][a] R_0[b][b]): fails at lag 0
    write_table(
        &dir.join("npd0.csv"),
        0,
        |_, i, j| if i == j { 1.0 } else { 1.2 },
    );
    let c = sea(
        &dir,
        "[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"b\"]\npath = \"npd0.csv\"\n",
    )
    .unwrap();
    let e = SeaGenerator::new(&c, 1)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("cross[0]:") && e.contains("lag 0"), "{e}");
}

#[test]
fn malformed_groups_are_errors_naming_the_key() {
    let dir = temp_path("bad").parent().unwrap().to_path_buf();
    write_table(&dir.join("ok.csv"), 3, gamma);
    let err = |cross: &str| sea(&dir, cross).map(|_| ()).unwrap_err().to_string();
    let group = |extra: &str| {
        format!(
            "[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"b\"]\npath = \"ok.csv\"\n{extra}"
        )
    };
    let e = err("[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"c\"]\npath = \"ok.csv\"\n");
    assert!(
        e.starts_with("cross[0].channels:") && e.contains("`c`"),
        "{e}"
    );
    let e = err("[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"a\"]\npath = \"ok.csv\"\n");
    assert!(e.starts_with("cross[0].channels:"), "{e}");
    let text = std::fs::read_to_string(dir.join("ok.csv")).unwrap();
    std::fs::write(
        dir.join("other.csv"),
        text.replace(",b,", ",other,").replace(",b,", ",other,"),
    )
    .unwrap();
    let e =
        err("[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"other\"]\npath = \"other.csv\"\n");
    assert!(e.starts_with("channel[1].correlation:"), "{e}");
    let e = err("[[cross]]\nkind = \"sinc\"\nchannels = [\"a\", \"b\"]\npath = \"ok.csv\"\n");
    assert!(e.starts_with("cross[0].kind:"), "{e}");
    let e = err(&group("taper = \"parzen\"\n"));
    assert!(e.starts_with("cross[0].taper:"), "{e}");
    let e = err(&format!("{}{}", group(""), group("")));
    assert!(e.starts_with("cross[1].channels:"), "{e}");
    let e = err("");
    assert!(e.starts_with("channel[0].correlation: is required"), "{e}");
    let e = err(&group("").replace("ok.csv", "missing.csv"));
    assert!(
        e.starts_with("cross[0].path:") && e.contains("missing.csv"),
        "{e}"
    );
    // a missing entry, an unknown name, an asymmetric R_0
    let text = std::fs::read_to_string(dir.join("ok.csv")).unwrap();
    std::fs::write(dir.join("gap.csv"), text.replace("2,a,b,", "2,b,b,")).unwrap();
    let e = err(&group("").replace("ok.csv", "gap.csv"));
    assert!(
        e.starts_with("cross[0].path:") && e.contains("given twice"),
        "{e}"
    );
    let drop: String = text
        .lines()
        .filter(|l| !l.starts_with("2,a,b,"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.join("gap.csv"), drop).unwrap();
    let e = err(&group("").replace("ok.csv", "gap.csv"));
    assert!(e.contains("R_2[a][b] is missing"), "{e}");
    std::fs::write(dir.join("name.csv"), text.replace("1,a,a,", "1,z,a,")).unwrap();
    let e = err(&group("").replace("ok.csv", "name.csv"));
    assert!(e.contains("`z` is not a channel"), "{e}");
    write_table(&dir.join("asym.csv"), 1, |s, i, j| {
        if i == j {
            1.0
        } else {
            0.1 * (1 + i) as f64 * (s + 1) as f64
        }
    });
    let e = err(&group("").replace("ok.csv", "asym.csv"));
    assert!(e.starts_with("cross[0]:") && e.contains("symmetric"), "{e}");
}

#[test]
fn recorded_group_estimates_jointly_and_reproduces_the_estimate() {
    // record the table sea, estimate its R_s from the file, generate from the estimate
    let path = temp_path("cross_src.csv");
    write_table(&path, 200, gamma);
    let c = sea(
        path.parent().unwrap(),
        "[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"b\"]\npath = \"cross_src.csv\"\n",
    )
    .unwrap();
    let n = 60_000;
    let (rec, _) = run(&c, 5, n);
    let file = temp_path("cross_recorded.csv");
    let mut w = swellcast_csv::SeriesWriter::create(&file, &["t_b", "t_a"]).unwrap();
    for k in 0..n {
        w.write(k as f64 * 0.05, &[rec.angle[2][k], rec.angle[0][k]])
            .unwrap();
    }
    w.finish().unwrap();
    let est = sea(
        file.parent().unwrap(),
        "[[cross]]\nkind = \"recorded\"\nchannels = [\"a\", \"b\"]\ncolumns = [\"t_a\", \"t_b\"]\npath = \"cross_recorded.csv\"\nmax_lag = 120\n",
    )
    .expect("estimate");
    let g = &est.cross[0];
    assert_eq!(g.lags(), 121);
    for (i, j) in [(0, 0), (1, 1), (1, 0), (0, 1)] {
        let bound = K_SIGMA * se(i, j, n);
        for s in [0i64, 3, 10, 40] {
            let (e, want) = (g.gamma_at(s, i, j), gamma(s, i, j));
            assert!(
                (e - want).abs() < bound,
                "estimate Γ_{i}{j}({s}) = {e:.4} vs {want:.4}"
            );
        }
    }
    let (run2, gen) = run(&est, 9, 100_000);
    assert!(gen.report().latents.iter().any(|l| l.name == "a+b"));
    let x = [&run2.angle[0], &run2.angle[2]];
    for (i, j) in [(0, 0), (1, 0), (0, 1)] {
        let bound = K_SIGMA * se(i, j, 100_000);
        for s in [0usize, 3, 20] {
            let (got, want) = (cross_cov(x[i], x[j], s), g.gamma_at(s as i64, i, j));
            assert!(
                (got - want).abs() < bound,
                "regenerated Γ_{i}{j}({s}) = {got:.4} vs estimate {want:.4}"
            );
        }
    }
}

/// numpy oracle: `oracle/cross_oracle.py` wrote a 3-column series and its biased
/// cross-covariances (plain and Parzen-tapered).
#[test]
fn estimator_matches_numpy() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let want: Vec<(String, usize, usize, usize, f64)> =
        std::fs::read_to_string(dir.join("cross_oracle_gamma.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (
                    f[0].to_string(),
                    f[1].parse().unwrap(),
                    f[2].parse().unwrap(),
                    f[3].parse().unwrap(),
                    f[4].parse().unwrap(),
                )
            })
            .collect();
    let cols: Vec<String> = ["x", "y", "z"].map(String::from).to_vec();
    for (taper, t) in [
        ("none", swellcast_sea::cross::Taper::None),
        ("parzen", swellcast_sea::cross::Taper::Parzen),
    ] {
        let g = swellcast_sea::cross::estimate_cross_covariance(
            &dir.join("cross_oracle_series.csv"),
            &cols,
            0.05,
            6,
            t,
        )
        .unwrap();
        let mut checked = 0;
        for (name, s, a, b, v) in want.iter().filter(|w| w.0 == taper) {
            let got = g[s * 9 + a * 3 + b];
            assert!(
                (got - v).abs() < 1e-12 * (1.0 + v.abs()),
                "{name} Γ_{a}{b}({s}): {got} vs numpy {v}"
            );
            checked += 1;
        }
        assert_eq!(checked, 7 * 9);
    }
}

#[test]
fn prediction_limit_of_a_mixed_group_equals_that_of_its_combined_table() {
    // x = a + b: R_x(s) = Γ_aa + Γ_bb + Γ_ab + Γ_ba; both routes must agree
    let path = temp_path("lim_group.csv");
    write_table(&path, 200, gamma);
    let dir = path.parent().unwrap();
    let grouped = SeaConfig::from_toml_str(
        "dt = 0.05\nmixing = [[1.0, 1.0], [0.0, 1.0]]\n[[channel]]\nname = \"a\"\nnoise_sd = 0.1\n[[channel]]\nname = \"b\"\n[[cross]]\nkind = \"table\"\nchannels = [\"a\", \"b\"]\npath = \"lim_group.csv\"\n",
        dir,
    )
    .unwrap();
    let mut text = String::from("lag,r\n");
    for s in 0..=200 {
        let v = gamma(s, 0, 0) + gamma(s, 1, 1) + gamma(s, 0, 1) + gamma(s, 1, 0);
        text.push_str(&format!("{s},{v:e}\n"));
    }
    std::fs::write(dir.join("lim_sum.csv"), text).unwrap();
    let single = SeaConfig::from_toml_str(
        "dt = 0.05\n[[channel]]\nname = \"x\"\nnoise_sd = 0.1\ncorrelation = { kind = \"table\", path = \"lim_sum.csv\" }\n",
        dir,
    )
    .unwrap();
    let past = Some(500);
    let limit = |c: &SeaConfig, h: f64| prediction_limit_with_past(c, 0, h, past).unwrap();
    for h in [0.05, 0.25, 1.0] {
        let (g, s) = (limit(&grouped, h), limit(&single, h));
        assert!(
            (g.angle_rms - s.angle_rms).abs() < 1e-9 * s.angle_rms,
            "h = {h}: {} vs {}",
            g.angle_rms,
            s.angle_rms
        );
        assert!(g.rate_rms.is_nan());
    }
    // and the cross terms matter: the diagonal terms alone give another limit
    let mut text = String::from("lag,r\n");
    for s in 0..=200 {
        text.push_str(&format!("{s},{:e}\n", gamma(s, 0, 0) + gamma(s, 1, 1)));
    }
    std::fs::write(dir.join("lim_diag.csv"), text).unwrap();
    let diag = SeaConfig::from_toml_str(
        "dt = 0.05\n[[channel]]\nname = \"x\"\nnoise_sd = 0.1\ncorrelation = { kind = \"table\", path = \"lim_diag.csv\" }\n",
        dir,
    )
    .unwrap();
    let (g, d) = (limit(&grouped, 0.5), limit(&diag, 0.5));
    assert!(
        (g.angle_rms - d.angle_rms).abs() > 0.01 * d.angle_rms,
        "{} vs {}",
        g.angle_rms,
        d.angle_rms
    );
}
