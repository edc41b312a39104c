//! The plan executor: which runs are done, which to run, on how many jobs and threads, with
//! progress bars; a failed or unstable run is recorded and the others go on.

use super::execute::{self, Context, Execution, RUNNING, RunStatus};
use crate::manifest::{Experiment, RunSpec};
use crate::record::schemas::{PLAN, param_kind};
use crate::record::table::{ColumnDoc, Table, Values};
use crate::record::{self};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The state of one run as the records show it.
#[derive(Clone, Debug, PartialEq)]
pub enum RunState {
    Pending,
    /// A live process is running it (pid).
    Running(u32),
    /// A process started it and is gone: it will be redone.
    Interrupted,
    Done,
    Unstable(String),
    BudgetExceeded(String),
    Failed(String),
    Stopped(String),
}

impl RunState {
    pub fn name(&self) -> &'static str {
        match self {
            RunState::Pending => "pending",
            RunState::Running(_) => "running",
            RunState::Interrupted => "interrupted",
            RunState::Done => "done",
            RunState::Unstable(_) => "unstable",
            RunState::BudgetExceeded(_) => "budget_exceeded",
            RunState::Failed(_) => "failed",
            RunState::Stopped(_) => "stopped",
        }
    }
}

/// Reads a run's state from its folder.
pub fn run_state(dir: &Path) -> RunState {
    if let Ok(text) = std::fs::read_to_string(dir.join("run.json"))
        && let Ok(v) = serde_json::from_str::<serde_json::Value>(&text)
    {
        let reason = v["reason"].as_str().unwrap_or_default().to_string();
        return match v["status"].as_str() {
            Some("done") => RunState::Done,
            Some("unstable") => RunState::Unstable(reason),
            Some("budget_exceeded") => RunState::BudgetExceeded(reason),
            Some("failed") => RunState::Failed(reason),
            Some("stopped") => RunState::Stopped(reason),
            _ => RunState::Pending,
        };
    }
    if let Ok(text) = std::fs::read_to_string(dir.join(RUNNING)) {
        let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
        let pid = v["pid"].as_u64().unwrap_or(0) as u32;
        let same_host = v["host"].as_str() == Some(&crate::record::provenance::host());
        if same_host
            && pid != 0
            && Path::new(&format!("/proc/{pid}")).exists()
            && pid != std::process::id()
        {
            return RunState::Running(pid);
        }
        return RunState::Interrupted;
    }
    RunState::Pending
}

/// `plan.parquet`: one row per run with every parameter as a `p_<key>` column.
pub fn write_plan(exp: &Experiment, out: &Path) -> std::io::Result<PathBuf> {
    let mut schema: Vec<ColumnDoc> = PLAN.to_vec();
    let infos = crate::model::params::Params::info();
    let defaults = crate::model::params::Params::default();
    // column names must be 'static: leak the few dozen short strings once per call
    for info in &infos {
        let name: &'static str =
            Box::leak(format!("p_{}", info.key.replace('-', "_")).into_boxed_str());
        let kind = param_kind(&defaults.get(info.key).unwrap_or_default(), info.choices);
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
            "material": r.material,
            "ablation": r.ablation,
            "varying": r.varying.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" "),
        });
        for (k, v) in r.params.entries() {
            let col = format!("p_{}", k.replace('-', "_"));
            row[&col] = match v.as_str() {
                "true" => serde_json::Value::Bool(true),
                "false" => serde_json::Value::Bool(false),
                _ => v
                    .parse::<u64>()
                    .ok()
                    .filter(|_| !v.contains(['e', '.']))
                    .map(serde_json::Value::from)
                    .or_else(|| v.parse::<f64>().ok().map(serde_json::Value::from))
                    .unwrap_or(serde_json::Value::String(v.clone())),
            };
        }
        t.push_json(&row);
    }
    // a u64 parameter whose JSON became f64 would be null: keep integer columns integer
    for (c, col) in schema.iter().zip(&t.cols) {
        if let Values::U64(v) = col {
            debug_assert!(v.iter().all(Option::is_some), "{}", c.name);
        }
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
}

#[derive(Clone, Debug, Default)]
pub struct Report {
    pub done: usize,
    pub unstable: usize,
    pub budget_exceeded: usize,
    pub failed: usize,
    pub stopped: usize,
    /// Already done (or recorded unstable/failed) before this invocation.
    pub skipped: usize,
    /// Runs this invocation simulated, with their outcome.
    pub ran: Vec<(String, String, RunStatus, Option<String>)>,
}

impl Report {
    pub fn any_not_done(&self) -> bool {
        self.unstable + self.budget_exceeded + self.failed + self.stopped > 0
    }
}

/// Which runs of the plan this invocation should simulate.
pub fn select<'a>(exp: &'a Experiment, opts: &RunOptions) -> (Vec<&'a RunSpec>, usize) {
    let mut todo = Vec::new();
    let mut skipped = 0;
    for r in &exp.runs {
        if !opts.only.is_empty() && !opts.only.iter().any(|o| r.id.starts_with(o.as_str())) {
            continue;
        }
        let dir = record::run_dir(&opts.out, &exp.name, &r.id);
        match run_state(&dir) {
            RunState::Done => skipped += 1,
            RunState::Unstable(_)
            | RunState::BudgetExceeded(_)
            | RunState::Failed(_)
            | RunState::Stopped(_)
                if !opts.retry_failed =>
            {
                skipped += 1
            }
            RunState::Running(_) => skipped += 1,
            _ => todo.push(r),
        }
    }
    (todo, skipped)
}

pub fn run_experiment(exp: &Experiment, opts: &RunOptions) -> std::io::Result<Report> {
    write_plan(exp, &opts.out)?;
    let (todo, skipped) = select(exp, opts);
    let report = Mutex::new(Report {
        skipped,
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
                    bar.set_prefix(format!("{} {}", &spec.id[..8], spec.label));
                    let total = spec.params.relax_time_s + spec.params.max_time_s;
                    // a drying run's bar moves through its states: the inflation, then one
                    // share per dryness state
                    let states = match spec.protocol {
                        crate::manifest::resolve::Protocol::Drying => {
                            spec.params.dryness_states.len()
                        }
                        crate::manifest::resolve::Protocol::Inflation => 0,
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
