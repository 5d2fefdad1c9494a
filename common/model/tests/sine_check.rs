//! The paper's §6 check: a 6 s sine, Δt = 0.05 s, predicted l = 10 (0.5 s) ahead.
//! The paper says position, rate and acceleration come out "essentially without error";
//! docs/model.md records what this implementation gets (printed with --nocapture).

use swellcast_model::{ChannelModel, ModelSpec, ParamFlags};

const DT: f64 = 0.05;
const AMP: f64 = 10.0;
const PERIOD: f64 = 6.0;

struct Rms {
    angle: f64,
    rate: f64,
    accel: f64,
    n: usize,
}

/// RMS errors of the paper model after warm-up over `seconds` of the sine.
fn sine_errors(spec: ModelSpec, seconds: f64) -> Rms {
    let w = std::f64::consts::TAU / PERIOD;
    let h = 0.5;
    let mut model = ChannelModel::new(&spec, &[h]).expect("valid spec");
    let (mut ea, mut er, mut ec, mut n) = (0.0, 0.0, 0.0, 0usize);
    let steps = (seconds / DT).round() as usize;
    for k in 0..steps {
        let t = k as f64 * DT;
        let p = model.step(AMP * (w * t).sin())[0];
        if !model.is_warm() {
            continue;
        }
        assert_eq!(p.flags & ParamFlags::WARMING_UP, 0);
        let tt = t + h;
        ea += (p.angle - AMP * (w * tt).sin()).powi(2);
        er += (p.rate - AMP * w * (w * tt).cos()).powi(2);
        ec += (p.accel + AMP * w * w * (w * tt).sin()).powi(2);
        n += 1;
    }
    let r = |s: f64| (s / n as f64).sqrt();
    Rms {
        angle: r(ea),
        rate: r(er),
        accel: r(ec),
        n,
    }
}

#[test]
fn paper_sine_check_errors_stay_below_the_quadratic_forecast_limit() {
    let spec = ModelSpec::paper(DT, false);
    let e = sine_errors(spec, 120.0);
    let w = std::f64::consts::TAU / PERIOD;
    println!(
        "sine check (paper model, l = 10, {} predictions after warm-up): RMS error angle {:.3e}° \
         ({:.2e} of amplitude), rate {:.3e}°/s ({:.2e} of {:.3}), accel {:.3e}°/s² ({:.2e} of {:.3})",
        e.n,
        e.angle,
        e.angle / AMP,
        e.rate,
        e.rate / (AMP * w),
        AMP * w,
        e.accel,
        e.accel / (AMP * w * w),
        AMP * w * w
    );
    assert!(e.n > 1500);
    // Why these bounds: for p = 3 the forecast is eventually quadratic in l (eq. 14), so
    // even perfect parameters cannot follow a sine exactly. The natural yardstick is the
    // Taylor quadratic at K, whose errors at h = 0.5 s are the third-order remainders
    // A(ωh)³/6 (angle), Aω(ωh)²/2 (rate) and Aω²(ωh) (accel): 0.239°, 1.44°/s, 5.74°/s².
    // We measure 0.173°, 1.02°/s, 4.05°/s² (72 %, 71 %, 70 % of those); asserting the
    // remainders leaves ~40 % margin and fails on any real regression (a wrong sign in
    // eq. 12 or 15 gives errors of the order of the amplitude).
    let wh = w * 0.5;
    assert!(e.angle < AMP * wh.powi(3) / 6.0, "angle {}", e.angle);
    assert!(e.rate < AMP * w * wh.powi(2) / 2.0, "rate {}", e.rate);
    assert!(e.accel < AMP * w * w * wh, "accel {}", e.accel);
}

/// The findings docs/model.md reports beside the headline figures: on a pure sine the
/// truncated MA(2) of eq. (9) is non-invertible at almost every update (W = Δ³z is a sine,
/// whose AR has unit roots), more MA terms help only a little, and p = 2 (an eventually
/// linear forecast) is several times worse. Printed with --nocapture.
#[test]
fn sine_variants_behave_as_documented() {
    let w = std::f64::consts::TAU / PERIOD;
    let run = |p: usize, m: usize, q: usize| {
        let spec = ModelSpec {
            diff: p,
            ar_order: m,
            ma_order: q,
            ..ModelSpec::paper(DT, false)
        };
        let e = sine_errors(spec, 120.0);
        let mut model = ChannelModel::new(&spec, &[0.5]).unwrap();
        for k in 0..2400 {
            model.step(AMP * (w * k as f64 * DT).sin());
        }
        let (est, _) = model.counters();
        println!(
            "p={p} M={m} q={q}: RMS angle {:.3e}° rate {:.3e}°/s accel {:.3e}°/s²; {est:?}",
            e.angle, e.rate, e.accel
        );
        (e, est)
    };
    let (paper, est) = run(3, 5, 2);
    assert!(est.repairs > 2300, "{est:?}");
    for q in [3, 4] {
        let (e, _) = run(3, 5, q);
        assert!(
            e.angle <= paper.angle && e.angle >= 0.75 * paper.angle,
            "q = {q}"
        );
    }
    let (p2, _) = run(2, 5, 2);
    assert!(p2.angle > 3.0 * paper.angle);
    let (m8, _) = run(3, 8, 4);
    assert!(m8.angle < paper.angle);
}
