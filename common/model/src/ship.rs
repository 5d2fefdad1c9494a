//! [`ShipModel`]: every channel of a ship, sample by sample, with its carried channels
//! ([`crate::carry`]): what `swellcast predict` and `swellcast skill` run, and what the
//! pipeline's estimators and predictor run between them.
//!
//! Each sample's channels are stepped in the carry set's order (carriers first). A
//! carried channel's model sees its residual (`CarrySet::residual`); its predictions are
//! its [`Combiner`]'s. Without carries this is one [`AnyChannelModel`] per channel.

use crate::carry::{CarrySet, Combiner, CombinerCounters, Part, MAX_CARRIERS};
use crate::direct::{AnyChannelModel, DirectFlags, DirectSpec, MAX_REPORTED};
use crate::{EstimatorCounters, ForecasterCounters, ModelError, ModelKind, ModelSpec, Prediction};

struct Carried {
    combiner: Box<Combiner>,
    out: [Prediction; MAX_REPORTED],
}

pub struct ShipModel {
    models: Vec<AnyChannelModel>,
    carried: Vec<Option<Carried>>,
    carry: CarrySet,
    order: Vec<usize>,
    circular: Vec<bool>,
    horizons: usize,
}

fn carry_error(msg: String) -> ModelError {
    ModelError::Spec {
        field: "carry",
        msg,
    }
}

impl ShipModel {
    /// One model per spec (channel order), carried as `carry` says. A carried channel
    /// and its carriers must run the direct model (the paper model has no predicted path
    /// to combine).
    pub fn new(
        specs: &[ModelSpec],
        horizons_s: &[f64],
        carry: CarrySet,
    ) -> Result<Self, ModelError> {
        let models = specs
            .iter()
            .map(|s| AnyChannelModel::new(s, horizons_s))
            .collect::<Result<Vec<_>, _>>()?;
        let circular = specs.iter().map(|s| s.circular).collect();
        Self::from_models(models, circular, horizons_s, carry, |c| {
            specs[c].kind == ModelKind::Direct
        })
    }

    /// The direct model with the given specs on every channel.
    pub fn direct(
        specs: &[DirectSpec],
        horizons_s: &[f64],
        carry: CarrySet,
    ) -> Result<Self, ModelError> {
        let models = specs
            .iter()
            .map(|s| AnyChannelModel::direct(s, horizons_s))
            .collect::<Result<Vec<_>, _>>()?;
        let circular = specs.iter().map(|s| s.circular).collect();
        Self::from_models(models, circular, horizons_s, carry, |_| true)
    }

    fn from_models(
        models: Vec<AnyChannelModel>,
        circular: Vec<bool>,
        horizons_s: &[f64],
        carry: CarrySet,
        direct: impl Fn(usize) -> bool,
    ) -> Result<Self, ModelError> {
        if carry.channels() != models.len() && !carry.is_empty() {
            return Err(carry_error(format!(
                "the carries are over {} channels, the models {}",
                carry.channels(),
                models.len()
            )));
        }
        let mut carried: Vec<Option<Carried>> = (0..models.len()).map(|_| None).collect();
        for k in carry.carries() {
            for c in std::iter::once(k.channel).chain(k.carriers.iter().map(|p| p.0)) {
                if !direct(c) {
                    return Err(carry_error(format!(
                        "channel {c} is carried or carries, which needs the direct model"
                    )));
                }
            }
            let spec = models[k.channel]
                .direct_spec()
                .ok_or_else(|| carry_error("a carried channel runs the direct model".into()))?;
            let steps = spec.steps;
            if k.carriers
                .iter()
                .any(|&(j, _)| models[j].direct_spec().map(|s| s.steps) != Some(steps))
            {
                return Err(carry_error(
                    "a carrier's horizons differ from the channel it carries".into(),
                ));
            }
            let combiner = Combiner::new(spec, k, horizons_s).map_err(|e| ModelError::Spec {
                field: e.field,
                msg: e.msg,
            })?;
            carried[k.channel] = Some(Carried {
                combiner: Box::new(combiner),
                out: [Prediction::default(); MAX_REPORTED],
            });
        }
        let order = if carry.is_empty() {
            (0..models.len()).collect()
        } else {
            carry.order()
        };
        Ok(ShipModel {
            models,
            carried,
            carry,
            order,
            circular,
            horizons: horizons_s.len(),
        })
    }

    pub fn channels(&self) -> usize {
        self.models.len()
    }

    /// Takes sample K of every channel (`values`, channel order) and predicts K + l.
    pub fn step(&mut self, values: &[f64]) {
        for i in 0..self.order.len() {
            let c = self.order[i];
            let x = self.carry.residual(c, values, self.circular[c]);
            self.models[c].step(x);
            let (Some(mut cc), Some(k)) = (self.carried[c].take(), self.carry.of(c)) else {
                continue;
            };
            let residual = self.models[c].direct_part();
            let mut parts: [Option<Part<'_>>; MAX_CARRIERS] = [None; MAX_CARRIERS];
            for (p, &(j, _)) in parts.iter_mut().zip(&k.carriers) {
                *p = match &self.carried[j] {
                    Some(cj) => cj.combiner.part(),
                    None => self.models[j].direct_part(),
                };
            }
            let preds = cc
                .combiner
                .step(values[c], residual, &parts[..k.carriers.len()]);
            for (o, p) in cc.out.iter_mut().zip(preds) {
                *o = p.into();
            }
            self.carried[c] = Some(cc);
        }
    }

    /// Channel `c`'s predictions made at the last sample.
    pub fn predictions(&self, c: usize) -> &[Prediction] {
        match &self.carried[c] {
            Some(cc) => &cc.out[..self.horizons],
            None => self.models[c].predictions(),
        }
    }

    /// Channel `c`'s last predictions were made past the warm-up.
    pub fn is_warm(&self, c: usize) -> bool {
        match &self.carried[c] {
            Some(cc) => cc.out[0].flags & DirectFlags::WARMING_UP == 0,
            None => self.models[c].is_warm(),
        }
    }

    /// Channel `c`'s reliability horizon at the last sample.
    pub fn reliable_horizon_s(&self, c: usize) -> f64 {
        match &self.carried[c] {
            Some(cc) => cc
                .combiner
                .predictions()
                .first()
                .map_or(0.0, |p| p.reliable_s),
            None => self.models[c].reliable_horizon_s(),
        }
    }

    /// Channel `c`'s model counters (a carried channel's: its residual model's).
    pub fn counters(&self, c: usize) -> (EstimatorCounters, ForecasterCounters) {
        self.models[c].counters()
    }

    /// A carried channel's own counters (None if `c` is not carried).
    pub fn carry_counters(&self, c: usize) -> Option<CombinerCounters> {
        self.carried[c].as_ref().map(|cc| cc.combiner.counters())
    }

    /// Channel `c`'s model (a carried channel's models its residual).
    pub fn model(&self, c: usize) -> &AnyChannelModel {
        &self.models[c]
    }
}
