//! `swellcast run`: start the shared-memory pipeline (simulator or CSV replay →
//! ingest → one estimator per channel → predictor → pointing), supervise it, print a
//! live status line per second, stop everything in order on Ctrl-C / SIGTERM.

mod config;
mod monitor;
mod priority;
mod supervisor;

use crate::error::{emit, CliError, CliResult};
use iceoryx2::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use swellcast_wire::ipc::{plain_node, Inlet, Svc};
use swellcast_wire::topics::{HEARTBEAT, HEARTBEAT_QOS, OUTPUT_QOS, PREDICTIONS};
use swellcast_wire::{Flow, Heartbeat, PredictionSet, Role};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Pipeline configuration (TOML; see launch/config/*.toml and docs/pipeline.md).
    /// Default: the embedded simulator (moderate sea, six channels, horizons 0.1–1.0 s).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Stop after this many seconds (default: run until Ctrl-C / SIGTERM).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// iceoryx2 prefix of this run (default: a fresh one, printed at start). `swellcast
    /// record --prefix` joins it.
    #[arg(long)]
    pub prefix: Option<String>,
    /// Directory of the service binaries (default: $SWELLCAST_BIN_DIR, else next to
    /// this executable).
    #[arg(long, value_name = "DIR")]
    pub bin_dir: Option<PathBuf>,
    /// Status lines (and the final summary) as JSON objects, one per line.
    #[arg(long)]
    pub json: bool,
    /// Stop once the source has ended and the predictions are through (replays).
    #[arg(long)]
    pub exit_at_end: bool,
}

pub fn run(args: Args) -> CliResult {
    let (cfg, base) = match &args.config {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::input(format!("{}: {e}", p.display())))?;
            let base = p.parent().map(PathBuf::from).unwrap_or_default();
            (
                config::RunConfig::parse(&text, &p.display().to_string())?,
                base,
            )
        }
        None => (
            config::RunConfig::parse(config::DEFAULT_CONFIG, "embedded default")?,
            PathBuf::from("."),
        ),
    };
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(CliError::input(format!(
                "--duration: {d} is not a positive number of seconds"
            )));
        }
    }
    let prefix = args.prefix.clone().unwrap_or_else(|| {
        format!(
            "sc{}_{}_",
            std::process::id(),
            swellcast_wire::now_ns() % 1_000_000
        )
    });
    if !prefix
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.')
    {
        return Err(CliError::input(format!(
            "--prefix: `{prefix}` may only contain letters, digits, _ - ."
        )));
    }
    let plan = config::resolve(&cfg, &base, &prefix)?;
    let bin_dir = supervisor::bin_dir(args.bin_dir.as_deref())?;
    let run_dir = std::env::temp_dir().join(format!("swellcast-run-{prefix}"));
    std::fs::create_dir_all(&run_dir)
        .map_err(|e| CliError::runtime(format!("{}: {e}", run_dir.display())))?;
    let plan_path = run_dir.join("plan.json");
    plan.save(&plan_path)
        .map_err(|e| CliError::runtime(format!("{}: {e}", plan_path.display())))?;
    let mut sup = supervisor::Supervisor::new(&plan_path, &plan, bin_dir, cfg.supervisor.clone())?;

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .map_err(|e| CliError::runtime(format!("signal handler: {e}")))?;
    }
    let result = supervise(&args, &plan, &mut sup, &stop);
    sup.stop_all(Duration::from_secs(3));
    let _ = std::fs::remove_dir_all(&run_dir);
    let cleaned = cleanup_dead_nodes(&prefix);
    let removed = remove_global_mgmt(&prefix);
    tracing::info!(cleaned, removed, "pipeline stopped");
    result
}

fn supervise(
    args: &Args,
    plan: &swellcast_wire::Plan,
    sup: &mut supervisor::Supervisor,
    stop: &AtomicBool,
) -> CliResult {
    // Children reaped before this process started the services count in its children's
    // CPU too: `launch/swellcast` runs `cargo build` and then execs this binary in the
    // same process, and a rebuild's ~30 s of compiling showed as the services' CPU.
    let cpu_before = supervisor::cpu_seconds();
    let node =
        plain_node(&plan.prefix, "launcher").map_err(|e| CliError::runtime(e.to_string()))?;
    // The monitor joins before any service starts; the start gate counts it.
    let beats = Inlet::<Heartbeat>::create(&node, HEARTBEAT, &HEARTBEAT_QOS, Flow::Realtime)
        .map_err(|e| CliError::runtime(e.to_string()))?;
    let preds = Inlet::<PredictionSet>::create(&node, PREDICTIONS, &OUTPUT_QOS, plan.flow)
        .map_err(|e| CliError::runtime(e.to_string()))?;
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(|e| CliError::runtime(format!("WaitSet: {e:?}")))?;
    let _b = waitset
        .attach_notification(&beats)
        .map_err(|e| CliError::runtime(format!("{e:?}")))?;
    let _p = waitset
        .attach_notification(&preds)
        .map_err(|e| CliError::runtime(format!("{e:?}")))?;
    // the tick bounds how late a signal, an exit or a missed heartbeat is noticed
    // (250 ms: well inside the restart backoff and the heartbeat timeout)
    let _tick = waitset
        .attach_interval(Duration::from_millis(250))
        .map_err(|e| CliError::runtime(format!("{e:?}")))?;
    eprintln!(
        "swellcast run: prefix {} ({} channels, flow {:?}); Ctrl-C stops",
        plan.prefix,
        plan.channels.len(),
        plan.flow
    );
    sup.start_all()?;
    let started = Instant::now();
    let mut last_line = Instant::now();
    let mut mon = monitor::Monitor::default();
    let mut outcome: CliResult = Ok(());
    let mut end_seen: Option<Instant> = None;
    loop {
        let r = waitset.wait_and_process_once(|_| CallbackProgression::Continue);
        if let Err(e) = r {
            outcome = Err(CliError::runtime(format!("launcher event loop: {e:?}")));
            break;
        }
        // every wake-up, the tick included; `take_all` re-drains (lost wake-ups)
        let taken = beats.take_all(|h| {
            if let Some(role) = Role::from_wire(h.role) {
                sup.beat(role, h.instance, h.pid);
            }
            mon.on_heartbeat(h);
        });
        let taken = taken.and_then(|_| preds.take_all(|p| mon.on_prediction(p)));
        if let Err(e) = taken {
            tracing::warn!("launcher: {e}");
        }
        if stop.load(Ordering::SeqCst) {
            break;
        }
        if let Err(e) = sup.tend() {
            outcome = Err(e);
            break;
        }
        if args
            .duration
            .is_some_and(|d| started.elapsed().as_secs_f64() >= d)
        {
            break;
        }
        if args.exit_at_end && mon.end_of_stream {
            // let the pointing service take the last sets before stopping
            let t = *end_seen.get_or_insert_with(Instant::now);
            if t.elapsed() >= Duration::from_millis(300) {
                break;
            }
        }
        if last_line.elapsed() >= Duration::from_secs(1) {
            let el = last_line.elapsed().as_secs_f64();
            last_line = Instant::now();
            let s = mon.status(started.elapsed().as_secs_f64(), el, sup.restarts);
            print_status(&s, args.json);
        }
    }
    // the final figures: stop the services, then read their last heartbeats
    let wall = started.elapsed().as_secs_f64();
    sup.stop_all(Duration::from_secs(3));
    while let Ok(Some(h)) = beats.receive() {
        mon.on_heartbeat(&h);
    }
    while let Ok(Some(p)) = preds.receive() {
        mon.on_prediction(&p);
    }
    let s = mon.status(wall, 0.0, sup.restarts);
    let cpu = supervisor::cpu_seconds()
        .zip(cpu_before)
        .map(|(now, before)| (now.0 - before.0, now.1 - before.1));
    let summary = serde_json::json!({
        "summary": true,
        "wall_s": wall,
        "frames": s.frames,
        "latency_p50_us": s.latency_p50_us,
        "latency_p99_us": s.latency_p99_us,
        "latency_max_us": s.latency_max_us,
        "latency_samples": s.latency_samples,
        "cpu_services_s": cpu.map(|c| c.1),
        "cpu_launcher_s": cpu.map(|c| c.0),
        "cpu_services_percent_of_one_core": cpu.map(|c| 100.0 * c.1 / wall),
        "restarts": sup.restarts,
        "stale": s.stale,
    });
    if args.json {
        if let Err(e) = emit(&format!("{summary}\n")) {
            tracing::warn!("summary: {e}");
        }
    } else {
        let latency = if s.latency_samples > 0 {
            format!(
                "end-to-end latency p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs ({} samples)",
                s.latency_p50_us, s.latency_p99_us, s.latency_max_us, s.latency_samples
            )
        } else {
            "no end-to-end latency measured (the pointing measures from 5 s into the stream)"
                .to_string()
        };
        eprintln!(
            "swellcast run: {} frames in {:.1} s; {latency}; services CPU {:.2} s ({:.2} % of one core); restarts {}",
            s.frames,
            wall,
            cpu.map(|c| c.1).unwrap_or(f64::NAN),
            cpu.map(|c| 100.0 * c.1 / wall).unwrap_or(f64::NAN),
            sup.restarts
        );
    }
    outcome
}

/// A status line on stdout. A closed stdout does not stop the pipeline (`emit` ignores
/// a reader that has gone; other write errors are logged).
fn print_status(s: &monitor::Status, json: bool) {
    let line = if json {
        match serde_json::to_string(s) {
            Ok(j) => j,
            Err(e) => {
                tracing::warn!("status: {e}");
                return;
            }
        }
    } else {
        s.line()
    };
    if let Err(e) = emit(&format!("{line}\n")) {
        tracing::warn!("status: {e}");
    }
}

/// Removes what dead processes of this run left in shared memory.
fn cleanup_dead_nodes(prefix: &str) -> usize {
    let Ok(cfg) = swellcast_wire::ipc::config(prefix) else {
        return 0;
    };
    let mut dead = Vec::new();
    let _ = iceoryx2::node::Node::<Svc>::list(&cfg, |state| {
        if let NodeState::Dead(d) = state {
            dead.push(d);
        }
        CallbackProgression::Continue
    });
    let n = dead.len();
    for d in dead {
        let _ = d.try_remove_stale_resources();
    }
    n
}

/// iceoryx2 0.10 leaves one 16-byte `<prefix>…global_mgmt` file per prefix after its
/// last node is gone. The prefix belongs to this run alone, so once no node of it is
/// alive the file is removed: a clean stop leaves nothing in /dev/shm.
fn remove_global_mgmt(prefix: &str) -> usize {
    let Ok(cfg) = swellcast_wire::ipc::config(prefix) else {
        return 0;
    };
    let mut alive = 0usize;
    let listed = iceoryx2::node::Node::<Svc>::list(&cfg, |state| {
        if !matches!(state, NodeState::Dead(_)) {
            alive += 1;
        }
        CallbackProgression::Continue
    });
    if listed.is_err() || alive > 0 {
        tracing::info!(
            alive,
            "nodes of this run still present: /dev/shm left as it is"
        );
        return 0;
    }
    let Ok(dir) = std::fs::read_dir("/dev/shm") else {
        return 0;
    };
    let mut removed = 0;
    for entry in dir.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with(prefix) && name.ends_with(".global_mgmt") {
            match std::fs::remove_file(entry.path()) {
                Ok(()) => removed += 1,
                Err(e) => tracing::warn!("cannot remove /dev/shm/{name}: {e}"),
            }
        }
    }
    removed
}
