//! The plan executor: which runs are done, which to run, on how many jobs and threads, with
//! progress bars; a failed or unstable run is recorded and the others go on.

use super::execute::{self, Context, Execution};
use super::fresh;
use crate::manifest::{Experiment, Protocol, RunSpec};
use crate::record::lock::{self, Claim};
use crate::record::schemas::{PLAN, param_kind};
use crate::record::table::{ColumnDoc, Kind, Table};
use crate::record::{self, RunState, RunStatus};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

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

/// A run's expected cost, particles x steps, for the order runs are taken in: the particles of
/// its cells, and the steps of its inflation's shortest span plus 25 us per dryness state (a
/// state of the apple cell takes 10-70 us, drain and relaxation). Only the order it gives counts.
pub fn expected_cost(spec: &RunSpec) -> f64 {
    let p = &spec.params;
    let particles = (p.n_wall + p.n_fluid) as f64 * spec.scene.n_cells() as f64;
    let states = match spec.protocol {
        Protocol::Drying => p.dryness_states.len() as f64,
        Protocol::Inflation => 0.0,
    };
    let t = p.relax_time_s + p.min_time_s.max(p.mce_window_at_s) + 25e-6 * states;
    particles * t / p.dt_s
}

/// Orders the runs longest first (stable: the plan's order among equals), so that jobs share
/// the work evenly and the longest run is not the one left alone at the end: with 2 jobs, the
/// aggregates study's three quads taken last left one core idle for a whole quad.
fn longest_first(todo: &mut [&RunSpec]) {
    todo.sort_by(|a, b| expected_cost(b).total_cmp(&expected_cost(a)));
}

/// The runs left to take, and the fresh states being inflated right now (runner/fresh.rs): a job
/// takes the first run left whose fresh state no other job is inflating at the moment (that run
/// takes it up once it is shared, instead of inflating it a second time side by side), and only
/// when every run left waits for one, the first of them.
struct Queue {
    /// Each run's shared fresh state, if it dries.
    fresh: Vec<Option<PathBuf>>,
    taken: Vec<bool>,
    /// The fresh states the runs being simulated are inflating (not yet shared).
    inflating: Vec<PathBuf>,
}

/// A run taken from the [`Queue`]: when it is dropped (the run is over, or passed over), its
/// fresh state no longer counts as being inflated.
struct Taken<'q> {
    queue: &'q Mutex<Queue>,
    index: usize,
}

impl Queue {
    fn new(todo: &[&RunSpec], out: &Path, experiment: &str) -> Queue {
        Queue {
            fresh: todo
                .iter()
                .map(|s| fresh::key(s).map(|k| fresh::path(out, experiment, &k)))
                .collect(),
            taken: vec![false; todo.len()],
            inflating: Vec::new(),
        }
    }

    fn take(queue: &Mutex<Queue>) -> Option<Taken<'_>> {
        let mut q = queue.lock().expect("queue");
        // a fresh state shared since no longer waits to be
        q.inflating.retain(|p| !p.exists());
        let left = |i: &usize| !q.taken[*i];
        let waits = |i: &usize| {
            q.fresh[*i]
                .as_ref()
                .is_some_and(|p| q.inflating.contains(p))
        };
        let n = q.taken.len();
        let index = (0..n)
            .filter(left)
            .find(|i| !waits(i))
            .or_else(|| (0..n).find(left))?;
        q.taken[index] = true;
        if let Some(p) = q.fresh[index].clone()
            && !p.exists()
        {
            q.inflating.push(p);
        }
        Some(Taken { queue, index })
    }
}

impl Drop for Taken<'_> {
    fn drop(&mut self) {
        let mut q = self.queue.lock().expect("queue");
        if let Some(p) = q.fresh[self.index].clone()
            && let Some(k) = q.inflating.iter().position(|x| *x == p)
        {
            q.inflating.remove(k);
        }
    }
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
        mut todo,
        skipped,
        held,
    } = select(exp, opts);
    longest_first(&mut todo);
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
    let queue = Mutex::new(Queue::new(&todo, &opts.out, &exp.name));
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
                    let Some(taken) = Queue::take(&queue) else {
                        break;
                    };
                    let spec = todo[taken.index];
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
    // the shared fresh states go once no run of the plan is left to take one up
    if !opts.keep_checkpoints {
        fresh::clear_when_over(&opts.out, exp);
    }
    Ok(report.into_inner().expect("report"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifest::{Material, Recording};
    use crate::model::params::Params;
    use crate::scene::Scene;

    fn spec(id: &str, scene: Scene, protocol: Protocol, p: Params) -> RunSpec {
        RunSpec {
            id: id.into(),
            label: id.into(),
            scene,
            protocol,
            material: Material::apple(),
            params: p,
            recording: Recording::none(),
            varying: Vec::new(),
            ablation: None,
        }
    }

    #[test]
    fn runs_are_taken_longest_first_and_equals_in_the_plans_order() {
        let d = Params::default;
        let small_dt = Params { dt_s: 1e-9, ..d() };
        // the aggregates study's order (singles, pairs, quads, three seeds each), an inflation and
        // an inflation at a quarter of the step
        let mut runs = Vec::new();
        for (scene, name) in [(Scene::Single, "s"), (Scene::Pair, "p"), (Scene::Quad, "q")] {
            for seed in 1..=3 {
                runs.push(spec(&format!("{name}{seed}"), scene, Protocol::Drying, d()));
            }
        }
        runs.push(spec("i", Scene::Single, Protocol::Inflation, d()));
        runs.push(spec("i-dt", Scene::Single, Protocol::Inflation, small_dt));
        let mut todo: Vec<&RunSpec> = runs.iter().collect();
        longest_first(&mut todo);
        let order: Vec<&str> = todo.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(
            order,
            [
                "q1", "q2", "q3", "p1", "p2", "p3", "s1", "s2", "s3", "i-dt", "i"
            ]
        );
        // the cost is particles x steps: a quad four singles, a step a quarter as long four times
        let (s, q) = (expected_cost(&runs[0]), expected_cost(&runs[6]));
        assert!((q / s - 4.0).abs() < 1e-12);
        let (i, idt) = (expected_cost(&runs[9]), expected_cost(&runs[10]));
        assert!((idt / i - 4.0).abs() < 1e-12);
    }
}
