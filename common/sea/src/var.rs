//! The history of one latent and its frozen order-L filter (a stationary VAR(L)),
//! generated [`BLOCK`] samples per pass over the coefficients.
//!
//! For samples k … k+B−1 (B = BLOCK), X_{k+b} = Σ_{j=1..L} Φ_{Lj} X_{k+b−j} + chol(V_L) v_{k+b}
//! (the paper's generation step with the order-L rows of B, eq. (23)) splits into a *far*
//! part (j > b: samples already known) and a *near* part (j ≤ b: samples of this block).
//! The far parts of the whole block are B dot products over overlapping windows of the
//! history, with the block's own slots zeroed ([`crate::kernel`]); the near parts are then
//! added sample by sample, O(B² q²). Exactly the same recursion, regrouped; the noise is
//! drawn in the same order as one sample at a time.
//!
//! The history is a linear buffer of 2L + B samples: when it is full the last L samples
//! are moved to the front (one copy of L·q values every L samples), so every window is
//! contiguous without the doubled ring's second write.

use crate::kernel::{self, BLOCK};
use crate::latent::MAX_COMPONENTS;
use crate::portable::Gaussian;

pub(crate) struct VarStream {
    q: usize,
    order: usize,
    avx: bool,
    /// q rows × (L·q): row r, entry i·q + c is Φ_{L, L−i}[r][c] (oldest sample first).
    coef: Vec<f64>,
    /// chol(V_L), q×q row-major.
    factor: [f64; MAX_COMPONENTS * MAX_COMPONENTS],
    /// Standardised samples, `len` of them, oldest first.
    hist: Vec<f64>,
    len: usize,
    /// The block being handed out, and the index of the next sample in it.
    block: [f64; BLOCK * MAX_COMPONENTS],
    next: usize,
}

impl VarStream {
    pub fn new(q: usize, order: usize) -> Self {
        VarStream {
            q,
            order,
            avx: kernel::avx_available(),
            coef: vec![0.0; q * order * q],
            factor: [0.0; MAX_COMPONENTS * MAX_COMPONENTS],
            hist: vec![0.0; (2 * order + BLOCK) * q],
            len: 0,
            block: [0.0; BLOCK * MAX_COMPONENTS],
            next: BLOCK,
        }
    }

    /// X_{n−j}, n the number of samples so far (j ≥ 1), during start-up (n ≤ L).
    pub fn past(&self, j: usize) -> &[f64] {
        let i = self.len - j;
        &self.hist[i * self.q..(i + 1) * self.q]
    }

    /// Appends a start-up sample (at most L of them, before [`freeze`](Self::freeze)).
    pub fn push(&mut self, z: &[f64]) {
        let q = self.q;
        self.hist[self.len * q..(self.len + 1) * q].copy_from_slice(&z[..q]);
        self.len += 1;
    }

    /// Takes the order-L filter: `phi` = Φ_{L,1..L} (block j−1 is Φ_{Lj}), `factor` =
    /// chol(V_L).
    pub fn freeze(&mut self, phi: &[f64], factor: &[f64]) {
        let (q, l) = (self.q, self.order);
        let w = l * q;
        for r in 0..q {
            for i in 0..l {
                let blk = &phi[(l - i - 1) * q * q..(l - i) * q * q]; // Φ_{L, L−i}
                for c in 0..q {
                    self.coef[r * w + i * q + c] = blk[r * q + c];
                }
            }
        }
        self.factor[..q * q].copy_from_slice(&factor[..q * q]);
    }

    /// The next standardised sample of the frozen VAR(L). Allocation-free.
    pub fn next(&mut self, noise: &mut Gaussian) -> &[f64] {
        if self.next == BLOCK {
            self.fill_block(noise);
            self.next = 0;
        }
        let (q, b) = (self.q, self.next);
        self.next += 1;
        &self.block[b * q..(b + 1) * q]
    }

    fn fill_block(&mut self, noise: &mut Gaussian) {
        let (q, l) = (self.q, self.order);
        let w = l * q;
        if (self.len + BLOCK) * q > self.hist.len() {
            self.hist.copy_within((self.len - l) * q..self.len * q, 0);
            self.len = l;
        }
        let mut v = [0.0; BLOCK * MAX_COMPONENTS];
        for x in v.iter_mut().take(BLOCK * q) {
            *x = noise.sample();
        }
        let len = self.len;
        self.hist[len * q..(len + BLOCK) * q].fill(0.0);
        // far parts: the block's windows, its own (unknown) samples counting 0
        let window = &self.hist[(len - l) * q..(len + BLOCK - 1) * q];
        let mut far = [[0.0; MAX_COMPONENTS]; BLOCK];
        for r in 0..q {
            let d = kernel::block_dots(&self.coef[r * w..(r + 1) * w], window, q, self.avx);
            for (fb, db) in far.iter_mut().zip(d) {
                fb[r] = db;
            }
        }
        // near parts, in sample order, then the innovation
        for b in 0..BLOCK {
            let mut z = far[b];
            for j in 1..=b.min(l) {
                let past = &self.hist[(len + b - j) * q..(len + b - j + 1) * q];
                let i = (l - j) * q;
                for (r, zr) in z.iter_mut().enumerate().take(q) {
                    let row = &self.coef[r * w + i..r * w + i + q];
                    for c in 0..q {
                        *zr += row[c] * past[c];
                    }
                }
            }
            for (r, zr) in z.iter_mut().enumerate().take(q) {
                for c in 0..=r {
                    *zr += self.factor[r * q + c] * v[b * q + c];
                }
            }
            self.hist[(len + b) * q..(len + b + 1) * q].copy_from_slice(&z[..q]);
            self.block[b * q..(b + 1) * q].copy_from_slice(&z[..q]);
        }
        self.len += BLOCK;
    }
}
