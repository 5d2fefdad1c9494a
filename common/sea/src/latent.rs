//! One latent stationary process: the lag table of its joint (x, x′, x″) covariance, the
//! diagonal correction, and the sequential generator — exact start-up through the
//! growing-order recursion, then the frozen order-L filter (a stationary VAR(L)).

use crate::correlation::Correlation;
use crate::cross::CrossSpec;
use crate::error::SeaError;
use crate::levinson::{PdLoss, Whittle};
use crate::portable::Gaussian;
use crate::var::VarStream;

/// Largest relative diagonal correction accepted for model-defined correlations (a white
/// noise of 1 % of the standard deviation); beyond it the model is rejected.
pub const MAX_CORRECTION_MODEL: f64 = 1e-4;
/// Largest relative correction for user tables: a table that needs more is not a
/// correlation (non-positive-definite), and is reported as such.
pub const MAX_CORRECTION_TABLE: f64 = 1e-9;
/// Most components of one latent: a `[[cross]]` group of up to [`crate::MAX_CHANNELS`].
pub const MAX_COMPONENTS: usize = crate::MAX_CHANNELS;
/// Refinement steps of the correction (bisection in log ε within one decade).
const BISECTION_STEPS: usize = 4;

/// What the build of one latent process found, for `-v` and the limits JSON.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LatentReport {
    /// `roll`, or `yaw.drift` for a heading's turn-rate process.
    pub name: String,
    /// 3 for (x, x′, x″), 1 for angle-only models.
    pub components: usize,
    /// L, the order of the streaming filter (lags kept).
    pub order: usize,
    /// ε of the paper's diagonal correction, Γ(0) ← Γ(0) + ε·diag Γ(0) (0 if none needed).
    pub correction: f64,
    /// Order at which the uncorrected recursion lost positive definiteness, if it did.
    pub lost_pd_at: Option<usize>,
}

/// Standardised Γ(0..=order) of the latent: entry (m, n) of Γ(s) is
/// (−1)ⁿ R⁽ᵐ⁺ⁿ⁾(s·Δt) / (sd_m sd_n). Returns the table and sd.
pub fn standardised_gamma(corr: &Correlation, dt: f64, order: usize) -> (Vec<f64>, [f64; 3]) {
    let q = corr.components();
    let table = corr.lag_table(0.0, dt, order + 1);
    let var = [table[0][0], -table[0][2], table[0][4]];
    let mut sd = [1.0; 3];
    for m in 0..q {
        sd[m] = var[m].sqrt();
    }
    let mut g = vec![0.0; (order + 1) * q * q];
    for (s, r) in table.iter().enumerate() {
        for m in 0..q {
            for n in 0..q {
                let sign = if n % 2 == 1 { -1.0 } else { 1.0 };
                g[s * q * q + m * q + n] = sign * r[m + n] / (sd[m] * sd[n]);
            }
        }
    }
    (g, sd)
}

fn corrected(gamma: &[f64], q: usize, eps: f64) -> Vec<f64> {
    let mut g = gamma.to_vec();
    for m in 0..q {
        g[m * q + m] += eps;
    }
    g
}

fn run_recursion(gamma: &[f64], q: usize, order: usize, eps: f64) -> Result<(), PdLoss> {
    let mut w = Whittle::new(corrected(gamma, q, eps), q, order)?;
    while w.order() < order {
        w.advance()?;
    }
    Ok(())
}

/// The smallest ε (to within a factor 10^(1/16)) for which the recursion runs to `order`:
/// the paper's remedy for the loss of positive definiteness (§5), i.e. adding a white
/// noise of variance ε·Var to every component.
pub fn find_correction(
    gamma: &[f64],
    q: usize,
    order: usize,
    max: f64,
) -> Result<(f64, Option<PdLoss>), PdLoss> {
    let first = match run_recursion(gamma, q, order, 0.0) {
        Ok(()) => return Ok((0.0, None)),
        Err(loss) => loss,
    };
    let mut hi = 1e-14;
    while run_recursion(gamma, q, order, hi).is_err() {
        hi *= 10.0;
        if hi > max * 1.000_001 {
            return Err(first);
        }
    }
    let mut lo = hi / 10.0;
    for _ in 0..BISECTION_STEPS {
        let mid = (lo * hi).sqrt();
        if run_recursion(gamma, q, order, mid).is_ok() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok((hi, Some(first)))
}

/// The generator of one latent process. After construction `next` never allocates.
pub struct LatentProcess {
    q: usize,
    order: usize,
    sd: [f64; MAX_COMPONENTS],
    whittle: Whittle,
    /// History and, from sample L on, the frozen order-L filter.
    var: VarStream,
    count: u64,
    noise: Gaussian,
    v: [f64; MAX_COMPONENTS],
    report: LatentReport,
}

impl LatentProcess {
    /// `lag`: the order L if given, else the lag beyond which the correlation is below
    /// `tolerance` (capped at `cap`). `key` names the configuration entry in errors.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        name: &str,
        key: &str,
        corr: &Correlation,
        dt: f64,
        lag: Option<usize>,
        tolerance: f64,
        cap: usize,
        noise: Gaussian,
    ) -> Result<Self, SeaError> {
        let q = corr.components();
        let order = lag
            .unwrap_or_else(|| corr.negligible_lag(dt, tolerance, cap))
            .max(1);
        let (gamma, sd) = standardised_gamma(corr, dt, order);
        let max = if matches!(corr, Correlation::Table { .. }) {
            MAX_CORRECTION_TABLE
        } else {
            MAX_CORRECTION_MODEL
        };
        Self::from_standardised(name, key, gamma, &sd[..q], order, max, noise)
    }

    /// A `[[cross]]` group: the p channels' latents generated jointly by the p-dimensional
    /// recursion from the group's R_s table (a table: correction at most
    /// [`MAX_CORRECTION_TABLE`], else it is rejected as not positive definite).
    pub fn build_joint(
        name: &str,
        key: &str,
        spec: &CrossSpec,
        tolerance: f64,
        cap: usize,
        noise: Gaussian,
    ) -> Result<Self, SeaError> {
        let order = spec.order(tolerance, cap).max(1);
        let gamma = spec.standardised_gamma(order);
        Self::from_standardised(
            name,
            key,
            gamma,
            &spec.sd(),
            order,
            MAX_CORRECTION_TABLE,
            noise,
        )
    }

    /// The common part: `gamma` = standardised Γ(0..=order) of a q = `sd.len()` component
    /// process; finds the diagonal correction (at most `max`) and sets up the stream.
    fn from_standardised(
        name: &str,
        key: &str,
        gamma: Vec<f64>,
        sd_in: &[f64],
        order: usize,
        max: f64,
        noise: Gaussian,
    ) -> Result<Self, SeaError> {
        let q = sd_in.len();
        assert!(
            (1..=MAX_COMPONENTS).contains(&q),
            "1 to {MAX_COMPONENTS} components"
        );
        let mut sd = [1.0; MAX_COMPONENTS];
        sd[..q].copy_from_slice(sd_in);
        let (eps, lost) = find_correction(&gamma, q, order, max).map_err(|loss| {
            SeaError::NotPositiveDefinite {
                key: key.to_string(),
                message: format!(
                    "the recursion loses it at lag {} (pivot {:e}) and a diagonal correction of {max:e} × variance does not restore it",
                    loss.order, loss.pivot
                ),
            }
        })?;
        if eps > 0.0 {
            tracing::info!(
                latent = name,
                correction = eps,
                lost_at = lost.map(|l| l.order),
                "diagonal correction applied"
            );
        }
        let whittle = Whittle::new(corrected(&gamma, q, eps), q, order)
            .map_err(|_| SeaError::config(key, "variance must be positive"))?;
        Ok(LatentProcess {
            q,
            order,
            sd,
            whittle,
            var: VarStream::new(q, order),
            count: 0,
            noise,
            v: [0.0; MAX_COMPONENTS],
            report: LatentReport {
                name: name.to_string(),
                components: q,
                order,
                correction: eps,
                lost_pd_at: lost.map(|l| l.order),
            },
        })
    }

    pub fn report(&self) -> &LatentReport {
        &self.report
    }

    /// The next sample (x, x′, x″) in physical units; x′, x″ are NaN for angle-only models.
    /// Sample k < L uses the order-k filter (so the sequence is exactly stationary from the
    /// first sample: X = A V of eq. (23)); from k = L on the frozen order-L filter.
    /// (For a `[[cross]]` group of more components: its first three.)
    pub fn next_sample(&mut self) -> [f64; 3] {
        let mut all = [f64::NAN; MAX_COMPONENTS];
        self.next_into(&mut all[..self.q]);
        [all[0], all[1], all[2]]
    }

    /// Components of the latent process.
    pub fn components(&self) -> usize {
        self.q
    }

    /// The next sample of all q components (physical units) into `out[..q]`.
    /// Sample k < L uses the order-k filter (so the sequence is exactly stationary from the
    /// first sample: X = A V of eq. (23)); from k = L on the frozen order-L filter.
    pub fn next_into(&mut self, out: &mut [f64]) {
        let q = self.q;
        let k = self.count as usize;
        self.count += 1;
        if k >= self.order {
            let z = self.var.next(&mut self.noise);
            for m in 0..q {
                out[m] = z[m] * self.sd[m];
            }
            return;
        }
        for v in self.v.iter_mut().take(q) {
            *v = self.noise.sample();
        }
        let mut z = [0.0; MAX_COMPONENTS];
        let phi = self.whittle.forward();
        for j in 1..=k {
            let blk = &phi[(j - 1) * q * q..j * q * q];
            let past = self.var.past(j);
            for r in 0..q {
                for c in 0..q {
                    z[r] += blk[r * q + c] * past[c];
                }
            }
        }
        let l = self.whittle.innovation_factor();
        for r in 0..q {
            for c in 0..=r {
                z[r] += l[r * q + c] * self.v[c];
            }
        }
        self.var.push(&z[..q]);
        // the recursion succeeded to every order up to L in `build`, with the same numbers
        let _ = self.whittle.advance();
        if k + 1 == self.order {
            self.var
                .freeze(self.whittle.forward(), self.whittle.innovation_factor());
        }
        for m in 0..q {
            out[m] = z[m] * self.sd[m];
        }
    }
}
