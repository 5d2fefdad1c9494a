//! `swellcast-predictor --plan FILE`: attitude frames and every channel's parameters
//! in, prediction sets out. Event-driven; the only timer is the deadline of the frame
//! at the head of the queue.

use clap::Parser;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use std::time::{Duration, Instant};
use swellcast_predictor::timing::FrameTiming;
use swellcast_predictor::Predictor;
use swellcast_service_kit::{logging, HeartbeatSender, ServiceArgs, ServiceResult};
use swellcast_wire::ipc::{service_node, Inlet, Outlet, Svc};
use swellcast_wire::plan::ModelChoice;
use swellcast_wire::topics::{
    direct_params_topic, params_topic, ATTITUDE, DIRECT_PARAMS_QOS, FRAMES_QOS, OUTPUT_QOS,
    PARAMS_QOS, PREDICTIONS,
};
use swellcast_wire::{
    beat_flags, now_ns, AttitudeFrame, ChannelParams, DirectChannelParams, Flow, Heartbeat,
    PredictionSet, Role,
};

/// Every channel's parameter topic, of the plan's model.
enum ParamInlets {
    Paper(Vec<Inlet<ChannelParams>>),
    Direct(Vec<Inlet<DirectChannelParams>>),
}

impl ParamInlets {
    fn attach<'w>(
        &'w self,
        waitset: &'w WaitSet<Svc>,
    ) -> Result<Vec<WaitSetGuard<'w, 'w, Svc>>, String> {
        let r: Result<Vec<_>, iceoryx2::waitset::WaitSetAttachmentError> = match self {
            ParamInlets::Paper(v) => v.iter().map(|p| waitset.attach_notification(p)).collect(),
            ParamInlets::Direct(v) => v.iter().map(|p| waitset.attach_notification(p)).collect(),
        };
        r.map_err(|e| format!("{e:?}"))
    }

    /// Moves every waiting estimate into the predictor's rings; true if there was any.
    fn take_all(&self, core: &mut Predictor, counters: &mut Heartbeat) -> bool {
        fn each<T: swellcast_wire::ipc::WireMessage>(
            inlets: &[Inlet<T>],
            counters: &mut Heartbeat,
            mut take: impl FnMut(&T),
        ) -> bool {
            let mut any = false;
            for p in inlets {
                loop {
                    match p.receive() {
                        Ok(Some(s)) => {
                            take(s.payload());
                            any = true;
                        }
                        Ok(None) => break,
                        Err(e) => {
                            counters.errors += 1;
                            tracing::warn!("{e}");
                            break;
                        }
                    }
                }
            }
            any
        }
        match self {
            ParamInlets::Paper(v) => each(v, counters, |p| core.on_params(p)),
            ParamInlets::Direct(v) => each(v, counters, |p| core.on_direct_params(p)),
        }
    }

    fn drain_events(&self) {
        match self {
            ParamInlets::Paper(v) => v.iter().for_each(|p| p.drain_events()),
            ParamInlets::Direct(v) => v.iter().for_each(|p| p.drain_events()),
        }
    }
}

fn main() -> std::process::ExitCode {
    logging::init("predictor");
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("predictor: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> ServiceResult {
    let args = ServiceArgs::parse();
    let plan = args.load_plan()?;
    let wait_ms = match plan.flow {
        Flow::Realtime => plan.predictor.deadline_ms,
        Flow::Lossless => plan.predictor.lossless_wait_ms,
    };
    let mut core = Predictor::new(
        &plan,
        Duration::from_secs_f64(wait_ms / 1e3),
        FRAMES_QOS.buffer,
    )?;

    let node = service_node(&plan.prefix, "predictor")?;
    let out = Outlet::<PredictionSet>::create(&node, PREDICTIONS, &OUTPUT_QOS, plan.flow)?;
    // parameters before frames: once the ingest sees this process on ATTITUDE, every
    // parameter topic is already subscribed (the start gate relies on it)
    let gate = Duration::from_millis(plan.start_gate_ms);
    let params = match plan.channels.first().map(|c| c.model.kind) {
        Some(ModelChoice::Paper) | None => ParamInlets::Paper(
            (0..plan.channels.len())
                .map(|c| {
                    Inlet::create_connected(&node, &params_topic(c), &PARAMS_QOS, plan.flow, gate)
                })
                .collect::<Result<_, _>>()?,
        ),
        Some(ModelChoice::Direct) => ParamInlets::Direct(
            (0..plan.channels.len())
                .map(|c| {
                    Inlet::create_connected(
                        &node,
                        &direct_params_topic(c),
                        &DIRECT_PARAMS_QOS,
                        plan.flow,
                        gate,
                    )
                })
                .collect::<Result<_, _>>()?,
        ),
    };
    let frames = Inlet::<AttitudeFrame>::create_connected(
        &node,
        ATTITUDE,
        &FRAMES_QOS,
        plan.flow,
        Duration::from_millis(plan.start_gate_ms),
    )?;
    let mut beat = HeartbeatSender::create(&node, Role::Predictor, 0)?;

    let waitset = WaitSetBuilder::new()
        .create::<Svc>()
        .map_err(|e| format!("{e:?}"))?;
    let _frame_guard = waitset
        .attach_notification(&frames)
        .map_err(|e| format!("{e:?}"))?;
    let _param_guards = params.attach(&waitset)?;
    let beat_guard = waitset
        .attach_interval(Duration::from_millis(plan.heartbeat_ms))
        .map_err(|e| format!("{e:?}"))?;
    let mut counters: Heartbeat = swellcast_wire::ipc::zeroed();
    counters.last_seq = u64::MAX;
    let mut timing = FrameTiming::new();
    tracing::info!(channels = plan.channels.len(), horizons = ?plan.horizons, wait_ms, "predictor ready");

    loop {
        // make all the progress possible, then sleep until an event or the deadline;
        // every pass starts with a drain, and the loop ends only on a pass without
        // progress, so a notification that raced a drain is never left behind
        // (iceoryx2 0.10's lost wake-up, see `Inlet::take_all`)
        loop {
            frames.drain_events();
            params.drain_events();
            let mut progress = false;
            progress |= params.take_all(&mut core, &mut counters);
            while core.has_room() {
                match frames.receive() {
                    Ok(Some(s)) => {
                        let f = *s.payload();
                        drop(s);
                        timing.record_wake(f.stamps.ingest_ns, now_ns());
                        core.on_frame(f, Instant::now());
                        progress = true;
                    }
                    Ok(None) => break,
                    Err(e) => {
                        counters.errors += 1;
                        tracing::warn!("{e}");
                        break;
                    }
                }
            }
            while core.front_due(Instant::now()) {
                let arrived = core.front_arrived();
                let r = out.publish(|set| {
                    core.predict_front(set);
                    set.stamps.predicted_ns = now_ns();
                    if set.is_end_of_stream() {
                        counters.flags |= beat_flags::END_OF_STREAM;
                    }
                    counters.last_seq = set.seq;
                });
                if let Some(a) = arrived {
                    timing.record_queued(a.elapsed());
                }
                match r {
                    Ok(()) => counters.published += 1,
                    Err(e) => {
                        counters.errors += 1;
                        tracing::warn!("{e}");
                    }
                }
                progress = true;
            }
            if !progress {
                break;
            }
        }
        counters.received = core.counters.frames;
        counters.stale = core.counters.stale;
        counters.rejected = core.counters.rejected;
        let timeout = core
            .next_deadline()
            .map(|d| {
                d.saturating_duration_since(Instant::now())
                    .max(Duration::from_micros(50))
            })
            .unwrap_or(Duration::MAX);
        let r = waitset.wait_and_process_once_with_timeout(
            |id| {
                if id.has_event_from(&beat_guard) {
                    beat.send(&counters);
                }
                CallbackProgression::Continue
            },
            timeout,
        );
        match r {
            Ok(WaitSetRunResult::AllEventsHandled) => {}
            Ok(other) => {
                tracing::info!(?other, "predictor stopping");
                break;
            }
            Err(e) => return Err(format!("event loop: {e:?}").into()),
        }
    }
    counters.flags |= beat_flags::STOPPING;
    beat.send(&counters);
    timing.log();
    Ok(())
}
