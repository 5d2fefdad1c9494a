//! The model's one error type: everything is checked at construction time, so the
//! per-sample calls have no error path (bad samples are counted instead).

/// A spec, horizon or parameter that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("model spec: {field}: {msg}")]
    Spec { field: &'static str, msg: String },
    #[error("horizon {horizon_s} s: {msg}")]
    Horizon { horizon_s: f64, msg: String },
    #[error("too many horizons: {0} (at most {max})", max = crate::MAX_HORIZONS)]
    TooManyHorizons(usize),
}
