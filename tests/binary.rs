//! Driving the `harness` binary from the tests of exit_status.rs and run_flags.rs: a manifest in a
//! temporary folder, the verbs, and the records they leave.

use cellsph::manifest::{self, Experiment};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn harness() -> Command {
    Command::new(env!("CARGO_BIN_EXE_harness"))
}

/// The tiny manifest of tests/common.rs with `more` after it, written to `dir/m.toml`.
pub fn tiny(dir: &Path, more: &str) -> PathBuf {
    let path = dir.join("m.toml");
    std::fs::write(&path, format!("{}{more}", crate::tiny_manifest!())).unwrap();
    path
}

/// The experiment a manifest file expands to (its runs' ids, in plan order).
pub fn plan(path: &Path) -> Experiment {
    manifest::load(path).unwrap_or_else(|d| panic!("{}: {d:#?}", path.display()))
}

/// `harness run MANIFEST --out OUT --quiet --threads 1 --jobs 1 EXTRA...`
pub fn run(manifest: &Path, out: &Path, extra: &[&str]) -> Output {
    harness()
        .arg("run")
        .arg(manifest)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--threads", "1", "--jobs", "1"])
        .args(extra)
        .output()
        .unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The exit status, with what the verb said when it is not the one expected.
pub fn assert_exit(o: &Output, code: i32, what: &str) {
    assert_eq!(
        o.status.code(),
        Some(code),
        "{what}\nstdout:\n{}\nstderr:\n{}",
        stdout(o),
        stderr(o)
    );
}

/// The folder of one run of `exp` under `out`.
pub fn run_dir(out: &Path, exp: &Experiment, i: usize) -> PathBuf {
    cellsph::record::run_dir(out, &exp.name, &exp.runs[i].id)
}

/// A run's run.json, as JSON.
pub fn record(dir: &Path) -> serde_json::Value {
    let path = dir.join("run.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// The names of the run folders under `out/<experiment>/`, sorted.
pub fn run_folders(out: &Path, exp: &Experiment) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(out.join(&exp.name)) else {
        return Vec::new();
    };
    let mut v: Vec<String> = entries
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("run_id="))
        .collect();
    v.sort();
    v
}

/// The folder name of run `i` of `exp`.
pub fn folder(exp: &Experiment, i: usize) -> String {
    format!("run_id={}", exp.runs[i].id)
}
