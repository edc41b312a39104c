//! The plan executor: which runs are done, which to run, on how many jobs and threads, with
//! progress bars; a failed or unstable run is recorded and the others go on.

use super::execute::{self, Context, Execution};
use crate::manifest::{Experiment, Protocol, RunSpec};
use crate::record::lock::{self, Claim};
use crate::record::schemas::{PLAN, param_kind};
use crate::record::table::{ColumnDoc, Kind, Table};
use crate::record::{self, RunState, RunStatus};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// `plan.parquet`: one row per run with every parameter as a `p_<key>` column.
pub fn write_plan(exp: &Experiment, out: &Path) -> std::io::Result<PathBuf> {
    let mut schema: Vec<ColumnDoc> = PLAN.to_vec();
    let infos = crate::model::params::Params::info();
    let defaults = crate::model::params::Params::default();
    // column names must be 'static: leak the few dozen short strings once per call
    for info in &infos {
        let name: &'static str =
            Box::leak(format!("p_{}", info.key.replace('-', "_")).into_boxed_str());
        let kind = param_kind(
            &defaults.get(info.key).unwrap_or_default(),
            info.choices,
            info.list,
        );
        schema.push(ColumnDoc {
            name,
            kind,
            unit: info.unit,
            doc: info.doc,
        });
    }
    let mut t = Table::new(&schema);
    for r in &exp.runs {
        let mut row = serde_json::json!({
            "run_id": r.id,
            "label": r.label,
            "scene": r.scene.name(),
            "protocol": r.protocol.name(),
            "material": r.material.name(),
            "ablation": r.ablation,
            "varying": r.varying.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" "),
        });
        for ((k, v), c) in r.params.entries().into_iter().zip(&schema[PLAN.len()..]) {
            // the parameter's text in its column's kind (a value that does not parse: null)
            row[c.name] = match c.kind {
                Kind::Bool => serde_json::Value::Bool(v == "true"),
                Kind::U64 => v.parse::<u64>().map_or(serde_json::Value::Null, Into::into),
                Kind::F64 => v.parse::<f64>().map_or(serde_json::Value::Null, Into::into),
                Kind::Str => serde_json::Value::String(v),
            };
            debug_assert_eq!(c.name, format!("p_{}", k.replace('-', "_")));
        }
        t.push_json(&row).map_err(std::io::Error::other)?;
    }
    let path = record::experiment_dir(out, &exp.name).join("plan.parquet");
    let md = vec![
        ("cellsph.experiment".to_string(), exp.name.clone()),
        (
            "cellsph.manifest".to_string(),
            exp.file.display().to_string(),
        ),
        (
            "cellsph.schema_version".to_string(),
            crate::manifest::id::SCHEMA_VERSION.to_string(),
        ),
    ];
    t.write_parquet(&path, &md)?;
    Ok(path)
}

#[derive(Clone, Debug)]
pub struct RunOptions {
    pub jobs: usize,
    pub threads: usize,
    /// Run only these ids (or id prefixes).
    pub only: Vec<String>,
    pub fail_fast: bool,
    pub retry_failed: bool,
    pub out: PathBuf,
    pub progress: bool,
    /// Leave the checkpoints of the runs that end (`--keep-checkpoints`).
    pub keep_checkpoints: bool,
}

#[derive(Clone, Debug, Default)]
pub struct Report {
    pub done: usize,
    pub unstable: usize,
    pub budget_exceeded: usize,
    pub failed: usize,
    pub stopped: usize,
    /// Already done (or recorded unstable/failed) before this invocation, or by another process
    /// while it ran.
    pub skipped: usize,
    /// Held by another live process when this invocation came to them (record/lock.rs).
    pub held: usize,
    /// Runs this invocation simulated, with their outcome.
    pub ran: Vec<(String, String, RunStatus, Option<String>)>,
}

impl Report {
    pub fn any_not_done(&self) -> bool {
        self.unstable + self.budget_exceeded + self.failed + self.stopped > 0
    }
}

/// Which runs of the plan this invocation should simulate, and how many it leaves because they
/// are recorded (`skipped`) or another live process is simulating them (`held`).
pub struct Selection<'a> {
    pub todo: Vec<&'a RunSpec>,
    pub skipped: usize,
    pub held: usize,
}

pub fn select<'a>(exp: &'a Experiment, opts: &RunOptions) -> Selection<'a> {
    let mut sel = Selection {
        todo: Vec::new(),
        skipped: 0,
        held: 0,
    };
    for r in &exp.runs {
        if !opts.only.is_empty() && !opts.only.iter().any(|o| r.id.starts_with(o.as_str())) {
            continue;
        }
        let dir = record::run_dir(&opts.out, &exp.name, &r.id);
        match record::run_state(&dir) {
            RunState::Running(_) => sel.held += 1,
            st if wanted(&st, opts) => sel.todo.push(r),
            _ => sel.skipped += 1,
        }
    }
    sel
}

/// Whether a run in `state` is one to simulate: not done, not running, and, unless
/// `--retry-failed`, not recorded unstable or failed either.
fn wanted(state: &RunState, opts: &RunOptions) -> bool {
    match state {
        RunState::Ended(RunStatus::Done, _) | RunState::Running(_) => false,
        RunState::Ended(..) => opts.retry_failed,
        RunState::Pending | RunState::Interrupted | RunState::Unreadable(_) => true,
    }
}

pub fn run_experiment(exp: &Experiment, opts: &RunOptions) -> std::io::Result<Report> {
    write_plan(exp, &opts.out)?;
    record::clear_dead_staging(&opts.out, &exp.name)?;
    if !opts.keep_checkpoints {
        execute::clear_finished_checkpoints(&opts.out, &exp.name);
    }
    let Selection {
        todo,
        skipped,
        held,
    } = select(exp, opts);
    let report = Mutex::new(Report {
        skipped,
        held,
        ..Default::default()
    });
    let multi = MultiProgress::with_draw_target(if opts.progress {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    });
    let overall = multi.add(ProgressBar::new(todo.len() as u64));
    overall.set_style(
        ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] {bar:30} {pos}/{len} runs  {msg}",
        )
        .expect("static template"),
    );
    overall.set_prefix(exp.name.clone());
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let ctx = Context {
        experiment: &exp.name,
        manifest: &exp.file,
        out: &opts.out,
        threads: opts.threads,
        jobs: opts.jobs,
        keep_checkpoints: opts.keep_checkpoints,
    };
    std::thread::scope(|scope| {
        for _ in 0..opts.jobs.max(1).min(todo.len().max(1)) {
            scope.spawn(|| {
                let bar = multi.add(ProgressBar::new(1000));
                bar.set_style(
                    ProgressStyle::with_template("  {spinner} {prefix:.bold} {bar:20} {msg}")
                        .expect("static template"),
                );
                loop {
                    if stop.load(Ordering::SeqCst) {
                        break;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(spec) = todo.get(i) else { break };
                    // one owner per run: claim it, then look again, since another process may
                    // have finished it after this one read the plan's states
                    let dir = record::run_dir(&opts.out, &exp.name, &spec.id);
                    let lock = match lock::claim(&dir) {
                        Ok(Claim::Claimed(lock)) => lock,
                        Ok(Claim::Held) => {
                            overall.println(format!(
                                "{} {}: another process is simulating it; skipped",
                                spec.id, spec.label
                            ));
                            report.lock().expect("report").held += 1;
                            overall.inc(1);
                            continue;
                        }
                        Err(e) => {
                            overall.println(format!("{} {}: failed ({e})", spec.id, spec.label));
                            let mut r = report.lock().expect("report");
                            r.failed += 1;
                            r.ran.push((
                                spec.id.clone(),
                                spec.label.clone(),
                                RunStatus::Failed,
                                Some(e.to_string()),
                            ));
                            overall.inc(1);
                            continue;
                        }
                    };
                    if let st @ RunState::Ended(..) = record::run_state(&dir)
                        && !wanted(&st, opts)
                    {
                        report.lock().expect("report").skipped += 1;
                        overall.inc(1);
                        continue;
                    }
                    bar.set_prefix(format!("{} {}", &spec.id[..8], spec.label));
                    let total = spec.params.relax_time_s + spec.params.max_time_s;
                    // a drying run's bar moves through its states: the inflation, then one
                    // share per dryness state
                    let states = match spec.protocol {
                        Protocol::Drying => spec.params.dryness_states.len(),
                        Protocol::Inflation => 0,
                    };
                    let on_sample = |s: &crate::model::inflation::Sample| {
                        let share = 1.0 / (states + 1) as f64;
                        let done = if s.state == 0 {
                            (s.t_s / total).min(1.0) * share
                        } else {
                            s.state as f64 * share
                        };
                        bar.set_position((done * 1000.0) as u64);
                        let dry = if s.state > 0 {
                            format!(" state {}/{states} X/X0 = {:.3}", s.state, s.x_over_x0)
                        } else {
                            String::new()
                        };
                        bar.set_message(format!(
                            "t = {:.1} us {:?}{dry} P = {:.1} kPa MCE = {:+.2} %",
                            s.t_s * 1e6,
                            s.phase,
                            s.mean_pressure_pa / 1e3,
                            s.mce_percent
                        ));
                    };
                    let Execution { status, reason, .. } = execute::execute(&ctx, spec, &on_sample);
                    drop(lock);
                    {
                        let mut r = report.lock().expect("report");
                        match status {
                            RunStatus::Done => r.done += 1,
                            RunStatus::Unstable => r.unstable += 1,
                            RunStatus::BudgetExceeded => r.budget_exceeded += 1,
                            RunStatus::Failed => r.failed += 1,
                            RunStatus::Stopped => r.stopped += 1,
                        }
                        r.ran
                            .push((spec.id.clone(), spec.label.clone(), status, reason.clone()));
                    }
                    if status != RunStatus::Done {
                        overall.println(format!(
                            "{} {}: {} ({})",
                            spec.id,
                            spec.label,
                            status.name(),
                            reason.as_deref().unwrap_or("")
                        ));
                        if opts.fail_fast {
                            stop.store(true, Ordering::SeqCst);
                        }
                    }
                    overall.inc(1);
                }
                bar.finish_and_clear();
            });
        }
    });
    overall.finish_and_clear();
    Ok(report.into_inner().expect("report"))
}
