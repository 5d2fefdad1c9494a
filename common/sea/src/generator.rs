//! The streaming sea: one latent process per channel (plus a turn-rate process per
//! heading), mixed into channels, with truth derivatives and sensor effects.
//!
//! Per sample: O(Σ L_c q_c²) work, no allocation, no I/O.

use crate::config::SeaConfig;
use crate::error::SeaError;
use crate::latent::{LatentProcess, LatentReport};
use crate::portable::Gaussian;
use crate::MAX_CHANNELS;

/// Noise-free angle (deg) and its exact time derivatives (deg/s, deg/s²); the derivatives
/// are NaN for channels whose model has none (exponential, table, recorded).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Truth {
    pub angle: f64,
    pub rate: f64,
    pub accel: f64,
}

/// One sample of every channel; entries beyond `channel_count()` are unused (zero).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SeaSample {
    pub t: f64,
    pub measured: [f64; MAX_CHANNELS],
    pub truth: [Truth; MAX_CHANNELS],
}

/// What building the generator chose, per latent process.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BuildReport {
    pub sea: String,
    pub dt: f64,
    pub latents: Vec<LatentReport>,
}

impl BuildReport {
    /// Largest order L over all latents (the memory bound of the generator).
    pub fn max_order(&self) -> usize {
        self.latents.iter().map(|l| l.order).max().unwrap_or(0)
    }
}

/// The heading's integrated component I(t) = ∫ u dt, advanced by the Hermite (corrected
/// trapezoid) rule I_k = I_{k−1} + Δt/2 (u_{k−1} + u_k) + Δt²/12 (u′_{k−1} − u′_k), which
/// is exact for cubic u and O(Δt⁵) per step otherwise.
struct Heading {
    course: f64,
    drift: LatentProcess,
    integral: f64,
    prev: Option<[f64; 3]>,
}

struct Channel {
    noise_sd: f64,
    quantum: f64,
    /// 1/quantum when it is a whole number (steps like 0.001, 0.0005).
    per_unit: Option<f64>,
    mean: f64,
    heading: Option<Heading>,
}

/// A latent process and the channels it feeds: one channel's own (x, x′, x″) or x, or
/// the p components of a `[[cross]]` group (component c → channel `targets[c]`).
struct Source {
    latent: LatentProcess,
    targets: Vec<usize>,
}

pub struct SeaGenerator {
    dt: f64,
    k: u64,
    names: Vec<String>,
    channels: Vec<Channel>,
    sources: Vec<Source>,
    mixing: [[f64; MAX_CHANNELS]; MAX_CHANNELS],
    measurement: Gaussian,
    z: [[f64; 3]; MAX_CHANNELS],
    report: BuildReport,
}

/// ChaCha stream of channel i's latent is 2i, of its turn-rate 2i + 1, of measurement
/// noise this: channels never share random numbers, and adding one shifts no other.
const MEASUREMENT_STREAM: u64 = 1 << 32;

impl SeaGenerator {
    pub fn new(cfg: &SeaConfig, seed: u64) -> Result<Self, SeaError> {
        let n = cfg.channels.len();
        let mut sources = Vec::with_capacity(n);
        let mut channels = Vec::with_capacity(n);
        let mut reports = Vec::new();
        for (i, c) in cfg.channels.iter().enumerate() {
            // a group is built with (and takes the random stream of) its first channel
            let built = match cfg.cross_of(i) {
                None => Some((
                    LatentProcess::build(
                        &c.name,
                        &format!("channel[{i}].correlation"),
                        &c.correlation,
                        cfg.dt,
                        c.lag,
                        cfg.lag_tolerance,
                        cfg.max_lag,
                        Gaussian::new(seed, 2 * i as u64),
                    )?,
                    vec![i],
                )),
                Some((g, _)) if cfg.cross[g].channels.iter().min() == Some(&i) => {
                    let spec = &cfg.cross[g];
                    let name = spec
                        .channels
                        .iter()
                        .map(|&j| cfg.channels[j].name.as_str())
                        .collect::<Vec<_>>()
                        .join("+");
                    let lat = LatentProcess::build_joint(
                        &name,
                        &format!("cross[{g}]"),
                        spec,
                        cfg.lag_tolerance,
                        cfg.max_lag,
                        Gaussian::new(seed, 2 * i as u64),
                    )?;
                    Some((lat, spec.channels.clone()))
                }
                Some(_) => None,
            };
            if let Some((latent, targets)) = built {
                reports.push(latent.report().clone());
                sources.push(Source { latent, targets });
            }
            let heading = match &c.heading {
                None => None,
                Some(h) => {
                    let drift = LatentProcess::build(
                        &format!("{}.drift", c.name),
                        &format!("channel[{i}].heading.drift"),
                        &h.drift,
                        cfg.dt,
                        None,
                        cfg.lag_tolerance,
                        cfg.max_lag,
                        Gaussian::new(seed, 2 * i as u64 + 1),
                    )?;
                    reports.push(drift.report().clone());
                    Some(Heading {
                        course: h.course,
                        drift,
                        integral: 0.0,
                        prev: None,
                    })
                }
            };
            let per_unit = (c.quantum > 0.0)
                .then(|| (1.0 / c.quantum).round())
                .filter(|inv| (inv * c.quantum - 1.0).abs() < 1e-12);
            channels.push(Channel {
                noise_sd: c.noise_sd,
                quantum: c.quantum,
                per_unit,
                mean: c.mean,
                heading,
            });
        }
        let mut mixing = [[0.0; MAX_CHANNELS]; MAX_CHANNELS];
        for (row, cfg_row) in mixing.iter_mut().zip(&cfg.mixing) {
            row[..n].copy_from_slice(cfg_row);
        }
        Ok(SeaGenerator {
            dt: cfg.dt,
            k: 0,
            names: cfg.channels.iter().map(|c| c.name.clone()).collect(),
            channels,
            sources,
            mixing,
            measurement: Gaussian::new(seed, MEASUREMENT_STREAM),
            z: [[0.0; 3]; MAX_CHANNELS],
            report: BuildReport {
                sea: cfg.name.clone(),
                dt: cfg.dt,
                latents: reports,
            },
        })
    }

    pub fn report(&self) -> &BuildReport {
        &self.report
    }

    pub fn channels(&self) -> &[String] {
        &self.names
    }

    pub fn channel_count(&self) -> usize {
        self.names.len()
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Index of the next sample (0-based).
    pub fn position(&self) -> u64 {
        self.k
    }

    /// Writes sample k (t = k·Δt) into `out`. Allocation-free.
    pub fn next(&mut self, out: &mut SeaSample) {
        let n = self.names.len();
        out.t = self.k as f64 * self.dt;
        for src in self.sources.iter_mut() {
            if let [ch] = src.targets[..] {
                self.z[ch] = src.latent.next_sample();
            } else {
                let mut joint = [0.0; MAX_CHANNELS];
                let p = src.targets.len();
                src.latent.next_into(&mut joint[..p]);
                for (&ch, &x) in src.targets.iter().zip(&joint[..p]) {
                    self.z[ch] = [x, f64::NAN, f64::NAN];
                }
            }
        }
        for i in 0..n {
            let mut x = [0.0; 3];
            for (j, z) in self.z.iter().enumerate().take(n) {
                let m = self.mixing[i][j];
                if m != 0.0 {
                    for d in 0..3 {
                        x[d] += m * z[d];
                    }
                }
            }
            let ch = &mut self.channels[i];
            let mut truth = Truth {
                angle: x[0] + ch.mean,
                rate: x[1],
                accel: x[2],
            };
            if let Some(h) = ch.heading.as_mut() {
                let u = h.drift.next_sample();
                if let Some(p) = h.prev {
                    let dt = self.dt;
                    h.integral += 0.5 * dt * (p[0] + u[0]) + dt * dt / 12.0 * (p[1] - u[1]);
                }
                h.prev = Some(u);
                truth.angle = wrap360(truth.angle + h.course + h.integral);
                truth.rate += u[0];
                truth.accel += u[1];
            }
            let mut m = truth.angle;
            if ch.noise_sd > 0.0 {
                m += ch.noise_sd * self.measurement.sample();
            }
            if ch.quantum > 0.0 {
                // k/(1/q) when 1/q is a whole number prints as the decimal step (0.0215),
                // k·q would print 0.021500000000000002
                let k = (m / ch.quantum).round();
                m = match ch.per_unit {
                    Some(inv) => k / inv,
                    None => k * ch.quantum,
                };
            }
            if ch.heading.is_some() {
                m = wrap360(m);
            }
            out.truth[i] = truth;
            out.measured[i] = m;
        }
        self.k += 1;
    }
}

/// Wraps to [0, 360) (`rem_euclid` can round up to exactly 360 for tiny negatives).
pub fn wrap360(a: f64) -> f64 {
    let w = a.rem_euclid(360.0);
    if w >= 360.0 {
        0.0
    } else {
        w
    }
}

/// A heading's series unwrapped (the shortest turn between samples), for the crate's
/// unit tests.
#[cfg(test)]
pub(crate) fn unwrapped(series: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for x in series {
        let next = match out.last() {
            Some(&q) => q + (x - q + 180.0).rem_euclid(360.0) - 180.0,
            None => x,
        };
        out.push(next);
    }
    out
}

/// `n` samples of `cfg` from `seed`, for the crate's unit tests.
#[cfg(test)]
pub(crate) fn simulated(cfg: &SeaConfig, seed: u64, n: usize) -> Vec<SeaSample> {
    let mut gen = SeaGenerator::new(cfg, seed).expect("the test sea builds");
    let mut s = SeaSample::default();
    (0..n)
        .map(|_| {
            gen.next(&mut s);
            s
        })
        .collect()
}
