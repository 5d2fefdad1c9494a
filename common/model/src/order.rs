//! Batch order selection: the paper's offline "multiple regression analysis" (§3).
//!
//! The paper fixes the AR order M of W = Δᵖ z (eq. 1) offline from archived data with
//! Akaike's final prediction error (FPE, its reference [2], Akaike 1969), and uses the same
//! batch least-squares fit to judge the real-time RLS estimates (eqs. 4–5). This module is
//! that batch step: AR(1..Mmax) by least squares, each with coefficient standard errors,
//! residual variance and the FPE, AIC and BIC.
//!
//! # Definitions (chosen to agree with statsmodels, checked in `tests/oracle.rs`)
//!
//! Every order is fitted on the *same* estimation sample, the rows k = Mmax..N−1 of W
//! (n = N − Mmax), as `statsmodels.tsa.ar_model.ar_select_order` does; with a sample that
//! shrinks as M grows the criteria of different M are not comparable. No constant is fitted
//! (`trend='n'`): differencing has removed the mean. With SSR_M the residual sum of squares:
//!
//! - σ² = SSR_M / n (maximum likelihood; σ_a = √σ²), as statsmodels' `AutoRegResults.sigma2`;
//! - ln L = −n/2 · (ln(2π σ²) + 1);
//! - AIC = −2 ln L + 2 (M + 1); BIC = −2 ln L + ln(n) (M + 1) (statsmodels counts σ² as a
//!   parameter, hence M + 1);
//! - FPE = σ² (n + M)/(n − M): Akaike's 1969 FPE for a zero-mean AR(M), identical to
//!   statsmodels' `AutoRegResults.fpe` (Lütkepohl's form);
//! - standard error of α_j = √(σ² [(XᵀX)⁻¹]_jj), as statsmodels' non-robust `bse`.
//!
//! The chosen order minimises the criterion over M = 1..Mmax; ties go to the smaller M
//! (statsmodels sorts stably). statsmodels' `ar_select_order` also considers M = 0; we do
//! not, since a W with no autocorrelation has nothing to predict with.
//!
//! # Numerics
//!
//! One Householder QR of the augmented lag matrix [X | y] (n × (Mmax + 1)) serves every
//! order: the QR of the first M columns of X is the leading M × M block of R, and
//! SSR_M = Σ_{i=M..Mmax} (R_{i,Mmax})², a sum of squares with no cancellation (unlike
//! ‖y‖² − ‖Qᵀy‖²). Forming the normal equations would square the condition number, which
//! matters here: W of a narrow-band sea is strongly autocorrelated.

use nalgebra::{DMatrix, DVector};
use std::fmt;

/// Which criterion picks the order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Criterion {
    /// Akaike's final prediction error: the paper's criterion.
    Fpe,
    Aic,
    Bic,
}

impl Criterion {
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Fpe => "FPE",
            Criterion::Aic => "AIC",
            Criterion::Bic => "BIC",
        }
    }
}

/// Why a batch fit could not be made. These come from the data (too short, degenerate), so
/// callers report them; nothing here panics on input.
#[derive(Clone, Debug, PartialEq)]
pub enum OrderError {
    /// The order is 0, or more lags are asked for than samples are held back.
    InvalidOrder { order: usize, hold_back: usize },
    /// Fewer estimation rows than twice the number of coefficients.
    TooShort { samples: usize, needed: usize },
    /// A sample of W is NaN or infinite.
    NonFinite { index: usize },
    /// The lag matrix is (numerically) rank-deficient at this order, e.g. a constant angle.
    Singular { order: usize },
}

impl fmt::Display for OrderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OrderError::InvalidOrder { order, hold_back } => write!(
                f,
                "AR order {order} is invalid (must be ≥ 1 and ≤ the {hold_back} samples held back)"
            ),
            OrderError::TooShort { samples, needed } => write!(
                f,
                "too few samples for the batch fit: {samples} differenced samples, need at least {needed}"
            ),
            OrderError::NonFinite { index } => {
                write!(f, "differenced sample {index} is not finite")
            }
            OrderError::Singular { order } => write!(
                f,
                "the lag matrix is singular at AR order {order} (constant or degenerate series)"
            ),
        }
    }
}

impl std::error::Error for OrderError {}

/// One batch AR(M) least-squares fit.
#[derive(Clone, Debug, PartialEq)]
pub struct ArFit {
    pub order: usize,
    /// Estimation rows used (n).
    pub nobs: usize,
    /// α_1..α_M of eq. (1).
    pub alpha: Vec<f64>,
    /// Standard errors of α_1..α_M.
    pub std_err: Vec<f64>,
    /// σ² = SSR/n (maximum likelihood).
    pub sigma2: f64,
    pub fpe: f64,
    pub aic: f64,
    pub bic: f64,
}

impl ArFit {
    /// Residual standard deviation σ_a.
    pub fn sigma_a(&self) -> f64 {
        self.sigma2.sqrt()
    }

    pub fn criterion(&self, c: Criterion) -> f64 {
        match c {
            Criterion::Fpe => self.fpe,
            Criterion::Aic => self.aic,
            Criterion::Bic => self.bic,
        }
    }
}

/// AR(1..Mmax) on a common sample and the order each criterion chooses.
#[derive(Clone, Debug, PartialEq)]
pub struct OrderSelection {
    pub max_order: usize,
    /// `fits[M − 1]` is AR(M).
    pub fits: Vec<ArFit>,
}

impl OrderSelection {
    /// The order minimising `c` (smallest M on ties).
    pub fn chosen_order(&self, c: Criterion) -> usize {
        let mut best = 0;
        for (i, fit) in self.fits.iter().enumerate() {
            if fit.criterion(c) < self.fits[best].criterion(c) {
                best = i;
            }
        }
        best + 1
    }

    pub fn chosen(&self, c: Criterion) -> &ArFit {
        &self.fits[self.chosen_order(c) - 1]
    }
}

/// Least squares of W_k on (W_{k−1}, …, W_{k−L}) for rows k = hold_back..N−1, factored once
/// so that every order M ≤ L can be read off (see the module docs).
struct LagRegression {
    /// R of the QR of [X | y]: (L + 1) × (L + 1), upper triangular.
    r: DMatrix<f64>,
    nobs: usize,
    max_lag: usize,
}

impl LagRegression {
    fn new(w: &[f64], max_lag: usize, hold_back: usize) -> Result<Self, OrderError> {
        if max_lag == 0 || hold_back < max_lag {
            return Err(OrderError::InvalidOrder {
                order: max_lag,
                hold_back,
            });
        }
        if let Some(index) = w.iter().position(|v| !v.is_finite()) {
            return Err(OrderError::NonFinite { index });
        }
        let nobs = w.len().saturating_sub(hold_back);
        let needed = 2 * max_lag + 1;
        if nobs < needed {
            return Err(OrderError::TooShort {
                samples: w.len(),
                needed: needed + hold_back,
            });
        }
        let xy = DMatrix::from_fn(nobs, max_lag + 1, |row, col| {
            let k = hold_back + row;
            if col < max_lag {
                w[k - 1 - col]
            } else {
                w[k]
            }
        });
        let r = xy.qr().r();
        Ok(LagRegression { r, nobs, max_lag })
    }

    /// AR(M) from the leading block of R.
    fn fit(&self, order: usize) -> Result<ArFit, OrderError> {
        let m = order;
        let l = self.max_lag;
        let r_m = self.r.view((0, 0), (m, m)).into_owned();
        // Rank check relative to the largest diagonal element of the full factor.
        let scale = (0..l).map(|i| self.r[(i, i)].abs()).fold(0.0_f64, f64::max);
        let tol = scale * f64::EPSILON * (self.nobs as f64);
        if scale == 0.0 || (0..m).any(|i| self.r[(i, i)].abs() <= tol) {
            return Err(OrderError::Singular { order: m });
        }
        let qty = DVector::from_fn(m, |i, _| self.r[(i, l)]);
        let alpha = r_m
            .solve_upper_triangular(&qty)
            .ok_or(OrderError::Singular { order: m })?;
        let ssr: f64 = (m..=l).map(|i| self.r[(i, l)].powi(2)).sum();
        let r_inv = r_m
            .solve_upper_triangular(&DMatrix::identity(m, m))
            .ok_or(OrderError::Singular { order: m })?;

        let n = self.nobs as f64;
        let k = m as f64;
        let sigma2 = ssr / n;
        // (XᵀX)⁻¹ = R⁻¹ R⁻ᵀ: its diagonal is the squared row norms of R⁻¹.
        let std_err = (0..m)
            .map(|i| (sigma2 * r_inv.row(i).norm_squared()).sqrt())
            .collect();
        let neg2_llf = n * ((2.0 * std::f64::consts::PI * sigma2).ln() + 1.0);
        Ok(ArFit {
            order: m,
            nobs: self.nobs,
            alpha: alpha.iter().copied().collect(),
            std_err,
            sigma2,
            fpe: sigma2 * (n + k) / (n - k),
            aic: neg2_llf + 2.0 * (k + 1.0),
            bic: neg2_llf + n.ln() * (k + 1.0),
        })
    }
}

/// AR(1..=max_order) fitted to `w` on the common sample k = max_order..N−1.
pub fn select_order(w: &[f64], max_order: usize) -> Result<OrderSelection, OrderError> {
    let reg = LagRegression::new(w, max_order, max_order)?;
    let fits = (1..=max_order)
        .map(|m| reg.fit(m))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(OrderSelection { max_order, fits })
}

/// AR(`order`) fitted to `w` on its own sample k = order..N−1 (statsmodels'
/// `AutoReg(W, order, trend='n').fit()`). This is the least-squares solution the paper's
/// RLS (eqs. 4–5, λ = 1) converges to, so it is the batch reference for the RLS estimate.
pub fn fit_ar(w: &[f64], order: usize) -> Result<ArFit, OrderError> {
    LagRegression::new(w, order, order)?.fit(order)
}

/// Δᵖ of a whole series as p repeated first differences (the same operation order as
/// `numpy.diff(z, n=p)`, so oracle fixtures compare bit for bit). Length N − p.
pub fn difference(z: &[f64], p: usize) -> Vec<f64> {
    let mut w = z.to_vec();
    for _ in 0..p {
        if w.is_empty() {
            break;
        }
        for k in 0..w.len() - 1 {
            w[k] = w[k + 1] - w[k];
        }
        w.pop();
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic AR(2) driven by a small LCG (no RNG crate needed in unit tests).
    fn ar2(n: usize) -> Vec<f64> {
        let mut state: u64 = 12345;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut w = vec![0.0; n];
        for k in 2..n {
            w[k] = 1.2 * w[k - 1] - 0.5 * w[k - 2] + noise();
        }
        w
    }

    #[test]
    fn recovers_ar2_and_chooses_two_or_more() {
        let w = ar2(4000);
        let sel = select_order(&w, 6).expect("fit");
        let chosen = sel.chosen_order(Criterion::Bic);
        assert_eq!(chosen, 2);
        let fit = fit_ar(&w, 2).expect("fit");
        assert!((fit.alpha[0] - 1.2).abs() < 0.03, "{:?}", fit.alpha);
        assert!((fit.alpha[1] + 0.5).abs() < 0.03, "{:?}", fit.alpha);
        // Uniform(−½, ½) noise has variance 1/12.
        assert!((fit.sigma2 - 1.0 / 12.0).abs() < 0.005, "{}", fit.sigma2);
        assert!(fit.std_err.iter().all(|s| *s > 0.0 && *s < 0.05));
    }

    #[test]
    fn ssr_from_qr_matches_direct_residuals() {
        let w = ar2(300);
        let fit = fit_ar(&w, 3).expect("fit");
        let ssr: f64 = (3..w.len())
            .map(|k| {
                let pred: f64 = (0..3).map(|j| fit.alpha[j] * w[k - 1 - j]).sum();
                (w[k] - pred).powi(2)
            })
            .sum();
        assert!((ssr / fit.nobs as f64 - fit.sigma2).abs() < 1e-12 * fit.sigma2);
    }

    #[test]
    fn degenerate_input_is_an_error_not_a_panic() {
        assert_eq!(
            select_order(&[0.0; 100], 4),
            Err(OrderError::Singular { order: 1 })
        );
        assert!(matches!(
            select_order(&[1.0, 2.0, 3.0], 4),
            Err(OrderError::TooShort { .. })
        ));
        assert!(matches!(
            select_order(&ar2(50), 0),
            Err(OrderError::InvalidOrder { .. })
        ));
        let mut w = ar2(100);
        w[40] = f64::NAN;
        assert_eq!(
            select_order(&w, 3),
            Err(OrderError::NonFinite { index: 40 })
        );
    }

    #[test]
    fn difference_matches_binomial_form() {
        let z: Vec<f64> = (0..10)
            .map(|k| (k as f64).powi(3) + 0.5 * k as f64)
            .collect();
        let w = difference(&z, 3);
        assert_eq!(w.len(), 7);
        // Δ³ of k³ is 6, of a linear term 0.
        assert!(w.iter().all(|v| (*v - 6.0).abs() < 1e-9));
        assert!(difference(&[1.0], 3).is_empty());
    }
}
