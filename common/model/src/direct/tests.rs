#![allow(clippy::needless_range_loop)] // index arithmetic k + l is the point here

//! Behavioural tests of the whole direct channel: the paper's sine, degenerate inputs,
//! a drifting and turning heading across north, and an AR(2) sea against its exact
//! optimum. Each would fail if the model regressed (they compare against fixed
//! physical tolerances, not against recorded outputs).

use super::unwrap::wrap_pm180;
use super::*;

const DT: f64 = 0.05;

fn channel(circular: bool, horizons: &[f64]) -> DirectChannel {
    let spec = DirectSpec::default_for(DT, circular, 1.0);
    DirectChannel::new(&spec, horizons).expect("default spec is valid")
}

/// Deterministic standard normal (xorshift + Box–Muller), no dependencies; shared with
/// the family bank's tests.
pub(super) struct Noise(pub(super) u64);
impl Noise {
    pub(super) fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    pub(super) fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The paper's §6 check: a 6 s sine predicted 0.5 s ahead essentially without error.
#[test]
fn six_second_sine_half_second_ahead() {
    let amp = 5.0;
    let w = std::f64::consts::TAU / 6.0;
    let mut ch = channel(false, &[0.5]);
    let l = 10;
    let mut worst = [0.0f64; 3];
    let n = 4000;
    let mut preds = Vec::with_capacity(n);
    for k in 0..n {
        let p = ch.step(amp * (w * k as f64 * DT).sin())[0];
        preds.push(p);
    }
    // From 120 s: the model is used once its 100 s kernels are filled (~108 s).
    for k in 2400..n - l {
        let t = (k + l) as f64 * DT;
        let p = preds[k];
        assert_eq!(p.flags, 0, "warm, no fallback at {k}");
        worst[0] = worst[0].max((p.angle - amp * (w * t).sin()).abs());
        worst[1] = worst[1].max((p.rate - amp * w * (w * t).cos()).abs());
        worst[2] = worst[2].max((p.accel + amp * w * w * (w * t).sin()).abs());
    }
    assert!(worst[0] < 1e-3 * amp, "angle error {}", worst[0]);
    // Local quartic fits across ±8 / ±16 steps: relative bias < 0.01 % at ω = 1.05 rad/s.
    assert!(worst[1] < 1e-2 * amp * w, "rate error {}", worst[1]);
    assert!(worst[2] < 1e-2 * amp * w * w, "accel error {}", worst[2]);
}

/// Constants, steps, quantised data and NaN gaps: never a non-finite or runaway output.
#[test]
fn degenerate_inputs_never_diverge() {
    let mut ch = channel(false, &[0.25, 1.0]);
    let mut noise = Noise(7);
    for k in 0..6000u64 {
        let z = match k {
            0..=999 => 2.5,
            1000..=1999 => 7.5,
            2000..=3999 => {
                (3.0 * (0.9 * k as f64 * DT).sin() + 0.01 * noise.normal() / 0.01).round() * 0.01
            }
            _ if k % 50 == 0 => f64::NAN,
            _ => 1.0 * (1.1 * k as f64 * DT).sin(),
        };
        for p in ch.step(z) {
            assert!(
                p.angle.is_finite() && p.rate.is_finite() && p.accel.is_finite(),
                "{k}: {p:?}"
            );
            assert!(p.angle.abs() < 50.0, "runaway at {k}: {p:?}");
        }
    }
    let c = ch.estimator().counters();
    assert_eq!(c.rejected, 40);
    assert_eq!(c.accepted, 6000 - 40);
}

/// A heading with a steady drift, a turn and sensor noise, crossing north: unbiased.
#[test]
fn drifting_turning_heading_is_unbiased() {
    let mut ch = channel(true, &[0.5, 1.0]);
    let mut noise = Noise(11);
    let n = 8000;
    let truth = |k: usize| {
        let t = k as f64 * DT;
        // 0.5 °/s drift, then a 2 °/s turn from 200 s, plus a 9 s yaw oscillation.
        let turn = if t > 200.0 { 2.0 * (t - 200.0) } else { 0.0 };
        350.0 + 0.5 * t + turn + 0.8 * (std::f64::consts::TAU * t / 9.0).sin()
    };
    let mut errs = Vec::new();
    let mut preds = Vec::new();
    for k in 0..n {
        let z = (truth(k) + 0.005 * noise.normal()).rem_euclid(360.0);
        preds.push(ch.step(z)[1]);
    }
    for k in 2400..n - 20 {
        assert!((0.0..360.0).contains(&preds[k].angle));
        // The onset of the turn is a change of regime: 15 s to relearn (the error there
        // is bounded by `a_sudden_turn_is_followed_within_seconds`).
        if (3980..4300).contains(&k) {
            continue;
        }
        errs.push(wrap_pm180(preds[k].angle - truth(k + 20)));
    }
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    assert!(mean.abs() < 0.01, "bias {mean}");
    assert!(rms < 0.05, "rms {rms}");
}

/// The onset of a turn: the model's regressors reach back across it and it fails for a
/// few seconds; its safe predictor then carries the new rate of turn forward (the hold
/// would lag by 2 °/s × 1 s), and the model is back once it has relearnt. Measured (1 s
/// ahead, origins 0–5 / 5–15 / 15–60 s after a sudden 2 °/s turn at 200 s): rms
/// 0.82 / 0.21 / 0.03°; with the hold as the safe predictor and the 3 s unclipped
/// fallback decision before it, 3.54 / 1.66 / 0.03° (this test fails there).
#[test]
fn a_sudden_turn_is_followed_within_seconds() {
    let mut ch = channel(true, &[1.0]);
    let mut noise = Noise(11);
    let truth = |k: usize| {
        let t = k as f64 * DT;
        let turn = if t > 200.0 { 2.0 * (t - 200.0) } else { 0.0 };
        350.0 + 0.5 * t + turn + 0.8 * (std::f64::consts::TAU * t / 9.0).sin()
    };
    let n = 5400;
    let mut preds = Vec::with_capacity(n);
    for k in 0..n {
        let z = (truth(k) + 0.005 * noise.normal()).rem_euclid(360.0);
        preds.push(ch.step(z)[0]);
    }
    let rms = |from: usize, to: usize| {
        let e2: f64 = (from..to)
            .map(|k| wrap_pm180(preds[k].angle - truth(k + 20)).powi(2))
            .sum();
        (e2 / (to - from) as f64).sqrt()
    };
    let (onset, after, settled) = (rms(4000, 4100), rms(4100, 4300), rms(4300, n - 20));
    eprintln!("rms 1 s ahead: onset {onset:.3}, 5-15 s {after:.3}, 15-60 s {settled:.3}");
    assert!(onset < 1.5, "onset {onset}");
    assert!(after < 0.4, "5-15 s after the onset {after}");
    assert!(settled < 0.08, "15-60 s after the onset {settled}");
    // The safe predictor was used, flagged, and the model came back.
    assert!(preds[4100..4300]
        .iter()
        .any(|p| p.flags & DirectFlags::FALLBACK != 0));
    assert!(preds[4400..]
        .iter()
        .all(|p| p.flags & DirectFlags::FALLBACK == 0));
}

/// An AR(2) sea with no sensor noise: the 0.5 s error against the exact optimum √V(l)
/// from its ψ weights. Measured 1.067 (the cost of estimating ~40 coefficients with a
/// 50 s memory); this guards against regressions, it is not the 1.05 target.
#[test]
fn ar2_sea_near_exact_optimum() {
    // Roll-like resonance: poles r e^{±iω}, r = 0.995, period 8 s.
    let (r, w) = (0.995f64, std::f64::consts::TAU * DT / 8.0);
    let (a1, a2) = (2.0 * r * w.cos(), -r * r);
    let l = 10;
    let mut psi = vec![1.0, a1];
    for j in 2..l {
        psi.push(a1 * psi[j - 1] + a2 * psi[j - 2]);
    }
    let v: f64 = psi.iter().map(|p| p * p).sum::<f64>().sqrt() * 0.01;
    let mut ch = channel(false, &[0.5]);
    let mut noise = Noise(3);
    let (mut x1, mut x2) = (0.0, 0.0);
    let n = 14000;
    let mut xs = Vec::with_capacity(n);
    let mut preds = Vec::with_capacity(n);
    for _ in 0..n {
        let x = a1 * x1 + a2 * x2 + 0.01 * noise.normal();
        x2 = x1;
        x1 = x;
        xs.push(x);
        preds.push(ch.step(x)[0].angle);
    }
    let e: f64 = (4000..n - l)
        .map(|k| (preds[k] - xs[k + l]).powi(2))
        .sum::<f64>()
        / (n - l - 4000) as f64;
    let ratio = e.sqrt() / v;
    assert!(ratio < 1.09, "ratio {ratio}");
}

/// The exact ARIMA(0,3,2) check with the paper's yaw estimates (θ1 = 1.5618,
/// θ2 = −0.6046, σ_a = 0.18″), fed as a wrapped heading: the 0.5 s and 1.0 s errors
/// against the exact √V(l) of eq. (17). The target is 1.05. Measured on this
/// seed: 1.019 (0.5 s) and 1.030 (1.0 s); with one bank of 48 s box means 1.047 and
/// 1.089 (the short bank's few coefficients win on this integrated, noise-free process).
#[test]
fn arima032_paper_yaw_against_exact_v() {
    let (th1, th2, sa) = (1.5618, -0.6046, 0.18 / 3600.0);
    let steps = [10usize, 20];
    // ψ weights of θ(B)/(1 − B)³: ψ_j = 3ψ_{j−1} − 3ψ_{j−2} + ψ_{j−3} − θ_j.
    let mut psi = vec![1.0f64];
    for j in 1..20 {
        let p = |i: usize| if j >= i { psi[j - i] } else { 0.0 };
        let th = [0.0, th1, th2].get(j).copied().unwrap_or(0.0);
        psi.push(3.0 * p(1) - 3.0 * p(2) + p(3) - th);
    }
    let sqrt_v = |l: usize| sa * psi[..l].iter().map(|p| p * p).sum::<f64>().sqrt();
    let mut ch = channel(true, &[0.5, 1.0]);
    let mut noise = Noise(17);
    let (mut a1, mut a2) = (0.0, 0.0);
    let (mut z1, mut z2, mut z3) = (100.0f64, 100.0, 100.0);
    let n = 12000;
    let mut zs = Vec::with_capacity(n);
    let mut preds = Vec::with_capacity(n);
    for _ in 0..n {
        let a = sa * noise.normal();
        let w = a - th1 * a1 - th2 * a2;
        (a2, a1) = (a1, a);
        let z = w + 3.0 * z1 - 3.0 * z2 + z3;
        (z3, z2, z1) = (z2, z1, z);
        zs.push(z);
        let p = ch.step(z.rem_euclid(360.0));
        preds.push([p[0].angle, p[1].angle]);
    }
    let start = 4000;
    for (i, (&l, bound)) in steps.iter().zip([1.05, 1.05]).enumerate() {
        let e: f64 = (start..n - l)
            .map(|k| wrap_pm180(preds[k][i] - zs[k + l]).powi(2))
            .sum::<f64>()
            / (n - l - start) as f64;
        let ratio = e.sqrt() / sqrt_v(l);
        eprintln!("ARIMA(0,3,2) {l} steps: RMSE / sqrt V(l) = {ratio:.3}");
        assert!(ratio < bound, "{l} steps: ratio {ratio}");
    }
}

/// The family bank's fits on a worker thread (the estimator service) give the very
/// parameters of inline fits (`swellcast predict`), sample by sample, through fits, a
/// change of sea state and its cold search, for a level channel and a heading; and the
/// bank matters (without it the parameters differ), so the comparison is not vacuous.
#[test]
fn fits_on_a_worker_give_the_inline_parameters() {
    for circular in [false, true] {
        let spec = DirectSpec::default_for(DT, circular, 1.0);
        let off = DirectSpec {
            family_s: 0.0,
            ..spec
        };
        let mut inline = DirectEstimator::new(&spec).expect("spec");
        let mut worker = DirectEstimator::new(&spec).expect("spec");
        worker.run_fits_on_worker().expect("worker thread");
        let mut without = DirectEstimator::new(&off).expect("spec");
        let mut noise = Noise(7);
        let (mut differs_from_off, mut x1, mut x2) = (0usize, 0.0f64, 0.0f64);
        for k in 0..9000 {
            // A narrow-band sea (an AR(2) resonator), 9 s, then 5 s and 4× stronger after 250 s.
            let (period, sd) = if k < 5000 { (9.0, 1.0) } else { (5.0, 4.0) };
            let w = std::f64::consts::TAU / period * DT;
            let r = 0.995f64;
            let x = 2.0 * r * w.cos() * x1 - r * r * x2 + sd * 0.05 * noise.normal();
            (x2, x1) = (x1, x);
            let z = if circular {
                (200.0 + 0.2 * k as f64 * DT + x).rem_euclid(360.0)
            } else {
                x
            } + 0.003 * noise.normal();
            let p = *inline.update(z);
            let q = *worker.update(z);
            assert!(p.bit_identical(&q), "sample {k}: worker and inline differ");
            differs_from_off += usize::from(!p.bit_identical(without.update(z)));
        }
        let c = inline.counters();
        assert!(c.family_fits >= 5, "only {} fits", c.family_fits);
        assert!(c.changes >= 1, "the change was not detected");
        assert!(
            differs_from_off > 1000,
            "the bank changed {differs_from_off} samples"
        );
    }
}

/// Missing samples in the moderate preset's roll (simulated, seed 1), against the same
/// model on the whole record: after gaps of 1 and 10 samples (imputed from the published
/// path) the next 20 s of 0.5 s predictions are as good as the whole record's and their
/// limits as wide; after a 10 s gap (200 samples, beyond the path) the safe predictor
/// serves for the restart bank's span (1 s), flagged FALLBACK, then the restart bank,
/// flagged RESTART, until the short bank's span has refilled, then the short bank alone,
/// within 1.5× the whole record's error (measured 1.36) with honest limits. Before the imputation (session 25) one
/// missing sample raised the roll's error 7× for 5 s in a pipeline replay.
#[test]
fn gaps_are_imputed_and_the_model_recovers() {
    use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};
    let cfg = SeaConfig::preset("moderate").expect("moderate preset");
    let mut sea = SeaGenerator::new(&cfg, 1).expect("moderate sea");
    let roll = cfg.channel_index("roll").expect("roll");
    let l = 10; // 0.5 s
    let n = 12000;
    let gaps = [(4000usize, 1usize), (5500, 10), (7000, 200)];
    let missing = |k: usize| gaps.iter().any(|&(a, g)| (a..a + g).contains(&k));
    let mut whole = channel(false, &[0.5]);
    let mut gappy = channel(false, &[0.5]);
    let mut xs = Vec::with_capacity(n);
    let mut pw = Vec::with_capacity(n);
    let mut pg = Vec::with_capacity(n);
    let mut s = SeaSample::default();
    for k in 0..n {
        sea.next(&mut s);
        let z = s.measured[roll];
        xs.push(s.truth[roll].angle);
        pw.push(whole.step(z)[0]);
        pg.push(gappy.step(if missing(k) { f64::NAN } else { z })[0]);
    }
    // (rms error, mean sd) of predictions made in k0..k1.
    let score = |p: &[DirectPrediction], k0: usize, k1: usize| {
        let e = (k0..k1)
            .map(|k| (p[k].angle - xs[k + l]).powi(2))
            .sum::<f64>();
        let sd = (k0..k1).map(|k| p[k].sd).sum::<f64>();
        let m = (k1 - k0) as f64;
        ((e / m).sqrt(), sd / m)
    };
    for &(at, g) in &gaps[..2] {
        let (a, b) = (at + g, at + g + 400);
        let (ew, sw) = score(&pw, a, b);
        let (eg, sg) = score(&pg, a, b);
        assert!(eg < 1.15 * ew, "gap of {g}: error {eg} against {ew}");
        assert!(
            (sg / sw - 1.0).abs() < 0.25,
            "gap of {g}: sd {sg} against {sw}"
        );
    }
    let (at, g) = gaps[2];
    let end = at + g;
    let spec = DirectSpec::default_for(DT, false, 1.0);
    let hold = spec.short_span_samples();
    // its regressors reach back span − 1 samples: it predicts from the span-th sample
    let first = spec.prefix_layout(restart::RESTART_SPAN_S).span - 1;
    for p in &pg[end..end + first] {
        assert_ne!(
            p.flags & DirectFlags::FALLBACK,
            0,
            "the safe predictor serves"
        );
    }
    for (k, p) in pg.iter().enumerate().take(end + hold).skip(end + first) {
        assert_eq!(
            p.flags & (DirectFlags::RESTART | DirectFlags::FALLBACK),
            DirectFlags::RESTART,
            "the restart bank serves at {k}"
        );
    }
    // the first second's hold, against the restart bank's from 1.5 s after the gap
    let (eh, _) = score(&pg, end, end + first);
    let (er, sr) = score(&pg, end + first + l, end + hold);
    let (ew, _) = score(&pw, end + first + l, end + hold);
    // measured: 0.070 of the hold's, 1.99× the whole record's, sd/error 1.08
    assert!(er < 0.1 * eh, "restart bank: error {er}, the hold's {eh}");
    assert!(er < 2.5 * ew, "restart bank: error {er} against {ew}");
    assert!(
        sr > 0.8 * er && sr < 1.5 * er,
        "restart bank: sd {sr}, error {er}"
    );
    let (a, b) = (end + hold + l, end + hold + 1200);
    let (ew, _) = score(&pw, a, b);
    let (eg, sg) = score(&pg, a, b);
    // measured 1.36: the short bank alone, until the gap has left the 100 s span
    assert!(eg < 1.5 * ew, "after the long gap: error {eg} against {ew}");
    assert!(
        sg > 0.8 * eg && sg < 2.0 * eg,
        "after the long gap: sd {sg}, error {eg}"
    );
    assert_eq!(gappy.estimator().counters().rejected, 211);
}
