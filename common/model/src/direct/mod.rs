//! The direct multi-horizon predictor (issue 5): the default model that replaces the
//! paper's ARIMA(0,3,2) forecast when the best prediction the data allow is wanted.
//!
//! Why "direct": the paper forecasts l steps ahead by iterating a one-step model
//! (eqs. 12–15), so every error in the one-step model compounds with the horizon and
//! sensor noise, amplified ×20 by Δ³ (PAPER-NOTES), dominates. Here each whole-sample
//! horizon h has its own linear regression of the target `z_{t+h} − z_t` on the same
//! regressor vector φ_t (see [`regressors`]), estimated by RLS. The RLS gain depends only
//! on φ, so one covariance recursion serves every horizon ([`rls`]); each horizon's
//! coefficients are updated when its target arrives, h samples later ([`estimator`]).
//!
//! The regressors are the level, recent differences `z_t − z_{t−k}` (k = 1..7) and
//! differences to weighted means of the past under cubic B-spline kernels out to 100 s
//! ([`regressors`]): a smooth kernel keeps the narrow-band sea and averages the white
//! sensor noise, which sparse point lags cannot do (measured: 1.3–2.4× the Wiener limit
//! with point lags; by least squares on 4-hour series, worst 1 s roll of four seas 1.20×
//! with the earlier box means and 1.05× with the splines, docs/skill.md).
//! Two banks of coefficients — all regressors, and the prefix that spans 10 s — are
//! estimated side by side, a third is derived from a parametric sea spectrum fitted to
//! the last 50 s ([`family`]: what makes a change of sea state followed within a
//! minute), and they are combined per horizon by their recent errors ([`estimator`]).
//!
//! Rate and acceleration at horizon h are derivatives of the least-squares quartic
//! through the predicted path across horizons h ± w ([`stencil`]); the limits come from
//! honest a-priori (out-of-sample) residuals of each horizon minus the estimated white
//! sensor noise; a safe predictor ([`safe`]: hold the last value; a heading carries its
//! rate of turn forward) takes over, flagged, whenever the model does worse than it.

pub mod channel;
pub mod coarsen;
pub mod dispatch;
pub mod estimator;
pub(crate) mod ewma;
pub mod family;
pub mod forecast;
pub mod params;
pub mod regressors;
pub mod restart;
pub mod rls;
pub mod safe;
mod solve;
pub mod spec;
pub mod stencil;
#[cfg(test)]
mod tests;
pub mod unwrap;

pub use channel::DirectChannel;
pub use dispatch::AnyChannelModel;
pub use estimator::{DirectCounters, DirectEstimator};
pub use forecast::{DirectForecaster, DirectPrediction};
pub use params::{DirectFlags, DirectParams};
pub use spec::{DirectSpec, DirectSpecError};

/// Most regressors φ may have (constant + level + dense differences + kernels).
pub const MAX_REGRESSORS: usize = 64;
/// Most whole-sample horizons the estimator keeps (3.2 s at 20 Hz, including the rate
/// stencil's margin).
pub const MAX_STEPS: usize = 64;
/// Capacity of the history ring (samples): the regressors' span must fit in it.
pub const MAX_SPAN: usize = 2048;
/// Most horizons one forecaster reports (the pipeline's 10 fit easily).
pub const MAX_REPORTED: usize = 16;
