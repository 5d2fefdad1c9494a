//! `swellcast-estimator --plan FILE --channel N`: attitude frames in, channel N's
//! parameters out (the plan's model: `ChannelParams` for the paper model,
//! `DirectChannelParams` for the direct one), woken by the ingest's notifications.

use clap::Parser;
use iceoryx2::prelude::*;
use std::time::Duration;
use swellcast_estimator::direct::DirectChannelEstimator;
use swellcast_estimator::ChannelEstimator;
use swellcast_service_kit::direct::{direct_spec_for, publish_direct_params};
use swellcast_service_kit::{
    logging, model::spec_for, HeartbeatSender, ServiceArgs, ServiceResult,
};
use swellcast_wire::ipc::{service_node, Inlet, Outlet, Svc, WireError, WireMessage};
use swellcast_wire::plan::ModelChoice;
use swellcast_wire::topics::{
    direct_params_topic, params_topic, Qos, ATTITUDE, DIRECT_PARAMS_QOS, FRAMES_QOS, PARAMS_QOS,
};
use swellcast_wire::{
    beat_flags, AttitudeFrame, ChannelParams, DirectChannelParams, Heartbeat, Plan, Role,
};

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

/// What the event loop needs of either model's estimator.
trait Publishing {
    type Msg: WireMessage;
    const QOS: Qos;
    fn topic(c: usize) -> String;
    /// Updates with `f` and publishes the parameters through it.
    fn publish(&mut self, f: &AttitudeFrame, out: &Outlet<Self::Msg>) -> Result<(), WireError>;
    fn rejected(&self) -> u64;
    fn frames(&self) -> u64;
}

impl Publishing for ChannelEstimator {
    type Msg = ChannelParams;
    const QOS: Qos = PARAMS_QOS;
    fn topic(c: usize) -> String {
        params_topic(c)
    }
    fn publish(&mut self, f: &AttitudeFrame, out: &Outlet<ChannelParams>) -> Result<(), WireError> {
        out.publish(|p| {
            self.on_frame(f, p);
            p.stamps = f.stamps;
        })
    }
    fn rejected(&self) -> u64 {
        ChannelEstimator::rejected(self)
    }
    fn frames(&self) -> u64 {
        ChannelEstimator::frames(self)
    }
}

impl Publishing for DirectChannelEstimator {
    type Msg = DirectChannelParams;
    const QOS: Qos = DIRECT_PARAMS_QOS;
    fn topic(c: usize) -> String {
        direct_params_topic(c)
    }
    fn publish(
        &mut self,
        f: &AttitudeFrame,
        out: &Outlet<DirectChannelParams>,
    ) -> Result<(), WireError> {
        match self.on_frame(f) {
            Some((p, header)) => publish_direct_params(out, p, &header),
            None => Ok(()),
        }
    }
    fn rejected(&self) -> u64 {
        DirectChannelEstimator::rejected(self)
    }
    fn frames(&self) -> u64 {
        DirectChannelEstimator::frames(self)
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
    let generation = swellcast_wire::ipc::generation_from_env();
    match ch.model.kind {
        ModelChoice::Paper => {
            let est = ChannelEstimator::new(&spec_for(ch, plan.dt)?, c, generation)?;
            serve(&plan, c, generation, est)
        }
        ModelChoice::Direct => {
            let spec = direct_spec_for(ch, plan.dt, &plan.horizons)?;
            let est = DirectChannelEstimator::new(&spec, plan.carry_set()?, c, generation)?;
            serve(&plan, c, generation, est)
        }
    }
}

fn serve<E: Publishing>(plan: &Plan, c: usize, generation: u32, mut est: E) -> ServiceResult {
    let node = service_node(&plan.prefix, &format!("estimator-{c}"))?;
    let out = Outlet::<E::Msg>::create(&node, &E::topic(c), &E::QOS, plan.flow)?;
    let frames = Inlet::<AttitudeFrame>::create_connected(
        &node,
        ATTITUDE,
        &FRAMES_QOS,
        plan.flow,
        Duration::from_millis(plan.start_gate_ms),
    )?;
    let mut beat = HeartbeatSender::create(&node, Role::Estimator, c as u16)?;
    tracing::info!(channel = %plan.channels[c].name, generation, model = ?plan.channels[c].model.kind, "estimator ready");

    let waitset = WaitSetBuilder::new()
        .create::<Svc>()
        .map_err(|e| format!("{e:?}"))?;
    let _frame_guard = waitset
        .attach_notification(&frames)
        .map_err(|e| format!("{e:?}"))?;
    let beat_guard = waitset
        .attach_interval(Duration::from_millis(plan.heartbeat_ms))
        .map_err(|e| format!("{e:?}"))?;
    let mut counters: Heartbeat = swellcast_wire::ipc::zeroed();
    counters.last_seq = u64::MAX;

    // Frames are taken on every wake-up, the heartbeat tick included, with
    // `Inlet::take_all`'s re-drain: a lost wake-up (see there) costs at most one tick.
    let result = waitset.wait_and_process(|id| {
        let taken = frames.take_all(|f| {
            counters.received += 1;
            if f.is_end_of_stream() {
                counters.flags |= beat_flags::END_OF_STREAM;
                return;
            }
            match est.publish(f, &out) {
                Ok(()) => counters.published += 1,
                Err(e) => {
                    counters.errors += 1;
                    tracing::warn!("{e}");
                }
            }
            counters.last_seq = f.seq;
        });
        if let Err(e) = taken {
            counters.errors += 1;
            tracing::warn!("{e}");
        }
        counters.rejected = est.rejected();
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
