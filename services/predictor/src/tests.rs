use super::*;
use swellcast_model::direct::{AnyChannelModel, DirectEstimator, DirectParams};
use swellcast_model::{Estimator, Forecaster, ModelSpec, Prediction};
use swellcast_service_kit::direct::{direct_spec_for, write_direct_params, DirectHeader};
use swellcast_service_kit::model::params_to_wire;
use swellcast_wire::ipc::zeroed;
use swellcast_wire::plan::{
    ChannelPlan, ModelChoice, ModelPlan, PointingPlan, PredictorPlan, SourcePlan, Speed,
};

fn plan() -> Plan {
    plan_with(ModelChoice::Paper)
}

fn plan_with(kind: ModelChoice) -> Plan {
    let ch = |n: &str, circular| ChannelPlan {
        name: n.into(),
        circular,
        model: ModelPlan {
            kind,
            ..ModelPlan::default()
        },
    };
    Plan {
        prefix: "t_".into(),
        flow: swellcast_wire::Flow::Lossless,
        dt: 0.05,
        channels: vec![ch("roll", false), ch("yaw", true)],
        horizons: vec![0.1, 0.5, 1.0],
        source: SourcePlan::Csv {
            path: "x.csv".into(),
            speed: Speed::Max,
        },
        predictor: PredictorPlan {
            deadline_ms: 5.0,
            lossless_wait_ms: 2000.0,
        },
        pointing: PointingPlan {
            target_azimuth_deg: 0.0,
            target_elevation_deg: 30.0,
        },
        heartbeat_ms: 1000,
        wait_for_recorders: 0,
        start_gate_ms: 1000,
        gate_attitude_subscribers: 0,
        gate_prediction_subscribers: 0,
        carry: String::new(),
    }
}

fn sample(k: u64, c: usize) -> f64 {
    let t = k as f64 * 0.05;
    if c == 0 {
        4.0 * (t * std::f64::consts::TAU / 6.0).sin() + 0.3 * (t * 1.7).cos()
    } else {
        (359.0 + 0.8 * t + 0.5 * (t * 0.9).sin()).rem_euclid(360.0)
    }
}

fn frame(k: u64) -> AttitudeFrame {
    let mut f: AttitudeFrame = zeroed();
    f.seq = k;
    f.sample_time = k as f64 * 0.05;
    f.channel_count = 2;
    f.values[0] = sample(k, 0);
    f.values[1] = sample(k, 1);
    f.valid = 0b11;
    f
}

/// The predictor fed in the pipeline's order (frame k, then the params through k that
/// the estimators publish for it) equals the model's offline composition: forecaster.step(z_k,
/// params_{k−1}) then estimator.update(z_k).
#[test]
fn equals_offline_composition_bit_for_bit() {
    let plan = plan();
    let mut p = Predictor::new(&plan, Duration::from_secs(10), 32).expect("plan");
    let specs: Vec<ModelSpec> = plan
        .channels
        .iter()
        .map(|c| spec_for(c, plan.dt).expect("spec"))
        .collect();
    let mut est: Vec<Estimator> = specs
        .iter()
        .map(|s| Estimator::new(s).expect("spec"))
        .collect();
    let mut offline_est: Vec<Estimator> = specs
        .iter()
        .map(|s| Estimator::new(s).expect("spec"))
        .collect();
    let mut offline_fc: Vec<Forecaster> = specs
        .iter()
        .map(|s| Forecaster::new(s, &plan.horizons).expect("spec"))
        .collect();
    let mut offline_out = vec![Prediction::default(); 3];
    let now = Instant::now();
    for k in 0..800u64 {
        let f = frame(k);
        p.on_frame(f, now);
        assert!(
            p.front_due(now),
            "frame {k} must be due once params through k-1 are in"
        );
        let mut set: PredictionSet = zeroed();
        assert!(p.predict_front(&mut set));
        for c in 0..2 {
            let params_prev = *offline_est[c].params();
            offline_fc[c].step(f.values[c], &params_prev, &mut offline_out);
            offline_est[c].update(f.values[c]);
            for (h, o) in offline_out.iter().enumerate() {
                let w = &set.channels[c].horizons[h];
                assert_eq!(
                    (
                        w.angle.to_bits(),
                        w.rate.to_bits(),
                        w.accel.to_bits(),
                        w.lo95.to_bits(),
                        w.hi50.to_bits()
                    ),
                    (
                        o.angle.to_bits(),
                        o.rate.to_bits(),
                        o.accel.to_bits(),
                        o.lo95.to_bits(),
                        o.hi50.to_bits()
                    ),
                    "k {k} channel {c} horizon {h}"
                );
            }
            assert_eq!(set.channels[c].quality & quality::STALE_PARAMS, 0);
            // the estimator process publishes params through k
            let mut w: ChannelParams = zeroed();
            params_to_wire(est[c].update(f.values[c]), k, c as u16, 0, &mut w);
            p.on_params(&w);
        }
        assert_eq!(set.name(0), "roll");
        assert_eq!(set.name(1), "yaw");
    }
    assert_eq!(p.counters.stale, 0);
}

#[test]
fn late_channel_is_flagged_stale_after_the_deadline_and_others_are_not() {
    let plan = plan();
    let wait = Duration::from_millis(5);
    let mut p = Predictor::new(&plan, wait, 32).expect("plan");
    let spec = spec_for(&plan.channels[0], plan.dt).expect("spec");
    let mut est = Estimator::new(&spec).expect("spec");
    let t0 = Instant::now();
    p.on_frame(frame(0), t0);
    let mut set: PredictionSet = zeroed();
    assert!(p.front_due(t0));
    assert!(p.predict_front(&mut set));
    // only channel 0 delivers its params through 0
    let mut w: ChannelParams = zeroed();
    params_to_wire(est.update(frame(0).values[0]), 0, 0, 0, &mut w);
    p.on_params(&w);
    p.on_frame(frame(1), t0);
    assert!(!p.front_due(t0), "channel 1 is missing: wait");
    assert_eq!(p.next_deadline(), Some(t0 + wait));
    assert!(p.front_due(t0 + wait), "deadline passed");
    let mut set: PredictionSet = zeroed();
    assert!(p.predict_front(&mut set));
    assert_eq!(set.channels[0].quality & quality::STALE_PARAMS, 0);
    assert_eq!(set.channels[0].params_through, 0);
    assert_ne!(set.channels[1].quality & quality::NO_PARAMS, 0);
    assert_eq!(p.counters.stale, 1);
}

#[test]
fn end_of_stream_passes_through_at_once() {
    let plan = plan();
    let mut p = Predictor::new(&plan, Duration::from_secs(10), 4).expect("plan");
    let mut eos = frame(7);
    eos.status = swellcast_wire::frame_status::END_OF_STREAM;
    p.on_frame(eos, Instant::now());
    assert!(p.front_due(Instant::now()));
    let mut set: PredictionSet = zeroed();
    assert!(p.predict_front(&mut set));
    assert!(set.is_end_of_stream());
    for k in 0..4 {
        p.on_frame(frame(k), Instant::now());
    }
    assert!(!p.has_room(), "bounded queue");
}

/// The wire message an estimator process would publish for `p` (written in place).
fn direct_wire(
    p: &swellcast_model::direct::DirectParams,
    through: u64,
    c: u16,
) -> Box<DirectChannelParams> {
    direct_wire_of(p, through, c, 0)
}

/// [`direct_wire`] from estimator `generation`.
fn direct_wire_of(
    p: &swellcast_model::direct::DirectParams,
    through: u64,
    c: u16,
    generation: u32,
) -> Box<DirectChannelParams> {
    let mut slot = Box::<DirectChannelParams>::new_uninit();
    let h = DirectHeader {
        through,
        channel: c,
        generation,
        stamps: Default::default(),
    };
    // SAFETY: the box is valid for one value and the writer initialises every field.
    unsafe {
        write_direct_params(slot.as_mut_ptr(), p, &h);
        slot.assume_init()
    }
}

/// One direct estimator per channel of `plan`, as the estimator processes build them.
fn direct_estimators(plan: &Plan) -> Vec<DirectEstimator> {
    plan.channels
        .iter()
        .map(|c| {
            DirectEstimator::new(&direct_spec_for(c, plan.dt, &plan.horizons).expect("spec"))
                .expect("spec")
        })
        .collect()
}

/// The direct model split across processes (estimator publishes params through k, the
/// predictor forecasts frame k with those through k − 1) equals `AnyChannelModel::step`
/// as `swellcast predict` runs it, bit for bit: warm-up, fallback and model phases, a
/// rejected (NaN) sample, a circular channel, the reliability horizon and the warm flag.
#[test]
fn direct_model_equals_any_channel_model_bit_for_bit() {
    let plan = plan_with(ModelChoice::Direct);
    let mut p = Predictor::new(&plan, Duration::from_secs(10), 32).expect("plan");
    let mut est = direct_estimators(&plan);
    let mut offline: Vec<AnyChannelModel> = plan
        .channels
        .iter()
        .map(|c| {
            let spec = ModelSpec::for_kind(swellcast_model::ModelKind::Direct, plan.dt, c.circular);
            AnyChannelModel::new(&spec, &plan.horizons).expect("spec")
        })
        .collect();
    let now = Instant::now();
    let (mut warm, mut modelled, mut rejected) = (0, 0, 0);
    for k in 0..2800u64 {
        let mut f = frame(k);
        if k == 900 {
            f.valid &= !1; // channel 0 invalid in this frame
        }
        p.on_frame(f, now);
        assert!(p.front_due(now), "frame {k}");
        let mut set: PredictionSet = zeroed();
        assert!(p.predict_front(&mut set));
        for c in 0..2 {
            let z = f.value(c);
            let m = &mut offline[c];
            m.step(z);
            let w = &set.channels[c];
            assert_eq!(w.model, swellcast_wire::model_kind::DIRECT);
            assert_eq!(
                w.quality & quality::WARMING_UP == 0,
                m.is_warm(),
                "k {k} c {c}"
            );
            assert_eq!(w.reliable_s, m.reliable_horizon_s(), "k {k} c {c}");
            for (h, o) in m.predictions().iter().enumerate() {
                let x = &w.horizons[h];
                let bits = |p: &[f64]| p.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&[
                        x.horizon_s,
                        x.angle,
                        x.rate,
                        x.accel,
                        x.sd,
                        x.lo95,
                        x.hi95,
                        x.lo50,
                        x.hi50
                    ]),
                    bits(&[
                        o.horizon_s,
                        o.angle,
                        o.rate,
                        o.accel,
                        o.sd,
                        o.lo95,
                        o.hi95,
                        o.lo50,
                        o.hi50
                    ]),
                    "k {k} channel {c} horizon {h}"
                );
                assert_eq!(x.flags, o.flags, "k {k} c {c} h {h}");
            }
            let flags = w.horizons[0].flags;
            warm += usize::from(m.is_warm());
            modelled += usize::from(flags & (ParamFlagsBits::HOLD) == 0);
            rejected += usize::from(flags & swellcast_model::ParamFlags::REJECTED != 0);
            // the estimator process publishes its params through k
            let w = direct_wire(est[c].update(z), k, c as u16);
            p.on_direct_params(&w);
        }
    }
    assert_eq!(p.counters.stale, 0);
    assert_eq!(rejected, 1, "the NaN sample");
    assert!(warm > 1000, "warm-up ends: {warm}");
    assert!(
        modelled > 100,
        "the model itself (not its hold) was compared: {modelled}"
    );
}

/// Flags under which the direct forecaster holds the last value.
struct ParamFlagsBits;
impl ParamFlagsBits {
    const HOLD: u32 =
        swellcast_model::ParamFlags::WARMING_UP | swellcast_model::ParamFlags::FALLBACK;
}

#[test]
fn direct_late_channel_is_stale_and_wrong_kind_params_are_rejected() {
    let plan = plan_with(ModelChoice::Direct);
    let wait = Duration::from_millis(5);
    let mut p = Predictor::new(&plan, wait, 32).expect("plan");
    let spec = direct_spec_for(&plan.channels[0], plan.dt, &plan.horizons).expect("spec");
    let mut est = DirectEstimator::new(&spec).expect("spec");
    let t0 = Instant::now();
    p.on_frame(frame(0), t0);
    let mut set: PredictionSet = zeroed();
    assert!(p.predict_front(&mut set));
    p.on_direct_params(&direct_wire(est.update(frame(0).values[0]), 0, 0));
    p.on_frame(frame(1), t0);
    assert!(!p.front_due(t0), "channel 1 is missing: wait");
    assert!(p.front_due(t0 + wait));
    let mut set: PredictionSet = zeroed();
    assert!(p.predict_front(&mut set));
    assert_eq!(set.channels[0].quality & quality::STALE_PARAMS, 0);
    assert_ne!(set.channels[1].quality & quality::NO_PARAMS, 0);
    // paper parameters on a direct pipeline, and an unknown channel: counted, not used
    let paper: ChannelParams = zeroed();
    p.on_params(&paper);
    p.on_direct_params(&direct_wire(est.params(), 1, 7));
    assert_eq!(p.counters.rejected, 2);
}

/// A restarted estimator (generation 1, from nothing) does not put its channel on the
/// hold: until its own estimates settle, the predictor forecasts with generation 0's
/// last settled estimate (flagged stale), bit for bit as a forecaster given that
/// estimate would; then it takes the new generation's.
#[test]
fn a_restarted_direct_estimator_hands_over_once_settled() {
    use swellcast_model::direct::{DirectForecaster, DirectPrediction, MAX_REPORTED};
    let plan = plan_with(ModelChoice::Direct);
    let mut p = Predictor::new(&plan, Duration::from_secs(10), 32).expect("plan");
    let spec = direct_spec_for(&plan.channels[0], plan.dt, &plan.horizons).expect("spec");
    let mut est = DirectEstimator::new(&spec).expect("spec");
    let mut other = DirectEstimator::new(
        &direct_spec_for(&plan.channels[1], plan.dt, &plan.horizons).expect("spec"),
    )
    .expect("spec");
    let mut twin = DirectForecaster::new(&spec, &plan.horizons).expect("spec");
    let mut twin_out = [DirectPrediction::default(); MAX_REPORTED];
    let restart = 1515u64; // at 2.8 on the sine: far from the first sample (0.3)
    let mut held = None;
    let (mut handed, mut own_after) = (0, 0);
    // 1 s forecasts from the new generation's own estimates: (predicted, frame predicted)
    let mut own_forecasts = Vec::new();
    let now = Instant::now();
    for k in 0..restart + 900 {
        let f = frame(k);
        p.on_frame(f, now);
        assert!(p.front_due(now), "frame {k}");
        let mut set: PredictionSet = zeroed();
        assert!(p.predict_front(&mut set));
        let w = &set.channels[0];
        if k == restart {
            est = DirectEstimator::new(&spec).expect("spec"); // the restarted process
        }
        match held {
            Some(h) if w.quality & quality::STALE_PARAMS != 0 => {
                // forecast with generation 0's estimate through restart − 1
                twin.step(f.values[0], &h, &mut twin_out);
                assert_eq!(w.params_through, restart - 1, "k {k}");
                assert_eq!(w.quality & quality::WARMING_UP, 0, "k {k}");
                let x = &w.horizons[2];
                assert_eq!(x.angle.to_bits(), twin_out[2].angle.to_bits(), "k {k}");
                assert_eq!(x.flags & ParamFlagsBits::HOLD, 0, "a model forecast, k {k}");
                handed += 1;
            }
            _ => {
                twin.step(f.values[0], &DirectParams::empty(), &mut twin_out);
                if k > restart {
                    assert_eq!(w.quality & quality::STALE_PARAMS, 0, "k {k}");
                    assert_eq!(w.params_through, k - 1);
                    own_after += 1;
                    own_forecasts.push((w.horizons[2].angle, k + 20));
                }
            }
        }
        let generation = u32::from(k >= restart);
        let q = est.update(f.values[0]);
        if k + 1 == restart {
            assert!(
                !q.uses_fallback(),
                "generation 0 settled before the restart"
            );
            held = Some(*q);
        }
        p.on_direct_params(&direct_wire_of(q, k, 0, generation));
        p.on_direct_params(&direct_wire(other.update(f.values[1]), k, 1));
    }
    // the new estimator is unsettled until its warm-up (30 s = 600 frames) ends
    assert!((550..=620).contains(&handed), "hand-over frames: {handed}");
    assert!(own_after > 250, "then its own estimates: {own_after}");
    // and its estimates forecast the predictor's channel as well as they do the
    // estimator's own: a regressor relative to the first sample each process saw would
    // offset them by β_level × the difference of the two first samples
    let sq: f64 = own_forecasts
        .iter()
        .map(|&(a, k)| (a - sample(k, 0)).powi(2))
        .sum();
    let rms = (sq / own_forecasts.len() as f64).sqrt();
    assert!(
        rms < 0.05,
        "1 s forecast rms {rms} from the restarted estimator's parameters"
    );
}

/// A carried channel (the yaw carried by the roll): the estimators estimate the roll and
/// the yaw's residual, the predictor combines, and the result equals `ShipModel` offline
/// bit for bit, with the combined one-step sd as `sigma_a`; while the roll's sensor is
/// out (5 s of frames with the roll invalid) the yaw falls back to its own safe
/// predictor, flagged FALLBACK and not INVALID_SAMPLE; when the roll's parameters stop
/// arriving, the yaw is flagged stale with it.
#[test]
fn a_carried_channel_equals_the_ship_model_falls_back_and_inherits_its_carriers_staleness() {
    let mut plan = plan_with(ModelChoice::Direct);
    plan.carry = "yaw=roll:0.05".into();
    let wait = Duration::from_millis(5);
    let mut p = Predictor::new(&plan, wait, 32).expect("plan");
    let carry = plan.carry_set().expect("carry");
    let mut est = direct_estimators(&plan);
    let specs: Vec<ModelSpec> = plan
        .channels
        .iter()
        .map(|c| ModelSpec::for_kind(swellcast_model::ModelKind::Direct, plan.dt, c.circular))
        .collect();
    let mut ship =
        swellcast_model::ShipModel::new(&specs, &plan.horizons, carry.clone()).expect("ship");
    let now = Instant::now();
    let mut warm = 0;
    let roll_out = 2000..2100u64;
    for k in 0..2400u64 {
        let mut f = frame(k);
        if roll_out.contains(&k) {
            f.valid = 0b10;
        }
        p.on_frame(f, now);
        let mut set: PredictionSet = zeroed();
        assert!(p.front_due(now));
        assert!(p.predict_front(&mut set));
        let values = [f.value(0), f.value(1)];
        ship.step(&values);
        let w = &set.channels[1];
        assert_eq!(
            w.quality & quality::WARMING_UP == 0,
            ship.is_warm(1),
            "k {k}"
        );
        let fallback = w.horizons[0].flags & swellcast_model::direct::DirectFlags::FALLBACK != 0;
        // (after the outage the yaw's residual model may fall back itself for a while)
        if (1000..roll_out.end).contains(&k) {
            assert_eq!(fallback, roll_out.contains(&k), "k {k}");
        }
        if roll_out.contains(&k) {
            assert_ne!(set.channels[0].quality & quality::INVALID_SAMPLE, 0);
            assert_eq!(w.quality & quality::INVALID_SAMPLE, 0, "k {k}");
            assert_eq!(
                w.horizons[0].flags & swellcast_model::direct::DirectFlags::REJECTED,
                0
            );
        }
        for (h, o) in ship.predictions(1).iter().enumerate() {
            let x = &w.horizons[h];
            assert_eq!(
                [x.angle.to_bits(), x.sd.to_bits(), x.rate.to_bits()],
                [o.angle.to_bits(), o.sd.to_bits(), o.rate.to_bits()],
                "k {k} h {h}"
            );
        }
        if ship.is_warm(1) {
            warm += 1;
            assert!(
                w.sigma_a.is_finite() && w.sigma_a < x_sd(w),
                "k {k}: {}",
                w.sigma_a
            );
        }
        for (c, e) in est.iter_mut().enumerate() {
            let z = carry.residual(c, &values, plan.channels[c].circular);
            let wire = direct_wire(e.update(z), k, c as u16);
            p.on_direct_params(&wire);
        }
    }
    assert!(warm > 1000, "warm: {warm}");
    assert_eq!(p.counters.stale, 0);
    // the roll's estimator falls silent: after the deadline both channels are stale
    let later = now + Duration::from_millis(50);
    for k in 2400..2410u64 {
        let f = frame(k);
        p.on_frame(f, now);
        let mut set: PredictionSet = zeroed();
        assert!(p.front_due(later));
        assert!(p.predict_front(&mut set));
        // frame k needs the parameters through k − 1: the roll's stop after 2399
        let stale = |c: usize| set.channels[c].quality & quality::STALE_PARAMS != 0;
        assert_eq!((stale(0), stale(1)), (k > 2400, k > 2400), "k {k}");
        let z = carry.residual(1, &[f.value(0), f.value(1)], true);
        p.on_direct_params(&direct_wire(est[1].update(z), k, 1));
    }
}

/// The largest reported horizon's sd (the one-step sd is below it).
fn x_sd(w: &swellcast_wire::ChannelForecast) -> f64 {
    w.horizons[2].sd
}
