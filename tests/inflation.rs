//! A cell inflates: water enters by the flux law dM/dt = rho_0 L_p A (pi - P), the mean pressure
//! reaches the osmotic pressure, the mass gained is what the cell's capacitance holds at that
//! pressure, the bookkeeping closes, and the paper's cell ends at its committed MCE.

use crate::common::{build, small_params};
use cellsph::manifest::Protocol;
use cellsph::model::inflation::{self, Phase, Status};
use cellsph::model::params::Params;
use cellsph::model::system::System;
use cellsph::runner::single;
use cellsph::scene::{self, Scene};

/// The mass-weighted mean density of cell 0's fluid: the calibrated rho_0 when read at the switch
/// to inflation (docs/model.md 0.5 item 2), computed here from the particles.
fn mass_weighted_density(sys: &System) -> f64 {
    let f = &sys.state.fluid;
    let r = sys.state.cells[0].fluid.clone();
    let m: f64 = f.m[r.clone()].iter().sum();
    r.map(|i| f.m[i] * f.rho[i]).sum::<f64>() / m
}

/// One sample of the inflation: t, fluid mass, mean pressure, wall area.
#[derive(Clone, Copy, Debug)]
struct Row {
    t: f64,
    m: f64,
    p: f64,
    a: f64,
}

/// Sample intervals skipped after the switch to inflation: the recalibration of rho_0 sets P to
/// 0 under a fluid the relaxation left loaded, and the pressure swings back (to 25 kPa in the
/// paper's cell, 150 kPa in the 500-particle one) and settles within 0.3 us, faster than samples
/// 0.1 us apart resolve.
const SWITCH_TRANSIENT: usize = 3;

/// The flux law checked sample by sample: between samples n and n+1 (25 steps) the mass changes
/// by dt times the sum of the law over the steps, which the trapezoid of the law at the two
/// samples approximates to the pressure's curvature over 0.1 us. Each interval after the switch
/// transient must have |dM/dt (finite difference) - law (trapezoid)| within `rel` of the larger
/// |law| at its ends plus `floor` of the initial rate rho_0 L_p A_0 pi (for the rates near 0
/// once P jitters about pi). Returns the worst error in units of that tolerance (fails above 1)
/// and the interval.
fn flux_law_error(rows: &[Row], rho0: f64, lp: f64, pi: f64, rel: f64, floor: f64) -> (f64, usize) {
    let law = |r: &Row| rho0 * lp * r.a * (pi - r.p);
    let scale = law(&rows[0]);
    let mut worst = (0.0, 0);
    for (n, w) in rows.windows(2).enumerate().skip(SWITCH_TRANSIENT) {
        let fd = (w[1].m - w[0].m) / (w[1].t - w[0].t);
        let (a, b) = (law(&w[0]), law(&w[1]));
        let e = (fd - 0.5 * (a + b)).abs() / (rel * a.abs().max(b.abs()) + floor * scale);
        if e > worst.0 {
            worst = (e, n);
        }
    }
    worst
}

#[test]
fn small_cell_inflates_to_turgor_and_ends_done() {
    let mut p = small_params(500, 700);
    p.permeability_m_per_pa_s = 2.5e-5;
    p.max_time_s = 60e-6;
    // steady state is not tested before 30 us, over ten flux time constants: where the pressure
    // stands then is the flux law's doing, not the steady-state test's 0.5 % pressure criterion
    p.min_time_s = 30e-6;
    let mut b = build(&p);
    let cfg = scene::inflation_config(&p, &b);
    let mut rows: Vec<Row> = Vec::new();
    let mut transferred = Vec::new();
    let mut rho0 = None;
    let out = inflation::run(&mut b.system, &cfg, &mut |s, sys| {
        if s.phase == Phase::Inflate {
            rho0.get_or_insert_with(|| mass_weighted_density(sys));
            rows.push(Row {
                t: s.t_s,
                m: s.fluid_mass_kg,
                p: s.mean_pressure_pa,
                a: s.wall_area_m2,
            });
            transferred.push(s.transferred_mass_kg);
        }
        true
    });
    assert_eq!(out.status, Status::Done, "{:?}", out.status);
    assert!(out.steady, "not steady after {:e} s", out.simulated_s);
    let (first, last) = (rows[0], *rows.last().unwrap());
    // the mean pressure at the turgor the flux drives it to, within the 0.3 % the prototype
    // reached it by (docs/model.md 0.5 item 4): tighter than the steady test's 0.5 %
    let pbar = out.summary.mean_pressure_pa;
    assert!(
        (pbar / p.turgor_pa - 1.0).abs() < 3e-3,
        "mean pressure {pbar} Pa against the turgor {} Pa",
        p.turgor_pa
    );
    // the water that came in is the flux law's integral over the inflation, rho_0 L_p A (pi - P)
    // at the samples by the trapezoid (rho_0 read off the particles at the switch)
    let rho0 = rho0.unwrap();
    let law = |r: &Row| rho0 * p.permeability_m_per_pa_s * r.a * (p.osmotic_pa - r.p);
    let integral: f64 = rows[SWITCH_TRANSIENT..]
        .windows(2)
        .map(|w| 0.5 * (law(&w[0]) + law(&w[1])) * (w[1].t - w[0].t))
        .sum();
    let gain = last.m - rows[SWITCH_TRANSIENT].m;
    assert!(
        (gain / integral - 1.0).abs() < 0.01,
        "gained {gain:e} kg, the flux law's integral is {integral:e} kg"
    );
    assert!(gain > 0.05 * first.m, "gained {gain:e} kg");
    // mass rises monotonically on the whole (allow ringing of 0.5 % of the gain)
    let mut peak: f64 = 0.0;
    for r in &rows {
        assert!(
            r.m >= peak - 0.005 * gain,
            "mass fell from {peak} to {}",
            r.m
        );
        peak = peak.max(r.m);
    }
    // bookkeeping: M(t) = M(relaxed) + transferred
    let t = (transferred[0], *transferred.last().unwrap());
    assert!((last.m - (first.m - t.0 + t.1)).abs() < 1e-9 * last.m);
    assert!(out.summary.mce_percent.is_finite());
}

/// The paper's cell (`harness simulate` with every default: 2067 wall / 3082 fluid, h = 6.8 um,
/// L_p = 2.5e-6, dt = 4 ns), inflated to steady state once (about 20 s on 2 threads).
#[test]
fn the_paper_cell_inflates_by_the_flux_law_to_its_committed_mce() {
    let p = Params::default();
    let mut rows: Vec<Row> = Vec::new();
    let mut rho0 = None;
    let r = single::run(&p, Scene::Single, Protocol::Inflation, 2, &mut |s, sys| {
        if s.phase == Phase::Inflate {
            rho0.get_or_insert_with(|| mass_weighted_density(sys));
            rows.push(Row {
                t: s.t_s,
                m: s.fluid_mass_kg,
                p: s.mean_pressure_pa,
                a: s.wall_area_m2,
            });
        }
        true
    })
    .expect("valid");
    assert_eq!(r.status().name(), "done", "{:?}", r.reason());
    assert!(r.outcome.steady);
    let o = &r.outcome;
    // The headline: the MCE the reports commit (reports/smoothing-length and reports/resolution:
    // -0.7886 %; README and docs/model.md 0.5 item 5: -0.79 %), held to the digits the README
    // prints. Runs are bit-reproducible (the same bits on 1 and 2 threads, run after run), and
    // round-off does not move it either: dt, K or pi changed by 1e-12 of themselves shift it by
    // under 1e-11 percentage points. So only a change to the physics or its numerics trips this,
    // and one as small as the time step's (1, 2 and 4 ns give -0.772, -0.759, -0.789 %,
    // docs/model.md 2.14) does: whoever makes one regenerates the reports with it.
    let mce = o.summary.mce_percent;
    assert!(
        (-0.795..-0.785).contains(&mce),
        "MCE {mce} % against the committed -0.79 %"
    );
    // The flux law, sample by sample after the switch transient: within 0.3 % of the local rate
    // plus 0.1 % of the initial one (the trapezoid's error over 25 steps, measured at most 0.15 %
    // of the rate here; the floor covers the rates near 0 once P jitters about pi). rho_0 is read
    // off the particles at the switch, not taken from the code's flux.
    let rho0 = rho0.unwrap();
    let (err, at) = flux_law_error(
        &rows,
        rho0,
        p.permeability_m_per_pa_s,
        p.osmotic_pa,
        3e-3,
        1e-3,
    );
    assert!(
        err <= 1.0,
        "dM/dt off the flux law by {err} x its tolerance at interval {at}"
    );
    // The mass gained is what the cell's capacitance holds at the pressure it reached: C = 1.45e-15
    // kg/Pa measured on the prototype at this resolution (docs/model.md 0.5 item 4; 2.6x the
    // estimate of 2.11, the LJ layer compressing). C is given to 3 digits, and the prototype's own
    // gain (16.8 % at 200 kPa) is 2.4 % off what it predicts: a 3 % band.
    let m0 = rows[0].m;
    let gain = o.summary.fluid_mass_kg / m0 - 1.0;
    let predicted = 1.45e-15 * (o.summary.mean_pressure_pa - rows[0].p) / m0;
    assert!(
        (gain / predicted - 1.0).abs() < 0.03,
        "gained {gain} of the mass, the measured capacitance holds {predicted} at {} Pa",
        o.summary.mean_pressure_pa
    );
}

#[test]
fn cells_side_by_side_each_evolve_as_the_single_cell_does() {
    use glam::DVec3;
    let mut p = crate::common::small_params(200, 300);
    // cells that do not interact: no pectin (its pair range, t_p + one 18 um edge of this coarse
    // wall, reaches across the 15 um gaps) and no cell-cell repulsion
    p.term_pectin = false;
    p.term_cell_cell = false;
    let centres = cellsph::scene::Scene::Quad.centres(2.2 * p.cell_radius_m);
    let mut four = cellsph::scene::cells_at(&p, &centres, true).unwrap().system;
    let mut one = crate::common::build(&p).system;
    for s in [&mut four, &mut one] {
        for f in &mut s.flux {
            f.on = true;
        }
    }
    for _ in 0..300 {
        four.step();
        one.step();
    }
    let st = &four.state;
    assert_eq!(st.cells.len(), 4);
    // no neighbour pair crosses a cell
    for i in 0..st.n_fluid() {
        let c = st.fluid.cell[i];
        assert!(
            four.nb
                .ff
                .of(i)
                .iter()
                .all(|&j| st.fluid.cell[j as usize] == c)
        );
        assert!(
            four.nb
                .fw
                .of(i)
                .iter()
                .all(|&k| st.wall.cell[k as usize] == c)
        );
    }
    // each cell is the single cell translated, up to the round-off of the translation
    let moved = one
        .state
        .fluid
        .x
        .iter()
        .map(|x| x.length())
        .fold(0.0, f64::max);
    for (c, centre) in centres.iter().enumerate() {
        let r = &st.cells[c];
        let dev = |a: &[DVec3], b: &[DVec3]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (*x - *centre - *y).length())
                .fold(0.0, f64::max)
        };
        let dw = dev(&st.wall.x[r.wall.clone()], &one.state.wall.x);
        let df = dev(&st.fluid.x[r.fluid.clone()], &one.state.fluid.x);
        assert!(
            dw.max(df) < 1e-6 * moved,
            "cell {c}: wall {dw:e}, fluid {df:e}"
        );
        let gain = four.flux[c].transferred / one.flux[0].transferred - 1.0;
        assert!(
            one.flux[0].transferred != 0.0 && gain.abs() < 1e-6,
            "cell {c}: flux {gain:e}"
        );
    }
}
