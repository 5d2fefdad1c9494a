//! The service processes of one run: spawn (next to the `swellcast` binary), reap,
//! restart with backoff within a budget, and stop in order.

use super::config::SupervisorConfig;
use crate::error::CliError;
use std::collections::VecDeque;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use swellcast_wire::ipc::{GENERATION_ENV, PREFIX_ENV};
use swellcast_wire::Role;

/// One supervised service instance.
pub struct Service {
    pub role: Role,
    pub instance: u16,
    args: Vec<String>,
    pub child: Option<Child>,
    pub generation: u32,
    started: Instant,
    pub last_beat: Option<Instant>,
    restarts: VecDeque<Instant>,
    next_start: Option<Instant>,
}

impl Service {
    pub fn label(&self) -> String {
        match self.role {
            Role::Estimator => format!("estimator-{}", self.instance),
            r => r.as_str().to_string(),
        }
    }
    pub fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(|c| c.id())
    }
}

pub struct Supervisor {
    pub services: Vec<Service>,
    bin_dir: PathBuf,
    prefix: String,
    policy: SupervisorConfig,
    pub restarts: u64,
}

/// Where the service binaries are: `--bin-dir`, `$SWELLCAST_BIN_DIR`, or the directory
/// of the running `swellcast` executable.
pub fn bin_dir(explicit: Option<&Path>) -> Result<PathBuf, CliError> {
    if let Some(d) = explicit {
        return Ok(d.to_path_buf());
    }
    if let Ok(d) = std::env::var("SWELLCAST_BIN_DIR") {
        return Ok(PathBuf::from(d));
    }
    let exe = std::env::current_exe()
        .map_err(|e| CliError::runtime(format!("cannot locate swellcast: {e}")))?;
    exe.parent()
        .map(Path::to_path_buf)
        .ok_or_else(|| CliError::runtime("swellcast has no parent directory"))
}

impl Supervisor {
    /// Services of a plan, in start order: consumers first, the source last.
    pub fn new(
        plan_path: &Path,
        plan: &swellcast_wire::Plan,
        bin_dir: PathBuf,
        policy: SupervisorConfig,
    ) -> Result<Self, CliError> {
        let plan_arg = plan_path.display().to_string();
        let mut services = Vec::new();
        let mut add = |role: Role, instance: u16, extra: Vec<String>| {
            let mut args = vec!["--plan".to_string(), plan_arg.clone()];
            args.extend(extra);
            services.push(Service {
                role,
                instance,
                args,
                child: None,
                generation: 0,
                started: Instant::now(),
                last_beat: None,
                restarts: VecDeque::new(),
                next_start: None,
            });
        };
        add(Role::Pointing, 0, vec![]);
        add(Role::Predictor, 0, vec![]);
        for c in 0..plan.channels.len() {
            add(
                Role::Estimator,
                c as u16,
                vec!["--channel".into(), c.to_string()],
            );
        }
        add(Role::Ingest, 0, vec![]);
        if matches!(
            plan.source,
            swellcast_wire::plan::SourcePlan::Simulator { .. }
        ) {
            add(Role::Simulator, 0, vec![]);
        }
        let sup = Self {
            services,
            bin_dir,
            prefix: plan.prefix.clone(),
            policy,
            restarts: 0,
        };
        for s in &sup.services {
            let exe = sup.exe(s.role);
            if !exe.is_file() {
                return Err(CliError::runtime(format!(
                    "service binary {} not found (build with `cargo build --release --workspace --bins`, or give --bin-dir)",
                    exe.display()
                )));
            }
        }
        Ok(sup)
    }

    fn exe(&self, role: Role) -> PathBuf {
        self.bin_dir.join(format!("swellcast-{}", role.as_str()))
    }

    fn spawn(&self, s: &mut Service) -> std::io::Result<()> {
        let mut cmd = Command::new(self.exe(s.role));
        cmd.args(&s.args)
            .env(PREFIX_ENV, &self.prefix)
            .env(GENERATION_ENV, s.generation.to_string())
            .stdin(Stdio::null())
            // own process group: a terminal's Ctrl-C reaches only the launcher, which
            // then stops the services in order
            .process_group(0);
        // SAFETY: prctl is async-signal-safe; it only asks the kernel to send SIGTERM to
        // this child if the launcher dies, so no service outlives a killed launcher.
        unsafe {
            cmd.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                Ok(())
            });
        }
        let child = cmd.spawn()?;
        if self.policy.priorities {
            let nice = super::priority::niceness(s.role);
            if let Err(e) = super::priority::apply(child.id(), nice) {
                tracing::warn!(service = %s.label(), nice, "cannot set niceness: {e}; left at the default");
            }
        }
        tracing::info!(service = %s.label(), pid = child.id(), generation = s.generation, "started");
        s.child = Some(child);
        s.started = Instant::now();
        s.last_beat = None;
        Ok(())
    }

    pub fn start_all(&mut self) -> Result<(), CliError> {
        let mut services = std::mem::take(&mut self.services);
        let r = services.iter_mut().try_for_each(|s| {
            self.spawn(s)
                .map_err(|e| CliError::runtime(format!("cannot start {}: {e}", s.label())))
        });
        self.services = services;
        r
    }

    /// A heartbeat of `role`/`instance` from `pid` arrived.
    pub fn beat(&mut self, role: Role, instance: u16, pid: u32) {
        if let Some(s) = self
            .services
            .iter_mut()
            .find(|s| s.role == role && s.instance == instance && s.pid() == Some(pid))
        {
            s.last_beat = Some(Instant::now());
        }
    }

    /// Reaps exited services, kills silent ones, restarts what is due. Errors when a
    /// service exhausted its restart budget.
    pub fn tend(&mut self) -> Result<(), CliError> {
        let now = Instant::now();
        let timeout = Duration::from_millis(self.policy.heartbeat_timeout_ms);
        let window = Duration::from_secs(self.policy.restart_window_s);
        let grace = Duration::from_millis(
            self.policy
                .startup_grace_ms
                .max(self.policy.heartbeat_timeout_ms),
        );
        let mut services = std::mem::take(&mut self.services);
        let mut result = Ok(());
        for s in services.iter_mut() {
            let mut lost = None;
            if let Some(child) = s.child.as_mut() {
                match child.try_wait() {
                    Ok(Some(status)) => lost = Some(format!("exited ({status})")),
                    Ok(None) => {
                        let (since, limit) = match s.last_beat {
                            Some(b) => (b, timeout),
                            None => (s.started, grace),
                        };
                        if now.duration_since(since) > limit {
                            let _ = child.kill();
                            let _ = child.wait();
                            lost = Some(format!("silent for {limit:?}; killed"));
                        }
                    }
                    Err(e) => lost = Some(format!("wait failed: {e}")),
                }
            }
            if let Some(why) = lost {
                s.child = None;
                while s
                    .restarts
                    .front()
                    .is_some_and(|t| now.duration_since(*t) > window)
                {
                    s.restarts.pop_front();
                }
                if s.restarts.len() >= self.policy.max_restarts {
                    tracing::error!(service = %s.label(), "{why}; {} restarts within {window:?}: giving up", s.restarts.len());
                    result = Err(CliError::runtime(format!(
                        "{} keeps failing ({why})",
                        s.label()
                    )));
                    continue;
                }
                let backoff = Duration::from_millis(
                    (self.policy.restart_backoff_ms << s.restarts.len().min(16))
                        .min(self.policy.restart_backoff_max_ms),
                );
                tracing::warn!(service = %s.label(), "{why}; restart in {backoff:?}");
                s.restarts.push_back(now);
                s.next_start = Some(now + backoff);
            }
            if s.child.is_none() && s.next_start.is_some_and(|t| now >= t) {
                s.next_start = None;
                s.generation += 1;
                self.restarts += 1;
                if let Err(e) = self.spawn(s) {
                    tracing::error!(service = %s.label(), "restart failed: {e}");
                    s.next_start =
                        Some(now + Duration::from_millis(self.policy.restart_backoff_max_ms));
                }
            }
        }
        self.services = services;
        result
    }

    /// Stops the services source first (so consumers drain what is in flight), each
    /// group by SIGTERM, then SIGKILL after `grace`.
    pub fn stop_all(&mut self, grace: Duration) {
        let order = [
            Role::Simulator,
            Role::Ingest,
            Role::Estimator,
            Role::Predictor,
            Role::Pointing,
        ];
        for role in order {
            for s in self.services.iter_mut().filter(|s| s.role == role) {
                s.next_start = None;
                if let Some(pid) = s.pid() {
                    // SAFETY: plain kill(2) on our own, not yet reaped child.
                    unsafe {
                        libc::kill(pid as i32, libc::SIGTERM);
                    }
                }
            }
            let deadline = Instant::now() + grace;
            for s in self.services.iter_mut().filter(|s| s.role == role) {
                if let Some(mut child) = s.child.take() {
                    loop {
                        match child.try_wait() {
                            Ok(Some(_)) => break,
                            Ok(None) if Instant::now() < deadline => {
                                // bounded wait for an observable condition (the child's exit)
                                std::thread::sleep(Duration::from_millis(5));
                            }
                            _ => {
                                tracing::warn!(service = %s.label(), "did not stop in {grace:?}: killed");
                                let _ = child.kill();
                                let _ = child.wait();
                                break;
                            }
                        }
                    }
                }
            }
        }
    }
}

/// CPU seconds (user + system) of this process and of its reaped children, from
/// /proc/self/stat (fields 14–17).
pub fn cpu_seconds() -> Option<(f64, f64)> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<f64> = rest
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    // after the ")" : state(3) is not numeric, so index shifts by one
    // SAFETY: sysconf has no preconditions.
    let tick = match unsafe { libc::sysconf(libc::_SC_CLK_TCK) } {
        t if t > 0 => t as f64,
        _ => 100.0,
    };
    let (utime, stime, cutime, cstime) = (f.get(10)?, f.get(11)?, f.get(12)?, f.get(13)?);
    Some(((utime + stime) / tick, (cutime + cstime) / tick))
}
