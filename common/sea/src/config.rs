//! The sea configuration (`SEA.toml`): parsing, validation with errors that name the key,
//! and the embedded presets. Every key is documented in docs/simulate.md.

use crate::correlation::{self, Correlation, SpectralModel, WaveSpectrum};
use crate::cross::{self, CrossSpec, RawCross};
use crate::error::SeaError;
use crate::MAX_CHANNELS;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Default relative level below which the correlation counts as negligible (chooses L).
pub const DEFAULT_LAG_TOLERANCE: f64 = 1e-3;
/// Default cap on L (samples); at 20 Hz 2400 lags are two minutes of memory.
pub const DEFAULT_MAX_LAG: usize = 2400;
/// Hard ceiling on L so a typo cannot ask for gigabytes.
pub const LAG_CEILING: usize = 20_000;

const PRESETS: [(&str, &str); 3] = [
    ("calm", include_str!("../presets/calm.toml")),
    ("moderate", include_str!("../presets/moderate.toml")),
    ("rough", include_str!("../presets/rough.toml")),
];

/// Names of the embedded presets.
pub fn preset_names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().map(|(n, _)| *n)
}

/// A validated sea.
#[derive(Debug, Clone, PartialEq)]
pub struct SeaConfig {
    pub name: String,
    /// Sampling interval Δt (s).
    pub dt: f64,
    pub lag_tolerance: f64,
    pub max_lag: usize,
    pub channels: Vec<ChannelSpec>,
    /// x_i = Σ_j M_ij z_j: each channel mixes the latent processes of all channels.
    pub mixing: Vec<Vec<f64>>,
    /// Groups of channels whose latents are generated jointly from a full R_s table
    /// (`[[cross]]`); a channel is in at most one. Their `correlation` is the diagonal
    /// (own autocovariance) of the group's table.
    pub cross: Vec<CrossSpec>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSpec {
    pub name: String,
    /// The channel's own latent process (for a heading: its wave-induced oscillation).
    pub correlation: Correlation,
    /// Standard deviation of the white measurement noise (deg).
    pub noise_sd: f64,
    /// Quantisation step of the sensor (deg); 0 = none.
    pub quantum: f64,
    /// Constant offset added to the angle (deg), e.g. a static deformation.
    pub mean: f64,
    /// Fixed order L of this latent, instead of the tolerance rule.
    pub lag: Option<usize>,
    pub heading: Option<HeadingSpec>,
}

impl ChannelSpec {
    /// The white measurement error's variance: the noise plus the usual uniform model of
    /// rounding, σ² + q²/12 (every limit's diagonal).
    pub fn noise_variance(&self) -> f64 {
        self.noise_sd * self.noise_sd + self.quantum * self.quantum / 12.0
    }
}

/// A non-stationary heading: course + ∫ u dt + wave oscillation, wrapped to [0, 360).
#[derive(Debug, Clone, PartialEq)]
pub struct HeadingSpec {
    pub course: f64,
    /// Correlation of the turn rate u (deg/s); must be smooth.
    pub drift: Correlation,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSea {
    name: Option<String>,
    dt: f64,
    lag_tolerance: Option<f64>,
    max_lag: Option<i64>,
    mixing: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    channel: Vec<RawChannel>,
    #[serde(default)]
    cross: Vec<RawCross>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChannel {
    name: String,
    correlation: Option<toml::Table>,
    noise_sd: Option<f64>,
    quantum: Option<f64>,
    mean: Option<f64>,
    lag: Option<i64>,
    heading: Option<RawHeading>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeading {
    course: f64,
    drift: toml::Table,
}

impl SeaConfig {
    /// Parses TOML; relative `path`s of tables are resolved against `base_dir`.
    pub fn from_toml_str(s: &str, base_dir: &Path) -> Result<Self, SeaError> {
        let raw: RawSea = toml::from_str(s).map_err(|e| SeaError::Toml(e.to_string()))?;
        validate(raw, base_dir)
    }

    pub fn from_path(path: &Path) -> Result<Self, SeaError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            SeaError::Input(swellcast_csv::InputError::new(
                path,
                None,
                format!("cannot read: {e}"),
            ))
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str(&text, base).map_err(|e| match e {
            SeaError::Toml(m) => SeaError::Toml(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// One of the embedded presets: `calm`, `moderate`, `rough`.
    pub fn preset(name: &str) -> Result<Self, SeaError> {
        let text = PRESETS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                SeaError::config(
                    "sea",
                    format!("no preset `{name}` (have calm, moderate, rough)"),
                )
            })?;
        Self::from_toml_str(text, Path::new("."))
    }

    /// A preset name, or else a path to a TOML file.
    pub fn load(spec: &str) -> Result<Self, SeaError> {
        if PRESETS.iter().any(|(n, _)| *n == spec) {
            Self::preset(spec)
        } else {
            Self::from_path(Path::new(spec))
        }
    }

    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }

    /// The `[[cross]]` group of a channel and its component in it, if any.
    pub fn cross_of(&self, channel: usize) -> Option<(usize, usize)> {
        self.cross.iter().enumerate().find_map(|(g, c)| {
            c.channels
                .iter()
                .position(|&i| i == channel)
                .map(|comp| (g, comp))
        })
    }
}

fn validate(raw: RawSea, base: &Path) -> Result<SeaConfig, SeaError> {
    let dt = raw.dt;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SeaError::config(
            "dt",
            format!("must be a positive number of seconds (got {dt})"),
        ));
    }
    let lag_tolerance = raw.lag_tolerance.unwrap_or(DEFAULT_LAG_TOLERANCE);
    if !(lag_tolerance > 0.0 && lag_tolerance < 1.0) {
        return Err(SeaError::config(
            "lag_tolerance",
            format!("must be in (0, 1) (got {lag_tolerance})"),
        ));
    }
    let max_lag = lag_value(raw.max_lag, "max_lag")?.unwrap_or(DEFAULT_MAX_LAG);
    let n = raw.channel.len();
    if n == 0 || n > MAX_CHANNELS {
        return Err(SeaError::config(
            "channel",
            format!("need 1 to {MAX_CHANNELS} [[channel]] tables (got {n})"),
        ));
    }
    let mut names: Vec<String> = Vec::with_capacity(n);
    for (i, c) in raw.channel.iter().enumerate() {
        let key = format!("channel[{i}]");
        if c.name.trim().is_empty() || c.name.contains(',') {
            return Err(SeaError::config(
                format!("{key}.name"),
                "must be non-empty and contain no comma",
            ));
        }
        if names.contains(&c.name) {
            return Err(SeaError::config(
                format!("{key}.name"),
                format!("duplicate channel `{}`", c.name),
            ));
        }
        names.push(c.name.clone());
    }
    let mut groups: Vec<CrossSpec> = Vec::with_capacity(raw.cross.len());
    for (g, rc) in raw.cross.into_iter().enumerate() {
        let key = format!("cross[{g}]");
        let spec = cross::parse_cross(rc, &key, &names, base, dt)?;
        if let Some(&i) = spec
            .channels
            .iter()
            .find(|i| groups.iter().any(|o| o.channels.contains(i)))
        {
            return Err(SeaError::config(
                format!("{key}.channels"),
                format!(
                    "channel `{}` is already in another [[cross]] group",
                    names[i]
                ),
            ));
        }
        groups.push(spec);
    }
    let mut channels = Vec::with_capacity(n);
    for (i, c) in raw.channel.into_iter().enumerate() {
        let key = format!("channel[{i}]");
        let group = groups.iter().enumerate().find_map(|(g, spec)| {
            spec.channels
                .iter()
                .position(|&ch| ch == i)
                .map(|comp| (g, spec.diagonal(comp)))
        });
        let correlation = match (&c.correlation, group) {
            (Some(table), None) => {
                parse_correlation(table, &format!("{key}.correlation"), base, dt, &c.name)?
            }
            (None, Some((_, lags))) if c.lag.is_none() => Correlation::Table { lags },
            (None, Some((g, _))) => {
                return Err(SeaError::config(
                    format!("{key}.lag"),
                    format!("the order of a [[cross]] channel is its group's: set cross[{g}].lag"),
                ))
            }
            (Some(_), Some((g, _))) => {
                return Err(SeaError::config(
                    format!("{key}.correlation"),
                    format!(
                        "`{}` takes its correlation from cross[{g}]: remove one of them",
                        c.name
                    ),
                ))
            }
            (None, None) => {
                return Err(SeaError::config(
                    format!("{key}.correlation"),
                    "is required (or list the channel in a [[cross]] group)",
                ))
            }
        };
        let noise_sd = non_negative(c.noise_sd, &format!("{key}.noise_sd"))?;
        let quantum = non_negative(c.quantum, &format!("{key}.quantum"))?;
        let mean = c.mean.unwrap_or(0.0);
        if !mean.is_finite() {
            return Err(SeaError::config(format!("{key}.mean"), "must be finite"));
        }
        let lag = lag_value(c.lag, &format!("{key}.lag"))?;
        let heading = match c.heading {
            None => None,
            Some(h) => {
                if !h.course.is_finite() {
                    return Err(SeaError::config(
                        format!("{key}.heading.course"),
                        "must be finite",
                    ));
                }
                let dkey = format!("{key}.heading.drift");
                let drift = parse_correlation(&h.drift, &dkey, base, dt, &c.name)?;
                if !drift.is_smooth() {
                    return Err(SeaError::config(
                        format!("{dkey}.kind"),
                        "the turn rate must have a smooth model (gauss-cos, jonswap, pierson-moskowitz): the heading's rate and acceleration are u and u′",
                    ));
                }
                Some(HeadingSpec {
                    course: h.course,
                    drift,
                })
            }
        };
        channels.push(ChannelSpec {
            name: c.name,
            correlation,
            noise_sd,
            quantum,
            mean,
            lag,
            heading,
        });
    }
    let mixing = match raw.mixing {
        None => (0..n)
            .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
            .collect(),
        Some(m) => {
            if m.len() != n || m.iter().any(|r| r.len() != n) {
                return Err(SeaError::config(
                    "mixing",
                    format!("must be a {n}×{n} matrix (one row and column per channel)"),
                ));
            }
            if m.iter().flatten().any(|v| !v.is_finite()) {
                return Err(SeaError::config("mixing", "entries must be finite"));
            }
            if (0..n).any(|i| m[i].iter().all(|&v| v == 0.0)) {
                return Err(SeaError::config(
                    "mixing",
                    "a row is all zero: that channel would be constant",
                ));
            }
            m
        }
    };
    Ok(SeaConfig {
        name: raw.name.unwrap_or_else(|| "custom".into()),
        dt,
        lag_tolerance,
        max_lag,
        channels,
        mixing,
        cross: groups,
    })
}

pub(crate) fn lag_value(v: Option<i64>, key: &str) -> Result<Option<usize>, SeaError> {
    match v {
        None => Ok(None),
        Some(l) if (1..=LAG_CEILING as i64).contains(&l) => Ok(Some(l as usize)),
        Some(l) => Err(SeaError::config(
            key,
            format!("must be a whole number of samples in 1..={LAG_CEILING} (got {l})"),
        )),
    }
}

fn non_negative(v: Option<f64>, key: &str) -> Result<f64, SeaError> {
    let v = v.unwrap_or(0.0);
    if v >= 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(SeaError::config(key, format!("must be ≥ 0 (got {v})")))
    }
}

/// Typed access to one correlation table, tracking which keys were used.
struct Fields<'a> {
    table: &'a toml::Table,
    key: &'a str,
    used: Vec<&'static str>,
}

impl<'a> Fields<'a> {
    fn number(&mut self, name: &'static str) -> Result<Option<f64>, SeaError> {
        self.used.push(name);
        match self.table.get(name) {
            None => Ok(None),
            Some(toml::Value::Float(f)) => Ok(Some(*f)),
            Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(_) => Err(SeaError::config(
                format!("{}.{name}", self.key),
                "must be a number",
            )),
        }
    }
    fn required(&mut self, name: &'static str) -> Result<f64, SeaError> {
        self.number(name)?
            .ok_or_else(|| SeaError::config(format!("{}.{name}", self.key), "is required"))
    }
    fn positive(&mut self, name: &'static str) -> Result<f64, SeaError> {
        let v = self.required(name)?;
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(SeaError::config(
                format!("{}.{name}", self.key),
                format!("must be positive (got {v})"),
            ))
        }
    }
    fn string(&mut self, name: &'static str) -> Result<Option<String>, SeaError> {
        self.used.push(name);
        match self.table.get(name) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.clone())),
            Some(_) => Err(SeaError::config(
                format!("{}.{name}", self.key),
                "must be a string",
            )),
        }
    }
    fn finish(self) -> Result<(), SeaError> {
        for k in self.table.keys() {
            if k != "kind" && !self.used.contains(&k.as_str()) {
                return Err(SeaError::config(
                    format!("{}.{k}", self.key),
                    "unknown key for this kind",
                ));
            }
        }
        Ok(())
    }
}

fn parse_correlation(
    table: &toml::Table,
    key: &str,
    base: &Path,
    dt: f64,
    channel: &str,
) -> Result<Correlation, SeaError> {
    let kind = match table.get("kind") {
        Some(toml::Value::String(s)) => s.as_str(),
        Some(_) => return Err(SeaError::config(format!("{key}.kind"), "must be a string")),
        None => return Err(SeaError::config(format!("{key}.kind"), "is required")),
    };
    let mut f = Fields {
        table,
        key,
        used: Vec::new(),
    };
    let two_pi = 2.0 * std::f64::consts::PI;
    let c = match kind {
        "gauss-cos" => {
            let sigma = f.positive("sigma")?;
            let alpha = f.positive("alpha")?;
            let beta = match f.number("period")? {
                None => 0.0,
                Some(p) if p > 0.0 && p.is_finite() => two_pi / p,
                Some(p) => return Err(SeaError::config(format!("{key}.period"), format!("must be positive (got {p})"))),
            };
            Correlation::GaussCos { sigma, alpha, beta }
        }
        "exponential" => Correlation::Exponential {
            sigma: f.positive("sigma")?,
            time_constant: f.positive("time_constant")?,
        },
        "jonswap" | "pierson-moskowitz" => {
            let spectrum = if kind == "jonswap" {
                let gamma = f.number("gamma")?.unwrap_or(3.3);
                if !(1.0..=20.0).contains(&gamma) {
                    return Err(SeaError::config(format!("{key}.gamma"), format!("must be in [1, 20] (got {gamma})")));
                }
                WaveSpectrum::Jonswap { gamma }
            } else {
                WaveSpectrum::PiersonMoskowitz
            };
            let hs = f.positive("hs")?;
            let tp = f.positive("tp")?;
            let tn = f.positive("natural_period")?;
            let zeta = f.positive("damping")?;
            let gain = f.positive("gain")?;
            if tp < 4.0 * dt || tn < 4.0 * dt {
                return Err(SeaError::config(key, format!("tp and natural_period must be ≥ 4 dt = {} s (Nyquist)", 4.0 * dt)));
            }
            Correlation::Spectral(SpectralModel::new(spectrum, hs, tp, tn, zeta, gain))
        }
        "table" => {
            let path = f.string("path")?.ok_or_else(|| SeaError::config(format!("{key}.path"), "is required"))?;
            let lags = correlation::read_table(&resolve(base, &path))?;
            Correlation::Table { lags }
        }
        "recorded" => {
            let path = f.string("path")?.ok_or_else(|| SeaError::config(format!("{key}.path"), "is required"))?;
            let column = f.string("column")?.unwrap_or_else(|| channel.to_string());
            let max_lag = f.positive("max_lag")?;
            if max_lag.fract() != 0.0 || max_lag > LAG_CEILING as f64 {
                return Err(SeaError::config(format!("{key}.max_lag"), format!("must be a whole number ≤ {LAG_CEILING}")));
            }
            let lags = correlation::estimate_autocovariance(&resolve(base, &path), &column, dt, max_lag as usize)?;
            Correlation::Table { lags }
        }
        other => {
            return Err(SeaError::config(
                format!("{key}.kind"),
                format!("unknown kind `{other}` (expected gauss-cos, exponential, jonswap, pierson-moskowitz, table, recorded)"),
            ))
        }
    };
    f.finish()?;
    Ok(c)
}

pub(crate) fn resolve(base: &Path, p: &str) -> PathBuf {
    let p = Path::new(p);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}
