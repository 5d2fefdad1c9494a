//! The parameters of one channel, kept by the stream index they were estimated through,
//! so frame k finds exactly the estimate through k − 1 however far the estimator ran
//! ahead (bounded by the flow's buffers, see `topics::PARAMS_RING`). Generic over the
//! model's parameter block (`ModelParams`, 0.6 KB, or `DirectParams`, 34 KB).
//!
//! *Hand-over across a restart*: a restarted estimator (a new `generation`) starts from
//! nothing and flags its first estimates (warming up, or the model's fallback to the
//! hold: for the direct model the first ≈ 22 s, then warming up until 30 s). The
//! ring keeps the previous generation's newest settled estimate and serves it, flagged
//! `STALE_PARAMS`, until the new generation publishes a settled one or `hold_limit`
//! frames have passed: the sea does not change because a process died, so an estimate
//! seconds old beats the hold.

use swellcast_wire::quality;

/// Parameter flags (`ParamFlags` = `DirectFlags` bits) of an estimate that is not yet
/// for use: warming up, or the model's fallback to the hold.
pub const UNSETTLED: u32 = 1 | 8;

/// How long (seconds of stream) a previous generation's estimate may stand in.
pub const HANDOVER_S: f64 = 60.0;

/// [`HANDOVER_S`] in frames of `dt` seconds.
pub fn handover_frames(dt: f64) -> u64 {
    (HANDOVER_S / dt).round() as u64
}

pub struct ParamsRing<P> {
    through: Vec<u64>,
    params: Vec<P>,
    settled: Vec<bool>,
    newest: Option<u64>,
    generation: Option<u32>,
    /// The previous generation's newest settled estimate, while the current one has
    /// none yet (see the module documentation).
    held: P,
    held_through: Option<u64>,
    hold_limit: u64,
}

impl<P: Copy> ParamsRing<P> {
    /// `capacity` slots, preallocated with `empty` (never handed out as an estimate);
    /// a previous generation's estimate is served for at most `hold_limit` frames
    /// after it was made.
    pub fn new(capacity: usize, empty: P, hold_limit: u64) -> Self {
        Self {
            through: vec![u64::MAX; capacity],
            params: vec![empty; capacity],
            settled: vec![false; capacity],
            newest: None,
            generation: None,
            held: empty,
            held_through: None,
            hold_limit,
        }
    }

    /// Stores an estimate through stream index `through` (allocation-free).
    pub fn insert(&mut self, through: u64, generation: u32, flags: u32, p: P) {
        self.insert_with(through, generation, flags, |slot| *slot = p);
    }

    /// Stores an estimate through `through` by estimator `generation` with parameter
    /// `flags`, written into its slot by `fill` in place (the direct block is copied
    /// once, from the shared-memory sample into the slot).
    pub fn insert_with(
        &mut self,
        through: u64,
        generation: u32,
        flags: u32,
        fill: impl FnOnce(&mut P),
    ) {
        if self.generation.is_some_and(|g| g != generation) {
            // A restarted estimator: keep its predecessor's newest settled estimate
            // (one copy per restart). A second restart during the hand-over keeps the
            // estimate already held.
            if let Some(n) = self.newest {
                let j = self.index(n);
                if self.through[j] == n && self.settled[j] {
                    self.held = self.params[j];
                    self.held_through = Some(n);
                }
            }
        }
        self.generation = Some(generation);
        let settled = flags & UNSETTLED == 0;
        let i = self.index(through);
        self.through[i] = through;
        self.settled[i] = settled;
        fill(&mut self.params[i]);
        if settled {
            self.held_through = None;
        }
        if self.newest.is_none_or(|n| through > n) {
            self.newest = Some(through);
        }
    }

    fn index(&self, through: u64) -> usize {
        (through % self.through.len() as u64) as usize
    }

    /// The estimate through exactly `through`, if still in the ring.
    pub fn exact(&self, through: u64) -> Option<&P> {
        let i = self.index(through);
        (self.through[i] == through).then(|| &self.params[i])
    }

    /// Stream index of the newest estimate.
    pub fn newest_through(&self) -> Option<u64> {
        self.newest
    }

    /// The newest estimate.
    pub fn newest(&self) -> Option<&P> {
        self.newest.and_then(|n| self.exact(n))
    }

    /// Are the parameters frame k needs (through `need` = k − 1) here, or can they never
    /// come (the newest estimate is already past `need`: a restarted estimator)?
    pub fn ready_for(&self, need: u64) -> bool {
        self.exact(need).is_some() || self.newest.is_some_and(|n| n > need)
    }

    /// The parameters for a frame needing those through `need` (`None` for frame 0):
    /// the exact estimate, else the newest (`STALE_PARAMS`), else `initial`
    /// (`STALE_PARAMS | NO_PARAMS`); but while a restarted estimator's estimates are
    /// unsettled, its predecessor's held one (`STALE_PARAMS`). Returns them, the quality
    /// bits and their `through` (`u64::MAX` for `initial`).
    pub fn choose<'a>(&'a self, need: Option<u64>, initial: &'a P) -> (&'a P, u32, u64) {
        let Some(n) = need else {
            return (initial, 0, u64::MAX);
        };
        let (p, q, t) = self.choose_own(n, initial);
        if let Some(h) = self.held_through {
            let settled = t != u64::MAX && self.settled[self.index(t)];
            if !settled && n.saturating_sub(h) <= self.hold_limit {
                return (&self.held, quality::STALE_PARAMS, h);
            }
        }
        (p, q, t)
    }

    fn choose_own<'a>(&'a self, n: u64, initial: &'a P) -> (&'a P, u32, u64) {
        if let Some(p) = self.exact(n) {
            return (p, 0, n);
        }
        match (self.newest(), self.newest) {
            (Some(p), Some(t)) => (p, quality::STALE_PARAMS, t),
            _ => (
                initial,
                quality::STALE_PARAMS | quality::NO_PARAMS,
                u64::MAX,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swellcast_model::ModelParams;

    fn p(sigma: f64) -> ModelParams {
        let mut p = ModelParams::empty(5, 2);
        p.sigma_a = sigma;
        p
    }

    #[test]
    fn exact_newest_and_eviction() {
        let mut r = ParamsRing::new(4, p(0.0), 100);
        assert!(r.exact(0).is_none());
        assert!(r.newest().is_none());
        for k in 0..6u64 {
            r.insert(k, 0, 0, p(k as f64));
        }
        assert_eq!(r.exact(5).map(|x| x.sigma_a), Some(5.0));
        assert_eq!(r.exact(2).map(|x| x.sigma_a), Some(2.0));
        assert!(r.exact(1).is_none(), "evicted by 5");
        assert_eq!(r.newest_through(), Some(5));
        // a late, older estimate does not become the newest
        r.insert(3, 0, 0, p(33.0));
        assert_eq!(r.newest().map(|x| x.sigma_a), Some(5.0));
    }

    #[test]
    fn choose_exact_then_newest_then_initial() {
        let init = p(-1.0);
        let mut r = ParamsRing::new(8, p(0.0), 100);
        assert_eq!(r.choose(None, &init).1, 0);
        let (x, q, t) = r.choose(Some(3), &init);
        assert_eq!(
            (x.sigma_a, q, t),
            (-1.0, quality::STALE_PARAMS | quality::NO_PARAMS, u64::MAX)
        );
        assert!(!r.ready_for(3));
        r.insert(3, 0, 0, p(3.0));
        assert!(r.ready_for(3));
        let (x, q, t) = r.choose(Some(3), &init);
        assert_eq!((x.sigma_a, q, t), (3.0, 0, 3));
        r.insert(9, 0, 0, p(9.0));
        assert!(r.ready_for(4), "past it: can never come");
        let (x, q, t) = r.choose(Some(4), &init);
        assert_eq!((x.sigma_a, q, t), (9.0, quality::STALE_PARAMS, 9));
    }

    #[test]
    fn a_restarted_generation_hands_over_only_once_settled() {
        let init = p(-1.0);
        let mut r = ParamsRing::new(8, p(0.0), 5);
        // generation 0 settles at 2
        r.insert(1, 0, UNSETTLED, p(1.0));
        r.insert(2, 0, 0, p(2.0));
        assert_eq!(r.choose(Some(2), &init).0.sigma_a, 2.0);
        // generation 1 restarts at 4, unsettled: generation 0's newest settled estimate
        // stands in, flagged stale, its own `through`
        r.insert(4, 1, 8, p(40.0));
        let (x, q, t) = r.choose(Some(4), &init);
        assert_eq!((x.sigma_a, q, t), (2.0, quality::STALE_PARAMS, 2));
        // a second restart during the hand-over keeps what is held
        r.insert(5, 2, 1, p(50.0));
        assert_eq!(r.choose(Some(5), &init).0.sigma_a, 2.0);
        // no longer than the limit (5 frames after the held estimate)
        r.insert(7, 2, 1, p(70.0));
        let (x, q, t) = r.choose(Some(7), &init);
        assert_eq!((x.sigma_a, q, t), (2.0, quality::STALE_PARAMS, 2));
        r.insert(8, 2, 1, p(80.0));
        let (x, q, t) = r.choose(Some(8), &init);
        assert_eq!((x.sigma_a, q, t), (80.0, 0, 8), "held past its limit");
        // the new generation's first settled estimate ends the hand-over
        r.insert(9, 2, 0, p(90.0));
        r.insert(10, 2, 1, p(100.0));
        let (x, q, _) = r.choose(Some(10), &init);
        assert_eq!(
            (x.sigma_a, q),
            (100.0, 0),
            "the same generation's own flags stand"
        );
    }

    #[test]
    fn a_restart_before_anything_settled_holds_nothing() {
        let init = p(-1.0);
        let mut r = ParamsRing::new(8, p(0.0), 100);
        r.insert(1, 0, UNSETTLED, p(1.0));
        r.insert(2, 1, UNSETTLED, p(2.0));
        assert_eq!(r.choose(Some(2), &init).0.sigma_a, 2.0);
    }
}
