//! Pacing of a source (simulator, CSV replay): phase-locked real time × factor, or as
//! fast as the consumers take it.
//!
//! Real time uses a WaitSet interval, which is phase-locked to its start and does not
//! drift by the work time (a `node.wait` loop would). `Max` runs flat out and relies on
//! the lossless flow's back-pressure: `produce` blocks inside `send` while the slowest
//! subscriber's buffer is full.

use iceoryx2::node::Node;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use std::time::{Duration, Instant};
use swellcast_wire::ipc::Svc;
use swellcast_wire::plan::Speed;

/// What a source did on one tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tick {
    /// Published (or skipped) a frame; more will follow.
    More,
    /// The stream has ended (end-of-stream sent); the service idles until stopped.
    Ended,
}

/// Frames between termination checks at maximum speed (each check is a syscall; the
/// heartbeat clock is read every frame).
const MAX_SPEED_CHECK_EVERY: u32 = 64;

/// Runs `produce` at the pace of `speed` (period `dt / factor`) and `beat` every
/// `heartbeat`, until SIGINT/SIGTERM. After [`Tick::Ended`] only heartbeats continue.
pub fn run(
    node: &Node<Svc>,
    speed: Speed,
    dt: f64,
    heartbeat: Duration,
    mut produce: impl FnMut() -> Tick,
    mut beat: impl FnMut(),
) -> Result<(), Box<dyn std::error::Error>> {
    let waitset = WaitSetBuilder::new()
        .create::<Svc>()
        .map_err(|e| format!("WaitSet: {e:?}"))?;
    let beat_guard = waitset
        .attach_interval(heartbeat)
        .map_err(|e| format!("heartbeat interval: {e:?}"))?;
    let mut ended = false;
    match speed {
        Speed::Factor(f) => {
            let period = Duration::from_secs_f64(dt / f);
            let tick_guard = waitset
                .attach_interval(period)
                .map_err(|e| format!("tick interval {period:?}: {e:?}"))?;
            let r = waitset.wait_and_process(|id| {
                if id.has_event_from(&tick_guard) && !ended {
                    ended = produce() == Tick::Ended;
                }
                if id.has_event_from(&beat_guard) {
                    beat();
                }
                CallbackProgression::Continue
            });
            r.map_err(|e| format!("event loop: {e:?}"))?;
        }
        Speed::Max => {
            let mut last_beat = Instant::now();
            let mut n = 0u32;
            loop {
                if ended {
                    match waitset.wait_and_process_once(|_| CallbackProgression::Continue) {
                        Ok(WaitSetRunResult::AllEventsHandled) => beat(),
                        Ok(_) => break,
                        Err(e) => return Err(format!("event loop: {e:?}").into()),
                    }
                    continue;
                }
                ended = produce() == Tick::Ended;
                n += 1;
                if (n.is_multiple_of(MAX_SPEED_CHECK_EVERY) || ended)
                    && swellcast_wire::ipc::termination_requested(node)
                {
                    break;
                }
                // every frame (a vDSO clock read): under back-pressure one frame may take
                // up to STALL_LIMIT, and 64 of them must not silence the heartbeat
                if last_beat.elapsed() >= heartbeat {
                    last_beat = Instant::now();
                    beat();
                }
            }
        }
    }
    beat();
    Ok(())
}
