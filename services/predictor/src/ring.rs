//! The parameters of one channel, kept by the stream index they were estimated through,
//! so frame k finds exactly the estimate through k − 1 however far the estimator ran
//! ahead (bounded by the flow's buffers, see `topics::PARAMS_RING`).

use swellcast_model::ModelParams;

pub struct ParamsRing {
    through: Vec<u64>,
    params: Vec<ModelParams>,
    newest: Option<u64>,
}

impl ParamsRing {
    pub fn new(capacity: usize, empty: ModelParams) -> Self {
        Self {
            through: vec![u64::MAX; capacity],
            params: vec![empty; capacity],
            newest: None,
        }
    }

    /// Stores an estimate through stream index `through` (allocation-free).
    pub fn insert(&mut self, through: u64, p: ModelParams) {
        let i = (through % self.through.len() as u64) as usize;
        self.through[i] = through;
        self.params[i] = p;
        if self.newest.is_none_or(|n| through > n) {
            self.newest = Some(through);
        }
    }

    /// The estimate through exactly `through`, if still held.
    pub fn exact(&self, through: u64) -> Option<&ModelParams> {
        let i = (through % self.through.len() as u64) as usize;
        (self.through[i] == through).then(|| &self.params[i])
    }

    /// Stream index of the newest estimate.
    pub fn newest_through(&self) -> Option<u64> {
        self.newest
    }

    /// The newest estimate.
    pub fn newest(&self) -> Option<&ModelParams> {
        self.newest.and_then(|n| self.exact(n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
