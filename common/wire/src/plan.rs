//! The launch plan: what `swellcast run` resolved from its config and hands to every
//! service (`--plan FILE`, JSON). Services never read the user's TOML themselves, so the
//! launcher alone owns defaults, validation and the CSV/sea header look-ups.

use crate::flow::Flow;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A resolved pipeline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// iceoryx2 prefix of this run.
    pub prefix: String,
    pub flow: Flow,
    /// Sample interval Δt, s.
    pub dt: f64,
    pub channels: Vec<ChannelPlan>,
    /// Prediction horizons, s.
    pub horizons: Vec<f64>,
    pub source: SourcePlan,
    pub predictor: PredictorPlan,
    pub pointing: PointingPlan,
    /// Heartbeat period, ms.
    pub heartbeat_ms: u64,
    /// Before the source starts: wait until this many extra subscribers (recorders)
    /// are connected to the predictions, besides the pointing service.
    pub wait_for_recorders: usize,
    /// Longest wait for the start gate, ms (then start anyway, with a warning).
    pub start_gate_ms: u64,
    /// Start gate: subscribers the attitude topic must have (estimators + predictor).
    pub gate_attitude_subscribers: usize,
    /// Start gate: subscribers the predictions topic must have (pointing, the
    /// launcher's monitor and `wait_for_recorders` recorders).
    pub gate_prediction_subscribers: usize,
    /// Carried channels, in the text form of `swellcast predict --carry`
    /// (`swellcast_model::carry`); empty: none. The estimator of a carried channel
    /// estimates its residual; the predictor combines it with its carriers'.
    #[serde(default)]
    pub carry: String,
}

/// One channel and its model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelPlan {
    pub name: String,
    pub circular: bool,
    pub model: ModelPlan,
}

/// Which model the pipeline runs: the same choice as `swellcast predict --model`, with the
/// same default (direct).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelChoice {
    #[default]
    Direct,
    Paper,
}

impl ModelChoice {
    /// The model crate's kind.
    pub fn kind(self) -> swellcast_model::ModelKind {
        match self {
            ModelChoice::Direct => swellcast_model::ModelKind::Direct,
            ModelChoice::Paper => swellcast_model::ModelKind::Paper,
        }
    }
    /// `ChannelForecast::model` value.
    pub fn wire(self) -> u32 {
        match self {
            ModelChoice::Direct => crate::prediction::model_kind::DIRECT,
            ModelChoice::Paper => crate::prediction::model_kind::PAPER,
        }
    }
}

/// The model and its overrides. `kind` picks the model (default direct, as `swellcast
/// predict`); diff/ar_order/ma_order/forgetting override the paper's spec
/// (`ModelSpec::paper(dt, circular)`) and apply to `kind = "paper"` only; `None` keeps
/// the model crate's default, which is also what `swellcast predict` uses.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelPlan {
    #[serde(default)]
    pub kind: ModelChoice,
    /// Tolerance (degrees) of the reliability horizon (issue 5): the longest horizon
    /// whose 95 % half-width stays below it. `None`: the direct model's default.
    #[serde(default)]
    pub tolerance_deg: Option<f64>,
    pub diff: Option<usize>,
    pub ar_order: Option<usize>,
    pub ma_order: Option<usize>,
    pub forgetting: Option<f64>,
}

/// Pacing of a source: real time × factor, or as fast as the consumers take it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Speed {
    Factor(f64),
    Max,
}

/// Where frames come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum SourcePlan {
    /// The Toeplitz sea simulator service: preset name or a sea TOML file.
    Simulator {
        preset: Option<String>,
        config: Option<PathBuf>,
        seed: u64,
        speed: Speed,
        /// Stop (end of stream) after this many frames; `None` = forever.
        frames: Option<u64>,
    },
    /// Replay of a CSV file by the ingest.
    Csv { path: PathBuf, speed: Speed },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredictorPlan {
    /// Real-time flow: how long after frame k the predictor waits for the parameters
    /// through k − 1 before it uses the newest ones and flags the channel stale, ms.
    pub deadline_ms: f64,
    /// Lossless flow: the same wait, as a last resort against a dead estimator, ms.
    pub lossless_wait_ms: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointingPlan {
    /// Target direction in the level (local horizontal) frame, degrees.
    pub target_azimuth_deg: f64,
    pub target_elevation_deg: f64,
}

/// A plan file could not be read or is inconsistent.
#[derive(Debug, thiserror::Error)]
#[error("plan {path}: {message}")]
pub struct PlanError {
    pub path: PathBuf,
    pub message: String,
}

impl Plan {
    /// Reads and validates a plan file.
    pub fn load(path: &Path) -> Result<Self, PlanError> {
        let err = |message: String| PlanError {
            path: path.to_path_buf(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let plan: Plan = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
        plan.validate().map_err(err)?;
        Ok(plan)
    }

    /// Writes the plan as JSON.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        std::fs::write(path, text)
    }

    /// Checks the bounds the wire layout imposes.
    pub fn validate(&self) -> Result<(), String> {
        use crate::limits::{MAX_CHANNELS, MAX_HORIZONS};
        if self.channels.is_empty() || self.channels.len() > MAX_CHANNELS {
            return Err(format!(
                "1..={MAX_CHANNELS} channels required, got {}",
                self.channels.len()
            ));
        }
        if self.horizons.is_empty() || self.horizons.len() > MAX_HORIZONS {
            return Err(format!(
                "1..={MAX_HORIZONS} horizons required, got {}",
                self.horizons.len()
            ));
        }
        if let Some(h) = self.horizons.iter().find(|h| !(h.is_finite() && **h > 0.0)) {
            return Err(format!("horizon {h} s is not positive"));
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(format!("dt {} s is not positive", self.dt));
        }
        if self.heartbeat_ms == 0 {
            return Err("heartbeat_ms must be > 0".into());
        }
        let carry = self.carry_set()?;
        for k in carry.carries() {
            for c in std::iter::once(k.channel).chain(k.carriers.iter().map(|p| p.0)) {
                if self.channels[c].model.kind != ModelChoice::Direct {
                    return Err(format!(
                        "carry: `{}` is carried or carries, which needs the direct model",
                        self.channels[c].name
                    ));
                }
            }
        }
        Ok(())
    }

    /// The carried channels, validated against the channels' names.
    pub fn carry_set(&self) -> Result<swellcast_model::carry::CarrySet, String> {
        let names: Vec<String> = self.channels.iter().map(|c| c.name.clone()).collect();
        let circular: Vec<bool> = self.channels.iter().map(|c| c.circular).collect();
        swellcast_model::carry::CarrySet::parse(&self.carry, &names, &circular)
            .map_err(|e| format!("carry: {e}"))
    }
}
