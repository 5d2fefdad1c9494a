//! The family bank's fits off the sample path: a fit begun at sample t is installed at
//! t + [`FIT_DELAY`], whether it ran inline or on a worker thread.
//!
//! Why: a fit is a search of the bank's grid (milliseconds; a cold search of a heading's
//! grid up to ~60 ms on the bench), and run inside the sample that schedules it, it
//! delays that sample's parameters past the pipeline's 50 ms cycle (the predictor then
//! serves a stale forecast). On a worker the estimator's cycle only copies the record;
//! the fit has [`FIT_DELAY`] samples to finish. Why a fixed delay and not "when done":
//! the result is then a pure function of the samples, so `swellcast predict` (inline)
//! and the pipeline (worker) publish bit-identical parameters, and every run is
//! deterministic. If the worker is late, installing waits for it.

use super::likelihood::Fit;
use super::FamilyBank;
use crate::direct::regressors::Regressors;
use crate::direct::{DirectSpec, MAX_REGRESSORS, MAX_SPAN, MAX_STEPS};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;

/// Samples between the start of a fit and its installation (0.5 s at 20 Hz): ~10× the
/// slowest fit measured, so a worker on a loaded machine is not waited for.
pub const FIT_DELAY: u64 = 10;

/// How often a wait for a late worker checks that it is still alive.
const WORKER_CHECK: std::time::Duration = std::time::Duration::from_millis(50);

type Beta = [[f64; MAX_REGRESSORS]; MAX_STEPS];

/// What one fit needs (copied from the estimator at its start) and what it yields.
struct Slot {
    bank: FamilyBank,
    /// The newest samples, newest first, and the regressors' origin.
    record: Vec<f64>,
    len: usize,
    origin: f64,
    clean: usize,
    noise: f64,
    /// A new sea since the last fit: search the whole grid.
    forget: bool,
    /// The job is a rescale of the last fit to this sea variance, not a fit
    /// ([`DeferredBank::begin_rescale`]).
    rescale: Option<f64>,
    /// A job is waiting for the worker.
    job: bool,
    /// Its outcome is ready.
    done: bool,
    ok: bool,
    beta: Box<Beta>,
    /// Expected error variance of the fitted β by horizon (index h, 1-based).
    expected: [f64; MAX_STEPS + 1],
    last: Option<Fit>,
    /// The worker should exit.
    stop: bool,
    /// Tests: the next fit panics (a bug in a fit must not hang the estimator).
    #[cfg(test)]
    panic_next: bool,
}

impl Slot {
    fn run(&mut self) {
        #[cfg(test)]
        if std::mem::take(&mut self.panic_next) {
            panic!("a fit panicked (test)");
        }
        if let Some(var) = self.rescale.take() {
            self.ok = self.bank.rescale(var, self.noise, &mut self.beta);
            self.finish_job();
            return;
        }
        if self.forget {
            self.bank.forget();
        }
        let (record, len) = (&self.record, self.len);
        let lag = |k: usize| if k < len { record[k] } else { 0.0 };
        self.ok = self
            .bank
            .refit_from(lag, self.origin, self.clean, self.noise, &mut self.beta);
        self.finish_job();
    }

    /// The outcome of a job that set `ok` (and β): the expected error variances and the
    /// fit, then done.
    fn finish_job(&mut self) {
        if self.ok {
            for (h, e) in self.expected.iter_mut().enumerate() {
                *e = if h == 0 {
                    f64::NAN
                } else {
                    self.bank.expected_error_var(h)
                };
            }
            self.last = self.bank.last();
        }
        self.done = true;
    }
}

struct Shared {
    slot: Mutex<Slot>,
    /// To the worker: a job (or stop).
    wake: Condvar,
    /// To the estimator: the job is done.
    ready: Condvar,
}

fn lock(m: &Mutex<Slot>) -> MutexGuard<'_, Slot> {
    // A worker that panicked mid-fit leaves a bank in an unknown state; its outcome is
    // not used (`done` stays false, see `finish`).
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

enum Mode {
    Inline(Box<Slot>),
    /// The worker thread died (a fit panicked): no more fits; the other banks serve.
    Dead,
    /// Only inside [`DeferredBank::run_on_worker`], or if it failed and lost the bank
    /// (no fits then).
    Moving,
    Worker {
        shared: Arc<Shared>,
        thread: Option<JoinHandle<()>>,
    },
}

/// A fit (or a rescale) in flight: installed at sample `due`.
#[derive(Clone, Copy)]
struct Pending {
    due: u64,
    rescale: bool,
}

/// What [`DeferredBank::finish`] installed.
pub enum Installed {
    /// A fit's β, its expected error variances and the fit.
    Fit(Option<Fit>),
    /// The same of a rescale ([`DeferredBank::begin_rescale`]).
    Rescaled(Option<Fit>),
    /// The fit failed (flat record, failed projection): β untouched.
    Failed,
}

pub struct DeferredBank {
    window: usize,
    longest: usize,
    regressors: usize,
    mode: Mode,
    pending: Option<Pending>,
    /// A new sea since the last fit began: the next one searches the whole grid.
    forget: bool,
}

impl DeferredBank {
    /// The bank of `spec` ([`FamilyBank::new`]), fitting inline until
    /// [`Self::run_on_worker`].
    pub fn new(spec: &DirectSpec) -> Option<Self> {
        let bank = FamilyBank::new(spec)?;
        let window = bank.window();
        let regressors = bank.regressors();
        let longest = bank.longest_window();
        let capacity = longest.min(MAX_SPAN);
        Some(DeferredBank {
            window,
            longest,
            regressors,
            mode: Mode::Inline(Box::new(Slot {
                bank,
                record: vec![0.0; capacity],
                len: 0,
                origin: 0.0,
                clean: 0,
                noise: 0.0,
                forget: false,
                rescale: None,
                job: false,
                done: false,
                ok: false,
                beta: Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]),
                expected: [f64::NAN; MAX_STEPS + 1],
                last: None,
                stop: false,
                #[cfg(test)]
                panic_next: false,
            })),
            pending: None,
            forget: false,
        })
    }

    /// Moves the fits to a worker thread (the estimator service); the results do not
    /// change. Idempotent. Fails only if the thread cannot be started (the fits then
    /// stay inline).
    pub fn run_on_worker(&mut self) -> std::io::Result<()> {
        let slot = match std::mem::replace(&mut self.mode, Mode::Moving) {
            Mode::Inline(slot) => slot,
            other => {
                self.mode = other;
                return Ok(());
            }
        };
        let shared = Arc::new(Shared {
            slot: Mutex::new(*slot),
            wake: Condvar::new(),
            ready: Condvar::new(),
        });
        let worker = Arc::clone(&shared);
        let spawned = std::thread::Builder::new()
            .name("family-fit".into())
            .spawn(move || {
                let mut slot = lock(&worker.slot);
                loop {
                    while !slot.job && !slot.stop {
                        slot = worker
                            .wake
                            .wait(slot)
                            .unwrap_or_else(PoisonError::into_inner);
                    }
                    if slot.stop {
                        return;
                    }
                    slot.job = false;
                    slot.run();
                    worker.ready.notify_one();
                }
            });
        match spawned {
            Ok(thread) => {
                self.mode = Mode::Worker {
                    shared,
                    thread: Some(thread),
                };
                Ok(())
            }
            Err(e) => {
                let slot = Arc::try_unwrap(shared)
                    .ok()
                    .map(|s| s.slot.into_inner().unwrap_or_else(PoisonError::into_inner));
                if let Some(slot) = slot {
                    self.mode = Mode::Inline(Box::new(slot));
                }
                Err(e)
            }
        }
    }

    /// Samples of clean record the first fit needs.
    pub fn window(&self) -> usize {
        self.window
    }

    /// Samples of record the longest stage fits.
    pub fn longest_window(&self) -> usize {
        self.longest
    }

    /// Regressors of φ's prefix that the bank's β covers.
    pub fn regressors(&self) -> usize {
        self.regressors
    }

    /// A fit in flight.
    pub fn is_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// A new sea: the fit in flight is never installed, and the next fit searches the
    /// whole grid.
    pub fn forget(&mut self) {
        self.pending = None;
        self.forget = true;
    }

    /// Starts a fit of the newest samples of `regs` (`clean` of them of the current sea)
    /// at sample `t`, to be installed at t + [`FIT_DELAY`]. False (nothing started) while
    /// another fit is in flight.
    pub fn begin(&mut self, t: u64, regs: &Regressors, clean: usize, noise: f64) -> bool {
        if self.pending.is_some() {
            return false;
        }
        let forget = self.forget;
        let fill = |slot: &mut Slot| {
            let len = clean.min(slot.record.len());
            for (k, v) in slot.record[..len].iter_mut().enumerate() {
                *v = regs.lag(k);
            }
            slot.len = len;
            slot.origin = regs.origin();
            slot.clean = clean;
            slot.noise = noise;
            slot.forget = forget;
            slot.rescale = None;
            slot.done = false;
            slot.ok = false;
        };
        if !self.start(t, false, fill) {
            return false;
        }
        self.forget = false;
        true
    }

    /// Hands the job `fill` describes to the slot — run at once inline, or woken on the
    /// worker — and makes it pending, due at t + [`FIT_DELAY`]. False if the bank is off.
    fn start(&mut self, t: u64, rescale: bool, fill: impl FnOnce(&mut Slot)) -> bool {
        match &mut self.mode {
            Mode::Inline(slot) => {
                fill(slot);
                slot.run();
            }
            Mode::Moving | Mode::Dead => return false,
            Mode::Worker { shared, .. } => {
                // The worker is idle here: the last fit was installed (or dropped by a new
                // sea and long finished: fits are ≥ 10 s apart), or a dropped fit is
                // finishing, which the lock waits for ([`Self::begin_rescale`]).
                let mut slot = lock(&shared.slot);
                fill(&mut slot);
                slot.job = true;
                drop(slot);
                shared.wake.notify_one();
            }
        }
        self.pending = Some(Pending {
            due: t + FIT_DELAY,
            rescale,
        });
        true
    }

    /// Starts a rescale of the last fit to the sea variance `var` ([`FamilyBank::rescale`])
    /// at sample `t`, installed as a fit is, at t + [`FIT_DELAY`]. The next fit still
    /// searches the whole grid if a new sea was declared. False (nothing started) while
    /// a job is in flight or the bank is off.
    ///
    /// Why through the slot: the bank, and its last fit, live with the worker. A fit
    /// dropped by a new sea may still be running there; the lock then waits for it (a
    /// few milliseconds, once per change), as [`Self::finish`] waits for a late one, so
    /// the rescale is the same inline and on the worker.
    pub fn begin_rescale(&mut self, t: u64, var: f64, noise: f64) -> bool {
        if self.pending.is_some() {
            return false;
        }
        let fill = |slot: &mut Slot| {
            slot.noise = noise;
            slot.rescale = Some(var);
            slot.done = false;
            slot.ok = false;
        };
        self.start(t, true, fill)
    }

    /// At sample `t`: installs the fit in flight if it is due — β into `beta` and the
    /// expected error variances into `expected` — waiting for the worker if it is late.
    /// None when nothing is due.
    pub fn finish(
        &mut self,
        t: u64,
        beta: &mut Beta,
        expected: &mut [f64; MAX_STEPS + 1],
    ) -> Option<Installed> {
        let Pending { due, rescale } = self.pending?;
        if t < due {
            return None;
        }
        self.pending = None;
        let install = |slot: &Slot, beta: &mut Beta, expected: &mut [f64; MAX_STEPS + 1]| {
            if slot.done && slot.ok {
                *beta = *slot.beta;
                *expected = slot.expected;
                if rescale {
                    Installed::Rescaled(slot.last)
                } else {
                    Installed::Fit(slot.last)
                }
            } else {
                Installed::Failed
            }
        };
        let dead = match &mut self.mode {
            Mode::Inline(slot) => return Some(install(slot, beta, expected)),
            Mode::Moving | Mode::Dead => return Some(Installed::Failed),
            Mode::Worker { shared, thread } => {
                let alive =
                    |t: &Option<JoinHandle<()>>| t.as_ref().is_some_and(|t| !t.is_finished());
                let mut slot = lock(&shared.slot);
                // A worker that died never signals: check it is alive while waiting.
                while slot.job && !slot.done && alive(thread) {
                    slot = shared
                        .ready
                        .wait_timeout(slot, WORKER_CHECK)
                        .map(|(g, _)| g)
                        .unwrap_or_else(|e| e.into_inner().0);
                }
                if slot.done {
                    return Some(install(&slot, beta, expected));
                }
                // Not done: a fit that panicked (the lock poisoned, the thread ending).
                !alive(thread) || shared.slot.is_poisoned()
            }
        };
        if dead {
            tracing::error!(
                "direct model: the family bank's worker thread died; its fits are off, \
                 the learnt banks serve"
            );
            self.mode = Mode::Dead;
        }
        Some(Installed::Failed)
    }

    /// The worker thread died (a fit panicked); the bank makes no more fits.
    pub fn is_dead(&self) -> bool {
        matches!(self.mode, Mode::Dead)
    }
}

impl Drop for DeferredBank {
    fn drop(&mut self) {
        if let Mode::Worker { shared, thread } = &mut self.mode {
            lock(&shared.slot).stop = true;
            shared.wake.notify_one();
            if let Some(t) = thread.take() {
                // A worker that panicked has nothing left to clean up.
                let _ = t.join();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::direct::regressors::Layout;
    use crate::direct::tests::Noise;

    /// 60 s of a noisy 9 s swell in the regressors' history.
    fn record(spec: &DirectSpec) -> Regressors {
        let mut regs = Regressors::new(Layout::new(spec));
        let mut noise = Noise(3);
        let (mut x1, mut x2) = (0.0, 0.0);
        let w = std::f64::consts::TAU / 9.0 * spec.dt;
        for _ in 0..1200 {
            let x = 2.0 * 0.995 * w.cos() * x1 - 0.995f64.powi(2) * x2 + 0.05 * noise.normal();
            (x2, x1) = (x1, x);
            regs.push(x + 0.003 * noise.normal());
        }
        regs
    }

    /// A fit is installed at its due sample, not before, and equals the inline one.
    #[test]
    fn a_worker_fit_is_installed_when_due() {
        let spec = DirectSpec::default_for(0.05, false, 1.0);
        let regs = record(&spec);
        let mut inline = DeferredBank::new(&spec).expect("bank");
        let mut worker = DeferredBank::new(&spec).expect("bank");
        worker.run_on_worker().expect("thread");
        let mut out = [
            Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]),
            Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]),
        ];
        let mut expected = [[f64::NAN; MAX_STEPS + 1]; 2];
        for (i, bank) in [&mut inline, &mut worker].into_iter().enumerate() {
            assert!(bank.begin(100, &regs, 1200, 1e-5));
            assert!(!bank.begin(101, &regs, 1200, 1e-5), "one fit in flight");
            for t in 100..100 + FIT_DELAY {
                assert!(bank.finish(t, &mut out[i], &mut expected[i]).is_none());
            }
            let got = bank.finish(100 + FIT_DELAY, &mut out[i], &mut expected[i]);
            assert!(matches!(got, Some(Installed::Fit(Some(_)))));
            assert!(!bank.is_pending());
        }
        assert_eq!(out[0], out[1]);
        assert!(expected[0][20].is_finite() && expected[0][20] == expected[1][20]);
        assert!(out[0][19].iter().any(|b| *b != 0.0));
    }

    /// A rescale of the last fit is installed as a fit is, at its due sample, the same
    /// inline and on the worker, and it changes β; before any fit there is nothing to
    /// rescale and the install reports a failure.
    #[test]
    fn a_rescale_is_installed_when_due_and_the_same_on_a_worker() {
        let spec = DirectSpec::default_for(0.05, false, 1.0);
        let regs = record(&spec);
        let mut inline = DeferredBank::new(&spec).expect("bank");
        let mut worker = DeferredBank::new(&spec).expect("bank");
        worker.run_on_worker().expect("thread");
        let mut fitted = Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]);
        let mut out = [fitted.clone(), fitted.clone()];
        let mut expected = [[f64::NAN; MAX_STEPS + 1]; 2];
        for (i, bank) in [&mut inline, &mut worker].into_iter().enumerate() {
            assert!(
                bank.begin_rescale(0, 1.0, 1e-5),
                "a job with no fit to rescale"
            );
            let got = bank.finish(FIT_DELAY, &mut out[i], &mut expected[i]);
            assert!(matches!(got, Some(Installed::Failed)));
            assert!(bank.begin(100, &regs, 1200, 1e-5));
            assert!(bank
                .finish(100 + FIT_DELAY, &mut out[i], &mut expected[i])
                .is_some());
            fitted.clone_from(&out[i]);
            assert!(bank.begin_rescale(200, 4.0, 1e-5));
            assert!(!bank.begin_rescale(201, 4.0, 1e-5), "one job in flight");
            assert!(bank
                .finish(200 + FIT_DELAY - 1, &mut out[i], &mut expected[i])
                .is_none());
            let got = bank.finish(200 + FIT_DELAY, &mut out[i], &mut expected[i]);
            assert!(matches!(got, Some(Installed::Rescaled(Some(_)))));
            assert_ne!(out[i], fitted, "the rescale changed nothing");
        }
        assert_eq!(out[0], out[1]);
        assert!(expected[0][20].is_finite() && expected[0][20] == expected[1][20]);
    }

    /// A fit that panics on the worker does not hang the estimator: the install reports
    /// a failure, the bank is off from then on, and dropping it does not block.
    #[test]
    fn a_worker_that_dies_turns_the_bank_off() {
        let spec = DirectSpec::default_for(0.05, true, 1.0);
        let regs = record(&spec);
        let mut bank = DeferredBank::new(&spec).expect("bank");
        bank.run_on_worker().expect("thread");
        if let Mode::Worker { shared, .. } = &bank.mode {
            lock(&shared.slot).panic_next = true;
        }
        let mut beta = Box::new([[0.0; MAX_REGRESSORS]; MAX_STEPS]);
        let mut expected = [f64::NAN; MAX_STEPS + 1];
        let mut failed = 0;
        for round in 0..2u64 {
            let t = 100 + 1000 * round;
            if bank.begin(t, &regs, 1200, 1e-5) {
                let got = bank.finish(t + FIT_DELAY, &mut beta, &mut expected);
                failed += usize::from(matches!(got, Some(Installed::Failed)));
            }
        }
        assert!(bank.is_dead(), "the dead worker was not noticed");
        assert!(failed >= 1);
        assert!(!bank.begin(5000, &regs, 1200, 1e-5), "no fits once dead");
        assert!(
            beta.iter().all(|row| row.iter().all(|b| *b == 0.0)),
            "β untouched"
        );
    }
}
