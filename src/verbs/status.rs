//! `harness status MANIFEST`: the runs counted per state, and what went wrong with which.

use super::{Error, emit, load};
use crate::cli::ExpandArgs;
use crate::record::{self, RunState};
use std::collections::BTreeMap;

pub fn status(args: ExpandArgs) -> Result<(), Error> {
    let exp = load(&args.manifest)?;
    let out = &args.out.out;
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    let mut lines = String::new();
    for r in &exp.runs {
        let st = record::run_state(&record::run_dir(out, &exp.name, &r.id));
        *counts.entry(st.name()).or_default() += 1;
        match &st {
            RunState::Running(pid) => {
                lines.push_str(&format!("  {} {} running (pid {pid})\n", r.id, r.label))
            }
            _ => {
                if let Some(why) = st.reason() {
                    lines.push_str(&format!("  {} {} {}: {why}\n", r.id, r.label, st.name()))
                }
            }
        }
    }
    let mut text = format!("{}: {} runs\n", exp.name, exp.runs.len());
    for s in RunState::NAMES {
        text.push_str(&format!(
            "  {s:<12} {}\n",
            counts.get(s).copied().unwrap_or(0)
        ));
    }
    text.push_str(&lines);
    if let Some(slurm) = crate::slurm::status::section(&exp, out) {
        text.push_str(&slurm);
    }
    emit(&text);
    Ok(())
}
