//! Per-sample cost of the paper model (p = 3, M = 5, q = 2, 3 horizons), compared in the
//! same run against the RLS update alone (the baseline: eqs. 4, 5 are the irreducible
//! core of the estimator). Prints ns per sample and the ratio at the end.
//!
//!   CARGO_TARGET_DIR=/work/target-model cargo bench -p swellcast-model --bench step

use criterion::{criterion_group, Criterion};
use std::hint::black_box;
use std::time::Instant;
use swellcast_model::{ArRls, ChannelModel, Estimator, Forecaster, ModelSpec, Prediction};

const DT: f64 = 0.05;
const HORIZONS: [f64; 3] = [0.25, 0.5, 1.0];

/// A sea-like roll: two swells plus pseudo-noise, 2¹⁴ samples looped.
fn roll() -> Vec<f64> {
    (0..1 << 14)
        .map(|k| {
            let t = k as f64 * DT;
            let noise = (((k as f64) * 12.9898).sin() * 43758.5453).fract() * 0.01;
            3.0 * (t * 1.05).sin() + 1.2 * (t * 0.71 + 0.3).sin() + noise
        })
        .collect()
}

fn w3(z: &[f64]) -> Vec<f64> {
    (3..z.len())
        .map(|k| z[k] - 3.0 * z[k - 1] + 3.0 * z[k - 2] - z[k - 3])
        .collect()
}

fn bench(c: &mut Criterion) {
    let z = roll();
    let w = w3(&z);
    let spec = ModelSpec::paper(DT, false);
    let mut g = c.benchmark_group("paper_model_per_sample");

    let mut rls = ArRls::new(5, 1.0, None).unwrap();
    let mut i = 0;
    g.bench_function("rls_update_only (baseline)", |b| {
        b.iter(|| {
            i = (i + 1) % w.len();
            black_box(rls.update(black_box(w[i])))
        })
    });

    let mut est = Estimator::new(&spec).unwrap();
    let mut i = 0;
    g.bench_function("estimator_update", |b| {
        b.iter(|| {
            i = (i + 1) & (z.len() - 1);
            black_box(est.update(black_box(z[i])).sigma_a)
        })
    });

    let mut fc = Forecaster::new(&spec, &HORIZONS).unwrap();
    let params = *est.params();
    let mut out = [Prediction::default(); 3];
    let mut i = 0;
    g.bench_function("forecaster_step_3_horizons", |b| {
        b.iter(|| {
            i = (i + 1) & (z.len() - 1);
            fc.step(black_box(z[i]), &params, &mut out);
            black_box(out[2].angle)
        })
    });

    let mut model = ChannelModel::new(&spec, &HORIZONS).unwrap();
    let mut i = 0;
    g.bench_function("channel_step_update_and_predict_3_horizons", |b| {
        b.iter(|| {
            i = (i + 1) & (z.len() - 1);
            black_box(model.step(black_box(z[i]))[2].angle)
        })
    });
    g.finish();
}

/// Same-run ratio: both loops over the same number of samples, interleaved 5 times,
/// best of each (least disturbed by the other engineers' builds on the shared cores).
fn ratio_report() {
    let z = roll();
    let w = w3(&z);
    let spec = ModelSpec::paper(DT, false);
    let n = 2_000_000usize;
    let (mut best_rls, mut best_full) = (f64::MAX, f64::MAX);
    for _ in 0..5 {
        let mut rls = ArRls::new(5, 1.0, None).unwrap();
        let t = Instant::now();
        for k in 0..n {
            black_box(rls.update(black_box(w[k % w.len()])));
        }
        best_rls = best_rls.min(t.elapsed().as_secs_f64() * 1e9 / n as f64);

        let mut model = ChannelModel::new(&spec, &HORIZONS).unwrap();
        let t = Instant::now();
        for k in 0..n {
            black_box(model.step(black_box(z[k & (z.len() - 1)]))[2].angle);
        }
        best_full = best_full.min(t.elapsed().as_secs_f64() * 1e9 / n as f64);
    }
    let realtime = 1e9 * DT / best_full;
    println!(
        "\nratio report ({n} samples, best of 5): RLS update alone {best_rls:.1} ns/sample; \
         full paper model update+predict (3 horizons) {best_full:.1} ns/sample; \
         ratio {:.2}×; one channel runs {realtime:.0}× real time at 20 Hz",
        best_full / best_rls
    );
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    ratio_report();
}
