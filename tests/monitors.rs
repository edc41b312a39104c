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

#[test]
fn non_finite_values_are_caught() {
    let (mut s, th) = healthy();
    s.state.fluid.x[7].y = f64::NAN;
    assert_eq!(fired(&s, &th), Some("non_finite"));
    let (mut s, th) = healthy();
    s.state.fluid.p[3] = f64::INFINITY;
    assert_eq!(fired(&s, &th), Some("non_finite"));
}

#[test]
fn kinetic_energy_blow_up_is_caught() {
    let (mut s, th) = healthy();
    // 40 m/s everywhere: a sizeable fraction of the 141 m/s sound speed
    for v in &mut s.state.fluid.v {
        *v = DVec3::new(40.0, 0.0, 0.0);
    }
    assert_eq!(fired(&s, &th), Some("kinetic_energy"));
}

#[test]
fn wall_fluid_penetration_is_caught() {
    let (mut s, th) = healthy();
    let wall = s.state.wall.x[10];
    // a fluid particle 0.3 r_0 inside from wall particle 10 (bound: 0.5 r_0)
    s.state.fluid.x[0] = wall * (1.0 - 0.3 * s.r0_wall_fluid / wall.length());
    s.nb.update(&s.state, 2.0);
    assert_eq!(fired(&s, &th), Some("penetration"));
}

#[test]
fn fluid_outside_the_wall_is_caught() {
    let (mut s, th) = healthy();
    let wall = s.state.wall.x[42];
    s.state.fluid.x[5] = wall * 1.15;
    s.nb.update(&s.state, 2.0);
    let i = monitors::check(&s.state, &s.topo, &s.nb, &th).expect("escape");
    assert_eq!(i.monitor, "escape");
    assert!(i.detail.contains("fluid particle 5"), "{}", i.detail);
    // and the winding number tells inside from outside
    let tris = &s.topo.triangles;
    assert!((monitors::winding_number(DVec3::ZERO, &s.state.wall.x, tris) - 1.0).abs() < 1e-9);
    assert!(monitors::winding_number(wall * 1.15, &s.state.wall.x, tris).abs() < 1e-9);
}

#[test]
fn escape_counts_particles_against_its_threshold() {
    let (mut s, mut th) = healthy();
    for (i, k) in [(5, 42), (9, 77)] {
        s.state.fluid.x[i] = s.state.wall.x[k] * 1.15;
    }
    s.nb.update(&s.state, 2.0);
    th.escape_max = 1;
    let i = monitors::check(&s.state, &s.topo, &s.nb, &th).expect("two out, one allowed");
    assert_eq!(i.monitor, "escape");
    assert!(i.detail.starts_with("2 fluid particles"), "{}", i.detail);
    th.escape_max = 2;
    assert_eq!(fired(&s, &th), None, "two out and two allowed");
}

/// A wall vertex pushed through the far side of its own cell: its bonds now cross the wall.
fn pushed_through() -> (System, Thresholds) {
    let (mut s, th) = healthy();
    let k = 10;
    s.state.wall.x[k] *= -1.1;
    s.nb.update(&s.state, 2.0);
    (s, th)
}

#[test]
fn a_wall_crossing_itself_is_caught() {
    let (s, th) = healthy();
    assert_eq!(monitors::self_intersection(&s.state, &s.topo, 0), None);
    let (s, _) = pushed_through();
    let i = monitors::self_intersection(&s.state, &s.topo, 0).expect("crossing bonds");
    assert_eq!(i.monitor, "self_intersection");
    let n: usize = i.detail.split(' ').next().unwrap().parse().unwrap();
    // the vertex's 5-6 bonds each cross the far wall
    assert!((4..=7).contains(&n), "{}", i.detail);
    assert_eq!(monitors::self_intersection(&s.state, &s.topo, n), None);
    assert!(th.self_intersection_every > 1);
}

#[test]
fn the_watch_runs_each_monitor_at_its_cadence_and_names_the_state() {
    let (s, th) = pushed_through();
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
fn a_state_past_its_step_or_wall_clock_budget_is_over_budget() {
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
    let clock = Thresholds {
        state_wall_budget_s: 0.2,
        ..th
    };
    let watch = Watch::start(&clock, 2, Some(0.8));
    assert_eq!(watch.check(&s, 0), None, "within the budget at the start");
    std::thread::sleep(std::time::Duration::from_millis(250));
    assert_eq!(
        watch.check(&s, 1),
        None,
        "wall clock read with the monitors only"
    );
    match watch.check(&s, 25) {
        Some(Status::BudgetExceeded { budget, detail, .. }) => {
            assert_eq!(budget, "wall_clock");
            assert!(detail.contains("dryness state 2"), "{detail}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_flux_changing_sign_every_step_is_caught() {
    let (mut s, th) = healthy();
    assert_eq!(th.flux_flips_max, 20);
    s.flux[0].sign_flips = 19;
    assert_eq!(monitors::flux_oscillation(&s.flux, th.flux_flips_max), None);
    s.flux[0].sign_flips = 20;
    let i = monitors::flux_oscillation(&s.flux, th.flux_flips_max).expect("oscillating");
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
