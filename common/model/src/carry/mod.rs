//! Carried channels: a channel that holds a fixed share of other channels' motion is
//! modelled on its residual, and predicted as the residual's prediction plus the
//! carriers' own, scaled by the gains (docs/skill.md, *Carried channels*).
//!
//! Why: a ship's yaw holds a share of its roll, and a hull's deformations hold shares of
//! the roll and of each other (the presets mix them in: `mixing` in
//! common/sea/presets/*.toml). One channel's own past then holds less of its future
//! than all channels' pasts do: on the rough preset the joint limit is 0.86× the yaw's
//! own at 1.0 s, 0.90–0.91× def_transverse's and def_mast's
//! (docs/research/cross-channel). The carrier measures that share directly, so the
//! residual's model need not divide its record between its own motion and the share.
//!
//! The gains are a property of the ship and its mounting, not of the sea: they are
//! fitted once from a recording (`swellcast fit --carry`) and held fixed. Estimated
//! online from a run's first minutes they ruined the yaw after a change of sea state
//! (the roll grows in the new sea and the gain's error with it).
//!
//! [`CarrySet`] is the validated configuration; [`Combiner`] forms one carried
//! channel's predictions and scores their limits.

mod combine;
mod spec;
#[cfg(test)]
mod tests;

pub use combine::{Combiner, CombinerCounters, Part};
pub use spec::{parse_pattern, Carry, CarryError, CarrySet, MAX_CARRIERS};
