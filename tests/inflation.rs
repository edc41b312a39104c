//! A small cell inflates: fluid mass rises towards turgor, the mean pressure reaches the osmotic
//! pressure, the mass bookkeeping closes, and the run ends `done` at steady state.

use crate::common::{build, small_params};
use cellsph::model::inflation::{self, Phase, Status};
use cellsph::scene;

#[test]
fn small_cell_inflates_to_turgor_and_ends_done() {
    let mut p = small_params(500, 700);
    p.permeability_m_per_pa_s = 2.5e-5;
    p.max_time_s = 60e-6;
    let mut b = build(&p);
    let cfg = scene::inflation_config(&p, &b);
    let mut masses = Vec::new();
    let out = inflation::run(&mut b.system, &cfg, &mut |s, _| {
        if s.phase == Phase::Inflate {
            masses.push((s.t_s, s.fluid_mass_kg, s.transferred_mass_kg));
        }
        true
    });
    assert_eq!(out.status, Status::Done, "{:?}", out.status);
    assert!(out.steady, "not steady after {:e} s", out.simulated_s);
    let first = masses.first().unwrap();
    let last = masses.last().unwrap();
    // water came in: a turgid cell holds 10-25 % more than it started with (docs/model.md 0.5 item 4)
    let gain = last.1 / first.1 - 1.0;
    assert!(gain > 0.05 && gain < 0.4, "mass gain {gain}");
    // mass rises monotonically on the whole (allow ringing of 0.5 % of the gain)
    let mut peak: f64 = 0.0;
    for &(_, m, _) in &masses {
        assert!(
            m >= peak - 0.005 * (last.1 - first.1),
            "mass fell from {peak} to {m}"
        );
        peak = peak.max(m);
    }
    // bookkeeping: M(t) = M(relaxed) + transferred
    assert!((last.1 - (first.1 - first.2 + last.2)).abs() < 1e-9 * last.1);
    // pressure at turgor within the steady-state tolerance
    let pbar = out.summary.mean_pressure_pa;
    assert!(
        (pbar / p.osmotic_pa - 1.0).abs() < 0.01,
        "mean pressure {pbar}"
    );
    assert!(out.summary.mce_percent.is_finite());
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
