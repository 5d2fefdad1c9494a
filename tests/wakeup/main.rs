//! Regression test of the lost wake-up behind issue 4's lossless stall: a consumer that
//! sleeps on its listener's fd alone (no timer drains) must never miss a sample.
//!
//! iceoryx2 0.10's listener drain can swallow a concurrent notifier's datagram and leave
//! the listener marked NOTIFIED with an empty socket; later notifications are then
//! coalesced and the fd never becomes readable (see `Inlet::take_all`). The race needs a
//! notifier inside the listener's drain, so it is provoked by volume: a producer thread
//! publishing as fast as it can against a consumer that drains after every wake-up.
//! A miss shows as a wait that times out while samples are waiting.

use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use swellcast_tests::{unique_prefix, ShmGuard};
use swellcast_wire::ipc::{plain_node, zeroed, Inlet, Outlet, Svc};
use swellcast_wire::topics::FRAMES_QOS;
use swellcast_wire::{AttitudeFrame, Flow};

const TOPIC: &str = "swellcast/wakeup-test";

/// Runs a producer for `run` and counts the consumer's misses (waits of 300 ms that
/// time out with samples waiting). `fixed`: consume with `Inlet::take_all`; otherwise
/// the old discipline (drain once, receive until empty).
fn misses(run: Duration, fixed: bool) -> (u64, u64, u64) {
    let prefix = unique_prefix("wake");
    let _shm = ShmGuard(prefix.clone());
    let node = plain_node(&prefix, "consumer").expect("node");
    // real-time flow: the producer never blocks, so a miss cannot stall it
    let inlet =
        Inlet::<AttitudeFrame>::create(&node, TOPIC, &FRAMES_QOS, Flow::Realtime).expect("inlet");
    let done = Arc::new(AtomicBool::new(false));
    let producer = {
        let (prefix, done) = (prefix.clone(), done.clone());
        std::thread::spawn(move || {
            let node = plain_node(&prefix, "producer").expect("node");
            let out = Outlet::<AttitudeFrame>::create(&node, TOPIC, &FRAMES_QOS, Flow::Realtime)
                .expect("outlet");
            let start = Instant::now();
            let mut seq = 0u64;
            while start.elapsed() < run {
                out.publish(|f| f.seq = seq).expect("publish");
                seq += 1;
                if seq.is_multiple_of(4) {
                    std::thread::yield_now(); // let the consumer drain mid-burst
                }
            }
            done.store(true, Ordering::SeqCst);
            seq
        })
    };
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .expect("waitset");
    let _g = waitset.attach_notification(&inlet).expect("attach");
    let mut missed = 0u64;
    let mut last: AttitudeFrame = zeroed();
    while !done.load(Ordering::SeqCst) {
        let mut woke = false;
        let r = waitset.wait_and_process_once_with_timeout(
            |_| {
                woke = true;
                CallbackProgression::Continue
            },
            Duration::from_millis(300),
        );
        assert!(matches!(r, Ok(WaitSetRunResult::AllEventsHandled)), "{r:?}");
        // 300 ms without an event while the producer notifies every few µs: missed
        if !woke && !done.load(Ordering::SeqCst) {
            missed += 1;
        }
        if fixed {
            inlet.take_all(|f| last = *f).expect("receive");
        } else {
            inlet.drain_events();
            while let Some(s) = inlet.receive().expect("receive") {
                last = *s.payload();
            }
        }
    }
    let sent = producer.join().expect("producer");
    // the producer has stopped: one more wake-up must bring the rest
    let r = waitset.wait_and_process_once_with_timeout(
        |_| CallbackProgression::Continue,
        Duration::from_millis(300),
    );
    assert!(r.is_ok(), "{r:?}");
    inlet.take_all(|f| last = *f).expect("receive");
    (missed, sent, last.seq)
}

/// With `Inlet::take_all` no wake-up is ever missed and the last sample arrives.
#[test]
fn a_consumer_woken_only_by_its_listener_misses_no_sample() {
    let (missed, sent, last) = misses(Duration::from_secs(2), true);
    assert!(sent > 10_000, "the producer ran: {sent}");
    assert_eq!(
        missed, 0,
        "waits that timed out with samples coming, of {sent}"
    );
    assert_eq!(last, sent - 1, "the last sample was taken");
}

/// The old discipline, for provoking the library race on a loaded machine
/// (`cargo test --release -p swellcast-tests --test wakeup -- --ignored --nocapture`).
/// On the 2-core VM of issue 4 it did not show in 285 000 samples over 10 s, so it is a
/// probe, not a proof.
#[test]
#[ignore]
fn probe_old_discipline() {
    let (m, n, _) = misses(Duration::from_secs(10), false);
    eprintln!("old discipline: {m} missed wake-ups in {n} samples");
}
