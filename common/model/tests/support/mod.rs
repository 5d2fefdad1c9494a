//! Fixture loading shared by the statsmodels oracle tests (`oracle.rs`, `oracle_order.rs`).

use serde_json::Value;
use std::path::PathBuf;

pub fn fixture_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

pub fn load_json(name: &str) -> Value {
    let path = fixture_path(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path:?}: {e}"))
}

pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// The angle column of a `t,<channel>` fixture CSV, exactly as written by Python's repr.
pub fn read_series(name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(fixture_path(name)).expect("fixture csv");
    text.lines()
        .skip(1)
        .map(|line| {
            line.split(',')
                .nth(1)
                .expect("2 fields")
                .parse()
                .expect("number")
        })
        .collect()
}
