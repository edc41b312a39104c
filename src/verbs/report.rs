//! `harness report MANIFEST...`: rebuild `reports/<experiment>/` from the outputs and `data/`.

use super::{Error, load};
use crate::cli::ReportArgs;

pub fn report(args: ReportArgs) -> Result<(), Error> {
    let exps = args
        .manifests
        .iter()
        .map(|m| load(m))
        .collect::<Result<Vec<_>, _>>()?;
    let inputs = crate::report::ReportInputs {
        runs_dir: &args.out.out,
        reports_dir: &args.dirs.reports,
        data_dir: &args.dirs.data,
    };
    for exp in &exps {
        let files = crate::report::write(exp, &inputs)
            .map_err(|e| Error::Failed(format!("{}: {e}", exp.name)))?;
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    // several experiments together: one error-against-run-time table over all their runs
    if exps.len() > 1 {
        let files = crate::report::write_all(&exps, &inputs)
            .map_err(|e| Error::Failed(format!("reports/all: {e}")))?;
        files
            .iter()
            .for_each(|f| eprintln!("wrote {}", f.display()));
    }
    Ok(())
}
