//! `SeaGenerator::next` never allocates after construction: start-up (growing-order
//! recursion), the switch to the frozen filter, blocked generation and history compaction,
//! for every kind of latent (smooth, rough, heading, `[[cross]]` group).
//!
//! A counting global allocator counts this thread's allocations only, so the test
//! harness's other threads cannot disturb the count.

mod common;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(p, l, new) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn next_is_allocation_free_for_every_kind_of_latent() {
    let table = common::temp_path("alloc_r.csv");
    let mut text = String::from("lag,row,column,r\n");
    for s in 0..40i32 {
        // t2 = 0.6 t1(k − 1) + an independent AR(1): positive definite by construction
        let r = |s: i32| 0.9f64.powi(s.abs());
        let (aa, bb) = (r(s), 0.36 * r(s) + 0.8f64.powi(s));
        let (ab, ba) = (0.6 * r(s - 1), 0.6 * r(s + 1));
        for (a, b, v) in [
            ("t1", "t1", aa),
            ("t2", "t2", bb),
            ("t1", "t2", ab),
            ("t2", "t1", ba),
        ] {
            text.push_str(&format!("{s},{a},{b},{v:e}\n"));
        }
    }
    std::fs::write(&table, text).unwrap();
    let toml = r#"
dt = 0.1
mixing = [[1.0, 0.0, 0.0, 0.0, 0.0], [0.2, 1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.3, 0.0, 1.0]]
[[channel]]
name = "pitch"
correlation = { kind = "jonswap", hs = 2.5, tp = 8.0, natural_period = 5.5, damping = 0.3, gain = 0.5 }
noise_sd = 0.003
quantum = 0.001
[[channel]]
name = "x"
correlation = { kind = "exponential", sigma = 1.0, time_constant = 1.0 }
quantum = 0.0005
[[channel]]
name = "t1"
[[channel]]
name = "yaw"
correlation = { kind = "gauss-cos", sigma = 0.3, alpha = 0.05, period = 8.0 }
noise_sd = 0.005
[channel.heading]
course = 359.0
drift = { kind = "gauss-cos", sigma = 0.05, alpha = 0.02 }
[[channel]]
name = "t2"
[[cross]]
kind = "table"
channels = ["t1", "t2"]
path = "alloc_r.csv"
"#;
    let cfg = SeaConfig::from_toml_str(toml, table.parent().unwrap()).unwrap();
    let mut g = SeaGenerator::new(&cfg, 5).unwrap();
    let longest = g.report().max_order();
    let n = 4 * longest + 100; // start-up, freeze, and several history compactions
    let mut s = SeaSample::default();
    let before = allocations();
    for _ in 0..n {
        g.next(&mut s);
    }
    let after = allocations();
    assert!(s.measured[..5].iter().all(|v| v.is_finite()));
    assert_eq!(
        after - before,
        0,
        "{} allocations in {n} samples",
        after - before
    );
    // the counter does count this thread's allocations (the test can fail)
    let v = std::hint::black_box(String::from("counted"));
    assert!(allocations() > after && !v.is_empty());
}
