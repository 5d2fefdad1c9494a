//! A level channel's prior on its sea's shape: the running log-mean of its earlier fits'
//! shapes, kept across changes of sea state, as a robust (capped) penalty on the next
//! fit's likelihood.
//!
//! Why: the first fits after a change have 40–60 s of the new sea, and where the
//! likelihood is flat across shapes they scatter. The rough preset's def_transverse (the
//! paper's Gaussian correlation, period 9 s, α 0.05 s⁻²) was fitted at 9.1 s and α 0.045
//! through 250 s of the moderate sea, then at 7.5 s, α 0.029 from the first 40 s after
//! the change (moderate → rough at 250 s, seed 1: 1.16/1.25× the limit 60–120 s after
//! it, the oracle 1.10/1.14×). A change of sea state changes the waves; what a channel
//! does with them (a ship's response, a hull's deformation) stays, and so, on the
//! deformation channels, does the shape of the paper's correlation. The penalty is
//! capped at [`CAP`] nats so that a record that clearly shows another shape overrides it:
//! it is a prior that the channel keeps its shape unless the data say otherwise, not a
//! constraint.
//!
//! What it penalises: a Gaussian member's period and α about their running means, [`SD`]
//! wide in their natural logs; a response member's ship part (Tn, ζ), [`SD_SHIP`] wide,
//! but not its peak period Tp, which is the sea's; and a member of the kind the channel
//! has not been fitted with (while the other kind has a record), the full [`CAP`]. The
//! record is fed each fit's shape by its record alone (the likelihood's maximum without
//! the penalty), as the heading's turn-rate prior is ([`super::heading::DriftPrior`]):
//! fed the shape the prior pulled, it would only ever confirm itself.

use super::likelihood::RunningMean;
use super::spectrum::{self, Shape};

/// Natural-log standard deviation of the prior on a Gaussian member's period and α.
/// Measured in the adaptation table (launch/adaptation-table.sh; seeds 1–12, 288 ratios,
/// the number within 1.2× the limit; the response part without its prior): no prior 283,
/// 0.05 286 (def_transverse seed 7 at 200 s 1.23 → 1.35 at 1 s: the run's wild first fit
/// held), 0.1 (kept) 288, 0.2 286. On seeds 13–24, which no choice here was measured on:
/// no prior 277, with it 279 (def_bow pooled 1.066 → 1.058, def_transverse 1.048 →
/// 1.036, def_mast 1.038 → 1.037).
pub const SD: f64 = 0.1;
/// Natural-log standard deviation of the prior on a response member's ship part, its
/// natural period Tn and damping ζ (its peak period Tp is the sea's and free). Measured
/// as [`SD`], with it: roll pooled 1.053 → 1.047 (seeds 1–12) and 1.062 → 1.060 (seeds
/// 13–24), pitch 1.039 → 1.038 and 1.034 → 1.033, within 1.2× unchanged.
pub const SD_SHIP: f64 = 0.2;
/// The most the prior costs a member (nats): a record whose likelihood prefers another
/// shape by more than this has it. Measured as [`SD`]: 2 → 287, 3 (kept) 288, 5 288.
pub const CAP: f64 = 3.0;
/// Weight of each fit's shape in the running mean (the mean of the fits so far until there
/// are 1/WEIGHT of them).
const WEIGHT: f64 = 0.2;
/// Fits of a kind seen before its running mean becomes a prior.
const FITS: u32 = 3;

/// The shape prior of a level channel's fits (see the module's doc).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ShapePrior {
    /// The running means of a Gaussian's (ln period, ln α, 0) and a response member's
    /// (ln Tp, ln Tn, ln ζ).
    gaussian: RunningMean<3>,
    response: RunningMean<3>,
}

/// (is a response member, its log-parameters).
fn log_parameters(shape: &Shape) -> (bool, [f64; 3]) {
    match *shape {
        Shape::Gaussian { period, alpha } => (false, [period.ln(), alpha.ln(), 0.0]),
        Shape::Response { tp, tn, zeta } => (true, [tp.ln(), tn.ln(), zeta.ln()]),
    }
}

impl ShapePrior {
    /// Adds one fit's shape (by its record alone); ignored unless its parameters are
    /// positive and finite.
    pub fn push(&mut self, shape: &Shape) {
        let (response, ln) = log_parameters(shape);
        let kind = if response {
            &mut self.response
        } else {
            &mut self.gaussian
        };
        kind.push(ln, WEIGHT);
    }

    /// Whether the prior penalises anything yet.
    pub fn is_active(&self) -> bool {
        self.gaussian.after(FITS).is_some() || self.response.after(FITS).is_some()
    }

    /// −ln of the prior (up to a constant, 0 at its centre) of a member of `shape`,
    /// capped at [`CAP`].
    pub fn penalty(&self, shape: &Shape) -> f64 {
        if !self.is_active() {
            return 0.0;
        }
        let (response, ln) = log_parameters(shape);
        let own = if response {
            &self.response
        } else {
            &self.gaussian
        };
        let Some(centre) = own.after(FITS) else {
            return CAP;
        };
        // A Gaussian's (period, α); a response member's ship part (Tn, ζ), not its Tp.
        let (k, sd) = if response { (1, SD_SHIP) } else { (0, SD) };
        let (a, b) = (ln[k] - centre[k], ln[k + 1] - centre[k + 1]);
        (0.5 * (a * a + b * b) / (sd * sd)).min(CAP)
    }

    /// The grid points nearest the centres of the active kinds (where the penalised
    /// climb starts besides the likelihood's own maximum: the prior's mode may lie
    /// across a ridge from it).
    pub fn centres(&self) -> [Option<usize>; 2] {
        let near = |a: (f64, f64, usize), ln: f64| {
            ((ln - a.0.ln()) / a.1.ln())
                .round()
                .clamp(0.0, (a.2 - 1) as f64) as usize
        };
        [
            self.gaussian.after(FITS).map(|g| {
                spectrum::gaussian_index(
                    near(spectrum::PERIOD_AXIS, g[0]),
                    near(spectrum::ALPHA_AXIS, g[1]),
                )
            }),
            self.response.after(FITS).map(|r| {
                spectrum::index(
                    near(spectrum::TP_AXIS, r[0]),
                    near(spectrum::TN_AXIS, r[1]),
                    near(spectrum::ZETA_AXIS, r[2]),
                )
            }),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NINE: Shape = Shape::Gaussian {
        period: 9.0,
        alpha: 0.05,
    };

    fn after(shapes: &[Shape]) -> ShapePrior {
        let mut p = ShapePrior::default();
        for s in shapes {
            p.push(s);
        }
        p
    }

    #[test]
    fn the_prior_waits_for_three_fits_of_a_kind() {
        let two = after(&[NINE, NINE]);
        assert!(!two.is_active());
        assert_eq!(
            two.penalty(&Shape::Gaussian {
                period: 5.0,
                alpha: 0.2
            }),
            0.0
        );
        assert!(after(&[NINE, NINE, NINE]).is_active());
    }

    #[test]
    fn a_gaussian_member_is_penalised_by_its_log_distance_capped() {
        let p = after(&[NINE; 3]);
        assert!(p.penalty(&NINE).abs() < 1e-12);
        // ln(9.9/9) = 0.0953: 0.5 · (0.0953/0.1)² = 0.454.
        let near = p.penalty(&Shape::Gaussian {
            period: 9.9,
            alpha: 0.05,
        });
        assert!((near - 0.454).abs() < 1e-3, "{near}");
        let far = p.penalty(&Shape::Gaussian {
            period: 5.0,
            alpha: 0.05,
        });
        assert_eq!(far, CAP);
    }

    #[test]
    fn a_member_of_the_other_kind_costs_the_cap_and_a_response_members_tp_nothing() {
        let p = after(&[NINE; 3]);
        let jonswap = Shape::Response {
            tp: 11.0,
            tn: 9.0,
            zeta: 0.12,
        };
        assert_eq!(p.penalty(&jonswap), CAP);
        let q = after(&[jonswap; 3]);
        let other_sea = Shape::Response {
            tp: 6.0,
            tn: 9.0,
            zeta: 0.12,
        };
        assert!(q.penalty(&other_sea).abs() < 1e-12);
        // ln(0.168/0.12) = 0.336: 0.5 · (0.336/0.2)² = 1.42.
        let other_ship = Shape::Response {
            tp: 11.0,
            tn: 9.0,
            zeta: 0.168,
        };
        assert!(
            (q.penalty(&other_ship) - 1.416).abs() < 2e-3,
            "{}",
            q.penalty(&other_ship)
        );
        assert_eq!(q.penalty(&NINE), CAP);
    }

    #[test]
    fn the_record_is_a_running_log_mean_that_follows_a_new_shape() {
        let mut p = after(&[NINE; 3]);
        let twelve = Shape::Gaussian {
            period: 12.0,
            alpha: 0.05,
        };
        for _ in 0..20 {
            p.push(&twelve);
        }
        // 0.8²⁰ of the old centre is left: ln period within 0.3 % of ln 12.
        assert!(p.penalty(&twelve) < 0.01, "{}", p.penalty(&twelve));
        let [g, r] = p.centres();
        assert_eq!(r, None);
        let Some(Shape::Gaussian { period, .. }) = g.map(spectrum::grid_shape) else {
            panic!("no Gaussian centre");
        };
        assert!((period / 12.0 - 1.0).abs() < 0.03, "{period}");
    }

    #[test]
    fn a_non_finite_shape_is_ignored() {
        let p = after(
            &[Shape::Gaussian {
                period: f64::NAN,
                alpha: 0.05,
            }; 5],
        );
        assert!(!p.is_active());
    }
}
