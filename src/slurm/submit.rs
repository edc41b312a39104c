//! `harness submit MANIFEST --slurm`: choose the runs that are neither done nor already queued,
//! freeze the submission (manifest copy, index, scripts), then queue the arrays and the report
//! job. Slurm only runs the tasks; which runs are done is still the harness's call (run.json).

use super::Error;
use super::quote::{self, sh_line};
use super::scheduler;
use super::script::{self, Directives, Paths};
use super::submission::{self, Entry, Index, Jobs};
use crate::manifest::{self, Experiment, RunSpec};
use crate::record::{self, RunState, RunStatus, provenance};
use crate::runner::plan;
use std::path::{Component, Path, PathBuf};

/// The options of `harness submit` beyond its folders: the `#SBATCH` directives of every script
/// and how the runs are chosen and queued.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct SubmitOptions {
    /// Partition (or comma-separated partitions) to submit to: #SBATCH --partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each task and of the report job: #SBATCH --time (MIN, MIN:SEC, H:MIN:SEC,
    /// D-H, D-H:MIN or D-H:MIN:SEC).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs of each task: #SBATCH --cpus-per-task; a run uses that many threads.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub cpus_per_task: u32,
    /// Memory of each task: #SBATCH --mem (e.g. 4000, 4000M, 4G).
    #[arg(long)]
    pub mem: Option<String>,
    /// Account to charge: #SBATCH --account.
    #[arg(long)]
    pub account: Option<String>,
    /// An extra directive written as `#SBATCH LINE` in every script, e.g. --sbatch=--qos=short
    /// (repeat for several).
    #[arg(long = "sbatch", value_name = "LINE", allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
    /// Seconds before its time limit at which Slurm signals a task (#SBATCH
    /// --signal=B:USR1@SECONDS): the task then checkpoints its run and ends, and the next
    /// submission resumes it. 0: no signal (a task killed at its limit resumes from its last
    /// checkpoint).
    #[arg(long, value_name = "SECONDS", default_value_t = 120)]
    pub signal_lead: u32,
    /// At most K tasks at once (--array=...%K); when the grid needs several arrays, each
    /// starts after the one before it ended, so K holds for the whole grid.
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
    pub max_parallel: Option<u32>,
    /// Most tasks in one array [default: MaxArraySize from `scontrol show config`]; a larger
    /// grid goes out as several arrays.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub max_array_size: Option<u64>,
    /// The harness executable the batch scripts call [default: this one].
    #[arg(long, value_name = "PATH")]
    pub harness: Option<PathBuf>,
    /// Also submit the runs recorded as unstable, failed or stopped.
    #[arg(long)]
    pub retry_failed: bool,
    /// Print the index and the batch scripts; write nothing and submit nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// The files and folders of a submission, as given on the command line.
pub struct Places<'a> {
    /// The manifest checked (its copy is what the tasks read).
    pub manifest: &'a Path,
    /// Where the tasks record their runs.
    pub out: &'a Path,
    /// Where the report job writes, and the reference data it reads.
    pub reports: &'a Path,
    pub data: &'a Path,
}

/// Arrays of at most this many tasks when the cluster cannot be asked (`--dry-run` off-cluster):
/// Slurm's default MaxArraySize.
const DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

fn directives(args: &SubmitOptions) -> Result<Directives, Vec<String>> {
    let mut errs = Vec::new();
    let mut keep = |r: Result<(), String>| {
        if let Err(e) = r {
            errs.push(e);
        }
    };
    if let Some(v) = &args.partition {
        keep(quote::check_word("--partition", v));
    }
    if let Some(v) = &args.account {
        keep(quote::check_word("--account", v));
    }
    if let Some(v) = &args.time {
        keep(quote::check_time(v));
    }
    if let Some(v) = &args.mem {
        keep(quote::check_mem(v));
    }
    for v in &args.sbatch {
        keep(quote::check_extra(v));
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    Ok(Directives {
        partition: args.partition.clone(),
        time: args.time.clone(),
        cpus_per_task: args.cpus_per_task,
        mem: args.mem.clone(),
        account: args.account.clone(),
        extra: args.sbatch.clone(),
        signal_lead: args.signal_lead,
    })
}

/// The runs of the plan this submit queues, and why the others are left out.
#[derive(Default)]
struct Selection<'a> {
    todo: Vec<&'a RunSpec>,
    done: usize,
    /// Recorded unstable, failed or stopped (left out unless --retry-failed).
    recorded: usize,
    /// Pending or running in a job of an earlier submission.
    queued: usize,
    /// Being simulated by a live process on this host.
    running_here: usize,
}

fn select<'a>(
    exp: &'a Experiment,
    out: &Path,
    retry_failed: bool,
    dry_run: bool,
) -> Result<Selection<'a>, Error> {
    let subs = submission::list(&submission::slurm_dir(out, &exp.name));
    let placements = submission::latest_placements(&subs);
    let mut jobs: Vec<String> = placements.values().map(|p| p.job.clone()).collect();
    jobs.sort();
    jobs.dedup();
    let states = if jobs.is_empty() {
        Default::default()
    } else if scheduler::on_path("squeue") {
        scheduler::task_states(&jobs).map_err(Error::Failed)?
    } else if dry_run {
        eprintln!(
            "note: squeue is not on the PATH; runs queued by earlier submissions are counted as not queued"
        );
        Default::default()
    } else {
        return Err(Error::Failed(
            "squeue is not on the PATH: cannot tell which runs are already queued".into(),
        ));
    };
    let mut s = Selection::default();
    for r in &exp.runs {
        let queued = placements.get(&r.id).is_some_and(|p| {
            states
                .get(&(p.job.clone(), Some(p.task)))
                .is_some_and(|st| st.is_active())
        });
        match record::run_state(&record::run_dir(out, &exp.name, &r.id)) {
            RunState::Ended(RunStatus::Done, _) => s.done += 1,
            _ if queued => s.queued += 1,
            RunState::Running(_) => s.running_here += 1,
            RunState::Ended(..) if !retry_failed => s.recorded += 1,
            _ => s.todo.push(r),
        }
    }
    Ok(s)
}

fn utf8<'a>(flag: &str, p: &'a Path, errs: &mut Vec<String>) -> &'a str {
    p.to_str().unwrap_or_else(|| {
        errs.push(format!(
            "{flag} {}: the path is not UTF-8, which batch scripts and index.json need",
            p.display()
        ));
        ""
    })
}

/// The absolute paths a submission writes into its scripts and index.
struct Resolved {
    cwd: PathBuf,
    out: PathBuf,
    reports: PathBuf,
    data: PathBuf,
    harness: PathBuf,
    /// The manifest as given (the report job names it so).
    manifest_arg: String,
}

/// Every path made absolute against the working directory, and each checked to be UTF-8.
fn resolve_paths(at: &Places, opts: &SubmitOptions) -> Result<Resolved, Error> {
    let cwd = std::env::current_dir()
        .map_err(|e| Error::Failed(format!("the working directory: {e}")))?;
    let abs = |p: &Path| -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            cwd.join(p)
        }
    };
    let harness = match &opts.harness {
        Some(h) => abs(h),
        None => std::env::current_exe()
            .map_err(|e| Error::Failed(format!("cannot find this executable: {e}")))?,
    };
    let r = Resolved {
        out: abs(at.out),
        reports: abs(at.reports),
        data: abs(at.data),
        harness,
        manifest_arg: String::new(),
        cwd: cwd.clone(),
    };
    let mut errs = Vec::new();
    let manifest_arg = utf8("MANIFEST", at.manifest, &mut errs).to_string();
    for (flag, p) in [
        ("--out", &r.out),
        ("--reports", &r.reports),
        ("--data", &r.data),
        ("--harness", &r.harness),
        ("the working directory", &r.cwd),
    ] {
        utf8(flag, p, &mut errs);
    }
    if !errs.is_empty() {
        return Err(Error::BadInput(errs));
    }
    Ok(Resolved { manifest_arg, ..r })
}

/// The manifest's text, checked to be the one `exp` was expanded from (the tasks read this copy).
fn frozen_text(manifest: &Path, exp: &Experiment) -> Result<String, Error> {
    let text = std::fs::read_to_string(manifest)
        .map_err(|e| Error::BadInput(vec![format!("{}: {e}", manifest.display())]))?;
    let same = manifest::load_str(manifest, &text).is_ok_and(|again| {
        again
            .runs
            .iter()
            .map(|r| &r.id)
            .eq(exp.runs.iter().map(|r| &r.id))
    });
    if !same {
        return Err(Error::Failed(format!(
            "{} changed while it was being submitted; submit again",
            manifest.display()
        )));
    }
    Ok(text)
}

/// The most tasks one array may have: `--max-array-size`, else the cluster's MaxArraySize.
fn array_limit(opts: &SubmitOptions) -> Result<usize, Error> {
    let max_array = match opts.max_array_size {
        Some(n) => n as usize,
        None => match scheduler::max_array_size() {
            Ok(n) => n,
            Err(e) if opts.dry_run => {
                eprintln!("note: {e}; assuming MaxArraySize = {DEFAULT_MAX_ARRAY_SIZE}");
                DEFAULT_MAX_ARRAY_SIZE
            }
            Err(e) => return Err(Error::Failed(e)),
        },
    };
    if max_array == 0 {
        return Err(Error::Failed(
            "the cluster's MaxArraySize is 0: job arrays are off".into(),
        ));
    }
    Ok(max_array)
}

/// A submission made up but not yet written or queued.
struct Prepared<'a> {
    number: usize,
    dir: PathBuf,
    chunks: Vec<&'a [&'a RunSpec]>,
    index: Index,
    scripts: Vec<String>,
    report: String,
    /// One line: what is submitted and what is left out.
    summary: String,
}

fn prepare<'a>(
    exp: &Experiment,
    r: &Resolved,
    opts: &SubmitOptions,
    sel: &'a Selection<'a>,
    max_array: usize,
    left_out: &str,
) -> Result<Prepared<'a>, Error> {
    let directives = directives(opts).map_err(Error::BadInput)?;
    let chunks: Vec<&[&RunSpec]> = sel.todo.chunks(max_array).collect();
    let sdir = submission::slurm_dir(&r.out, &exp.name);
    let (number, dir) = if opts.dry_run {
        let n = submission::next_number(&sdir);
        (n, sdir.join(n.to_string()))
    } else {
        submission::create(&sdir).map_err(|e| Error::Failed(format!("{}: {e}", sdir.display())))?
    };
    let index = Index {
        experiment: exp.name.clone(),
        manifest: r.manifest_arg.clone(),
        cwd: r.cwd.to_string_lossy().into_owned(),
        out: r.out.to_string_lossy().into_owned(),
        created_at: provenance::now_rfc3339(),
        arrays: chunks
            .iter()
            .map(|c| {
                c.iter()
                    .map(|r| Entry {
                        run_id: r.id.clone(),
                        label: r.label.clone(),
                    })
                    .collect()
            })
            .collect(),
    };
    let paths = Paths {
        harness: &r.harness,
        cwd: &r.cwd,
        submission: &dir,
    };
    let scripts = chunks
        .iter()
        .enumerate()
        .map(|(k, c)| {
            script::array(
                &exp.name,
                k,
                c.len(),
                opts.max_parallel,
                &directives,
                &paths,
            )
        })
        .collect();
    let report = script::report(
        &exp.name,
        &r.manifest_arg,
        &r.reports,
        &r.data,
        &r.out,
        &directives,
        &paths,
    );
    let plural =
        |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let summary = format!(
        "{}: {} as {} ({left_out})",
        exp.name,
        plural(sel.todo.len(), "run", "runs"),
        plural(chunks.len(), "array", "arrays"),
    );
    Ok(Prepared {
        number,
        dir,
        chunks,
        index,
        scripts,
        report,
        summary,
    })
}

/// The sbatch options of array `k`: with a throttle, array k waits for array k-1 (`prev`), so
/// the throttle holds across arrays.
fn array_options(opts: &SubmitOptions, k: usize, prev: &str) -> Vec<String> {
    if k > 0 && opts.max_parallel.is_some() {
        vec![format!("--dependency=afterany:{prev}")]
    } else {
        vec![]
    }
}

/// What `--dry-run` prints: the index and every script with the sbatch line that would queue it.
fn dry_run_text(p: &Prepared, opts: &SubmitOptions) -> String {
    let mut t = format!(
        "# harness submit --dry-run: nothing written, nothing submitted\n# {}\n# submission folder {}\n",
        p.summary,
        p.dir.display()
    );
    for (k, c) in p.chunks.iter().enumerate() {
        t.push_str(&format!("# index.json, array {k}: task  run_id  label\n"));
        for (i, r) in c.iter().enumerate() {
            t.push_str(&format!(
                "#   {i:>4}  {}  {}\n",
                r.id,
                r.label.escape_debug()
            ));
        }
    }
    for (k, s) in p.scripts.iter().enumerate() {
        let name = submission::array_script(k);
        let mut cmd = vec!["sbatch".to_string(), "--parsable".into()];
        cmd.extend(array_options(
            opts,
            k,
            &format!("<job of array {}>", k.saturating_sub(1)),
        ));
        cmd.push(name.clone());
        t.push_str(&format!(
            "\n#### {name}\n{s}# submitted from the submission folder with: {}\n",
            sh_line(&cmd)
        ));
    }
    let deps: Vec<String> = (0..p.chunks.len())
        .map(|k| format!("<job of array {k}>"))
        .collect();
    t.push_str(&format!(
        "\n#### {}\n{}# submitted from the submission folder with: {}\n",
        submission::REPORT_SCRIPT,
        p.report,
        sh_line(&[
            "sbatch",
            "--parsable",
            &format!("--dependency=afterany:{}", deps.join(":")),
            submission::REPORT_SCRIPT
        ])
    ));
    t
}

/// Writes the submission folder (the index last: a folder without one was never submitted),
/// then queues the arrays and the report job after them; the text to show.
fn queue(
    exp: &Experiment,
    r: &Resolved,
    opts: &SubmitOptions,
    p: &Prepared,
    manifest_text: &str,
    materials: &[(String, Vec<u8>)],
) -> Result<String, Error> {
    let dir = &p.dir;
    let io = |what: &Path, e: std::io::Error| Error::Failed(format!("{}: {e}", what.display()));
    plan::write_plan(exp, &r.out).map_err(|e| io(&r.out, e))?;
    std::fs::create_dir_all(dir.join("logs")).map_err(|e| io(dir, e))?;
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        record::publish(&path, |f| std::io::Write::write_all(f, text.as_bytes()))
            .map_err(|e| io(&path, e))
    };
    for (name, bytes) in materials {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
        }
        record::publish(&path, |f| std::io::Write::write_all(f, bytes))
            .map_err(|e| io(&path, e))?;
    }
    write(submission::MANIFEST, manifest_text)?;
    for (k, s) in p.scripts.iter().enumerate() {
        write(&submission::array_script(k), s)?;
    }
    write(submission::REPORT_SCRIPT, &p.report)?;
    submission::write_json(&dir.join(submission::INDEX), &p.index).map_err(|e| io(dir, e))?;

    let mut jobs = Jobs {
        submitted_at: provenance::now_rfc3339(),
        ..Default::default()
    };
    let save = |jobs: &Jobs| {
        submission::write_json(&dir.join(submission::JOBS), jobs).map_err(|e| io(dir, e))
    };
    let mut text = format!(
        "{}\nsubmission {}: {}\n",
        p.summary,
        p.number,
        dir.display()
    );
    for (k, chunk) in p.chunks.iter().enumerate() {
        let prev = jobs.arrays.last().cloned().unwrap_or_default();
        let script = dir.join(submission::array_script(k));
        match scheduler::sbatch(dir, &array_options(opts, k, &prev), &script) {
            Ok(id) => {
                text.push_str(&format!(
                    "  array {k}: job {id}, tasks {}\n",
                    script::array_spec(chunk.len(), opts.max_parallel)
                ));
                jobs.arrays.push(id);
                save(&jobs)?;
            }
            Err(e) => {
                save(&jobs)?;
                return Err(Error::Failed(format!(
                    "{e}\n{text}the other runs are not queued and no report job was submitted: `harness submit` again submits them"
                )));
            }
        }
    }
    let dep = format!("--dependency=afterany:{}", jobs.arrays.join(":"));
    let id = scheduler::sbatch(dir, &[dep], &dir.join(submission::REPORT_SCRIPT))
        .map_err(|e| Error::Failed(format!("{e}\n{text}the arrays are queued; no report job")))?;
    text.push_str(&format!(
        "  report: job {id}, after the arrays (afterany)\n"
    ));
    jobs.report = Some(id);
    save(&jobs)?;
    Ok(text)
}

/// The user material files the manifest names (`base.material = "<path>.toml"`), read now to be
/// frozen beside the manifest's copy, where that copy looks for them: each as (the path as
/// written, its bytes). A path that would not land inside the submission folder (absolute, or
/// with `..`) is refused: the tasks would read the live file, or the copy would be written
/// outside the submission.
fn frozen_materials(manifest: &Path, exp: &Experiment) -> Result<Vec<(String, Vec<u8>)>, Error> {
    let base = manifest.parent().unwrap_or(Path::new(""));
    let mut names: Vec<&str> = exp
        .runs
        .iter()
        .map(|r| r.material.name())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort_unstable();
    names.dedup();
    let (mut files, mut errs) = (Vec::new(), Vec::new());
    for name in names {
        let inside = Path::new(name)
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
        // the frozen manifest's own name, at the top of the submission
        let clash = Path::new(name)
            .components()
            .filter(|c| !matches!(c, Component::CurDir))
            .eq(Path::new(submission::MANIFEST).components());
        if !inside || clash {
            errs.push(format!(
                "{}: `base.material` = \"{name}\": a Slurm submission freezes the material file beside its copy of the manifest, so give its path relative to the manifest's folder, without `..`, and not as `manifest.toml`",
                manifest.display()
            ));
            continue;
        }
        match std::fs::read(base.join(name)) {
            Ok(bytes) => files.push((name.to_string(), bytes)),
            Err(e) => errs.push(format!(
                "{}: `base.material`: cannot read {}: {e}",
                manifest.display(),
                base.join(name).display()
            )),
        }
    }
    if errs.is_empty() {
        Ok(files)
    } else {
        Err(Error::BadInput(errs))
    }
}

/// Submits (or with `--dry-run` prints) the runs of `exp` that are not done; the text to show.
pub fn submit(exp: &Experiment, at: &Places, opts: &SubmitOptions) -> Result<String, Error> {
    // the directives are checked before anything else is looked at
    directives(opts).map_err(Error::BadInput)?;
    let r = resolve_paths(at, opts)?;
    if !opts.dry_run && !scheduler::on_path("sbatch") {
        return Err(Error::Failed(
            "sbatch is not on the PATH: submit from a machine of the cluster (or add --dry-run to see the scripts)".into(),
        ));
    }
    // the materials first: a material changed after this is caught by the manifest's check
    let materials = frozen_materials(at.manifest, exp)?;
    let text = frozen_text(at.manifest, exp)?;
    let sel = select(exp, &r.out, opts.retry_failed, opts.dry_run)?;
    let left_out = format!(
        "{} done, {} already queued, {} running here, {} recorded unstable/failed/stopped{}",
        sel.done,
        sel.queued,
        sel.running_here,
        sel.recorded,
        if sel.recorded > 0 && !opts.retry_failed {
            " (--retry-failed submits them)"
        } else {
            ""
        }
    );
    if sel.todo.is_empty() {
        return Ok(format!(
            "{}: nothing to submit of its {} runs: {left_out}\n",
            exp.name,
            exp.runs.len()
        ));
    }
    let max_array = array_limit(opts)?;
    let prepared = prepare(exp, &r, opts, &sel, max_array, &left_out)?;
    if opts.dry_run {
        return Ok(dry_run_text(&prepared, opts));
    }
    queue(exp, &r, opts, &prepared, &text, &materials)
}
