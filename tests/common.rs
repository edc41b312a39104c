//! Small scenes shared by the tests.

use cellsph::model::params::Params;
use cellsph::scene::{self, Built};

/// A small cell (hundreds of particles) with h scaled to keep the paper's neighbour count.
pub fn small_params(n_wall: usize, n_fluid: usize) -> Params {
    let mut p = Params {
        n_wall,
        n_fluid,
        ..Params::default()
    };
    // h = 0.8954 x the fluid placement spacing keeps ~17 neighbours (docs/model.md 0.8)
    let spacing = (4.0 / 3.0 * std::f64::consts::PI * (72e-6f64).powi(3) / n_fluid as f64).cbrt();
    if n_fluid > 0 {
        // (without fluid the spacing is infinite, and so would the lists' skin of 0.1 h be)
        p.smoothing_length_m = 0.8954 * spacing;
    }
    // The published LJ strengths hold turgor at the paper's 2067-particle wall; a coarser wall has
    // larger holes and more load per particle (it leaks at 500 without this).
    p.lj_resolution_scaling = n_wall < 2067;
    p
}

pub fn build(p: &Params) -> Built {
    scene::single_cell(p).expect("valid scene")
}

/// The tiny grid's manifest head (200 wall / 250 fluid particles, a 1 us relaxation and 1-2 us of
/// inflation), as a literal so tests can `concat!` their own sections onto it.
#[macro_export]
macro_rules! tiny_manifest {
    () => {
        r#"
name = "tiny"
[base.params]
n-wall = 200
n-fluid = 250
smoothing-length = "13 um"
lj-resolution-scaling = true
relax-time = "1 us"
max-time = "2 us"
min-time = "1 us"
"#
    };
}

/// A recorded run.json (the default `harness simulate`, recorded by this version) to build
/// fixture records from: the analysis stage reads only complete records.
pub fn record_fixture(
    run_id: &str,
    label: &str,
    wall_seconds: f64,
    mce_percent: f64,
) -> cellsph::record::RunRecord {
    let text = include_str!("fixtures/run.json");
    let mut r: cellsph::record::RunRecord = serde_json::from_str(text).expect("the fixture reads");
    r.run_id = run_id.into();
    r.label = label.into();
    r.wall_seconds = wall_seconds;
    r.cpu_seconds = wall_seconds;
    let s = r.summary.as_mut().expect("a done run has a summary");
    s.mce_percent = Some(mce_percent);
    s.steps = 100;
    s.n_wall = 10;
    s.n_fluid = 20;
    r
}

/// Appends a row that names only some columns of `t`'s schema (the others null).
pub fn push_partial(t: &mut cellsph::record::table::Table, row: serde_json::Value) {
    let mut full: serde_json::Map<String, serde_json::Value> = t
        .schema
        .iter()
        .map(|c| (c.name.to_string(), serde_json::Value::Null))
        .collect();
    for (k, v) in row.as_object().expect("a row is an object") {
        assert!(full.contains_key(k), "`{k}` is not a column");
        full.insert(k.clone(), v.clone());
    }
    t.push_json(&serde_json::Value::Object(full))
        .expect("the row fits the schema");
}
