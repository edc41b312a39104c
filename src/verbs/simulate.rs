//! `harness simulate [FLAGS]`: one run from flags, recorded as the one-run experiment
//! `simulate`, its summary printed.

use super::{Error, emit};
use crate::cli::{SimulateArgs, SummaryFormat};
use crate::manifest::{Experiment, Recording, RunSpec};
use crate::record::{self, RunRecord, RunStatus};
use crate::runner::{self, plan, single};
use serde_json::{Value, json};

pub fn simulate(args: SimulateArgs) -> Result<(), Error> {
    let p = args.params.resolve().map_err(Error::bad)?;
    let errs: Vec<String> = crate::scene::problems(&p, args.scene.n_cells())
        .into_iter()
        .map(|e| e.message)
        .collect();
    if !errs.is_empty() {
        return Err(Error::BadInput(errs));
    }
    let threads = args.threads.unwrap_or_else(runner::cores).max(1);
    let spec = RunSpec::base(p, args.scene, args.protocol, Recording::none());
    let exp = Experiment::single(
        "simulate",
        "one run from the flags of harness simulate",
        spec.clone(),
    );
    let out = &args.out.out;
    let dir = record::run_dir(out, &exp.name, &spec.id);
    if args.force {
        let _ = std::fs::remove_file(dir.join(record::RUN_JSON));
    }
    let opts = plan::RunOptions {
        jobs: 1,
        threads,
        only: vec![],
        fail_fast: false,
        retry_failed: true,
        out: out.clone(),
        progress: args.summary == SummaryFormat::Text,
        keep_checkpoints: false,
    };
    plan::run_experiment(&exp, &opts).map_err(|e| Error::Failed(e.to_string()))?;
    let rec: RunRecord = record::run_json::read(&dir.join(record::RUN_JSON))
        .map_err(|e| Error::Failed(format!("the run left no readable run.json: {e}")))?;
    let mut summary = match &rec.summary {
        Some(s) => serde_json::to_value(s).expect("the summary serialises"),
        None => json!({ "status": rec.status, "reason": rec.reason }),
    };
    summary["run_id"] = json!(rec.run_id);
    summary["records"] = Value::String(dir.display().to_string());
    match args.summary {
        SummaryFormat::Json => emit(&format!("{summary}\n")),
        SummaryFormat::Text => emit(&single::summary_text(&summary)),
    }
    if rec.status == RunStatus::Done {
        Ok(())
    } else {
        Err(Error::NotDone)
    }
}
