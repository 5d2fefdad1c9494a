//! Per-sample cost of the direct model (issue 5) for one channel: estimator update +
//! forecast, for the pipeline's 10 horizons and for 3 horizons, against the paper model
//! (ChannelModel, 3 horizons) in the same run, and a heading (the same sea on a 0.3 °/s
//! drift, wrapped to 0–360°). Prints ns per sample per channel and the ratios at the
//! end, each with and without the family bank, on the bench's two sines and on a
//! simulated sea (the sea report). Target: ≤ 20 µs per sample per channel
//! for all horizons.
//!
//!   CARGO_TARGET_DIR=/work/target-skill cargo bench -p swellcast-model --bench direct_step

use criterion::{criterion_group, Criterion};
use std::hint::black_box;
use std::time::Instant;
use swellcast_model::direct::{DirectChannel, DirectSpec};
use swellcast_model::{ChannelModel, ModelSpec};
use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};

const DT: f64 = 0.05;
const H3: [f64; 3] = [0.25, 0.5, 1.0];
/// The pipeline's 10 horizons (0.1 … 1.0 s).
const H10: [f64; 10] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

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

/// The same sea as a heading: on a 0.3 °/s drift from 350°, wrapped.
fn heading() -> Vec<f64> {
    roll()
        .iter()
        .enumerate()
        .map(|(k, r)| (350.0 + 0.3 * k as f64 * DT + r).rem_euclid(360.0))
        .collect()
}

/// The default spec without the family bank (its cost is the difference).
fn without_bank(circular: bool) -> DirectSpec {
    DirectSpec {
        family_s: 0.0,
        ..DirectSpec::default_for(DT, circular, 1.0)
    }
}

fn direct(h: &[f64]) -> DirectChannel {
    direct_with(h, DirectSpec::default_for(DT, false, 1.0))
}

fn direct_with(h: &[f64], spec: DirectSpec) -> DirectChannel {
    let z = if spec.circular { heading() } else { roll() };
    let mut m = DirectChannel::new(&spec, h).expect("default spec");
    // Past warm-up and settling so the model (not the hold) path is timed.
    for &z in z.iter().take(4000) {
        m.step(z);
    }
    m
}

fn bench(c: &mut Criterion) {
    let z = roll();
    let mut g = c.benchmark_group("direct_model_per_sample");
    for (name, h) in [
        ("direct_10_horizons", &H10[..]),
        ("direct_3_horizons", &H3[..]),
    ] {
        let mut m = direct(h);
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) & (z.len() - 1);
                black_box(m.step(black_box(z[i]))[0].angle)
            })
        });
    }
    let mut paper = ChannelModel::new(&ModelSpec::paper(DT, false), &H3).expect("paper spec");
    let mut i = 0;
    g.bench_function("paper_3_horizons (baseline)", |b| {
        b.iter(|| {
            i = (i + 1) & (z.len() - 1);
            black_box(paper.step(black_box(z[i]))[0].angle)
        })
    });
    g.finish();
}

/// Same-run comparison, interleaved 5 times, best of each (least disturbed by the other
/// engineers' builds on the shared cores).
fn ratio_report() {
    let z = roll();
    let n = 200_000usize;
    let zh = heading();
    let mut best = [f64::MAX; 6];
    // Changes of sea state detected per run (each costs a search of the grid and
    // refits every 10 s for 120 s): the input's two sines are outside the family.
    let mut changes = [0u64; 6];
    let mut fits = [0u64; 6];
    for _ in 0..5 {
        for (slot, h, spec) in [
            (0, &H10[..], DirectSpec::default_for(DT, false, 1.0)),
            (1, &H3[..], DirectSpec::default_for(DT, false, 1.0)),
            (3, &H10[..], without_bank(false)),
            (4, &H10[..], DirectSpec::default_for(DT, true, 1.0)),
            (5, &H10[..], without_bank(true)),
        ] {
            let mut m = direct_with(h, spec);
            let input = if spec.circular { &zh } else { &z };
            let t = Instant::now();
            for k in 0..n {
                black_box(m.step(black_box(input[k & (input.len() - 1)]))[0].angle);
            }
            best[slot] = best[slot].min(t.elapsed().as_secs_f64() * 1e9 / n as f64);
            let c = m.estimator().counters();
            changes[slot] = c.changes;
            fits[slot] = c.family_fits;
        }
        let mut p = ChannelModel::new(&ModelSpec::paper(DT, false), &H3).expect("paper spec");
        let t = Instant::now();
        for k in 0..n {
            black_box(p.step(black_box(z[k & (z.len() - 1)]))[0].angle);
        }
        best[2] = best[2].min(t.elapsed().as_secs_f64() * 1e9 / n as f64);
    }
    println!(
        "\nratio report ({n} samples, best of 5): direct 10 horizons {:.0} ns/sample/channel, \
         direct 3 horizons {:.0} ns, paper 3 horizons {:.0} ns; direct10/paper {:.1}×, \
         direct3/paper {:.1}×; budget 20 000 ns → direct 10 horizons uses {:.0} %; \
         without the family bank {:.0} ns (family bank costs {:.2}×); heading 10 horizons \
         {:.0} ns, without its family bank {:.0} ns ({:.2}×)",
        best[0],
        best[1],
        best[2],
        best[0] / best[2],
        best[1] / best[2],
        100.0 * best[0] / 20_000.0,
        best[3],
        best[0] / best[3],
        best[4],
        best[5],
        best[4] / best[5]
    );
    println!(
        "changes of sea state detected in {:.0} s: direct 10 horizons {}, without the family \
         bank {}, heading {}, heading without its bank {}; family bank fits: direct {}, \
         heading {}",
        (n + 4000) as f64 * DT,
        changes[0],
        changes[3],
        changes[4],
        changes[5],
        fits[0],
        fits[4]
    );
}

/// A simulated sea's roll and yaw (the moderate preset, seed 1), DT apart.
fn simulated_sea(n: usize) -> (Vec<f64>, Vec<f64>) {
    let cfg = SeaConfig::preset("moderate").expect("moderate preset");
    let mut sea = SeaGenerator::new(&cfg, 1).expect("moderate sea");
    assert!(
        (sea.dt() - DT).abs() < 1e-12,
        "the preset's sampling interval is DT"
    );
    let (roll, yaw) = (
        cfg.channel_index("roll").expect("roll"),
        cfg.channel_index("yaw").expect("yaw"),
    );
    let mut s = SeaSample::default();
    (0..n)
        .map(|_| {
            sea.next(&mut s);
            (s.measured[roll], s.measured[yaw])
        })
        .unzip()
}

/// The same comparison on a simulated sea, which the family bank's fits describe (the
/// ratio report's two sines are outside the family, so its fits are mostly rejected and
/// a heading's refit only every 60 s): the steady cost of a level channel (roll) and a
/// heading (yaw) whose bank serves, with and without the bank, best of 3 runs of
/// 200 000 samples after a 4000-sample warm-up.
fn sea_report() {
    let n = 200_000usize;
    let warm = 4000usize;
    let (roll, yaw) = simulated_sea(n + warm);
    let mut best = [f64::MAX; 4];
    let mut fits = [0u64; 4];
    let mut changes = [0u64; 4];
    for _ in 0..3 {
        for (slot, spec) in [
            (0, DirectSpec::default_for(DT, false, 1.0)),
            (1, without_bank(false)),
            (2, DirectSpec::default_for(DT, true, 1.0)),
            (3, without_bank(true)),
        ] {
            let input = if spec.circular { &yaw } else { &roll };
            let mut m = DirectChannel::new(&spec, &H10).expect("default spec");
            for &z in &input[..warm] {
                m.step(z);
            }
            let t = Instant::now();
            for &z in &input[warm..] {
                black_box(m.step(black_box(z))[0].angle);
            }
            best[slot] = best[slot].min(t.elapsed().as_secs_f64() * 1e9 / n as f64);
            let c = m.estimator().counters();
            fits[slot] = c.family_fits;
            changes[slot] = c.changes;
        }
    }
    println!(
        "sea report (moderate sea, seed 1, {n} samples, best of 3, 10 horizons): roll \
         {:.0} ns/sample, without the family bank {:.0} ns ({:.2}×); yaw {:.0} ns, without \
         its bank {:.0} ns ({:.2}×); family bank fits in {:.0} s: roll {}, yaw {}; changes \
         detected: roll {} ({} without the bank), yaw {} ({})",
        best[0],
        best[1],
        best[0] / best[1],
        best[2],
        best[3],
        best[2] / best[3],
        (n + warm) as f64 * DT,
        fits[0],
        fits[2],
        changes[0],
        changes[1],
        changes[2],
        changes[3]
    );
}

criterion_group!(benches, bench);

/// A carried channel's extra cost (`swellcast_model::carry`): the moderate sea's roll and
/// yaw as one `ShipModel`, with the yaw carried by the roll (`yaw=roll:0.05`) and without,
/// best of 3 runs of 200 000 samples after a 4000-sample warm-up, 10 horizons; and the
/// combiner alone (its step on fixed paths: the scoring of 64 origins, the stencils and
/// the limits), the same way.
fn carry_report() {
    use swellcast_model::carry::{CarrySet, Combiner, Part};
    use swellcast_model::ShipModel;
    let n = 200_000usize;
    let warm = 4000usize;
    let (roll, yaw) = simulated_sea(n + warm);
    let names = ["roll".to_string(), "yaw".to_string()];
    let specs = [
        DirectSpec::default_for_horizons(DT, false, &H10),
        DirectSpec::default_for_horizons(DT, true, &H10),
    ];
    let mut best = [f64::MAX; 4];
    for _ in 0..3 {
        // The baseline: the same two channels as two DirectChannels stepped in turn, so
        // ShipModel's own cost is the difference, apart from running them one at a time
        // (the sea report), where each channel's working set has the caches to itself.
        let mut pair = [
            DirectChannel::new(&specs[0], &H10).expect("roll spec"),
            DirectChannel::new(&specs[1], &H10).expect("yaw spec"),
        ];
        for k in 0..warm {
            pair[0].step(roll[k]);
            pair[1].step(yaw[k]);
        }
        let t = Instant::now();
        for k in warm..warm + n {
            black_box(pair[0].step(black_box(roll[k]))[0].angle);
            black_box(pair[1].step(black_box(yaw[k]))[0].angle);
        }
        best[3] = best[3].min(t.elapsed().as_secs_f64() * 1e9 / n as f64);
        for (slot, text) in [(0, ""), (1, "yaw=roll:0.05")] {
            let carry = CarrySet::parse(text, &names, &[false, true]).expect("carry");
            let mut ship = ShipModel::direct(&specs, &H10, carry).expect("ship");
            for k in 0..warm {
                ship.step(&[roll[k], yaw[k]]);
            }
            let t = Instant::now();
            for k in warm..warm + n {
                ship.step(black_box(&[roll[k], yaw[k]]));
                black_box(ship.predictions(1)[0].angle);
            }
            best[slot] = best[slot].min(t.elapsed().as_secs_f64() * 1e9 / n as f64);
        }
        let carry = CarrySet::parse("yaw=roll:0.05", &names, &[false, true]).expect("carry");
        let mut c = Combiner::new(&specs[1], &carry.carries()[0], &H10).expect("combiner");
        let path: Vec<f64> = (0..=specs[1].steps).map(|m| 0.01 * m as f64).collect();
        let part = Part {
            path: &path,
            sd: &[],
            flags: 0,
            safe: false,
        };
        for &z in &yaw[..warm] {
            c.step(z, Some(part), &[Some(part)]);
        }
        let t = Instant::now();
        for &z in &yaw[warm..] {
            black_box(c.step(black_box(z), Some(part), &[Some(part)])[0].angle);
        }
        best[2] = best[2].min(t.elapsed().as_secs_f64() * 1e9 / n as f64);
    }
    println!(
        "carry report (moderate sea, seed 1, {n} samples, best of 3, 10 horizons): roll and \
         yaw as two DirectChannels in turn {:.0} ns/sample; as one ShipModel {:.0} ns \
         ({:.2}×), with the yaw carried {:.0} ns ({:.2}×, {:+.0} ns); the combiner alone \
         {:.0} ns/sample",
        best[3],
        best[0],
        best[0] / best[3],
        best[1],
        best[1] / best[0],
        best[1] - best[0],
        best[2]
    );
}

/// Start-up: the first channel of each kind in a process computes the family bank's
/// correlation tables (cached for the process); a pipeline's services all do this at
/// once and must pass their start gate. Measured before anything else warms the cache.
fn startup_report() {
    let t = Instant::now();
    let level = DirectChannel::new(&DirectSpec::default_for(DT, false, 1.0), &H10);
    let first_level = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let heading = DirectChannel::new(&DirectSpec::default_for(DT, true, 1.0), &H10);
    let first_heading = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let again = DirectChannel::new(&DirectSpec::default_for(DT, false, 1.0), &H10);
    let second = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let without = DirectChannel::new(&without_bank(false), &H10);
    let no_bank = t.elapsed().as_secs_f64() * 1e3;
    black_box((
        level.is_ok(),
        heading.is_ok(),
        again.is_ok(),
        without.is_ok(),
    ));
    println!(
        "start-up: first level channel {first_level:.0} ms, first heading {first_heading:.0} ms, \
         a second level channel {second:.1} ms, a channel without the family bank {no_bank:.1} ms"
    );
}

/// The worst single sample: the family bank fits inside `step` (a refit every 10 s, a
/// search of the whole grid after a change), so the mean hides the sample that carries
/// a fit. Each step is timed alone over 2000 s of the input (its two sines are outside
/// the family, so it sees changes and cold fits); reports the largest, the 99.9th
/// percentile and the number over 1 ms and 5 ms, for a level channel and a heading, with
/// the fits inline (`swellcast predict`) and on a worker thread (the estimator service).
fn worst_step_report() {
    let n = 40_000usize;
    for (name, circular, worker) in [
        ("level", false, false),
        ("heading", true, false),
        ("level, fits on a worker", false, true),
        ("heading, fits on a worker", true, true),
    ] {
        let spec = DirectSpec::default_for(DT, circular, 1.0);
        let mut m = direct_with(&H10, spec);
        if worker {
            m.run_fits_on_worker().expect("worker thread");
        }
        let input = if circular { heading() } else { roll() };
        let before = m.estimator().counters();
        let mut ns = Vec::with_capacity(n);
        let mut in_flight = false;
        for k in 0..n {
            let z = input[(k + 4000) & (input.len() - 1)];
            let t = Instant::now();
            black_box(m.step(black_box(z))[0].angle);
            ns.push(t.elapsed().as_nanos() as u64);
            // Real time gives a worker FIT_DELAY × 50 ms = 0.5 s; this loop runs the
            // samples back to back, so it gives the worker 0.3 s (untimed) once a fit
            // has begun. A worker still late then makes its installing sample wait
            // (with 0.1 s on a loaded VM it sometimes was: max 7–9 ms).
            let now = m.estimator().fit_in_flight();
            if worker && now && !in_flight {
                std::thread::sleep(std::time::Duration::from_millis(300));
            }
            in_flight = now;
        }
        let after = m.estimator().counters();
        ns.sort_unstable();
        let max = ns[n - 1];
        let p999 = ns[n * 999 / 1000];
        let p50 = ns[n / 2];
        let over = |limit: u64| ns.iter().filter(|&&v| v > limit).count();
        println!(
            "worst step, {name} 10 horizons ({n} samples): max {:.2} ms, p99.9 {:.1} µs, \
             p50 {:.1} µs; {} samples over 1 ms, {} over 5 ms; family fits {}, changes {}",
            max as f64 * 1e-6,
            p999 as f64 * 1e-3,
            p50 as f64 * 1e-3,
            over(1_000_000),
            over(5_000_000),
            after.family_fits - before.family_fits,
            after.changes - before.changes,
        );
    }
}

fn main() {
    startup_report();
    benches();
    Criterion::default().configure_from_args().final_summary();
    ratio_report();
    sea_report();
    carry_report();
    worst_step_report();
}
