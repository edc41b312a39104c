//! `harness submit MANIFEST --slurm` and the hidden `harness slurm-task` its scripts run.

use super::{Error, emit, load};
use crate::cli::{SlurmTaskArgs, SubmitArgs};
use crate::record::RunStatus;
use crate::slurm;

pub fn submit(args: SubmitArgs) -> Result<(), Error> {
    let exp = load(&args.manifest)?;
    let at = slurm::submit::Places {
        manifest: &args.manifest,
        out: &args.out.out,
        reports: &args.dirs.reports,
        data: &args.dirs.data,
    };
    let text = slurm::submit::submit(&exp, &at, &args.options)?;
    emit(&text);
    Ok(())
}

pub fn slurm_task(args: SlurmTaskArgs) -> Result<(), Error> {
    match slurm::task::run_task(&args)? {
        RunStatus::Done => Ok(()),
        _ => Err(Error::NotDone),
    }
}
