use super::*;
use crate::direct::{DirectFlags, DirectSpec};
use crate::ShipModel;

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

const SHIP: &[&str] = &["pitch", "roll", "yaw", "def_transverse", "def_mast"];
const HEADINGS: &[bool] = &[false, false, true, false, false];

#[test]
fn the_text_form_round_trips_and_orders_carriers_first() {
    let n = names(SHIP);
    let text =
        "def_mast=def_transverse:0.4938+roll:0.00114,yaw=roll:0.0477,def_transverse=roll:0.004";
    let set = CarrySet::parse(text, &n, HEADINGS).expect("valid");
    assert_eq!(set.display(&n).to_string(), text);
    assert_eq!(
        CarrySet::parse(&set.display(&n).to_string(), &n, HEADINGS),
        Ok(set.clone())
    );
    let order = set.order();
    assert_eq!(order.len(), 5);
    let at = |c: usize| order.iter().position(|&x| x == c).expect("in order");
    assert!(at(1) < at(2) && at(1) < at(3) && at(3) < at(4));
    assert_eq!(
        set.of(4).map(|c| c.carriers.clone()),
        Some(vec![(3, 0.4938), (1, 0.00114)])
    );
    assert!(set.of(0).is_none());
    let values = [1.0, 10.0, 359.9, 2.0, 3.0];
    assert_eq!(set.residual(0, &values, false), 1.0);
    assert!((set.residual(2, &values, true) - (359.9 - 0.477)).abs() < 1e-12);
    assert!((set.residual(4, &values, false) - (3.0 - 0.9876 - 0.0114)).abs() < 1e-12);
    // a heading's residual stays in [0, 360)
    assert!(
        (set.residual(2, &[0.0, 10.0, 0.1, 0.0, 0.0], true) - (360.0 + 0.1 - 0.477)).abs() < 1e-9
    );
    assert!(set
        .residual(3, &[0.0, f64::NAN, 0.0, 0.0, 0.0], false)
        .is_nan());
}

#[test]
fn bad_carries_are_refused_with_the_entry_named() {
    let n = names(SHIP);
    let refused = |text: &str, says: &str| {
        let e = CarrySet::parse(text, &n, HEADINGS).expect_err(text);
        assert!(e.0.contains(says), "{text}: {e}");
    };
    refused("yaw=rol:0.05", "no channel `rol`");
    refused("roll=yaw:0.05", "is a heading");
    refused("roll=roll:0.05", "cannot carry itself");
    refused("yaw=roll", "has no gain");
    refused("yaw=roll:x", "not a number");
    refused("yaw=roll:inf", "not finite");
    refused("yaw=roll:0.05,yaw=pitch:0.01", "carried twice");
    refused("yaw=roll:0.05+roll:0.01", "named twice");
    refused("roll=pitch:0.1,pitch=roll:0.1", "cycle");
    refused("yaw", "expected CHANNEL=");
    assert!(CarrySet::parse("", &n, HEADINGS).expect("empty").is_empty());
    let p = parse_pattern("def_mast=def_transverse+roll", &n, HEADINGS).expect("pattern");
    assert_eq!(p, vec![(4, vec![3, 1])]);
    assert!(parse_pattern("yaw=roll:0.05", &n, HEADINGS).is_err());
    assert!(parse_pattern("roll=yaw", &n, HEADINGS).is_err());
}

/// A deterministic two-channel "ship": a narrow-band carrier and a channel holding
/// `gain` of it plus its own motion and a little noise.
fn two_channels(t: usize, gain: f64) -> [f64; 2] {
    let s = t as f64 * 0.05;
    let carrier = 3.0 * (2.0 * std::f64::consts::PI * s / 9.0).sin()
        + 1.1 * (2.0 * std::f64::consts::PI * s / 6.3 + 0.4).sin();
    let own = 0.2 * (2.0 * std::f64::consts::PI * s / 4.1 + 1.0).sin();
    let noise = 0.002 * ((t as f64 * 12.9898).sin() * 43758.5453).fract();
    [carrier, gain * carrier + own + noise]
}

fn ship(carry: &str) -> ShipModel {
    let n = names(&["roll", "def"]);
    let spec = DirectSpec::default_for_horizons(0.05, false, &[0.5, 1.0]);
    let set = CarrySet::parse(carry, &n, &[false, false]).expect("carry");
    ShipModel::direct(&[spec, spec], &[0.5, 1.0], set).expect("ship")
}

/// With a zero gain the carried channel's model sees the channel itself, so its
/// predictions are the plain model's; only the limits are scored by the combiner.
#[test]
fn a_zero_gain_predicts_as_the_plain_model() {
    let mut plain = ship("");
    let mut carried = ship("def=roll:0");
    let mut sd = (0.0, 0.0);
    for t in 0..4000 {
        let v = two_channels(t, 0.4);
        plain.step(&v);
        carried.step(&v);
        for (p, q) in plain.predictions(1).iter().zip(carried.predictions(1)) {
            assert_eq!(p.angle.to_bits(), q.angle.to_bits(), "t {t}");
            assert_eq!(p.rate.to_bits(), q.rate.to_bits());
            assert_eq!(p.accel.to_bits(), q.accel.to_bits());
        }
        if t == 3999 {
            sd = (plain.predictions(1)[1].sd, carried.predictions(1)[1].sd);
        }
    }
    assert!(carried.is_warm(1));
    assert!((sd.1 / sd.0 - 1.0).abs() < 0.2, "{sd:?}");
}

/// The carried channel's model sees only its own motion; its prediction adds the
/// carrier's. On a channel that is mostly its carrier, the combined prediction is
/// better than the plain one, and exactly residual + gain × carrier.
#[test]
fn a_carried_channel_adds_its_carriers_prediction() {
    let gain = 0.4;
    let mut plain = ship("");
    let mut carried = ship("def=roll:0.4");
    let mut resid = ship("");
    let (mut e_plain, mut e_carried) = (0.0, 0.0);
    let l = 20; // 1.0 s
    let mut past: Vec<(f64, f64)> = Vec::new();
    for t in 0..6000 {
        let v = two_channels(t, gain);
        plain.step(&v);
        carried.step(&v);
        resid.step(&[v[0], v[1] - gain * v[0]]);
        if carried.is_warm(1) {
            let r = resid.predictions(1)[1].angle + gain * resid.predictions(0)[1].angle;
            let c = carried.predictions(1)[1].angle;
            assert!((r - c).abs() < 1e-9 * c.abs().max(1.0), "t {t}: {r} {c}");
        }
        if t >= 3000 {
            if t >= 3000 + l {
                let truth = two_channels(t, gain)[1];
                let (p, c) = past[t - 3000 - l];
                e_plain += (p - truth).powi(2);
                e_carried += (c - truth).powi(2);
            }
            past.push((
                plain.predictions(1)[1].angle,
                carried.predictions(1)[1].angle,
            ));
        }
    }
    assert!(e_carried < e_plain, "{e_carried} {e_plain}");
    assert!(carried
        .carry_counters(1)
        .is_some_and(|c| c.carrier_missing == 0));
}

/// A missing carrier sample: the carried channel repeats its predictions, flagged
/// REJECTED, counts it, and carries on.
#[test]
fn a_missing_carrier_sample_is_counted_and_repeated() {
    let mut s = ship("def=roll:0.4");
    let mut before = None;
    for t in 0..3000 {
        let mut v = two_channels(t, 0.4);
        if t == 2500 {
            v[0] = f64::NAN;
        }
        s.step(&v);
        let p = s.predictions(1)[0];
        if t == 2499 {
            before = Some(p);
        }
        if t == 2500 {
            assert_ne!(p.flags & DirectFlags::REJECTED, 0);
            let b = before.expect("the sample before");
            assert_eq!((p.angle, p.sd), (b.angle, b.sd), "repeated");
        } else if t > 2500 {
            assert_eq!(p.flags & DirectFlags::REJECTED, 0, "t {t}");
        }
    }
    assert!(s.is_warm(1) && s.predictions(1)[0].sd.is_finite());
    let c = s.carry_counters(1).expect("carried");
    assert_eq!((c.carrier_missing, c.rejected), (1, 0));
}

/// The combiner on known paths: a ramp z = a·t (no noise: Δ³z = 0), a residual that
/// predicts no change and a carrier path b·m at gain g. Every origin's error at step m is
/// (a − g·b)·m, so the published sd is exactly that at every horizon, the rate's sd
/// (a − g·b)/Δt, the acceleration's 0. The flag clears once 10 s of origins made since the
/// parts were warm have been scored at every step, and a missing sample of the channel
/// delays it by the origins it drops.
#[test]
fn the_combiner_scores_the_combined_errors() {
    let (a, b, g) = (0.3, 0.5, 0.2);
    let spec = DirectSpec::default_for_horizons(0.05, false, &[0.5, 1.0]);
    let steps = spec.steps;
    let carry = Carry {
        channel: 1,
        carriers: vec![(0, g)],
    };
    let zero = vec![0.0; steps + 1];
    let carrier: Vec<f64> = (0..=steps).map(|m| b * m as f64).collect();
    let first_warm = |gap: Option<u64>| {
        let mut c = Combiner::new(&spec, &carry, &[0.5, 1.0]).expect("combiner");
        let r = Part {
            path: &zero,
            flags: 0,
        };
        let k = Part {
            path: &carrier,
            flags: 0,
        };
        for t in 0..2000u64 {
            let z = if Some(t) == gap {
                f64::NAN
            } else {
                a * t as f64
            };
            let p = c.step(z, Some(r), &[Some(k)]);
            if p[0].flags & DirectFlags::WARMING_UP == 0 && Some(t) != gap {
                if gap.is_some() {
                    // the noise estimate took one third difference across the gap
                    return t;
                }
                let e = a - g * b;
                for (h, q) in [10usize, 20].iter().zip(p) {
                    let want = (e * *h as f64).abs();
                    assert!((q.sd - want).abs() < 1e-9 * want, "sd {} want {want}", q.sd);
                    // the error grows by e a step: e / Δt degrees per second
                    let rate = e.abs() / 0.05;
                    assert!(
                        (q.sd_rate - rate).abs() < 1e-9 * rate,
                        "rate sd {}",
                        q.sd_rate
                    );
                    assert!(q.sd_accel < 1e-9, "accel sd {}", q.sd_accel);
                    assert!((q.angle - (z + g * b * *h as f64)).abs() < 1e-9);
                }
                assert!((c.sd1() - e.abs()).abs() < 1e-9);
                return t;
            }
        }
        panic!("never warm");
    };
    let plain = first_warm(None);
    // origin 0 completes at sample `steps`; 200 origins (10 s) later the flag clears
    assert_eq!(plain, steps as u64 + 199);
    // a missing sample at 100 drops the origins in flight (steps of them) and its own
    let gapped = first_warm(Some(100));
    assert_eq!(gapped, plain + steps as u64 + 1);
}

/// A channel carried by a carried channel warms up with it, not after it: its carrier's
/// path is valid once the carrier's parts are warm, and each scores its own limits.
#[test]
fn a_chain_of_carried_channels_warms_up_together() {
    let n = names(&["roll", "def", "mast"]);
    let spec = DirectSpec::default_for_horizons(0.05, false, &[0.5, 1.0]);
    let set = CarrySet::parse("def=roll:0.4,mast=def:0.5", &n, &[false; 3]).expect("carry");
    let mut s = ShipModel::direct(&[spec; 3], &[0.5, 1.0], set).expect("ship");
    let mut first = [None; 3];
    for t in 0..4000 {
        let [roll, def] = two_channels(t, 0.4);
        let mast = 0.5 * def + 0.1 * (t as f64 * 0.05 * 0.9).sin();
        s.step(&[roll, def, mast]);
        for (c, f) in first.iter_mut().enumerate() {
            if f.is_none() && s.is_warm(c) {
                *f = Some(t);
            }
        }
    }
    let [Some(roll), Some(def), Some(mast)] = first else {
        panic!("not all warm: {first:?}");
    };
    // 10 s of scored origins after the parts are warm, plus the longest step
    assert!(def > roll + 200, "def {def} roll {roll}");
    assert_eq!(mast, def, "the carried carrier and the channel it carries");
}
