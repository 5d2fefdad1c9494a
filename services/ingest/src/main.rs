//! `swellcast-ingest --plan FILE`: one source in (the simulator's `RAW` frames, or a CSV
//! replay), validated attitude frames out on `ATTITUDE`.

use clap::Parser;
use iceoryx2::prelude::*;
use std::cell::RefCell;
use std::time::Duration;
use swellcast_ingest::{CsvSource, CsvStep, Validator};
use swellcast_service_kit::gate::{wait_for, GateOutcome};
use swellcast_service_kit::pacer::{self, Tick};
use swellcast_service_kit::{logging, HeartbeatSender, ServiceArgs, ServiceResult};
use swellcast_wire::ipc::{service_node, Inlet, Outlet, Svc, TopicWatch};
use swellcast_wire::plan::SourcePlan;
use swellcast_wire::topics::{ATTITUDE, FRAMES_QOS, OUTPUT_QOS, PREDICTIONS, RAW};
use swellcast_wire::{beat_flags, now_ns, AttitudeFrame, Heartbeat, PredictionSet, Role, Source};

fn main() -> std::process::ExitCode {
    logging::init("ingest");
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("ingest: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> ServiceResult {
    let args = ServiceArgs::parse();
    let plan = args.load_plan()?;
    let names: Vec<String> = plan.channels.iter().map(|c| c.name.clone()).collect();
    let node = service_node(&plan.prefix, "ingest")?;
    let out = Outlet::<AttitudeFrame>::create(&node, ATTITUDE, &FRAMES_QOS, plan.flow)?;
    let predictions =
        TopicWatch::<PredictionSet>::create(&node, PREDICTIONS, &OUTPUT_QOS, plan.flow)?;
    let mut beat = HeartbeatSender::create(&node, Role::Ingest, 0)?;
    let what = format!(
        "{} attitude and {} prediction subscribers",
        plan.gate_attitude_subscribers, plan.gate_prediction_subscribers
    );
    let gate = wait_for(
        &node,
        &what,
        Duration::from_millis(plan.start_gate_ms),
        || {
            out.subscriber_count() >= plan.gate_attitude_subscribers
                && predictions.subscriber_count() >= plan.gate_prediction_subscribers
        },
    );
    if gate == GateOutcome::Terminated {
        return Ok(());
    }
    let heartbeat = Duration::from_millis(plan.heartbeat_ms);
    let mut validator = Validator::new(names.len());
    let mut counters: Heartbeat = swellcast_wire::ipc::zeroed();
    counters.last_seq = u64::MAX;

    match &plan.source {
        SourcePlan::Csv { path, speed } => {
            let mut csv = CsvSource::open(path, &names, plan.dt)?;
            tracing::info!(file = %path.display(), ?speed, "replay started");
            let state = RefCell::new((counters, validator));
            pacer::run(
                &node,
                *speed,
                plan.dt,
                heartbeat,
                || {
                    let (c, v) = &mut *state.borrow_mut();
                    let source_ns = now_ns();
                    let step = csv.next_step();
                    let r = match step {
                        CsvStep::Bad => {
                            c.rejected = v.rejected + csv.bad_rows + csv.absent;
                            return Tick::More;
                        }
                        CsvStep::Row { t, slot } => out.publish(|f| {
                            v.accept(t, csv.values(), Source::CsvReplay, Some(slot), f);
                            f.stamps.source_ns = source_ns;
                        }),
                        CsvStep::Absent { t, slot } => out.publish(|f| {
                            v.absent(t, Source::CsvReplay, Some(slot), f);
                            f.stamps.source_ns = source_ns;
                        }),
                        CsvStep::End => out.publish(|f| v.end(Source::CsvReplay, f)),
                    };
                    c.received += 1;
                    c.rejected = v.rejected + csv.bad_rows + csv.absent;
                    match r {
                        Ok(()) => c.published += 1,
                        Err(e) => {
                            c.errors += 1;
                            tracing::warn!("{e}");
                        }
                    }
                    if step == CsvStep::End {
                        c.flags |= beat_flags::END_OF_STREAM;
                        tracing::info!(
                            frames = v.published(),
                            bad_rows = csv.bad_rows,
                            absent = csv.absent,
                            off_grid = csv.off_grid,
                            "replay ended"
                        );
                        Tick::Ended
                    } else {
                        c.last_seq = v.published() - 1;
                        Tick::More
                    }
                },
                || beat.send(&state.borrow().0),
            )?;
        }
        SourcePlan::Simulator { .. } => {
            let raw = Inlet::<AttitudeFrame>::create_connected(
                &node,
                RAW,
                &FRAMES_QOS,
                plan.flow,
                Duration::from_millis(plan.start_gate_ms),
            )?;
            let waitset = WaitSetBuilder::new()
                .create::<Svc>()
                .map_err(|e| format!("{e:?}"))?;
            let _raw_guard = waitset
                .attach_notification(&raw)
                .map_err(|e| format!("{e:?}"))?;
            let beat_guard = waitset
                .attach_interval(heartbeat)
                .map_err(|e| format!("{e:?}"))?;
            tracing::info!("forwarding the simulator");
            let r = waitset.wait_and_process(|id| {
                // on every wake-up, the tick included (lost wake-ups: Inlet::take_all)
                forward(&raw, &out, &mut validator, &mut counters);
                if id.has_event_from(&beat_guard) {
                    beat.send(&counters);
                }
                CallbackProgression::Continue
            });
            r.map_err(|e| format!("event loop: {e:?}"))?;
            beat.send(&counters);
        }
    }
    tracing::info!("ingest stopped");
    Ok(())
}

/// Validates and republishes every raw frame waiting.
fn forward(
    raw: &Inlet<AttitudeFrame>,
    out: &Outlet<AttitudeFrame>,
    v: &mut Validator,
    c: &mut Heartbeat,
) {
    let taken = raw.take_all(|r| {
        c.received += 1;
        let n = (r.channel_count as usize).min(swellcast_wire::MAX_CHANNELS);
        let result = if r.is_end_of_stream() {
            c.flags |= beat_flags::END_OF_STREAM;
            out.publish(|f| v.end(Source::Simulator, f))
        } else {
            out.publish(|f| {
                v.accept(
                    r.sample_time,
                    &r.values[..n],
                    Source::Simulator,
                    Some(r.seq),
                    f,
                );
                f.stamps.source_ns = r.stamps.source_ns;
            })
        };
        match result {
            Ok(()) => c.published += 1,
            Err(e) => {
                c.errors += 1;
                tracing::warn!("{e}");
            }
        }
        c.rejected = v.rejected;
        c.errors = c.errors.max(v.gaps);
        c.last_seq = v.published().saturating_sub(1);
    });
    if let Err(e) = taken {
        c.errors += 1;
        tracing::warn!("{e}");
    }
}
