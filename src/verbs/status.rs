//! `harness status MANIFEST`: the runs counted per state, and what went wrong with which.

use super::{Error, emit, load};
use crate::cli::ExpandArgs;
use crate::record::{self, RunState, checkpoint};
use std::collections::BTreeMap;

pub fn status(args: ExpandArgs) -> Result<(), Error> {
    let exp = load(&args.manifest)?;
    let out = &args.out.out;
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    let mut lines = String::new();
    for r in &exp.runs {
        let st = record::run_state(&record::run_dir(out, &exp.name, &r.id));
        *counts.entry(st.name()).or_default() += 1;
        // how far an unfinished run got, by its checkpoint's header
        let got = || {
            let p = checkpoint::peek(&checkpoint::path(out, &exp.name, &r.id))?;
            let at = match p.nth {
                0 => format!("after state {}", p.measured.saturating_sub(1)),
                _ => format!("in state {}", p.measured),
            };
            Some(format!(
                "checkpoint {at} of {} (t = {:.3} us, step {})",
                p.states,
                p.t_s * 1e6,
                p.step
            ))
        };
        match &st {
            RunState::Running(pid) => {
                let got = got().map(|g| format!(", {g}")).unwrap_or_default();
                lines.push_str(&format!(
                    "  {} {} running (pid {pid}){got}\n",
                    r.id, r.label
                ))
            }
            RunState::Interrupted | RunState::Pending if let Some(g) = got() => {
                lines.push_str(&format!(
                    "  {} {} {}: resumes from its {g}\n",
                    r.id,
                    r.label,
                    st.name()
                ))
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
