//! `harness submit MANIFEST --slurm`: choose the runs that are neither done nor already queued,
//! freeze the submission (manifest copy, index, scripts), then queue the arrays and the report
//! job. Slurm only runs the tasks; which runs are done is still the harness's call (run.json).

use super::Error;
use super::quote::{self, sh_line};
use super::scheduler;
use super::script::{self, Directives, Paths};
use super::submission::{self, Entry, Index, Jobs};
use crate::cli::SubmitArgs;
use crate::manifest::{self, Experiment, RunSpec};
use crate::record::{self, provenance};
use crate::runner::plan::{self, RunState};
use std::path::{Path, PathBuf};

/// Arrays of at most this many tasks when the cluster cannot be asked (`--dry-run` off-cluster):
/// Slurm's default MaxArraySize.
const DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

fn directives(args: &SubmitArgs) -> Result<Directives, Vec<String>> {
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
        match plan::run_state(&record::run_dir(out, &exp.name, &r.id)) {
            RunState::Done => s.done += 1,
            _ if queued => s.queued += 1,
            RunState::Running(_) => s.running_here += 1,
            RunState::Unstable(_)
            | RunState::BudgetExceeded(_)
            | RunState::Failed(_)
            | RunState::Stopped(_)
                if !retry_failed =>
            {
                s.recorded += 1
            }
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

/// Submits (or with `--dry-run` prints) the runs of `exp` that are not done; the text to show.
pub fn submit(exp: &Experiment, args: &SubmitArgs) -> Result<String, Error> {
    let directives = directives(args).map_err(Error::BadInput)?;
    let cwd = std::env::current_dir()
        .map_err(|e| Error::Failed(format!("the working directory: {e}")))?;
    let abs = |p: &Path| -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            cwd.join(p)
        }
    };
    let out = abs(&args.out);
    let harness = match &args.harness {
        Some(h) => abs(h),
        None => std::env::current_exe()
            .map_err(|e| Error::Failed(format!("cannot find this executable: {e}")))?,
    };
    let (reports, data) = (abs(&args.reports), abs(&args.data));
    let mut errs = Vec::new();
    let manifest_arg = utf8("MANIFEST", &args.manifest, &mut errs).to_string();
    for (flag, p) in [
        ("--out", &out),
        ("--reports", &reports),
        ("--data", &data),
        ("--harness", &harness),
        ("the working directory", &cwd),
    ] {
        utf8(flag, p, &mut errs);
    }
    if !errs.is_empty() {
        return Err(Error::BadInput(errs));
    }
    if !args.dry_run && !scheduler::on_path("sbatch") {
        return Err(Error::Failed(
            "sbatch is not on the PATH: submit from a machine of the cluster (or add --dry-run to see the scripts)".into(),
        ));
    }
    // the copy the tasks read must be the manifest that was checked
    let text = std::fs::read_to_string(&args.manifest)
        .map_err(|e| Error::BadInput(vec![format!("{}: {e}", args.manifest.display())]))?;
    let same = manifest::load_str(&args.manifest, &text).is_ok_and(|again| {
        again
            .runs
            .iter()
            .map(|r| &r.id)
            .eq(exp.runs.iter().map(|r| &r.id))
    });
    if !same {
        return Err(Error::Failed(format!(
            "{} changed while it was being submitted; submit again",
            args.manifest.display()
        )));
    }

    let sel = select(exp, &out, args.retry_failed, args.dry_run)?;
    let left_out = format!(
        "{} done, {} already queued, {} running here, {} recorded unstable/failed/stopped{}",
        sel.done,
        sel.queued,
        sel.running_here,
        sel.recorded,
        if sel.recorded > 0 && !args.retry_failed {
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
    let max_array = match args.max_array_size {
        Some(n) => n as usize,
        None => match scheduler::max_array_size() {
            Ok(n) => n,
            Err(e) if args.dry_run => {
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
    let chunks: Vec<&[&RunSpec]> = sel.todo.chunks(max_array).collect();

    let sdir = submission::slurm_dir(&out, &exp.name);
    let (number, dir) = if args.dry_run {
        let n = submission::next_number(&sdir);
        (n, sdir.join(n.to_string()))
    } else {
        submission::create(&sdir).map_err(|e| Error::Failed(format!("{}: {e}", sdir.display())))?
    };
    let index = Index {
        experiment: exp.name.clone(),
        manifest: manifest_arg.clone(),
        cwd: cwd.to_string_lossy().into_owned(),
        out: out.to_string_lossy().into_owned(),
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
        harness: &harness,
        cwd: &cwd,
        submission: &dir,
    };
    let scripts: Vec<String> = chunks
        .iter()
        .enumerate()
        .map(|(k, c)| {
            script::array(
                &exp.name,
                k,
                c.len(),
                args.max_parallel,
                &directives,
                &paths,
            )
        })
        .collect();
    let report = script::report(
        &exp.name,
        &manifest_arg,
        &reports,
        &data,
        &out,
        &directives,
        &paths,
    );
    // with a throttle, array k waits for array k-1, so the throttle holds across arrays
    let array_options = |k: usize, prev: &str| -> Vec<String> {
        if k > 0 && args.max_parallel.is_some() {
            vec![format!("--dependency=afterany:{prev}")]
        } else {
            vec![]
        }
    };
    let plural =
        |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let summary = format!(
        "{}: {} as {} ({left_out})",
        exp.name,
        plural(sel.todo.len(), "run", "runs"),
        plural(chunks.len(), "array", "arrays"),
    );

    if args.dry_run {
        let mut t = format!(
            "# harness submit --dry-run: nothing written, nothing submitted\n# {summary}\n# submission folder {}\n",
            dir.display()
        );
        for (k, c) in chunks.iter().enumerate() {
            t.push_str(&format!("# index.json, array {k}: task  run_id  label\n"));
            for (i, r) in c.iter().enumerate() {
                t.push_str(&format!(
                    "#   {i:>4}  {}  {}\n",
                    r.id,
                    r.label.escape_debug()
                ));
            }
        }
        for (k, s) in scripts.iter().enumerate() {
            let name = submission::array_script(k);
            let mut cmd = vec!["sbatch".to_string(), "--parsable".into()];
            cmd.extend(array_options(
                k,
                &format!("<job of array {}>", k.saturating_sub(1)),
            ));
            cmd.push(name.clone());
            t.push_str(&format!(
                "\n#### {name}\n{s}# submitted from the submission folder with: {}\n",
                sh_line(&cmd)
            ));
        }
        let deps: Vec<String> = (0..chunks.len())
            .map(|k| format!("<job of array {k}>"))
            .collect();
        t.push_str(&format!(
            "\n#### {}\n{report}# submitted from the submission folder with: {}\n",
            submission::REPORT_SCRIPT,
            sh_line(&[
                "sbatch",
                "--parsable",
                &format!("--dependency=afterany:{}", deps.join(":")),
                submission::REPORT_SCRIPT
            ])
        ));
        return Ok(t);
    }

    let io = |what: &Path, e: std::io::Error| Error::Failed(format!("{}: {e}", what.display()));
    plan::write_plan(exp, &out).map_err(|e| io(&out, e))?;
    std::fs::create_dir_all(dir.join("logs")).map_err(|e| io(&dir, e))?;
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        record::publish(&p, |f| std::io::Write::write_all(f, text.as_bytes()))
            .map_err(|e| io(&p, e))
    };
    write(submission::MANIFEST, &text)?;
    for (k, s) in scripts.iter().enumerate() {
        write(&submission::array_script(k), s)?;
    }
    write(submission::REPORT_SCRIPT, &report)?;
    // the index last: a folder without one was never submitted
    submission::write_json(&dir.join(submission::INDEX), &index).map_err(|e| io(&dir, e))?;

    let mut jobs = Jobs {
        submitted_at: provenance::now_rfc3339(),
        ..Default::default()
    };
    let save = |jobs: &Jobs| {
        submission::write_json(&dir.join(submission::JOBS), jobs).map_err(|e| io(&dir, e))
    };
    let mut text = format!("{summary}\nsubmission {number}: {}\n", dir.display());
    for (k, chunk) in chunks.iter().enumerate() {
        let prev = jobs.arrays.last().cloned().unwrap_or_default();
        let script = dir.join(submission::array_script(k));
        match scheduler::sbatch(&dir, &array_options(k, &prev), &script) {
            Ok(id) => {
                text.push_str(&format!(
                    "  array {k}: job {id}, tasks {}\n",
                    script::array_spec(chunk.len(), args.max_parallel)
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
    let id = scheduler::sbatch(&dir, &[dep], &dir.join(submission::REPORT_SCRIPT))
        .map_err(|e| Error::Failed(format!("{e}\n{text}the arrays are queued; no report job")))?;
    text.push_str(&format!(
        "  report: job {id}, after the arrays (afterany)\n"
    ));
    jobs.report = Some(id);
    save(&jobs)?;
    Ok(text)
}
