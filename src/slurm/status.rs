//! The scheduler's view beside the harness's, for `harness status`: for every run a submission
//! queued, its latest task's state in Slurm and its state in the records, merged into one word.

use super::scheduler::{self, JobState};
use super::submission;
use crate::manifest::Experiment;
use crate::record::{self, RunState};
use std::collections::BTreeMap;
use std::path::Path;

/// One word for a submitted run: the records decide once the run ended there (done, unstable,
/// failed, stopped); while it has not, the scheduler says why (pending, running, cancelled,
/// timed out, ...).
fn merged(slurm: Option<&JobState>, harness: &RunState) -> String {
    match (slurm, harness) {
        (Some(s), _) if s.is_active() => s.name(),
        (_, RunState::Ended(..)) => harness.name().to_string(),
        (_, RunState::Running(_)) => "running".into(),
        // a task that ended "completed" yet left no run.json should not happen: say what we see
        (Some(JobState::Completed), h) => format!("completed, {}", h.name()),
        (Some(s), _) => s.name(),
        (None, h) => h.name().to_string(),
    }
}

/// The words counted, in order: the harness's states (record::RunState), then the scheduler's
/// own endings.
fn order() -> Vec<&'static str> {
    let mut v = RunState::NAMES.to_vec();
    v.extend(["cancelled", "timed out"]);
    v
}

/// The Slurm section of `harness status`, or `None` when nothing of `exp` was submitted.
pub fn section(exp: &Experiment, out: &Path) -> Option<String> {
    let sdir = submission::slurm_dir(out, &exp.name);
    let subs = submission::list(&sdir);
    let last = subs.last()?;
    let placements = submission::latest_placements(&subs);
    let mut jobs: Vec<String> = placements.values().map(|p| p.job.clone()).collect();
    jobs.extend(last.jobs.report.clone());
    jobs.sort();
    jobs.dedup();
    let states = if scheduler::on_path("squeue") {
        scheduler::task_states(&jobs)
    } else {
        Err("squeue is not on the PATH".to_string())
    };
    let known = |key: (String, Option<usize>)| -> Option<JobState> {
        states
            .as_ref()
            .ok()
            .map(|m| m.get(&key).cloned().unwrap_or(JobState::Gone))
    };
    let order = order();
    let mut counts: BTreeMap<String, usize> = order.iter().map(|s| (s.to_string(), 0)).collect();
    let mut lines = String::new();
    let mut submitted = 0;
    for r in &exp.runs {
        let Some(p) = placements.get(&r.id) else {
            continue;
        };
        submitted += 1;
        let slurm = known((p.job.clone(), Some(p.task)));
        let harness = record::run_state(&record::run_dir(out, &exp.name, &r.id));
        let word = merged(slurm.as_ref(), &harness);
        *counts.entry(word.clone()).or_default() += 1;
        if word != "done" {
            lines.push_str(&format!(
                "  {} {} {word}: slurm {} (job {}_{}, submission {}), harness {}\n",
                r.id,
                r.label,
                slurm.map_or("unknown".into(), |s| s.name()),
                p.job,
                p.task,
                p.submission,
                harness.name()
            ));
        }
    }
    let report = last.jobs.report.as_ref().map_or(String::new(), |id| {
        let st = known((id.clone(), None)).map_or("unknown".into(), |s| s.name());
        format!("; report job {id}: {st}")
    });
    let mut text = format!(
        "slurm: {submitted} runs submitted in {} submission{} ({}){report}\n",
        subs.len(),
        if subs.len() == 1 { "" } else { "s" },
        sdir.display()
    );
    if let Err(e) = &states {
        text.push_str(&format!("  the scheduler's view is unknown: {e}\n"));
    }
    let mut rest: Vec<_> = counts
        .iter()
        .filter(|(k, _)| !order.contains(&k.as_str()))
        .collect();
    rest.sort();
    for s in &order {
        text.push_str(&format!("  {s:<12} {}\n", counts[*s]));
    }
    for (s, n) in rest {
        text.push_str(&format!("  {s:<12} {n}\n"));
    }
    text.push_str(&lines);
    Some(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_records_decide_once_a_run_ended_and_the_scheduler_before() {
        let why = || "x".to_string();
        assert_eq!(
            merged(Some(&JobState::Pending), &RunState::Pending),
            "pending"
        );
        assert_eq!(
            merged(Some(&JobState::Running), &RunState::Interrupted),
            "running"
        );
        let done = || RunState::Ended(crate::record::RunStatus::Done, None);
        assert_eq!(merged(Some(&JobState::Completed), &done()), "done");
        assert_eq!(
            merged(
                Some(&JobState::Failed),
                &RunState::Ended(crate::record::RunStatus::Unstable, Some(why()))
            ),
            "unstable"
        );
        assert_eq!(
            merged(Some(&JobState::Cancelled), &RunState::Interrupted),
            "cancelled"
        );
        assert_eq!(
            merged(Some(&JobState::Cancelled), &RunState::Pending),
            "cancelled"
        );
        assert_eq!(
            merged(Some(&JobState::TimedOut), &RunState::Interrupted),
            "timed out"
        );
        assert_eq!(merged(Some(&JobState::Gone), &done()), "done");
        assert_eq!(merged(None, &RunState::Interrupted), "interrupted");
    }
}
