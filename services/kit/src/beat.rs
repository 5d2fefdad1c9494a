//! The heartbeat publisher every service runs: its counters, once per period, on the
//! shared `HEARTBEAT` topic (always overflowing: a slow supervisor never stalls anyone).

use iceoryx2::node::Node;
use std::time::Instant;
use swellcast_wire::ipc::{Outlet, Svc, WireError};
use swellcast_wire::topics::{HEARTBEAT, HEARTBEAT_QOS};
use swellcast_wire::{now_ns, Flow, Heartbeat, Role};

pub struct HeartbeatSender {
    outlet: Outlet<Heartbeat>,
    started: Instant,
    beat: u64,
    role: Role,
    instance: u16,
    generation: u32,
}

impl HeartbeatSender {
    pub fn create(node: &Node<Svc>, role: Role, instance: u16) -> Result<Self, WireError> {
        Ok(Self {
            outlet: Outlet::create(node, HEARTBEAT, &HEARTBEAT_QOS, Flow::Realtime)?,
            started: Instant::now(),
            beat: 0,
            role,
            instance,
            generation: swellcast_wire::ipc::generation_from_env(),
        })
    }

    /// Publishes `counters` with this instance's identity; failures are logged, never
    /// fatal (a heartbeat is not data).
    pub fn send(&mut self, counters: &Heartbeat) {
        let beat = self.beat;
        let uptime = self.started.elapsed().as_nanos() as u64;
        let (role, instance, generation) = (self.role, self.instance, self.generation);
        let r = self.outlet.publish(|h| {
            *h = *counters;
            h.beat = beat;
            h.uptime_ns = uptime;
            h.sent_ns = now_ns();
            h.pid = std::process::id();
            h.role = role as u16;
            h.instance = instance;
            h.generation = generation;
        });
        if let Err(e) = r {
            tracing::warn!("heartbeat: {e}");
        }
        self.beat += 1;
    }
}
