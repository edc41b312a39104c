//! `harness run`'s choice of runs (docs/cli.md, docs/manifests.md), read from the records it
//! leaves: `--only ID...` runs only the runs whose id starts with one of the prefixes,
//! `--fail-fast` starts no run after the first that does not end done, and a run recorded
//! unstable, failed or stopped is redone only with `--retry-failed` (a done run never).

use crate::binary::{
    assert_exit, folder, harness, plan, record, run, run_dir, run_folders, stderr, stdout, tiny,
};
use std::path::Path;

#[test]
fn only_runs_the_runs_whose_id_starts_with_a_prefix() {
    let dir = tempfile::tempdir().unwrap();
    let m = tiny(dir.path(), "[grid.product]\nwc-seed = [1, 2, 3]\n");
    let exp = plan(&m);
    let ids: Vec<&str> = exp.runs.iter().map(|r| r.id.as_str()).collect();
    let prefix = |i: usize| &ids[i][..6];
    assert!(
        (0..3).all(|i| (0..3).all(|j| i == j || prefix(i) != prefix(j))),
        "the prefixes tell the runs apart: {ids:?}"
    );
    let out = dir.path().join("out");
    let res = run(&m, &out, &["--only", prefix(2)]);
    assert_exit(&res, 0, "the one run asked for is done");
    assert_eq!(
        run_folders(&out, &exp),
        [folder(&exp, 2)],
        "only the third run"
    );
    assert_eq!(record(&run_dir(&out, &exp, 2))["status"], "done");
    assert!(stderr(&res).contains("1 done"), "{}", stderr(&res));
    // several prefixes, one of them a whole id: those runs and no other; the run done before is
    // not redone, and not counted either (it was not asked for)
    let res = run(&m, &out, &["--only", ids[0], "zzz"]);
    assert_exit(&res, 0, "--only ID zzz");
    let mut want = vec![folder(&exp, 0), folder(&exp, 2)];
    want.sort();
    assert_eq!(
        run_folders(&out, &exp),
        want,
        "the first run added, the second still not run"
    );
    assert!(stderr(&res).contains("1 done"), "{}", stderr(&res));
    assert!(
        stderr(&res).contains("0 already recorded"),
        "{}",
        stderr(&res)
    );
}

#[test]
fn fail_fast_starts_no_run_after_the_first_that_does_not_end_done() {
    let dir = tempfile::tempdir().unwrap();
    // both runs fail when their scene is built (r_0 longer than the cell's radius), at once
    let m = tiny(dir.path(), "[grid.product]\nwall-fluid-r0 = [1000, 2000]\n");
    let exp = plan(&m);
    assert!(
        exp.runs[0].label.contains("wall-fluid-r0=1e3"),
        "{}",
        exp.runs[0].label
    );
    let out = dir.path().join("out");
    let res = run(&m, &out, &["--fail-fast"]);
    assert_exit(&res, 1, "the first run failed");
    assert_eq!(
        run_folders(&out, &exp),
        [folder(&exp, 0)],
        "the second run was never started"
    );
    assert_eq!(record(&run_dir(&out, &exp, 0))["status"], "failed");
    assert!(stderr(&res).contains("1 failed"), "{}", stderr(&res));
    // without --fail-fast the grid goes on past a failure (the first is recorded, so skipped)
    let res = run(&m, &out, &[]);
    assert_exit(&res, 1, "the second run failed");
    assert_eq!(run_folders(&out, &exp).len(), 2);
    assert_eq!(record(&run_dir(&out, &exp, 1))["status"], "failed");
    assert!(
        stderr(&res).contains("1 already recorded"),
        "{}",
        stderr(&res)
    );
}

/// Marks a record so a rewrite of it shows (`host` is provenance only), optionally with
/// another status and reason.
fn mark(dir: &Path, status: Option<(&str, &str)>) {
    let mut rec = record(dir);
    rec["host"] = "marked-by-the-test".into();
    if let Some((s, why)) = status {
        rec["status"] = s.into();
        rec["reason"] = why.into();
    }
    std::fs::write(
        dir.join("run.json"),
        serde_json::to_string_pretty(&rec).unwrap(),
    )
    .unwrap();
}

fn marked(dir: &Path) -> bool {
    record(dir)["host"] == "marked-by-the-test"
}

#[test]
fn recorded_unstable_failed_and_stopped_runs_are_redone_only_with_retry_failed() {
    let dir = tempfile::tempdir().unwrap();
    let m = tiny(
        dir.path(),
        "[grid.cases.fails]\nwall-fluid-r0 = 1000\n\
         [grid.cases.blows-up]\ndt = \"1 us\"\n\
         [grid.cases.fine]\n\
         [grid.cases.stopped]\nwall-fluid-r0 = 2000\n",
    );
    let exp = plan(&m);
    let case = |name: &str| {
        exp.runs
            .iter()
            .position(|r| r.label == format!("case={name}"))
            .unwrap_or_else(|| panic!("no case {name}"))
    };
    let out = dir.path().join("out");
    let dir_of = |name: &str| run_dir(&out, &exp, case(name));
    let first = run(&m, &out, &[]);
    assert_exit(&first, 1, "not every run ended done");
    for (name, status) in [
        ("fails", "failed"),
        ("blows-up", "unstable"),
        ("fine", "done"),
        ("stopped", "failed"),
    ] {
        assert_eq!(record(&dir_of(name))["status"], status, "{name}");
    }
    // the CLI cannot stop a run (exit_status.rs): this record is made to read `stopped`
    for name in ["fails", "blows-up", "fine"] {
        mark(&dir_of(name), None);
    }
    mark(
        &dir_of("stopped"),
        Some(("stopped", "stopped by the caller")),
    );
    let status = harness()
        .arg("status")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let text = stdout(&status);
    for line in [
        "done         1",
        "unstable     1",
        "failed       1",
        "stopped      1",
    ] {
        assert!(text.contains(line), "no {line:?} in\n{text}");
    }
    assert!(text.contains("stopped: stopped by the caller"), "{text}");
    // without --retry-failed: every run is recorded, none is redone
    let again = run(&m, &out, &[]);
    assert!(
        stderr(&again).contains("4 already recorded"),
        "{}",
        stderr(&again)
    );
    for name in ["fails", "blows-up", "fine", "stopped"] {
        assert!(
            marked(&dir_of(name)),
            "{name} was redone without --retry-failed"
        );
    }
    assert_eq!(record(&dir_of("stopped"))["status"], "stopped");
    // with it: the three that did not end done are redone, the done one is not
    let retry = run(&m, &out, &["--retry-failed"]);
    assert_exit(&retry, 1, "they end failed, unstable and failed again");
    assert!(
        stderr(&retry).contains("1 already recorded"),
        "{}",
        stderr(&retry)
    );
    for (name, status) in [
        ("fails", "failed"),
        ("blows-up", "unstable"),
        ("stopped", "failed"),
    ] {
        let rec = record(&dir_of(name));
        assert!(
            !marked(&dir_of(name)),
            "{name} was not redone by --retry-failed"
        );
        assert_eq!(rec["status"], status, "{name}");
    }
    assert!(marked(&dir_of("fine")), "a done run is never redone");
}

#[test]
fn two_runs_of_one_manifest_at_once_simulate_each_run_once() {
    let dir = tempfile::tempdir().unwrap();
    let m = tiny(dir.path(), "[grid.product]\nwc-seed = [1, 2, 3, 4]\n");
    let exp = plan(&m);
    let out = dir.path().join("out");
    let start = || {
        harness()
            .arg("run")
            .arg(&m)
            .arg("--out")
            .arg(&out)
            .args(["--quiet", "--threads", "1", "--jobs", "1"])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    // both read the plan before either has finished a run: without the run locks each would
    // simulate all four
    let (a, b) = (start(), start());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert_exit(&a, 0, "the first harness run");
    assert_exit(&b, 0, "the second harness run");
    let done = |o: &std::process::Output| -> usize {
        let err = stderr(o);
        let n = err
            .split(": ")
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .and_then(|s| s.parse().ok());
        n.unwrap_or_else(|| panic!("no count of runs done in {err}"))
    };
    assert_eq!(
        done(&a) + done(&b),
        4,
        "each run simulated once:\n{}\n{}",
        stderr(&a),
        stderr(&b)
    );
    for i in 0..4 {
        assert_eq!(record(&run_dir(&out, &exp, i))["status"], "done");
    }
}
