//! swellcast-sea
