//! Records of runs: Parquet tables (table.rs) with documented schemas (schemas.rs), run.json
//! provenance, and atomic publication: a file appears under its final name only when complete,
//! and a run's folder holds its records only once all of them are complete (`publish_dir`).

pub mod checkpoint;
pub mod frames;
pub mod lock;
pub mod provenance;
pub mod rows;
pub mod run_json;
pub mod schemas;
pub mod status;
pub mod table;
pub mod vtk;

pub use run_json::{RunRecord, Running, Summary};
pub use status::{RunState, RunStatus};

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Suffix of files being written. No `*.parquet` or `*.json` glob matches it.
pub const PARTIAL: &str = ".partial";

/// The environment variable that names a stage of publication at which the process kills itself
/// (SIGKILL), for the tests that check what a run killed at that moment leaves: `write:<file>`
/// (the file written and synced under its temporary name, not renamed), `written:<file>` (just
/// renamed into place), `prepared` (the run's folder holds running.json and its staging folder
/// is empty), `swapped` (the records swapped in, the old folder not yet removed), and a drying
/// run's `checkpoint:<k>` / `checkpoint-torn:<k>` (checkpoint::write). Unset, it costs
/// one lookup per published file.
pub const KILL_AT: &str = "CELLSPH_KILL_AT";

/// Kills this process if `KILL_AT` names `stage` (a test-only hook: nothing sets it in use).
pub fn kill_point(stage: &str) {
    if std::env::var_os(KILL_AT).is_some_and(|v| v == stage) {
        // SAFETY: kill(2) on our own pid; SIGKILL ends the process here, as a kill from outside would
        unsafe {
            libc::kill(libc::getpid(), libc::SIGKILL);
        }
    }
}

/// Writes `path` through a temporary sibling `<name>.<pid>.partial`, synced, then renamed into
/// place, so a reader sees either nothing or the whole file. The pid keeps two processes that
/// publish the same file (two `harness run` on one experiment writing its plan) off each other's
/// temporary file; the last rename wins, whole.
pub fn publish(
    path: &Path,
    write: impl FnOnce(&mut File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other("no file name"))?
        .to_string_lossy();
    let tmp = dir.join(format!("{name}.{}{PARTIAL}", std::process::id()));
    let result = (|| {
        let mut f = File::create(&tmp)?;
        write(&mut f)?;
        f.flush()?;
        f.sync_all()?;
        kill_point(&format!("write:{name}"));
        std::fs::rename(&tmp, path)?;
        kill_point(&format!("written:{name}"));
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes JSON atomically.
pub fn publish_json(path: &Path, value: &serde_json::Value) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    publish(path, |f| {
        f.write_all(text.as_bytes())
            .and_then(|_| f.write_all(b"\n"))
    })
}

/// `<out>/<experiment>`.
pub fn experiment_dir(out: &Path, experiment: &str) -> PathBuf {
    out.join(experiment)
}

/// `<out>/<experiment>/run_id=<id>` (hive-style, so scans can read the id from the path).
pub fn run_dir(out: &Path, experiment: &str, id: &str) -> PathBuf {
    experiment_dir(out, experiment).join(format!("run_id={id}"))
}

/// `<out>/<experiment>/.run_id=<id>.<pid>.partial`: where a run's records are written before
/// `publish_dir` swaps them in. The leading dot keeps it out of every `run_id=*` scan.
pub fn staging_dir(out: &Path, experiment: &str, id: &str) -> PathBuf {
    experiment_dir(out, experiment).join(format!(".run_id={id}.{}{PARTIAL}", std::process::id()))
}

/// A finished run's record, written last (its presence says the run is over).
pub const RUN_JSON: &str = "run.json";
/// Marker of a run in progress: the only file of the run's folder until its records replace it.
pub const RUNNING: &str = "running.json";

/// Reads a run's state from its folder: its run.json if there is one (an unreadable one is
/// `Unreadable`), else whether a live process holds its lock (`lock.rs`, any host), else whether
/// the process in its running.json is alive on this host (a binary from before the locks).
pub fn run_state(dir: &Path) -> RunState {
    let record = dir.join(RUN_JSON);
    if record.exists() {
        return match run_json::read::<RunRecord>(&record) {
            Ok(r) => RunState::Ended(r.status, r.reason),
            Err(e) => RunState::Unreadable(e),
        };
    }
    let running = run_json::read::<Running>(&dir.join(RUNNING)).ok();
    if lock::is_held(dir) {
        return RunState::Running(running.map_or(0, |r| r.pid));
    }
    let Some(running) = running else {
        // no marker, or one cut short by a kill: nobody is running it
        return if dir.join(RUNNING).exists() {
            RunState::Interrupted
        } else {
            RunState::Pending
        };
    };
    // the process that wrote it, if it still runs on this host (not a later one with its pid)
    let alive = running.host == provenance::host()
        && running.pid != 0
        && running.pid != std::process::id()
        && running.pid_start.is_some()
        && provenance::process_start(running.pid) == running.pid_start;
    if alive {
        RunState::Running(running.pid)
    } else {
        RunState::Interrupted
    }
}

/// Removes what earlier, killed attempts of run `id` left in staging (any pid).
pub fn clear_staging(out: &Path, experiment: &str, id: &str) -> std::io::Result<()> {
    let dir = experiment_dir(out, experiment);
    let prefix = format!(".run_id={id}.");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        if e.file_name().to_string_lossy().starts_with(&prefix) {
            std::fs::remove_dir_all(e.path())?;
        }
    }
    Ok(())
}

/// Removes the staging folders (`.run_id=<id>.<pid>.partial`, and their `.old` of a fallback
/// swap) of processes of this host that are gone: what a run killed after its swap (or a
/// killed attempt no later attempt of its run cleared) left behind. Another live process's
/// staging is left alone.
pub fn clear_dead_staging(out: &Path, experiment: &str) -> std::io::Result<()> {
    clear_dead_staging_in(&experiment_dir(out, experiment), ".run_id=")
}

/// Removes from `dir` the folders `<prefix><id>.<pid>.partial` (and their `.old`), `id` a run
/// id, whose process `pid` is gone from this host: the staging of runs and of exports.
pub fn clear_dead_staging_in(dir: &Path, prefix: &str) -> std::io::Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        // and the `.old` of a `publish_dir` that could not exchange
        let staged = name.strip_suffix(".old").unwrap_or(&name);
        let Some(rest) = staged
            .strip_prefix(prefix)
            .and_then(|r| r.strip_suffix(PARTIAL))
        else {
            continue;
        };
        let Some((id, pid)) = rest.split_once('.') else {
            continue;
        };
        // a staging folder whose run's lock a live process holds (on any host) is in use
        if let Ok(pid) = pid.parse::<u32>()
            && is_run_id(id)
            && pid != std::process::id()
            && provenance::process_start(pid).is_none()
            && !lock::is_held(&dir.join(format!("run_id={id}")))
        {
            std::fs::remove_dir_all(e.path())?;
        }
    }
    Ok(())
}

/// Whether `id` is a run id: 16 lower-case hex digits (what `manifest::id::run_id` makes), so it
/// can name a folder without leaving the one it is joined to.
pub fn is_run_id(id: &str) -> bool {
    id.len() == 16
        && id
            .bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

/// How `publish_dir` put the folder in place.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Swap {
    /// One `renameat2(RENAME_EXCHANGE)`: at every instant `dir` is the old folder or the new one.
    Exchanged,
    /// The file system cannot exchange (NFS, non-Linux): the old folder is renamed away, then the
    /// new one renamed in. `dir` is briefly absent, but never holds part of the new records.
    Renamed,
}

/// Replaces the folder `dir` with the complete folder `staged` (same file system), then removes
/// the old folder. A reader of `dir` sees the old folder or the whole new one, never a mix: a run
/// killed while it publishes leaves either its in-progress folder or its finished one. Once the
/// new folder is in place the call succeeds: removing the old one and syncing the parent are
/// best effort (a leftover old folder is hidden, and the run's next attempt clears it).
pub fn publish_dir(staged: &Path, dir: &Path) -> std::io::Result<Swap> {
    sync_dir(staged)?;
    let swap = match exchange(staged, dir) {
        Ok(()) => {
            kill_point("swapped");
            // `staged` now holds the old folder
            let _ = std::fs::remove_dir_all(staged);
            Swap::Exchanged
        }
        // no exchange on this file system, or no old folder to exchange with
        Err(e)
            if exchange_unsupported(&e)
                || (e.kind() == std::io::ErrorKind::NotFound && staged.exists()) =>
        {
            rename_over(staged, dir)?;
            kill_point("swapped");
            Swap::Renamed
        }
        Err(e) => return Err(e),
    };
    if let Some(parent) = dir.parent() {
        let _ = sync_dir(parent);
    }
    Ok(swap)
}

/// The fallback of `publish_dir`: the old folder (if any) renamed away, the new one renamed in.
fn rename_over(staged: &Path, dir: &Path) -> std::io::Result<()> {
    let old = PathBuf::from(format!("{}.old", staged.display()));
    match std::fs::rename(dir, &old) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    std::fs::rename(staged, dir)?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

/// Makes a folder's entries (its renames) durable.
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    File::open(dir)?.sync_all()
}

#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| CString::new(p.as_os_str().as_bytes()).map_err(std::io::Error::other);
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: both are valid NUL-terminated paths that outlive the call.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::ErrorKind::Unsupported.into())
}

/// EINVAL (the file system has no exchange), ENOSYS (the kernel has no renameat2), ENOTSUP.
fn exchange_unsupported(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::Unsupported
        || matches!(
            e.raw_os_error(),
            Some(libc::EINVAL | libc::ENOSYS | libc::EOPNOTSUPP)
        )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

    fn names(dir: &Path) -> Option<BTreeSet<String>> {
        let entries = std::fs::read_dir(dir).ok()?;
        Some(
            entries
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect(),
        )
    }

    fn set(v: &[&str]) -> BTreeSet<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    /// A reader listing a run's folder while it is published sees the in-progress folder or all
    /// of the records, never a part of them (the old per-file publication let a reader see
    /// `frames.parquet` before `run.json`). Each of many runs gets a folder of its own, as in
    /// use: a reader still listing an in-progress folder that the swap removed may see less of
    /// it (down to nothing), never a record.
    fn readers_never_see_a_mix(publish: fn(&Path, &Path) -> std::io::Result<()>, absent_ok: bool) {
        let tmp = tempfile::tempdir().unwrap();
        let dir = |k: usize| tmp.path().join(format!("run_id={k}"));
        let staged = tmp.path().join(".run_id=k.1.partial");
        let current = AtomicUsize::new(0);
        let stop = AtomicBool::new(false);
        let records = set(&["frames.parquet", "series.parquet", "run.json"]);
        let start = |k: usize| {
            std::fs::create_dir_all(dir(k)).unwrap();
            std::fs::write(dir(k).join("running.json"), "{}").unwrap();
        };
        start(0);
        std::thread::scope(|s| {
            let reader = s.spawn(|| {
                let mut seen = 0usize;
                while !stop.load(Ordering::Relaxed) {
                    match names(&dir(current.load(Ordering::Acquire))) {
                        Some(n) => {
                            let part = n.intersection(&records).count();
                            assert!(part == 0 || n == records, "a reader saw {n:?}");
                            seen += 1;
                        }
                        None => assert!(absent_ok, "the run folder was absent"),
                    }
                }
                seen
            });
            for k in 0..400 {
                std::fs::create_dir_all(&staged).unwrap();
                for f in &records {
                    std::fs::write(staged.join(f), "x").unwrap();
                }
                publish(&staged, &dir(k)).unwrap();
                assert_eq!(names(&dir(k)).unwrap(), records);
                assert!(!staged.exists());
                start(k + 1);
                current.store(k + 1, Ordering::Release);
            }
            stop.store(true, Ordering::Relaxed);
            assert!(reader.join().unwrap() > 0);
        });
    }

    #[test]
    fn published_folder_appears_whole_by_exchange() {
        let tmp = tempfile::tempdir().unwrap();
        let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        if exchange(&a, &b).is_err_and(|e| exchange_unsupported(&e)) {
            eprintln!("this file system cannot exchange; the fallback is tested on its own");
            return;
        }
        readers_never_see_a_mix(
            |s, d| {
                assert_eq!(publish_dir(s, d)?, Swap::Exchanged);
                Ok(())
            },
            false,
        );
    }

    #[test]
    fn published_folder_appears_whole_by_rename() {
        readers_never_see_a_mix(rename_over, true);
    }

    #[test]
    fn publishing_into_a_missing_folder_renames() {
        let tmp = tempfile::tempdir().unwrap();
        let staged = tmp.path().join("s");
        std::fs::create_dir_all(&staged).unwrap();
        std::fs::write(staged.join("run.json"), "{}").unwrap();
        let dir = tmp.path().join("run_id=a");
        assert_eq!(publish_dir(&staged, &dir).unwrap(), Swap::Renamed);
        assert_eq!(names(&dir).unwrap(), set(&["run.json"]));
        assert!(!staged.exists());
    }

    #[test]
    fn clearing_staging_removes_only_that_runs_attempts() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path();
        for d in [
            ".run_id=a.1.partial",
            ".run_id=a.2.partial.old",
            ".run_id=ab.1.partial",
            "run_id=a",
        ] {
            std::fs::create_dir_all(out.join("e").join(d)).unwrap();
        }
        clear_staging(out, "e", "a").unwrap();
        assert_eq!(
            names(&out.join("e")).unwrap(),
            set(&[".run_id=ab.1.partial", "run_id=a"])
        );
        assert!(
            staging_dir(out, "e", "a")
                .file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".run_id=a.")
        );
    }
}
