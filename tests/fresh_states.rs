//! Shared fresh states (src/runner/fresh.rs, docs/outputs.md): drying runs that differ only in
//! what the drying alone reads take up the fresh state the first of them shared instead of
//! inflating again, and write the records they would have written inflating themselves.

use crate::harness::{columns_text, names_in, run_dirs};
use std::path::Path;
use std::process::Command;

/// Three tiny drying runs (the checkpoint tests' run, two states) that differ in the contraction
/// field's seed alone, with a heterogeneous field, so the wall-wall term is on and the seeds'
/// fields differ; frames at the start, the states and the end.
fn seeds() -> String {
    let m = crate::checkpoint::DRYING
        .replace(r#"name = "ck""#, r#"name = "fs""#)
        .replace(
            r#"dryness-states = "0.9, 0.8, 0.7""#,
            r#"dryness-states = "0.8, 0.6""#,
        );
    assert!(m.contains(r#"name = "fs""#) && m.contains(r#""0.8, 0.6""#));
    m + "[grid.product]\nwc-seed = [1, 2, 3]\n"
}

fn run(m: &Path, out: &Path, jobs: &str) -> String {
    let r = Command::new(env!("CARGO_BIN_EXE_harness"))
        .arg("run")
        .arg(m)
        .arg("--out")
        .arg(out)
        .args([
            "--quiet",
            "--threads",
            "1",
            "--jobs",
            jobs,
            "--oversubscribe",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr).to_string();
    assert!(r.status.success() && err.contains("3 done"), "{err}");
    err
}

fn notes(run: &Path) -> String {
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    rec["summary"]["warnings"].to_string()
}

#[test]
fn runs_that_differ_in_the_contraction_seed_share_one_inflation_and_record_what_they_would_alone() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    std::fs::write(&m, seeds()).unwrap();
    // one job: the first run inflates and shares its fresh state, the next two take it up
    let shared = dir.path().join("shared");
    run(&m, &shared, "1");
    // three jobs at once: each inflates for itself (the runs' fresh state is not shared yet when
    // the other two start, so none waits for it)
    let alone = dir.path().join("alone");
    run(&m, &alone, "3");
    let (a, b) = (run_dirs(&shared, "fs"), run_dirs(&alone, "fs"));
    assert_eq!(a.len(), 3);
    assert_eq!(
        a.iter().map(|d| d.file_name()).collect::<Vec<_>>(),
        b.iter().map(|d| d.file_name()).collect::<Vec<_>>()
    );
    let borrowed: Vec<bool> = a
        .iter()
        .map(|d| notes(d).contains("took its fresh state from run"))
        .collect();
    assert_eq!(borrowed.iter().filter(|&&x| x).count(), 2, "{borrowed:?}");
    assert!(
        b.iter().all(|d| !notes(d).contains("took its fresh state")),
        "a run inflating alone borrowed"
    );
    // the lender is the one run that inflated, and it is named by its id
    let lender = a[borrowed.iter().position(|&x| !x).unwrap()]
        .file_name()
        .unwrap()
        .to_string_lossy()
        .trim_start_matches("run_id=")
        .to_string();
    for (d, &took) in a.iter().zip(&borrowed) {
        if took {
            assert!(notes(d).contains(&lender), "{}", notes(d));
        }
    }
    // every record bit for bit as the run inflating alone wrote it, its own run id in every row
    for (x, y) in a.iter().zip(&b) {
        for f in [
            "series.parquet",
            "frames.parquet",
            "shapes.parquet",
            "states.parquet",
        ] {
            let (cx, cy) = (
                columns_text(&x.join(f), &["wall_seconds"]),
                columns_text(&y.join(f), &["wall_seconds"]),
            );
            assert!(!cx.is_empty());
            for ((name, u), (_, v)) in cx.iter().zip(&cy) {
                assert_eq!(u, v, "{}: {f} column {name}", x.display());
            }
        }
    }
    // the seeds' dried states differ (the seed is read once the drying starts)
    let states = |d: &Path| columns_text(&d.join("states.parquet"), &["wall_seconds", "run_id"]);
    assert_ne!(states(&a[0]), states(&a[1]));
    // the shared fresh states go once every run of the plan is over
    for out in [&shared, &alone] {
        assert!(
            !out.join("fs").join(".fresh").exists(),
            "{:?}",
            names_in(&out.join("fs").join(".fresh"))
        );
    }
}
