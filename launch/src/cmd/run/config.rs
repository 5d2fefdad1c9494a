//! The `swellcast run` configuration file (TOML) and its resolution into the launch
//! plan the services read. Shipped examples: launch/config/*.toml; the schema is in
//! docs/pipeline.md.

use crate::error::CliError;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use swellcast_wire::plan::{
    ChannelPlan, ModelChoice, ModelPlan, PointingPlan, PredictorPlan, SourcePlan, Speed,
};
use swellcast_wire::{Flow, Plan};

/// The embedded default of `swellcast run` without `--config`.
pub const DEFAULT_CONFIG: &str = include_str!("../../../config/simulator.toml");

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    pub horizons: Option<Vec<f64>>,
    /// Carried channels (`swellcast predict --carry`'s text form; gains from `swellcast
    /// fit --carry`).
    pub carry: Option<String>,
    pub flow: Option<Flow>,
    #[serde(default)]
    pub wait_for_recorders: usize,
    pub source: SourceConfig,
    #[serde(default)]
    pub model: ModelPlan,
    #[serde(default)]
    pub predictor: PredictorConfig,
    #[serde(default)]
    pub pointing: PointingConfig,
    #[serde(default)]
    pub supervisor: SupervisorConfig,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceConfig {
    pub kind: String,
    pub preset: Option<String>,
    pub sea: Option<PathBuf>,
    #[serde(default = "one")]
    pub seed: u64,
    pub speed: Option<toml::Value>,
    pub frames: Option<u64>,
    pub path: Option<PathBuf>,
}

fn one() -> u64 {
    1
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PredictorConfig {
    pub deadline_ms: f64,
    pub lossless_wait_ms: f64,
}

impl Default for PredictorConfig {
    fn default() -> Self {
        Self {
            deadline_ms: 10.0,
            lossless_wait_ms: 2000.0,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PointingConfig {
    pub target_azimuth_deg: f64,
    pub target_elevation_deg: f64,
}

impl Default for PointingConfig {
    fn default() -> Self {
        Self {
            target_azimuth_deg: 45.0,
            target_elevation_deg: 30.0,
        }
    }
}

/// Restart policy and liveness.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupervisorConfig {
    pub heartbeat_ms: u64,
    pub heartbeat_timeout_ms: u64,
    pub restart_backoff_ms: u64,
    pub restart_backoff_max_ms: u64,
    pub max_restarts: usize,
    pub restart_window_s: u64,
    pub start_gate_ms: u64,
    /// A service that has not sent its first heartbeat yet may take this long (the
    /// simulator builds its Levinson filters first).
    pub startup_grace_ms: u64,
    /// Opt-in: critical path (source, ingest, predictor, pointing) at niceness −10,
    /// estimators at +10 (see `priority.rs`). Off by default: measured, it lowers the
    /// p50 but not the p99 tail, and starved estimators made a few forecasts stale.
    pub priorities: bool,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        Self {
            heartbeat_ms: 1000,
            heartbeat_timeout_ms: 3000,
            restart_backoff_ms: 200,
            restart_backoff_max_ms: 5000,
            max_restarts: 5,
            restart_window_s: 60,
            start_gate_ms: 10_000,
            startup_grace_ms: 30_000,
            priorities: false,
        }
    }
}

impl RunConfig {
    pub fn parse(text: &str, origin: &str) -> Result<Self, CliError> {
        toml::from_str(text).map_err(|e| CliError::input(format!("{origin}: {e}")))
    }
}

fn speed(v: &Option<toml::Value>) -> Result<Speed, CliError> {
    match v {
        None => Ok(Speed::Factor(1.0)),
        Some(toml::Value::String(s)) if s == "max" => Ok(Speed::Max),
        Some(toml::Value::Float(f)) if *f > 0.0 && f.is_finite() => Ok(Speed::Factor(*f)),
        Some(toml::Value::Integer(i)) if *i > 0 => Ok(Speed::Factor(*i as f64)),
        Some(other) => Err(CliError::input(format!(
            "source.speed: `{other}` is neither a positive factor nor \"max\""
        ))),
    }
}

/// Resolves the configuration: reads the sea or the CSV header for channels and Δt,
/// applies defaults, and validates against the wire layout's bounds.
pub fn resolve(cfg: &RunConfig, base: &Path, prefix: &str) -> Result<Plan, CliError> {
    let at = |p: &Path| {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            base.join(p)
        }
    };
    let speed = speed(&cfg.source.speed)?;
    let (source, names, dt) = match cfg.source.kind.as_str() {
        "simulator" => {
            let sea_path = cfg.source.sea.as_deref().map(at);
            let sea = match &sea_path {
                Some(p) => swellcast_sea::SeaConfig::from_path(p),
                None => swellcast_sea::SeaConfig::preset(
                    cfg.source.preset.as_deref().unwrap_or("moderate"),
                ),
            }
            .map_err(|e| CliError::input(format!("source: {e}")))?;
            let names: Vec<String> = sea.channels.iter().map(|c| c.name.clone()).collect();
            let src = SourcePlan::Simulator {
                preset: cfg.source.preset.clone(),
                config: sea_path,
                seed: cfg.source.seed,
                speed,
                frames: cfg.source.frames,
            };
            (src, names, sea.dt)
        }
        "csv" => {
            let path =
                at(cfg.source.path.as_deref().ok_or_else(|| {
                    CliError::input("source.path is required for kind = \"csv\"")
                })?);
            let mut r = swellcast_csv::SeriesReader::open(&path)
                .map_err(|e| CliError::input(e.to_string()))?;
            let names = r.channels().to_vec();
            let mut v = vec![0.0; names.len()];
            let t0 = r
                .next_row(&mut v)
                .map_err(|e| CliError::input(e.to_string()))?;
            let t1 = r
                .next_row(&mut v)
                .map_err(|e| CliError::input(e.to_string()))?;
            let dt = match (t0, t1, r.dt()) {
                (_, _, Some(dt)) => dt,
                (Some(a), Some(b), None) => b - a,
                _ => {
                    return Err(CliError::input(format!(
                        "{}: need at least 2 samples",
                        path.display()
                    )))
                }
            };
            (SourcePlan::Csv { path, speed }, names, dt)
        }
        other => {
            return Err(CliError::input(format!(
                "source.kind: `{other}` (known: simulator, csv)"
            )))
        }
    };
    let flow = cfg.flow.unwrap_or(if speed == Speed::Max {
        Flow::Lossless
    } else {
        Flow::Realtime
    });
    let channels = names
        .iter()
        .map(|n| ChannelPlan {
            name: n.clone(),
            circular: swellcast_csv::is_circular(n),
            model: cfg.model.clone(),
        })
        .collect::<Vec<_>>();
    let n = channels.len();
    let plan = Plan {
        prefix: prefix.to_string(),
        flow,
        dt,
        channels,
        horizons: cfg
            .horizons
            .clone()
            .unwrap_or_else(|| (1..=10).map(|i| i as f64 / 10.0).collect()),
        source,
        predictor: PredictorPlan {
            deadline_ms: cfg.predictor.deadline_ms,
            lossless_wait_ms: cfg.predictor.lossless_wait_ms,
        },
        pointing: PointingPlan {
            target_azimuth_deg: cfg.pointing.target_azimuth_deg,
            target_elevation_deg: cfg.pointing.target_elevation_deg,
        },
        heartbeat_ms: cfg.supervisor.heartbeat_ms,
        wait_for_recorders: cfg.wait_for_recorders,
        start_gate_ms: cfg.supervisor.start_gate_ms,
        gate_attitude_subscribers: n + 1,
        // pointing + the launcher's monitor + recorders
        gate_prediction_subscribers: 2 + cfg.wait_for_recorders,
        carry: cfg.carry.clone().unwrap_or_default(),
    };
    plan.validate()
        .map_err(|e| CliError::input(format!("config: {e}")))?;
    for &h in &plan.horizons {
        swellcast_model::horizon_steps(h, plan.dt)
            .map_err(|e| CliError::input(format!("horizons: {e}")))?;
    }
    check_model(&cfg.model)?;
    for ch in &plan.channels {
        let bad =
            |e: &dyn std::fmt::Display| CliError::input(format!("model of `{}`: {e}", ch.name));
        // the tolerance (all models) and, for the direct model, the horizons it can reach
        let dspec = swellcast_service_kit::direct::direct_spec_for(ch, plan.dt, &plan.horizons)
            .map_err(|e| bad(&e))?;
        match ch.model.kind {
            ModelChoice::Paper => {
                swellcast_service_kit::model::spec_for(ch, plan.dt).map_err(|e| bad(&e))?;
            }
            ModelChoice::Direct => {
                swellcast_model::direct::DirectForecaster::new(&dspec, &plan.horizons)
                    .map_err(|e| CliError::input(format!("horizons: {e}")))?;
            }
        }
    }
    Ok(plan)
}

/// The paper model's options make no sense for the direct model: rejected as
/// `swellcast predict` rejects `--diff` with `--model direct`.
fn check_model(m: &ModelPlan) -> Result<(), CliError> {
    if m.kind == ModelChoice::Direct {
        let paper_only = [
            ("diff", m.diff.is_some()),
            ("ar_order", m.ar_order.is_some()),
            ("ma_order", m.ma_order.is_some()),
            ("forgetting", m.forgetting.is_some()),
        ];
        if let Some((key, _)) = paper_only.iter().find(|(_, given)| *given) {
            return Err(CliError::input(format!(
                "model.{key}: applies to kind = \"paper\" only (the direct model, the default, has no such parameter)"
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_default_is_the_moderate_simulator_with_six_channels() {
        let cfg = RunConfig::parse(DEFAULT_CONFIG, "default").expect("parses");
        let plan = resolve(&cfg, Path::new("."), "t_").expect("resolves");
        assert_eq!(plan.channels.len(), 6);
        assert_eq!(plan.flow, Flow::Realtime);
        assert_eq!(plan.horizons.first(), Some(&0.1));
        assert_eq!(plan.horizons.last(), Some(&1.0));
        assert!(matches!(plan.source, SourcePlan::Simulator { .. }));
        assert!(plan
            .channels
            .iter()
            .all(|c| c.model.kind == ModelChoice::Direct));
        // the simulator's carried channels: yaw on roll, the deformations on their carriers
        let carry = plan.carry_set().expect("valid carry");
        let carried: Vec<&str> = carry
            .carries()
            .iter()
            .map(|k| plan.channels[k.channel].name.as_str())
            .collect();
        assert_eq!(carried, ["yaw", "def_bow", "def_transverse", "def_mast"]);
    }

    #[test]
    fn carried_channels_are_checked_against_the_channels_and_the_model() {
        let plan = |text: &str| {
            let cfg = RunConfig::parse(text, "x.toml")?;
            resolve(&cfg, Path::new("."), "t_")
        };
        let sim = "[source]\nkind = \"simulator\"\n";
        let p = plan(&format!("carry = \"yaw=roll:0.05\"\n{sim}")).expect("valid");
        assert_eq!(p.carry, "yaw=roll:0.05");
        for (bad, says) in [
            ("carry = \"yaw=rol:0.05\"\n", "no channel `rol`"),
            ("carry = \"roll=yaw:0.05\"\n", "is a heading"),
            ("carry = \"yaw=roll\"\n", "has no gain"),
        ] {
            let e = plan(&format!("{bad}{sim}")).expect_err(bad);
            assert_eq!(e.exit_code(), 2, "{bad}");
            assert!(
                e.to_string().contains("carry: ") && e.to_string().contains(says),
                "{e}"
            );
        }
        let e = plan(&format!(
            "carry = \"yaw=roll:0.05\"\n{sim}[model]\nkind = \"paper\"\n"
        ))
        .expect_err("paper");
        assert!(e.to_string().contains("needs the direct model"), "{e}");
    }

    #[test]
    fn model_kind_and_its_options() {
        let sim = "[source]\nkind = \"simulator\"\n";
        let plan = |extra: &str| {
            let cfg = RunConfig::parse(&format!("{sim}[model]\n{extra}"), "x.toml")?;
            resolve(&cfg, Path::new("."), "t_")
        };
        let p = plan("kind = \"paper\"\nar_order = 7\n").expect("paper with options");
        assert_eq!(p.channels[0].model.kind, ModelChoice::Paper);
        assert_eq!(p.channels[0].model.ar_order, Some(7));
        let p = plan("tolerance_deg = 0.2\n").expect("direct with a tolerance");
        assert_eq!(p.channels[0].model.tolerance_deg, Some(0.2));
        for bad in [
            "ar_order = 7\n",         // paper-only option on the default model
            "kind = \"arima\"\n",     // unknown model
            "tolerance_deg = -1.0\n", // not positive
        ] {
            let e = plan(bad).expect_err(bad);
            assert_eq!(e.exit_code(), 2, "{bad}");
        }
        let e = plan("ar_order = 7\n").expect_err("paper-only");
        assert!(e.to_string().contains("model.ar_order"), "{e}");
    }

    #[test]
    fn bad_config_is_an_input_error() {
        let e = RunConfig::parse("[source]\nkind = 3\n", "x.toml").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let cfg = RunConfig::parse("[source]\nkind = \"simulator\"\nspeed = \"fast\"\n", "x")
            .expect("parses");
        assert!(resolve(&cfg, Path::new("."), "t_").is_err());
    }
}
