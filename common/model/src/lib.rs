//! swellcast-model: the paper's ship-attitude model (Liu Feng-qi, "Data Processing for
//! Ship Attitudes"; equations restated in /work/shared/PAPER-NOTES.md, walk-through in
//! docs/model.md).
//!
//! Per channel: W = Δᵖz ([`diff`]), RLS AR(M) on W ([`rls`], eqs. 4, 5), the MA(q) form
//! ([`ma`], eqs. 9, 10) made invertible ([`invert`]), ARIMA(0,p,q) forecasts with rate
//! and acceleration ([`poly`], [`forecast`], eqs. 12–15), ψ weights and V(l) ([`psi`],
//! eqs. 16, 17) and limits ([`quantile`], eq. 18). [`Estimator`] and [`Forecaster`] are
//! the pipeline's two halves; [`ChannelModel`] runs both in the pipeline's order.

pub mod carry;
pub mod channel;
pub mod diff;
pub mod direct;
pub mod error;
pub mod estimator;
pub mod forecast;
pub mod invert;
pub mod ma;
pub mod order;
pub mod params;
pub mod poly;
pub mod psi;
pub mod quantile;
pub mod reliability;
pub mod rls;
pub mod ship;
pub mod spec;

/// Largest AR order M.
pub const MAX_AR_ORDER: usize = 64;
/// Largest MA order q.
pub const MAX_MA_ORDER: usize = 8;
/// Most horizons per forecaster.
pub const MAX_HORIZONS: usize = 16;

pub use channel::ChannelModel;
pub use diff::{diff_coefficients, wrap_360, Differencer, Unwrapper};
pub use error::ModelError;
pub use estimator::{Estimator, EstimatorCounters};
pub use forecast::{horizon_steps, Forecaster, ForecasterCounters, Prediction, MAX_HORIZON_STEPS};
pub use invert::{is_invertible, repair_invertibility, Repair, REPAIRED_ROOT_MAX};
pub use ma::{ma_from_ar, sigma_a_from};
pub use params::{ModelParams, ParamFlags};
pub use poly::{forecast_path, polynomial_first_node, EventualPolynomial};
pub use psi::{forecast_variance, psi_weights};
pub use quantile::{normal_quantile, two_sided_z, Z50, Z95};
pub use reliability::{reliable_horizon_s, DEFAULT_TOLERANCE_DEG};
pub use rls::{ArRls, RlsEvent, P0_RELATIVE};
pub use ship::ShipModel;
pub use spec::{ModelKind, ModelSpec, DEFAULT_WARMUP_S, MAX_DIFF, MAX_WARMUP_S};
