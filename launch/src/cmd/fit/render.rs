//! The text report of `swellcast fit`: one block per channel, laid out like the paper's
//! tables (θ_1, θ_2, (θ_3), σ_a) plus the order-selection table and the RLS check.

use super::analysis::ChannelFit;
use std::fmt::Write;

/// Significant digits for criteria and coefficients: enough to compare with statsmodels
/// by eye, short enough to read.
fn sci(v: f64) -> String {
    format!("{v:.6e}")
}

pub fn channel_report(f: &ChannelFit, dt: f64) -> String {
    let mut s = String::new();
    // Writing to a String cannot fail; `let _` keeps clippy quiet without unwraps.
    let _ = writeln!(
        s,
        "channel {}: {} samples, Δt = {} s, W = Δ^{} z ({} values), common sample n = {}",
        f.channel, f.samples, dt, f.diff, f.w_len, f.common_nobs
    );
    let _ = writeln!(
        s,
        "order selection: AR(M) least squares on W, no constant, same sample for every M"
    );
    let _ = writeln!(
        s,
        "  {:>3}  {:>13}  {:>13}  {:>14}  {:>14}",
        "M", "sigma_a", "FPE", "AIC", "BIC"
    );
    for r in &f.orders {
        let mark = if r.order == f.order { " *" } else { "" };
        let _ = writeln!(
            s,
            "  {:>3}  {:>13}  {:>13}  {:>14.4}  {:>14.4}{mark}",
            r.order,
            sci(r.sigma_a),
            sci(r.fpe),
            r.aic,
            r.bic
        );
    }
    let c = &f.choices;
    let _ = writeln!(
        s,
        "chosen M = {} by {} (FPE: {}, AIC: {}, BIC: {})",
        f.order, c.criterion, c.fpe, c.aic, c.bic
    );
    let _ = writeln!(
        s,
        "AR({}) on its own sample (n = {}), sigma_a = {}:",
        f.ar.order,
        f.ar.nobs,
        sci(f.ar.sigma_a)
    );
    let _ = writeln!(s, "  {:>3}  {:>14}  {:>12}", "j", "alpha_j", "s.e.");
    for (j, (a, e)) in f.ar.alpha.iter().zip(&f.ar.std_err).enumerate() {
        let _ = writeln!(s, "  {:>3}  {:>14.6}  {:>12.6}", j + 1, a, e);
    }
    let _ = writeln!(
        s,
        "MA forms (eq. 9 from the AR({}) alpha; sigma_a by eq. 10):",
        f.order
    );
    for m in &f.ma_forms {
        let thetas: Vec<String> = m
            .theta
            .iter()
            .enumerate()
            .map(|(j, t)| format!("theta{} = {t:.4}", j + 1))
            .collect();
        let _ = writeln!(
            s,
            "  MA({}): {}  sigma_a = {}  invertible: {}",
            m.q,
            thetas.join("  "),
            sci(m.sigma_a),
            if m.invertible { "yes" } else { "no" }
        );
    }
    let r = &f.rls;
    let _ = writeln!(
        s,
        "RLS (lambda = 1, whole file) vs batch AR({}): max |diff| = {}, max rel = {} (of max |alpha|), resets = {}",
        r.order,
        sci(r.max_abs_diff),
        sci(r.max_rel_diff),
        r.resets
    );
    s
}
