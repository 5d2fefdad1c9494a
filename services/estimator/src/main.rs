//! `swellcast-estimator --plan FILE --channel N`: attitude frames in, channel N's
//! parameters out, woken by the ingest's notifications.

use clap::Parser;
use iceoryx2::prelude::*;
use std::time::Duration;
use swellcast_estimator::ChannelEstimator;
use swellcast_service_kit::{
    logging, model::spec_for, HeartbeatSender, ServiceArgs, ServiceResult,
};
use swellcast_wire::ipc::{service_node, Inlet, Outlet, Svc};
use swellcast_wire::topics::{params_topic, ATTITUDE, FRAMES_QOS, PARAMS_QOS};
use swellcast_wire::{beat_flags, AttitudeFrame, ChannelParams, Heartbeat, Role};

fn main() -> std::process::ExitCode {
    logging::init("estimator");
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("estimator: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> ServiceResult {
    let args = ServiceArgs::parse();
    let plan = args.load_plan()?;
    let c = args.channel.ok_or("--channel is required")?;
    let ch = plan
        .channels
        .get(c)
        .ok_or_else(|| format!("channel {c} not in the plan"))?;
    let spec = spec_for(ch, plan.dt)?;
    let generation = swellcast_wire::ipc::generation_from_env();
    let mut est = ChannelEstimator::new(&spec, c, generation)?;

    let node = service_node(&plan.prefix, &format!("estimator-{c}"))?;
    let out = Outlet::<ChannelParams>::create(&node, &params_topic(c), &PARAMS_QOS, plan.flow)?;
    let frames = Inlet::<AttitudeFrame>::create_connected(
        &node,
        ATTITUDE,
        &FRAMES_QOS,
        plan.flow,
        Duration::from_millis(plan.start_gate_ms),
    )?;
    let mut beat = HeartbeatSender::create(&node, Role::Estimator, c as u16)?;
    tracing::info!(channel = %ch.name, generation, "estimator ready");

    let waitset = WaitSetBuilder::new()
        .create::<Svc>()
        .map_err(|e| format!("{e:?}"))?;
    let frame_guard = waitset
        .attach_notification(&frames)
        .map_err(|e| format!("{e:?}"))?;
    let beat_guard = waitset
        .attach_interval(Duration::from_millis(plan.heartbeat_ms))
        .map_err(|e| format!("{e:?}"))?;
    let mut counters: Heartbeat = swellcast_wire::ipc::zeroed();
    counters.last_seq = u64::MAX;

    let result = waitset.wait_and_process(|id| {
        if id.has_event_from(&frame_guard) {
            frames.drain_events();
            loop {
                let sample = match frames.receive() {
                    Ok(Some(s)) => s,
                    Ok(None) => break,
                    Err(e) => {
                        counters.errors += 1;
                        tracing::warn!("{e}");
                        break;
                    }
                };
                let f = *sample.payload();
                drop(sample);
                counters.received += 1;
                if f.is_end_of_stream() {
                    counters.flags |= beat_flags::END_OF_STREAM;
                    continue;
                }
                let r = out.publish(|p| {
                    est.on_frame(&f, p);
                    p.stamps = f.stamps;
                });
                match r {
                    Ok(()) => counters.published += 1,
                    Err(e) => {
                        counters.errors += 1;
                        tracing::warn!("{e}");
                    }
                }
                counters.last_seq = f.seq;
            }
            counters.rejected = est.rejected();
        }
        if id.has_event_from(&beat_guard) {
            beat.send(&counters);
        }
        CallbackProgression::Continue
    });
    counters.flags |= beat_flags::STOPPING;
    beat.send(&counters);
    let r = result.map_err(|e| format!("event loop: {e:?}"))?;
    tracing::info!(?r, frames = est.frames(), "estimator stopped");
    Ok(())
}
