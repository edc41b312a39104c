//! `harness bench`: timed steps of benchmark scenes, reported as ms per step, particle-steps per
//! second and pair interactions per second. Timings are figures for notes and reports, never
//! assertions in tests.

use crate::model::kernel::Kernel;
use crate::model::params::Params;
use crate::model::profile::Profile;
use crate::model::system::System;
use crate::scene::dam_break::DamBreak;
use crate::scene::{self, Scene};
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

/// Steps `steps` times, appending each step's wall time [s] to `each`, and with `phases`, each
/// step's own phase times (the system profiled afresh every step).
fn timed_steps(
    sys: &mut System,
    steps: usize,
    each: &mut Vec<f64>,
    mut phases: Option<&mut Vec<Phases>>,
) {
    for _ in 0..steps {
        if phases.is_some() {
            sys.profile = Some(Profile::default());
        }
        let t = Instant::now();
        sys.step();
        each.push(t.elapsed().as_secs_f64());
        if let (Some(all), Some(p)) = (phases.as_deref_mut(), &sys.profile) {
            all.push(p.phases.clone());
        }
    }
}

/// The upper median of `v` (sorted in place); 0 for none.
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// One step's (phase, seconds), as [`Profile::phases`].
type Phases = Vec<(&'static str, f64)>;

/// Per phase, in the order phases first ran: the median over steps of its time [s], a step
/// in which it did not run counting as 0 (so a list rebuild every few dozen steps has median 0,
/// as it has no weight in the median step time).
fn phase_medians(steps: &[Phases]) -> Vec<(&'static str, f64)> {
    let mut names: Vec<&'static str> = Vec::new();
    for (name, _) in steps.iter().flatten() {
        if !names.contains(name) {
            names.push(name);
        }
    }
    names
        .into_iter()
        .map(|name| {
            let mut t: Vec<f64> = steps
                .iter()
                .map(|s| s.iter().find(|(n, _)| *n == name).map_or(0.0, |(_, t)| *t))
                .collect();
            (name, median(&mut t))
        })
        .collect()
}

fn time_steps(sys: &mut System, steps: usize) -> Timing {
    let mut each = Vec::with_capacity(steps);
    let start = Instant::now();
    timed_steps(sys, steps, &mut each, None);
    let total = start.elapsed().as_secs_f64();
    Timing {
        mean: total / steps.max(1) as f64,
        median: median(&mut each),
        total,
    }
}

/// The cell scene mid-inflation (the terms an inflation builds, the flux on) after `warmup` steps.
pub fn cell_system(p: &Params, cells: Scene, warmup: usize) -> Result<System, Vec<String>> {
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

/// The inflating cells of `cells` (one, or the pair or quad aggregate with its pectin springs
/// and cell-cell repulsion), stepped `warmup` steps with the flux on, then `steps` timed steps.
pub fn bench_cell(
    p: &Params,
    cells: Scene,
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
        "cells": cells.n_cells(),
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
/// largest over the block pairs of the ratio of their medians. With `profile`, also each phase's
/// median time a step on either pool and their ratio (where the speed-up is lost).
pub fn thread_scaling(
    sys: &mut System,
    threads: usize,
    steps: usize,
    blocks: usize,
    profile: bool,
) -> Result<serde_json::Value, Vec<String>> {
    let pool = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| vec![format!("cannot start {n} threads: {e}")])
    };
    let (one, many) = (pool(1)?, pool(threads)?);
    // the profile is the measurement's own: the caller's (if any) is set aside and put back
    let callers_profile = sys.profile.take();
    let blocks = blocks.max(1);
    let per_block = (steps / blocks).max(1);
    let (mut all_one, mut all_many, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    let mut phases = [Vec::new(), Vec::new()];
    for b in 0..blocks {
        let mut times = [Vec::new(), Vec::new()];
        let order = if b % 2 == 0 { [0, 1] } else { [1, 0] };
        for k in order {
            let p = if k == 0 { &one } else { &many };
            let (t, ph) = (&mut times[k], profile.then_some(&mut phases[k]));
            p.install(|| timed_steps(sys, per_block, t, ph));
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
    sys.profile = callers_profile;
    let profile = profile.then(|| {
        let (p1, pn) = (phase_medians(&phases[0]), phase_medians(&phases[1]));
        let phase = |(name, t1): (&str, f64)| {
            let tn = pn.iter().find(|(n, _)| *n == name).map_or(0.0, |(_, t)| *t);
            let ratio = if tn > 0.0 {
                json!(t1 / tn)
            } else {
                json!(null)
            };
            (
                name.to_string(),
                json!({"ms_1_thread": t1 * 1e3, "ms_threads": tn * 1e3, "speedup": ratio}),
            )
        };
        serde_json::Value::Object(p1.into_iter().map(phase).collect())
    });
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
        "profile_median_ms_per_step": profile,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_medians_count_a_phase_missing_from_a_step_as_zero() {
        let steps: Vec<Phases> = vec![
            vec![("density", 3.0), ("forces", 5.0)],
            vec![("density", 1.0), ("rebuild", 9.0), ("forces", 4.0)],
            vec![("density", 2.0), ("forces", 6.0)],
        ];
        // first-run order; the rebuild ran in one step of three, so its median is 0
        assert_eq!(
            phase_medians(&steps),
            vec![("density", 2.0), ("forces", 5.0), ("rebuild", 0.0)]
        );
    }

    #[test]
    fn a_profiled_scaling_run_times_every_phase_on_both_pools() {
        let mut sys = dam_break_system(6, 0);
        let v = thread_scaling(&mut sys, 2, 8, 2, true).expect("pools start");
        let phases = v["profile_median_ms_per_step"]
            .as_object()
            .expect("a profile with --profile");
        for phase in ["density and pressure", "sph_pressure_viscosity"] {
            let p = &phases[phase];
            assert!(p["ms_1_thread"].as_f64().unwrap() > 0.0, "{phase}: {p}");
            assert!(p["ms_threads"].as_f64().unwrap() > 0.0, "{phase}: {p}");
        }
        // the profile is the measurement's own: the system is left unprofiled
        assert!(sys.profile.is_none());
        let v = thread_scaling(&mut sys, 2, 4, 2, false).expect("pools start");
        assert!(v["profile_median_ms_per_step"].is_null());
    }
}
