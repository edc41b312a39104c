//! Manifests: grid sizes, canonical ids, and the manifests of experiments/ expand (every bad
//! manifest and its diagnostics: manifest_errors.rs).

use cellsph::manifest::{self, Experiment};
use std::path::Path;

fn parse(text: &str) -> Experiment {
    manifest::load_str(Path::new("test.toml"), text).unwrap_or_else(|d| panic!("{d:?}"))
}

#[test]
fn grid_sizes_of_product_zip_ablations_and_exclusions() {
    let product = parse(
        "name = \"g\"\n[grid.product]\npermeability = [2.5e-5, 2.5e-6]\nsmoothing-length = [6.0e-6, 6.8e-6, 7.6e-6]\n",
    );
    assert_eq!(product.runs.len(), 6);
    let zip = parse(
        "name = \"g\"\n[grid.product]\npermeability = [2.5e-5, 2.5e-6]\n[[grid.zip]]\nn-wall = [1008, 2067]\nn-fluid = [1050, 3082]\n",
    );
    assert_eq!(
        zip.runs.len(),
        4,
        "zip axes vary together: 2 x 2, not 2 x 2 x 2"
    );
    assert!(
        zip.runs
            .iter()
            .all(|r| (r.params.n_wall, r.params.n_fluid) == (1008, 1050)
                || (r.params.n_wall, r.params.n_fluid) == (2067, 3082))
    );
    let abl = parse(
        "name = \"g\"\n[grid.product]\npermeability = [2.5e-5, 2.5e-6]\n[grid.ablations]\nfull = []\nno-wc = [\"contraction\"]\nno-wc-wb = [\"contraction\", \"bending\"]\n",
    );
    assert_eq!(abl.runs.len(), 6);
    let off: Vec<_> = abl
        .runs
        .iter()
        .filter(|r| !r.params.term_contraction)
        .collect();
    assert_eq!(off.len(), 4);
    assert_eq!(
        abl.runs.iter().filter(|r| !r.params.term_bending).count(),
        2
    );
    assert!(abl.runs.iter().all(|r| r.ablation.is_some()));
    let excl = parse(
        "name = \"g\"\n[grid.product]\npermeability = [2.5e-5, 2.5e-6]\n[grid.ablations]\nfull = []\nno-wc = [\"contraction\"]\n[[grid.exclude]]\npermeability = 2.5e-5\nablation = \"no-wc\"\n",
    );
    assert_eq!(excl.runs.len(), 3);
    let none = parse("name = \"g\"\n");
    assert_eq!(none.runs.len(), 1, "no grid: the base run alone");
    assert_eq!(none.runs[0].label, "base");
}

#[test]
fn named_cases_are_one_axis_each_with_its_own_overrides_scene_and_protocol() {
    let exp = parse(
        "name = \"c\"\n[base.params]\nn-wall = 300\n[grid.product]\nwc-seed = [1, 2]\n\
         [grid.cases.stiff]\ncompression-modulus = \"200 MPa\"\ndt = \"1.5 ns\"\n\
         [grid.cases.dry]\nscene = \"pair\"\nprotocol = \"drying\"\ndryness-states = \"0.5\"\n\
         [grid.cases.plain]\n[[grid.exclude]]\ncase = \"plain\"\nwc-seed = 2\n",
    );
    assert_eq!(exp.runs.len(), 5, "2 seeds x 3 cases, less one excluded");
    let case = |name: &str| {
        exp.runs
            .iter()
            .filter(|r| r.label.contains(&format!("case={name}")))
            .collect::<Vec<_>>()
    };
    for r in case("stiff") {
        assert_eq!(r.params.compression_modulus_pa, 2e8);
        assert_eq!(r.params.dt_s, 1.5e-9);
        assert_eq!(r.params.n_wall, 300, "the base still applies");
        assert_eq!(r.protocol.name(), "inflation");
    }
    for r in case("dry") {
        assert_eq!(
            (r.scene.name(), r.protocol.name()),
            ("pair", "drying"),
            "a case may set the scene and the protocol"
        );
        assert_eq!(r.params.dryness_states, vec![0.5]);
        assert_eq!(r.params.dt_s, 4e-9, "another case's override does not leak");
    }
    assert_eq!(case("plain").len(), 1);
    assert_eq!(
        case("plain")[0].params,
        cellsph::model::params::Params {
            n_wall: 300,
            wc_seed: 1,
            ..Default::default()
        }
    );
    assert!(exp.runs.iter().all(|r| r.label.starts_with("wc-seed=")));
}

#[test]
fn ids_ignore_how_a_parameter_is_written_and_change_with_its_value() {
    let a =
        parse("name = \"a\"\n[base.params]\nsmoothing-length = 6.8e-6\npermeability = 2.5e-6\n");
    let b = parse(
        "name = \"b\"\n[base.params]\npermeability = 2.50e-6\nsmoothing_length = \"6.80 um\"\n",
    );
    let c = parse("name = \"c\"\n");
    let d = parse("name = \"d\"\n[base.params]\nkernel = \"cubic_spline\"\nn-wall = 2067\n");
    assert_eq!(a.runs[0].id, b.runs[0].id, "key order, 6.8 vs 6.80, units");
    assert_eq!(
        a.runs[0].id, c.runs[0].id,
        "defaults written out or left out"
    );
    assert_eq!(c.runs[0].id, d.runs[0].id);
    let e = parse("name = \"e\"\n[base.params]\nsmoothing-length = 6.9e-6\n");
    assert_ne!(
        e.runs[0].id, c.runs[0].id,
        "a changed parameter is a new run"
    );
    let f = parse("name = \"f\"\n[recording]\nframes = [\"end\"]\n");
    assert_ne!(
        f.runs[0].id, c.runs[0].id,
        "a changed recording is a new run"
    );
    assert_eq!(c.runs[0].id.len(), 16);
}

#[test]
fn every_manifest_in_experiments_expands() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let exp =
                manifest::load(&path).unwrap_or_else(|d| panic!("{}: {d:#?}", path.display()));
            assert!(!exp.runs.is_empty());
            n += 1;
        }
    }
    assert!(n >= 1);
}
