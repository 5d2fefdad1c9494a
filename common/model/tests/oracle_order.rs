//! Oracle: batch order selection (`swellcast_model::order`) against statsmodels.
//!
//! Fixtures from `python3 common/model/oracle/gen_fixtures.py` (docs/oracles.md). For each
//! data set (a simulated AR(4) on W, a sea-like roll on Δ³, a sea-like pitch on Δ²) the
//! generator fitted `AutoReg(W, M, trend='n', hold_back=Mmax)` (the common sample that
//! `ar_select_order` uses) and `AutoReg(W, M, trend='n')` (each fit's own sample), and
//! recorded `ar_select_order`'s AIC and BIC choices and the argmin of the FPE.

mod support;

use serde_json::Value;
use support::{floats, load_json, read_series};
use swellcast_model::order::{difference, fit_ar, select_order, ArFit, Criterion};

fn assert_rel(label: &str, got: f64, want: f64, tol: f64) {
    let err = (got - want).abs() / want.abs().max(1e-300);
    assert!(
        err <= tol,
        "{label}: got {got:e}, want {want:e}, rel err {err:e} > {tol:e}"
    );
}

fn assert_fit(label: &str, fit: &ArFit, want: &Value) {
    assert_eq!(
        fit.nobs as u64,
        want["nobs"].as_u64().expect("nobs"),
        "{label} nobs"
    );
    let params = floats(&want["params"]);
    let bse = floats(&want["bse"]);
    assert_eq!(fit.alpha.len(), params.len(), "{label} order");
    for j in 0..params.len() {
        // Coefficients can be small; compare relative to the largest.
        let scale = params.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        let err = (fit.alpha[j] - params[j]).abs() / scale;
        assert!(
            err < 1e-9,
            "{label} α_{}: {} vs {} ({err:e})",
            j + 1,
            fit.alpha[j],
            params[j]
        );
        assert_rel(
            &format!("{label} se(α_{})", j + 1),
            fit.std_err[j],
            bse[j],
            1e-8,
        );
    }
    assert_rel(
        &format!("{label} σ²"),
        fit.sigma2,
        want["sigma2"].as_f64().unwrap(),
        1e-9,
    );
    assert_rel(
        &format!("{label} FPE"),
        fit.fpe,
        want["fpe"].as_f64().unwrap(),
        1e-9,
    );
    assert_rel(
        &format!("{label} AIC"),
        fit.aic,
        want["aic"].as_f64().unwrap(),
        1e-10,
    );
    assert_rel(
        &format!("{label} BIC"),
        fit.bic,
        want["bic"].as_f64().unwrap(),
        1e-10,
    );
}

fn datasets() -> Vec<Value> {
    load_json("order_selection.json")["datasets"]
        .as_array()
        .expect("datasets")
        .clone()
}

#[test]
fn criteria_on_the_common_sample_equal_statsmodels() {
    for ds in datasets() {
        let name = ds["name"].as_str().unwrap();
        let w = floats(&ds["w"]);
        let max = ds["max_order"].as_u64().unwrap() as usize;
        let sel = select_order(&w, max).expect("select_order");
        let want = ds["common"].as_array().unwrap();
        assert_eq!(sel.fits.len(), want.len());
        for (fit, want) in sel.fits.iter().zip(want) {
            assert_fit(&format!("{name} common AR({})", fit.order), fit, want);
        }
        // ar_select_order's own AIC table (it recomputes the criteria from OLS residuals).
        let table = ds["ar_select_order_aic_values"].as_object().unwrap();
        for fit in &sel.fits {
            let v = table[&fit.order.to_string()].as_f64().unwrap();
            assert_rel(
                &format!("{name} ar_select_order AIC({})", fit.order),
                fit.aic,
                v,
                1e-10,
            );
        }
    }
}

#[test]
fn order_choice_equals_statsmodels() {
    for ds in datasets() {
        let name = ds["name"].as_str().unwrap();
        let w = floats(&ds["w"]);
        let max = ds["max_order"].as_u64().unwrap() as usize;
        let sel = select_order(&w, max).expect("select_order");
        let choice = &ds["choice"];
        for (c, key) in [
            (Criterion::Fpe, "fpe"),
            (Criterion::Aic, "aic"),
            (Criterion::Bic, "bic"),
        ] {
            let want = choice[key].as_u64().unwrap() as usize;
            // ar_select_order may pick M = 0; the fixtures are chosen so it does not.
            assert!(want >= 1, "{name}: statsmodels chose M = 0 by {key}");
            assert_eq!(sel.chosen_order(c), want, "{name}: order by {key}");
        }
    }
}

#[test]
fn own_sample_fits_equal_autoreg_fit() {
    for ds in datasets() {
        let name = ds["name"].as_str().unwrap();
        let w = floats(&ds["w"]);
        for (i, want) in ds["own"].as_array().unwrap().iter().enumerate() {
            let m = i + 1;
            let fit = fit_ar(&w, m).expect("fit_ar");
            assert_fit(&format!("{name} own AR({m})"), &fit, want);
        }
    }
}

#[test]
fn differencing_reproduces_the_fixture_w_exactly() {
    for ds in datasets() {
        let Some(file) = ds["z_file"].as_str() else {
            continue;
        };
        let z = read_series(file);
        let p = ds["diff"].as_u64().unwrap() as usize;
        let w = difference(&z, p);
        assert_eq!(w, floats(&ds["w"]), "{file}: Δ^{p} differs from numpy.diff");
    }
}
