//! One hour of six channels at 20 Hz (72 000 samples): the streaming generator against the
//! batch square-root method (dense Cholesky of the block-Toeplitz R, X = A V), in one run.
//!
//! `cargo bench -p swellcast-sea --bench generator` prints wall times, heap peaks (a
//! counting allocator) and the ratio. The dense method is measured at N where it still
//! takes tens of seconds here, and extrapolated as N³ (time) and N² (memory).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::time::Instant;
use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};

struct Counting;
static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let now = CURRENT.fetch_add(l.size(), Relaxed) + l.size();
        PEAK.fetch_max(now, Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        CURRENT.fetch_sub(l.size(), Relaxed);
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn reset_peak() -> usize {
    let c = CURRENT.load(Relaxed);
    PEAK.store(c, Relaxed);
    c
}

const SAMPLES: usize = 72_000;

fn main() {
    let cfg = SeaConfig::preset("moderate").expect("preset");
    let p = cfg.channels.len();

    // --- streaming
    let base = reset_peak();
    let t0 = Instant::now();
    let mut g = SeaGenerator::new(&cfg, 1).expect("generator");
    let build = t0.elapsed().as_secs_f64();
    let mut s = SeaSample::default();
    let mut check = 0.0;
    let t1 = Instant::now();
    for _ in 0..SAMPLES {
        g.next(&mut s);
        check += s.measured[1];
    }
    let gen = t1.elapsed().as_secs_f64();
    let stream_peak = PEAK.load(Relaxed) - base;
    // steady state (after the order-L start-up): a second hour
    let t2 = Instant::now();
    for _ in 0..SAMPLES {
        g.next(&mut s);
        check += s.measured[1];
    }
    let steady = t2.elapsed().as_secs_f64();
    println!(
        "streaming generator, preset moderate, {p} channels, {SAMPLES} samples (1 h at 20 Hz):"
    );
    for l in &g.report().latents {
        println!(
            "  latent {:<16} L = {:>5}  correction ε = {:.3e}",
            l.name, l.order, l.correction
        );
    }
    println!("  build (correction search)   {build:8.3} s");
    println!(
        "  first hour (incl. start-up) {gen:8.3} s  = {:.0} samples/s = {:.0}× real time",
        SAMPLES as f64 / gen,
        3600.0 / gen
    );
    println!(
        "  second hour (steady state)  {steady:8.3} s  = {:.0} samples/s = {:.0}× real time",
        SAMPLES as f64 / steady,
        3600.0 / steady
    );
    println!(
        "  heap peak (build + run)     {:8.2} MiB",
        stream_peak as f64 / (1 << 20) as f64
    );
    drop(g);

    // --- batch square root: R of the six angles (stationary parts), Γ_X(s) = M Γ_Z(s) Mᵀ
    let max_n = 600;
    let mut gz = vec![vec![0.0; max_n]; p];
    for (j, c) in cfg.channels.iter().enumerate() {
        for (s, r) in c
            .correlation
            .lag_table(0.0, cfg.dt, max_n)
            .iter()
            .enumerate()
        {
            gz[j][s] = r[0];
        }
    }
    let gamma = |s: usize, a: usize, b: usize| -> f64 {
        (0..p)
            .map(|j| cfg.mixing[a][j] * cfg.mixing[b][j] * gz[j][s])
            .sum()
    };
    println!(
        "batch square-root (dense Cholesky of the {p}N × {p}N block-Toeplitz R, then X = A V):"
    );
    let mut last = (0usize, 0.0f64, 0usize);
    for n in [150usize, 300, 600] {
        let dim = n * p;
        let base = reset_peak();
        let t = Instant::now();
        let mut r = vec![0.0; dim * dim];
        for bi in 0..n {
            for bj in 0..=bi {
                for a in 0..p {
                    for b in 0..p {
                        // E[X_bi X_bjᵀ] = Γ(bi − bj)
                        let v = gamma(bi - bj, a, b);
                        r[(bi * p + a) * dim + bj * p + b] = v;
                        r[(bj * p + b) * dim + bi * p + a] = v;
                    }
                }
            }
        }
        // the paper's diagonal correction, as in the streaming run (relative 1e-9)
        for i in 0..dim {
            r[i * dim + i] *= 1.0 + 1e-9;
        }
        let ok = cholesky_in_place(&mut r, dim);
        let mut noise = swellcast_sea::portable::Gaussian::new(1, 0);
        let v: Vec<f64> = (0..dim).map(|_| noise.sample()).collect();
        let x: Vec<f64> = (0..dim)
            .map(|i| (0..=i).map(|k| r[i * dim + k] * v[k]).sum())
            .collect();
        check += x[dim - 1];
        let secs = t.elapsed().as_secs_f64();
        let peak = PEAK.load(Relaxed) - base;
        println!(
            "  N = {n:>4} samples (dim {dim:>5}): {secs:8.3} s, heap peak {:8.2} MiB{}",
            peak as f64 / (1 << 20) as f64,
            if ok {
                ""
            } else {
                "  (lost positive definiteness)"
            }
        );
        last = (n, secs, peak);
    }
    let (n, secs, peak) = last;
    let scale = SAMPLES as f64 / n as f64;
    let t_ext = secs * scale.powi(3);
    let m_ext = peak as f64 * scale * scale;
    println!(
        "  extrapolated to N = {SAMPLES}: {:.2e} s (≈ {:.0} years), {:.2e} GiB  (time ∝ N³, memory ∝ N²)",
        t_ext,
        t_ext / 3.15e7,
        m_ext / (1u64 << 30) as f64
    );
    println!(
        "ratio at N = {n}: streaming {:.4} s for {n} samples vs dense {secs:.3} s → dense is {:.0}× slower; at 1 h: {:.1e}× slower, {:.1e}× the memory",
        steady * n as f64 / SAMPLES as f64,
        secs / (steady * n as f64 / SAMPLES as f64),
        t_ext / gen,
        m_ext / stream_peak as f64
    );
    println!("(checksum {check:.6})");
}

/// Row-oriented Cholesky (lower, in place); false if a pivot is not positive.
fn cholesky_in_place(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let (head, tail) = a.split_at_mut(j * n);
        let row_j = &mut tail[..n];
        for k in 0..j {
            let row_k = &head[k * n..k * n + n];
            let s: f64 = row_j[..k].iter().zip(&row_k[..k]).map(|(x, y)| x * y).sum();
            row_j[k] = (row_j[k] - s) / row_k[k];
        }
        let d = row_j[j] - row_j[..j].iter().map(|x| x * x).sum::<f64>();
        if d <= 0.0 {
            return false;
        }
        row_j[j] = d.sqrt();
        for x in row_j[j + 1..].iter_mut() {
            *x = 0.0;
        }
    }
    true
}
