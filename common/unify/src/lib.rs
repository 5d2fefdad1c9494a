//! Empty on purpose: this crate exists for its `Cargo.toml` (see there), which gives every
//! build of the workspace the same features of the shared crates, so that `cargo test`
//! after `cargo build` reuses what the build compiled instead of compiling it again.
