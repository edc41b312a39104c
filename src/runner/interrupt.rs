//! A request to stop, by signal. `harness slurm-task` asks Slurm for SIGUSR1 some time before its
//! time limit (`#SBATCH --signal=B:USR1@<lead>`, docs/cluster.md), and Slurm sends SIGTERM at the
//! limit (then SIGKILL once `KillWait` has passed). The handler only records which signal came
//! (the one kind of thing a handler may do safely); the run sees it at its next sample, writes a
//! checkpoint there and ends without publishing, so the next submission resumes it.

use std::sync::atomic::{AtomicI32, Ordering};

/// The signal that asked the process to stop, 0 while none has.
static REQUESTED: AtomicI32 = AtomicI32::new(0);

extern "C" fn on_signal(signal: libc::c_int) {
    REQUESTED.store(signal, Ordering::SeqCst);
}

/// From now on, each of `signals` asks the process to stop instead of ending it.
pub fn install(signals: &[libc::c_int]) -> std::io::Result<()> {
    for &s in signals {
        // SAFETY: the handler is async-signal-safe: it stores to an atomic and returns
        let previous = unsafe { libc::signal(s, on_signal as *const () as libc::sighandler_t) };
        if previous == libc::SIG_ERR {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// The signal that asked the process to stop, if one has.
pub fn requested() -> Option<libc::c_int> {
    match REQUESTED.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// The signal's name as a message says it.
pub fn name(signal: libc::c_int) -> &'static str {
    match signal {
        libc::SIGUSR1 => "SIGUSR1",
        libc::SIGTERM => "SIGTERM",
        libc::SIGINT => "SIGINT",
        _ => "a signal",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_signal_after_install_is_a_request_not_an_end() {
        assert_eq!(requested(), None);
        install(&[libc::SIGUSR1]).unwrap();
        // SAFETY: raising a signal this process handles
        assert_eq!(unsafe { libc::raise(libc::SIGUSR1) }, 0);
        assert_eq!(requested(), Some(libc::SIGUSR1));
        assert_eq!(name(libc::SIGUSR1), "SIGUSR1");
    }
}
