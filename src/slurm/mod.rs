//! Sweeps on a Slurm cluster: `harness submit MANIFEST --slurm` queues the runs that are not done
//! as job arrays (one task = one run, through `harness slurm-task`) and a report job after them;
//! `harness status` shows the scheduler's view beside the records'. Slurm is only the engine:
//! whether a run is done is still read from its run.json, so a task Slurm kills is simply
//! submitted again.
//!
//! - `quote`: shell quoting and the checks on `#SBATCH` values;
//! - `script`: the batch scripts;
//! - `submission`: the frozen record of a submit under `runs/<experiment>/slurm/<n>/`;
//! - `scheduler`: the calls to sbatch, squeue and scontrol, and the parsing of their output;
//! - `submit`, `task`, `status`: the verbs.

pub mod quote;
pub mod scheduler;
pub mod script;
pub mod status;
pub mod submission;
pub mod submit;
pub mod task;

/// How a Slurm verb failed.
#[derive(Debug)]
pub enum Error {
    /// Bad flags or a bad file: exit status 2, nothing submitted.
    BadInput(Vec<String>),
    /// The cluster or the file system refused: exit status 1.
    Failed(String),
}
