//! The family bank against outside numbers: φ's taps against the regressors themselves,
//! the projection against the exact lag-domain projection of
//! docs/research/adaptation/basis.py, and a fit of 50 s against that projection.

use super::spectrum::Shape;
use super::*;
use crate::direct::regressors::Layout;
use crate::direct::tests::Noise;
use crate::direct::DirectSpec;

const DT: f64 = 0.05;
/// The rough preset's roll response: Tp 11 s, Tn 9 s, ζ 0.12, Hs 5 m, gain 2.
const ROLL: Shape = Shape::Response {
    tp: 11.0,
    tn: 9.0,
    zeta: 0.12,
};
const SCALE2: f64 = 25.0 * 4.0;
/// noise_sd² + quantum²/12 of the presets' roll.
const NOISE_VAR: f64 = 9.083333e-6;
/// basis.py, "fixture h=10/20": RMS error of the best predictor over the 50 s prefix.
const EXACT_RMS: [(usize, f64); 2] = [(10, 0.021939), (20, 0.074480)];

/// n samples of a Gaussian sea with spectrum SCALE2 · ROLL (random-phase synthesis on a
/// 0.001 rad/s grid: it repeats after 6283 s) and the same with white noise.
fn sea(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    sea_of(&ROLL, SCALE2, NOISE_VAR, 0.1, n, seed)
}

/// The same for any shape, scale and noise, the grid starting at `lo` rad/s.
fn sea_of(
    shape: &Shape,
    scale2: f64,
    noise_var: f64,
    lo: f64,
    n: usize,
    seed: u64,
) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Noise(seed);
    let step = 0.001;
    let comps: Vec<(f64, f64, f64)> = (0..3900)
        .map(|k| {
            let w = lo + k as f64 * step;
            let amp = (2.0 * scale2 * shape.density(w) * step).sqrt();
            (w, amp, std::f64::consts::TAU * rng.uniform())
        })
        .collect();
    // Rotate each component's phasor by e^{iω dt} per sample instead of calling cos.
    let mut ph: Vec<(f64, f64)> = comps.iter().map(|c| (c.2.cos(), c.2.sin())).collect();
    let rot: Vec<(f64, f64)> = comps
        .iter()
        .map(|c| ((c.0 * DT).cos(), (c.0 * DT).sin()))
        .collect();
    let mut x = Vec::with_capacity(n);
    for k in 0..n {
        x.push(comps.iter().zip(&ph).map(|(c, p)| c.1 * p.0).sum::<f64>());
        for (p, r) in ph.iter_mut().zip(&rot) {
            *p = (p.0 * r.0 - p.1 * r.1, p.0 * r.1 + p.1 * r.0);
        }
        if k % 1000 == 999 {
            // renormalise the phasors (rounding drift)
            for p in ph.iter_mut() {
                let m = (p.0 * p.0 + p.1 * p.1).sqrt();
                *p = (p.0 / m, p.1 / m);
            }
        }
    }
    let y = x
        .iter()
        .map(|v| v + noise_var.sqrt() * rng.normal())
        .collect();
    (x, y)
}

/// Samples of 50 s at `DT`: the record of the level stage the basis.py figures are of.
const FIFTY_S: usize = 1_000;

fn spec() -> DirectSpec {
    DirectSpec {
        family_s: 50.0,
        ..DirectSpec::default_for(DT, false, 1.0)
    }
}

/// RMS error of β at horizon h (steps) over origins in `range`, against the truth.
fn rms(
    beta: &[[f64; MAX_REGRESSORS]; MAX_STEPS],
    x: &[f64],
    y: &[f64],
    h: usize,
    range: std::ops::Range<usize>,
) -> f64 {
    rms_with(&spec(), beta, x, y, h, range)
}

/// [`rms`] with the regressors of `spec`.
fn rms_with(
    spec: &DirectSpec,
    beta: &[[f64; MAX_REGRESSORS]; MAX_STEPS],
    x: &[f64],
    y: &[f64],
    h: usize,
    range: std::ops::Range<usize>,
) -> f64 {
    let layout = Layout::new(spec);
    let mut regs = Regressors::new(layout);
    let mut phi = [0.0; MAX_REGRESSORS];
    let (mut s, mut count) = (0.0, 0);
    for t in 0..range.end {
        regs.push(y[t]);
        if t >= range.start && t + h < x.len() {
            regs.fill(&mut phi);
            let p = y[t]
                + crate::direct::rls::dot(&beta[h - 1][..layout.count()], &phi[..layout.count()]);
            s += (p - x[t + h]).powi(2);
            count += 1;
        }
    }
    (s / count as f64).sqrt()
}

#[test]
fn taps_reproduce_phi() {
    let layout = Layout::new(&spec());
    let mut regs = Regressors::new(layout);
    let z = |k: usize| 3.0 + 2.0 * (k as f64 * 0.031).sin() + 0.5 * (k as f64 * 0.47).cos();
    let end = layout.span + 300;
    for k in 0..end {
        regs.push(z(k));
    }
    let mut phi = [0.0; MAX_REGRESSORS];
    regs.fill(&mut phi);
    let mut taps = vec![0.0; MAX_SPAN];
    for (i, p) in phi.iter().enumerate().take(layout.count()).skip(1) {
        layout.taps(i, &mut taps);
        let v: f64 = taps
            .iter()
            .enumerate()
            .map(|(k, w)| w * z(end - 1 - k))
            .sum();
        assert!((v - p).abs() < 1e-9, "regressor {i}: taps {v} vs φ {p}");
    }
}

#[test]
fn projection_predicts_as_the_exact_projection() {
    let bank = FamilyBank::new(&spec());
    let mut bank = bank.expect("a level channel at 20 Hz has a family bank");
    let (x, y) = sea(44_000, 7);
    let mut beta = Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]);
    let p = bank.projector_for(FIFTY_S);
    let projector = &mut bank.projectors[p];
    assert!(projector.project(&ROLL, SCALE2, NOISE_VAR, 0.0, 0.0, &mut beta));
    for (h, exact) in EXACT_RMS {
        // The projection's own figure for its error (noise-free target) is basis.py's
        // within the cells' quadrature (measured 2.5 % low at h = 10).
        let own = (projector.expected_error_var(h) - NOISE_VAR).sqrt();
        assert!(
            (own / exact - 1.0).abs() < 0.05,
            "h = {h}: own {own} vs {exact}"
        );
        let r = rms(&beta, &x, &y, h, 2_000..44_000);
        // 2100 s of a narrow-band sea: the sample RMS scatters by a few per cent.
        assert!(
            (r / exact - 1.0).abs() < 0.08,
            "h = {h}: {r} vs exact {exact}"
        );
    }
}

#[test]
fn a_fit_of_fifty_seconds_predicts_near_the_true_seas_projection() {
    let mut bank = FamilyBank::new(&spec()).expect("family bank");
    let (x, y) = sea(30_000, 11);
    let mut beta = Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]);
    let mut ratio2 = [0.0; 2];
    let windows = 6;
    for wi in 0..windows {
        let end = 2_000 + wi * 1_000;
        let regs = record(&bank, &y[..end]);
        assert!(
            bank.refit(&regs, FIFTY_S, NOISE_VAR, &mut beta),
            "window {wi} fits"
        );
        let fit = bank.last().expect("a fit");
        for (k, (h, exact)) in EXACT_RMS.iter().enumerate() {
            let r = rms(&beta, &x, &y, *h, 10_000..30_000);
            eprintln!(
                "window {wi}: {:?} scale {:.1}: h = {h} ratio {:.3}",
                fit.shape,
                fit.scale2,
                r / exact
            );
            ratio2[k] += (r / exact).powi(2) / windows as f64;
        }
    }
    // Pooled over the windows (bayes_bound.py: the grid's MAP on 60 s is ~1.02× the true
    // sea's predictor on average).
    for (k, r2) in ratio2.iter().enumerate() {
        assert!(r2.sqrt() < 1.10, "horizon {k}: pooled ratio {}", r2.sqrt());
    }
}

/// The rough preset's def_transverse: the paper's Gaussian correlation (9 s, α 0.05) at
/// σ 0.03°, in white noise of 0.001° and the 0.0005° quantum's.
const TRANSVERSE: Shape = Shape::Gaussian {
    period: 9.0,
    alpha: 0.05,
};
const TRANSVERSE_SCALE2: f64 = 0.03 * 0.03;
const TRANSVERSE_NOISE_VAR: f64 = 1e-6 + 0.0005 * 0.0005 / 12.0;

/// β of the true TRANSVERSE sea projected as the bank projects a fit of `clean` samples.
fn transverse_projection(
    bank: &mut FamilyBank,
    clean: usize,
) -> Box<[[f64; MAX_REGRESSORS]; MAX_STEPS]> {
    let mut exact = Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]);
    let p = bank.projector_for(clean);
    assert!(bank.projectors[p].project(
        &TRANSVERSE,
        TRANSVERSE_SCALE2,
        TRANSVERSE_NOISE_VAR,
        0.0,
        0.0,
        &mut exact
    ));
    exact
}

/// A sea of the paper's Gaussian correlation (the rough preset's def_transverse: σ 0.03°,
/// α 0.05, 9 s) is fitted by the Gaussian sub-family, from 50 s and from the longest
/// stage's 100 s, and predicts near the true shape's projection.
#[test]
fn a_gaussian_sea_is_fitted_by_the_gaussian_members() {
    let (truth, scale2, noise_var) = (TRANSVERSE, TRANSVERSE_SCALE2, TRANSVERSE_NOISE_VAR);
    let mut bank = FamilyBank::new(&spec()).expect("family bank");
    let (x, y) = sea_of(&truth, scale2, noise_var, 0.02, 30_000, 5);
    let exact = transverse_projection(&mut bank, FIFTY_S);
    let reference: Vec<f64> = [10, 20]
        .iter()
        .map(|h| rms(&exact, &x, &y, *h, 10_000..30_000))
        .collect();
    // Measured pooled: 1.06/1.06 from 50 s, 1.02/1.02 from 100 s.
    for (clean, bound) in [(FIFTY_S, 1.10), (2 * FIFTY_S, 1.05)] {
        let fits = Fits {
            spec: &spec(),
            x: &x,
            y: &y,
            noise_var,
            range: 10_000..30_000,
            reference: &reference,
        };
        fits.assert_pooled(&mut bank, clean, bound, |fit, wi| {
            assert!(
                matches!(fit.shape, Shape::Gaussian { .. }),
                "record {clean}, window {wi}: {:?}",
                fit.shape
            );
        });
    }
}

/// The regressors of the bank's first prefix after the samples `y` (a record to refit).
fn record(bank: &FamilyBank, y: &[f64]) -> Regressors {
    let mut regs = Regressors::new(*bank.projectors[0].layout());
    for &v in y {
        regs.push(v);
    }
    regs
}

/// Four fits of `clean` samples' record (windows ending 100, 200, 300, 400 s into `y`),
/// each fit's β scored on `range` against the truth `x` relative to `reference` (per
/// horizon 10 and 20): the pooled ratios must stay below a bound.
struct Fits<'a> {
    spec: &'a DirectSpec,
    x: &'a [f64],
    y: &'a [f64],
    noise_var: f64,
    range: std::ops::Range<usize>,
    reference: &'a [f64],
}

impl Fits<'_> {
    fn assert_pooled(
        &self,
        bank: &mut FamilyBank,
        clean: usize,
        bound: f64,
        check: impl Fn(&likelihood::Fit, usize),
    ) {
        let mut beta = Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]);
        let mut ratio2 = [0.0; 2];
        let windows = 4;
        for wi in 0..windows {
            let end = 2_000 + wi * 2_000;
            let regs = record(bank, &self.y[..end]);
            assert!(
                bank.refit(&regs, clean, self.noise_var, &mut beta),
                "window {wi}"
            );
            let fit = bank.last().expect("a fit");
            check(&fit, wi);
            for (k, h) in [10, 20].iter().enumerate() {
                let r = rms_with(self.spec, &beta, self.x, self.y, *h, self.range.clone())
                    / self.reference[k];
                eprintln!(
                    "record {clean}, window {wi}: {:?} {:?} {:?} h = {h}: {r:.3}",
                    fit.shape, fit.drift, fit.share
                );
                ratio2[k] += r * r / windows as f64;
            }
        }
        for (k, r2) in ratio2.iter().enumerate() {
            assert!(
                r2.sqrt() < bound,
                "record {clean}, horizon {k}: {}",
                r2.sqrt()
            );
        }
    }
}

/// The rough preset's yaw without its share of roll: wave part σ 0.6°, α 0.02, 8 s; turn
/// rate σ_u 0.05 °/s, α_u 0.002; white noise 0.005°.
const YAW: Shape = Shape::Gaussian {
    period: 8.0,
    alpha: 0.02,
};
const YAW_SCALE2: f64 = 0.36;
const YAW_DRIFT: heading::Drift = heading::Drift {
    alpha: 0.002,
    ratio: 0.0025 / 0.36,
};
const YAW_NOISE_VAR: f64 = 2.5e-5;
/// `swellcast skill --sea yaw-only.toml --json` (that sea: the channel above, heading
/// course 45°, no quantum), lim_ang at 0.5 s and 1.0 s:
/// swellcast_sea::heading_prediction_limit, the best linear predictor from the noisy
/// past increments.
const YAW_LIMIT: [(usize, f64); 2] = [(10, 0.011629953743763011), (20, 0.03289628034384712)];

fn heading_spec() -> DirectSpec {
    DirectSpec {
        family_s: 50.0,
        ..DirectSpec::default_for(DT, true, 1.0)
    }
}

/// β of the true yaw member (YAW with YAW_DRIFT and YAW_NOISE_VAR, known rate 0), with
/// `share` added to its wave part, projected onto the bank's 50 s prefix.
fn project_yaw(
    bank: &mut FamilyBank,
    share: Option<heading::Share>,
) -> Box<[[f64; MAX_REGRESSORS]; MAX_STEPS]> {
    let mut beta = Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]);
    assert!(bank.projectors[0].project_heading(
        &YAW,
        share,
        YAW_SCALE2,
        YAW_DRIFT,
        YAW_NOISE_VAR,
        0.0,
        0.0,
        &mut beta
    ));
    beta
}

/// The heading projection of the true member predicts near the heading's limit (its own
/// figure for its error; the 50 s prefix of φ costs a little).
#[test]
fn heading_projection_is_near_the_increment_limit() {
    let mut bank = FamilyBank::new(&heading_spec()).expect("a heading has a family bank");
    project_yaw(&mut bank, None);
    for (h, limit) in YAW_LIMIT {
        let own = (bank.expected_error_var(h) - YAW_NOISE_VAR).sqrt();
        eprintln!("h = {h}: own {own} limit {limit} ratio {}", own / limit);
        assert!(
            own / limit > 0.99 && own / limit < 1.06,
            "h = {h}: {own} vs {limit}"
        );
    }
}

/// n samples of a heading: YAW's wave part (random phases, as `sea_of`) plus the
/// integral of a turn rate of YAW_DRIFT (random phases on a 0.0005 rad/s grid, each
/// component integrated exactly), and the same with white noise.
fn heading_sea(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let (wave, _) = sea_of(&YAW, YAW_SCALE2, 0.0, 0.02, n, seed);
    let mut rng = Noise(seed ^ 0x5eed);
    let sigma_u2 = YAW_DRIFT.ratio * YAW_SCALE2;
    let step = 0.0005;
    let comps: Vec<(f64, f64, f64)> = (1..800)
        .map(|k| {
            let w = k as f64 * step;
            let amp = (sigma_u2 * heading::Drift::rate_density(YAW_DRIFT.alpha, w) * step).sqrt();
            (w, amp, std::f64::consts::TAU * rng.uniform())
        })
        .collect();
    let x: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * DT;
            let drift: f64 = comps
                .iter()
                .map(|(w, a, p)| a / w * ((w * t + p).sin() - p.sin()))
                .sum();
            45.0 + drift + wave[k]
        })
        .collect();
    let y = x
        .iter()
        .map(|v| v + YAW_NOISE_VAR.sqrt() * rng.normal())
        .collect();
    (x, y)
}

/// Fits of 50 s and of 100 s of a heading pick a Gaussian wave part and predict near the
/// true member's projection.
#[test]
fn a_heading_fit_predicts_near_the_true_members_projection() {
    let spec = heading_spec();
    let mut bank = FamilyBank::new(&spec).expect("family bank");
    let (x, y) = heading_sea(24_000, 3);
    let exact = project_yaw(&mut bank, None);
    let range = 4_000..24_000;
    let reference: Vec<f64> = [10, 20]
        .iter()
        .map(|h| rms_with(&spec, &exact, &x, &y, *h, range.clone()))
        .collect();
    for (k, (h, limit)) in YAW_LIMIT.iter().enumerate() {
        // The synthesis against the limit: the true member's β on this record.
        eprintln!(
            "h = {h}: true member {:.3} x the limit",
            reference[k] / limit
        );
    }
    for (clean, bound) in [(bank.window(), 1.12), (2 * bank.window(), 1.08)] {
        let fits = Fits {
            spec: &spec,
            x: &x,
            y: &y,
            noise_var: YAW_NOISE_VAR,
            range: range.clone(),
            reference: &reference,
        };
        fits.assert_pooled(&mut bank, clean, bound, |_, _| {});
    }
}

/// The yaw's share of roll (`heading::Share`): the same yaw with a roll-like response
/// member of a quarter of its wave part's variance added. Its fits find a share, and
/// predict near the true two-component member's projection, which the one-shape member
/// without the share cannot.
#[test]
fn a_heading_fit_finds_the_yaws_share_of_roll() {
    let spec = heading_spec();
    let mut bank = FamilyBank::new(&spec).expect("family bank");
    let n = 24_000;
    let (mut x, mut y) = heading_sea(n, 5);
    let kappa = 0.25;
    let dw = 1e-4;
    let v2: f64 = (1..40_000).map(|k| ROLL.density(k as f64 * dw) * dw).sum();
    let (roll, _) = sea_of(&ROLL, kappa * YAW_SCALE2 / v2, 0.0, 0.1, n, 6);
    for ((x, y), r) in x.iter_mut().zip(y.iter_mut()).zip(&roll) {
        *x += r;
        *y += r;
    }
    let share = heading::Share {
        shape: ROLL,
        ratio: kappa,
    };
    let range = 4_000..24_000;
    let score = |share: Option<heading::Share>, bank: &mut FamilyBank| -> Vec<f64> {
        let beta = project_yaw(bank, share);
        [10, 20]
            .iter()
            .map(|h| rms_with(&spec, &beta, &x, &y, *h, range.clone()))
            .collect()
    };
    let reference = score(Some(share), &mut bank);
    let without = score(None, &mut bank);
    for (k, (w, r)) in without.iter().zip(&reference).enumerate() {
        eprintln!(
            "horizon {k}: without the share {:.3}x the true member",
            w / r
        );
        assert!(w / r > 1.05, "horizon {k}: the share should matter here");
    }
    let fits = Fits {
        spec: &spec,
        x: &x,
        y: &y,
        noise_var: YAW_NOISE_VAR,
        range,
        reference: &reference,
    };
    let record = 2 * bank.window();
    fits.assert_pooled(&mut bank, record, 1.08, |fit, wi| {
        let share = fit.share.expect("the fit finds the share");
        eprintln!("window {wi}: share {share:?}");
    });
}

/// The prior tests' loop: fits of `clean` samples of `y` every 800 samples (40 s) from
/// `clean` on, twice: with the bank's prior record cleared by `reset` before each fit (so
/// each fit has its record alone), then cleared once before the first. `score` gives each
/// fit's log error and its β's error ratio on the next 400 samples. Their RMS, alone and
/// with the prior.
fn prior_scores(
    bank: &mut FamilyBank,
    y: &[f64],
    clean: usize,
    noise_var: f64,
    reset: impl Fn(&mut FamilyBank),
    mut score: impl FnMut(
        &likelihood::Fit,
        &[[f64; MAX_REGRESSORS]; MAX_STEPS],
        std::ops::Range<usize>,
    ) -> (f64, f64),
) -> [(f64, f64); 2] {
    let mut beta = Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]);
    [false, true].map(|with_prior| {
        reset(bank);
        bank.forget();
        let (mut ln_err2, mut ratio2, mut fits) = (0.0, 0.0, 0.0);
        for end in (clean..=y.len() - 400).step_by(800) {
            if !with_prior {
                reset(bank);
            }
            let regs = record(bank, &y[..end]);
            assert!(bank.refit(&regs, clean, noise_var, &mut beta), "end {end}");
            let fit = bank.last().expect("a fit");
            let (e, r) = score(&fit, &beta, end..end + 400);
            (ln_err2, ratio2, fits) = (ln_err2 + e * e, ratio2 + r * r, fits + 1.0);
        }
        ((ln_err2 / fits).sqrt(), (ratio2 / fits).sqrt())
    })
}

/// The turn-rate prior ([`heading::DriftPrior`]): fits of 100 s of the same heading,
/// every 40 s from 100 s to 1180 s (28 fits), with the running estimate of the fits
/// before against each fit alone. Measured: rms ln(σ_u²/true) 1.00 against 1.89, and
/// 1 s ahead (the next 20 s) 1.018× the true member's β against 1.117× (with the
/// geometric mean of the fits' σ_u² as the prior's centre, before
/// [`heading::DRIFT_VAR_BIAS`]: 1.55 and 1.037×, which the first bound rejects).
#[test]
fn a_headings_turn_rate_prior_narrows_its_fits() {
    let spec = heading_spec();
    let mut bank = FamilyBank::new(&spec).expect("family bank");
    let n = 24_000;
    let (x, y) = heading_sea(n, 11);
    let reference = project_yaw(&mut bank, None);
    let true_var = YAW_DRIFT.ratio * YAW_SCALE2;
    let clean = 2 * bank.window();
    let reset = |bank: &mut FamilyBank| bank.drift = heading::DriftRecord::default();
    let [(alone_ln, alone_r), (prior_ln, prior_r)] = prior_scores(
        &mut bank,
        &y,
        clean,
        YAW_NOISE_VAR,
        reset,
        |fit, beta, range| {
            let drift = fit.drift.expect("a heading's fit has a drift");
            let e = (drift.ratio * fit.scale2 / true_var).ln();
            let r = rms_with(&spec, beta, &x, &y, 20, range.clone())
                / rms_with(&spec, &reference, &x, &y, 20, range);
            (e, r)
        },
    );
    eprintln!(
        "rms ln(σ_u² / true): alone {alone_ln:.2}, with the prior {prior_ln:.2}; \
         1 s ahead against the true member: {alone_r:.3} and {prior_r:.3}"
    );
    assert!(prior_ln < 0.7 * alone_ln, "{prior_ln} vs {alone_ln}");
    assert!(prior_r < alone_r - 0.04, "{prior_r} vs {alone_r}");
}

/// The running estimate becomes a prior after three fits: the geometric mean of their
/// α_u, the arithmetic mean of their σ_u² times the bias factor; it ignores turn rates
/// that are not positive and finite; the prior's penalty is 0 at its centre and grows as
/// the square of the log distance.
#[test]
fn the_turn_rate_record_is_a_running_mean() {
    let mut r = heading::DriftRecord::default();
    r.push(0.001, 1e-3);
    r.push(0.004, 1e-5);
    r.push(f64::NAN, 1.0);
    r.push(0.002, 0.0);
    assert_eq!(r.prior(), None);
    r.push(0.002, 1e-4);
    let p = r.prior().expect("a prior after three fits");
    assert!((p.ln_alpha - 0.002f64.ln()).abs() < 1e-12, "{p:?}");
    let centre = heading::DRIFT_VAR_BIAS * (1e-3 + 1e-5 + 1e-4) / 3.0;
    assert!((p.ln_var - centre.ln()).abs() < 1e-12, "{p:?}");
    assert!(p.penalty(0.002, centre) < 1e-12);
    let one = p.penalty(0.002 * std::f64::consts::E, centre);
    let two = p.penalty(0.002, centre * std::f64::consts::E.powi(2));
    assert!((two / one - 4.0).abs() < 1e-9, "{one} {two}");
}

/// The shape prior ([`shape_prior`]): fits of the shortest stage (40 s) of the rough
/// preset's def_transverse, every 40 s from 40 s to 1180 s (29 fits), with the running
/// shape of the fits before against each fit alone. Measured: rms ln(period/true) 0.062
/// against 0.062, and 1 s ahead (the next 20 s) 1.035× the true shape's β against 1.042×
/// (with the fits on the grid's points, before [`likelihood`]'s maximum between them:
/// 0.062 against 0.065, and 1.037× against 1.054×; with the plain likelihood before the
/// restricted one, [`likelihood::reml_loglik`]: 0.045 against 0.068, and 1.041× against
/// 1.052×). Between the points the prior's gain is smaller (the fits alone gain most),
/// and the test asks for half a per cent of it.
#[test]
fn a_level_channels_shape_prior_narrows_its_short_fits() {
    let noise_var = TRANSVERSE_NOISE_VAR;
    let mut bank = FamilyBank::new(&spec()).expect("family bank");
    let (x, y) = sea_of(&TRANSVERSE, TRANSVERSE_SCALE2, noise_var, 0.02, 24_000, 7);
    let clean = bank.window();
    let exact = transverse_projection(&mut bank, clean);
    let reset = |bank: &mut FamilyBank| bank.shape = shape_prior::ShapePrior::default();
    let [(alone_ln, alone_r), (prior_ln, prior_r)] = prior_scores(
        &mut bank,
        &y,
        clean,
        noise_var,
        reset,
        |fit, beta, range| {
            let e = match fit.shape {
                Shape::Gaussian { period, .. } => (period / 9.0).ln(),
                // A response member: its peak period stands for the period.
                Shape::Response { tp, .. } => (tp / 9.0).ln(),
            };
            (
                e,
                rms(beta, &x, &y, 20, range.clone()) / rms(&exact, &x, &y, 20, range),
            )
        },
    );
    eprintln!(
        "rms ln(period / true): alone {alone_ln:.3}, with the prior {prior_ln:.3}; \
         1 s ahead against the true shape: {alone_r:.3} and {prior_r:.3}"
    );
    assert!(prior_ln < alone_ln, "{prior_ln} vs {alone_ln}");
    assert!(prior_r < alone_r - 0.005, "{prior_r} vs {alone_r}");
}

/// The Durbin–Levinson GLS likelihood (the fits' inner loop, written for speed) and its
/// restricted form against a dense Cholesky of the same Toeplitz covariance: a damped
/// cosine (a narrow-band sea's shape) plus white noise, from well conditioned to nearly
/// singular (the product of the (1 − κ²) then falls below its rescaling threshold many
/// times).
#[test]
fn gls_loglik_matches_a_dense_cholesky() {
    use nalgebra::{DMatrix, DVector};
    for (n, rho, omega, noise) in [
        (100, 0.98f64, 0.3f64, 1e-3),
        (99, 0.9995, 0.05, 1e-9),
        (1, 0.9, 0.1, 0.1),
        (2, 0.9, 0.1, 0.1),
    ] {
        let g: Vec<f64> = (0..n)
            .map(|k| {
                let k = k as f64;
                rho.powf(k) * (omega * k).cos() + if k == 0.0 { noise } else { 0.0 }
            })
            .collect();
        let y: Vec<f64> = (0..n)
            .map(|k| 0.7 + (k as f64 * 0.37).sin() + 0.1 * ((k * k) as f64 * 0.013).cos())
            .collect();
        let (mut phi, mut scratch) = (vec![0.0; n], vec![0.0; 2 * n]);
        let (ll, quad, mu, mean_var) = likelihood::gls_loglik(&g, &y, &mut phi, &mut scratch);
        let (ll_r, quad_r, mu_r, mean_var_r) =
            likelihood::reml_loglik(&g, &y, &mut phi, &mut scratch);

        let gamma = DMatrix::from_fn(n, n, |i, j| g[i.abs_diff(j)]);
        let chol = gamma.cholesky().expect("positive definite");
        let logdet: f64 = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
        let (yv, ones) = (DVector::from_vec(y.clone()), DVector::from_element(n, 1.0));
        let (wy, w1) = (chol.solve(&yv), chol.solve(&ones));
        let s11 = ones.dot(&w1);
        let want_mu = ones.dot(&wy) / s11;
        let resid = &yv - &ones * want_mu;
        let want_quad = resid.dot(&chol.solve(&resid));
        let want_ll = -0.5 * (logdet + want_quad);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-7 * b.abs().max(1.0);
        assert!(
            close(ll, want_ll),
            "n {n} ρ {rho}: loglik {ll} vs {want_ll}"
        );
        assert!(
            close(quad, want_quad),
            "n {n} ρ {rho}: Q {quad} vs {want_quad}"
        );
        assert!(close(mu, want_mu), "n {n} ρ {rho}: μ {mu} vs {want_mu}");
        assert!(
            close(mean_var, 1.0 / s11),
            "n {n} ρ {rho}: Var μ {mean_var} vs {}",
            1.0 / s11
        );
        // The restricted likelihood: −½(ln det Γ + Q + ln 1ᵀΓ⁻¹1), the rest unchanged.
        let want_ll_r = -0.5 * (logdet + want_quad + s11.ln());
        assert!(
            close(ll_r, want_ll_r),
            "n {n} ρ {rho}: restricted loglik {ll_r} vs {want_ll_r}"
        );
        assert_eq!((quad_r, mu_r, mean_var_r), (quad, mu, mean_var));
    }
}

/// A change of scale alone (the rough preset's def_transverse at a quarter of its
/// variance, then at its own): the quiet sea's fit rescaled to the strong sea's variance
/// ([`FamilyBank::rescale`]) predicts the strong sea better than the fit as it was, and
/// near the strong sea's own projection; rescaled to its own variance it is unchanged; a
/// bank without a fit has nothing to rescale.
#[test]
fn a_fit_rescaled_to_a_stronger_sea_predicts_it() {
    let (truth, scale2, noise_var) = (TRANSVERSE, TRANSVERSE_SCALE2, TRANSVERSE_NOISE_VAR);
    let mut bank = FamilyBank::new(&spec()).expect("family bank");
    let (_, quiet) = sea_of(&truth, scale2 / 4.0, noise_var, 0.02, 2 * FIFTY_S, 8);
    let (x, y) = sea_of(&truth, scale2, noise_var, 0.02, 20_000, 9);
    let mut fitted = Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]);
    let regs = record(&bank, &quiet);
    assert!(bank.refit(&regs, 2 * FIFTY_S, noise_var, &mut fitted));
    let fit = bank.last().expect("a fit");
    let p = bank.used;
    let own = fit.scale2 * bank.projectors[p].shape_variance(&fit.shape);

    let mut same = fitted.clone();
    assert!(bank.rescale(own, noise_var, &mut same));
    let top = fitted.iter().flatten().fold(0.0f64, |m, b| m.max(b.abs()));
    for (a, b) in fitted.iter().flatten().zip(same.iter().flatten()) {
        assert!(
            (a - b).abs() <= 1e-9 * top,
            "rescaled to its own variance: {a} → {b}"
        );
    }

    let mut rescaled = fitted.clone();
    assert!(bank.rescale(4.0 * own, noise_var, &mut rescaled));
    let rescaled_fit = bank.last().expect("the rescaled fit");
    assert!((rescaled_fit.scale2 / fit.scale2 - 4.0).abs() < 1e-9);
    assert_eq!(rescaled_fit.shape, fit.shape);

    let exact = transverse_projection(&mut bank, 2 * FIFTY_S);
    for h in [10, 20] {
        let before = rms(&fitted, &x, &y, h, 2_000..20_000);
        let after = rms(&rescaled, &x, &y, h, 2_000..20_000);
        let reference = rms(&exact, &x, &y, h, 2_000..20_000);
        eprintln!(
            "h = {h}: the quiet sea's fit {:.3}, rescaled {:.3} × the strong sea's projection",
            before / reference,
            after / reference
        );
        assert!(after < 0.95 * before, "h = {h}: {after} against {before}");
        assert!(
            after < 1.10 * reference,
            "h = {h}: {after} against {reference}"
        );
    }

    let mut fresh = FamilyBank::new(&spec()).expect("family bank");
    let untouched = fitted.clone();
    assert!(!fresh.rescale(own, noise_var, &mut fitted), "before a fit");
    assert_eq!(fitted, untouched);
}

/// The family's members are the simulator's correlations: the rough preset's roll and
/// pitch (a JONSWAP through a one-degree-of-freedom response, Hs² · gain² the scale) and
/// def_transverse (the paper's Gaussian, σ² the scale), the shape's density integrated
/// against cos ωτ, against `swellcast_sea`'s lag table. Why: every "true shape" figure
/// (the projection's tests, docs/research/adaptation) assumes the two agree; measured
/// within 1·10⁻⁸ of the variance at every lag to 120 s (bound 10⁻⁷; a pitch damping of
/// 0.31 for 0.3 misses it by 2 % at lag 0).
#[test]
fn the_family_holds_the_simulators_correlations() {
    use swellcast_sea::SeaConfig;
    let cfg = SeaConfig::preset("rough").expect("the rough preset");
    let members = [
        ("roll", ROLL, SCALE2),
        (
            "pitch",
            Shape::Response {
                tp: 11.0,
                tn: 5.5,
                zeta: 0.3,
            },
            25.0 * 0.25,
        ),
        ("def_transverse", TRANSVERSE, TRANSVERSE_SCALE2),
    ];
    let lags = [
        0usize, 7, 20, 60, 100, 200, 400, 800, 1200, 1600, 2000, 2399,
    ];
    for (name, shape, scale2) in members {
        let ch = cfg.channel_index(name).expect("a preset channel");
        let table = cfg.channels[ch]
            .correlation
            .lag_table(0.0, DT, lags[lags.len() - 1] + 1);
        // r(τ) = ∫₀^∞ S(ω) cos ωτ dω by the midpoint rule on a grid fine enough for
        // τ = 120 s (2·10⁻⁵ rad/s · 120 s = 2.4·10⁻³ rad a cell).
        let dw = 2e-5;
        let mut r = lags.map(|_| 0.0);
        for q in 0..(8.0 / dw) as usize {
            let w = (q as f64 + 0.5) * dw;
            let s = scale2 * shape.density(w) * dw;
            for (rv, k) in r.iter_mut().zip(lags) {
                *rv += s * (w * k as f64 * DT).cos();
            }
        }
        let var = table[0][0];
        for (rv, k) in r.iter().zip(lags) {
            let sim = table[k][0];
            assert!(
                (rv - sim).abs() < 1e-7 * var,
                "{name} at lag {k}: the family's {rv:.9e} against the simulator's {sim:.9e}"
            );
        }
    }
}
