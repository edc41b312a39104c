//! `harness bench`: timed steps of benchmark scenes, reported as ms per step, particle-steps per
//! second and pair interactions per second. Timings are figures for notes and reports, never
//! assertions in tests.

use crate::model::params::Params;
use crate::scene;
use serde_json::json;
use std::time::Instant;

pub fn bench_cell(
    p: &Params,
    warmup: usize,
    steps: usize,
    threads: usize,
) -> Result<serde_json::Value, Vec<String>> {
    let mut built = scene::single_cell(p)?;
    let sys = &mut built.system;
    for f in &mut sys.flux {
        f.on = true;
    }
    for _ in 0..warmup {
        sys.step();
    }
    let fluid_pairs = sys.fluid_pairs_in_support();
    let wall_fluid_pairs = sys.nb.fw.total();
    let rebuilds_before = sys.nb.rebuilds;
    let start = Instant::now();
    for _ in 0..steps {
        sys.step();
    }
    let secs = start.elapsed().as_secs_f64();
    let (nw, nf) = (sys.state.n_wall(), sys.state.n_fluid());
    let per_step = secs / steps.max(1) as f64;
    // each fluid-fluid pair is visited from both sides by density, pressure and viscosity
    let pairs_per_step = fluid_pairs + 2 * wall_fluid_pairs;
    Ok(json!({
        "scene": "cell",
        "threads": threads,
        "n_wall": nw,
        "n_fluid": nf,
        "steps": steps,
        "wall_seconds": secs,
        "ms_per_step": per_step * 1e3,
        "steps_per_second": 1.0 / per_step,
        "particle_steps_per_second": (nw + nf) as f64 / per_step,
        "fluid_neighbours_per_particle": fluid_pairs as f64 / nf.max(1) as f64,
        "pair_interactions_per_step": pairs_per_step,
        "pair_interactions_per_second": pairs_per_step as f64 / per_step,
        "neighbour_rebuilds": sys.nb.rebuilds - rebuilds_before,
    }))
}
