//! Oracles: swellcast-model's RLS, ψ weights, fixed-θ ARIMA(0,3,2) forecasts and V(l)
//! against statsmodels (fixtures from `python3 common/model/oracle/gen_fixtures.py`;
//! what each checks and why the tolerance: docs/oracles.md). The order-selection oracle
//! is in `oracle_order.rs`.
//!
//! Sign conventions: the paper's θ(B) = 1 − Σθ_j Bʲ, statsmodels' MA is 1 + Σ ma_j Bʲ, so
//! the generator passed ma_j = −θ_j; the fixtures store the paper's θ.

mod support;

use support::{floats, load_json, read_series};
use swellcast_model::order::fit_ar;
use swellcast_model::{
    forecast_variance, psi_weights, ArRls, Estimator, Forecaster, ModelParams, ModelSpec,
    Prediction,
};

/// ‖got − want‖∞ / ‖want‖∞: coefficient vectors mix large and near-zero entries, so the
/// error is relative to the vector's size, not to each (possibly tiny) entry.
fn vec_rel_err(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let err = got
        .iter()
        .zip(want)
        .fold(0.0_f64, |a, (g, w)| a.max((g - w).abs()));
    err / scale
}

/// (data set name, `AutoReg(W, M, trend='n').fit()` params for M = `order`, W, p, z file).
fn autoreg_case(name: &str, order: usize) -> (Vec<f64>, Vec<f64>, usize, Option<String>) {
    let all = load_json("order_selection.json");
    let ds = all["datasets"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["name"] == name)
        .unwrap_or_else(|| panic!("no data set {name}"))
        .clone();
    let params = floats(&ds["own"][order - 1]["params"]);
    let w = floats(&ds["w"]);
    let p = ds["diff"].as_u64().unwrap() as usize;
    let file = ds["z_file"].as_str().map(str::to_string);
    (params, w, p, file)
}

const RLS_CASES: [&str; 3] = ["ar4", "sea_roll", "sea_pitch"];
const RLS_ORDER: usize = 5;

/// Explicit prior r² = 1e10 / mean(W²). P₀ = r²I is a ridge penalty 1/r², so the bias
/// falls as 1/r²; measured with the information-form start of `ArRls` (‖Δα‖∞/‖α‖∞):
/// 1e6 → ~1e-8, 1e8 → ~1e-10, 1e10 → ~1e-12, default prior → ~4e-15.
const P0_SCALE: f64 = 1e10;

fn mean_square(w: &[f64]) -> f64 {
    w.iter().map(|v| v * v).sum::<f64>() / w.len() as f64
}

#[test]
fn rls_converges_to_autoreg_ols() {
    for name in RLS_CASES {
        let (ols, w, _, _) = autoreg_case(name, RLS_ORDER);
        let p0 = Some(P0_SCALE / mean_square(&w));
        let mut rls = ArRls::new(RLS_ORDER, 1.0, p0).expect("rls");
        for &x in &w {
            rls.update(x);
        }
        let err = vec_rel_err(rls.alpha(), &ols);
        assert!(
            err < 1e-8,
            "{name} p0 {p0:?}: RLS α {:?} vs OLS {ols:?}: rel err {err:e}",
            rls.alpha()
        );
        assert_eq!(rls.resets(), 0, "{name}: RLS reset");
    }
}

/// "After a few hundred samples": RLS after the first 300 W against the batch OLS of the
/// same 300 (`order::fit_ar`, itself checked against `AutoReg` in `oracle_order.rs`).
#[test]
fn rls_equals_batch_ols_after_300_samples() {
    for name in RLS_CASES {
        let (_, w, _, _) = autoreg_case(name, RLS_ORDER);
        let w = &w[..300];
        let ols = fit_ar(w, RLS_ORDER).expect("batch fit").alpha;
        let mut rls = ArRls::new(RLS_ORDER, 1.0, None).expect("rls");
        for &x in w {
            rls.update(x);
        }
        let err = vec_rel_err(rls.alpha(), &ols);
        assert!(err < 1e-8, "{name}: after 300 samples rel err {err:e}");
    }
}

/// The same with the estimator's default prior (`p0: None`, r² = P0_RELATIVE / mean ω²).
#[test]
fn rls_default_prior_converges_to_autoreg_ols() {
    for name in RLS_CASES {
        let (ols, w, _, _) = autoreg_case(name, RLS_ORDER);
        let mut rls = ArRls::new(RLS_ORDER, 1.0, None).expect("rls");
        for &x in &w {
            rls.update(x);
        }
        let err = vec_rel_err(rls.alpha(), &ols);
        assert!(err < 1e-8, "{name} default p0: rel err {err:e}");
    }
}

/// P₀ = r²I is a ridge penalty 1/r²: a small r must visibly *not* reach OLS, which shows
/// the convergence test above discriminates.
#[test]
fn rls_with_small_prior_is_ridge_biased() {
    let (ols, w, _, _) = autoreg_case("sea_roll", RLS_ORDER);
    let mut rls = ArRls::new(RLS_ORDER, 1.0, Some(0.01 / mean_square(&w))).expect("rls");
    for &x in &w {
        rls.update(x);
    }
    assert!(vec_rel_err(rls.alpha(), &ols) > 1e-4);
}

#[test]
fn estimator_alpha_converges_to_autoreg_ols() {
    for name in ["sea_roll", "sea_pitch"] {
        let (ols, w, p, file) = autoreg_case(name, RLS_ORDER);
        let z = read_series(&file.expect("data set with a z file"));
        let mut spec = ModelSpec::paper(0.05, false);
        spec.diff = p;
        spec.ar_order = RLS_ORDER;
        spec.forgetting = 1.0;
        spec.p0 = Some(P0_SCALE / mean_square(&w));
        let mut est = Estimator::new(&spec).expect("estimator");
        for &x in &z {
            est.update(x);
        }
        let err = vec_rel_err(est.alpha(), &ols);
        assert!(
            err < 1e-8,
            "{name}: estimator α {:?} vs OLS {ols:?}: rel err {err:e}",
            est.alpha()
        );
    }
}

#[test]
fn psi_weights_equal_arma2ma() {
    let fx = load_json("psi_weights.json");
    for case in fx["cases"].as_array().unwrap() {
        let p = case["diff"].as_u64().unwrap() as usize;
        let theta = floats(&case["theta"]);
        let want = floats(&case["psi"]);
        let mut psi = vec![0.0; want.len()];
        psi_weights(&theta, p, &mut psi);
        for (j, (g, w)) in psi.iter().zip(&want).enumerate() {
            // ψ grows like j^(p−1); the recursion is exact arithmetic on short sums.
            let err = (g - w).abs() / w.abs().max(1.0);
            assert!(err < 1e-12, "p {p} θ {theta:?}: ψ_{j} = {g}, arma2ma {w}");
        }
    }
}

struct ArimaFixture {
    theta: Vec<f64>,
    sigma_a: f64,
    horizons: Vec<usize>,
    /// (origin K, mean, se_mean) per origin.
    origins: Vec<(usize, Vec<f64>, Vec<f64>)>,
    z: Vec<f64>,
}

fn arima_fixture() -> ArimaFixture {
    let fx = load_json("arima032_forecasts.json");
    assert_eq!(fx["diff"], 3);
    let origins = fx["origins"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| {
            (
                o["origin"].as_u64().unwrap() as usize,
                floats(&o["mean"]),
                floats(&o["se_mean"]),
            )
        })
        .collect();
    ArimaFixture {
        theta: floats(&fx["theta"]),
        sigma_a: fx["sigma2"].as_f64().unwrap().sqrt(),
        horizons: fx["horizons"]
            .as_array()
            .unwrap()
            .iter()
            .map(|h| h.as_u64().unwrap() as usize)
            .collect(),
        origins,
        z: read_series(fx["z_file"].as_str().unwrap()),
    }
}

/// Runs the forecaster with fixed θ over the fixture's z and calls `check(K, out)` at each
/// origin K (predictions of K + l from samples ≤ K).
fn run_fixed_theta(fx: &ArimaFixture, mut check: impl FnMut(usize, &[Prediction])) {
    let mut spec = ModelSpec::paper(1.0, false);
    spec.diff = 3;
    spec.ma_order = fx.theta.len();
    let horizons: Vec<f64> = fx.horizons.iter().map(|&l| l as f64).collect();
    let mut fc = Forecaster::new(&spec, &horizons).expect("forecaster");
    assert_eq!(fc.horizon_steps(), &fx.horizons[..]);
    let params = ModelParams::fixed(&fx.theta, fx.sigma_a);
    let mut out = vec![Prediction::default(); horizons.len()];
    let mut next = 0;
    for (k, &z) in fx.z.iter().enumerate() {
        fc.step(z, &params, &mut out);
        if next < fx.origins.len() && fx.origins[next].0 == k {
            check(next, &out);
            next += 1;
        }
    }
    assert_eq!(next, fx.origins.len(), "not every origin was reached");
}

#[test]
fn fixed_theta_arima032_forecasts_equal_statsmodels() {
    let fx = arima_fixture();
    run_fixed_theta(&fx, |i, out| {
        let (k, mean, _) = &fx.origins[i];
        for (j, pred) in out.iter().enumerate() {
            let err = (pred.angle - mean[j]).abs() / mean[j].abs().max(1e-3);
            assert!(
                err < 1e-6,
                "origin {k} l {}: ẑ = {}, statsmodels {} (rel {err:e})",
                fx.horizons[j],
                pred.angle,
                mean[j]
            );
        }
    });
}

#[test]
fn forecast_variance_within_2_percent_of_se_mean_squared() {
    let fx = arima_fixture();
    let max_l = *fx.horizons.iter().max().unwrap();
    let mut psi = vec![0.0; max_l];
    psi_weights(&fx.theta, 3, &mut psi);
    run_fixed_theta(&fx, |i, out| {
        let (k, _, se) = &fx.origins[i];
        for (j, pred) in out.iter().enumerate() {
            let l = fx.horizons[j];
            let want = se[j] * se[j];
            let v_fn = forecast_variance(&psi, fx.sigma_a, l);
            let v_fc = pred.sd * pred.sd;
            for (what, v) in [("forecast_variance", v_fn), ("Prediction.sd²", v_fc)] {
                let rel = (v - want).abs() / want;
                assert!(
                    rel < 0.02,
                    "origin {k} l {l}: {what} {v} vs se_mean² {want} ({rel:e})"
                );
            }
        }
    });
}
