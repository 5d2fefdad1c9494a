//! CPU priority of the services: the critical path first, the estimators last.
//!
//! Why: a frame's latency is the sum of four wake-ups (source → ingest → predictor →
//! pointing), each of which waits for a CPU. On a 2-core machine the six estimators wake
//! on the same ATTITUDE event as the predictor, and anything else running (builds, other
//! pipelines) competes at the same default niceness, so a wake-up can sit behind whole
//! CFS slices (milliseconds each). The estimators are off the critical path: their
//! parameters through k are needed only when frame k + 1 arrives, one sample period
//! (50 ms at 20 Hz) later. So they run at a higher niceness (always allowed), and the
//! critical path at a lower one (needs CAP_SYS_NICE; without it the service keeps the
//! default and the launcher logs it once per service start — never an error).

use swellcast_wire::Role;

/// Niceness of the critical path (source, ingest, predictor, pointing).
pub const CRITICAL_NICE: i32 = -10;
/// Niceness of the estimators (their output has one sample period of slack).
pub const ESTIMATOR_NICE: i32 = 10;

/// The niceness a service of `role` gets.
pub fn niceness(role: Role) -> i32 {
    match role {
        Role::Estimator => ESTIMATOR_NICE,
        _ => CRITICAL_NICE,
    }
}

/// Sets the niceness of process `pid` (a started service); logs and returns the OS
/// error if the kernel refuses (e.g. a lower niceness without CAP_SYS_NICE).
pub fn apply(pid: u32, nice: i32) -> Result<(), std::io::Error> {
    // SAFETY: setpriority only reads its integer arguments.
    let rc = unsafe { libc::setpriority(libc::PRIO_PROCESS, pid as libc::id_t, nice) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estimators_yield_to_the_critical_path() {
        assert!(niceness(Role::Estimator) > 0);
        for r in [
            Role::Simulator,
            Role::Ingest,
            Role::Predictor,
            Role::Pointing,
        ] {
            assert!(niceness(r) < niceness(Role::Estimator), "{r:?}");
        }
    }

    #[test]
    fn raising_niceness_is_always_allowed() {
        // a child we own: raise its niceness, read it back, and end it
        let mut child = std::process::Command::new("sleep")
            .arg("5")
            .spawn()
            .expect("spawn sleep");
        let pid = child.id();
        apply(pid, 7).expect("raising niceness needs no privilege");
        // SAFETY: getpriority only reads its integer arguments.
        let got = unsafe { libc::getpriority(libc::PRIO_PROCESS, pid as libc::id_t) };
        let _ = child.kill();
        let _ = child.wait();
        assert_eq!(got, 7);
    }
}
