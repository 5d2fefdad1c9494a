//! The per-sample calls (estimator update, forecaster step, channel step) must not
//! allocate: counted with a global allocator wrapper around the system allocator.
//! The count is per thread, so the test harness's own threads do not disturb it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use swellcast_model::*;

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

fn allocs() -> u64 {
    ALLOCS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn signal(k: usize) -> f64 {
    let t = k as f64 * 0.05;
    5.0 * (t * 1.1).sin() + 0.3 * (t * 3.7).cos() + (((k * 7919) % 101) as f64 - 50.0) * 1e-4
}

#[test]
fn per_sample_calls_do_not_allocate() {
    for spec in [
        ModelSpec::paper(0.05, false),
        ModelSpec {
            ar_order: 64,
            ma_order: 8,
            ..ModelSpec::paper(0.05, true)
        },
        ModelSpec {
            diff: 1,
            forgetting: 0.995,
            ..ModelSpec::paper(0.05, false)
        },
    ] {
        let horizons = [0.05, 0.25, 0.5, 1.0, 2.0, 5.0];
        let mut model = ChannelModel::new(&spec, &horizons).unwrap();
        let mut est = Estimator::new(&spec).unwrap();
        let mut fc = Forecaster::new(&spec, &horizons).unwrap();
        let mut out = [Prediction::default(); 6];
        let before = allocs();
        let mut sink = 0.0;
        for k in 0..5000 {
            // Includes the information-form start, rejected samples and repairs.
            let z = if k % 1000 == 999 { f64::NAN } else { signal(k) };
            sink += model.step(z)[0].angle;
            let params = *est.update(z);
            fc.step(z, &params, &mut out);
            sink += out[1].sd;
        }
        let after = allocs();
        assert!(sink.is_finite());
        assert_eq!(
            after - before,
            0,
            "{} allocations in 5000 samples",
            after - before
        );
    }
}
