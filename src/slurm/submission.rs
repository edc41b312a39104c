//! The record of one `harness submit`, frozen under `<out>/<experiment>/slurm/<n>/` before
//! anything is queued:
//!
//! ```text
//! manifest.toml      the manifest as submitted (the tasks read this copy, not the live file)
//! <material>.toml    each user material file it names, at the path it names (the copy reads it)
//! index.json         array k, task i -> run id and label; the paths the tasks use
//! array-<k>.sbatch   the batch script of array k
//! report.sbatch      the batch script of the report job
//! jobs.json          the job ids sbatch gave (rewritten after each sbatch)
//! logs/              Slurm's output of every task (<array job>_<task>.out) and of the report
//! ```

use crate::record;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// `<out>/<experiment>/slurm`.
pub fn slurm_dir(out: &Path, experiment: &str) -> PathBuf {
    record::experiment_dir(out, experiment).join("slurm")
}

/// What a task needs to find its run; never changed once written.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Index {
    pub experiment: String,
    /// The manifest path as given to `harness submit`, relative to `cwd` (recorded in run.json
    /// and given to `harness report`, as a local `harness run` would).
    pub manifest: String,
    /// The working directory of `harness submit`: tasks run in it.
    pub cwd: String,
    /// The output folder, absolute.
    pub out: String,
    pub created_at: String,
    /// `arrays[k][i]`: the run that task `i` of array `k` simulates.
    pub arrays: Vec<Vec<Entry>>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Entry {
    pub run_id: String,
    pub label: String,
}

/// The job ids of a submission, as far as it got.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Jobs {
    /// `arrays[k]`: the array job id of array k.
    pub arrays: Vec<String>,
    pub report: Option<String>,
    pub submitted_at: String,
}

#[derive(Clone, Debug)]
pub struct Submission {
    pub number: usize,
    pub dir: PathBuf,
    pub index: Index,
    pub jobs: Jobs,
}

pub const INDEX: &str = "index.json";
pub const JOBS: &str = "jobs.json";
pub const MANIFEST: &str = "manifest.toml";

pub fn array_script(k: usize) -> String {
    format!("array-{k}.sbatch")
}
pub const REPORT_SCRIPT: &str = "report.sbatch";

fn numbered(slurm_dir: &Path) -> Vec<(usize, PathBuf)> {
    let mut v: Vec<(usize, PathBuf)> = std::fs::read_dir(slurm_dir)
        .into_iter()
        .flatten()
        .filter_map(|e| {
            let e = e.ok()?;
            let n = e.file_name().to_str()?.parse().ok()?;
            Some((n, e.path()))
        })
        .collect();
    v.sort();
    v
}

/// The number the next submission gets.
pub fn next_number(slurm_dir: &Path) -> usize {
    numbered(slurm_dir).last().map_or(1, |(n, _)| n + 1)
}

/// Creates the folder of a new submission (`create_dir` fails if another submit took the number).
pub fn create(slurm_dir: &Path) -> std::io::Result<(usize, PathBuf)> {
    std::fs::create_dir_all(slurm_dir)?;
    loop {
        let n = next_number(slurm_dir);
        let dir = slurm_dir.join(n.to_string());
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok((n, dir)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}

pub fn write_json<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    record::publish_json(
        path,
        &serde_json::to_value(value).map_err(std::io::Error::other)?,
    )
}

pub fn read_index(dir: &Path) -> Result<Index, String> {
    let path = dir.join(INDEX);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Every readable submission of an experiment, oldest first. One whose index is missing (a
/// submit killed while writing it) is left out: nothing of it was queued.
pub fn list(slurm_dir: &Path) -> Vec<Submission> {
    numbered(slurm_dir)
        .into_iter()
        .filter_map(|(number, dir)| {
            let index = read_index(&dir).ok()?;
            let jobs = std::fs::read_to_string(dir.join(JOBS))
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok())
                .unwrap_or_default();
            Some(Submission {
                number,
                dir,
                index,
                jobs,
            })
        })
        .collect()
}

/// Where a run was last submitted: submission number, array job id, task index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Placement {
    pub submission: usize,
    pub job: String,
    pub task: usize,
}

/// The latest queued task of every run that any submission queued.
pub fn latest_placements(subs: &[Submission]) -> HashMap<String, Placement> {
    let mut m = HashMap::new();
    for s in subs {
        for (k, job) in s.jobs.arrays.iter().enumerate() {
            for (task, e) in s.index.arrays.get(k).into_iter().flatten().enumerate() {
                m.insert(
                    e.run_id.clone(),
                    Placement {
                        submission: s.number,
                        job: job.clone(),
                        task,
                    },
                );
            }
        }
    }
    m
}
