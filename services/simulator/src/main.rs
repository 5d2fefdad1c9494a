//! `swellcast-simulator --plan FILE`: the sea as raw frames on `RAW`, paced in real time
//! (phase-locked WaitSet interval) or as fast as the ingest takes them.

use clap::Parser;
use std::time::Duration;
use swellcast_service_kit::gate::{wait_for, GateOutcome};
use swellcast_service_kit::pacer::{self, Tick};
use swellcast_service_kit::{logging, HeartbeatSender, ServiceArgs, ServiceResult};
use swellcast_simulator::{load_sea, SeaSource};
use swellcast_wire::ipc::{service_node, Outlet};
use swellcast_wire::plan::SourcePlan;
use swellcast_wire::topics::{FRAMES_QOS, RAW};
use swellcast_wire::{beat_flags, now_ns, AttitudeFrame, Heartbeat, Role};

fn main() -> std::process::ExitCode {
    logging::init("simulator");
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("simulator: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> ServiceResult {
    let args = ServiceArgs::parse();
    let plan = args.load_plan()?;
    let SourcePlan::Simulator {
        preset,
        config,
        seed,
        speed,
        frames,
    } = &plan.source
    else {
        return Err("the plan's source is not the simulator".into());
    };
    // The generator build (Levinson filters) can take seconds: before the first
    // heartbeat, where the launcher's start-up grace applies, not its heartbeat timeout.
    let sea = load_sea(preset.as_deref(), config.as_deref())?;
    let mut source = SeaSource::new(&sea, *seed, *frames)?;
    let node = service_node(&plan.prefix, "simulator")?;
    let out = Outlet::<AttitudeFrame>::create(&node, RAW, &FRAMES_QOS, plan.flow)?;
    let mut beat = HeartbeatSender::create(&node, Role::Simulator, 0)?;
    let mut counters: Heartbeat = swellcast_wire::ipc::zeroed();
    counters.last_seq = u64::MAX;
    beat.send(&counters);
    let gate = wait_for(
        &node,
        "ingest subscribed to raw frames",
        Duration::from_millis(plan.start_gate_ms),
        || out.subscriber_count() >= 1,
    );
    if gate == GateOutcome::Terminated {
        return Ok(());
    }
    tracing::info!(sea = %sea.name, channels = ?source.channels(), "simulator started");
    let counters = std::cell::RefCell::new(counters);
    pacer::run(
        &node,
        *speed,
        plan.dt,
        Duration::from_millis(plan.heartbeat_ms),
        || {
            let mut more = true;
            let r = out.publish(|f| {
                more = source.next_frame(f);
                f.stamps.source_ns = now_ns();
            });
            let mut c = counters.borrow_mut();
            match r {
                Ok(()) if more => {
                    c.published += 1;
                    c.last_seq = c.published - 1;
                }
                Ok(()) => c.flags |= beat_flags::END_OF_STREAM,
                Err(e) => {
                    c.errors += 1;
                    tracing::warn!("{e}");
                }
            }
            if more {
                Tick::More
            } else {
                tracing::info!(frames = c.published, "simulation ended");
                Tick::Ended
            }
        },
        || beat.send(&counters.borrow()),
    )?;
    tracing::info!("simulator stopped");
    Ok(())
}
