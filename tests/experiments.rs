//! Every manifest in `experiments/` expands, and a sample of its runs (the first, the last, and
//! one of each scene and protocol it uses) runs at a tiny size with every other parameter as the
//! manifest sets it, ending with the status that run is expected to have.

use cellsph::manifest::{self, RunSpec};
use cellsph::runner::single;
use std::path::Path;

/// The run shrunk to a smoke test: 200 wall / 250 fluid particles, microseconds of simulated
/// time, one short dryness state.
fn tiny(r: &RunSpec) -> cellsph::model::params::Params {
    let mut p = r.params.clone();
    p.n_wall = 200;
    p.n_fluid = 250;
    // 200 / 250 particles in the 75 um cell want h = 13 um; a cell of another radius (the cells
    // manifest) the same h relative to its size, so its fluid has the same neighbour count
    p.smoothing_length_m = 13e-6 * (p.cell_radius_m / 75e-6);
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

/// The status each sampled smoke run must end with, and why. A run the table does not list fails
/// the test: a new manifest (or a new sample) states what its smoke run is expected to do.
fn expected_status(manifest: &str, label: &str) -> Option<&'static str> {
    Some(match (manifest, label) {
        // The stiff contraction (beta_wc = 4) takes 20 % off every rest length by X/X0 = 0.95:
        // the wall snaps inwards faster than the fluid can follow. It ends unstable at the
        // paper's resolution too (reports/stability: escape at X/X0 = 0.5); at 200 particles the
        // kinetic energy passes its bound first.
        ("stability", "case=wc-stiff") => "unstable",
        // Every other sampled run is one the committed reports show done at the paper's
        // resolution (reports/<manifest>/README.md), and the smoke run stops at X/X0 = 0.95,
        // before any of the driest states where the ablations without WC or WB fail.
        ("ablation", "artificial-stress=0e0 fluid-tension=allow wc-seed=1 ablation=full")
        | ("ablation", "artificial-stress=2e-1 fluid-tension=allow wc-seed=3 ablation=no-wc-no-wb")
        | ("aggregates", "scene=single wc-seed=1")
        | ("aggregates", "scene=quad wc-seed=3")
        | ("aggregates", "scene=pair wc-seed=1")
        | ("quad-artificial-stress", "wc-seed=1")
        | ("quad-artificial-stress", "wc-seed=3")
        | ("permeability", "permeability=2.5e-4")
        | ("permeability", "permeability=2.5e-10")
        | ("quickstart", "permeability=2.5e-5 n-fluid=400 n-wall=300 smoothing-length=1.16e-5")
        | ("quickstart", "permeability=2.5e-6 n-fluid=700 n-wall=500 smoothing-length=9.8e-6")
        | (
            "resolution",
            "kernel-gradient=standard smoothing-length-scaling=fixed n-fluid=1050 n-wall=1008",
        )
        | (
            "resolution",
            "kernel-gradient=renormalised smoothing-length-scaling=neighbours n-fluid=3859 n-wall=2516",
        )
        | ("smoothing-length", "kernel-gradient=standard smoothing-length=5.6e-6")
        | ("smoothing-length", "kernel-gradient=renormalised smoothing-length=8.8e-6")
        // The cells manifest's first run leaks at the paper's resolution (escape at 27.6 us,
        // reports/cells), long after the smoke run's 1 us of inflation.
        | ("cells", "cell-radius=4.4e-5 fluid-mass=3.568e-10 lj-attraction=1e-11 lj-repulsion=5e-12 n-fluid=507 n-wall=711 osmotic-pressure=3.23e5 shear-modulus=1.72e7 turgor=3.23e5 wall-fluid-r0=1e0 wall-mass=3.568e-11")
        | ("cells", "cell-radius=1.14e-4 fluid-mass=6.206e-9 lj-attraction=1.18e-11 lj-repulsion=5.9e-12 n-fluid=11901 n-wall=4776 osmotic-pressure=2.36e5 shear-modulus=8.9e6 turgor=2.36e5 wall-fluid-r0=1.064e0 wall-mass=6.206e-10")
        | ("stability", "case=bending-x100")
        | ("stability", "case=quad-dry-0-1") => "done",
        _ => return None,
    })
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
        "cells",
    ] {
        assert!(
            files.iter().any(|f| f.file_stem().unwrap() == name),
            "experiments/{name}.toml"
        );
    }
    let mut checked = 0;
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
            let stem = f.file_stem().unwrap().to_string_lossy();
            let want = expected_status(&stem, &r.label).unwrap_or_else(|| {
                panic!(
                    "{stem} {}: no expected status for this sampled run",
                    r.label
                )
            });
            assert_eq!(status, want, "{stem} {}: {:?}", r.label, res.reason());
            checked += 1;
            let text = serde_json::to_string(&res.summary()).unwrap();
            assert!(
                !text.contains("NaN") && !text.contains("Infinity"),
                "{text}"
            );
        }
    }
    // the sample of the nine manifests: first, last, and one per scene and protocol
    assert_eq!(checked, 20, "sampled runs");
}
