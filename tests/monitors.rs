//! Each stability monitor fires on a state built to trigger it, and stays quiet on a healthy one.

use crate::common::{build, small_params};
use cellsph::model::monitors::{self, Thresholds};
use cellsph::model::system::System;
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
