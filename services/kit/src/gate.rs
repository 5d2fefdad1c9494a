//! The start gate: a source holds its first frame until every consumer of the run is
//! subscribed, so a lossless replay loses nothing to a slow process start.
//!
//! Connection counts have no event in iceoryx2 0.10, so the gate re-checks them on a
//! 10 ms WaitSet interval — only before the stream starts, never on the data path — and
//! gives up after `timeout` (then the stream starts anyway, with a warning).

use iceoryx2::node::Node;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use std::time::{Duration, Instant};
use swellcast_wire::ipc::Svc;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GateOutcome {
    Opened,
    TimedOut,
    Terminated,
}

pub fn wait_for(
    node: &Node<Svc>,
    what: &str,
    timeout: Duration,
    cond: impl Fn() -> bool,
) -> GateOutcome {
    if cond() {
        return GateOutcome::Opened;
    }
    let waitset = match WaitSetBuilder::new().create::<Svc>() {
        Ok(w) => w,
        Err(e) => {
            tracing::warn!("start gate: no WaitSet ({e:?}); starting at once");
            return GateOutcome::TimedOut;
        }
    };
    let _tick = match waitset.attach_interval(Duration::from_millis(10)) {
        Ok(g) => g,
        Err(e) => {
            tracing::warn!("start gate: no interval ({e:?}); starting at once");
            return GateOutcome::TimedOut;
        }
    };
    let start = Instant::now();
    loop {
        match waitset.wait_and_process_once(|_| CallbackProgression::Continue) {
            Ok(WaitSetRunResult::AllEventsHandled) => {}
            Ok(_) => return GateOutcome::Terminated,
            Err(e) => {
                tracing::warn!("start gate: {e:?}");
                return GateOutcome::TimedOut;
            }
        }
        if swellcast_wire::ipc::termination_requested(node) {
            return GateOutcome::Terminated;
        }
        if cond() {
            tracing::info!("start gate open: {what} after {:?}", start.elapsed());
            return GateOutcome::Opened;
        }
        if start.elapsed() >= timeout {
            tracing::warn!("start gate: {what} not reached after {timeout:?}; starting anyway");
            return GateOutcome::TimedOut;
        }
    }
}
