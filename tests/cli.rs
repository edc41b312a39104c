//! The `harness` binary end to end: flags, summaries, exit codes.

use std::process::Command;

fn harness() -> Command {
    Command::new(env!("CARGO_BIN_EXE_harness"))
}

/// `harness simulate` writing its records into a fresh temporary folder.
fn simulate(out: &tempfile::TempDir) -> Command {
    let mut c = harness();
    c.args(["simulate", "--out"]).arg(out.path());
    c
}

const SMALL: &[&str] = &[
    "--n-wall",
    "300",
    "--n-fluid",
    "400",
    "--smoothing-length",
    "1.05e-5",
    "--relax-time",
    "2e-6",
    "--max-time",
    "4e-6",
    "--min-time",
    "1e-6",
    "--threads",
    "1",
];

#[test]
fn help_lists_parameters_with_units_and_defaults() {
    let out = harness().args(["simulate", "--help"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "--permeability",
        "m/(Pa s)",
        "2.5e-6",
        "--smoothing-length",
        "--kernel",
        "cubic_spline",
        "--n-wall",
    ] {
        assert!(text.contains(needle), "--help lacks {needle}");
    }
}

#[test]
fn bad_values_exit_with_status_2_and_name_the_key() {
    let out = harness()
        .args(["simulate", "--permeability", "fast"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("permeability"), "{err}");
    let out = harness().args(["simulate", "--dt=-1e-9"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8(out.stderr).unwrap().contains("dt"));
    let out = harness()
        .args(["simulate", "--no-such-flag", "1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn simulate_prints_one_json_summary_and_records_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = simulate(&dir)
        .args(["--summary", "json"])
        .args(SMALL)
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("one JSON object");
    for key in [
        "status",
        "reason",
        "mce_percent",
        "mean_pressure_pa",
        "fluid_mass_kg",
        "steps",
        "simulated_seconds",
        "wall_seconds",
        "n_wall",
        "n_fluid",
        "steps_per_second",
    ] {
        assert!(v.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(v["n_wall"], 300);
    assert_eq!(v["n_fluid"], 400);
    assert!(!text.contains("NaN") && !text.contains("Infinity") && !text.contains(": inf"));
    assert_eq!(v["status"], "done", "{v}");
    assert!(v["reason"].is_null());
    assert!(out.status.success());
    // a one-run experiment: its records are where the summary says
    let records = std::path::PathBuf::from(v["records"].as_str().unwrap());
    for f in [
        "run.json",
        "series.parquet",
        "states.parquet",
        "frames.parquet",
    ] {
        assert!(records.join(f).exists(), "{f} missing");
    }
    // the same flags again: already done, nothing simulated, the same summary
    let again = simulate(&dir)
        .args(["--summary", "json"])
        .args(SMALL)
        .output()
        .unwrap();
    let w: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(w["mce_percent"], v["mce_percent"]);
    assert_eq!(w["wall_seconds"], v["wall_seconds"], "re-simulated");
}

#[test]
fn a_step_above_the_damping_limit_ends_unstable_with_a_reason_and_no_nan() {
    // dt = 40 ns is 3x the damping limit of this coarse mesh (13 ns) and above the acoustic one;
    // the damping limit exists only for the explicit damping
    let dir = tempfile::tempdir().unwrap();
    let out = simulate(&dir)
        .args(["--summary", "json", "--dt", "4e-8"])
        .args(["--damping-integration", "explicit"])
        .args(SMALL)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8(out.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("one JSON object");
    assert_eq!(v["status"], "unstable", "{v}");
    assert!(v["reason"].as_str().unwrap().contains("step"), "{v}");
    assert!(v["unstable_step"].as_u64().unwrap() > 0);
    assert!(!text.contains("NaN") && !text.contains("Infinity") && !text.contains(": inf"));
    let warnings = v["warnings"].to_string();
    assert!(
        warnings.contains("damping limit"),
        "expand-time warning missing: {warnings}"
    );
}

#[test]
fn readme_documents_every_parameter() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    for info in cellsph::model::params::Params::info() {
        assert!(
            readme.contains(&format!("| `{}` |", info.key)),
            "README lacks parameter {}",
            info.key
        );
    }
}

#[test]
fn readme_documents_every_output_column() {
    use cellsph::record::schemas::{FRAME_FIELDS, FRAMES, PLAN, SERIES, STATES};
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let optional = FRAME_FIELDS.iter().flat_map(|(_, c)| c.iter());
    for c in SERIES
        .iter()
        .chain(STATES)
        .chain(FRAMES)
        .chain(PLAN)
        .chain(optional)
    {
        assert!(
            readme.contains(&format!("| `{}` |", c.name)),
            "README lacks column {}",
            c.name
        );
    }
}

/// `harness bench ARGS --summary json`, which must succeed, as JSON.
fn bench_json(args: &[&str]) -> serde_json::Value {
    let out = harness()
        .arg("bench")
        .args(args)
        .args(["--summary", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn bench_dam_break_reports_the_peers_figures_and_refuses_a_bad_size() {
    let v = bench_json(&[
        "dam-break",
        "--n",
        "6",
        "--steps",
        "5",
        "--warmup",
        "2",
        "--threads",
        "1",
        "--profile",
    ]);
    assert_eq!(v["n_fluid"], 216);
    assert_eq!(v["steps"], 5);
    for key in [
        "ms_per_step",
        "s_per_step_median",
        "fluid_particle_steps_per_s",
        "nbrs_fluid_fluid_excl_self",
        "nbrs_fluid_boundary",
    ] {
        assert!(
            v[key]
                .as_f64()
                .is_some_and(|x| x > 0.0 || key == "nbrs_fluid_boundary"),
            "{key}: {}",
            v[key]
        );
    }
    // a 6^3 cube: every interior particle has 26 neighbours within 2 dx, the surface fewer
    let nff = v["nbrs_fluid_fluid_excl_self"].as_f64().unwrap();
    assert!(nff > 10.0 && nff < 26.0, "{nff}");
    assert!(
        v["profile_ms_per_step"]["sph_pressure_viscosity"]
            .as_f64()
            .is_some()
    );
    let bad = harness()
        .args(["bench", "dam-break", "--n", "1"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let bad = harness()
        .args(["bench", "cell", "--cells", "3", "--steps", "1"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("cells"));
}

#[test]
fn bench_scaling_times_both_thread_counts_in_alternating_blocks() {
    let v = bench_json(&[
        "dam-break",
        "--n",
        "6",
        "--steps",
        "8",
        "--warmup",
        "2",
        "--blocks",
        "2",
        "--threads",
        "2",
        "--scaling",
    ]);
    assert_eq!(v["scene"], "dam-break");
    assert_eq!(
        (v["blocks"].as_u64(), v["steps_per_block"].as_u64()),
        (Some(2), Some(4))
    );
    assert_eq!(v["n_fluid"], 216);
    let f = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"));
    let (one, two) = (
        f("ms_per_step_median_1_thread"),
        f("ms_per_step_median_threads"),
    );
    assert!(one > 0.0 && two > 0.0);
    assert!((f("speedup") - one / two).abs() < 1e-9 * f("speedup"));
    assert!(f("speedup_block_least") <= f("speedup_block_median"));
    assert!(f("speedup_block_median") <= f("speedup_block_largest"));
}
