//! Glue between the plan, the direct model and the wire: the `DirectSpec` that
//! `AnyChannelModel::new` builds for `swellcast predict`, and `DirectParams` ⇄
//! `DirectChannelParams` written in place (no 34 KB temporary anywhere).

use swellcast_model::direct::{DirectParams, DirectSpec, DirectSpecError};
use swellcast_wire::ipc::{Outlet, WireError};
use swellcast_wire::plan::ChannelPlan;
use swellcast_wire::{DirectChannelParams, Stamps};

/// The channel's direct spec: exactly `AnyChannelModel::new`'s (default for Δt, circular
/// and the longest horizon), then the plan's reliability tolerance, which only changes
/// the reliability horizon, never a prediction.
pub fn direct_spec_for(
    channel: &ChannelPlan,
    dt: f64,
    horizons_s: &[f64],
) -> Result<DirectSpec, DirectSpecError> {
    let mut spec = DirectSpec::default_for_horizons(dt, channel.circular, horizons_s);
    if let Some(t) = channel.model.tolerance_deg {
        spec.tolerance_deg = t;
    }
    spec.validate()?;
    Ok(spec)
}

/// What the pipeline adds to the model's parameters.
#[derive(Debug, Clone, Copy)]
pub struct DirectHeader {
    /// Stream index of the frame the estimate went through.
    pub through: u64,
    pub channel: u16,
    pub generation: u32,
    pub stamps: Stamps,
}

/// Publishes `p` on `out`, every field written straight into the loaned slot.
pub fn publish_direct_params(
    out: &Outlet<DirectChannelParams>,
    p: &DirectParams,
    h: &DirectHeader,
) -> Result<(), WireError> {
    // SAFETY: `write_direct_params` writes every field, and `DirectChannelParams` has no
    // padding (asserted in the wire crate), so every byte is initialised.
    unsafe { out.publish_uninit(|slot| write_direct_params(slot, p, h)) }
}

/// Writes every field of `*slot`.
///
/// # Safety
/// `slot` must be valid for writes of one `DirectChannelParams` (it may be uninitialised).
pub unsafe fn write_direct_params(
    slot: *mut DirectChannelParams,
    p: &DirectParams,
    h: &DirectHeader,
) {
    use core::ptr::{addr_of_mut, copy_nonoverlapping};
    // exhaustive: a field added to DirectParams fails to compile here until it is carried
    let DirectParams {
        through,
        n,
        steps,
        beta,
        sd_angle,
        sd_rate,
        sd_accel,
        noise_sd,
        flags,
    } = p;
    // SAFETY: the caller guarantees `slot` is valid for writes; every pointer below is
    // a field of it, and the sources are distinct (process-local) memory.
    unsafe {
        addr_of_mut!((*slot).through).write(h.through);
        addr_of_mut!((*slot).model_through).write(*through);
        addr_of_mut!((*slot).stamps).write(h.stamps);
        copy_nonoverlapping(beta, addr_of_mut!((*slot).beta), 1);
        copy_nonoverlapping(sd_angle, addr_of_mut!((*slot).sd_angle), 1);
        copy_nonoverlapping(sd_rate, addr_of_mut!((*slot).sd_rate), 1);
        copy_nonoverlapping(sd_accel, addr_of_mut!((*slot).sd_accel), 1);
        addr_of_mut!((*slot).noise_sd).write(*noise_sd);
        addr_of_mut!((*slot).flags).write(*flags);
        addr_of_mut!((*slot).generation).write(h.generation);
        addr_of_mut!((*slot).n).write(*n);
        addr_of_mut!((*slot).steps).write(*steps);
        addr_of_mut!((*slot).channel).write(h.channel);
        addr_of_mut!((*slot)._reserved).write(0);
    }
}

/// The model's view of a wire message, copied into `into` (a parameter-ring slot) field
/// by field: the inverse of [`write_direct_params`].
pub fn direct_params_from_wire(w: &DirectChannelParams, into: &mut DirectParams) {
    let DirectParams {
        through,
        n,
        steps,
        beta,
        sd_angle,
        sd_rate,
        sd_accel,
        noise_sd,
        flags,
    } = into;
    *through = w.model_through;
    *n = w.n;
    *steps = w.steps;
    beta.copy_from_slice(&w.beta);
    sd_angle.copy_from_slice(&w.sd_angle);
    sd_rate.copy_from_slice(&w.sd_rate);
    sd_accel.copy_from_slice(&w.sd_accel);
    *noise_sd = w.noise_sd;
    *flags = w.flags;
}

/// Bit-exact equality of two parameter blocks (`DirectParams` has no `PartialEq`).
pub fn same_direct_params(a: &DirectParams, b: &DirectParams) -> bool {
    a.bit_identical(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use swellcast_model::direct::DirectEstimator;

    fn trained() -> DirectParams {
        let spec = DirectSpec::default_for(0.05, false, 1.0);
        let mut est = DirectEstimator::new(&spec).expect("spec");
        for k in 0..2500 {
            let t = k as f64 * 0.05;
            est.update(3.0 * (t * std::f64::consts::TAU / 7.0).sin() + 0.01 * (t * 13.0).cos());
        }
        *est.params()
    }

    #[test]
    fn in_place_write_and_read_back_are_exact() {
        let p = trained();
        assert!(
            p.beta[0][..p.n as usize].iter().any(|b| *b != 0.0),
            "trained"
        );
        let h = DirectHeader {
            through: 9_999,
            channel: 3,
            generation: 2,
            stamps: Stamps {
                source_ns: 7,
                ..Default::default()
            },
        };
        // a slot full of garbage, as a loaned shared-memory sample may be
        let mut slot = Box::<DirectChannelParams>::new_uninit();
        // SAFETY: writing bytes into our own uninitialised allocation.
        unsafe { slot.as_mut_ptr().write_bytes(0xA5, 1) };
        // SAFETY: the box is valid for writes of one value; the writer initialises all.
        let w = unsafe {
            write_direct_params(slot.as_mut_ptr(), &p, &h);
            slot.assume_init()
        };
        assert_eq!((w.through, w.channel, w.generation), (9_999, 3, 2));
        assert_eq!(w.stamps.source_ns, 7);
        assert_eq!(w._reserved, 0);
        let mut back = DirectParams::empty();
        direct_params_from_wire(&w, &mut back);
        assert!(same_direct_params(&back, &p));
    }

    #[test]
    fn spec_is_any_channel_models_with_the_plan_tolerance() {
        let mut ch = ChannelPlan {
            name: "yaw".into(),
            circular: true,
            model: Default::default(),
        };
        let s = direct_spec_for(&ch, 0.05, &[0.1, 1.0, 0.5]).expect("spec");
        assert_eq!(s, DirectSpec::default_for(0.05, true, 1.0));
        ch.model.tolerance_deg = Some(0.2);
        assert_eq!(
            direct_spec_for(&ch, 0.05, &[1.0])
                .expect("spec")
                .tolerance_deg,
            0.2
        );
        ch.model.tolerance_deg = Some(-1.0);
        assert!(direct_spec_for(&ch, 0.05, &[1.0]).is_err());
    }
}
