//! Fixed capacities of the wire layout. Messages are fixed-size so they can live in
//! shared memory without serialisation; these bounds are the price.

/// Channels per frame (the sea simulator's `MAX_CHANNELS`; the paper uses six:
/// pitch, roll, yaw and three hull-deformation angles).
pub const MAX_CHANNELS: usize = 8;
/// Prediction horizons per channel (the model's `MAX_HORIZONS`).
pub const MAX_HORIZONS: usize = 16;
/// AR order capacity (the model's `MAX_AR_ORDER`).
pub const MAX_AR_ORDER: usize = 64;
/// MA order capacity (the model's `MAX_MA_ORDER`).
pub const MAX_MA_ORDER: usize = 8;
/// Bytes of a channel name on the wire (UTF-8, NUL padded).
pub const NAME_LEN: usize = 16;
/// Regressors of the direct model (its `MAX_REGRESSORS`, tuned in the model crate).
pub const MAX_DIRECT_REGRESSORS: usize = swellcast_model::direct::MAX_REGRESSORS;
/// Whole-sample steps of the direct model (its `MAX_STEPS`).
pub const MAX_DIRECT_STEPS: usize = swellcast_model::direct::MAX_STEPS;
