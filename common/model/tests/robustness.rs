//! Bad and degenerate input: no panic, no non-finite output, every event counted.

use swellcast_model::*;

const DT: f64 = 0.05;
const H: [f64; 3] = [0.25, 0.5, 1.0];

fn assert_sane(preds: &[Prediction], k: usize) {
    for p in preds {
        for v in [
            p.angle, p.rate, p.accel, p.sd, p.lo95, p.hi95, p.lo50, p.hi50,
        ] {
            assert!(v.is_finite(), "sample {k}: {p:?}");
        }
        assert!(p.sd >= 0.0);
        assert!(
            p.lo95 <= p.lo50 && p.lo50 <= p.angle && p.angle <= p.hi50 && p.hi50 <= p.hi95,
            "sample {k}: {p:?}"
        );
    }
}

/// A sea-like test signal: two incommensurate swells plus deterministic pseudo-noise.
fn sea(k: usize) -> f64 {
    let t = k as f64 * DT;
    let noise = (((k as f64) * 12.9898).sin() * 43758.5453).fract() * 0.01;
    3.0 * (t * 1.05).sin() + 1.2 * (t * 0.71 + 0.3).sin() + noise
}

fn paper(circular: bool) -> ChannelModel {
    ChannelModel::new(&ModelSpec::paper(DT, circular), &H).unwrap()
}

#[test]
fn non_finite_samples_are_rejected_counted_and_leave_the_state_unchanged() {
    let mut with_bad = paper(false);
    let mut clean = paper(false);
    let mut rejected = 0;
    for k in 0..3000 {
        let z = sea(k);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            if k % 397 == 11 {
                let p = with_bad.step(bad).to_vec();
                rejected += 1;
                assert!(p.iter().all(|p| p.flags & ParamFlags::REJECTED != 0));
                assert_sane(&p, k);
            }
        }
        let got = with_bad.step(z).to_vec();
        let want = clean.step(z).to_vec();
        assert_eq!(got, want, "sample {k}: rejected samples changed the state");
        assert_sane(&got, k);
    }
    let (e, f) = with_bad.counters();
    assert_eq!((e.rejected, f.rejected), (rejected, rejected));
    assert_eq!(with_bad.estimator().accepted(), 3000);
}

#[test]
fn blow_up_is_reset_counted_and_recovers() {
    // A corrupted sample of 1e200° overflows W² and ωᵀPω: the RLS must reset, the
    // forecaster's filter restart, and both recover once the sample has left the lags.
    let n = 6000;
    let spike_at = 1000;
    let mut hit = paper(false);
    let mut clean = paper(false);
    let (mut err_hit, mut err_clean, mut count) = (0.0, 0.0, 0);
    for k in 0..n {
        let z = if k == spike_at { 1e200 } else { sea(k) };
        let p = hit.step(z).to_vec();
        let c = clean.step(sea(k)).to_vec();
        assert_sane(&p, k);
        // Score the 0.25 s forecast (5 samples) over the last 2000 samples.
        if k >= n - 2000 && k + 5 < n {
            err_hit += (p[0].angle - sea(k + 5)).powi(2);
            err_clean += (c[0].angle - sea(k + 5)).powi(2);
            count += 1;
        }
    }
    let (e, f) = hit.counters();
    assert!(e.resets >= 1, "{e:?}");
    assert!(f.resets >= 1, "{f:?}");
    let (rh, rc) = (
        (err_hit / count as f64).sqrt(),
        (err_clean / count as f64).sqrt(),
    );
    assert!(
        rh < 1.5 * rc + 1e-3,
        "after the spike RMS {rh} vs clean {rc}"
    );
}

#[test]
fn constants_steps_and_quantised_data_stay_finite() {
    type Signal = Box<dyn Fn(usize) -> f64>;
    let signals: Vec<(&str, Signal)> = vec![
        ("zero", Box::new(|_| 0.0)),
        ("constant 45", Box::new(|_| 45.0)),
        ("constant 1e6", Box::new(|_| 1e6)),
        ("step", Box::new(|k| if k < 700 { 0.0 } else { 10.0 })),
        (
            "steps every 100",
            Box::new(|k| ((k / 100) % 2) as f64 * 5.0),
        ),
        (
            "quantised 0.01",
            Box::new(|k| (sea(k) * 100.0).round() / 100.0),
        ),
        ("quantised 1.0", Box::new(|k| sea(k).round())),
        ("ramp", Box::new(|k| k as f64 * 0.01)),
        (
            "alternating",
            Box::new(|k| if k % 2 == 0 { 1.0 } else { -1.0 }),
        ),
    ];
    for (name, f) in &signals {
        for spec in [
            ModelSpec::paper(DT, false),
            ModelSpec {
                forgetting: 0.99,
                ..ModelSpec::paper(DT, false)
            },
            ModelSpec {
                diff: 1,
                ar_order: 12,
                ma_order: 4,
                ..ModelSpec::paper(DT, false)
            },
        ] {
            let mut m = ChannelModel::new(&spec, &H).unwrap();
            for k in 0..5000 {
                let p = m.step(f(k));
                assert_sane(p, k);
            }
            let (e, fc) = m.counters();
            assert_eq!(e.rejected + fc.rejected, 0, "{name}");
        }
    }
}

#[test]
fn constant_input_is_predicted_exactly_with_zero_spread() {
    let mut m = paper(false);
    for k in 0..1000 {
        let p = m.step(12.5).to_vec();
        if k > 3 {
            for p in &p {
                assert_eq!((p.angle, p.rate, p.accel, p.sd), (12.5, 0.0, 0.0, 0.0));
            }
        }
    }
}

#[test]
fn heading_wraps_and_predictions_stay_in_0_360() {
    // A steady turn of 3°/s plus a yaw oscillation, crossing north many times.
    let mut m = paper(true);
    let truth = |k: usize| 350.0 + 3.0 * k as f64 * DT + 2.0 * (k as f64 * DT * 0.9).sin();
    let mut worst: f64 = 0.0;
    for k in 0..8000 {
        let p = m.step(wrap_360(truth(k))).to_vec();
        assert_sane(&p, k);
        for p in &p {
            assert!((0.0..360.0).contains(&p.angle), "{p:?}");
        }
        if m.is_warm() && k + 20 < 8000 {
            let want = wrap_360(truth(k + 20));
            let d = (p[2].angle - want + 540.0).rem_euclid(360.0) - 180.0;
            worst = worst.max(d.abs());
        }
    }
    // 1 s ahead on a 2° yaw at 0.9 rad/s: the quadratic-forecast limit is a few tenths.
    assert!(worst < 1.0, "worst 1 s heading error {worst}°");
}

#[test]
fn the_papers_non_invertible_estimate_is_repaired_and_the_filter_stays_stable() {
    // Pitch, N = 400, MA(2): θ = (1.1610, −0.1557), root of θ(B) at B ≈ 0.994.
    let theta = [1.1610, -0.1557];
    assert!(!is_invertible(&theta));
    let spec = ModelSpec::paper(DT, false);
    let mut f = Forecaster::new(&spec, &H).unwrap();
    let params = ModelParams::fixed(&theta, 0.01);
    let mut out = [Prediction::default(); 3];
    // The unrepaired one-step filter (19) run alongside, for contrast.
    let (mut zh, mut a, mut naive_one_step) = ([0.0f64; 3], [0.0f64; 2], None::<f64>);
    let mut naive_max: f64 = 0.0;
    let mut repaired_max: f64 = 0.0;
    for k in 0..20_000 {
        let z = sea(k);
        f.step(z, &params, &mut out);
        assert!(out.iter().all(|p| p.flags & ParamFlags::REPAIRED != 0));
        assert_sane(&out, k);
        repaired_max = repaired_max.max((z - f.one_step()).abs());
        let ak = naive_one_step.map_or(0.0, |o| z - o);
        zh = [z, zh[0], zh[1]];
        a = [ak, a[0]];
        naive_one_step =
            Some(3.0 * zh[0] - 3.0 * zh[1] + zh[2] - theta[0] * a[0] - theta[1] * a[1]);
        naive_max = naive_max.max(ak.abs());
    }
    assert_eq!(f.counters().repairs, 20_000);
    assert!(repaired_max < 10.0, "repaired filter error {repaired_max}");
    assert!(
        naive_max > 1e6,
        "the unrepaired filter should diverge ({naive_max})"
    );
}

#[test]
fn absurd_but_finite_magnitudes_never_produce_non_finite_output() {
    // Samples near f64::MAX overflow every intermediate (3z, W², ωᵀPω, l²·b2): the model
    // must still answer with finite numbers, counting resets, and keep running.
    let spec = ModelSpec::paper(DT, false);
    let mut m = ChannelModel::new(&spec, &[0.05, 1.0, 500.0]).unwrap();
    for k in 0..3000 {
        let z = match k % 500 {
            100 => f64::MAX,
            101 => -f64::MAX,
            102 => 1e300,
            _ => sea(k),
        };
        let p = m.step(z).to_vec();
        for p in &p {
            for v in [
                p.angle, p.rate, p.accel, p.sd, p.lo95, p.hi95, p.lo50, p.hi50,
            ] {
                assert!(v.is_finite(), "sample {k}: {p:?}");
            }
        }
    }
    let (e, f) = m.counters();
    assert!(e.resets > 0 && f.resets > 0, "{e:?} {f:?}");
}
