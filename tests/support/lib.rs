//! Support for the end-to-end tests: find the built binaries, give each test its own
//! iceoryx2 prefix, start `swellcast run` / `record` / `predict`, wait on observable
//! conditions with bounded timeouts, and clean /dev/shm afterwards.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// target/<profile>/, where `cargo build --workspace --bins` put every binary. Tests of
/// this package get no CARGO_BIN_EXE_ for other packages' binaries, so they are found
/// next to the test executable (target/<profile>/deps/..).
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("test executable lives in target/<profile>/deps")
        .to_path_buf();
    for b in [
        "swellcast",
        "swellcast-simulator",
        "swellcast-ingest",
        "swellcast-estimator",
        "swellcast-predictor",
        "swellcast-pointing",
    ] {
        assert!(
            dir.join(b).is_file(),
            "{} is missing: build all binaries first (`cargo build --release --workspace --bins`, same profile as the tests)",
            dir.join(b).display()
        );
    }
    dir
}

pub fn swellcast() -> Command {
    let mut c = Command::new(bin_dir().join("swellcast"));
    c.env("SWELLCAST_BIN_DIR", bin_dir());
    c
}

/// A prefix no other test (or test run) uses.
pub fn unique_prefix(tag: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "t{}{}_{}_",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst),
        tag
    )
}

/// A scratch directory, removed on drop.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(tag: &str) -> Self {
        let d = std::env::temp_dir().join(format!("swellcast-test-{}", unique_prefix(tag)));
        std::fs::create_dir_all(&d).expect("scratch dir");
        Scratch(d)
    }
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::env::var_os("SWELLCAST_KEEP_TEST_DIRS").is_some() {
            eprintln!("kept {}", self.0.display());
            return;
        }
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A deterministic ship-like CSV: pitch, roll and a wrapping yaw at Δt = 0.05 s.
pub fn write_ship_csv(path: &Path, rows: usize, seed: u64, names: [&str; 3]) {
    let mut s = format!("t,{},{},{}\n", names[0], names[1], names[2]);
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut noise = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.02
    };
    for k in 0..rows {
        let t = k as f64 * 0.05;
        let tau = std::f64::consts::TAU;
        let pitch = 1.5 * (t * tau / 7.0).sin() + noise();
        let roll = 4.0 * (t * tau / 6.0 + seed as f64).sin() + noise();
        let yaw = (359.5 + 0.3 * t + 0.4 * (t / 3.0).sin()).rem_euclid(360.0);
        s.push_str(&format!("{:.2},{pitch:.5},{roll:.5},{yaw:.5}\n", t));
    }
    std::fs::write(path, s).expect("write csv");
}

/// The two models, by their `swellcast predict --model` / `[model] kind` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// The config's default (no `[model]` table): must be the same as `swellcast
    /// predict`'s default (no `--model`), the direct model.
    Default,
    Paper,
    /// The default model with carried channels ([`CARRY`]): a roll carried by the pitch
    /// and a yaw by that carried roll.
    Carried,
}

/// The carries of [`Model::Carried`], in `swellcast predict --carry`'s text form.
pub const CARRY: &str = "roll=pitch:0.1,yaw=roll:0.05";

/// A replay config for `csv` (lossless at max speed unless `speed` is a factor).
pub fn write_replay_config(path: &Path, csv: &Path, speed: &str, recorders: usize, model: Model) {
    let (model, carry) = match model {
        Model::Default => ("", String::new()),
        Model::Paper => ("[model]\nkind = \"paper\"\n", String::new()),
        Model::Carried => ("", format!("carry = \"{CARRY}\"\n")),
    };
    let text = format!(
        "horizons = [0.1, 0.5, 1.0]\n{carry}wait_for_recorders = {recorders}\n[source]\nkind = \"csv\"\npath = \"{}\"\nspeed = {speed}\n{model}[supervisor]\nheartbeat_ms = 200\nheartbeat_timeout_ms = 2000\nrestart_backoff_ms = 50\n",
        csv.display()
    );
    std::fs::write(path, text).expect("write config");
}

/// A child process killed (and reaped) on drop.
pub struct Proc {
    pub child: Child,
    pub name: String,
}

impl Proc {
    pub fn spawn(mut cmd: Command, name: &str, log: &Path) -> Self {
        let f = std::fs::File::create(log).expect("log file");
        let child = cmd
            .stdin(Stdio::null())
            .stdout(f.try_clone().expect("log"))
            .stderr(f)
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
        Proc {
            child,
            name: name.to_string(),
        }
    }

    pub fn signal(&self, sig: i32) {
        // SAFETY: kill(2) on our own child, not yet reaped.
        unsafe {
            libc::kill(self.child.id() as i32, sig);
        }
    }

    /// Waits for the exit, at most `timeout`.
    pub fn wait_timeout(&mut self, timeout: Duration) -> ExitStatus {
        let start = Instant::now();
        loop {
            if let Some(s) = self.child.try_wait().expect("try_wait") {
                return s;
            }
            assert!(
                start.elapsed() < timeout,
                "{} did not exit within {timeout:?}",
                self.name
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Polls `cond` (an observable condition) until true, at most `timeout`.
pub fn wait_until(what: &str, timeout: Duration, mut cond: impl FnMut() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(
            start.elapsed() < timeout,
            "timed out after {timeout:?} waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// /dev/shm entries of a prefix.
pub fn shm_entries(prefix: &str) -> Vec<String> {
    std::fs::read_dir("/dev/shm")
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with(prefix))
                .collect()
        })
        .unwrap_or_default()
}

/// Removes a prefix's /dev/shm entries (test teardown).
pub struct ShmGuard(pub String);

impl Drop for ShmGuard {
    fn drop(&mut self) {
        for n in shm_entries(&self.0) {
            let _ = std::fs::remove_file(Path::new("/dev/shm").join(n));
        }
    }
}

/// `swellcast predict` on `csv` with the replay configs' horizons: without `--model`
/// for [`Model::Default`] (so a change of either default shows), else `--model paper`.
pub fn offline_predict(csv: &Path, out: &Path, model: Model) {
    let mut cmd = swellcast();
    cmd.args(["predict", "--horizon", "0.1,0.5,1.0", "--input"])
        .arg(csv)
        .arg("--output")
        .arg(out);
    match model {
        Model::Paper => {
            cmd.args(["--model", "paper"]);
        }
        Model::Carried => {
            cmd.args(["--carry", CARRY]);
        }
        Model::Default => {}
    }
    let s = cmd.status().expect("swellcast predict");
    assert!(s.success(), "swellcast predict failed: {s}");
}

/// Replays `csv` through a pipeline under `prefix` and records it into `out`.
pub fn replay_and_record(scratch: &Scratch, csv: &Path, prefix: &str, out: &Path, model: Model) {
    let cfg = scratch.path(&format!("{prefix}replay.toml"));
    write_replay_config(&cfg, csv, "\"max\"", 1, model);
    let mut rec = swellcast();
    rec.args(["record", "--until-end", "--prefix", prefix, "--output"])
        .arg(out);
    let mut rec = Proc::spawn(rec, "record", &scratch.path(&format!("{prefix}record.log")));
    let mut run = swellcast();
    run.args([
        "run",
        "--exit-at-end",
        "--json",
        "--prefix",
        prefix,
        "--config",
    ])
    .arg(&cfg);
    let mut run = Proc::spawn(run, "run", &scratch.path(&format!("{prefix}run.log")));
    let rs = rec.wait_timeout(Duration::from_secs(60));
    assert!(
        rs.success(),
        "record failed: {rs}; log: {}",
        log(scratch, prefix, "record")
    );
    let s = run.wait_timeout(Duration::from_secs(30));
    assert!(
        s.success(),
        "run failed: {s}; log: {}",
        log(scratch, prefix, "run")
    );
}

pub fn log(scratch: &Scratch, prefix: &str, what: &str) -> String {
    std::fs::read_to_string(scratch.path(&format!("{prefix}{what}.log"))).unwrap_or_default()
}
