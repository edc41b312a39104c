//! One owner per run: a process simulates a run only while it holds the run's lock, an
//! open-file-description lock (fcntl `F_OFD_SETLK`, Linux 3.15+) on
//! `<out>/<experiment>/.locks/run_id=<id>.lock`.
//!
//! The kernel releases it when the process dies, however it dies, so a killed run's lock never
//! has to be cleared. On NFS (v3 with lockd, v4) the client turns it into a lock the server
//! holds, so it excludes processes on other hosts too: the Slurm tasks of one sweep on many
//! nodes, or a task and a local `harness run`, on one shared output folder. (Lustre needs its
//! `flock` mount option for this, as for any lock.) Unlike `flock(2)`, a lock can be tested
//! without taking it (`F_OFD_GETLK`), so `harness status` never makes a claimer back off.
//!
//! Lock files are never removed: removing one while another process has it open would let a
//! third process lock a new file of the same name while the second still holds the old one.

use std::fs::{File, OpenOptions};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};

/// The folder of an experiment's run locks.
pub const LOCKS: &str = ".locks";

/// A held run lock; dropping it (or the process ending) releases it.
#[derive(Debug)]
pub struct RunLock {
    _file: File,
}

/// The outcome of a claim.
#[derive(Debug)]
pub enum Claim {
    Claimed(RunLock),
    /// Another live process (on any host that shares the folder) holds the run.
    Held,
}

/// The lock file of the run whose folder is `run_dir` (`<exp>/run_id=<id>`).
pub fn path_for(run_dir: &Path) -> PathBuf {
    let name = run_dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    run_dir
        .parent()
        .unwrap_or(Path::new("."))
        .join(LOCKS)
        .join(format!("{name}.lock"))
}

fn whole_file(kind: libc::c_short) -> libc::flock {
    libc::flock {
        l_type: kind,
        l_whence: libc::SEEK_SET as libc::c_short,
        l_start: 0,
        l_len: 0,
        // must be 0 for OFD locks
        l_pid: 0,
    }
}

/// Takes the lock of the run whose folder is `run_dir`, without waiting.
pub fn claim(run_dir: &Path) -> std::io::Result<Claim> {
    let path = path_for(run_dir);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)?;
    let mut fl = whole_file(libc::F_WRLCK as libc::c_short);
    // SAFETY: fcntl on an fd this function owns, with a valid flock struct
    let rc = unsafe { libc::fcntl(file.as_raw_fd(), libc::F_OFD_SETLK, &mut fl) };
    if rc == 0 {
        return Ok(Claim::Claimed(RunLock { _file: file }));
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EAGAIN) | Some(libc::EACCES) => Ok(Claim::Held),
        _ => Err(std::io::Error::new(
            e.kind(),
            format!("cannot lock {}: {e}", path.display()),
        )),
    }
}

/// Whether a live process holds the lock of the run whose folder is `run_dir`. Testing does
/// not take the lock. Any error (no lock file: nobody ever ran it) reads as not held.
pub fn is_held(run_dir: &Path) -> bool {
    let Ok(file) = File::open(path_for(run_dir)) else {
        return false;
    };
    let mut fl = whole_file(libc::F_WRLCK as libc::c_short);
    // SAFETY: as in `claim`; F_OFD_GETLK only fills `fl`
    let rc = unsafe { libc::fcntl(file.as_raw_fd(), libc::F_OFD_GETLK, &mut fl) };
    rc == 0 && fl.l_type != libc::F_UNLCK as libc::c_short
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_claimed_run_is_held_until_its_lock_is_dropped() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("exp").join("run_id=0123456789abcdef");
        assert!(!is_held(&dir), "never claimed");
        let Claim::Claimed(lock) = claim(&dir).unwrap() else {
            panic!("a fresh run is free")
        };
        assert!(is_held(&dir));
        // a second open file description (as a second process has) cannot take it
        assert!(matches!(claim(&dir).unwrap(), Claim::Held));
        // testing it did not take it either
        assert!(is_held(&dir));
        drop(lock);
        assert!(!is_held(&dir));
        assert!(matches!(claim(&dir).unwrap(), Claim::Claimed(_)));
        assert!(
            path_for(&dir).ends_with("exp/.locks/run_id=0123456789abcdef.lock"),
            "{}",
            path_for(&dir).display()
        );
    }
}
