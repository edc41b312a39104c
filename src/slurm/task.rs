//! `harness slurm-task SUBMISSION --array K`: what one array task runs. It finds its run in the
//! frozen index by `SLURM_ARRAY_TASK_ID`, loads the frozen manifest copy, and simulates that one
//! run with `SLURM_CPUS_PER_TASK` threads, recorded exactly as `harness run` records it.

use super::Error;
use super::submission::{self, MANIFEST};
use crate::manifest;
use crate::record::lock::{self, Claim};
use crate::record::{self, RunState, RunStatus, provenance};
use crate::runner::execute::{self, Context};
use crate::runner::interrupt;
use std::path::{Path, PathBuf};

/// Which task of which submission this is (`harness slurm-task SUBMISSION --array K`).
#[derive(clap::Args, Clone, Debug)]
pub struct TaskRef {
    /// The submission folder (runs/<experiment>/slurm/<n>).
    pub submission: PathBuf,
    /// Which array of the submission.
    #[arg(long)]
    pub array: usize,
    /// The task index within the array [default: $SLURM_ARRAY_TASK_ID].
    #[arg(long)]
    pub task: Option<usize>,
}

fn env_number(key: &str) -> Option<usize> {
    std::env::var(key).ok()?.trim().parse().ok()
}

/// Runs the task's run; how it ended (an already done run is `Done` and is not simulated again).
pub fn run_task(args: &TaskRef) -> Result<RunStatus, Error> {
    let bad = |m: String| Error::BadInput(vec![m]);
    let dir = &args.submission;
    let index = submission::read_index(dir).map_err(bad)?;
    let task = args
        .task
        .or_else(|| env_number("SLURM_ARRAY_TASK_ID"))
        .ok_or_else(|| bad("no --task and no SLURM_ARRAY_TASK_ID: which task is this?".into()))?;
    let entry = index
        .arrays
        .get(args.array)
        .and_then(|a| a.get(task))
        .ok_or_else(|| {
            bad(format!(
                "{}: no task {task} in array {} (the index has {} arrays)",
                dir.join(submission::INDEX).display(),
                args.array,
                index.arrays.len()
            ))
        })?;
    let exp = manifest::load(&dir.join(MANIFEST))
        .map_err(|diags| Error::BadInput(diags.iter().map(|d| d.to_string()).collect()))?;
    let spec = exp
        .runs
        .iter()
        .find(|r| r.id == entry.run_id)
        .ok_or_else(|| {
            Error::Failed(format!(
                "run {} of the index is not in the plan of {}",
                entry.run_id,
                dir.join(MANIFEST).display()
            ))
        })?;
    let out = PathBuf::from(&index.out);
    let head = format!("{} {}", spec.id, spec.label);
    let dir = record::run_dir(&out, &exp.name, &spec.id);
    // one owner per run (record/lock.rs): held while it is simulated, released at exit
    let _lock = match lock::claim(&dir).map_err(|e| Error::Failed(format!("{head}: {e}")))? {
        Claim::Claimed(lock) => lock,
        Claim::Held => {
            return Err(Error::Failed(format!(
                "{head}: another process (on this or another host) is simulating it"
            )));
        }
    };
    // holding the lock, no one else runs it: only its record can stop this task now
    if let RunState::Ended(RunStatus::Done, _) = record::run_state(&dir) {
        println!("{head}: already done, not simulated again");
        return Ok(RunStatus::Done);
    }
    let threads = env_number("SLURM_CPUS_PER_TASK").unwrap_or(1).max(1);
    println!(
        "{head}: simulating on {} with {threads} threads",
        provenance::host()
    );
    let ctx = Context {
        experiment: &exp.name,
        manifest: Path::new(&index.manifest),
        out: &out,
        threads,
        jobs: 1,
        keep_checkpoints: false,
    };
    // the signal the script asks for before the time limit, and Slurm's at it: the run
    // checkpoints and ends unpublished, for the next submission to resume
    interrupt::install(&[libc::SIGUSR1, libc::SIGTERM])
        .map_err(|e| Error::Failed(format!("{head}: cannot take signals: {e}")))?;
    let e = execute::execute(&ctx, spec, &|_| {});
    // the last task of the plan to end clears the fresh states its runs shared
    crate::runner::fresh::clear_when_over(&out, &exp);
    println!(
        "{head}: {}{}",
        e.status.name(),
        e.reason.map(|r| format!(" ({r})")).unwrap_or_default()
    );
    Ok(e.status)
}
