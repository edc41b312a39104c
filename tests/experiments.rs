//! Every manifest in `experiments/` expands, and a sample of its runs (the first, the last, and
//! one of each scene and protocol it uses) runs at a tiny size with every other parameter as the
//! manifest sets it, ending done, unstable or budget_exceeded, never failing.

use cellsph::manifest::{self, RunSpec};
use cellsph::runner::single;
use std::path::Path;

/// The run shrunk to a smoke test: 200 wall / 250 fluid particles, microseconds of simulated
/// time, one short dryness state.
fn tiny(r: &RunSpec) -> cellsph::model::params::Params {
    let mut p = r.params.clone();
    p.n_wall = 200;
    p.n_fluid = 250;
    p.smoothing_length_m = 13e-6;
    p.lj_resolution_scaling = true;
    p.relax_time_s = 0.5e-6;
    p.min_time_s = 0.5e-6;
    p.max_time_s = 1e-6;
    p.mce_window_at_s = 0.5e-6;
    p.dryness_states = vec![0.95];
    p.state_min_time_s = 0.5e-6;
    p.state_max_time_s = 1e-6;
    p
}

#[test]
fn every_manifest_expands_and_a_sample_of_its_runs_runs_tiny() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for name in [
        "quickstart",
        "ablation",
        "aggregates",
        "stability",
        "smoothing-length",
        "resolution",
        "permeability",
    ] {
        assert!(
            files.iter().any(|f| f.file_stem().unwrap() == name),
            "experiments/{name}.toml"
        );
    }
    for f in &files {
        let exp = manifest::load(f).unwrap_or_else(|d| panic!("{}: {d:#?}", f.display()));
        let mut sample: Vec<&RunSpec> = vec![&exp.runs[0], exp.runs.last().unwrap()];
        for r in &exp.runs {
            if !sample
                .iter()
                .any(|s| (s.scene, s.protocol) == (r.scene, r.protocol))
            {
                sample.push(r);
            }
        }
        for r in sample {
            let res = single::run(&tiny(r), r.scene, r.protocol, 1, &mut |_, _| true)
                .unwrap_or_else(|e| panic!("{} {}: {e:?}", f.display(), r.label));
            let status = res.status().name();
            assert!(
                ["done", "unstable", "budget_exceeded"].contains(&status),
                "{} {}: {status}",
                f.display(),
                r.label
            );
            let text = serde_json::to_string(&res.summary()).unwrap();
            assert!(
                !text.contains("NaN") && !text.contains("Infinity"),
                "{text}"
            );
        }
    }
}
