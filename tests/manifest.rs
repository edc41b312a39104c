//! Manifests: grid sizes, canonical ids, materials, and the manifests of experiments/ expand
//! (every bad manifest and its diagnostics: manifest_errors.rs).

use cellsph::manifest::{self, Experiment, Protocol, Recording, RunSpec, id, material};
use cellsph::model::params::Params;
use cellsph::scene::Scene;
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

/// The parameters of the seed's Table 1 (docs/model.md 4.1), every one of which apple.toml sets.
const TABLE_1: &[&str] = &[
    "cell-radius",
    "shear-modulus",
    "wall-thickness",
    "fluid-mass",
    "wall-mass",
    "damping",
    "viscosity",
    "smoothing-length",
    "turgor",
    "osmotic-pressure",
    "permeability",
    "compression-modulus",
    "n-fluid",
    "n-wall",
    "lj-attraction",
    "lj-repulsion",
    "bending-stiffness",
    "contraction-coefficient",
    "pectin-stiffness",
    "pectin-gap",
    "lj-cell-cell",
];

fn materials_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/materials")
}

#[test]
fn apple_toml_sets_table_1_and_every_value_is_the_default_bit_for_bit() {
    let path = materials_dir().join("apple.toml");
    let apple = material::read(&path, &std::fs::read_to_string(&path).unwrap())
        .unwrap_or_else(|d| panic!("{d:#?}"));
    assert_eq!(apple.name, "apple");
    let mut keys: Vec<&str> = apple.params.iter().map(|(k, _)| k.as_str()).collect();
    keys.sort();
    let mut table = TABLE_1.to_vec();
    table.sort();
    assert_eq!(keys, table, "apple.toml sets Table 1, no more, no less");
    // the text Params::get writes is the shortest that reads back to the same f64: equal text,
    // equal bits (the run ids hash this text)
    let defaults = Params::default();
    for (k, v) in &apple.params {
        assert_eq!(Some(v.clone()), defaults.get(k), "apple.toml's {k}");
    }
    // and so a manifest naming apple, or no material, runs the defaults under the same id
    let named = parse("name = \"a\"\n[base]\nmaterial = \"apple\"\n");
    let none = parse("name = \"a\"\n");
    assert_eq!(named.runs[0].params, defaults);
    assert_eq!(named.runs[0].id, none.runs[0].id);
    assert_eq!(named.runs[0].material.name(), "apple");
    let base = RunSpec::base(
        defaults,
        Scene::Single,
        Protocol::Inflation,
        Recording::none(),
    );
    assert_eq!(named.runs[0].id, base.id, "harness simulate's apple run");
    let text = id::canonical(
        Scene::Single,
        Protocol::Inflation,
        named.runs[0].material.clone(),
        &named.runs[0].params,
        &named.runs[0].recording,
    );
    assert!(text.contains("\nmaterial=apple\n"), "{text}");
}

#[test]
fn every_file_of_data_materials_is_built_in_as_it_is_on_disk() {
    let mut on_disk: Vec<(String, String)> = std::fs::read_dir(materials_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            (stem, std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    on_disk.sort();
    let mut built_in: Vec<(String, String)> = material::BUILT_IN
        .iter()
        .map(|(n, t)| (n.to_string(), t.to_string()))
        .collect();
    built_in.sort();
    assert_eq!(built_in, on_disk);
    for (name, text) in material::BUILT_IN {
        let m = material::read(Path::new(name), text).unwrap_or_else(|d| panic!("{d:#?}"));
        assert_eq!(m.name, *name, "a built-in material is named by its file");
        let exp = parse(&format!("name = \"m\"\n[base]\nmaterial = \"{name}\"\n"));
        assert_eq!(exp.runs[0].material.name(), *name);
    }
}

/// A manifest in tests/fixtures/ whose material is `material`.
fn with_material(material: &str, more: &str) -> Experiment {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let text = format!("name = \"m\"\n[base]\nmaterial = \"{material}\"\n{more}");
    manifest::load_str(&dir.join("m.toml"), &text).unwrap_or_else(|d| panic!("{d:#?}"))
}

#[test]
fn a_users_material_file_sets_its_parameters_and_the_manifest_overrides_them() {
    // relative to the manifest's folder (tests/fixtures/), wherever the process runs
    let exp = with_material(
        "materials/mine.toml",
        "[base.params]\nturgor = \"120 kPa\"\n[grid.cases.plain]\n[grid.cases.radius]\ncell-radius = \"70 um\"\n",
    );
    let run = |case: &str| {
        exp.runs
            .iter()
            .find(|r| r.label == format!("case={case}"))
            .unwrap()
    };
    assert_eq!(
        run("plain").params,
        Params {
            cell_radius_m: 60e-6,
            shear_modulus_pa: 36e6,
            turgor_pa: 120e3,
            ..Default::default()
        },
        "the material over the defaults, the manifest's [base.params] over the material"
    );
    assert_eq!(
        run("radius").params.cell_radius_m,
        70e-6,
        "a case over both"
    );
    assert_eq!(run("radius").params.shear_modulus_pa, 36e6);
    assert_eq!(run("plain").material.name(), "materials/mine.toml");
    // the file is part of the id: with the material's values undone, the parameters are the
    // defaults, and still not apple's run
    let undone = with_material(
        "materials/mine.toml",
        "[base.params]\ncell-radius = \"75 um\"\nshear-modulus = \"18 MPa\"\nturgor = \"200 kPa\"\n",
    );
    let apple = with_material("apple", "");
    assert_eq!(undone.runs[0].params, apple.runs[0].params);
    assert_ne!(undone.runs[0].id, apple.runs[0].id);
}

#[test]
fn the_binary_reads_built_in_materials_and_a_users_file_from_any_folder() {
    let (elsewhere, study) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/materials/mine.toml"),
        study.path().join("mine.toml"),
    )
    .unwrap();
    for material in ["apple", "mine.toml"] {
        let path = study.path().join("m.toml");
        std::fs::write(
            &path,
            format!(
                "name = \"m\"\n[base]\nmaterial = \"{material}\"\n[base.params]\nn-wall = 300\n"
            ),
        )
        .unwrap();
        let out = crate::binary::harness()
            .current_dir(elsewhere.path())
            .args(["expand".as_ref(), path.as_os_str(), "--out".as_ref()])
            .arg(elsewhere.path().join("runs"))
            .output()
            .unwrap();
        crate::binary::assert_exit(&out, 0, material);
        let id = &manifest::load(&path).unwrap().runs[0].id;
        assert!(
            crate::binary::stdout(&out).contains(id.as_str()),
            "{material}"
        );
    }
}
