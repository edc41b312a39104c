//! `harness submit --slurm`: the scripts it writes (checked with a stand-in `sbatch` and run by a
//! shell, on any machine), and on a real Slurm cluster: a throttled array runs every run and then
//! its report job, a task on two CPUs gives the bits of a local one-thread run, a cancelled array
//! is completed by the next submit without redoing a done run, a grid larger than MaxArraySize
//! goes out as several arrays, shell metacharacters in paths and labels are never executed, and a
//! task signalled before its time limit checkpoints and the next submission finishes its run.
//!
//! The cluster tests need `sbatch` on the PATH and a cluster named `ci` (the one `.ci/slurm-up.sh`
//! starts; set CELLSPH_SLURM_TESTS=1 to run them on another): otherwise they say they skipped and
//! pass, unless CELLSPH_REQUIRE_SLURM=1 (as `.ci/run` sets it), which makes a skip a failure. They
//! share the cluster, so they take turns (`CLUSTER`): a test that restarts slurmctld holds the
//! turn, so the cluster is looked at only once the turn is taken.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

const TINY: &str = crate::tiny_manifest!();

/// Twelve runs of about a second each.
fn twelve_runs() -> String {
    let relax: Vec<String> = (0..12)
        .map(|i| format!("\"{} us\"", 1.0 + 0.05 * i as f64))
        .collect();
    format!(
        "{TINY}[grid.product]\nrelax-time = [{}]\n",
        relax.join(", ")
    )
}

/// Ablation names (and so labels) a shell would execute if they reached it unquoted; each
/// would create a file named CANARY_... in the shell's working directory.
const HOSTILE: &str = r#"
[grid.ablations]
"$(touch CANARY_1)" = []
"x'; touch CANARY_2; echo '" = ["contraction"]
"a \"b\" `touch CANARY_3` ; c" = ["bending"]
"#;

/// A description of the same kind (it goes first: top-level keys precede the tables).
const HOSTILE_DESCRIPTION: &str = "description = \"`touch CANARY_desc` $(touch CANARY_desc2)\"\n";

fn hostile_manifest() -> String {
    format!("{HOSTILE_DESCRIPTION}{TINY}{HOSTILE}")
}

/// A folder whose name has quotes, `$(...)`, `;` and spaces.
const HOSTILE_DIR: &str = "it's a \"dir\" $(touch CANARY_dir); x";
/// A manifest file name of the same kind.
const HOSTILE_FILE: &str = "m $(touch CANARY_file) 'q';.toml";

fn harness() -> Command {
    Command::new(env!("CARGO_BIN_EXE_harness"))
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn ok(out: &Output, what: &str) -> String {
    assert!(
        out.status.success(),
        "{what}: {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        text(&out.stdout),
        text(&out.stderr)
    );
    text(&out.stdout)
}

/// Says on the terminal (past the test harness's capture) that a test did not run; with
/// CELLSPH_REQUIRE_SLURM=1 (CI, where the cluster must be up) a skip fails the test instead.
fn skip(why: &str) {
    let test = std::thread::current()
        .name()
        .unwrap_or("a test")
        .to_string();
    if std::env::var("CELLSPH_REQUIRE_SLURM").as_deref() == Ok("1") {
        panic!("{test} could not run and CELLSPH_REQUIRE_SLURM=1: {why}");
    }
    let _ = writeln!(std::io::stderr(), "skipped {test}: {why}");
}

fn json(path: &Path) -> serde_json::Value {
    let t = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&t).unwrap()
}

/// The hostile manifest's ablation labels, sorted: each must come back verbatim.
const HOSTILE_LABELS: [&str; 3] = [
    "$(touch CANARY_1)",
    "a \"b\" `touch CANARY_3` ; c",
    "x'; touch CANARY_2; echo '",
];

/// The sorted ablation labels of runs that must all be done; `check` sees each run.json too.
fn done_labels(dirs: &[PathBuf], check: impl Fn(&serde_json::Value)) -> Vec<String> {
    let mut labels: Vec<String> = dirs
        .iter()
        .map(|d| {
            let rec = json(&d.join("run.json"));
            assert_eq!(rec["status"], "done", "{}", d.display());
            check(&rec);
            rec["ablation"].as_str().unwrap().to_string()
        })
        .collect();
    labels.sort();
    labels
}

fn run_dirs(exp_dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(exp_dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("run_id=")
        })
        .collect();
    v.sort();
    v
}

fn status_of(run_dir: &Path) -> Option<String> {
    let t = std::fs::read_to_string(run_dir.join("run.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&t).ok()?;
    v["status"].as_str().map(str::to_string)
}

fn canaries(dirs: &[&Path]) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for d in dirs {
        for e in std::fs::read_dir(d).into_iter().flatten().flatten() {
            if e.file_name().to_string_lossy().starts_with("CANARY") {
                found.push(e.path());
            }
        }
    }
    found
}

// ---------------------------------------------------------------- no cluster needed ----

#[test]
fn submit_refuses_bad_flags_bad_names_and_unreadable_manifests_with_status_2() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    std::fs::write(&m, TINY).unwrap();
    let out = dir.path().join("runs");
    let submit = |extra: &[&str]| {
        harness()
            .arg("submit")
            .arg(&m)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    let no_slurm = submit(&["--dry-run"]);
    assert_eq!(no_slurm.status.code(), Some(2));
    assert!(text(&no_slurm.stderr).contains("--slurm"));
    for (flags, names) in [
        (&["--time", "1h"][..], "--time"),
        (&["--partition", "a b"], "--partition"),
        (&["--mem", "4GB"], "--mem"),
        (&["--account", "$(x)"], "--account"),
        (&["--sbatch", "--qos=x\necho hi"], "--sbatch"),
        (&["--max-parallel", "0"], "--max-parallel"),
        (&["--cpus-per-task", "0"], "--cpus-per-task"),
    ] {
        let r = submit(&[&["--slurm", "--dry-run"], flags].concat());
        assert_eq!(r.status.code(), Some(2), "{flags:?}");
        assert!(
            text(&r.stderr).contains(names),
            "{flags:?}: {}",
            text(&r.stderr)
        );
    }
    // every problem at once
    let many = submit(&["--slurm", "--dry-run", "--time", "x", "--mem", "y"]);
    assert!(text(&many.stderr).contains("--time") && text(&many.stderr).contains("--mem"));
    let missing = harness()
        .args(["submit", "--slurm", "--dry-run", "/nonexistent/m.toml"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(2));
    assert!(text(&missing.stderr).contains("/nonexistent/m.toml"));
    // an experiment name names a folder: metacharacters are refused before anything is written
    std::fs::write(
        &m,
        TINY.replace("name = \"tiny\"", "name = \"x; $(touch CANARY)\""),
    )
    .unwrap();
    let bad_name = submit(&["--slurm", "--dry-run"]);
    assert_eq!(bad_name.status.code(), Some(2));
    assert!(
        text(&bad_name.stderr).contains("`name`"),
        "{}",
        text(&bad_name.stderr)
    );
    assert!(!out.exists());
    assert!(canaries(&[dir.path()]).is_empty());
}

#[test]
fn every_submit_option_is_in_docs_cluster() {
    let help = ok(
        &harness().args(["submit", "--help"]).output().unwrap(),
        "submit --help",
    );
    let section = std::fs::read_to_string(repo().join("docs/cluster.md"))
        .expect("docs/cluster.md, the page Running on a cluster");
    assert!(
        section.starts_with("# Running on a cluster"),
        "docs/cluster.md is the page Running on a cluster"
    );
    let flags: Vec<&str> = help
        .split_whitespace()
        .filter(|w| w.starts_with("--") && w.len() > 2 && *w != "--help")
        .map(|w| w.trim_end_matches([',', '.', ';', ')']))
        .filter(|w| {
            w.chars()
                .skip(2)
                .all(|c| c.is_ascii_lowercase() || c == '-')
        })
        .collect();
    assert!(
        flags.contains(&"--max-parallel") && flags.contains(&"--dry-run"),
        "{flags:?}"
    );
    for f in flags {
        assert!(
            section.contains(&format!("`{f}")),
            "docs/cluster.md (Running on a cluster) lacks {f}"
        );
    }
}

#[test]
fn dry_run_prints_split_throttled_scripts_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    std::fs::write(&m, twelve_runs()).unwrap();
    let out = dir.path().join("runs");
    let r = harness()
        .arg("submit")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .args([
            "--slurm",
            "--dry-run",
            "--max-array-size",
            "5",
            "--max-parallel",
            "3",
        ])
        .args([
            "--cpus-per-task",
            "2",
            "--time",
            "0:30:00",
            "--partition",
            "short",
        ])
        .args(["--sbatch=--qos=low", "--harness", "/opt/cellsph/harness"])
        .output()
        .unwrap();
    let s = ok(&r, "submit --dry-run");
    assert!(s.contains("12 runs as 3 arrays"), "{s}");
    for needle in [
        "#### array-0.sbatch",
        "#### array-1.sbatch",
        "#### array-2.sbatch",
        "#### report.sbatch",
        "#SBATCH --array=0-4%3\n",
        "#SBATCH --array=0-1%3\n",
        "#SBATCH --cpus-per-task=2\n",
        "#SBATCH --time=0:30:00\n",
        "#SBATCH --partition=short\n",
        "#SBATCH --qos=low\n",
        "exec '/opt/cellsph/harness' slurm-task ",
        "'--dependency=afterany:<job of array 0>' array-1.sbatch",
        "'--dependency=afterany:<job of array 0>:<job of array 1>:<job of array 2>' report.sbatch",
    ] {
        assert!(s.contains(needle), "no {needle:?} in\n{s}");
    }
    assert!(!s.contains("array-3.sbatch"));
    assert_eq!(
        s.matches("#   ").count(),
        12,
        "the index lists every run once"
    );
    assert!(!out.exists(), "--dry-run wrote {}", out.display());
}

#[test]
fn submit_without_sbatch_on_the_path_says_so_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    std::fs::write(&m, TINY).unwrap();
    let r = harness()
        .arg("submit")
        .arg(&m)
        .arg("--out")
        .arg(dir.path().join("runs"))
        .arg("--slurm")
        .env("PATH", dir.path())
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(
        text(&r.stderr).contains("sbatch is not on the PATH"),
        "{}",
        text(&r.stderr)
    );
    assert!(!dir.path().join("runs").exists());
}

/// A stand-in `sbatch` (records its working directory and arguments, prints job ids from 1001)
/// and an `squeue` that knows no jobs, in a folder to put first on the PATH.
fn fake_slurm(dir: &Path) -> (PathBuf, PathBuf) {
    let bin = dir.join("fake-bin");
    std::fs::create_dir_all(&bin).unwrap();
    let log = dir.join("sbatch.log");
    let sbatch = "#!/bin/sh\nprintf '%s|%s\\n' \"$PWD\" \"$*\" >> \"$FAKE_SBATCH_LOG\"\necho $(( $(wc -l < \"$FAKE_SBATCH_LOG\") + 1000 ))\n";
    for (name, body) in [("sbatch", sbatch), ("squeue", "#!/bin/sh\nexit 0\n")] {
        let p = bin.join(name);
        std::fs::write(&p, body).unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    (bin, log)
}

#[test]
fn scripts_run_by_a_shell_simulate_their_runs_and_execute_no_manifest_string() {
    let tmp = tempfile::tempdir().unwrap();
    let work = tmp.path().join(HOSTILE_DIR);
    std::fs::create_dir_all(&work).unwrap();
    std::fs::write(work.join(HOSTILE_FILE), hostile_manifest()).unwrap();
    let (bin, log) = fake_slurm(tmp.path());
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let submit = || {
        harness()
            .current_dir(&work)
            .args([
                "submit",
                HOSTILE_FILE,
                "--slurm",
                "--max-array-size",
                "2",
                "--max-parallel",
                "1",
            ])
            .env("PATH", &path)
            .env("FAKE_SBATCH_LOG", &log)
            .output()
            .unwrap()
    };
    let s = ok(&submit(), "submit with the stand-in sbatch");
    assert!(s.contains("3 runs as 2 arrays"), "{s}");
    let sub = work.join("runs/tiny/slurm/1");
    let jobs = json(&sub.join("jobs.json"));
    assert_eq!(jobs["arrays"], serde_json::json!(["1001", "1002"]));
    assert_eq!(jobs["report"], "1003");
    // sbatch ran in the submission folder, each array after the one before, the report after all
    let calls: Vec<String> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(calls.len(), 3);
    let sub_s = sub.to_string_lossy().into_owned();
    for c in &calls {
        assert!(c.starts_with(&format!("{sub_s}|--parsable ")), "{c}");
    }
    assert!(
        calls[1].contains("--dependency=afterany:1001 "),
        "{}",
        calls[1]
    );
    assert!(
        calls[2].contains("--dependency=afterany:1001:1002 "),
        "{}",
        calls[2]
    );
    // no manifest string in any script
    for name in ["array-0.sbatch", "array-1.sbatch", "report.sbatch"] {
        let script = std::fs::read_to_string(sub.join(name)).unwrap();
        assert!(
            !script.contains("CANARY_1") && !script.contains("CANARY_2"),
            "{script}"
        );
    }
    // run every task as Slurm would (bash, in the submission folder, with its task id)
    let index = json(&sub.join("index.json"));
    for (k, array) in index["arrays"].as_array().unwrap().iter().enumerate() {
        for i in 0..array.as_array().unwrap().len() {
            let r = Command::new("bash")
                .arg(sub.join(format!("array-{k}.sbatch")))
                .current_dir(&sub)
                .env("SLURM_ARRAY_TASK_ID", i.to_string())
                .env("SLURM_CPUS_PER_TASK", "2")
                .output()
                .unwrap();
            ok(&r, &format!("array {k} task {i}"));
        }
    }
    let r = Command::new("bash")
        .arg(sub.join("report.sbatch"))
        .current_dir(&sub)
        .output()
        .unwrap();
    ok(&r, "the report script");
    assert!(work.join("reports/tiny/README.md").exists());
    let labels = done_labels(&run_dirs(&work.join("runs/tiny")), |rec| {
        assert_eq!(rec["manifest"], HOSTILE_FILE);
        assert_eq!(rec["threads"], 2, "threads from SLURM_CPUS_PER_TASK");
    });
    assert_eq!(labels, HOSTILE_LABELS);
    assert!(canaries(&[tmp.path(), &work, &sub, &repo()]).is_empty());
    // a task of a done run does not simulate it again; the next submit has nothing to do
    let again = Command::new("bash")
        .arg(sub.join("array-0.sbatch"))
        .current_dir(&sub)
        .env("SLURM_ARRAY_TASK_ID", "0")
        .output()
        .unwrap();
    assert!(ok(&again, "a task of a done run").contains("already done"));
    assert!(ok(&submit(), "submit again").contains("nothing to submit"));
    assert_eq!(std::fs::read_to_string(&log).unwrap().lines().count(), 3);
}

// ----------------------------------------------------------------- the real cluster ----

static CLUSTER: Mutex<()> = Mutex::new(());

fn on_path(cmd: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(cmd).is_file()))
}

fn scontrol_config() -> String {
    let out = Command::new("scontrol")
        .args(["show", "config"])
        .output()
        .unwrap();
    text(&out.stdout)
}

fn config_value(key: &str) -> Option<String> {
    scontrol_config().lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == key).then(|| v.trim().to_string())
    })
}

/// The cluster, for one test at a time; `None` (and a message) when there is none to use. The
/// turn is taken first: a test restarting slurmctld holds it, and a cluster looked at during the
/// restart would seem absent.
fn cluster() -> Option<MutexGuard<'static, ()>> {
    let turn = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    if !on_path("sbatch") {
        skip("sbatch is not on the PATH: no Slurm cluster to test against");
        return None;
    }
    let name = config_value("ClusterName").unwrap_or_default();
    if name != "ci" && std::env::var("CELLSPH_SLURM_TESTS").as_deref() != Ok("1") {
        skip(&format!(
            "cluster {name:?} is not the CI cluster `ci` (set CELLSPH_SLURM_TESTS=1 to submit test jobs to it)"
        ));
        return None;
    }
    Some(turn)
}

/// Waits until none of `jobs` is pending or running (a ceiling, not a timing: a stuck cluster
/// fails the test instead of hanging CI).
fn wait_for(jobs: &[String]) {
    let t0 = Instant::now();
    loop {
        let out = Command::new("squeue")
            .args(["--noheader", "--format=%i"])
            .arg(format!("--jobs={}", jobs.join(",")))
            .output()
            .unwrap();
        if text(&out.stdout).trim().is_empty() {
            return;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(900),
            "jobs {jobs:?} still queued after 15 min"
        );
        std::thread::sleep(Duration::from_millis(250));
    }
}

fn submission_jobs(sub: &Path) -> Vec<String> {
    let j = json(&sub.join("jobs.json"));
    let mut ids: Vec<String> = j["arrays"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    ids.extend(j["report"].as_str().map(String::from));
    ids
}

/// `Key=value` of every record `scontrol show job -o ID` prints (one per array task).
fn job_records(id: &str, key: &str) -> Vec<String> {
    let out = Command::new("scontrol")
        .args(["show", "job", "-o", id])
        .output()
        .unwrap();
    text(&out.stdout)
        .lines()
        .filter_map(|l| {
            l.split_whitespace()
                .find_map(|w| w.strip_prefix(&format!("{key}=")).map(String::from))
        })
        .collect()
}

/// `harness run m.toml` on this machine, one thread, from `cwd` into `out`: the records a
/// Slurm task's are held to.
fn run_locally(cwd: &Path, out: &Path, what: &str) {
    let r = harness()
        .current_dir(cwd)
        .args(["run", "m.toml", "--quiet", "--threads", "1", "--out"])
        .arg(out)
        .output()
        .unwrap();
    ok(&r, what);
}

fn submit_in(cwd: &Path, manifest: &str, out: &Path, extra: &[&str]) -> String {
    let r = harness()
        .current_dir(cwd)
        .args(["submit", manifest, "--slurm", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    ok(&r, "harness submit")
}

/// `harness status m.toml --out OUT` run in `cwd`, its output.
fn status_in(cwd: &Path, out: &Path) -> String {
    let r = harness()
        .current_dir(cwd)
        .args(["status", "m.toml", "--out"])
        .arg(out)
        .output()
        .unwrap();
    ok(&r, "harness status")
}

/// Every task log of a submission, as one text.
fn task_logs(sub: &Path) -> String {
    std::fs::read_dir(sub.join("logs"))
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect()
}

/// Four tiny runs (a second or so each): what a throttled array and its report job need.
fn four_runs() -> String {
    format!("{TINY}[grid.product]\nrelax-time = [\"1 us\", \"1.1 us\", \"1.2 us\", \"1.3 us\"]\n")
}

#[test]
fn slurm_a_throttled_array_runs_every_run_then_the_report_job() {
    let Some(_cluster) = cluster() else { return };
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("m.toml"), four_runs()).unwrap();
    let remote = tmp.path().join("slurm");
    let reports = tmp.path().join("reports");
    let s = submit_in(
        tmp.path(),
        "m.toml",
        &remote,
        &[
            "--max-parallel",
            "2",
            "--reports",
            reports.to_str().unwrap(),
        ],
    );
    assert!(s.contains("4 runs as 1 array"), "{s}");
    let sub = remote.join("tiny/slurm/1");
    let jobs = submission_jobs(&sub);
    let (array, report) = (&jobs[0], &jobs[1]);
    assert!(
        job_records(array, "ArrayTaskThrottle")
            .iter()
            .all(|t| t == "2")
    );
    wait_for(&jobs);
    // every run done, through the harness
    let dirs = run_dirs(&remote.join("tiny"));
    assert_eq!(dirs.len(), 4);
    for d in &dirs {
        assert_eq!(status_of(d).as_deref(), Some("done"), "{}", d.display());
    }
    // the report job ran after every task ended
    assert_eq!(job_records(report, "JobState"), ["COMPLETED"]);
    let started = &job_records(report, "StartTime")[0];
    let ends = job_records(array, "EndTime");
    assert_eq!(ends.len(), 4);
    assert!(
        ends.iter().all(|e| e <= started),
        "report started {started}, tasks ended {ends:?}"
    );
    assert!(reports.join("tiny/README.md").exists());
    // the scheduler's view beside the harness's, and nothing left to submit
    let st = status_in(tmp.path(), &remote);
    let slurm = st
        .split("slurm: ")
        .nth(1)
        .unwrap_or_else(|| panic!("no slurm section in\n{st}"));
    assert!(slurm.contains("4 runs submitted in 1 submission"), "{st}");
    assert!(
        slurm.contains(&format!("report job {report}: completed")),
        "{st}"
    );
    assert!(slurm.contains("  done         4\n"), "{st}");
    let again = submit_in(tmp.path(), "m.toml", &remote, &[]);
    assert!(
        again.contains("nothing to submit") && again.contains("4 done"),
        "{again}"
    );
}

#[test]
fn slurm_a_task_on_two_cpus_gives_the_bits_of_a_local_one_thread_run() {
    let Some(_cluster) = cluster() else { return };
    let tmp = tempfile::tempdir().unwrap();
    // one run of a tiny pair (pectin springs and cell-cell repulsion cross the cells), frames of
    // every field
    let m = format!(
        "{TINY}[base]\nscene = \"pair\"\n[recording]\nframes = [\"start\", \"end\"]\nfields = [\"velocity\", \"pressure\", \"density\"]\n"
    );
    std::fs::write(tmp.path().join("m.toml"), m).unwrap();
    let (local, remote) = (tmp.path().join("local"), tmp.path().join("slurm"));
    run_locally(tmp.path(), &local, "the local harness run");
    submit_in(tmp.path(), "m.toml", &remote, &["--cpus-per-task", "2"]);
    wait_for(&submission_jobs(&remote.join("tiny/slurm/1")));
    let (a, b) = (
        run_dirs(&remote.join("tiny")),
        run_dirs(&local.join("tiny")),
    );
    assert_eq!(a.len(), 1);
    assert_eq!(
        a[0].file_name(),
        b[0].file_name(),
        "the same run id on the cluster and here"
    );
    let (ra, rb) = (json(&a[0].join("run.json")), json(&b[0].join("run.json")));
    assert_eq!(ra["status"], "done");
    assert_eq!(ra["threads"], 2, "the task ran on the CPUs Slurm gave it");
    assert_eq!(rb["threads"], 1);
    for f in ["series.parquet", "frames.parquet"] {
        assert!(
            std::fs::read(a[0].join(f)).unwrap() == std::fs::read(b[0].join(f)).unwrap(),
            "{f} of the 2-CPU task differs from the local 1-thread run's"
        );
    }
    for key in ["mce_percent", "mean_pressure_pa", "fluid_mass_kg", "steps"] {
        assert_eq!(ra["summary"][key], rb["summary"][key], "{key}");
    }
}

#[test]
fn slurm_a_cancelled_array_is_completed_by_the_next_submit_without_redoing_done_runs() {
    let Some(_cluster) = cluster() else { return };
    let tmp = tempfile::tempdir().unwrap();
    // six runs of a few seconds each, two at a time
    let long = TINY
        .replace("max-time = \"2 us\"", "max-time = \"20 us\"")
        .replace("min-time = \"1 us\"", "min-time = \"20 us\"");
    let m = format!(
        "{long}[grid.product]\nrelax-time = [\"1 us\", \"1.1 us\", \"1.2 us\", \"1.3 us\", \"1.4 us\", \"1.5 us\"]\n"
    );
    std::fs::write(tmp.path().join("m.toml"), m).unwrap();
    let out = tmp.path().join("runs");
    submit_in(tmp.path(), "m.toml", &out, &["--max-parallel", "2"]);
    let sub1 = out.join("tiny/slurm/1");
    let jobs1 = submission_jobs(&sub1);
    let exp = out.join("tiny");
    // cancel once a run is done and another is being simulated
    let t0 = Instant::now();
    loop {
        let dirs = if exp.exists() { run_dirs(&exp) } else { vec![] };
        let done = dirs.iter().filter(|d| status_of(d).is_some()).count();
        let going = dirs
            .iter()
            .filter(|d| status_of(d).is_none() && d.join("running.json").exists())
            .count();
        if done >= 1 && going >= 1 {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(600),
            "the array never got going"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    ok(
        &Command::new("scancel").arg(&jobs1[0]).output().unwrap(),
        "scancel",
    );
    wait_for(&jobs1);

    let mut done_before = Vec::new();
    let mut not_done = 0;
    for d in run_dirs(&exp) {
        match status_of(&d) {
            Some(s) => {
                assert_eq!(s, "done");
                done_before.push((d.clone(), std::fs::read(d.join("run.json")).unwrap()));
            }
            None => {
                // a killed task leaves nothing that looks finished
                not_done += 1;
                for e in std::fs::read_dir(&d).unwrap() {
                    let n = e.unwrap().file_name().to_string_lossy().into_owned();
                    assert!(
                        !n.ends_with(".parquet") && n != "run.json",
                        "{}: {n}",
                        d.display()
                    );
                }
            }
        }
    }
    assert!(
        !done_before.is_empty() && done_before.len() < 6,
        "{} done",
        done_before.len()
    );
    let st = status_in(tmp.path(), &out);
    assert!(st.contains("slurm cancelled"), "{st}");

    // the next submit queues exactly the runs that are not done, and they all end done
    let s = submit_in(tmp.path(), "m.toml", &out, &["--max-parallel", "2"]);
    assert!(
        s.contains(&format!("{} runs as 1 array", 6 - done_before.len())),
        "{s}"
    );
    let sub2 = out.join("tiny/slurm/2");
    let index = json(&sub2.join("index.json"));
    let queued: Vec<&str> = index["arrays"][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["run_id"].as_str().unwrap())
        .collect();
    for (d, _) in &done_before {
        let id = d
            .file_name()
            .unwrap()
            .to_string_lossy()
            .trim_start_matches("run_id=")
            .to_string();
        assert!(!queued.contains(&id.as_str()), "done run {id} queued again");
    }
    assert!(not_done <= queued.len());
    wait_for(&submission_jobs(&sub2));
    let dirs = run_dirs(&exp);
    assert_eq!(dirs.len(), 6);
    for d in &dirs {
        assert_eq!(status_of(d).as_deref(), Some("done"), "{}", d.display());
    }
    for (d, before) in &done_before {
        assert!(
            std::fs::read(d.join("run.json")).unwrap() == *before,
            "{} was simulated again",
            d.display()
        );
    }
}

/// Sets MaxArraySize in slurm.conf and restarts slurmctld (`scontrol reconfigure` does not apply
/// it); dropping it puts the old file back and restarts again.
struct MaxArraySize {
    conf: PathBuf,
    original: String,
}

fn restart_ctld() -> Result<(), String> {
    let r = Command::new("bash")
        .arg(repo().join(".ci/slurm-up.sh"))
        .arg("restart-ctld")
        .output()
        .unwrap();
    if r.status.success() {
        Ok(())
    } else {
        Err(format!("{}{}", text(&r.stdout), text(&r.stderr)))
    }
}

impl MaxArraySize {
    fn set(n: usize) -> Result<MaxArraySize, String> {
        let conf = PathBuf::from(
            config_value("SLURM_CONF").ok_or("no SLURM_CONF in scontrol show config")?,
        );
        let original =
            std::fs::read_to_string(&conf).map_err(|e| format!("{}: {e}", conf.display()))?;
        let mut changed: Vec<String> = original
            .lines()
            .filter(|l| !l.trim_start().starts_with("MaxArraySize"))
            .map(String::from)
            .collect();
        changed.push(format!("MaxArraySize={n}"));
        std::fs::write(&conf, changed.join("\n") + "\n")
            .map_err(|e| format!("{}: {e}", conf.display()))?;
        let guard = MaxArraySize { conf, original };
        restart_ctld()?;
        Ok(guard)
    }
}

impl Drop for MaxArraySize {
    fn drop(&mut self) {
        std::fs::write(&self.conf, &self.original).unwrap();
        if let Err(e) = restart_ctld() {
            let _ = writeln!(
                std::io::stderr(),
                "could not restore {}: {e}",
                self.conf.display()
            );
        }
    }
}

#[test]
fn slurm_a_grid_larger_than_max_array_size_goes_out_as_several_arrays() {
    let Some(_cluster) = cluster() else { return };
    let limit = match MaxArraySize::set(5) {
        Ok(g) => g,
        Err(e) => return skip(&format!("cannot set MaxArraySize on this cluster: {e}")),
    };
    assert_eq!(config_value("MaxArraySize").as_deref(), Some("5"));
    // the cluster itself now refuses one array of 12
    let one = Command::new("sbatch")
        .args([
            "--test-only",
            "--array=0-11",
            "--output=/dev/null",
            "--wrap=true",
        ])
        .output()
        .unwrap();
    assert!(
        !one.status.success(),
        "an array of 12 was accepted with MaxArraySize=5"
    );
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("m.toml"), twelve_runs()).unwrap();
    let out = tmp.path().join("runs");
    let s = submit_in(tmp.path(), "m.toml", &out, &[]);
    assert!(s.contains("12 runs as 3 arrays"), "{s}");
    let sub = out.join("tiny/slurm/1");
    let index = json(&sub.join("index.json"));
    let sizes: Vec<usize> = index["arrays"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_array().unwrap().len())
        .collect();
    assert_eq!(sizes, [5, 5, 2]);
    let jobs = submission_jobs(&sub);
    assert_eq!(jobs.len(), 4);
    wait_for(&jobs);
    drop(limit);
    let dirs = run_dirs(&out.join("tiny"));
    assert_eq!(dirs.len(), 12);
    for d in &dirs {
        assert_eq!(status_of(d).as_deref(), Some("done"), "{}", d.display());
    }
    for id in &jobs[..3] {
        assert!(
            job_records(id, "JobState").iter().all(|s| s == "COMPLETED"),
            "array {id}"
        );
    }
}

#[test]
fn slurm_shell_metacharacters_in_paths_and_labels_submit_and_run_without_executing() {
    let Some(_cluster) = cluster() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let work = tmp.path().join(HOSTILE_DIR);
    std::fs::create_dir_all(&work).unwrap();
    std::fs::write(work.join(HOSTILE_FILE), hostile_manifest()).unwrap();
    let out = Path::new("runs $(touch CANARY_out) 'o'");
    let s = submit_in(
        &work,
        HOSTILE_FILE,
        out,
        &["--reports", "reports ; touch CANARY_rep"],
    );
    assert!(s.contains("3 runs as 1 array"), "{s}");
    let sub = work.join(out).join("tiny/slurm/1");
    let jobs = submission_jobs(&sub);
    wait_for(&jobs);
    let dirs = run_dirs(&work.join(out).join("tiny"));
    assert_eq!(dirs.len(), 3);
    assert_eq!(done_labels(&dirs, |_| {}), HOSTILE_LABELS);
    assert_eq!(job_records(&jobs[1], "JobState"), ["COMPLETED"]);
    assert!(
        work.join("reports ; touch CANARY_rep/tiny/README.md")
            .exists()
    );
    assert!(canaries(&[tmp.path(), &work, &sub, &repo(), Path::new("/")]).is_empty());
}

#[test]
fn a_submission_freezes_the_material_files_its_manifest_names() {
    let tmp = tempfile::tempdir().unwrap();
    let work = tmp.path().join("work");
    std::fs::create_dir_all(work.join("mats")).unwrap();
    let material = |turgor: &str| {
        format!(
            "name = \"frozen\"\ndescription = \"a test material\"\n[params]\nturgor = {{ value = \"{turgor}\", unit = \"Pa\", source = \"test\" }}\n"
        )
    };
    std::fs::write(work.join("mats/mine.toml"), material("150 kPa")).unwrap();
    std::fs::write(
        work.join("m.toml"),
        format!("{TINY}[base]\nmaterial = \"mats/mine.toml\"\n"),
    )
    .unwrap();
    let (bin, log) = fake_slurm(tmp.path());
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let submit = |manifest: &str| {
        harness()
            .current_dir(&work)
            .args(["submit", manifest, "--slurm", "--max-array-size", "10"])
            .env("PATH", &path)
            .env("FAKE_SBATCH_LOG", &log)
            .output()
            .unwrap()
    };
    ok(&submit("m.toml"), "submit with a material file");
    let sub = work.join("runs/tiny/slurm/1");
    assert_eq!(
        std::fs::read_to_string(sub.join("mats/mine.toml")).unwrap(),
        material("150 kPa")
    );
    // the live file changes after the submission: the task still simulates the frozen one
    std::fs::write(work.join("mats/mine.toml"), material("170 kPa")).unwrap();
    let r = Command::new("bash")
        .arg(sub.join("array-0.sbatch"))
        .current_dir(&sub)
        .env("SLURM_ARRAY_TASK_ID", "0")
        .output()
        .unwrap();
    ok(&r, "the task");
    let dirs = run_dirs(&work.join("runs/tiny"));
    assert_eq!(dirs.len(), 1);
    let rec = json(&dirs[0].join("run.json"));
    assert_eq!(rec["status"], "done");
    assert_eq!(rec["material"], "mats/mine.toml");
    assert_eq!(rec["params"]["turgor"], "1.5e5");
    // a material outside the manifest's folder cannot be frozen beside its copy: status 2, and
    // nothing written
    std::fs::write(tmp.path().join("up.toml"), material("150 kPa")).unwrap();
    std::fs::write(
        work.join("up.toml"),
        format!(
            "{}[base]\nmaterial = \"../up.toml\"\n",
            TINY.replace("tiny", "up")
        ),
    )
    .unwrap();
    let res = submit("up.toml");
    assert_eq!(res.status.code(), Some(2), "{}", text(&res.stderr));
    assert!(
        text(&res.stderr).contains("../up.toml"),
        "{}",
        text(&res.stderr)
    );
    assert!(!work.join("runs/up").exists());
}

/// The tiny drying run of tests/checkpoint.rs named `name`, over five states of `state_us`
/// microseconds each (40: about ten seconds in all), checkpointed every `every_us` inside them.
fn long_drying(name: &str, state_us: u32, every_us: u32) -> String {
    let mut m = crate::checkpoint::DRYING.to_string();
    for (from, to) in [
        ("name = \"ck\"".to_string(), format!("name = \"{name}\"")),
        (
            "dryness-states = \"0.9, 0.8, 0.7\"".into(),
            "dryness-states = \"0.9, 0.8, 0.7, 0.6, 0.5\"".into(),
        ),
        (
            "state-min-time = \"2 us\"".into(),
            format!("state-min-time = \"{state_us} us\""),
        ),
        (
            "state-max-time = \"3 us\"".into(),
            format!("state-max-time = \"{} us\"", state_us + 1),
        ),
        (
            "checkpoint-every = \"0.5 us\"".into(),
            format!("checkpoint-every = \"{every_us} us\""),
        ),
    ] {
        assert!(
            m.contains(&from),
            "{from} is not in the checkpoint tests' manifest"
        );
        m = m.replace(&from, &to);
    }
    m
}

#[test]
fn slurm_a_task_signalled_before_its_time_limit_checkpoints_and_the_next_submission_finishes_it() {
    let Some(_cluster) = cluster() else { return };
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("m.toml"), long_drying("sig", 40, 2)).unwrap();
    let (local, out) = (tmp.path().join("local"), tmp.path().join("slurm"));
    let s = submit_in(tmp.path(), "m.toml", &out, &["--time", "10"]);
    assert!(s.contains("1 run as 1 array"), "{s}");
    let sub1 = out.join("sig/slurm/1");
    let script = std::fs::read_to_string(sub1.join("array-0.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --signal=B:USR1@120\n"), "{script}");
    // the time-limit signal, sent once the run is inside its dryness states (its first
    // checkpoint is the fresh state's), as Slurm sends it 120 s before the limit
    let ckpts = out.join("sig/.checkpoints");
    let t0 = Instant::now();
    while std::fs::read_dir(&ckpts).map_or(0, |d| d.count()) == 0 {
        assert!(
            t0.elapsed() < Duration::from_secs(600),
            "no checkpoint appeared"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    // well inside the first dryness state (40 us of 200 in all take about 2 s)
    std::thread::sleep(Duration::from_millis(700));
    let jobs1 = submission_jobs(&sub1);
    ok(
        &Command::new("scancel")
            .args(["--batch", "--signal=USR1"])
            .arg(&jobs1[0])
            .output()
            .unwrap(),
        "scancel --signal=USR1",
    );
    wait_for(&jobs1);
    let dirs = run_dirs(&out.join("sig"));
    assert_eq!(dirs.len(), 1);
    assert_eq!(
        status_of(&dirs[0]),
        None,
        "the signalled run published nothing"
    );
    let log = task_logs(&sub1);
    assert!(
        log.contains("interrupted by SIGUSR1") && log.contains("resumes it from its checkpoint"),
        "{log}"
    );
    let st = status_in(tmp.path(), &out);
    assert!(
        st.contains("interrupted: resumes from its checkpoint"),
        "{st}"
    );

    // the next submission resumes it and it ends as a run never interrupted
    submit_in(tmp.path(), "m.toml", &out, &[]);
    wait_for(&submission_jobs(&out.join("sig/slurm/2")));
    assert_eq!(status_of(&dirs[0]).as_deref(), Some("done"));
    let run = json(&dirs[0].join("run.json"));
    assert!(
        run["summary"]["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w
                .as_str()
                .unwrap()
                .starts_with("resumed from its checkpoint")),
        "{run}"
    );
    assert_eq!(
        std::fs::read_dir(&ckpts).unwrap().count(),
        0,
        "checkpoint left"
    );
    run_locally(tmp.path(), &local, "the uninterrupted local run");
    let b = run_dirs(&local.join("sig"));
    assert_eq!(dirs[0].file_name(), b[0].file_name());
    for (f, skip) in [
        ("series.parquet", &[][..]),
        ("frames.parquet", &[][..]),
        ("shapes.parquet", &[][..]),
        ("states.parquet", &["wall_seconds"][..]),
    ] {
        assert!(
            crate::harness::columns_text(&dirs[0].join(f), skip)
                == crate::harness::columns_text(&b[0].join(f), skip),
            "{f} of the signalled and resumed run differs from the uninterrupted run's"
        );
    }
}

#[test]
fn slurm_a_task_reaching_its_time_limit_is_signalled_by_slurm_and_a_resubmission_finishes_it() {
    let Some(_cluster) = cluster() else { return };
    let tmp = tempfile::tempdir().unwrap();
    // a minute or more of simulating; the limit is a minute and the signal asked for 59 s
    // before it, so Slurm sends it at its first time-limit check of the task (slurmctld checks
    // every 30 s and may send a signal up to a minute early), before the run could end
    let m = long_drying("limit", 400, 5);
    std::fs::write(tmp.path().join("m.toml"), m).unwrap();
    let out = tmp.path().join("slurm");
    submit_in(
        tmp.path(),
        "m.toml",
        &out,
        &["--time", "1", "--signal-lead", "59"],
    );
    let sub1 = out.join("limit/slurm/1");
    wait_for(&submission_jobs(&sub1));
    let log = task_logs(&sub1);
    assert!(log.contains("stopped (interrupted by SIGUSR1"), "{log}");
    let dirs = run_dirs(&out.join("limit"));
    assert_eq!(
        status_of(&dirs[0]),
        None,
        "the signalled run published nothing"
    );
    let checkpointed = out.join("limit/.checkpoints").read_dir().unwrap().count() == 1;
    // the next submission, with no limit, finishes it: from its checkpoint if the signal came
    // after the inflation, from the start if during it (there is none to resume from then)
    submit_in(tmp.path(), "m.toml", &out, &["--signal-lead", "0"]);
    let sub2 = out.join("limit/slurm/2");
    let script = std::fs::read_to_string(sub2.join("array-0.sbatch")).unwrap();
    assert!(!script.contains("--signal"), "{script}");
    wait_for(&submission_jobs(&sub2));
    assert_eq!(status_of(&dirs[0]).as_deref(), Some("done"));
    let run = json(&dirs[0].join("run.json"));
    let resumed = run["summary"]["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| {
            w.as_str()
                .unwrap()
                .starts_with("resumed from its checkpoint")
        });
    assert_eq!(resumed, checkpointed, "{run}");
}
