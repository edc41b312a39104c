//! Records of runs: Parquet tables (table.rs) with documented schemas (schemas.rs), run.json
//! provenance, and atomic publication: a file appears under its final name only when complete.

pub mod provenance;
pub mod schemas;
pub mod table;

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Suffix of files being written. No `*.parquet` or `*.json` glob matches it.
pub const PARTIAL: &str = ".partial";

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
        std::fs::rename(&tmp, path)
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
