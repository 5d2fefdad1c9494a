//! swellcast-model: the paper's ship-attitude model (Liu Feng-qi, "Data Processing for
//! Ship Attitudes"), see docs/model.md.
pub mod order;
