//! [`AnyChannelModel`]: one channel's model of either kind behind the interface of
//! [`crate::ChannelModel`], so `swellcast predict` (and anything else that runs a whole
//! channel) chooses the model by [`ModelKind`] without knowing its internals.
//!
//! The direct model's predictions are given in the crate's [`Prediction`] form; its
//! flags use the same bits ([`DirectFlags`] mirrors [`crate::ParamFlags`]). The
//! paper-only fields of [`ModelSpec`] (diff, orders, forgetting, p0) do not apply to it.

use super::{DirectChannel, DirectFlags, DirectSpec, DirectSpecError, MAX_REPORTED};
use crate::{
    ChannelModel, EstimatorCounters, ForecasterCounters, ModelError, ModelKind, ModelSpec,
    ParamFlags, Prediction,
};

const _: () = assert!(DirectFlags::WARMING_UP == ParamFlags::WARMING_UP);
const _: () = assert!(DirectFlags::RESET == ParamFlags::RESET);
const _: () = assert!(DirectFlags::FALLBACK == ParamFlags::FALLBACK);
const _: () = assert!(DirectFlags::REJECTED == ParamFlags::REJECTED);

/// The direct model with its output in the crate's form.
pub struct DirectModel {
    channel: DirectChannel,
    out: [Prediction; MAX_REPORTED],
    n: usize,
    reliable_s: f64,
}

pub enum AnyChannelModel {
    Paper(Box<ChannelModel>),
    Direct(Box<DirectModel>),
}

fn spec_error(e: DirectSpecError) -> ModelError {
    ModelError::Spec {
        field: e.field,
        msg: e.msg,
    }
}

impl AnyChannelModel {
    /// The model `spec.kind` for `horizons_s`.
    pub fn new(spec: &ModelSpec, horizons_s: &[f64]) -> Result<Self, ModelError> {
        match spec.kind {
            ModelKind::Paper => Ok(AnyChannelModel::Paper(Box::new(ChannelModel::new(
                spec, horizons_s,
            )?))),
            ModelKind::Direct => {
                let mut ds = DirectSpec::default_for_horizons(spec.dt, spec.circular, horizons_s);
                ds.tolerance_deg = spec.tolerance_deg;
                Self::direct(&ds, horizons_s)
            }
        }
    }

    /// The direct model with spec `ds` (its defaults changed, as `swellcast skill
    /// --tune` does).
    pub fn direct(ds: &DirectSpec, horizons_s: &[f64]) -> Result<Self, ModelError> {
        let channel = DirectChannel::new(ds, horizons_s).map_err(spec_error)?;
        Ok(AnyChannelModel::Direct(Box::new(DirectModel {
            channel,
            out: [Prediction::default(); MAX_REPORTED],
            n: horizons_s.len(),
            reliable_s: 0.0,
        })))
    }

    /// The direct model's spec (None for the paper model).
    pub fn direct_spec(&self) -> Option<&DirectSpec> {
        match self {
            AnyChannelModel::Paper(_) => None,
            AnyChannelModel::Direct(m) => Some(m.channel.estimator().spec()),
        }
    }

    /// The direct model's last predicted path and its predictions' flags, if the last
    /// sample was accepted (None for the paper model, which has no path, or after a
    /// rejected sample): what a carried channel combines ([`crate::carry`]).
    pub fn direct_part(&self) -> Option<crate::carry::Part<'_>> {
        match self {
            AnyChannelModel::Direct(m) => {
                let flags = m.out.first().map_or(0, |p| p.flags);
                crate::carry::Part::accepted(m.channel.path(), m.channel.sd_path(), flags)
            }
            AnyChannelModel::Paper(_) => None,
        }
    }

    /// Takes sample K, predicts K + l (see [`ChannelModel::step`]).
    pub fn step(&mut self, z_deg: f64) -> &[Prediction] {
        match self {
            AnyChannelModel::Paper(m) => m.step(z_deg),
            AnyChannelModel::Direct(m) => {
                let preds = m.channel.step(z_deg);
                for (o, p) in m.out.iter_mut().zip(preds) {
                    *o = p.into();
                }
                m.reliable_s = preds.first().map_or(0.0, |p| p.reliable_s);
                &m.out[..m.n]
            }
        }
    }

    /// The last step's predictions.
    pub fn predictions(&self) -> &[Prediction] {
        match self {
            AnyChannelModel::Paper(m) => m.predictions(),
            AnyChannelModel::Direct(m) => &m.out[..m.n],
        }
    }

    /// True when the last predictions were made past the warm-up.
    pub fn is_warm(&self) -> bool {
        match self {
            AnyChannelModel::Paper(m) => m.is_warm(),
            AnyChannelModel::Direct(m) => m.n > 0 && m.out[0].flags & DirectFlags::WARMING_UP == 0,
        }
    }

    /// Longest horizon (s) whose 95 % half-width is within the spec's tolerance, for the
    /// last step: the direct model's over every whole-sample step, the paper model's over
    /// the configured horizons ([`crate::reliable_horizon_s`]; 0 while warming up, as
    /// the pipeline's predictor reports it).
    pub fn reliable_horizon_s(&self) -> f64 {
        match self {
            AnyChannelModel::Paper(m) if m.is_warm() => {
                crate::reliable_horizon_s(m.predictions(), m.spec().tolerance_deg)
            }
            AnyChannelModel::Paper(_) => 0.0,
            AnyChannelModel::Direct(m) => m.reliable_s,
        }
    }

    /// The paper model's counters; the direct model's mapped onto them (resets,
    /// fallbacks, rejected samples; it has no repairs).
    pub fn counters(&self) -> (EstimatorCounters, ForecasterCounters) {
        match self {
            AnyChannelModel::Paper(m) => m.counters(),
            AnyChannelModel::Direct(m) => {
                let c = m.channel.estimator().counters();
                (
                    EstimatorCounters {
                        resets: c.resets,
                        repairs: 0,
                        fallbacks: c.fallbacks,
                        rejected: c.rejected,
                    },
                    ForecasterCounters {
                        rejected: c.rejected,
                        resets: 0,
                        repairs: 0,
                    },
                )
            }
        }
    }
}
