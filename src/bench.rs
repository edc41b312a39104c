//! `harness bench`: timed steps of benchmark scenes, reported as ms per step, particle-steps per
//! second and pair interactions per second. Timings are figures for notes and reports, never
//! assertions in tests.

use crate::model::kernel::Kernel;
use crate::model::params::Params;
use crate::model::system::System;
use crate::scene;
use crate::scene::dam_break::DamBreak;
use serde_json::json;
use std::time::Instant;

/// Wall time of `steps` steps, each timed: mean, median and total [s].
struct Timing {
    mean: f64,
    median: f64,
    total: f64,
}

/// The profile of the timed steps, in ms per step per phase (when `--profile`).
fn profile_json(sys: &System, steps: usize) -> serde_json::Value {
    match &sys.profile {
        Some(p) => serde_json::Value::Object(
            p.phases
                .iter()
                .map(|(k, t)| (k.to_string(), json!(t * 1e3 / steps.max(1) as f64)))
                .collect(),
        ),
        None => serde_json::Value::Null,
    }
}

/// Steps `steps` times, appending each step's wall time [s] to `each`.
fn timed_steps(sys: &mut System, steps: usize, each: &mut Vec<f64>) {
    for _ in 0..steps {
        let t = Instant::now();
        sys.step();
        each.push(t.elapsed().as_secs_f64());
    }
}

fn time_steps(sys: &mut System, steps: usize) -> Timing {
    let mut each = Vec::with_capacity(steps);
    let start = Instant::now();
    timed_steps(sys, steps, &mut each);
    let total = start.elapsed().as_secs_f64();
    each.sort_by(f64::total_cmp);
    Timing {
        mean: total / steps.max(1) as f64,
        median: each.get(each.len() / 2).copied().unwrap_or(0.0),
        total,
    }
}

/// The cell scene mid-inflation (the terms an inflation builds, the flux on) after `warmup` steps.
pub fn cell_system(p: &Params, cells: usize, warmup: usize) -> Result<System, Vec<String>> {
    let mut sys = scene::build(p, cells, false)?.system;
    for f in &mut sys.flux {
        f.on = true;
    }
    for _ in 0..warmup {
        sys.step();
    }
    Ok(sys)
}

/// The dam break at n^3 fluid particles after `warmup` steps.
pub fn dam_break_system(n: usize, warmup: usize) -> System {
    let mut sys = DamBreak::new(n).build();
    for _ in 0..warmup {
        sys.step();
    }
    sys
}

/// The inflating scene of `cells` cells (1, or the pair or quad aggregate with its pectin springs
/// and cell-cell repulsion), stepped `warmup` steps with the flux on, then `steps` timed steps.
pub fn bench_cell(
    p: &Params,
    cells: usize,
    warmup: usize,
    steps: usize,
    threads: usize,
    profile: bool,
) -> Result<serde_json::Value, Vec<String>> {
    let mut sys = cell_system(p, cells, warmup)?;
    let sys = &mut sys;
    let fluid_pairs = sys.fluid_pairs_in_support();
    let wall_fluid_pairs = sys.nb.fw.total();
    let rebuilds_before = sys.nb.rebuilds;
    sys.profile = profile.then(Default::default);
    let timing = time_steps(sys, steps);
    let (secs, per_step) = (timing.total, timing.mean);
    let (nw, nf) = (sys.state.n_wall(), sys.state.n_fluid());
    // each fluid-fluid pair is visited from both sides by density, pressure and viscosity
    let pairs_per_step = fluid_pairs + 2 * wall_fluid_pairs;
    Ok(json!({
        "scene": "cell",
        "cells": cells,
        "threads": threads,
        "n_wall": nw,
        "n_fluid": nf,
        "steps": steps,
        "wall_seconds": secs,
        "ms_per_step": per_step * 1e3,
        "ms_per_step_median": timing.median * 1e3,
        "steps_per_second": 1.0 / per_step,
        "particle_steps_per_second": (nw + nf) as f64 / per_step,
        "fluid_neighbours_per_particle": fluid_pairs as f64 / nf.max(1) as f64,
        "pair_interactions_per_step": pairs_per_step,
        "pair_interactions_per_second": pairs_per_step as f64 / per_step,
        "neighbour_rebuilds": sys.nb.rebuilds - rebuilds_before,
        "profile_ms_per_step": profile_json(sys, steps),
    }))
}

/// The peers' dam break (scene/dam_break.rs) at n^3 fluid particles: `warmup` untimed steps,
/// then `steps` timed ones. The figures are named as the peers' scripts name theirs.
pub fn bench_dam_break(
    n: usize,
    warmup: usize,
    steps: usize,
    threads: usize,
    profile: bool,
) -> serde_json::Value {
    let case = DamBreak::new(n);
    let mut sys = dam_break_system(n, warmup);
    let rebuilds_before = sys.nb.rebuilds;
    sys.profile = profile.then(Default::default);
    let timing = time_steps(&mut sys, steps);
    let (secs, per_step) = (timing.total, timing.mean);
    let (nw, nf) = (sys.state.n_wall(), sys.state.n_fluid());
    // neighbours as the peers count them: fluid within the support (self excluded) and
    // boundary particles within the wall-fluid range
    let ff = sys.fluid_pairs_in_support() as f64 / nf as f64;
    let f = &sys.state.fluid;
    let fb = (0..nf)
        .map(|i| {
            sys.nb
                .fw
                .of(i)
                .iter()
                .filter(|&&k| (f.x[i] - sys.state.wall.x[k as usize]).length() < case.dx())
                .count()
        })
        .sum::<usize>() as f64
        / nf as f64;
    let vmax = f.v.iter().map(|v| v.length()).fold(0.0, f64::max);
    let escaped =
        f.x.iter()
            .filter(|x| x.x < 0.0 || x.y < 0.0 || x.z < 0.0 || x.x > 2.0 || x.z > 1.0)
            .count();
    // passes over the neighbour lists a step: density, pressure + viscosity, wall repulsion
    let passes = 2.0;
    json!({
        "scene": "dam-break",
        "code": format!("cellsph {}", env!("CARGO_PKG_VERSION")),
        "method": "WCSPH, kick-drift-kick, summation density, Tait EOS clamped at 0",
        "kernel": "cubic spline, h = dx, support 2dx",
        "precision": "f64",
        "nside": n,
        "threads": threads,
        "n_fluid": nf,
        "n_boundary": nw,
        "steps": steps,
        "warmup_steps": warmup,
        "dt": sys.dt,
        "wall_seconds": secs,
        "ms_per_step": per_step * 1e3,
        "s_per_step": per_step,
        "s_per_step_median": timing.median,
        "fluid_particle_steps_per_s": nf as f64 / per_step,
        "ns_per_fluid_particle_step": per_step * 1e9 / nf as f64,
        "ns_per_fluid_particle_step_median": timing.median * 1e9 / nf as f64,
        "nbrs_fluid_fluid_excl_self": ff,
        "nbrs_fluid_boundary": fb,
        "neighbour_list_entries_per_particle": sys.nb.ff.total() as f64 / nf as f64,
        "passes_per_step": passes,
        "pair_interactions_per_s": nf as f64 * (ff * passes + fb) / per_step,
        "neighbour_rebuilds": sys.nb.rebuilds - rebuilds_before,
        "support_m": Kernel::SUPPORT * case.dx(),
        "vmax_end": vmax,
        "escaped_particles": escaped,
        "profile_ms_per_step": profile_json(&sys, steps),
    })
}

/// The 1 -> `threads` speed-up of a scene, measured so that the load of other tenants of a
/// shared machine cancels: one warmed-up scene stepped in `blocks` pairs of
/// adjacent blocks of `steps / blocks` steps, one block on a 1-thread pool and one on a
/// `threads`-thread pool, in ABBA order (a drifting load favours neither), every step timed.
/// Separate runs of 1 and 2 threads seconds apart see different load, and a 2-thread step
/// waits for the slower of two cores, so their ratio is biased low on a busy host.
/// The speed-up is the ratio of the two median step times; beside it the median, least and
/// largest over the block pairs of the ratio of their medians.
pub fn thread_scaling(
    sys: &mut System,
    threads: usize,
    steps: usize,
    blocks: usize,
) -> Result<serde_json::Value, Vec<String>> {
    let pool = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| vec![format!("cannot start {n} threads: {e}")])
    };
    let (one, many) = (pool(1)?, pool(threads)?);
    let blocks = blocks.max(1);
    let per_block = (steps / blocks).max(1);
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (mut all_one, mut all_many, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for b in 0..blocks {
        let mut times = [Vec::new(), Vec::new()];
        let order = if b % 2 == 0 { [0, 1] } else { [1, 0] };
        for k in order {
            let p = if k == 0 { &one } else { &many };
            let t = &mut times[k];
            p.install(|| timed_steps(sys, per_block, t));
        }
        all_one.extend_from_slice(&times[0]);
        all_many.extend_from_slice(&times[1]);
        let [mut t1, mut tn] = times;
        ratios.push(median(&mut t1) / median(&mut tn));
    }
    let (m1, mn) = (median(&mut all_one), median(&mut all_many));
    let least = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    let largest = ratios.iter().copied().fold(0.0, f64::max);
    let block_median = median(&mut ratios);
    Ok(json!({
        "threads": threads,
        "blocks": blocks,
        "steps_per_block": per_block,
        "n_wall": sys.state.n_wall(),
        "n_fluid": sys.state.n_fluid(),
        "ms_per_step_median_1_thread": m1 * 1e3,
        "ms_per_step_median_threads": mn * 1e3,
        "speedup": m1 / mn,
        "speedup_block_median": block_median,
        "speedup_block_least": least,
        "speedup_block_largest": largest,
    }))
}
