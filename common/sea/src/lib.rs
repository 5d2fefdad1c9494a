//! swellcast-sea: the Toeplitz sea simulator of the paper's §5.
//!
//! Stationary Gaussian vector sequences with a prescribed correlation sequence R_s are
//! generated sequentially by the multivariate Levinson (Whittle) recursion, the paper's
//! block triangular factorisation of the block-Toeplitz covariance (eqs. (23)–(30)). Once
//! the correlation is negligible beyond lag L the order-L filter is kept, and the
//! generator streams forever in O(L p²) memory and work per sample.
//!
//! - [`SeaConfig`]: the sea (TOML, presets), [`SeaGenerator`]: the stream,
//!   [`prediction_limit`]: the best achievable prediction error.
//! - Each channel has its own latent process; a smooth one is the joint (x, x′, x″), so
//!   the truth derivatives are exact (see [`correlation`]). Channels are correlated by a
//!   mixing matrix. Headings add a course and an integrated turn rate.
//! - Determinism: ChaCha20 streams and the portable functions of [`portable`].

pub mod config;
pub mod correlation;
pub mod cross;
pub mod error;
pub mod generator;
mod kernel;
pub mod latent;
pub mod levinson;
pub mod limit;
pub mod limit_increments;
pub mod limit_joint;
mod matrix;
pub mod portable;
pub mod predictor;
pub mod predictor_joint;
mod table_csv;
mod var;

/// Most channels one sea may have (the pipeline's fixed-size messages).
pub const MAX_CHANNELS: usize = 8;

pub use config::{ChannelSpec, HeadingSpec, SeaConfig};
pub use correlation::Correlation;
pub use cross::CrossSpec;
pub use error::SeaError;
pub use generator::{wrap360, BuildReport, SeaGenerator, SeaSample, Truth};
pub use latent::LatentReport;
pub use limit::{prediction_limit, prediction_limit_with_past, WienerLimit};
pub use limit_increments::{heading_prediction_limit, heading_prediction_limit_with_past};
pub use limit_joint::{joint_prediction_limits, JointTarget};
pub use predictor::WienerPredictor;
pub use predictor_joint::JointWienerPredictor;
