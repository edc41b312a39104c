//! The Slurm client commands the harness calls: `sbatch`, `squeue`, `scontrol`. Arguments go to
//! them as argv (no shell in between); their output is parsed here and nowhere else.

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// Whether `cmd` is an executable file on the PATH.
pub fn on_path(cmd: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|paths| {
        std::env::split_paths(&paths).any(|d| {
            let p = d.join(cmd);
            p.is_file()
                && std::fs::metadata(&p).is_ok_and(|m| {
                    use std::os::unix::fs::PermissionsExt;
                    m.permissions().mode() & 0o111 != 0
                })
        })
    })
}

fn output(cmd: &mut Command, what: &str) -> Result<std::process::Output, String> {
    cmd.output().map_err(|e| format!("cannot run {what}: {e}"))
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).trim().to_string()
}

/// `MaxArraySize` of the cluster (`scontrol show config`): an array holds task indices
/// `0..MaxArraySize-1`, so at most that many tasks.
pub fn max_array_size() -> Result<usize, String> {
    let out = output(
        Command::new("scontrol").args(["show", "config"]),
        "scontrol show config",
    )?;
    if !out.status.success() {
        return Err(format!(
            "scontrol show config failed: {}",
            text(&out.stderr)
        ));
    }
    parse_max_array_size(&String::from_utf8_lossy(&out.stdout))
        .ok_or_else(|| "scontrol show config printed no MaxArraySize".to_string())
}

fn parse_max_array_size(config: &str) -> Option<usize> {
    config.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == "MaxArraySize").then(|| v.trim().parse().ok())?
    })
}

/// Submits `script` from `dir` (the job's working directory) with extra options; the job id.
pub fn sbatch(dir: &Path, options: &[String], script: &Path) -> Result<String, String> {
    let out = output(
        Command::new("sbatch")
            .current_dir(dir)
            .arg("--parsable")
            .args(options)
            .arg(script),
        "sbatch",
    )?;
    if !out.status.success() {
        return Err(format!(
            "sbatch {} failed: {}",
            script.display(),
            text(&out.stderr)
        ));
    }
    // --parsable prints `id` or `id;cluster`
    let stdout = text(&out.stdout);
    let id = stdout.split(';').next().unwrap_or_default().to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(format!(
            "sbatch {} printed no job id: {stdout:?}",
            script.display()
        ));
    }
    Ok(id)
}

/// A job or array task as the scheduler sees it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum JobState {
    Pending,
    /// Running, or on its way in or out of running (configuring, completing, suspended, ...).
    Running,
    Completed,
    Failed,
    Cancelled,
    TimedOut,
    NodeFail,
    OutOfMemory,
    /// Another final state (preempted, boot failure, deadline, ...), as Slurm names it.
    Other(String),
    /// The scheduler no longer knows the job (it ended more than `MinJobAge` ago).
    Gone,
}

impl JobState {
    fn parse(s: &str) -> JobState {
        match s {
            "PENDING" | "REQUEUED" | "REQUEUE_HOLD" | "REQUEUE_FED" | "RESV_DEL_HOLD" => {
                JobState::Pending
            }
            "RUNNING" | "CONFIGURING" | "COMPLETING" | "SUSPENDED" | "RESIZING" | "SIGNALING"
            | "STAGE_OUT" | "STOPPED" => JobState::Running,
            "COMPLETED" => JobState::Completed,
            "FAILED" => JobState::Failed,
            "CANCELLED" => JobState::Cancelled,
            "TIMEOUT" => JobState::TimedOut,
            "NODE_FAIL" => JobState::NodeFail,
            "OUT_OF_MEMORY" => JobState::OutOfMemory,
            other => JobState::Other(other.to_lowercase()),
        }
    }

    /// Queued or running: the run will be (or is being) simulated by that task.
    pub fn is_active(&self) -> bool {
        matches!(self, JobState::Pending | JobState::Running)
    }

    pub fn name(&self) -> String {
        match self {
            JobState::Pending => "pending",
            JobState::Running => "running",
            JobState::Completed => "completed",
            JobState::Failed => "failed",
            JobState::Cancelled => "cancelled",
            JobState::TimedOut => "timed out",
            JobState::NodeFail => "node failure",
            JobState::OutOfMemory => "out of memory",
            JobState::Other(s) => s,
            JobState::Gone => "gone",
        }
        .to_string()
    }
}

/// `(array job id, task index)`; a job that is not an array has task `None`.
pub type TaskKey = (String, Option<usize>);

/// The state of every task of the given jobs that the scheduler still knows (queued, running, or
/// ended less than `MinJobAge` ago), from `squeue --array --states=all`.
pub fn task_states(job_ids: &[String]) -> Result<HashMap<TaskKey, JobState>, String> {
    if job_ids.is_empty() {
        return Ok(HashMap::new());
    }
    let out = output(
        Command::new("squeue")
            .args(["--noheader", "--array", "--states=all", "--format=%i|%T"])
            .arg(format!("--jobs={}", job_ids.join(","))),
        "squeue",
    )?;
    let stderr = text(&out.stderr);
    if !out.status.success() {
        // every id unknown: they all ended long enough ago to be purged
        if stderr.contains("Invalid job id") {
            return Ok(HashMap::new());
        }
        return Err(format!("squeue failed: {stderr}"));
    }
    Ok(parse_squeue(&String::from_utf8_lossy(&out.stdout)))
}

fn parse_squeue(text: &str) -> HashMap<TaskKey, JobState> {
    let mut m = HashMap::new();
    for line in text.lines() {
        let Some((id, state)) = line.trim().split_once('|') else {
            continue;
        };
        let key = match id.split_once('_') {
            Some((job, task)) => match task.parse() {
                Ok(t) => (job.to_string(), Some(t)),
                // a still-compressed range (`12_[3-9%2]`): not asked for with --array
                Err(_) => continue,
            },
            None => (id.to_string(), None),
        };
        m.insert(key, JobState::parse(state.trim()));
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_array_size_is_read_from_the_config_listing() {
        let cfg = "MailProg                = /bin/true\nMaxArraySize            = 5\nMaxJobCount = 10000\n";
        assert_eq!(parse_max_array_size(cfg), Some(5));
        assert_eq!(parse_max_array_size("MaxJobCount = 3\n"), None);
    }

    #[test]
    fn squeue_lines_become_task_states() {
        let m = parse_squeue(
            "17_1|PENDING\n17_0|RUNNING\n18|COMPLETED\n19_2|TIMEOUT\n20_[3-4]|PENDING\n",
        );
        assert_eq!(m[&("17".into(), Some(1))], JobState::Pending);
        assert_eq!(m[&("17".into(), Some(0))], JobState::Running);
        assert_eq!(m[&("18".into(), None)], JobState::Completed);
        assert_eq!(m[&("19".into(), Some(2))].name(), "timed out");
        assert_eq!(m.len(), 4);
        assert!(JobState::Running.is_active() && !JobState::Cancelled.is_active());
    }
}
