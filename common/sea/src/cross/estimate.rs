//! Joint auto- and cross-covariances of a recorded multi-channel file: the paper's "the
//! correlation functions are computed from measured data" (§6), for a `[[cross]]` group
//! of kind `recorded`.
//!
//! *Why the biased (1/N) estimator*: Γ̂(s) = (1/N) Σ_t (y_{t+s} − ȳ)(y_t − ȳ)ᵀ is the
//! covariance sequence of the finite sample itself (extended by zeros), so its block
//! Toeplitz matrix of any order is positive semidefinite and the recursion can run on it;
//! the 1/(N − s) estimator has no such guarantee. A lag window w(s) whose own Toeplitz
//! matrices are positive semidefinite (Bartlett, Parzen: non-negative spectral windows)
//! keeps that property (Schur product theorem) while damping the noisy large lags.

use std::path::Path;
use swellcast_csv::{InputError, SeriesReader};

/// Lag window applied to the estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Taper {
    /// w = 1: the plain biased estimate.
    None,
    /// w(s) = 1 − s/(L+1).
    Bartlett,
    /// Parzen's window on u = s/(L+1): 1 − 6u² + 6u³ (u ≤ ½), 2(1 − u)³ (u > ½).
    Parzen,
}

impl Taper {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "none" => Some(Taper::None),
            "bartlett" => Some(Taper::Bartlett),
            "parzen" => Some(Taper::Parzen),
            _ => None,
        }
    }

    /// w(s) for the window of `max_lag` lags.
    pub fn weight(self, s: usize, max_lag: usize) -> f64 {
        let u = s as f64 / (max_lag + 1) as f64;
        match self {
            Taper::None => 1.0,
            Taper::Bartlett => 1.0 - u,
            Taper::Parzen if u <= 0.5 => 1.0 - 6.0 * u * u + 6.0 * u * u * u,
            Taper::Parzen => 2.0 * (1.0 - u).powi(3),
        }
    }
}

/// Γ̂(s)[a][b] = w(s) (1/N) Σ_t (y_a(t+s) − ȳ_a)(y_b(t) − ȳ_b), s = 0..=max_lag, of the
/// `columns` of a `t,<channel>…` file sampled at `dt` (p×p row-major per lag).
/// O(N · max_lag · p²) work, done once at configuration time.
pub fn estimate_cross_covariance(
    path: &Path,
    columns: &[String],
    dt: f64,
    max_lag: usize,
    taper: Taper,
) -> Result<Vec<f64>, InputError> {
    let mut reader = SeriesReader::open(path)?;
    let idx: Vec<usize> = columns
        .iter()
        .map(|c| {
            reader
                .channels()
                .iter()
                .position(|h| h == c)
                .ok_or_else(|| InputError::new(path, Some(1), format!("no column `{c}`")))
        })
        .collect::<Result<_, _>>()?;
    let p = columns.len();
    let mut row = vec![0.0; reader.channels().len()];
    let mut y = Vec::new(); // N × p, row-major
    while reader.next_row(&mut row)?.is_some() {
        y.extend(idx.iter().map(|&i| row[i]));
    }
    if let Some(file_dt) = reader.dt() {
        if (file_dt - dt).abs() > 0.01 * dt {
            return Err(InputError::new(
                path,
                None,
                format!("sampled every {file_dt} s but the sea has dt = {dt} s"),
            ));
        }
    }
    let n = y.len() / p.max(1);
    if n < 2 * (max_lag + 1) {
        return Err(InputError::new(
            path,
            None,
            format!(
                "{n} samples are too few to estimate {} lags (need ≥ {})",
                max_lag + 1,
                2 * (max_lag + 1)
            ),
        ));
    }
    for a in 0..p {
        let mean = (0..n).map(|t| y[t * p + a]).sum::<f64>() / n as f64;
        for t in 0..n {
            y[t * p + a] -= mean;
        }
    }
    let mut gamma = vec![0.0; (max_lag + 1) * p * p];
    for s in 0..=max_lag {
        let g = &mut gamma[s * p * p..(s + 1) * p * p];
        for t in 0..n - s {
            let (late, early) = (&y[(t + s) * p..(t + s + 1) * p], &y[t * p..(t + 1) * p]);
            for a in 0..p {
                for b in 0..p {
                    g[a * p + b] += late[a] * early[b];
                }
            }
        }
        let w = taper.weight(s, max_lag) / n as f64;
        for v in g.iter_mut() {
            *v *= w;
        }
    }
    if let Some(a) = (0..p).find(|&a| gamma[a * p + a] <= 0.0) {
        return Err(InputError::new(
            path,
            None,
            format!("column `{}` is constant", columns[a]),
        ));
    }
    Ok(gamma)
}
