//! Bad configuration is a clear error naming the key; presets load and are plausible.

use std::path::Path;
use swellcast_sea::{SeaConfig, SeaError, SeaGenerator};

fn err(toml: &str) -> String {
    SeaConfig::from_toml_str(toml, Path::new("."))
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

const ROLL: &str = "[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"gauss-cos\", sigma = 2.0, alpha = 0.02, period = 6.0 }\n";

#[test]
fn errors_name_the_key() {
    assert!(err(&format!("dt = 0.0\n{ROLL}")).starts_with("dt:"));
    assert!(err(&format!("dt = -1\n{ROLL}")).starts_with("dt:"));
    let e = err("dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"gauss-cos\", sigma = -2.0, alpha = 0.02 }\n");
    assert!(e.starts_with("channel[0].correlation.sigma:"), "{e}");
    let e = err("dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"sinus\", sigma = 2.0 }\n");
    assert!(
        e.starts_with("channel[0].correlation.kind:") && e.contains("sinus"),
        "{e}"
    );
    let e = err(&format!("dt = 0.05\n{ROL}\n[[channel]]\nname = \"pitch\"\nnoise_sd = -0.1\ncorrelation = {{ kind = \"exponential\", sigma = 1.0, time_constant = 1.0 }}\n", ROL = ROLL));
    assert!(e.starts_with("channel[1].noise_sd:"), "{e}");
    let e = err(&format!("dt = 0.05\nmixing = [[1.0, 2.0]]\n{ROLL}"));
    assert!(e.starts_with("mixing:"), "{e}");
    let e = err("dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"gauss-cos\", sigma = 2.0, alpha = 0.02, perod = 6.0 }\n");
    assert!(e.starts_with("channel[0].correlation.perod:"), "{e}");
}

#[test]
fn non_positive_definite_table_is_rejected() {
    let dir = std::env::temp_dir().join(format!("swellcast-sea-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // |r_1| > r_0 cannot be a correlation
    std::fs::write(dir.join("bad.csv"), "lag,r\n0,1.0\n1,1.2\n2,0.5\n").unwrap();
    let c = SeaConfig::from_toml_str(
        "dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"table\", path = \"bad.csv\" }\n",
        &dir,
    )
    .unwrap();
    match SeaGenerator::new(&c, 1) {
        Err(e @ SeaError::NotPositiveDefinite { .. }) => {
            assert!(e.to_string().starts_with("channel[0].correlation:"), "{e}")
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("accepted a non-positive-definite table"),
    }
    std::fs::write(dir.join("gap.csv"), "lag,r\n0,1.0\n2,0.5\n").unwrap();
    let e = SeaConfig::from_toml_str(
        "dt = 0.05\n[[channel]]\nname = \"roll\"\ncorrelation = { kind = \"table\", path = \"gap.csv\" }\n",
        &dir,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("gap.csv:3:"), "{e}");
}

#[test]
fn presets_load_and_are_plausible() {
    for name in swellcast_sea::config::preset_names() {
        let c = SeaConfig::preset(name).unwrap();
        let names: Vec<&str> = c.channels.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "pitch",
                "roll",
                "yaw",
                "def_bow",
                "def_transverse",
                "def_mast"
            ]
        );
        let sd = |i: usize| c.channels[i].correlation.variance().sqrt();
        assert!(sd(0) < sd(1), "{name}: pitch smaller than roll");
        for (i, name) in names.iter().enumerate().skip(3) {
            assert!(
                sd(i) < 0.1,
                "{name}: deformation is {} deg, not arc-minutes",
                sd(i)
            );
        }
    }
    assert!(SeaConfig::load("moderate").is_ok());
    assert!(SeaConfig::load("no-such-sea.toml").is_err());
}
