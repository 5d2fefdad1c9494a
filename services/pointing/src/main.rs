//! `swellcast-pointing --plan FILE`: predictions in, deck-frame pointing solutions out,
//! and the pipeline's end-to-end latency (in its heartbeats and in its last log line).

use clap::Parser;
use iceoryx2::prelude::*;
use std::time::Duration;
use swellcast_pointing::hops::Hops;
use swellcast_pointing::latency::Latency;
use swellcast_pointing::{solve, Roles};
use swellcast_service_kit::{logging, HeartbeatSender, ServiceArgs, ServiceResult};
use swellcast_wire::ipc::{service_node, Inlet, Outlet, Svc};
use swellcast_wire::topics::{OUTPUT_QOS, POINTING, PREDICTIONS};
use swellcast_wire::{beat_flags, now_ns, Heartbeat, PointingSolution, PredictionSet, Role};

/// The start-up transient the steady-state latency leaves out.
const STARTUP: Duration = Duration::from_secs(5);

fn main() -> std::process::ExitCode {
    logging::init("pointing");
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("pointing: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> ServiceResult {
    let args = ServiceArgs::parse();
    let plan = args.load_plan()?;
    let roles = Roles::from_names(plan.channels.iter().map(|c| c.name.as_str()));
    let (az, el) = (
        plan.pointing.target_azimuth_deg,
        plan.pointing.target_elevation_deg,
    );

    let node = service_node(&plan.prefix, "pointing")?;
    let out = Outlet::<PointingSolution>::create(&node, POINTING, &OUTPUT_QOS, plan.flow)?;
    let input = Inlet::<PredictionSet>::create_connected(
        &node,
        PREDICTIONS,
        &OUTPUT_QOS,
        plan.flow,
        Duration::from_millis(plan.start_gate_ms),
    )?;
    let mut beat = HeartbeatSender::create(&node, Role::Pointing, 0)?;
    let waitset = WaitSetBuilder::new()
        .create::<Svc>()
        .map_err(|e| format!("{e:?}"))?;
    let _in_guard = waitset
        .attach_notification(&input)
        .map_err(|e| format!("{e:?}"))?;
    let beat_guard = waitset
        .attach_interval(Duration::from_millis(plan.heartbeat_ms))
        .map_err(|e| format!("{e:?}"))?;
    // two histograms: everything, and the steady state after the start-up transient
    // (first STARTUP_S of the stream: page faults, lazy connections, caches), which the
    // heartbeat reports
    let mut latency_all = Latency::new();
    let mut latency = Latency::new();
    let mut hops = Hops::new();
    let mut first_sample: Option<std::time::Instant> = None;
    let mut counters: Heartbeat = swellcast_wire::ipc::zeroed();
    counters.last_seq = u64::MAX;
    tracing::info!(?roles, az, el, "pointing ready");

    // predictions are taken on every wake-up (heartbeat tick included), with
    // `Inlet::take_all`'s re-drain against lost wake-ups
    let r = waitset.wait_and_process(|id| {
        let taken = input.take_all(|p| {
            counters.received += 1;
            if p.is_end_of_stream() {
                counters.flags |= beat_flags::END_OF_STREAM;
                return;
            }
            let now = now_ns();
            latency_all.record(p.stamps.source_ns, now);
            let first = *first_sample.get_or_insert_with(std::time::Instant::now);
            if first.elapsed() >= STARTUP {
                latency.record(p.stamps.source_ns, now);
                hops.record(&p.stamps, now);
            }
            let seq = p.seq;
            match out.publish(|sol| {
                solve(p, &roles, az, el, sol);
                sol.stamps.pointed_ns = now_ns();
            }) {
                Ok(()) => counters.published += 1,
                Err(e) => {
                    counters.errors += 1;
                    tracing::warn!("{e}");
                }
            }
            counters.last_seq = seq;
        });
        if let Err(e) = taken {
            counters.errors += 1;
            tracing::warn!("{e}");
        }
        if id.has_event_from(&beat_guard) {
            counters.latency_p50_ns = latency.p50();
            counters.latency_p99_ns = latency.p99();
            counters.latency_max_ns = latency.max();
            counters.latency_count = latency.count();
            beat.send(&counters);
        }
        CallbackProgression::Continue
    });
    counters.latency_p50_ns = latency.p50();
    counters.latency_p99_ns = latency.p99();
    counters.latency_max_ns = latency.max();
    counters.latency_count = latency.count();
    counters.flags |= beat_flags::STOPPING;
    beat.send(&counters);
    tracing::info!(
        samples = latency_all.count(),
        p50_us = latency_all.p50() as f64 / 1e3,
        p99_us = latency_all.p99() as f64 / 1e3,
        max_us = latency_all.max() as f64 / 1e3,
        "end-to-end latency (source → pointing), all samples"
    );
    tracing::info!(
        samples = latency.count(),
        p50_us = latency.p50() as f64 / 1e3,
        p99_us = latency.p99() as f64 / 1e3,
        max_us = latency.max() as f64 / 1e3,
        "end-to-end latency (source → pointing), after the first {STARTUP:?}"
    );
    hops.log("after the first 5 s");
    r.map_err(|e| format!("event loop: {e:?}"))?;
    Ok(())
}
