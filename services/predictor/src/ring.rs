//! The parameters of one channel, kept by the stream index they were estimated through,
//! so frame k finds exactly the estimate through k − 1 however far the estimator ran
//! ahead (bounded by the flow's buffers, see `topics::PARAMS_RING`). Generic over the
//! model's parameter block (`ModelParams`, 0.6 KB, or `DirectParams`, 34 KB).

use swellcast_wire::quality;

pub struct ParamsRing<P> {
    through: Vec<u64>,
    params: Vec<P>,
    newest: Option<u64>,
}

impl<P: Copy> ParamsRing<P> {
    /// `capacity` slots, preallocated with `empty` (never handed out as an estimate).
    pub fn new(capacity: usize, empty: P) -> Self {
        Self {
            through: vec![u64::MAX; capacity],
            params: vec![empty; capacity],
            newest: None,
        }
    }

    /// Stores an estimate through stream index `through` (allocation-free).
    pub fn insert(&mut self, through: u64, p: P) {
        self.insert_with(through, |slot| *slot = p);
    }

    /// Stores an estimate through `through`, written into its slot by `fill` in place
    /// (the direct block is copied once, from the shared-memory sample into the slot).
    pub fn insert_with(&mut self, through: u64, fill: impl FnOnce(&mut P)) {
        let i = (through % self.through.len() as u64) as usize;
        self.through[i] = through;
        fill(&mut self.params[i]);
        if self.newest.is_none_or(|n| through > n) {
            self.newest = Some(through);
        }
    }

    /// The estimate through exactly `through`, if still held.
    pub fn exact(&self, through: u64) -> Option<&P> {
        let i = (through % self.through.len() as u64) as usize;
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
    /// (`STALE_PARAMS | NO_PARAMS`). Returns them, the quality bits and their `through`
    /// (`u64::MAX` for `initial`).
    pub fn choose<'a>(&'a self, need: Option<u64>, initial: &'a P) -> (&'a P, u32, u64) {
        let Some(n) = need else {
            return (initial, 0, u64::MAX);
        };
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
        let mut r = ParamsRing::new(4, p(0.0));
        assert!(r.exact(0).is_none());
        assert!(r.newest().is_none());
        for k in 0..6u64 {
            r.insert(k, p(k as f64));
        }
        assert_eq!(r.exact(5).map(|x| x.sigma_a), Some(5.0));
        assert_eq!(r.exact(2).map(|x| x.sigma_a), Some(2.0));
        assert!(r.exact(1).is_none(), "evicted by 5");
        assert_eq!(r.newest_through(), Some(5));
        // a late, older estimate does not become the newest
        r.insert(3, p(33.0));
        assert_eq!(r.newest().map(|x| x.sigma_a), Some(5.0));
    }

    #[test]
    fn choose_exact_then_newest_then_initial() {
        let init = p(-1.0);
        let mut r = ParamsRing::new(8, p(0.0));
        assert_eq!(r.choose(None, &init).1, 0);
        let (x, q, t) = r.choose(Some(3), &init);
        assert_eq!(
            (x.sigma_a, q, t),
            (-1.0, quality::STALE_PARAMS | quality::NO_PARAMS, u64::MAX)
        );
        assert!(!r.ready_for(3));
        r.insert(3, p(3.0));
        assert!(r.ready_for(3));
        let (x, q, t) = r.choose(Some(3), &init);
        assert_eq!((x.sigma_a, q, t), (3.0, 0, 3));
        r.insert(9, p(9.0));
        assert!(r.ready_for(4), "past it: can never come");
        let (x, q, t) = r.choose(Some(4), &init);
        assert_eq!((x.sigma_a, q, t), (9.0, quality::STALE_PARAMS, 9));
    }
}
