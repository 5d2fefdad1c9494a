//! `swellcast record`: join a running pipeline (by `--prefix`) and write its predictions
//! in the `swellcast predict` output format — same rows, same order (sample, channel in
//! input order, horizon in given order), same number formatting, same warm-up rule
//! (a channel's rows start once the parameters it was predicted with are past warm-up)
//! — so a replay's recording and `swellcast predict` on the file compare byte for byte.

use crate::error::{CliError, CliResult};
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use swellcast_csv::{PredictionRow, PredictionWriter};
use swellcast_wire::ipc::{plain_node, Inlet, Svc, DEFAULT_PREFIX};
use swellcast_wire::topics::{OUTPUT_QOS, PREDICTIONS};
use swellcast_wire::{quality, PredictionSet};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output file (written to a temporary file and renamed at the end).
    #[arg(long, value_name = "FILE.csv")]
    pub output: PathBuf,
    /// iceoryx2 prefix of the run to join (printed by `swellcast run`).
    #[arg(long, default_value = DEFAULT_PREFIX)]
    pub prefix: String,
    /// Stop when the source signals the end of the stream (a replay).
    #[arg(long)]
    pub until_end: bool,
    /// Stop after this many frames.
    #[arg(long, value_name = "N")]
    pub frames: Option<u64>,
    /// Give up when no pipeline of that prefix appears within this many seconds.
    #[arg(long, value_name = "S", default_value_t = 30.0)]
    pub join_timeout: f64,
}

pub fn run(args: Args) -> CliResult {
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .map_err(|e| CliError::runtime(format!("signal handler: {e}")))?;
    }
    let node = plain_node(&args.prefix, "recorder")
        .map_err(|e| CliError::input(format!("--prefix: {e}")))?;
    let inlet = join(&node, &args, &stop)?;
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(|e| CliError::runtime(format!("WaitSet: {e:?}")))?;
    let _g = waitset
        .attach_notification(&inlet)
        .map_err(|e| CliError::runtime(format!("{e:?}")))?;
    // bounds how late Ctrl-C is noticed
    let _tick = waitset
        .attach_interval(Duration::from_millis(200))
        .map_err(|e| CliError::runtime(format!("{e:?}")))?;
    let mut out = PredictionWriter::create(&args.output)
        .map_err(|e| CliError::runtime(format!("{}: cannot create: {e}", args.output.display())))?;
    let write_err = |e: std::io::Error| {
        CliError::runtime(format!("{}: write failed: {e}", args.output.display()))
    };
    let mut frames = 0u64;
    let mut done = false;
    while !done && !stop.load(Ordering::SeqCst) {
        match waitset.wait_and_process_once(|_| CallbackProgression::Continue) {
            Ok(WaitSetRunResult::AllEventsHandled) => {}
            Ok(_) => break,
            Err(e) => return Err(CliError::runtime(format!("event loop: {e:?}"))),
        }
        // on every wake-up, the tick included; `take_all` re-drains (lost wake-ups)
        let mut failed = None;
        inlet
            .take_all(|p: &PredictionSet| {
                if done || failed.is_some() {
                    return; // after the end: the rest is not ours
                }
                if p.is_end_of_stream() {
                    done = args.until_end;
                    return;
                }
                if let Err(e) = write_set(p, &mut out) {
                    failed = Some(e);
                    return;
                }
                frames += 1;
                done = args.frames.is_some_and(|n| frames >= n);
            })
            .map_err(|e| CliError::runtime(e.to_string()))?;
        if let Some(e) = failed {
            return Err(write_err(e));
        }
    }
    out.finish().map_err(write_err)?;
    eprintln!(
        "swellcast record: {frames} frames written to {}",
        args.output.display()
    );
    Ok(())
}

/// Rows of one prediction set, in `swellcast predict`'s order and warm-up rule.
fn write_set(p: &PredictionSet, out: &mut PredictionWriter) -> std::io::Result<()> {
    let hn = (p.horizon_count as usize).min(swellcast_wire::MAX_HORIZONS);
    for c in 0..(p.channel_count as usize).min(swellcast_wire::MAX_CHANNELS) {
        let ch = &p.channels[c];
        if ch.quality & quality::WARMING_UP != 0 {
            continue;
        }
        let name = p.name(c);
        for h in &ch.horizons[..hn] {
            out.write(&PredictionRow {
                t: p.sample_time,
                channel: name,
                horizon: h.horizon_s,
                angle: h.angle,
                rate: h.rate,
                accel: h.accel,
                lo95: h.lo95,
                hi95: h.hi95,
                lo50: h.lo50,
                hi50: h.hi50,
                reliable_s: ch.reliable_s,
            })?;
        }
    }
    Ok(())
}

/// Opens the run's predictions, waiting (bounded) for the pipeline to create them.
fn join(
    node: &iceoryx2::node::Node<Svc>,
    args: &Args,
    stop: &AtomicBool,
) -> Result<Inlet<PredictionSet>, CliError> {
    let start = Instant::now();
    loop {
        match Inlet::<PredictionSet>::join_connected(
            node,
            PREDICTIONS,
            &OUTPUT_QOS,
            Duration::from_secs_f64(args.join_timeout),
        ) {
            Ok(i) => return Ok(i),
            Err(e) => {
                if start.elapsed().as_secs_f64() > args.join_timeout || stop.load(Ordering::SeqCst)
                {
                    return Err(CliError::runtime(format!(
                        "no pipeline with prefix `{}` within {} s: {e}",
                        args.prefix, args.join_timeout
                    )));
                }
                // the service does not exist yet: bounded retry until it appears
                let _ = node.wait(Duration::from_millis(20));
            }
        }
    }
}
