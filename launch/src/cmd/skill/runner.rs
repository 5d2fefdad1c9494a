//! One channel's model, as `swellcast predict` runs it, behind one interface so the
//! harness can score every model on the same samples.

use swellcast_model::direct::{DirectChannel, DirectFlags, DirectSpec};
use swellcast_model::{ChannelModel, ModelSpec, MAX_HORIZONS};

/// Models the harness knows, by command-line name. `paper` is always scored.
pub const MODELS: &[&str] = &["paper", "direct"];

/// One horizon's prediction reduced to what is scored.
#[derive(Debug, Clone, Copy, Default)]
pub struct Scored {
    pub angle: f64,
    pub rate: f64,
    pub accel: f64,
    pub half95: f64,
    pub half50: f64,
    /// Predictions made past the model's warm-up.
    pub warm: bool,
    /// The model's safe fallback made this prediction.
    pub fallback: bool,
}

pub enum Runner {
    Paper(Box<ChannelModel>),
    Direct(Box<DirectChannel>),
}

impl Runner {
    pub fn new(
        model: &str,
        dt: f64,
        circular: bool,
        horizons: &[f64],
        tune: &[(String, f64)],
    ) -> Result<Self, String> {
        match model {
            "paper" => ChannelModel::new(&ModelSpec::paper(dt, circular), horizons)
                .map(|m| Runner::Paper(Box::new(m)))
                .map_err(|e| e.to_string()),
            "direct" => DirectChannel::new(
                &tuned(
                    DirectSpec::default_for_horizons(dt, circular, horizons),
                    tune,
                )?,
                horizons,
            )
            .map(|m| Runner::Direct(Box::new(m)))
            .map_err(|e| e.to_string()),
            other => Err(format!(
                "unknown model `{other}` (have {})",
                MODELS.join(", ")
            )),
        }
    }

    /// Steps the model with sample K and writes its predictions into `out`.
    pub fn step(&mut self, z: f64, out: &mut [Scored; MAX_HORIZONS]) {
        match self {
            Runner::Paper(m) => {
                for (o, p) in out.iter_mut().zip(m.step(z)) {
                    *o = Scored {
                        angle: p.angle,
                        rate: p.rate,
                        accel: p.accel,
                        half95: 0.5 * (p.hi95 - p.lo95),
                        half50: 0.5 * (p.hi50 - p.lo50),
                        warm: false,
                        fallback: false,
                    };
                }
                let warm = m.is_warm();
                for o in out.iter_mut() {
                    o.warm = warm;
                }
            }
            Runner::Direct(m) => {
                let preds = m.step(z);
                for (o, p) in out.iter_mut().zip(preds) {
                    *o = Scored {
                        angle: p.angle,
                        rate: p.rate,
                        accel: p.accel,
                        half95: 0.5 * (p.hi95 - p.lo95),
                        half50: 0.5 * (p.hi50 - p.lo50),
                        warm: p.flags & DirectFlags::WARMING_UP == 0,
                        fallback: p.flags & DirectFlags::FALLBACK != 0,
                    };
                }
            }
        }
    }
}

/// The direct spec with `--tune` overrides applied (experiments only).
fn tuned(mut spec: DirectSpec, tune: &[(String, f64)]) -> Result<DirectSpec, String> {
    let max_h = spec.steps - spec.reach();
    for (key, v) in tune {
        match key.as_str() {
            "rate_window" => spec.rate_window = *v as usize,
            "accel_window" => spec.accel_window = *v as usize,
            "dense" => spec.dense = *v as usize,
            "knot_start" => spec.knot_start = *v as usize,
            "knot_first" => spec.knot_first = *v as usize,
            "knot_growth" => spec.knot_growth = *v,
            "span_s" => spec.span_s = *v,
            "short_span_s" => spec.short_span_s = *v,
            "forgetting" => spec.forgetting = *v,
            "residual_tau_s" => spec.residual_tau_s = *v,
            "warmup_s" => spec.warmup_s = *v,
            "safe_trend_s" => spec.safe_trend_s = *v,
            "family_s" => spec.family_s = *v,
            other => return Err(format!("--tune: unknown key `{other}`")),
        }
    }
    spec.steps = spec.steps_for(max_h);
    Ok(spec)
}
