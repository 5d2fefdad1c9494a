//! Glue between the plan, the model crate and the wire: the same `ModelSpec` that
//! `swellcast predict` builds, and `ModelParams` ⇄ `ChannelParams` field by field.

use swellcast_model::{ModelParams, ModelSpec};
use swellcast_wire::plan::ChannelPlan;
use swellcast_wire::ChannelParams;

const _: () = assert!(swellcast_model::MAX_AR_ORDER == swellcast_wire::MAX_AR_ORDER);
const _: () = assert!(swellcast_model::MAX_MA_ORDER == swellcast_wire::MAX_MA_ORDER);
const _: () = assert!(swellcast_model::MAX_HORIZONS == swellcast_wire::MAX_HORIZONS);

/// The channel's spec: the paper's defaults for (Δt, circular), then the plan's
/// overrides — exactly what `swellcast predict` does for the same options.
pub fn spec_for(channel: &ChannelPlan, dt: f64) -> Result<ModelSpec, swellcast_model::ModelError> {
    let mut spec = ModelSpec::paper(dt, channel.circular);
    let m = &channel.model;
    if let Some(d) = m.diff {
        spec.diff = d;
    }
    if let Some(p) = m.ar_order {
        spec.ar_order = p;
    }
    if let Some(q) = m.ma_order {
        spec.ma_order = q;
    }
    if let Some(l) = m.forgetting {
        spec.forgetting = l;
    }
    if let Some(t) = m.tolerance_deg {
        spec.tolerance_deg = t;
    }
    spec.validate()?;
    Ok(spec)
}

/// Writes `p` (estimated through stream index `through`) into a wire message in place.
pub fn params_to_wire(
    p: &ModelParams,
    through: u64,
    channel: u16,
    generation: u32,
    out: &mut ChannelParams,
) {
    out.through = through;
    out.model_through = p.through;
    out.ar = p.ar;
    out.ma = p.ma;
    out.ar_order = p.ar_order;
    out.ma_order = p.ma_order;
    out.sigma_a = p.sigma_a;
    out.flags = p.flags;
    out.channel = channel;
    out.generation = generation;
}

/// The model's view of a wire message (the inverse of [`params_to_wire`]).
pub fn params_from_wire(w: &ChannelParams) -> ModelParams {
    let mut p = ModelParams::empty(w.ar_order as usize, w.ma_order as usize);
    p.through = w.model_through;
    p.ar = w.ar;
    p.ma = w.ma;
    p.ar_order = w.ar_order;
    p.ma_order = w.ma_order;
    p.sigma_a = w.sigma_a;
    p.flags = w.flags;
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_round_trip_is_exact() {
        let mut p = ModelParams::empty(5, 2);
        for (i, a) in p.ar.iter_mut().take(5).enumerate() {
            *a = 0.1 * i as f64 - 0.123456789;
        }
        p.ma[0] = 1.1610;
        p.ma[1] = -0.1557;
        p.sigma_a = 1e-4;
        p.through = 41;
        p.flags = 0b101;
        let mut w: ChannelParams = swellcast_wire::ipc::zeroed();
        params_to_wire(&p, 1041, 3, 2, &mut w);
        assert_eq!(w.through, 1041);
        assert_eq!(w.channel, 3);
        assert_eq!(params_from_wire(&w), p);
    }

    #[test]
    fn plan_overrides_reach_the_spec() {
        let ch = ChannelPlan {
            name: "roll".into(),
            circular: false,
            model: swellcast_wire::plan::ModelPlan {
                ar_order: Some(7),
                ..Default::default()
            },
        };
        let s = spec_for(&ch, 0.05).expect("valid spec");
        assert_eq!(s.ar_order, 7);
        assert_eq!(s.diff, ModelSpec::paper(0.05, false).diff);
    }
}
