//! Each stability monitor fires on a state built to trigger it, and stays quiet on a healthy one.

use crate::common::{build, small_params};
use cellsph::model::inflation::Status;
use cellsph::model::monitors::{self, Thresholds};
use cellsph::model::system::System;
use cellsph::model::watch::Watch;
use cellsph::scene;
use glam::DVec3;

fn healthy() -> (System, Thresholds) {
    let p = small_params(300, 400);
    let b = build(&p);
    let th = scene::inflation_config(&p, &b).thresholds;
    (b.system, th)
}

fn fired(s: &System, th: &Thresholds) -> Option<&'static str> {
    monitors::check(&s.state, &s.topo, &s.nb, th).map(|i| i.monitor)
}

#[test]
fn a_healthy_cell_trips_no_monitor() {
    let (s, th) = healthy();
    assert_eq!(fired(&s, &th), None);
}

/// How far either side of a threshold the probes sit: a bound 10 % off puts one of them on the
/// wrong side.
const JUST: f64 = 0.02;

#[test]
fn every_non_finite_field_is_caught_and_the_largest_finite_value_is_not() {
    type Field = fn(&mut System) -> &mut f64;
    let fields: [(&str, Field); 7] = [
        ("wall position", |s| &mut s.state.wall.x[3].x),
        ("wall velocity", |s| &mut s.state.wall.v[3].y),
        ("fluid position", |s| &mut s.state.fluid.x[7].z),
        ("fluid velocity", |s| &mut s.state.fluid.v[7].x),
        ("fluid density", |s| &mut s.state.fluid.rho[7]),
        ("fluid pressure", |s| &mut s.state.fluid.p[7]),
        ("fluid mass", |s| &mut s.state.fluid.m[7]),
    ];
    let (mut s, _) = healthy();
    let state = s.state.clone();
    for (what, field) in fields {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            s.state = state.clone();
            *field(&mut s) = bad;
            let i = monitors::non_finite(&s.state).unwrap_or_else(|| panic!("{what} = {bad}"));
            assert_eq!(i.monitor, "non_finite");
            assert!(i.detail.starts_with(what), "{what}: {}", i.detail);
        }
        // the threshold is finiteness itself: the largest finite value passes
        s.state = state.clone();
        *field(&mut s) = f64::MAX;
        assert_eq!(monitors::non_finite(&s.state), None, "{what} = f64::MAX");
    }
}

#[test]
fn kinetic_energy_trips_just_above_its_bound_and_not_just_below() {
    let (mut s, th) = healthy();
    let p = small_params(300, 400);
    // the bound of docs/model.md 2.14, from the parameters: ke-blowup x 1/2 M c_s^2, M the Table-1
    // fluid mass, c_s^2 = K / rho with rho = M / (4/3 pi R0^3) (1000 kg/m^3 for apple)
    let rho = p.fluid_mass_kg / (4.0 / 3.0 * std::f64::consts::PI * p.cell_radius_m.powi(3));
    let bound = p.ke_blowup_fraction * 0.5 * p.fluid_mass_kg * p.compression_modulus_pa / rho;
    assert!(
        (th.ke_max / bound - 1.0).abs() < 1e-12,
        "{} vs {bound}",
        th.ke_max
    );
    let mass: f64 = s.state.fluid.m.iter().sum();
    for (factor, trips) in [(1.0 + JUST, true), (1.0 - JUST, false)] {
        // every fluid particle at the speed that puts the kinetic energy at factor x the bound
        let v = (2.0 * factor * bound / mass).sqrt();
        for u in &mut s.state.fluid.v {
            *u = DVec3::new(0.0, v, 0.0);
        }
        assert_eq!(
            fired(&s, &th) == Some("kinetic_energy"),
            trips,
            "{factor} x the bound"
        );
    }
    // the wall's kinetic energy counts too
    for u in &mut s.state.fluid.v {
        *u = DVec3::ZERO;
    }
    let wall_mass = s.state.wall.mass * s.state.n_wall() as f64;
    let v = (2.0 * (1.0 + JUST) * bound / wall_mass).sqrt();
    for u in &mut s.state.wall.v {
        *u = DVec3::new(v, 0.0, 0.0);
    }
    assert_eq!(fired(&s, &th), Some("kinetic_energy"));
}

#[test]
fn penetration_trips_just_inside_its_bound_and_not_just_outside() {
    let (mut s, th) = healthy();
    let state = s.state.clone();
    let p = small_params(300, 400);
    // r_0 = wall-fluid-r0 x the mean wall edge, measured here from the mesh (docs/model.md 0.5 item 1)
    let x = &s.state.wall.x;
    let mean_edge = s
        .topo
        .bonds
        .iter()
        .map(|&[a, b]| (x[a as usize] - x[b as usize]).length())
        .sum::<f64>()
        / s.topo.bonds.len() as f64;
    let bound = p.penetration_fraction * p.wall_fluid_r0_edges * mean_edge;
    assert!((th.min_wall_fluid / bound - 1.0).abs() < 1e-12);
    for (factor, trips) in [(1.0 - JUST, true), (1.0 + JUST, false)] {
        s.state = state.clone();
        // fluid particle 0 moved to factor x the bound straight inside wall particle 10 (every
        // other wall particle is farther, every other fluid particle at least r_0 from the wall)
        let wall = s.state.wall.x[10];
        s.state.fluid.x[0] = wall - wall.normalize() * factor * bound;
        s.nb.force_rebuild(&s.state, 2.0);
        let got = fired(&s, &th);
        assert_eq!(
            got == Some("penetration"),
            trips,
            "{factor} x the bound: {got:?}"
        );
        assert_eq!(got.is_some(), trips, "{factor} x the bound: {got:?}");
    }
}

#[test]
fn fluid_outside_the_wall_is_caught() {
    let (mut s, th) = healthy();
    let wall = s.state.wall.x[42];
    s.state.fluid.x[5] = wall * 1.15;
    s.nb.force_rebuild(&s.state, 2.0);
    let i = monitors::check(&s.state, &s.topo, &s.nb, &th).expect("escape");
    assert_eq!(i.monitor, "escape");
    assert!(i.detail.contains("fluid particle 5"), "{}", i.detail);
    // and the winding number tells inside from outside
    let tris = &s.topo.triangles;
    assert!((monitors::winding_number(DVec3::ZERO, &s.state.wall.x, tris) - 1.0).abs() < 1e-9);
    assert!(monitors::winding_number(wall * 1.15, &s.state.wall.x, tris).abs() < 1e-9);
}

#[test]
fn escape_trips_just_outside_the_wall_and_not_just_inside() {
    // a wall vertex is the outermost point of the (convex) mesh around it: a point a thousandth of
    // the radius beyond it is outside, a thousandth short of it inside (the penetration monitor
    // would fire first on both, so escape is asked alone)
    let (mut s, th) = healthy();
    let state = s.state.clone();
    for (factor, out) in [(1.001, true), (0.999, false)] {
        s.state = state.clone();
        s.state.fluid.x[5] = s.state.wall.x[42] * factor;
        s.nb.force_rebuild(&s.state, 2.0);
        let got = monitors::escape(&s.state, &s.topo, &s.nb, th.escape_max);
        assert_eq!(got.is_some(), out, "{factor} x the vertex: {got:?}");
    }
}

#[test]
fn escape_counts_particles_against_its_threshold() {
    let (mut s, mut th) = healthy();
    let out = [(5, 42), (9, 77), (11, 140)];
    for (i, k) in out {
        s.state.fluid.x[i] = s.state.wall.x[k] * 1.15;
    }
    s.nb.force_rebuild(&s.state, 2.0);
    for allowed in 0..=out.len() {
        th.escape_max = allowed;
        let got = monitors::check(&s.state, &s.topo, &s.nb, &th);
        if allowed < out.len() {
            let i = got.unwrap_or_else(|| panic!("{} out, {allowed} allowed", out.len()));
            assert_eq!(i.monitor, "escape");
            // the search stops once the bound is passed: it counts bound + 1
            assert!(
                i.detail
                    .starts_with(&format!("{} fluid particles", allowed + 1)),
                "{}",
                i.detail
            );
        } else {
            assert_eq!(got, None, "{} out and {allowed} allowed", out.len());
        }
    }
}

/// A crossing built so that its count is known: wall vertex `k` moved to just outside the centroid
/// of the triangle T of the far side that the line from k through the centre meets. Each of k's
/// bonds then runs from outside T, through T (the segment crosses T's plane within 0.5 % of an
/// edge from its centroid) and through the interior to a neighbour of k on the near side: every
/// bond of k crosses the wall exactly once, and no other bond crosses anything (k's own, now
/// spiked, triangles meet T's plane in a loop a hundredth of an edge across, well inside T). So
/// exactly degree(k) bonds cross, with the degree read off the topology.
fn pushed_through() -> (System, Thresholds, usize) {
    let (mut s, th) = healthy();
    let k = 10;
    let x = &s.state.wall.x;
    let far = -x[k];
    let centroid = |t: &[u32; 3]| t.iter().map(|&i| x[i as usize]).sum::<DVec3>() / 3.0;
    let tri = s
        .topo
        .triangles
        .iter()
        .filter(|t| !t.contains(&(k as u32)))
        .min_by(|a, b| {
            (centroid(a) - far)
                .length()
                .total_cmp(&(centroid(b) - far).length())
        })
        .unwrap();
    let target = centroid(tri) * 1.01;
    s.state.wall.x[k] = target;
    s.nb.force_rebuild(&s.state, 2.0);
    let degree = s.topo.adjacency.of(k).len();
    (s, th, degree)
}

#[test]
fn self_intersection_counts_a_built_crossing_against_its_threshold() {
    let (s, th) = healthy();
    assert_eq!(monitors::self_intersection(&s.state, &s.topo, 0), None);
    let (s, _, degree) = pushed_through();
    assert!(degree >= 4, "degree {degree}");
    // just above the threshold: one bond more than allowed
    let i = monitors::self_intersection(&s.state, &s.topo, degree - 1).expect("crossing bonds");
    assert_eq!(i.monitor, "self_intersection");
    assert!(
        i.detail.starts_with(&format!(
            "{degree} wall bonds pass through a wall triangle (bound {})",
            degree - 1
        )),
        "{}",
        i.detail
    );
    assert!(
        i.detail
            .contains(&format!("{degree} through their own cell's wall")),
        "{}",
        i.detail
    );
    // at the threshold: as many as allowed
    assert_eq!(monitors::self_intersection(&s.state, &s.topo, degree), None);
    assert!(th.self_intersection_every > 1);
}

#[test]
fn the_watch_runs_each_monitor_at_its_cadence_and_names_the_state() {
    let (s, th, _) = pushed_through();
    let th = Thresholds {
        // the cheap monitors would see the pushed vertex too (penetration, escape): leave them out
        monitor_every: 1_000_000,
        self_intersection_every: 500,
        ..th
    };
    let watch = Watch::start(&th, 3, Some(0.7));
    match watch.check(&s, 1000) {
        Some(Status::Unstable {
            monitor,
            detail,
            state,
            step,
            ..
        }) => {
            assert_eq!((monitor.as_str(), state), ("self_intersection", 3));
            assert!(detail.contains("dryness state 3, X/X0 0.7"), "{detail}");
            assert_eq!(step, s.state.step);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(watch.check(&s, 1001), None, "not a self-intersection step");
}

#[test]
fn a_state_trips_its_step_budget_at_the_budget_and_not_a_step_before() {
    let (s, th) = healthy();
    let steps = Thresholds {
        state_step_budget: 100,
        ..th.clone()
    };
    let watch = Watch::start(&steps, 0, None);
    assert_eq!(watch.check(&s, 99), None);
    match watch.check(&s, 100) {
        Some(Status::BudgetExceeded { budget, state, .. }) => {
            assert_eq!((budget.as_str(), state), ("steps", 0))
        }
        other => panic!("{other:?}"),
    }
    // 0: no budget
    let none = Thresholds {
        state_step_budget: 0,
        ..th
    };
    assert_eq!(Watch::start(&none, 0, None).check(&s, 1 << 40), None);
}

#[test]
fn a_state_trips_its_wall_clock_budget_just_past_it_and_not_before() {
    // The watch's clock runs from `start`; a check sees `used`, with (c - b) <= used <= (d - a)
    // for a..b bracketing the start and c..d the check. So a check that fires must have
    // d - a > budget and one that does not c - b <= budget, however the machine stalls in
    // between: a stall only moves the first firing check later. Checks 2 ms apart probe the
    // budget from both sides (a bound 10 % off leaves about 3 checks on its wrong side); a probe
    // that a stall left with no check on one side is repeated.
    use std::time::{Duration, Instant};
    let (s, th) = healthy();
    let budget = 0.06;
    let clock = Thresholds {
        state_wall_budget_s: budget,
        ..th.clone()
    };
    let mut probed = false;
    for _attempt in 0..5 {
        let a = Instant::now();
        let watch = Watch::start(&clock, 2, Some(0.8));
        let b = Instant::now();
        let (mut below, mut above) = (0, 0);
        for step in 1..=5000u64 {
            let c = Instant::now();
            let got = watch.check(&s, 25 * step);
            let d = Instant::now();
            let (least, most) = ((c - b).as_secs_f64(), (d - a).as_secs_f64());
            match got {
                None => {
                    assert!(least <= budget, "not over budget after {least} s");
                    // a check that saw less than the budget for sure probes it from below
                    if most <= budget {
                        below += 1;
                    }
                }
                Some(Status::BudgetExceeded {
                    budget: name,
                    detail,
                    ..
                }) => {
                    assert_eq!(name, "wall_clock");
                    assert!(detail.contains("dryness state 2"), "{detail}");
                    assert!(most > budget, "over budget after at most {most} s");
                    // the elapsed time it reports is the one it saw (printed to the ms)
                    let used: f64 = detail.split(' ').next().unwrap().parse().unwrap();
                    assert!(
                        used >= least - 5e-4 && used <= most + 5e-4 && used >= budget - 5e-4,
                        "reported {used} s, saw {least}..{most} s"
                    );
                    above += 1;
                    break;
                }
                other => panic!("{other:?}"),
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        assert_eq!(above, 1, "never over its budget");
        if below > 0 {
            probed = true;
            break;
        }
    }
    assert!(
        probed,
        "five probes each stalled past the budget before their first check"
    );
    // the wall clock is read with the monitors only, and a budget of 0 is none
    let late = Watch::start(&clock, 2, Some(0.8));
    std::thread::sleep(Duration::from_secs_f64(budget * 1.5));
    assert_eq!(
        late.check(&s, 1),
        None,
        "wall clock read with the monitors only"
    );
    assert!(late.check(&s, 25).is_some());
    let none = Thresholds {
        state_wall_budget_s: 0.0,
        ..th
    };
    assert_eq!(Watch::start(&none, 0, None).check(&s, 25), None);
}

#[test]
fn a_flux_changing_sign_every_step_is_caught() {
    let (mut s, th) = healthy();
    assert_eq!(th.flux_flips_max, small_params(300, 400).flux_flips);
    let max = th.flux_flips_max;
    s.flux[0].sign_flips = max - 1;
    assert_eq!(monitors::flux_oscillation(&s.flux, max), None);
    assert_eq!(Watch::start(&th, 0, None).check(&s, 0), None);
    s.flux[0].sign_flips = max;
    let i = monitors::flux_oscillation(&s.flux, max).expect("oscillating");
    assert_eq!(i.monitor, "flux_oscillation");
    assert!(matches!(
        Watch::start(&th, 0, None).check(&s, 0),
        Some(Status::Unstable { monitor, .. }) if monitor == "flux_oscillation"
    ));
}

#[test]
fn a_flux_update_past_its_gain_bound_ends_unstable_by_flux_oscillation() {
    use cellsph::manifest::Protocol;
    use cellsph::runner::single;
    use cellsph::scene::Scene;
    // flux gain dt K rho L_p A / M = 2.24 at L_p = 7e-4 (stable below 2): the mass overshoots
    // every step (at a gain of 3.2 the kinetic energy blows up first)
    let mut p = crate::common::small_params(200, 250);
    p.relax_time_s = 1e-6;
    p.max_time_s = 10e-6;
    p.permeability_m_per_pa_s = 7e-4;
    let r = single::run(&p, Scene::Single, Protocol::Inflation, 1, &mut |_, _| true).unwrap();
    assert!(r.limits.flux_gain > 2.0, "{}", r.limits.flux_gain);
    assert_eq!(r.status().name(), "unstable", "{:?}", r.reason());
    assert!(
        r.reason().unwrap().starts_with("flux_oscillation:"),
        "{:?}",
        r.reason()
    );
    // the same cell at L_p = 2.5e-4 (gain 0.8) passes: it rings, but over many steps
    p.permeability_m_per_pa_s = 2.5e-4;
    let r = single::run(&p, Scene::Single, Protocol::Inflation, 1, &mut |_, _| true).unwrap();
    assert_eq!(r.status().name(), "done", "{:?}", r.reason());
}

#[test]
fn grouped_escape_search_finds_exactly_what_one_winding_number_each_finds() {
    // a cell whose top is squashed flat: the fluid above the plane is now outside the wall, both
    // the particles next to the new flat top and those deep in the old cap, far from every wall
    // particle, which the grouped search decides one winding number per group
    let p = small_params(1000, 3000);
    let b = build(&p);
    let mut s = b.system;
    let top = s.state.wall.x.iter().map(|x| x.z).fold(f64::MIN, f64::max);
    for x in &mut s.state.wall.x {
        x.z = x.z.min(0.2 * top);
    }
    s.nb.update(&s.state, 2.0);
    let far = (0..s.state.n_fluid())
        .filter(|&i| s.nb.fw.of(i).is_empty())
        .count();
    assert!(
        far > 100,
        "{far} fluid particles with no wall particle in range"
    );
    let (st, topo, nb) = (&s.state, &s.topo, &s.nb);
    let grouped = monitors::outside_particles(st, topo, nb, usize::MAX, true);
    let each = monitors::outside_particles(st, topo, nb, usize::MAX, false);
    let above = st.fluid.x.iter().filter(|x| x.z > 0.25 * top).count();
    assert!(
        each.outside.len() >= above,
        "{} found outside, {above} above the plane",
        each.outside.len()
    );
    assert_eq!(grouped.outside, each.outside);
    assert!(
        grouped.evaluations * 2 < each.evaluations,
        "{} winding numbers grouped against {} one each",
        grouped.evaluations,
        each.evaluations
    );
}
