//! The exit status the README and docs/cli.md promise, through the binary: 0 every run done; 1 a
//! run ended unstable, budget_exceeded, failed or stopped (recorded with its reason); 2 bad input,
//! a manifest problem or a bad flag, with nothing simulated or written.
//!
//! `stopped` cannot come out of the CLI: the plan executor's observer (runner/execute.rs) never
//! asks a run to stop (it returns false only on a series row that does not fit its schema, and
//! that run is then recorded `failed`), and no signal handler asks either: Ctrl-C kills the
//! process, which leaves the run `interrupted`. What a library caller gets when it does ask, and
//! what a stopped run means for the exit status, is tested below at the library level; how the
//! CLI treats a run recorded `stopped` is in run_flags.rs.

use crate::binary::{
    assert_exit, harness, plan, record, run, run_dir, run_folders, stderr, stdout, tiny,
};
use std::path::{Path, PathBuf};

fn bad_manifest() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/manifests/bad_many.toml")
}

/// Nothing at all under `dir` (it was never made, or it is an empty folder).
fn assert_nothing_under(dir: &Path, what: &str) {
    if let Ok(entries) = std::fs::read_dir(dir) {
        let names: Vec<String> = entries
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(
            names.is_empty(),
            "{what} wrote {names:?} under {}",
            dir.display()
        );
    }
}

#[test]
fn every_verb_refuses_a_bad_manifest_with_status_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (out, reports, data) = (
        dir.path().join("out"),
        dir.path().join("reports"),
        dir.path().join("data"),
    );
    let bad = bad_manifest();
    let answer = dir.path().join("answer.csv");
    let verbs: Vec<(&str, Vec<std::ffi::OsString>)> = vec![
        ("run", vec!["run".into(), bad.clone().into()]),
        ("expand", vec!["expand".into(), bad.clone().into()]),
        ("status", vec!["status".into(), bad.clone().into()]),
        (
            "submit",
            vec!["submit".into(), bad.clone().into(), "--slurm".into()],
        ),
        (
            "report",
            vec![
                "report".into(),
                bad.clone().into(),
                "--reports".into(),
                reports.clone().into(),
                "--data".into(),
                data.clone().into(),
            ],
        ),
        (
            "query",
            vec![
                "query".into(),
                bad.clone().into(),
                "--sql".into(),
                "SELECT * FROM plan".into(),
                "--format".into(),
                "csv".into(),
                "--output".into(),
                answer.clone().into(),
            ],
        ),
    ];
    for (verb, args) in verbs {
        let o = harness()
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_exit(&o, 2, &format!("{verb} on a bad manifest"));
        let err = stderr(&o);
        // every problem, each at its file, line, column and key
        for line in [
            format!("error: {}:3:1: `colour`: unknown key", bad.display()),
            format!(
                "error: {}:8:25: `grid.product.permeability`: parameter `permeability`",
                bad.display()
            ),
            format!("4 problems in {}; nothing was simulated", bad.display()),
        ] {
            assert!(err.contains(&line), "{verb}: no {line:?} in\n{err}");
        }
        assert_nothing_under(&out, verb);
        assert_nothing_under(&reports, verb);
        assert!(!answer.exists(), "{verb} wrote {}", answer.display());
    }
}

#[test]
fn every_verb_refuses_a_bad_flag_with_status_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = tiny(dir.path(), "");
    let out = dir.path().join("out");
    let reports = dir.path().join("reports");
    let answer = dir.path().join("answer.csv");
    let m = m.to_str().unwrap();
    let o = out.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        // checked after the manifest loads: more jobs x threads than cores
        (
            &["run", m, "--jobs", "1000", "--threads", "1000", "--out", o],
            "--oversubscribe",
        ),
        (&["run", m, "--jobs", "many", "--out", o], "--jobs"),
        (&["run", m, "--no-such-flag", "--out", o], "--no-such-flag"),
        (
            &["expand", m, "--no-such-flag", "--out", o],
            "--no-such-flag",
        ),
        (
            &["status", m, "--no-such-flag", "--out", o],
            "--no-such-flag",
        ),
        // checked after the manifest loads, before anything is written
        (
            &[
                "submit",
                m,
                "--slurm",
                "--dry-run",
                "--time",
                "banana",
                "--out",
                o,
            ],
            "--time",
        ),
        (&["submit", m, "--out", o], "--slurm"),
        (&["report", "--out", o], "MANIFEST"),
        (
            &[
                "report",
                m,
                "--no-such-flag",
                "--out",
                o,
                "--reports",
                reports.to_str().unwrap(),
            ],
            "--no-such-flag",
        ),
        (
            &[
                "query",
                o,
                "--sql",
                "SELECT 1",
                "--format",
                "xml",
                "--output",
                answer.to_str().unwrap(),
            ],
            "xml",
        ),
        // a folder with no outputs in it
        (
            &[
                "query",
                o,
                "--sql",
                "SELECT 1",
                "--output",
                answer.to_str().unwrap(),
            ],
            "no plan.parquet",
        ),
    ];
    for (args, says) in cases {
        let res = harness().args(*args).output().unwrap();
        assert_exit(&res, 2, &format!("{args:?}"));
        assert!(
            stderr(&res).contains(says),
            "{args:?}: no {says:?} in\n{}",
            stderr(&res)
        );
        assert_nothing_under(&out, &format!("{args:?}"));
        assert_nothing_under(&reports, &format!("{args:?}"));
        assert!(!answer.exists(), "{args:?} wrote {}", answer.display());
    }
}

#[test]
fn a_grid_whose_runs_all_end_done_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let m = tiny(dir.path(), "");
    let exp = plan(&m);
    let out = dir.path().join("out");
    let expand = harness()
        .arg("expand")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_exit(&expand, 0, "expand");
    let first = run(&m, &out, &[]);
    assert_exit(&first, 0, "every run done");
    assert_eq!(record(&run_dir(&out, &exp, 0))["status"], "done");
    // again: nothing to do, still every run done
    let again = run(&m, &out, &[]);
    assert_exit(&again, 0, "nothing left to run");
    assert!(stderr(&again).contains("0 done"), "{}", stderr(&again));
    assert!(
        stderr(&again).contains("1 already recorded"),
        "{}",
        stderr(&again)
    );
    let status = harness()
        .arg("status")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_exit(&status, 0, "status");
    assert!(
        stdout(&status).contains("done         1"),
        "{}",
        stdout(&status)
    );
}

#[test]
fn a_run_whose_scene_cannot_be_built_exits_1_and_is_recorded_failed() {
    let dir = tempfile::tempdir().unwrap();
    // a wall-fluid r_0 of 1000 mean edges is longer than the cell's radius: the manifest
    // validates (and expands), the scene cannot be built
    let m = tiny(dir.path(), "wall-fluid-r0 = 1000\n");
    let exp = plan(&m);
    let out = dir.path().join("out");
    let expand = harness()
        .arg("expand")
        .arg(&m)
        .arg("--out")
        .arg(dir.path().join("plan"))
        .output()
        .unwrap();
    assert_exit(&expand, 0, "the manifest is valid");
    let res = run(&m, &out, &[]);
    assert_exit(&res, 1, "a run ended failed");
    assert!(stderr(&res).contains("1 failed"), "{}", stderr(&res));
    assert_eq!(run_folders(&out, &exp).len(), 1);
    let rec = record(&run_dir(&out, &exp, 0));
    assert_eq!(rec["status"], "failed", "{rec}");
    let reason = rec["reason"].as_str().unwrap();
    assert!(reason.contains("leaves no room for fluid"), "{reason}");
    assert!(rec["summary"].is_null(), "a failed run has no result");
    let status = harness()
        .arg("status")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_exit(&status, 0, "status reports, it does not fail");
    let text = stdout(&status);
    assert!(text.contains("failed       1"), "{text}");
    assert!(text.contains("leaves no room for fluid"), "{text}");
}

#[test]
fn a_run_that_blows_up_exits_1_and_is_recorded_unstable() {
    let dir = tempfile::tempdir().unwrap();
    // a step of 1 us on the tiny cell (its limits are a few ns): it blows up in a few steps
    let m = tiny(dir.path(), "dt = \"1 us\"\n");
    let exp = plan(&m);
    let out = dir.path().join("out");
    let res = run(&m, &out, &[]);
    assert_exit(&res, 1, "a run ended unstable");
    assert!(stderr(&res).contains("1 unstable"), "{}", stderr(&res));
    let rec = record(&run_dir(&out, &exp, 0));
    assert_eq!(rec["status"], "unstable", "{rec}");
    assert!(rec["reason"].as_str().unwrap().contains("step"), "{rec}");
    assert!(
        rec["summary"]["unstable_step"].as_u64().unwrap() > 0,
        "{rec}"
    );
}

#[test]
fn a_run_asked_to_stop_ends_stopped_and_a_stopped_run_means_exit_status_1() {
    use cellsph::manifest::Protocol;
    use cellsph::record::RunStatus;
    use cellsph::runner::{plan::Report, single};
    let mut p = crate::common::small_params(200, 250);
    p.relax_time_s = 1e-6;
    p.max_time_s = 2e-6;
    p.min_time_s = 1e-6;
    // the library's observer may stop a run: the first sample says stop
    let mut samples = 0;
    let res = single::run(
        &p,
        cellsph::scene::Scene::Single,
        Protocol::Inflation,
        1,
        &mut |_, _| {
            samples += 1;
            false
        },
    )
    .expect("the tiny scene builds");
    assert_eq!(samples, 1, "it stops at the first sample");
    assert_eq!(res.status(), RunStatus::Stopped);
    assert_eq!(res.reason().as_deref(), Some("stopped by the caller"));
    assert_eq!(res.summary().status, RunStatus::Stopped);
    // the plan executor counts it as not done, and `harness run` maps that to status 1
    let report = Report {
        stopped: 1,
        ..Default::default()
    };
    assert!(report.any_not_done());
    assert!(!Report::default().any_not_done());
    assert_eq!(cellsph::verbs::Error::NotDone.exit_code(), 1);
}
