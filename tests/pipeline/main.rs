//! End-to-end tests of the pipeline: real binaries, real iceoryx2, one prefix per test.

use std::time::Duration;
use swellcast_tests::*;
use swellcast_wire::ipc::{plain_node, Inlet};
use swellcast_wire::topics::{HEARTBEAT, HEARTBEAT_QOS, OUTPUT_QOS, PREDICTIONS};
use swellcast_wire::{quality, Flow, Heartbeat, PredictionSet, Role};

const ROWS: usize = 1200; // 60 s at 20 Hz: 40 s of rows after the paper's 20 s warm-up
const DIRECT_ROWS: usize = 2800; // 140 s: every phase of the direct model's start

fn same_bytes(a: &std::path::Path, b: &std::path::Path) {
    let (x, y) = (
        std::fs::read(a).expect("read a"),
        std::fs::read(b).expect("read b"),
    );
    assert!(
        x.len() > 1000,
        "{} is too short to prove anything",
        a.display()
    );
    assert!(
        x == y,
        "{} and {} differ ({} vs {} bytes)",
        a.display(),
        b.display(),
        x.len(),
        y.len()
    );
}

fn replay_twice_equals_offline(model: Model, rows: usize) {
    let s = Scratch::new("replay");
    let csv = s.path("ship.csv");
    write_ship_csv(&csv, rows, 1, ["pitch", "roll", "yaw"]);
    let offline = s.path("offline.csv");
    offline_predict(&csv, &offline, model);
    for run in 0..2 {
        let prefix = unique_prefix("replay");
        let _shm = ShmGuard(prefix.clone());
        let out = s.path(&format!("pipeline{run}.csv"));
        replay_and_record(&s, &csv, &prefix, &out, model);
        same_bytes(&out, &offline);
    }
}

/// The default model (direct, issue 5): 140 s, so the rows cover its hold (~22 s), its
/// warm-up flag (30 s), the short bank alone and the long bank joining (~126 s).
#[test]
fn csv_replay_equals_offline_predict_byte_for_byte_and_twice_is_identical() {
    replay_twice_equals_offline(Model::Default, DIRECT_ROWS);
}

/// Carried channels (a carried roll that carries the yaw): the estimators estimate the
/// residuals and the predictor combines them, byte for byte as `swellcast predict --carry`.
#[test]
fn carried_channels_replay_equals_offline_predict_byte_for_byte() {
    replay_twice_equals_offline(Model::Carried, DIRECT_ROWS);
}

/// A damaged recording: a non-numeric roll field, a row with a field too many, 5 rows
/// missing and 2 s of the roll not finite. Every frame after the damage is predicted: the
/// recording has a row per channel and horizon for every slot of the file's sampling grid
/// to its last row, and the yaw and pitch are predicted right through it. (Until session
/// 25 one skipped row made every later interval irregular and the replay stopped there.)
#[test]
fn a_damaged_replay_keeps_every_frame_after_the_damage() {
    let s = Scratch::new("damaged");
    let clean = s.path("clean.csv");
    write_ship_csv(&clean, DIRECT_ROWS, 4, ["pitch", "roll", "yaw"]);
    let text = std::fs::read_to_string(&clean).expect("read");
    let mut damaged = String::new();
    for (i, line) in text.lines().enumerate() {
        let k = i as i64 - 1; // the data row's index
        let mut f: Vec<String> = line.split(',').map(str::to_string).collect();
        match k {
            1500 => f[2] = "x".into(),
            1800 => f.push("1".into()),
            2000..=2004 => continue,
            2200..=2239 => f[2] = "NaN".into(),
            _ => {}
        }
        damaged.push_str(&f.join(","));
        damaged.push('\n');
    }
    let csv = s.path("ship.csv");
    std::fs::write(&csv, damaged).expect("write");
    let prefix = unique_prefix("damaged");
    let _shm = ShmGuard(prefix.clone());
    let out = s.path("pipeline.csv");
    replay_and_record(&s, &csv, &prefix, &out, Model::Default);
    let rec = std::fs::read_to_string(&out).expect("recording");
    let mut slots = std::collections::BTreeMap::<i64, usize>::new();
    for line in rec.lines().skip(1) {
        let t: f64 = line
            .split(',')
            .next()
            .and_then(|t| t.parse().ok())
            .expect("t");
        *slots.entry((t / 0.05).round() as i64).or_default() += 1;
    }
    let first = *slots.keys().next().expect("rows");
    let last = *slots.keys().last().expect("rows");
    assert_eq!(
        last,
        DIRECT_ROWS as i64 - 1,
        "the recording reaches the file's end"
    );
    // 3 channels × the config's horizons, for every slot from the first predicted one
    let per = slots[&first];
    assert!(per >= 3, "{per} rows per frame");
    for k in first..=last {
        assert_eq!(slots.get(&k), Some(&per), "slot {k}");
    }
    assert!(first < 1500, "predictions start before the damage: {first}");
}

#[test]
fn paper_model_replay_equals_offline_predict_byte_for_byte_and_twice_is_identical() {
    replay_twice_equals_offline(Model::Paper, ROWS);
}

#[test]
fn two_pipelines_with_different_prefixes_and_models_run_side_by_side_without_cross_talk() {
    let s = Scratch::new("pair");
    let (a, b) = (s.path("a.csv"), s.path("b.csv"));
    write_ship_csv(&a, ROWS, 2, ["pitch", "roll", "yaw"]);
    write_ship_csv(&b, DIRECT_ROWS + 40, 3, ["p2", "r2", "heading"]);
    let (oa, ob) = (s.path("oa.csv"), s.path("ob.csv"));
    offline_predict(&a, &oa, Model::Paper);
    offline_predict(&b, &ob, Model::Default);
    let (pa, pb) = (unique_prefix("pairA"), unique_prefix("pairB"));
    let _g = (ShmGuard(pa.clone()), ShmGuard(pb.clone()));
    let (ra, rb) = (s.path("ra.csv"), s.path("rb.csv"));
    std::thread::scope(|sc| {
        let h = sc.spawn(|| replay_and_record(&s, &a, &pa, &ra, Model::Paper));
        replay_and_record(&s, &b, &pb, &rb, Model::Default);
        h.join().expect("pipeline A");
    });
    same_bytes(&ra, &oa);
    same_bytes(&rb, &ob);
}

/// Heartbeats of a running pipeline, as the test sees them.
struct Beats {
    _node: iceoryx2::node::Node<swellcast_wire::ipc::Svc>,
    inlet: Inlet<Heartbeat>,
}

impl Beats {
    fn join(prefix: &str) -> Self {
        let node = plain_node(prefix, "test").expect("node");
        let inlet =
            Inlet::create(&node, HEARTBEAT, &HEARTBEAT_QOS, Flow::Realtime).expect("heartbeats");
        Beats { _node: node, inlet }
    }
    /// The newest heartbeat of `role`/`instance` among those waiting.
    fn latest(&self, role: Role, instance: u16, into: &mut Option<Heartbeat>) {
        while let Ok(Some(h)) = self.inlet.receive() {
            if h.role == role as u16 && h.instance == instance {
                *into = Some(*h);
            }
        }
    }
}

fn realtime_run(s: &Scratch, prefix: &str) -> Proc {
    let csv = s.path("long.csv");
    write_ship_csv(&csv, 20 * 600, 4, ["pitch", "roll", "yaw"]);
    let cfg = s.path("rt.toml");
    // 80 Hz, real-time flow; the roll carried by the pitch and carrying the yaw
    write_replay_config(&cfg, &csv, "4.0", 0, Model::Carried);
    let mut run = swellcast();
    run.args(["run", "--json", "--prefix", prefix, "--config"])
        .arg(&cfg);
    Proc::spawn(run, "run", &s.path("run.log"))
}

/// Channel 1's prediction qualities among the prediction sets waiting (and channel 2's,
/// the yaw that channel 1 carries, with its first horizon's angle).
fn qualities(inlet: &Inlet<PredictionSet>, into: &mut Vec<u32>) {
    let mut yaw = Vec::new();
    qualities_and_yaw(inlet, into, &mut yaw);
}

fn qualities_and_yaw(inlet: &Inlet<PredictionSet>, into: &mut Vec<u32>, yaw: &mut Vec<(u32, f64)>) {
    while let Ok(Some(p)) = inlet.receive() {
        if !p.is_end_of_stream() {
            into.push(p.channels[1].quality);
            yaw.push((p.channels[2].quality, p.channels[2].horizons[0].angle));
        }
    }
}

/// The supervisor restarts a killed estimator, and while the new one warms up (the
/// direct model's first 30 s of stream) the predictor forecasts its channel with the
/// killed one's last settled parameters (flagged stale), never from a warming-up model.
/// The killed estimator's channel (the roll) is carried and carries the yaw: the yaw,
/// whose own estimator runs on, is predicted throughout, never warming up.
#[test]
fn a_killed_estimator_is_restarted_and_its_stream_resumes() {
    let s = Scratch::new("restart");
    let prefix = unique_prefix("restart");
    let _shm = ShmGuard(prefix.clone());
    let mut run = realtime_run(&s, &prefix);
    let beats = Beats::join(&prefix);
    let node = plain_node(&prefix, "test-predictions").expect("node");
    let predictions =
        Inlet::<PredictionSet>::create(&node, PREDICTIONS, &OUTPUT_QOS, Flow::Realtime)
            .expect("predictions");
    let mut est: Option<Heartbeat> = None;
    // past the direct model's 30 s warm-up (600 frames), so its parameters are settled,
    // and the carried channels' (~12 s more for the roll and the yaw it carries: 10 s of
    // their combined errors scored)
    wait_until("estimator 1 settled", Duration::from_secs(40), || {
        beats.latest(Role::Estimator, 1, &mut est);
        est.is_some_and(|h| h.published > 1300)
    });
    let mut before = Vec::new();
    qualities(&predictions, &mut before);
    let first = est.expect("heartbeat");
    // SAFETY: kill(2) of the estimator's pid (a child of the launcher).
    unsafe {
        libc::kill(first.pid as i32, libc::SIGKILL);
    }
    let mut again: Option<Heartbeat> = None;
    let mut during = Vec::new();
    let mut yaw = Vec::new();
    wait_until(
        "a restarted estimator 1 publishing",
        Duration::from_secs(20),
        || {
            qualities_and_yaw(&predictions, &mut during, &mut yaw);
            beats.latest(Role::Estimator, 1, &mut again);
            again.is_some_and(|h| h.pid != first.pid && h.generation >= 1 && h.published > 300)
        },
    );
    assert!(
        yaw.len() > 300,
        "yaw predictions during the restart: {}",
        yaw.len()
    );
    assert!(
        yaw.iter()
            .all(|(q, a)| q & quality::WARMING_UP == 0 && (0.0..360.0).contains(a)),
        "the carried yaw during its carrier's restart: {:?}",
        yaw.iter()
            .find(|(q, a)| q & quality::WARMING_UP != 0 || !(0.0..360.0).contains(a))
    );
    assert!(
        during.iter().all(|q| q & quality::WARMING_UP == 0),
        "channel 1 forecast from a warming-up model after the restart: {} of {}",
        during
            .iter()
            .filter(|q| *q & quality::WARMING_UP != 0)
            .count(),
        during.len()
    );
    assert!(
        during
            .iter()
            .filter(|q| *q & quality::STALE_PARAMS != 0)
            .count()
            > 100,
        "the hand-over is flagged stale: {:?}",
        &during[..during.len().min(20)]
    );
    // the new estimator settles: its own parameters again
    let mut after = Vec::new();
    wait_until(
        "channel 1 on its own parameters again",
        Duration::from_secs(20),
        || {
            qualities(&predictions, &mut after);
            after
                .iter()
                .rev()
                .take(50)
                .filter(|q| *q & quality::STALE_PARAMS == 0)
                .count()
                == 50
        },
    );
    let mut pred: Option<Heartbeat> = None;
    beats.latest(Role::Predictor, 0, &mut pred);
    let mut later: Option<Heartbeat> = None;
    wait_until(
        "predictions continuing after the restart",
        Duration::from_secs(10),
        || {
            beats.latest(Role::Predictor, 0, &mut later);
            later.is_some_and(|l| pred.is_none_or(|p| l.published > p.published + 20))
        },
    );
    run.signal(libc::SIGINT);
    let st = run.wait_timeout(Duration::from_secs(20));
    assert!(st.success(), "run: {st}; log: {}", log(&s, "", "run"));
    let text = std::fs::read_to_string(s.path("run.log")).unwrap_or_default();
    assert!(
        text.contains("\"restarts\":1") || text.contains("\"restarts\": 1"),
        "summary should count one restart: {text}"
    );
}

#[test]
fn sigint_stops_the_pipeline_cleanly_and_leaves_no_shared_memory() {
    let s = Scratch::new("sigint");
    let prefix = unique_prefix("sigint");
    let _shm = ShmGuard(prefix.clone());
    let mut run = realtime_run(&s, &prefix);
    {
        let beats = Beats::join(&prefix);
        let mut p: Option<Heartbeat> = None;
        wait_until(
            "pointing receiving predictions",
            Duration::from_secs(20),
            || {
                beats.latest(Role::Pointing, 0, &mut p);
                p.is_some_and(|h| h.received > 10)
            },
        );
    } // the test's own node and ports are gone before the check
    run.signal(libc::SIGINT);
    let st = run.wait_timeout(Duration::from_secs(20));
    assert_eq!(
        st.code(),
        Some(0),
        "exit status; log: {}",
        log(&s, "", "run")
    );
    let left = shm_entries(&prefix);
    assert!(
        left.is_empty(),
        "stale shared memory after a clean stop: {left:?}"
    );
}
