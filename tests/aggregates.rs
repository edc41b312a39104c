//! Cell aggregates and the drying protocol: the cell-cell terms against finite differences and
//! Newton's third law, cells pushed together, which terms each scene builds, per-cell mass
//! bookkeeping through the drain, and small drying runs of every scene.

use crate::common::small_params;
use cellsph::manifest::Protocol;
use cellsph::model::forces::{ForceTerm, Forces};
use cellsph::model::params::Params;
use cellsph::model::rng::SplitMix64;
use cellsph::model::system::System;
use cellsph::runner::single;
use cellsph::scene;
use cellsph::scene::Scene;
use glam::DVec3;

fn pair(p: &Params) -> System {
    scene::aggregate(p, Scene::Pair)
        .expect("valid scene")
        .system
}

fn term<'a>(s: &'a System, name: &str) -> &'a dyn ForceTerm {
    s.terms
        .iter()
        .find(|t| t.name() == name)
        .unwrap_or_else(|| panic!("{name} not built"))
        .as_ref()
}

/// Max over wall particles with a force of |F + dE/dx| / max |F|, by central differences.
fn gradient_error(s: &mut System, name: &str) -> (f64, usize) {
    let mut f = Forces::zeros(s.state.n_wall(), s.state.n_fluid());
    term(s, name).add_forces(&s.ctx(), &mut f);
    let scale = f.wall.iter().map(|v| v.length()).fold(0.0, f64::max);
    assert!(scale > 0.0, "{name}: no force, the test would be vacuous");
    let loaded: Vec<usize> = (0..f.wall.len())
        .filter(|&k| f.wall[k].length() > 1e-6 * scale)
        .collect();
    let eps = 1e-11;
    let mut worst: f64 = 0.0;
    for &k in loaded.iter().step_by(loaded.len() / 40 + 1) {
        for axis in 0..3 {
            let e = DVec3::AXES[axis] * eps;
            s.state.wall.x[k] += e;
            let up = term(s, name).energy(&s.ctx()).unwrap();
            s.state.wall.x[k] -= 2.0 * e;
            let down = term(s, name).energy(&s.ctx()).unwrap();
            s.state.wall.x[k] += e;
            let fd = -(up - down) / (2.0 * eps);
            worst = worst.max((fd - f.wall[k][axis]).abs() / scale);
        }
    }
    let net: DVec3 = f.wall.iter().copied().sum();
    assert!(
        net.length() < 1e-12 * scale * f.wall.len() as f64,
        "{name}: net force {net} (Newton's third law)"
    );
    (worst, loaded.len())
}

#[test]
fn pectin_springs_and_cell_cell_repulsion_are_energy_gradients_and_pairwise() {
    let mut s = pair(&small_params(500, 700));
    // pairs were chosen at t = 0, 8 um apart; move cell 1 1 um into cell 0 and jitter, so the
    // springs are compressed and wall pairs of the two cells come within r_0c = 4 um
    let mut rng = SplitMix64::new(4);
    let c1 = s.state.cells[1].wall.clone();
    for k in 0..s.state.n_wall() {
        let jitter = DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.2e-6;
        s.state.wall.x[k] += jitter;
        if c1.contains(&k) {
            s.state.wall.x[k].x -= 9e-6;
        }
    }
    s.nb.force_rebuild(&s.state, 2.0);
    assert!(s.nb.wx.total() > 0, "no cross-cell wall pairs listed");
    for name in ["pectin_spring", "lj_cell_cell"] {
        let (err, loaded) = gradient_error(&mut s, name);
        assert!(loaded >= 4, "{name}: only {loaded} particles loaded");
        assert!(err < 1e-5, "{name}: gradient error {err:e}");
    }
}

#[test]
fn the_wall_self_contact_repulsion_is_an_energy_gradient() {
    let mut p = small_params(200, 250);
    p.wall_wall = cellsph::model::params::WallWallMode::On;
    let mut s = scene::single_cell(&p).unwrap().system;
    // folds touching: move a few vertices to 0.6 of the range inside a vertex on the far side
    let range = s.nb.ww_range;
    assert!(range > 0.0);
    let n = s.state.n_wall();
    for k in [0usize, 40, 80, 120] {
        let x = s.state.wall.x[k];
        let far = (0..n)
            .max_by(|&a, &b| {
                let (da, db) = (
                    (s.state.wall.x[a] - x).length(),
                    (s.state.wall.x[b] - x).length(),
                );
                da.total_cmp(&db)
            })
            .unwrap();
        s.state.wall.x[far] = x - x.normalize() * 0.6 * range;
    }
    s.nb.force_rebuild(&s.state, 2.0);
    s.x_over_x0 = 0.8;
    let (err, loaded) = gradient_error(&mut s, "lj_wall_wall");
    assert!(loaded >= 2 && err < 1e-5, "error {err:e} over {loaded}");
    // bonded pairs are never in the list
    for k in 0..s.state.n_wall() {
        for &j in s.nb.ww.of(k) {
            assert!(!s.topo.adjacency.of(k).iter().any(|&(b, _)| b == j));
        }
    }
}

#[test]
fn each_scene_builds_only_the_terms_it_needs() {
    let p = small_params(200, 250);
    let single = scene::single_cell(&p).unwrap().system;
    let names: Vec<&str> = single.terms.iter().map(|t| t.name()).collect();
    assert!(!names.contains(&"pectin_spring") && !names.contains(&"lj_cell_cell"));
    assert_eq!(
        single.nb.wx_range, 0.0,
        "a single cell searches no cross-cell pairs"
    );
    assert_eq!(single.nb.wx.total(), 0);
    // the default contraction field is heterogeneous, so the self-contact repulsion is on
    assert!(names.contains(&"lj_wall_wall"));
    assert_eq!(names, scene::term_names(&p, 1, true)[..names.len()]);
    // an inflation never dries: no contraction and no fold self-contact
    let inflation = scene::term_names(&p, 1, false);
    assert!(!inflation.contains(&"wall_contraction") && !inflation.contains(&"lj_wall_wall"));
    assert!(inflation.contains(&"wall_bending"));
    let two = pair(&p);
    let names: Vec<&str> = two.terms.iter().map(|t| t.name()).collect();
    assert!(names.contains(&"pectin_spring") && names.contains(&"lj_cell_cell"));
    // fluid of one cell never lists another cell's fluid or wall
    for i in 0..two.state.n_fluid() {
        let c = two.state.fluid.cell[i];
        assert!(
            two.nb
                .ff
                .of(i)
                .iter()
                .all(|&j| two.state.fluid.cell[j as usize] == c)
        );
        assert!(
            two.nb
                .fw
                .of(i)
                .iter()
                .all(|&k| two.state.wall.cell[k as usize] == c)
        );
    }
    // ablated or uniform: not constructed at all
    let mut q = p.clone();
    q.wc_spread = 0.0;
    q.term_bending = false;
    q.term_pectin = false;
    let names = scene::term_names(&q, 2, true);
    for gone in ["lj_wall_wall", "wall_bending", "pectin_spring"] {
        assert!(!names.contains(&gone), "{gone} built: {names:?}");
    }
    assert!(names.contains(&"lj_cell_cell"));
}

#[test]
fn two_cells_pushed_together_do_not_interpenetrate() {
    // the repulsion alone, its range 1.5 x the largest mesh hole (so no wall particle fits
    // through one); the gap widened so that range starts inactive
    let mut p = small_params(500, 700);
    p.term_pectin = false;
    p.pectin_gap_m = 16e-6;
    let built = scene::aggregate(&p, Scene::Pair).unwrap();
    p.cell_cell_r0_gap = 1.5 * built.max_circumradius_m / p.pectin_gap_m;
    assert!(
        p.cell_cell_r0_gap < 1.0,
        "the cells would repel from the start"
    );
    let mut s = pair(&p);
    let cells = s.state.cells.clone();
    // 2 m/s each towards the other: the 16 um gap would close in 4 us
    for (c, sign) in [(0usize, 1.0), (1, -1.0)] {
        let v = DVec3::X * 2.0 * sign;
        for k in cells[c].wall.clone() {
            s.state.wall.v[k] = v;
        }
        for i in cells[c].fluid.clone() {
            s.state.fluid.v[i] = v;
        }
    }
    s.evaluate();
    let r0c = p.cell_cell_r0_gap * p.pectin_gap_m;
    let mut closest = f64::INFINITY;
    for step in 0..2500 {
        s.step();
        if step % 10 == 0 {
            let x = &s.state.wall.x;
            for k in cells[0].wall.clone() {
                for j in cells[1].wall.clone() {
                    closest = closest.min((x[k] - x[j]).length());
                }
            }
        }
    }
    assert!(
        closest < r0c,
        "the cells never met ({closest:e} m): the test is vacuous"
    );
    assert!(
        closest > 0.3 * r0c,
        "walls came within {closest:e} m (r_0c {r0c:e})"
    );
    // no wall particle of either cell inside the other's wall (winding number of its mesh)
    let x = &s.state.wall.x;
    for (a, b) in [(0usize, 1usize), (1, 0)] {
        let tris = &s.topo.triangles[s.topo.cell_triangles[b].clone()];
        for k in cells[a].wall.clone() {
            let w = cellsph::model::monitors::winding_number(x[k], x, tris);
            assert!(
                w.abs() < 0.5,
                "wall particle {k} of cell {a} is inside cell {b}"
            );
        }
    }
}

/// The small drying run with the self-intersection monitor off: the 200-particle walls of a pair
/// or quad slip through each other once the cells press together (18-20 bonds through the other
/// cell's wall at X/X0 <= 0.5, none through their own; the set-up warns that r_0c is below 1.4 x
/// the mesh-hole circumradius). These tests check the drain and the shape trends;
/// `a_coarse_pair_slipping_through_each_other_ends_unstable` checks the monitor.
fn small_drying(scene: Scene, states: &str) -> single::SimulateResult {
    small_drying_with(scene, states, |p| p.self_intersection_max = usize::MAX)
}

/// The single cell dried to 0.6 and 0.3, run once for the tests that read it.
fn single_dried() -> &'static single::SimulateResult {
    static RUN: std::sync::OnceLock<single::SimulateResult> = std::sync::OnceLock::new();
    RUN.get_or_init(|| small_drying(Scene::Single, "0.6, 0.3"))
}

#[test]
fn a_wall_pushed_through_its_neighbours_is_counted_as_crossing_the_other_cell_only() {
    // A crossing built so that its count is known: the wall particle k of cell 1 nearest cell 0
    // moved to just inside the centroid of the cell-0 triangle T nearest it. Each of k's bonds
    // then runs from inside cell 0, through T (it meets T's plane within a few per cent of an
    // edge from the centroid), to a neighbour of k on cell 1's wall outside cell 0: every bond of
    // k crosses cell 0's wall once, k's spiked triangles meet T in a loop far inside it (no cell-0
    // bond crosses them), and cell 1 does not fold through itself. So exactly degree(k) bonds
    // cross, none through their own wall.
    let p = small_params(200, 250);
    let built = scene::aggregate(&p, Scene::Pair).expect("valid scene");
    let th = scene::inflation_config(&p, &built).thresholds;
    let mut s = built.system;
    let cells = s.state.cells.clone();
    let x = s.state.wall.x.clone();
    let centre0 =
        x[cells[0].wall.clone()].iter().copied().sum::<DVec3>() / cells[0].wall.len() as f64;
    let k = cells[1]
        .wall
        .clone()
        .min_by(|&a, &b| {
            (x[a] - centre0)
                .length()
                .total_cmp(&(x[b] - centre0).length())
        })
        .unwrap();
    let centroid = |t: &[u32; 3]| t.iter().map(|&i| x[i as usize]).sum::<DVec3>() / 3.0;
    let tri = s.topo.triangles[s.topo.cell_triangles[0].clone()]
        .iter()
        .min_by(|a, b| {
            (centroid(a) - x[k])
                .length()
                .total_cmp(&(centroid(b) - x[k]).length())
        })
        .unwrap();
    s.state.wall.x[k] = centre0 + (centroid(tri) - centre0) * 0.998;
    let degree = s.topo.adjacency.of(k).len();
    assert_eq!(th.self_intersection_max, 0);
    assert!(cellsph::model::monitors::self_intersection(&s.state, &s.topo, 0).is_some());
    let i = cellsph::model::monitors::self_intersection(&s.state, &s.topo, degree - 1)
        .expect("crossing bonds");
    assert_eq!(i.monitor, "self_intersection");
    assert_eq!(
        i.detail,
        format!(
            "{degree} wall bonds pass through a wall triangle (bound {}): 0 through their own \
             cell's wall, {degree} through another cell's only",
            degree - 1
        )
    );
    assert_eq!(
        cellsph::model::monitors::self_intersection(&s.state, &s.topo, degree),
        None
    );
}

#[test]
fn a_coarse_pair_slipping_through_each_other_ends_unstable() {
    // the 200-particle walls slip through each other once the cells press together (the set-up
    // warns that r_0c is below 1.4 x the mesh-hole circumradius): the monitor ends the drying run
    // in a dryness state, keeping every state measured before it
    // (with h grown by the inflation, `h-update-start = relaxation`: from the fresh state on, h
    // stays smaller and the pair keeps apart down to X/X0 = 0.3, a scene for another test)
    let r = small_drying_with(Scene::Pair, "0.8, 0.5", |p| {
        p.h_update_start = cellsph::model::params::HUpdateStart::Relaxation
    });
    assert_eq!(r.status().name(), "unstable", "{:?}", r.reason());
    match &r.outcome.status {
        cellsph::model::inflation::Status::Unstable {
            monitor,
            detail,
            state,
            ..
        } => {
            assert_eq!(monitor, "self_intersection");
            assert!(*state >= 1, "in the inflation: {detail}");
            assert_eq!(r.states.len(), *state, "the states before it are kept");
        }
        other => panic!("{other:?}"),
    }
    assert!(r.warnings.iter().any(|w| w.contains("cell-cell r_0c")));
}

fn small_drying_with(
    scene: Scene,
    states: &str,
    tweak: impl Fn(&mut Params),
) -> single::SimulateResult {
    let mut p = small_params(200, 250);
    p.relax_time_s = 2e-6;
    p.min_time_s = 4e-6;
    p.max_time_s = 12e-6;
    p.permeability_m_per_pa_s = 2.5e-5;
    p.dryness_states = states
        .split(',')
        .map(|x| x.trim().parse().unwrap())
        .collect();
    p.state_min_time_s = 2e-6;
    p.state_max_time_s = 15e-6;
    p.h_update = cellsph::model::params::HUpdate::PerParticle;
    tweak(&mut p);
    single::run(&p, scene, Protocol::Drying, 1, &mut |_, _| true).expect("valid")
}

#[test]
fn the_drain_hits_each_target_and_the_mass_books_close() {
    let r = small_drying(Scene::Pair, "0.8, 0.5");
    assert_eq!(r.status().name(), "done", "{:?}", r.reason());
    assert_eq!(r.states.len(), 3);
    let fresh = &r.states[0];
    for st in &r.states[1..] {
        for (c, c0) in st.cells.iter().zip(&fresh.cells) {
            // X/X0 exact under the prescribed-mass protocol
            assert!(
                (c.x_over_x0 - st.x_target).abs() < 1e-9,
                "state {} cell {}: X/X0 {} vs {}",
                st.index,
                c.cell,
                c.x_over_x0,
                st.x_target
            );
            assert!(
                (c.summary.fluid_mass_kg - c0.summary.fluid_mass_kg * st.x_target).abs()
                    < 1e-9 * c0.summary.fluid_mass_kg
            );
        }
    }
    // bookkeeping: each cell's mass is its initial mass plus what crossed its wall
    let s = &r.system;
    for c in 0..2 {
        let initial = s.state.cells[c].fluid.len() as f64 * r.derived.fluid_particle_mass_kg;
        let now = s.state.fluid_mass(c);
        assert!(
            (now - (initial + s.flux[c].transferred)).abs() < 1e-12 * initial,
            "cell {c}: M {now:e} vs M0 + transferred {:e}",
            initial + s.flux[c].transferred
        );
    }
}

#[test]
fn the_drain_takes_what_the_flux_integral_says() {
    // water leaves at rho_0 L_p A Psi_d: the drain of 20 % of the fresh mass lasts
    // 0.2 M_fresh / (rho_0 L_p A Psi_d), with A the wall area during the drain
    let mut p = small_params(200, 250);
    p.relax_time_s = 2e-6;
    p.min_time_s = 4e-6;
    p.max_time_s = 12e-6;
    p.permeability_m_per_pa_s = 2.5e-5;
    p.dryness_states = vec![0.8];
    p.state_min_time_s = 1e-6;
    p.state_max_time_s = 20e-6;
    let mut drain: Vec<(f64, f64)> = Vec::new(); // (t, area) while draining
    let r = single::run(&p, Scene::Single, Protocol::Drying, 1, &mut |smp, _| {
        if smp.phase == cellsph::model::inflation::Phase::Drain {
            drain.push((smp.t_s, smp.wall_area_m2));
        }
        true
    })
    .unwrap();
    assert_eq!(r.status().name(), "done");
    let fresh = r.states[0].cells[0].summary.fluid_mass_kg;
    let rho0 = r.system.flux[0].rho0;
    let area = drain.iter().map(|d| d.1).sum::<f64>() / drain.len() as f64;
    let expected = 0.2 * fresh / (rho0 * p.permeability_m_per_pa_s * area * p.drain_drive_pa);
    let took = drain.last().unwrap().0 - drain[0].0;
    // samples every 25 steps bound the measured duration to within a sample interval
    let tol = 2.0 * p.sample_every as f64 * p.dt_s;
    assert!(
        (took - expected).abs() < tol + 0.03 * expected,
        "drain took {took:e} s, the flux law says {expected:e} s"
    );
}

#[test]
fn every_scene_dries_with_area_and_diameter_falling() {
    for scene in [Scene::Single, Scene::Pair, Scene::Quad] {
        let owned;
        let r = if scene == Scene::Single {
            single_dried()
        } else {
            owned = small_drying(scene, "0.6, 0.3");
            &owned
        };
        assert_eq!(r.status().name(), "done", "{scene:?}: {:?}", r.reason());
        let mean = |i: usize, f: &dyn Fn(&cellsph::model::drying::CellState) -> f64| {
            let st = &r.states[i];
            st.cells.iter().map(f).sum::<f64>() / st.cells.len() as f64
        };
        let area: Vec<f64> = (0..3).map(|i| mean(i, &|c| c.shape.area)).collect();
        let diam: Vec<f64> = (0..3).map(|i| mean(i, &|c| c.shape.diameter)).collect();
        assert!(
            area[0] > area[1] && area[1] > area[2],
            "{scene:?} area {area:?}"
        );
        assert!(
            diam[0] > diam[1] && diam[1] > diam[2],
            "{scene:?} diameter {diam:?}"
        );
        assert_eq!(r.states[0].cells.len(), scene.n_cells());
    }
}

#[test]
fn without_wall_contraction_the_cell_shrinks_less() {
    // the seed's ablation (section 3.2.1): at X/X0 <= 0.3, WC off leaves a larger cell
    let on = single_dried();
    let off = small_drying_with(Scene::Single, "0.6, 0.3", |p| p.term_contraction = false);
    let area_ratio = |r: &single::SimulateResult| {
        r.states[2].cells[0].shape.area / r.states[0].cells[0].shape.area
    };
    assert_eq!(off.status().name(), "done", "{:?}", off.reason());
    let (a_on, a_off) = (area_ratio(on), area_ratio(&off));
    assert!(
        a_off > a_on + 0.05,
        "A/A0 at X/X0 = 0.3: WC on {a_on:.3}, off {a_off:.3}"
    );
}

#[test]
fn per_particle_h_lists_hold_exactly_the_pairs_within_reach() {
    // one large h must not lengthen every list: fluid i lists j iff r < 2 h_ij + skin, h_ij the
    // mean of the two, and both in the same cell
    let mut s = pair(&small_params(200, 250));
    let mut rng = SplitMix64::new(9);
    let h0 = s.h0;
    for h in &mut s.state.fluid.h {
        *h = h0 * (0.5 + rng.uniform());
    }
    s.state.fluid.h[3] = 3.0 * h0;
    s.nb.force_rebuild(&s.state, 2.0);
    let (x, h, cell) = (&s.state.fluid.x, &s.state.fluid.h, &s.state.fluid.cell);
    let skin = s.nb.skin;
    for i in 0..x.len() {
        let mut want: Vec<u32> = (0..x.len())
            .filter(|&j| {
                j != i
                    && cell[i] == cell[j]
                    && (x[i] - x[j]).length() < 2.0 * 0.5 * (h[i] + h[j]) + skin
            })
            .map(|j| j as u32)
            .collect();
        let mut got = s.nb.ff.of(i).to_vec();
        want.sort_unstable();
        got.sort_unstable();
        assert_eq!(got, want, "fluid {i}");
    }
}

#[test]
fn each_cells_wall_area_is_the_bits_of_its_serial_sum() {
    // the evaluation sums triangle areas computed in parallel; a run must not depend on the
    // thread count, so each cell's area is the serial sum over its triangles, to the last bit
    let mut s = pair(&small_params(200, 250));
    let mut rng = SplitMix64::new(7);
    for x in &mut s.state.wall.x {
        *x += 2e-7
            * DVec3::new(
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
            );
    }
    s.evaluate();
    assert_eq!(s.wall_area.len(), 2);
    for c in 0..2 {
        let tris = &s.topo.triangles[s.topo.cell_triangles[c].clone()];
        let serial = cellsph::model::measure::surface_area(&s.state.wall.x, tris);
        assert!(serial > 0.0);
        assert_eq!(s.wall_area[c].to_bits(), serial.to_bits(), "cell {c}");
    }
}
