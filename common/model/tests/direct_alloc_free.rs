//! The direct model's per-sample calls (channel step = forecaster step + estimator
//! update, and the AnyChannelModel dispatch) must not allocate: counted per thread with
//! a global allocator wrapper around the system allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use swellcast_model::direct::{AnyChannelModel, DirectChannel, DirectSpec};
use swellcast_model::{ModelKind, ModelSpec};

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn allocs() -> u64 {
    ALLOCS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn signal(k: usize) -> f64 {
    let t = k as f64 * 0.05;
    let z = 5.0 * (t * 1.1).sin() + 0.3 * (t * 3.7).cos();
    if k.is_multiple_of(997) || (2000..2100).contains(&k) {
        // a rejected sample is a per-sample path too (imputed), and a 5 s gap the
        // long-gap one
        f64::NAN
    } else {
        z + (((k * 7919) % 101) as f64 - 50.0) * 1e-4
    }
}

#[test]
fn direct_per_sample_calls_do_not_allocate() {
    for circular in [false, true] {
        let horizons = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];
        let spec = DirectSpec::default_for(0.05, circular, 1.0);
        let mut ch = DirectChannel::new(&spec, &horizons).expect("spec");
        let mut any = AnyChannelModel::new(
            &ModelSpec::for_kind(ModelKind::Direct, 0.05, circular),
            &horizons,
        )
        .expect("spec");
        let before = allocs();
        let mut sum = 0.0;
        // Through warm-up, settling and well past them (model in use).
        for k in 0..3000 {
            let z = signal(k) + if circular { 180.0 } else { 0.0 };
            sum += ch.step(z)[9].angle;
            sum += any.step(z)[9].angle;
        }
        assert_eq!(allocs() - before, 0, "per-sample allocations");
        assert!(sum.is_finite());
    }
}

/// With the family bank's fits on a worker thread (the estimator service), the sample
/// path — which then copies the record and hands it over — does not allocate either.
#[test]
fn with_fits_on_a_worker_the_sample_path_does_not_allocate() {
    for circular in [false, true] {
        let spec = DirectSpec::default_for(0.05, circular, 1.0);
        let mut est = swellcast_model::direct::DirectEstimator::new(&spec).expect("spec");
        est.run_fits_on_worker().expect("worker thread");
        let before = allocs();
        let mut sum = 0.0;
        for k in 0..3000 {
            let z = signal(k) + if circular { 180.0 } else { 0.0 };
            sum += est.update(z).beta[0][0];
        }
        assert_eq!(allocs() - before, 0, "per-sample allocations");
        assert!(est.counters().family_fits > 0, "no fit was made");
        assert!(sum.is_finite());
    }
}
