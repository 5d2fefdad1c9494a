use super::*;
use crate::direct::{DirectFlags, DirectSpec};
use crate::{Prediction, ShipModel};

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

/// A carrier's outage (10 s of its samples missing) while the carried channel's own
/// read on: the channel falls back to the hold of its own samples, flagged FALLBACK (not
/// REJECTED), with the hold's own scored limits; it counts each sample and returns to the
/// combined model afterwards. A missing sample of its own repeats the last predictions,
/// flagged REJECTED.
#[test]
fn a_carriers_outage_falls_back_to_the_channels_own_hold() {
    let mut s = ship("def=roll:0.4");
    let (out, back) = (2500..2700, 3600);
    let l = 20; // 1.0 s, the second reported horizon
    let mut hold_sq = (0.0, 0usize);
    let mut before = None;
    for t in 0..4000 {
        let mut v = two_channels(t, 0.4);
        if out.contains(&t) {
            v[0] = f64::NAN;
        }
        if t == 3000 {
            v[1] = f64::NAN;
        }
        if (500..2500).contains(&t) {
            let e = two_channels(t + l, 0.4)[1] - two_channels(t, 0.4)[1];
            hold_sq = (hold_sq.0 + e * e, hold_sq.1 + 1);
        }
        s.step(&v);
        let p = s.predictions(1)[1];
        if out.contains(&t) {
            assert_eq!(p.flags & DirectFlags::REJECTED, 0, "t {t}");
            assert_ne!(p.flags & DirectFlags::FALLBACK, 0, "t {t}");
            assert_eq!(
                (p.angle, p.rate, p.accel),
                (v[1], 0.0, 0.0),
                "the hold, t {t}"
            );
            let hold_rms = (hold_sq.0 / hold_sq.1 as f64).sqrt();
            assert!(
                (p.sd / hold_rms - 1.0).abs() < 0.3,
                "t {t}: sd {} against the hold's rms error {hold_rms}",
                p.sd
            );
        }
        if t == 2999 {
            before = Some(p);
        }
        if t == 3000 {
            assert_ne!(p.flags & DirectFlags::REJECTED, 0);
            let b = before.expect("the sample before");
            assert_eq!((p.angle, p.sd), (b.angle, b.sd), "repeated");
        }
        if t >= back {
            assert_eq!(
                p.flags & (DirectFlags::REJECTED | DirectFlags::FALLBACK),
                0,
                "t {t}"
            );
        }
    }
    assert!(s.is_warm(1) && s.predictions(1)[0].sd.is_finite());
    let c = s.carry_counters(1).expect("carried");
    assert_eq!((c.carrier_missing, c.rejected), (200, 1));
}

/// A carried heading whose carrier is out carries its own rate of turn forward (a ship
/// in a 0.5 °/s turn: 0.5° in 1 s), wrapped into [0, 360).
#[test]
fn a_carried_heading_falls_back_to_its_own_rate_of_turn() {
    let n = names(&["roll", "yaw"]);
    let level = DirectSpec::default_for_horizons(0.05, false, &[0.5, 1.0]);
    let heading = DirectSpec::default_for_horizons(0.05, true, &[0.5, 1.0]);
    let set = CarrySet::parse("yaw=roll:0.05", &n, &[false, true]).expect("carry");
    let mut s = ShipModel::direct(&[level, heading], &[0.5, 1.0], set).expect("ship");
    for t in 0..3000 {
        let mut v = two_channels(t, 0.0);
        let yaw = (350.0 + 0.5 * t as f64 * 0.05).rem_euclid(360.0);
        v[1] = yaw;
        if t >= 2900 {
            v[0] = f64::NAN;
        }
        s.step(&v);
        if t >= 2900 {
            let p = s.predictions(1)[1];
            assert_ne!(p.flags & DirectFlags::FALLBACK, 0, "t {t}");
            let ahead = (yaw + 0.5).rem_euclid(360.0);
            assert!((p.angle - ahead).abs() < 1e-9, "t {t}: {} {ahead}", p.angle);
            assert!((p.rate - 0.5).abs() < 1e-9 && p.accel.abs() < 1e-9, "t {t}");
            assert!(p.sd.is_finite(), "t {t}");
        }
    }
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
            sd: &[],
            flags: 0,
            safe: false,
        };
        let k = Part {
            path: &carrier,
            sd: &[],
            flags: 0,
            safe: false,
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

/// The pipeline's default carries (launch/config/simulator.toml) on degenerate input:
/// constants, steps, quantised data, scattered NaNs on a carrier and a carried channel,
/// a carrier's 10 s outage, then a sine: never a non-finite or runaway prediction on any
/// channel, a heading always in [0, 360), and every missing sample counted.
#[test]
fn degenerate_inputs_never_diverge_with_the_default_carries() {
    let n = names(&[
        "pitch",
        "roll",
        "yaw",
        "def_bow",
        "def_transverse",
        "def_mast",
    ]);
    let headings = [false, false, true, false, false, false];
    let set = CarrySet::parse(
        "yaw=roll:0.0476514,def_bow=pitch:0.0093942,def_transverse=roll:0.00386322,\
         def_mast=def_transverse:0.475257+roll:0.00110566",
        &n,
        &headings,
    )
    .expect("the default carries");
    let hs = [0.25, 1.0];
    let specs: Vec<DirectSpec> = headings
        .iter()
        .map(|&c| DirectSpec::default_for_horizons(0.05, c, &hs))
        .collect();
    let mut s = ShipModel::direct(&specs, &hs, set).expect("ship");
    let mut dither = 1u64;
    let (mut nan_roll, mut nan_def_t) = (0u64, 0u64);
    for k in 0..6000u64 {
        let t = k as f64 * 0.05;
        let mut v = [0.0f64; 6];
        for (c, x) in v.iter_mut().enumerate() {
            let a = 1.0 + c as f64;
            *x = match k {
                0..=999 => 2.5 * a,
                1000..=1999 => 7.5 * a,
                2000..=3999 => {
                    dither = dither.wrapping_mul(6364136223846793005).wrapping_add(1);
                    let d = (dither >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                    ((a * (0.9 * t + c as f64).sin() + 0.01 * d) * 100.0).round() / 100.0
                }
                _ => a * (1.1 * t + c as f64).sin(),
            };
        }
        v[2] = (v[2] * 10.0 + 0.3 * t).rem_euclid(360.0);
        if (4000..4200).contains(&k) || (k > 4200 && k % 50 == 0) {
            v[1] = f64::NAN;
            nan_roll += 1;
        }
        if k > 2000 && k % 70 == 0 {
            v[4] = f64::NAN;
            nan_def_t += 1;
        }
        s.step(&v);
        for c in 0..6 {
            for p in s.predictions(c) {
                assert!(
                    p.angle.is_finite() && p.rate.is_finite() && p.accel.is_finite(),
                    "{k} channel {c}: {p:?}"
                );
                if c == 2 {
                    assert!((0.0..360.0).contains(&p.angle), "{k}: {p:?}");
                } else {
                    assert!(p.angle.abs() < 100.0, "runaway at {k} channel {c}: {p:?}");
                }
            }
        }
    }
    for c in 0..6 {
        assert!(s.is_warm(c), "channel {c} warm at the end");
    }
    // def_transverse's own NaNs are its rejections; the roll's are its carried channels'
    // fall-backs, and def_mast's (def_transverse carries it) both.
    let roll = s.counters(1).0;
    assert_eq!(roll.rejected, nan_roll);
    for c in [2, 4] {
        let cc = s.carry_counters(c).expect("carried");
        let own = if c == 4 { nan_def_t } else { 0 };
        assert_eq!(cc.rejected, own, "channel {c}");
        assert!(cc.carrier_missing >= nan_roll - own, "channel {c}: {cc:?}");
    }
}

/// The moderate preset's roll and the yaw it carries (simulated, seed 1, 1800 s), channel
/// `blank` (0 the roll, 1 the yaw) missing for 10 s every 120 s from 400 s: the yaw's
/// 0.5 s predictions, its truth, the samples at which the outages end, and how many
/// samples after that the short bank's span has refilled.
fn yaw_outages(blank: usize) -> (Vec<Prediction>, Vec<f64>, Vec<usize>, usize) {
    use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};
    let cfg = SeaConfig::preset("moderate").expect("moderate preset");
    let mut sea = SeaGenerator::new(&cfg, 1).expect("moderate sea");
    let (roll, yaw) = (
        cfg.channel_index("roll").expect("roll"),
        cfg.channel_index("yaw").expect("yaw"),
    );
    let n = names(&["roll", "yaw"]);
    let h = [0.5, 1.0];
    let specs = [
        DirectSpec::default_for_horizons(0.05, false, &h),
        DirectSpec::default_for_horizons(0.05, true, &h),
    ];
    let set = CarrySet::parse("yaw=roll:0.0476514", &n, &[false, true]).expect("carry");
    let mut s = ShipModel::direct(&specs, &h, set).expect("ship");
    let (total, first, every, gap) = (36000, 8000, 2400, 200);
    let out = |t: usize| t >= first && (t - first) % every < gap;
    let mut truth = Vec::with_capacity(total);
    let mut preds = Vec::with_capacity(total);
    let mut sample = SeaSample::default();
    for t in 0..total {
        sea.next(&mut sample);
        let mut v = [sample.measured[roll], sample.measured[yaw]];
        if out(t) {
            v[blank] = f64::NAN;
        }
        truth.push(sample.truth[yaw].angle);
        s.step(&v);
        preds.push(s.predictions(1)[0]);
    }
    let ends = (first + gap..total - every).step_by(every).collect();
    (preds, truth, ends, specs[1].short_span_samples())
}

/// Pooled over the outages ending at `ends`, the 0.5 s (10-sample) predictions made from
/// `a` to `b` samples after each: rms error, rms sd and the 95 % limits' coverage, the
/// truth unwrapped against the prediction.
fn zone(preds: &[Prediction], truth: &[f64], ends: &[usize], a: usize, b: usize) -> [f64; 3] {
    let (mut se, mut sv, mut hits, mut m) = (0.0, 0.0, 0, 0);
    for k in ends.iter().flat_map(|e| e + a..e + b) {
        let e = (preds[k].angle - truth[k + 10] + 540.0).rem_euclid(360.0) - 180.0;
        se += e * e;
        sv += preds[k].sd * preds[k].sd;
        hits += usize::from(e.abs() <= 1.959964 * preds[k].sd);
        m += 1;
    }
    let m = m as f64;
    [(se / m).sqrt(), (sv / m).sqrt(), hits as f64 / m]
}

/// The roll out for 10 s while the yaw it carries reads on: once the roll is back the
/// residual and the roll serve their restart banks (one second after the gap, until
/// their short banks' spans have refilled) and the yaw combines them, flagged RESTART,
/// with the parts' limits in quadrature. Before (session 26) the yaw served its own safe
/// predictor there, 4× the error (outages: 0.060° rms at 0.5 s 5–15 s after, against
/// 0.014° combined); combined with the scored limits its 95 % limits covered 76 %.
#[test]
fn a_restarting_carrier_is_combined_with_its_own_limits() {
    let (preds, truth, ends, refilled) = yaw_outages(0);
    for &e in &ends {
        for (k, p) in preds.iter().enumerate().take(e + refilled).skip(e + 20) {
            assert_eq!(
                p.flags & (DirectFlags::RESTART | DirectFlags::FALLBACK),
                DirectFlags::RESTART,
                "the restart banks combined at {k}"
            );
        }
    }
    let [er, sr, c95] = zone(&preds, &truth, &ends, 30, refilled);
    let [es, _, _] = zone(&preds, &truth, &ends, 1200, 2200);
    // measured: 1.89× the steady error, sd / error 0.95, cov95 0.943
    assert!(er < 2.5 * es, "restarting: error {er}, steady {es}");
    assert!(
        sr > 0.8 * er && sr < 1.3 * er,
        "restarting: sd {sr}, error {er}"
    );
    assert!(c95 > 0.9, "restarting: 95 % limits cover {c95}");
}

/// The yaw's own sensor out for 10 s: after it its residual (which had the gap too)
/// serves its safe predictor, the rate of turn of the samples since the gap, then its
/// restart bank; the limits are the parts' in quadrature and those origins are not
/// scored. With the combination's scored limits (outages, seeds 1–4) the 0.5 s 95 %
/// limits covered 82 % for 5 s after the gap, then, the errors after the gap scored,
/// 99 % 15–30 s after; and before the safe predictor's slope ignored the gap's imputed
/// values, 50 % for 5 s (0.17° rms against 0.036°).
#[test]
fn after_its_own_long_gap_a_carried_channel_has_the_parts_limits() {
    let (preds, truth, ends, _) = yaw_outages(1);
    let [e5, s5, c5] = zone(&preds, &truth, &ends, 0, 100);
    let [e30, s30, c30] = zone(&preds, &truth, &ends, 300, 600);
    let [es, _, _] = zone(&preds, &truth, &ends, 1200, 2200);
    // measured: 0-5 s 3.9× the steady error, cov95 0.943; 15-30 s 0.946 (0.83 and 0.989
    // with the scored limits)
    assert!(
        e5 < 5.0 * es,
        "0-5 s after the gap: error {e5}, steady {es}"
    );
    assert!(
        c5 > 0.9,
        "0-5 s after: 95 % limits cover {c5} (sd {s5}, error {e5})"
    );
    assert!(
        c30 < 0.975,
        "15-30 s after: 95 % limits cover {c30} (sd {s30}, error {e30})"
    );
}
