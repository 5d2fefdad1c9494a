//! Node and port plumbing shared by every service: one prefix per run, topic = pub/sub
//! + event pair, lossless or real-time flow, signal handling installed at start.

use crate::flow::{Flow, STALL_LIMIT};
use crate::topics::{Qos, MAX_LISTENERS, MAX_NOTIFIERS};
use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use std::fmt::Debug;
use std::time::Duration;

/// The iceoryx2 service flavour of the pipeline (inter-process).
pub type Svc = ipc::Service;

/// Environment variable carrying the run's iceoryx2 prefix to child processes.
pub const PREFIX_ENV: &str = "SWELLCAST_PREFIX";
/// Environment variable carrying how often the supervisor has (re)started a service.
pub const GENERATION_ENV: &str = "SWELLCAST_GENERATION";
/// Prefix when none is given: one shared default pipeline per machine.
pub const DEFAULT_PREFIX: &str = "swellcast_";

/// An IPC failure, with the iceoryx2 error text.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    #[error("invalid iceoryx2 prefix {0:?}: {1}")]
    Prefix(String, String),
    #[error("invalid service name {0:?}: {1}")]
    Name(String, String),
    #[error("iceoryx2 {what} failed on {topic}: {err}")]
    Ipc {
        what: &'static str,
        topic: String,
        err: String,
    },
}

fn ipc_err(what: &'static str, topic: &str, err: impl Debug) -> WireError {
    WireError::Ipc {
        what,
        topic: topic.to_string(),
        err: format!("{err:?}"),
    }
}

/// A message type of the wire layout.
///
/// # Safety
/// Implementors must be plain old data for which the all-zero bit pattern is a valid
/// value (numbers and arrays of numbers only): [`Outlet::publish`] zeroes the loaned
/// shared-memory sample in place before the caller fills it.
pub unsafe trait WireMessage: ZeroCopySend + Copy + Debug + 'static {}

// SAFETY: all fields are integers, floats or arrays of them.
unsafe impl WireMessage for crate::AttitudeFrame {}
// SAFETY: as above.
unsafe impl WireMessage for crate::ChannelParams {}
// SAFETY: as above.
unsafe impl WireMessage for crate::DirectChannelParams {}
// SAFETY: as above.
unsafe impl WireMessage for crate::PredictionSet {}
// SAFETY: as above.
unsafe impl WireMessage for crate::PointingSolution {}
// SAFETY: as above.
unsafe impl WireMessage for crate::Heartbeat {}

/// The prefix of this process's run: `$SWELLCAST_PREFIX` or [`DEFAULT_PREFIX`].
pub fn prefix_from_env() -> String {
    std::env::var(PREFIX_ENV).unwrap_or_else(|_| DEFAULT_PREFIX.to_string())
}

/// The generation (restart count) the supervisor gave this process.
pub fn generation_from_env() -> u32 {
    std::env::var(GENERATION_ENV)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

/// iceoryx2 configuration of a run: defaults (no config-file lookup, so a stray
/// `config/iceoryx2.toml` cannot change a run) with the run's prefix on every resource.
pub fn config(prefix: &str) -> Result<Config, WireError> {
    let mut cfg = Config::default();
    cfg.global.prefix = FileName::new(prefix.as_bytes())
        .map_err(|e| WireError::Prefix(prefix.to_string(), format!("{e:?}")))?;
    Ok(cfg)
}

/// A service's node. iceoryx2 records SIGINT/SIGTERM itself (WaitSets then return), but
/// it installs its handlers lazily on the first wait: the zero wait here installs them
/// before any port exists, so an early SIGTERM is recorded instead of killing the
/// process with its shared memory behind.
pub fn service_node(prefix: &str, name: &str) -> Result<Node<Svc>, WireError> {
    let cfg = config(prefix)?;
    let node_name =
        NodeName::new(name).map_err(|e| WireError::Name(name.into(), format!("{e:?}")))?;
    let node = NodeBuilder::new()
        .name(&node_name)
        .config(&cfg)
        .create::<Svc>()
        .map_err(|e| ipc_err("node creation", name, e))?;
    let _ = node.wait(Duration::ZERO);
    Ok(node)
}

/// A node whose owner handles signals itself (the launcher, with `ctrlc`).
pub fn plain_node(prefix: &str, name: &str) -> Result<Node<Svc>, WireError> {
    let cfg = config(prefix)?;
    let node_name =
        NodeName::new(name).map_err(|e| WireError::Name(name.into(), format!("{e:?}")))?;
    NodeBuilder::new()
        .name(&node_name)
        .config(&cfg)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(|e| ipc_err("node creation", name, e))
}

/// True once SIGINT or SIGTERM reached a [`service_node`] process.
pub fn termination_requested(node: &Node<Svc>) -> bool {
    node.wait(Duration::ZERO).is_err()
}

fn service_name(topic: &str) -> Result<ServiceName, WireError> {
    ServiceName::new(topic).map_err(|e| WireError::Name(topic.into(), format!("{e:?}")))
}

/// The pub/sub service of a topic. `flow = None` opens an existing service without
/// asserting its overflow mode (recorders and monitors that join a running pipeline).
fn pubsub<T: WireMessage>(
    node: &Node<Svc>,
    topic: &str,
    qos: &Qos,
    flow: Option<Flow>,
) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, T, ()>, WireError>
{
    let name = service_name(topic)?;
    let builder = node
        .service_builder(&name)
        .publish_subscribe::<T>()
        .subscriber_max_buffer_size(qos.buffer)
        .history_size(qos.history)
        .max_publishers(qos.max_publishers)
        .max_subscribers(qos.max_subscribers)
        .max_nodes(qos.max_nodes);
    match flow {
        Some(f) => builder
            .enable_safe_overflow(f == Flow::Realtime)
            .open_or_create()
            .map_err(|e| ipc_err("open_or_create", topic, e)),
        None => builder.open().map_err(|e| ipc_err("open", topic, e)),
    }
}

fn event(
    node: &Node<Svc>,
    topic: &str,
    qos: &Qos,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<Svc>, WireError> {
    let name = service_name(topic)?;
    node.service_builder(&name)
        .event()
        .max_notifiers(MAX_NOTIFIERS)
        .max_listeners(MAX_LISTENERS)
        .max_nodes(qos.max_nodes)
        .open_or_create()
        .map_err(|e| ipc_err("event open_or_create", topic, e))
}

/// Waits, polling every 5 ms at start-up only, until `publishers()` ≥ 1; after
/// `timeout` it goes on with a warning (the subscriber then connects on its first
/// receive). Stops early on SIGINT/SIGTERM.
fn wait_for_publisher(
    node: &Node<Svc>,
    topic: &str,
    timeout: Duration,
    publishers: impl Fn() -> usize,
) -> Result<(), WireError> {
    let start = std::time::Instant::now();
    while publishers() == 0 {
        if start.elapsed() >= timeout {
            tracing::warn!(topic, "no publisher after {timeout:?}; subscribing anyway");
            return Ok(());
        }
        if node.wait(Duration::from_millis(5)).is_err() {
            return Err(ipc_err(
                "wait for publisher",
                topic,
                "termination requested",
            ));
        }
    }
    Ok(())
}

/// The sending end of a topic: publisher + notifier.
pub struct Outlet<T: WireMessage> {
    topic: String,
    service: iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, T, ()>,
    publisher: Publisher<Svc, T, ()>,
    notifier: Notifier<Svc>,
}

impl<T: WireMessage> Outlet<T> {
    pub fn create(node: &Node<Svc>, topic: &str, qos: &Qos, flow: Flow) -> Result<Self, WireError> {
        let service = pubsub::<T>(node, topic, qos, Some(flow))?;
        let events = event(node, topic, qos)?;
        let mut builder = service.publisher_builder().max_loaned_samples(2);
        if flow == Flow::Lossless {
            let t = topic.to_string();
            builder = builder
                .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
                .set_backpressure_handler(move |info: &BackpressureInfo| {
                    if info.elapsed_time < STALL_LIMIT {
                        BackpressureAction::Retry
                    } else {
                        tracing::warn!(topic = %t, receiver = info.receiver_port_id,
                            "subscriber stalled for {:?}: sample skipped for it", info.elapsed_time);
                        BackpressureAction::DiscardData
                    }
                });
        }
        let publisher = builder
            .create()
            .map_err(|e| ipc_err("publisher", topic, e))?;
        let notifier = events
            .notifier_builder()
            .create()
            .map_err(|e| ipc_err("notifier", topic, e))?;
        Ok(Self {
            topic: topic.to_string(),
            service,
            publisher,
            notifier,
        })
    }

    /// Loans a sample in shared memory, zeroes it, lets `fill` write it in place, sends
    /// it and wakes the subscribers. No copy of the message, no serialisation.
    pub fn publish(&self, fill: impl FnOnce(&mut T)) -> Result<(), WireError> {
        let mut uninit = self
            .publisher
            .loan_uninit()
            .map_err(|e| ipc_err("loan", &self.topic, e))?;
        // SAFETY: `T: WireMessage` guarantees that all-zero bytes are a valid `T`, and
        // the pointer is the loaned payload, valid for one `T`.
        let mut sample = unsafe {
            uninit.payload_mut().as_mut_ptr().write_bytes(0, 1);
            uninit.assume_init()
        };
        fill(sample.payload_mut());
        sample.send().map_err(|e| ipc_err("send", &self.topic, e))?;
        self.notifier
            .notify()
            .map_err(|e| ipc_err("notify", &self.topic, e))?;
        Ok(())
    }

    /// Loans a sample and lets `fill` initialise it in place without zeroing it first:
    /// for the ~34 KB direct parameter block, one pass over shared memory instead of two,
    /// and no copy of the message anywhere else.
    ///
    /// # Safety
    /// `fill` must initialise every byte of the `T` behind the pointer (every field of a
    /// padding-free `T`; the wire types assert their size equals the sum of their fields).
    pub unsafe fn publish_uninit(&self, fill: impl FnOnce(*mut T)) -> Result<(), WireError> {
        let mut uninit = self
            .publisher
            .loan_uninit()
            .map_err(|e| ipc_err("loan", &self.topic, e))?;
        fill(uninit.payload_mut().as_mut_ptr());
        // SAFETY: the caller initialised every byte (this function's contract).
        let sample = unsafe { uninit.assume_init() };
        sample.send().map_err(|e| ipc_err("send", &self.topic, e))?;
        self.notifier
            .notify()
            .map_err(|e| ipc_err("notify", &self.topic, e))?;
        Ok(())
    }

    /// Subscribers currently connected to this topic (all processes).
    pub fn subscriber_count(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }
}

/// The receiving end of a topic: subscriber + listener. Attach it to a WaitSet
/// (`attach_notification` / `attach_deadline`); on wake-up call [`Inlet::drain_events`]
/// and then [`Inlet::receive`] until `None`.
pub struct Inlet<T: WireMessage> {
    topic: String,
    subscriber: Subscriber<Svc, T, ()>,
    listener: Listener<Svc>,
}

impl<T: WireMessage> Inlet<T> {
    /// Opens (or creates) the topic with the run's flow.
    pub fn create(node: &Node<Svc>, topic: &str, qos: &Qos, flow: Flow) -> Result<Self, WireError> {
        Self::build(node, topic, qos, Some(flow))
    }

    /// Joins a topic of a running pipeline (fails if the topic does not exist yet).
    pub fn join(node: &Node<Svc>, topic: &str, qos: &Qos) -> Result<Self, WireError> {
        Self::build(node, topic, qos, None)
    }

    /// Like [`Inlet::create`], but first waits (at most `timeout`) until the topic has a
    /// publisher. A subscriber connects to the publishers that exist when it is created;
    /// one created earlier connects only on its next `receive`, and until then a
    /// lossless publisher with a full buffer drops instead of waiting (iceoryx2 0.10
    /// retries only on connections both sides have opened). Consumers of a lossless run
    /// therefore subscribe after their producer exists.
    pub fn create_connected(
        node: &Node<Svc>,
        topic: &str,
        qos: &Qos,
        flow: Flow,
        timeout: Duration,
    ) -> Result<Self, WireError> {
        let service = pubsub::<T>(node, topic, qos, Some(flow))?;
        wait_for_publisher(node, topic, timeout, || {
            service.dynamic_config().number_of_publishers()
        })?;
        Self::build(node, topic, qos, Some(flow))
    }

    /// [`Inlet::join`] once the topic has a publisher (see [`Inlet::create_connected`]).
    pub fn join_connected(
        node: &Node<Svc>,
        topic: &str,
        qos: &Qos,
        timeout: Duration,
    ) -> Result<Self, WireError> {
        let service = pubsub::<T>(node, topic, qos, None)?;
        wait_for_publisher(node, topic, timeout, || {
            service.dynamic_config().number_of_publishers()
        })?;
        Self::build(node, topic, qos, None)
    }

    fn build(
        node: &Node<Svc>,
        topic: &str,
        qos: &Qos,
        flow: Option<Flow>,
    ) -> Result<Self, WireError> {
        let service = pubsub::<T>(node, topic, qos, flow)?;
        let events = event(node, topic, qos)?;
        let listener = events
            .listener_builder()
            .create()
            .map_err(|e| ipc_err("listener", topic, e))?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(qos.buffer)
            .create()
            .map_err(|e| ipc_err("subscriber", topic, e))?;
        Ok(Self {
            topic: topic.to_string(),
            subscriber,
            listener,
        })
    }

    /// Takes every waiting sample, passing each to `take`, and leaves the listener able
    /// to wake this process for the next one. Returns how many were taken.
    ///
    /// Why not "drain the events once, then receive until empty": iceoryx2 0.10's
    /// listener drain (state NOTIFIED → IDLE, then empty the socket, then the bits) can
    /// swallow the datagram of a notifier that marks the state NOTIFIED again in
    /// between. The listener is then NOTIFIED with an empty socket: every later `notify`
    /// is coalesced (no datagram), the WaitSet never sees the fd readable, and a
    /// subscriber that only drains on its own fd's readiness sleeps forever while its
    /// buffer fills — a lossless publisher then blocks `STALL_LIMIT` per sample (the
    /// ~2 s-per-sample stall of issue 4). Draining again after every non-empty pass
    /// resets that state: a notification racing with a drain belongs to a sample sent
    /// before it, which the following pass receives, so the loop only ends on a drain
    /// that no notifier overlapped.
    pub fn take_all(&self, mut take: impl FnMut(&T)) -> Result<usize, WireError> {
        let mut total = 0;
        loop {
            self.drain_events();
            let mut n = 0;
            while let Some(s) = self.receive()? {
                take(s.payload());
                n += 1;
            }
            if n == 0 {
                return Ok(total);
            }
            total += n;
        }
    }

    /// Consumes pending wake-ups (a WaitSet spins if they are left). Callers that
    /// receive afterwards must follow [`Inlet::take_all`]'s rule: drain again after a
    /// pass that received anything.
    pub fn drain_events(&self) {
        if let Err(e) = self.listener.try_wait(|_| {}) {
            tracing::warn!(topic = %self.topic, "listener: {e:?}");
        }
    }

    /// The next sample, if any.
    pub fn receive(&self) -> Result<Option<Sample<Svc, T, ()>>, WireError> {
        self.subscriber
            .receive()
            .map_err(|e| ipc_err("receive", &self.topic, e))
    }

    /// Samples waiting in the buffer?
    pub fn has_samples(&self) -> bool {
        self.subscriber.has_samples().unwrap_or(false)
    }

    pub fn topic(&self) -> &str {
        &self.topic
    }
}

impl<T: WireMessage> FileDescriptorBased for Inlet<T> {
    fn file_descriptor(&self) -> &FileDescriptor {
        self.listener.file_descriptor()
    }
}

impl<T: WireMessage> SynchronousMultiplexing for Inlet<T> {}

impl<T: WireMessage> Debug for Inlet<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Inlet({})", self.topic)
    }
}

/// An all-zero message (a local buffer, a test value).
pub fn zeroed<T: WireMessage>() -> T {
    // SAFETY: `T: WireMessage` guarantees that all-zero bytes are a valid `T`.
    unsafe { core::mem::zeroed() }
}

/// Watches a topic's connection counts without a port (the start gate).
pub struct TopicWatch<T: WireMessage> {
    service: iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, T, ()>,
}

impl<T: WireMessage> TopicWatch<T> {
    pub fn create(node: &Node<Svc>, topic: &str, qos: &Qos, flow: Flow) -> Result<Self, WireError> {
        Ok(Self {
            service: pubsub::<T>(node, topic, qos, Some(flow))?,
        })
    }
    pub fn subscriber_count(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }
}
