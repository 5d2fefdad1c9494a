//! The joint prediction limit: the minimum mean-square error of the best linear predictor
//! of one channel's angle, rate and acceleration at t_K + h from the noisy pasts of
//! *every* channel of the sea, where [`crate::prediction_limit`] and
//! [`crate::heading_prediction_limit`] use the channel's own past alone.
//!
//! Why: the mixing matrix puts one latent into several channels (in the presets the
//! yaw holds 0.05 of the roll's latent, def_mast 0.5 of def_transverse's), so the other
//! channels' pasts hold part of a channel's future that its own past does not. The
//! univariate limit is the skill tables' yardstick; this one says how far below it a
//! predictor that uses its neighbours could go (docs/research/cross-channel).
//!
//! The past is the vector Y_{K−j} = (v_1, …, v_p)(K − j), j = 0..n−1, with v_a the
//! sample y_a of a level channel and the increment d_a = y_a(K−j) − y_a(K−j−1) of a
//! heading (a predictor of a heading with a finite error is a function of its increments,
//! see [`crate::limit_increments`]). Y is stationary with block covariances
//! Γ(s) = E[Y_{t+s} Y_tᵀ], built from S_ab(τ) = Σ_l M_al M_bl R_l(τ) (latents are
//! independent):
//! * level a, level b: S_ab(s), plus the noise σ_a² at s = 0 when a = b;
//! * heading a, level b: S_ab(s) − S_ab(s − 1); level a, heading b: S_ab(s) − S_ab(s + 1);
//! * headings a ≠ b: 2S_ab(s) − S_ab(s + 1) − S_ab(s − 1);
//! * heading a = b: the increments' own covariance (turn rate and noise included).
//!
//! The target Z (x_c⁽ᵐ⁾(t_K + h) of a level channel; z(t_K + h) − y_K, z′, z″ of a
//! heading) has c(j) = Cov(Y_{K−j}, Z) from the same sums at h + jΔt. The MSE is
//! Var Z − cᵀ T⁻¹ c for the block Toeplitz T of the past, computed by Whittle's
//! multivariate recursion (the paper's (27)–(30), [`crate::levinson`]) through the
//! backward innovations, newest sample first: ε̃_k = Y_{K−k} − Σ_{j=1..k} Ψ_{kj} Y_{K−k+j}
//! are uncorrelated with covariances Ṽ_k, so
//! MSE = Var Z − Σ_k g_kᵀ Ṽ_k⁻¹ g_k, g_k = c(k) − Σ_j Ψ_{kj} c(k − j),
//! and the partial sum over k < n/2 is the limit from the newest half of the past.
//! O(n² p³) for the recursion and O(n² p²) per target.

use crate::config::SeaConfig;
use crate::correlation::DERIVATIVES;
use crate::error::SeaError;
use crate::levinson::Whittle;
use crate::limit::{
    check_channel, check_horizon, check_whole_samples, ChannelParts, WienerLimit, MIN_PAST,
};
use crate::limit_increments::IncrementProblem;

/// One target of [`joint_prediction_limits`]: a channel (index into `cfg.channels`) at
/// a horizon (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTarget {
    pub channel: usize,
    pub horizon_s: f64,
}

/// The joint limit of each target, in order: see the module documentation. The past is
/// n = max(2L, [`MIN_PAST`]) samples of every channel (L the longest order among all
/// latents and turn rates), or `past`. `[[cross]]` groups are refused.
pub fn joint_prediction_limits(
    cfg: &SeaConfig,
    targets: &[JointTarget],
    past: Option<usize>,
) -> Result<Vec<WienerLimit>, SeaError> {
    solve(cfg, targets, past, usize::MAX, None)
}

/// A target's optimal weights for the angle, rate and acceleration on the past vector.
pub(crate) type Weights = [Vec<f64>; 3];

/// The joint limit of each target from at most `cap` past samples (one recursion for all
/// of them), and the optimal weights of its angle, rate and acceleration (zero where the
/// channel has no derivatives) on the past vector, `weights[m][s·p + b]` on Y_b(K − s):
/// the sample y_b − μ_b of a level channel, the increment of a heading
/// ([`crate::JointWienerPredictor`]).
pub(crate) fn joint_limits_and_weights(
    cfg: &SeaConfig,
    targets: &[JointTarget],
    cap: usize,
) -> Result<Vec<(WienerLimit, Weights)>, SeaError> {
    let mut weights = Vec::new();
    let limits = solve(cfg, targets, None, cap, Some(&mut weights))?;
    if limits.len() != weights.len() {
        return Err(SeaError::config(
            "channel",
            "no joint weights were computed",
        ));
    }
    Ok(limits.into_iter().zip(weights).collect())
}

fn solve(
    cfg: &SeaConfig,
    targets: &[JointTarget],
    past: Option<usize>,
    cap: usize,
    mut weights: Option<&mut Vec<Weights>>,
) -> Result<Vec<WienerLimit>, SeaError> {
    if !cfg.cross.is_empty() {
        return Err(SeaError::config(
            "cross",
            "the joint limit does not cover [[cross]] groups",
        ));
    }
    for t in targets {
        check_channel(cfg, t.channel)?;
        check_horizon(t.horizon_s)?;
        let smooth = smooth_row(cfg, t.channel);
        check_whole_samples(t.horizon_s, t.horizon_s / cfg.dt, smooth)?;
    }
    if targets.is_empty() {
        return Ok(Vec::new());
    }
    let p = cfg.channels.len();
    // as the own limits: at least one past sample
    let n = past.unwrap_or_else(|| default_past(cfg)).min(cap).max(1);
    let lags = LatentTables::new(cfg, 0.0, n + 1);
    let blocks = Blocks::build(cfg, &lags, n)?;
    let scale: Vec<f64> = (0..p)
        .map(|a| 1.0 / blocks.gamma[a * p + a].sqrt())
        .collect();
    let mut gamma = vec![0.0; n * p * p];
    for s in 0..n {
        for a in 0..p {
            for b in 0..p {
                gamma[(s * p + a) * p + b] =
                    blocks.gamma[(s * p + a) * p + b] * scale[a] * scale[b];
            }
        }
    }
    // Right-hand sides, standardised: rhs[t][m][j·p + b] = Cov(Y_b(K − j), Z_{t,m}) · scale_b.
    let mut problems = Vec::with_capacity(targets.len());
    let mut horizons: Vec<(f64, LatentTables)> = Vec::new();
    for t in targets {
        let at = match horizons.iter().position(|(h, _)| *h == t.horizon_s) {
            Some(i) => i,
            None => {
                horizons.push((t.horizon_s, LatentTables::new(cfg, t.horizon_s, n + 1)));
                horizons.len() - 1
            }
        };
        let mut tp = TargetProblem::build(cfg, &blocks, &lags, &horizons[at].1, *t, n)?;
        for rhs in tp.rhs.iter_mut() {
            for j in 0..n {
                for b in 0..p {
                    rhs[j * p + b] *= scale[b];
                }
            }
        }
        problems.push(tp);
    }
    // The smallest diagonal correction ε (relative: Γ is standardised) that keeps the
    // recursion positive definite, as the own limits do (noise-free smooth channels).
    let mut eps = 0.0;
    let (forms, half) = loop {
        let mut g = gamma.clone();
        for a in 0..p {
            g[a * p + a] += eps;
        }
        match innovation_forms(g, p, n, &problems, weights.as_deref_mut()) {
            Some(found) => break found,
            None if eps < 1e-4 => eps = if eps == 0.0 { 1e-14 } else { eps * 10.0 },
            None => {
                return Err(SeaError::NotPositiveDefinite {
                    key: "channel".into(),
                    message: "the block Toeplitz matrix of the channels' pasts stays singular"
                        .into(),
                })
            }
        }
    };
    // back from standardised coordinates: Y'_b = scale_b · Y_b
    if let Some(ws) = weights {
        for per in ws.iter_mut() {
            for a in per.iter_mut() {
                for (i, x) in a.iter_mut().enumerate() {
                    *x *= scale[i % p];
                }
            }
        }
    }
    Ok(problems
        .iter()
        .zip(forms.iter().zip(&half))
        .map(|(tp, (f, h))| {
            let rms = |m: usize, q: f64| (tp.variance[m] - q).max(0.0).sqrt();
            let deriv = |m: usize| if tp.smooth { rms(m, f[m]) } else { f64::NAN };
            WienerLimit {
                horizon_s: tp.horizon_s,
                angle_rms: rms(0, f[0]),
                rate_rms: deriv(1),
                accel_rms: deriv(2),
                past_samples: n,
                angle_rms_half_past: rms(0, *h),
                correction: eps,
            }
        })
        .collect())
}

/// Σ_k g_kᵀ Ṽ_k⁻¹ g_k per target (angle, rate, acceleration) over the whole past, and the
/// angle's over its newest half; `None` if the recursion loses positive definiteness.
fn innovation_forms(
    gamma: Vec<f64>,
    p: usize,
    n: usize,
    problems: &[TargetProblem],
    weights: Option<&mut Vec<Weights>>,
) -> Option<(Vec<[f64; 3]>, Vec<f64>)> {
    let mut whittle = Whittle::new(gamma, p, n - 1).ok()?;
    let mut g = vec![0.0; p];
    let mut w = vec![0.0; p];
    let mut hk = vec![0.0; p];
    let mut forms = vec![[0.0; 3]; problems.len()];
    let mut half = vec![0.0; problems.len()];
    let mut weights = weights;
    if let Some(ws) = weights.as_deref_mut() {
        *ws = problems
            .iter()
            .map(|_| [vec![0.0; n * p], vec![0.0; n * p], vec![0.0; n * p]])
            .collect();
    }
    for k in 0..n {
        if k > 0 {
            whittle.advance().ok()?;
        }
        let psi = whittle.backward();
        let l = whittle.backward_innovation_factor();
        for (ti, tp) in problems.iter().enumerate() {
            let kinds = if tp.smooth { 3 } else { 1 };
            for (m, (form, c)) in forms[ti].iter_mut().zip(&tp.rhs).take(kinds).enumerate() {
                g.copy_from_slice(&c[k * p..(k + 1) * p]);
                for j in 1..=k {
                    let blk = &psi[(j - 1) * p * p..j * p * p];
                    let cj = &c[(k - j) * p..(k - j + 1) * p];
                    for (r, gr) in g.iter_mut().enumerate() {
                        let row = &blk[r * p..(r + 1) * p];
                        *gr -= row.iter().zip(cj).map(|(a, b)| a * b).sum::<f64>();
                    }
                }
                // gᵀ Ṽ⁻¹ g = |L⁻¹ g|², Ṽ = L Lᵀ
                for r in 0..p {
                    let mut v = g[r];
                    for c2 in 0..r {
                        v -= l[r * p + c2] * w[c2];
                    }
                    w[r] = v / l[r * p + r];
                }
                *form += w.iter().map(|x| x * x).sum::<f64>();
                // The predictor Σ_k h_kᵀ ε̃_k, h_k = Ṽ_k⁻¹ g_k = L⁻ᵀ w: weight h_k on
                // Y_{K−k} and −Ψ_{kj}ᵀ h_k on Y_{K−k+j}.
                if let Some(ws) = weights.as_deref_mut() {
                    for r in (0..p).rev() {
                        let mut v = w[r];
                        for c2 in r + 1..p {
                            v -= l[c2 * p + r] * hk[c2];
                        }
                        hk[r] = v / l[r * p + r];
                    }
                    let a = &mut ws[ti][m];
                    for (x, h) in a[k * p..(k + 1) * p].iter_mut().zip(&hk) {
                        *x += h;
                    }
                    for j in 1..=k {
                        let blk = &psi[(j - 1) * p * p..j * p * p];
                        let at = &mut a[(k - j) * p..(k - j + 1) * p];
                        for (r, h) in hk.iter().enumerate() {
                            let row = &blk[r * p..(r + 1) * p];
                            for (x, b) in at.iter_mut().zip(row) {
                                *x -= b * h;
                            }
                        }
                    }
                }
            }
            if k + 1 == n / 2 {
                half[ti] = forms[ti][0];
            }
        }
    }
    Some((forms, half))
}

/// The univariate limits' past for the longest order of any channel: the joint limit and
/// the univariate one it is compared with should see the same number of samples.
pub fn default_past(cfg: &SeaConfig) -> usize {
    let order = cfg
        .channels
        .iter()
        .flat_map(|c| {
            let own = c.lag.unwrap_or_else(|| {
                c.correlation
                    .negligible_lag(cfg.dt, cfg.lag_tolerance, cfg.max_lag)
            });
            let drift = c.heading.as_ref().map(|h| {
                h.drift
                    .negligible_lag(cfg.dt, cfg.lag_tolerance, cfg.max_lag)
            });
            std::iter::once(own).chain(drift)
        })
        .max()
        .unwrap_or(1);
    (2 * order).clamp(MIN_PAST, crate::config::LAG_CEILING)
}

/// Every latent in the channel's row has derivatives (as the own limits decide it).
fn smooth_row(cfg: &SeaConfig, c: usize) -> bool {
    ChannelParts::of(cfg, c)
        .parts
        .iter()
        .all(|(_, corr, _)| corr.is_smooth())
}

/// Each latent's R_l⁽ᵏ⁾(offset + sΔt), s = 0..len, tabulated once (a JONSWAP latent's
/// table is a quadrature per lag).
struct LatentTables {
    tables: Vec<Option<Vec<[f64; DERIVATIVES]>>>,
}

impl LatentTables {
    fn new(cfg: &SeaConfig, offset: f64, len: usize) -> Self {
        let used = |l: usize| cfg.mixing.iter().any(|row| row[l] != 0.0);
        let tables = (0..cfg.channels.len())
            .map(|l| used(l).then(|| cfg.channels[l].correlation.lag_table(offset, cfg.dt, len)))
            .collect();
        LatentTables { tables }
    }

    /// S_ab⁽ᵏ⁾(offset + sΔt) = Σ_l M_al M_bl R_l⁽ᵏ⁾(offset + sΔt).
    fn sum(&self, cfg: &SeaConfig, a: usize, b: usize) -> Vec<[f64; DERIVATIVES]> {
        let len = self
            .tables
            .iter()
            .flatten()
            .map(Vec::len)
            .next()
            .unwrap_or(0);
        let mut acc = vec![[0.0; DERIVATIVES]; len];
        for (l, table) in self.tables.iter().enumerate() {
            let w = cfg.mixing[a][l] * cfg.mixing[b][l];
            let Some(table) = table else { continue };
            if w == 0.0 {
                continue;
            }
            for (x, r) in acc.iter_mut().zip(table) {
                for k in 0..DERIVATIVES {
                    x[k] += w * r[k];
                }
            }
        }
        acc
    }
}

fn is_heading(cfg: &SeaConfig, a: usize) -> bool {
    cfg.channels[a].heading.is_some()
}

/// Γ(0..n) of the past vector (p × p blocks, row-major), and each heading's own problem.
struct Blocks {
    gamma: Vec<f64>,
    p: usize,
}

impl Blocks {
    fn build(cfg: &SeaConfig, lags: &LatentTables, n: usize) -> Result<Self, SeaError> {
        let p = cfg.channels.len();
        let mut gamma = vec![0.0; n * p * p];
        for a in 0..p {
            for b in 0..p {
                let (ha, hb) = (is_heading(cfg, a), is_heading(cfg, b));
                let own: Vec<f64> = if a == b && ha {
                    IncrementProblem::build(cfg, a, 0.0, Some(n), usize::MAX)?.gamma
                } else {
                    let s = lags.sum(cfg, a, b);
                    let at = |i: i64| s[i.unsigned_abs() as usize][0];
                    (0..n as i64)
                        .map(|k| match (ha, hb) {
                            (false, false) => at(k),
                            (true, false) => at(k) - at(k - 1),
                            (false, true) => at(k) - at(k + 1),
                            (true, true) => 2.0 * at(k) - at(k + 1) - at(k - 1),
                        })
                        .collect()
                };
                for (k, v) in own.into_iter().enumerate() {
                    gamma[(k * p + a) * p + b] = v;
                }
            }
            if !is_heading(cfg, a) {
                gamma[a * p + a] += cfg.channels[a].noise_variance();
            }
        }
        if let Some(a) = (0..p).find(|&a| !(gamma[a * p + a] > 0.0 && gamma[a * p + a].is_finite()))
        {
            return Err(SeaError::config(
                format!("channel[{a}]"),
                "no variance: the joint limit needs every channel's samples to vary",
            ));
        }
        Ok(Blocks { gamma, p })
    }
}

/// One target's right-hand sides c(j) (angle, rate, acceleration; j-major, then
/// channel) and variances.
struct TargetProblem {
    horizon_s: f64,
    rhs: [Vec<f64>; 3],
    variance: [f64; 3],
    smooth: bool,
}

impl TargetProblem {
    fn build(
        cfg: &SeaConfig,
        blocks: &Blocks,
        lags: &LatentTables,
        at_horizon: &LatentTables,
        t: JointTarget,
        n: usize,
    ) -> Result<Self, SeaError> {
        let p = blocks.p;
        let c = t.channel;
        let h = t.horizon_s;
        let smooth = smooth_row(cfg, c);
        let hc = is_heading(cfg, c);
        let own = if hc {
            Some(IncrementProblem::build(cfg, c, h, Some(n), usize::MAX)?)
        } else {
            None
        };
        let mut rhs = [vec![0.0; n * p], vec![0.0; n * p], vec![0.0; n * p]];
        for b in 0..p {
            let hb = is_heading(cfg, b);
            if b == c {
                if let Some(own) = &own {
                    for (m, r) in rhs.iter_mut().enumerate() {
                        for j in 0..n {
                            r[j * p + b] = own.rhs[m][j];
                        }
                    }
                    continue;
                }
            }
            if cfg.mixing[c]
                .iter()
                .zip(&cfg.mixing[b])
                .all(|(x, y)| x * y == 0.0)
            {
                continue;
            }
            let hor = at_horizon.sum(cfg, c, b);
            let lag = lags.sum(cfg, c, b);
            for (m, r) in rhs.iter_mut().enumerate() {
                for j in 0..n {
                    let v = match (hc, hb, m) {
                        (false, false, _) => hor[j][m],
                        (false, true, _) => hor[j][m] - hor[j + 1][m],
                        (true, false, 0) => hor[j][0] - lag[j][0],
                        (true, false, _) => hor[j][m],
                        (true, true, 0) => hor[j][0] - hor[j + 1][0] - lag[j][0] + lag[j + 1][0],
                        (true, true, _) => hor[j][m] - hor[j + 1][m],
                    };
                    r[j * p + b] = v;
                }
            }
        }
        let variance = match &own {
            Some(own) => own.targets,
            None => {
                let s = lags.sum(cfg, c, c);
                [s[0][0], -s[0][2], s[0][4]]
            }
        };
        Ok(TargetProblem {
            horizon_s: h,
            rhs,
            variance,
            smooth,
        })
    }
}

#[cfg(test)]
mod tests;
