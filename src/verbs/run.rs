//! `harness run MANIFEST`: simulate every run of the plan that is not done.

use super::{Error, load};
use crate::cli::RunArgs;
use crate::runner::{self, plan};

pub fn run(args: RunArgs) -> Result<(), Error> {
    let exp = load(&args.manifest)?;
    let cores = runner::cores();
    let jobs = args.jobs.max(1);
    let threads = args.threads.unwrap_or((cores / jobs).max(1));
    if jobs * threads > cores && !args.oversubscribe {
        return Err(Error::bad(format!(
            "--jobs {jobs} x --threads {threads} = {} is more than the {cores} cores (add --oversubscribe to allow it)",
            jobs * threads
        )));
    }
    let opts = plan::RunOptions {
        jobs,
        threads,
        only: args.only,
        fail_fast: args.fail_fast,
        retry_failed: args.retry_failed,
        out: args.out.out,
        progress: !args.quiet,
        keep_checkpoints: args.keep_checkpoints,
    };
    let r = plan::run_experiment(&exp, &opts).map_err(|e| Error::Failed(e.to_string()))?;
    eprintln!(
        "{}: {} done, {} unstable, {} budget exceeded, {} failed, {} stopped this time; {} already recorded{}",
        exp.name,
        r.done,
        r.unstable,
        r.budget_exceeded,
        r.failed,
        r.stopped,
        r.skipped,
        if r.held > 0 {
            format!("; {} held by another process", r.held)
        } else {
            String::new()
        }
    );
    if r.any_not_done() {
        Err(Error::NotDone)
    } else {
        Ok(())
    }
}
