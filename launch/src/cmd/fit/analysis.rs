//! One channel's offline fit: order selection, the chosen AR(M), its MA(q) forms and the
//! check of the real-time RLS estimate against the batch one (the paper's §3 quality check).
//!
//! Everything here is plain data (serde) so the text and the JSON report print the same
//! numbers.

use serde::Serialize;
use swellcast_model::order::{difference, fit_ar, select_order, ArFit, Criterion};
use swellcast_model::{is_invertible, ma_from_ar, sigma_a_from, Estimator, ModelSpec};

/// What the fit is asked to do (validated by the caller).
#[derive(Debug, Clone)]
pub struct FitOptions {
    pub max_order: usize,
    pub diff: usize,
    pub ma_orders: Vec<usize>,
    pub criterion: Criterion,
    pub dt: f64,
}

/// One row of the order-selection table (common sample).
#[derive(Debug, Clone, Serialize)]
pub struct OrderRow {
    pub order: usize,
    pub sigma_a: f64,
    pub fpe: f64,
    pub aic: f64,
    pub bic: f64,
}

/// The orders each criterion picks.
#[derive(Debug, Clone, Serialize)]
pub struct Choices {
    /// The criterion that picked [`ChannelFit::order`] (`--criterion`, FPE by default).
    pub criterion: &'static str,
    pub fpe: usize,
    pub aic: usize,
    pub bic: usize,
}

/// A batch AR(M) fit on its own sample (rows M..N−1 of W).
#[derive(Debug, Clone, Serialize)]
pub struct ArCoefficients {
    pub order: usize,
    pub nobs: usize,
    pub alpha: Vec<f64>,
    pub std_err: Vec<f64>,
    pub sigma_a: f64,
}

/// The MA(q) prediction form of the batch AR(M), in the layout of the paper's tables.
#[derive(Debug, Clone, Serialize)]
pub struct MaForm {
    pub q: usize,
    /// θ_1..θ_q by eq. (9).
    pub theta: Vec<f64>,
    /// σ_a by eq. (10), σ_W² = (1/N) Σ W².
    pub sigma_a: f64,
    pub invertible: bool,
}

/// The real-time estimator (RLS, λ = 1, default prior) run over the whole file, against the
/// batch AR(M) on the same W.
#[derive(Debug, Clone, Serialize)]
pub struct RlsComparison {
    pub order: usize,
    pub rls_alpha: Vec<f64>,
    pub batch_alpha: Vec<f64>,
    pub max_abs_diff: f64,
    /// max |Δα_j| / max |α_j(batch)|.
    pub max_rel_diff: f64,
    pub resets: u64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ChannelFit {
    pub channel: String,
    pub samples: usize,
    pub diff: usize,
    /// Length of W = Δᵖz.
    pub w_len: usize,
    /// Rows of the common estimation sample (N − p − Mmax).
    pub common_nobs: usize,
    pub orders: Vec<OrderRow>,
    pub choices: Choices,
    /// The chosen M.
    pub order: usize,
    pub ar: ArCoefficients,
    pub ma_forms: Vec<MaForm>,
    pub rls: RlsComparison,
}

/// Fits one channel. `raw` is the angle as read (degrees; circular channels still wrapped),
/// `unwrapped` the continuous angle the batch fit differences. Errors are the data's fault
/// (too short, constant) and name what is wrong.
pub fn fit_channel(
    channel: &str,
    raw: &[f64],
    unwrapped: &[f64],
    circular: bool,
    opts: &FitOptions,
) -> Result<ChannelFit, String> {
    let w = difference(unwrapped, opts.diff);
    let sel = select_order(&w, opts.max_order).map_err(|e| e.to_string())?;
    let orders = sel
        .fits
        .iter()
        .map(|f| OrderRow {
            order: f.order,
            sigma_a: f.sigma_a(),
            fpe: f.fpe,
            aic: f.aic,
            bic: f.bic,
        })
        .collect();
    let order = sel.chosen_order(opts.criterion);
    let choices = Choices {
        criterion: opts.criterion.name(),
        fpe: sel.chosen_order(Criterion::Fpe),
        aic: sel.chosen_order(Criterion::Aic),
        bic: sel.chosen_order(Criterion::Bic),
    };
    let batch = fit_ar(&w, order).map_err(|e| e.to_string())?;
    let sigma_w2 = w.iter().map(|v| v * v).sum::<f64>() / w.len() as f64;
    let ma_forms = opts
        .ma_orders
        .iter()
        .map(|&q| ma_form(&batch.alpha, q, sigma_w2))
        .collect();
    let rls = compare_rls(raw, circular, &batch, opts)?;
    Ok(ChannelFit {
        channel: channel.to_string(),
        samples: raw.len(),
        diff: opts.diff,
        w_len: w.len(),
        common_nobs: sel.fits[0].nobs,
        orders,
        choices,
        order,
        ar: ArCoefficients {
            order,
            nobs: batch.nobs,
            sigma_a: batch.sigma_a(),
            alpha: batch.alpha.clone(),
            std_err: batch.std_err.clone(),
        },
        ma_forms,
        rls,
    })
}

fn ma_form(alpha: &[f64], q: usize, sigma_w2: f64) -> MaForm {
    let mut theta = vec![0.0; q];
    ma_from_ar(alpha, q, &mut theta);
    MaForm {
        q,
        sigma_a: sigma_a_from(sigma_w2, &theta),
        invertible: is_invertible(&theta),
        theta,
    }
}

/// Runs the pipeline's estimator (same spec the estimator service would use, with the
/// chosen M) over the raw samples and compares its final α with the batch α.
fn compare_rls(
    raw: &[f64],
    circular: bool,
    batch: &ArFit,
    opts: &FitOptions,
) -> Result<RlsComparison, String> {
    let mut spec = ModelSpec::paper(opts.dt, circular);
    spec.diff = opts.diff;
    spec.ar_order = batch.order;
    spec.ma_order = opts.ma_orders.first().copied().unwrap_or(spec.ma_order);
    spec.forgetting = 1.0;
    let mut est = Estimator::new(&spec).map_err(|e| format!("estimator: {e}"))?;
    for &z in raw {
        est.update(z);
    }
    let rls_alpha = est.alpha().to_vec();
    let max_abs_diff = rls_alpha
        .iter()
        .zip(&batch.alpha)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    let scale = batch.alpha.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    Ok(RlsComparison {
        order: batch.order,
        max_abs_diff,
        max_rel_diff: if scale > 0.0 {
            max_abs_diff / scale
        } else {
            f64::NAN
        },
        resets: est.counters().resets,
        rls_alpha,
        batch_alpha: batch.alpha.clone(),
    })
}
