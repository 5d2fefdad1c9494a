//! swellcast-model
