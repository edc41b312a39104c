//! `harness`: parse, call, map errors to exit codes (2 = bad input, 1 = a run did not end done,
//! 0 = every run done).

use cellsph::bench;
use cellsph::cli::{
    BenchScene, Cli, ExpandArgs, QueryArgs, QueryFormat, ReportArgs, RunArgs, SimulateArgs,
    SlurmTaskArgs, SubmitArgs, SummaryFormat, Verb,
};
use cellsph::manifest::resolve::{Protocol, Scene};
use cellsph::manifest::{self, Experiment, Recording, RunSpec};
use cellsph::model::params::Params;
use cellsph::record;
use cellsph::runner::plan::{self, RunOptions, RunState};
use cellsph::runner::{self, single};
use clap::Parser;
use std::io::Write;
use std::process::ExitCode;

// large particle arrays and neighbour lists on transparent huge pages (see huge_pages.rs)
#[global_allocator]
static ALLOC: cellsph::huge_pages::HugePages = cellsph::huge_pages::HugePages;

fn bad_input(errs: &[String]) -> ExitCode {
    for e in errs {
        eprintln!("error: {e}");
    }
    ExitCode::from(2)
}

/// Writes to stdout; a closed pipe (`| head`) is not an error worth a panic.
fn emit(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|_| out.flush());
}

fn load(path: &std::path::Path) -> Result<Experiment, ExitCode> {
    manifest::load(path).map_err(|diags| {
        let n = diags.len();
        for d in &diags {
            eprintln!("error: {d}");
        }
        eprintln!(
            "{n} problem{} in {}; nothing was simulated",
            if n == 1 { "" } else { "s" },
            path.display()
        );
        ExitCode::from(2)
    })
}

fn expand(args: ExpandArgs) -> ExitCode {
    let exp = match load(&args.manifest) {
        Ok(e) => e,
        Err(c) => return c,
    };
    let mut text = format!(
        "{:<16}  {:<6}  {:<40}  {}\n",
        "run_id", "scene", "label", "terms"
    );
    let mut warned = 0;
    for r in &exp.runs {
        let dries = r.protocol == Protocol::Drying;
        let terms = cellsph::scene::term_names(&r.params, r.scene.n_cells(), dries).join(",");
        text.push_str(&format!(
            "{:<16}  {:<6}  {:<40}  {terms}\n",
            r.id,
            r.scene.name(),
            r.label
        ));
        // a warning, not a refusal: a stability study runs such steps on purpose
        for w in cellsph::scene::limits_from_mesh(&r.params).warnings() {
            eprintln!("warning: {} {}: {w}", r.id, r.label);
            warned += 1;
        }
    }
    emit(&text);
    if warned > 0 {
        eprintln!(
            "{warned} time-step warning(s): the runs will go ahead; a step above half a limit may end them unstable"
        );
    }
    match plan::write_plan(&exp, &args.out) {
        Ok(path) => {
            eprintln!(
                "{} runs; plan written to {}",
                exp.runs.len(),
                path.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: writing the plan: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(args: RunArgs) -> ExitCode {
    let exp = match load(&args.manifest) {
        Ok(e) => e,
        Err(c) => return c,
    };
    let cores = runner::cores();
    let jobs = args.jobs.max(1);
    let threads = args.threads.unwrap_or((cores / jobs).max(1));
    if jobs * threads > cores && !args.oversubscribe {
        return bad_input(&[format!(
            "--jobs {jobs} x --threads {threads} = {} is more than the {cores} cores (add --oversubscribe to allow it)",
            jobs * threads
        )]);
    }
    let opts = RunOptions {
        jobs,
        threads,
        only: args.only,
        fail_fast: args.fail_fast,
        retry_failed: args.retry_failed,
        out: args.out,
        progress: !args.quiet,
    };
    match plan::run_experiment(&exp, &opts) {
        Ok(r) => {
            eprintln!(
                "{}: {} done, {} unstable, {} budget exceeded, {} failed, {} stopped this time; {} already recorded",
                exp.name, r.done, r.unstable, r.budget_exceeded, r.failed, r.stopped, r.skipped
            );
            if r.any_not_done() {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn status(args: ExpandArgs) -> ExitCode {
    let exp = match load(&args.manifest) {
        Ok(e) => e,
        Err(c) => return c,
    };
    let mut counts: std::collections::BTreeMap<&str, usize> = Default::default();
    let mut lines = String::new();
    for r in &exp.runs {
        let st = plan::run_state(&record::run_dir(&args.out, &exp.name, &r.id));
        *counts.entry(st.name()).or_default() += 1;
        match &st {
            RunState::Unstable(why) | RunState::Failed(why) | RunState::Stopped(why) => {
                lines.push_str(&format!("  {} {} {}: {why}\n", r.id, r.label, st.name()))
            }
            RunState::Running(pid) => {
                lines.push_str(&format!("  {} {} running (pid {pid})\n", r.id, r.label))
            }
            _ => {}
        }
    }
    let mut text = format!("{}: {} runs\n", exp.name, exp.runs.len());
    for s in [
        "pending",
        "interrupted",
        "running",
        "done",
        "unstable",
        "budget_exceeded",
        "failed",
        "stopped",
    ] {
        text.push_str(&format!(
            "  {s:<12} {}\n",
            counts.get(s).copied().unwrap_or(0)
        ));
    }
    text.push_str(&lines);
    if let Some(slurm) = cellsph::slurm::status::section(&exp, &args.out) {
        text.push_str(&slurm);
    }
    emit(&text);
    ExitCode::SUCCESS
}

fn slurm_error(e: cellsph::slurm::Error) -> ExitCode {
    match e {
        cellsph::slurm::Error::BadInput(errs) => bad_input(&errs),
        cellsph::slurm::Error::Failed(msg) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
    }
}

fn submit(args: SubmitArgs) -> ExitCode {
    let exp = match load(&args.manifest) {
        Ok(e) => e,
        Err(c) => return c,
    };
    match cellsph::slurm::submit::submit(&exp, &args) {
        Ok(text) => {
            emit(&text);
            ExitCode::SUCCESS
        }
        Err(e) => slurm_error(e),
    }
}

fn slurm_task(args: SlurmTaskArgs) -> ExitCode {
    match cellsph::slurm::task::run_task(&args) {
        Ok(runner::execute::RunStatus::Done) => ExitCode::SUCCESS,
        Ok(_) => ExitCode::from(1),
        Err(e) => slurm_error(e),
    }
}

fn simulate(args: SimulateArgs) -> ExitCode {
    let p = match args.params.resolve() {
        Ok(p) => p,
        Err(e) => return bad_input(&[e]),
    };
    let errs = p.validate();
    if !errs.is_empty() {
        return bad_input(&errs);
    }
    let threads = args.threads.unwrap_or_else(runner::cores).max(1);
    let scene = Scene::ALL[Scene::NAMES
        .iter()
        .position(|n| *n == args.scene)
        .unwrap_or(0)];
    let protocol = Protocol::ALL[Protocol::NAMES
        .iter()
        .position(|n| *n == args.protocol)
        .unwrap_or(0)];
    let spec = RunSpec::with_scene(
        p,
        scene,
        protocol,
        Recording {
            frames: vec![],
            fields: vec![],
        },
    );
    let exp = Experiment {
        name: "simulate".into(),
        description: "one run from the flags of harness simulate".into(),
        file: "<flags>".into(),
        axes: vec![],
        runs: vec![spec.clone()],
    };
    let dir = record::run_dir(&args.out, &exp.name, &spec.id);
    if args.force {
        let _ = std::fs::remove_file(dir.join("run.json"));
    }
    let opts = RunOptions {
        jobs: 1,
        threads,
        only: vec![],
        fail_fast: false,
        retry_failed: true,
        out: args.out.clone(),
        progress: args.summary == SummaryFormat::Text,
    };
    if let Err(e) = plan::run_experiment(&exp, &opts) {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    let record: serde_json::Value = match std::fs::read_to_string(dir.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
    {
        Some(v) => v,
        None => {
            eprintln!("error: the run left no run.json in {}", dir.display());
            return ExitCode::from(1);
        }
    };
    let mut summary = record["summary"].clone();
    if summary.is_null() {
        summary = serde_json::json!({ "status": record["status"], "reason": record["reason"] });
    }
    summary["run_id"] = record["run_id"].clone();
    summary["records"] = serde_json::Value::String(dir.display().to_string());
    match args.summary {
        SummaryFormat::Json => emit(&format!("{summary}\n")),
        SummaryFormat::Text => emit(&single::summary_text(&summary)),
    }
    if record["status"] == "done" {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

fn query(args: QueryArgs) -> ExitCode {
    let dir = if args.path.is_file() {
        match load(&args.path) {
            Ok(e) => args.out.join(&e.name),
            Err(c) => return c,
        }
    } else {
        args.path.clone()
    };
    let outputs = match cellsph::analysis::Outputs::open(&dir) {
        Ok(o) => o,
        Err(e) => return bad_input(&[e]),
    };
    let mut df = match outputs.query(&args.sql) {
        Ok(df) => df,
        Err(e) => return bad_input(&[format!("query: {e}")]),
    };
    use polars::prelude::{CsvWriter, ParquetWriter, SerWriter};
    let result = match (args.format, &args.output) {
        (QueryFormat::Parquet, None) => {
            return bad_input(&["--format parquet needs --output FILE".into()]);
        }
        (QueryFormat::Parquet, Some(path)) => std::fs::File::create(path)
            .map_err(|e| e.to_string())
            .and_then(|f| {
                ParquetWriter::new(f)
                    .finish(&mut df)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            }),
        (QueryFormat::Csv, path) => {
            let mut buf = Vec::new();
            CsvWriter::new(&mut buf)
                .include_header(true)
                .finish(&mut df)
                .map_err(|e| e.to_string())
                .and_then(|_| match path {
                    Some(p) => std::fs::write(p, &buf).map_err(|e| e.to_string()),
                    None => {
                        emit(&String::from_utf8_lossy(&buf));
                        Ok(())
                    }
                })
        }
        (QueryFormat::Table, path) => {
            let text = format!("{df}\n");
            match path {
                Some(p) => std::fs::write(p, text).map_err(|e| e.to_string()),
                None => {
                    emit(&text);
                    Ok(())
                }
            }
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn report(args: ReportArgs) -> ExitCode {
    let mut exps = Vec::new();
    for m in &args.manifests {
        match load(m) {
            Ok(e) => exps.push(e),
            Err(c) => return c,
        }
    }
    let inputs = cellsph::report::ReportInputs {
        runs_dir: &args.out,
        reports_dir: &args.reports,
        data_dir: &args.data,
    };
    for exp in &exps {
        match cellsph::report::write(exp, &inputs) {
            Ok(files) => {
                for f in files {
                    eprintln!("wrote {}", f.display());
                }
            }
            Err(e) => {
                eprintln!("error: {}: {e}", exp.name);
                return ExitCode::from(1);
            }
        }
    }
    // several experiments together: one error-against-run-time table over all their runs
    if exps.len() > 1 {
        match cellsph::report::write_all(&exps, &inputs) {
            Ok(files) => files
                .iter()
                .for_each(|f| eprintln!("wrote {}", f.display())),
            Err(e) => {
                eprintln!("error: reports/all: {e}");
                return ExitCode::from(1);
            }
        }
    }
    ExitCode::SUCCESS
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.verb {
        Verb::Expand(a) => expand(a),
        Verb::Run(a) => run(a),
        Verb::Status(a) => status(a),
        Verb::Simulate(a) => simulate(a),
        Verb::Query(a) => query(a),
        Verb::Report(a) => report(a),
        Verb::Submit(a) => submit(a),
        Verb::SlurmTask(a) => slurm_task(a),
        Verb::Schema => {
            use cellsph::record::schemas::{FRAME_FIELDS, FRAMES, PLAN, SERIES, STATES, markdown};
            let mut text = String::new();
            for (name, schema) in [
                ("series.parquet", SERIES),
                ("states.parquet", STATES),
                ("frames.parquet", FRAMES),
                ("plan.parquet", PLAN),
            ] {
                text.push_str(&format!("#### `{name}`\n\n{}\n", markdown(schema)));
                if name == "frames.parquet" {
                    text.push_str("Optional frame columns, present when `recording.fields` asks for them:\n\n");
                    let all: Vec<_> = FRAME_FIELDS
                        .iter()
                        .flat_map(|(_, c)| c.iter().copied())
                        .collect();
                    text.push_str(&markdown(&all));
                    text.push('\n');
                }
            }
            emit(&text);
            ExitCode::SUCCESS
        }
        Verb::Params(args) => {
            let text = if args.markdown {
                Params::markdown_table()
            } else {
                let d = Params::default();
                Params::info()
                    .iter()
                    .map(|info| {
                        format!(
                            "{:<24} {:>14} {:<12} {}\n",
                            info.key,
                            d.get(info.key).unwrap_or_default(),
                            info.unit,
                            info.doc.trim()
                        )
                    })
                    .collect()
            };
            emit(&text);
            ExitCode::SUCCESS
        }
        Verb::Bench(args) => {
            let p = match args.params.resolve() {
                Ok(p) => p,
                Err(e) => return bad_input(&[e]),
            };
            let threads = args.threads.unwrap_or_else(runner::cores).max(1);
            // the step runs on a worker of the pool, as in `harness run`: parallel regions then
            // start without waking a thread from outside the pool
            let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
                Ok(p) => p,
                Err(e) => return bad_input(&[format!("cannot start {threads} threads: {e}")]),
            };
            let warmup = args.warmup.unwrap_or(match args.scene {
                BenchScene::Cell => 2000,
                BenchScene::DamBreak => 10,
            });
            let out = if args.scaling {
                // both pools are the measurement's own: build and warm up outside them
                pool.install(|| match args.scene {
                    BenchScene::Cell => bench::cell_system(&p, args.cells, warmup),
                    BenchScene::DamBreak => Ok(bench::dam_break_system(args.n as usize, warmup)),
                })
                .and_then(|mut sys| {
                    let mut v = bench::thread_scaling(
                        &mut sys,
                        threads,
                        args.steps,
                        args.blocks as usize,
                        args.profile,
                    )?;
                    v["scene"] = serde_json::json!(match args.scene {
                        BenchScene::Cell => "cell",
                        BenchScene::DamBreak => "dam-break",
                    });
                    v["warmup_steps"] = serde_json::json!(warmup);
                    Ok(v)
                })
            } else {
                pool.install(|| match args.scene {
                    BenchScene::Cell => {
                        bench::bench_cell(&p, args.cells, warmup, args.steps, threads, args.profile)
                    }
                    BenchScene::DamBreak => Ok(bench::bench_dam_break(
                        args.n as usize,
                        warmup,
                        args.steps,
                        threads,
                        args.profile,
                    )),
                })
            };
            match out {
                Ok(v) => {
                    match args.summary {
                        SummaryFormat::Json => emit(&format!("{v}\n")),
                        SummaryFormat::Text => emit(
                            &v.as_object()
                                .expect("object")
                                .iter()
                                .map(|(k, x)| format!("{k:>32}: {x}\n"))
                                .collect::<String>(),
                        ),
                    }
                    ExitCode::SUCCESS
                }
                Err(errs) => bad_input(&errs),
            }
        }
    }
}
