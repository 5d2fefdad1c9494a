//! The reliability horizon (issue 5) of the paper model: the longest configured horizon
//! whose 95 % half-width (eq. 18, 1.96·√V(l)) stays within a tolerance at it and at
//! every shorter configured horizon. The pointing side uses it to know how far ahead a
//! forecast can be trusted. (The direct model computes its own over every whole-sample
//! step, `direct::DirectPrediction::reliable_s`.)
//!
//! One function, so `swellcast predict` and the pipeline's predictor give the same
//! number bit for bit.

use crate::{two_sided_z, Prediction, MAX_HORIZONS};

/// Default tolerance, degrees (the direct model's `DirectSpec::tolerance_deg`).
pub const DEFAULT_TOLERANCE_DEG: f64 = 0.05;

/// Longest horizon (s) of `preds` (any order, at most [`MAX_HORIZONS`] are looked at)
/// whose 1.96·sd is ≤ `tolerance_deg` at it and every shorter horizon; 0 if none.
pub fn reliable_horizon_s(preds: &[Prediction], tolerance_deg: f64) -> f64 {
    let z95 = two_sided_z(0.95);
    let preds = &preds[..preds.len().min(MAX_HORIZONS)];
    // The shortest horizon outside the tolerance bounds the answer (no sort: this runs
    // per sample in the predictor).
    let within = |p: &Prediction| z95 * p.sd <= tolerance_deg; // false for a NaN sd
    let first_bad = preds
        .iter()
        .filter(|p| !within(p))
        .map(|p| p.horizon_s)
        .fold(f64::INFINITY, f64::min);
    preds
        .iter()
        .map(|p| p.horizon_s)
        .filter(|&h| h < first_bad)
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pred(h: f64, sd: f64) -> Prediction {
        Prediction {
            horizon_s: h,
            sd,
            ..Prediction::default()
        }
    }

    #[test]
    fn longest_horizon_within_tolerance_at_every_shorter_one() {
        let tol = 0.05;
        let ok = tol / 1.96 * 0.99;
        let bad = tol / 1.96 * 1.01;
        // Out of order on purpose; 0.75 s is within but 0.5 s is not: stops at 0.25 s.
        let p = [
            pred(1.0, ok),
            pred(0.25, ok),
            pred(0.75, ok),
            pred(0.5, bad),
        ];
        assert_eq!(reliable_horizon_s(&p, tol), 0.25);
        let p = [pred(0.5, ok), pred(0.25, ok)];
        assert_eq!(reliable_horizon_s(&p, tol), 0.5);
        assert_eq!(reliable_horizon_s(&[pred(0.1, bad)], tol), 0.0);
        assert_eq!(reliable_horizon_s(&[], tol), 0.0);
    }
}
