//! The frequency cells over which both integrals of a spectrum run: the block-mean
//! correlations of [`super::likelihood`] and the normal equations of [`super::project`].
//! Log-spaced, so a narrow peak is not missed while a few hundred cells cover the band;
//! the spectrum is integrated over each cell (Simpson), everything else is taken at its
//! centre. One definition, so the fit and the projection see the same sea.

use super::spectrum::Shape;

/// Frequency range (rad/s): the family's members hold their power within it (a JONSWAP
/// tail at 6 rad/s is below 1e-5 of its peak for Tp ≥ 5 s).
pub const NU_MIN: f64 = 0.02;
pub const NU_MAX: f64 = 6.0;
/// Cell width relative to its centre: a regressor reaching 50 s back turns its phase by
/// 0.5 rad across a cell at 0.7 rad/s (the roll band), where the midpoint rule is within
/// ~1 % (checked against the exact lag-domain projection in the tests).
pub const CELL_RATIO: f64 = 1.0 + 1.0 / 64.0;

/// Lower end for a heading's projection: its drift (∫u) has power down to 0 Hz; what
/// the regressors see below this (their responses vanish like ν at 0) is < 0.5 % of the
/// turn rate's variance for the family's slowest drift.
pub const NU_MIN_HEADING: f64 = 2e-4;

/// The cells' edges, NU_MIN · CELL_RATIO^k up to NU_MAX.
pub fn edges() -> Vec<f64> {
    edges_from(NU_MIN)
}

/// The cells' edges from `lo`, lo · CELL_RATIO^k up to NU_MAX.
pub fn edges_from(lo: f64) -> Vec<f64> {
    let q = ((NU_MAX / lo).ln() / CELL_RATIO.ln()).ceil() as usize;
    (0..=q).map(|k| lo * CELL_RATIO.powi(k as i32)).collect()
}

/// Centre of the cell between two edges.
pub fn centre(edge: &[f64]) -> f64 {
    0.5 * (edge[0] + edge[1])
}

/// ∫ S dω of `shape` (Hs = 1) over each cell, by Simpson's rule, into `power`
/// (one value per cell; `power.len()` = `edges.len()` − 1).
pub fn integrate(shape: &Shape, edges: &[f64], power: &mut [f64]) {
    let mut lo = shape.density(edges[0]);
    for (p, e) in power.iter_mut().zip(edges.windows(2)) {
        let hi = shape.density(e[1]);
        *p = (e[1] - e[0]) * (lo + 4.0 * shape.density(centre(e)) + hi) / 6.0;
        lo = hi;
    }
}
