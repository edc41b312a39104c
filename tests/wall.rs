//! The wall mesh is the ideal triangulated sphere within the Fibonacci mesh's stated irregularity,
//! and the wall alone under a prescribed internal pressure settles where the spring network's
//! equilibrium says it must (docs/model.md 7 item 4):
//!
//! - the virial of the network balances the load exactly: sum_b T_b r_b = 3 P V at equilibrium
//!   (a virtual uniform dilation of the equilibrium costs no energy; bending is scale-free);
//! - the radius is at least the affine (uniform-dilation) solution P 3 lambda^2 V0 = k_s (lambda-1)
//!   sum l0^2, which is a bound: non-affine relaxation can only soften the network;
//! - and near the continuum Young-Laplace strain P R / (2 sqrt3 k_s) of an ideal triangular
//!   lattice. The Fibonacci mesh is irregular (edges 0.79-1.34 x mean), so it is softer than the
//!   ideal lattice: measured 15 % at 2067 vertices, 28 % at 500.

use crate::common::{build, small_params};
use cellsph::model::forces::prescribed_pressure::PrescribedPressure;
use cellsph::model::measure::enclosed_volume;
use glam::DVec3;

#[test]
fn pressurised_wall_settles_at_the_spring_network_radius() {
    let n = 2067;
    let p = small_params(n, 0);
    let mut b = build(&p);
    let s = &mut b.system;
    assert_eq!(s.state.n_fluid(), 0);
    let k_s = s.spring_constant;
    let v0 = enclosed_volume(&s.state.wall.x, &s.topo.triangles);
    let sum_l2: f64 = s.topo.l0.iter().map(|l| l * l).sum();
    let pressure = 2e5;
    // ramp the load over many breathing periods (~1 us) so the wall follows it quasi-statically:
    // 20 us of ramp and 5 us of hold at the default dt of 4 ns
    let steps = |t: f64| (t / p.dt_s).round() as usize;
    let (ramp, hold) = (steps(20e-6), steps(5e-6));
    let (mut radius_sum, mut virial_sum, mut pv_sum, mut samples) = (0.0, 0.0, 0.0, 0);
    let base = s.terms.len();
    for step in 0..ramp + hold {
        let load = pressure * ((step + 1) as f64 / ramp as f64).min(1.0);
        s.terms.truncate(base);
        s.terms
            .push(Box::new(PrescribedPressure { pressure: load }));
        s.step();
        if step >= ramp && step % 5 == 0 {
            let x = &s.state.wall.x;
            let c = x.iter().copied().sum::<DVec3>() / n as f64;
            radius_sum += x.iter().map(|x| (*x - c).length()).sum::<f64>() / n as f64;
            virial_sum += s
                .topo
                .bonds
                .iter()
                .zip(&s.topo.l0)
                .map(|(&[a, b], l0)| {
                    let r = (x[a as usize] - x[b as usize]).length();
                    k_s * (r - l0) * r
                })
                .sum::<f64>();
            pv_sum += 3.0 * pressure * enclosed_volume(x, &s.topo.triangles);
            samples += 1;
        }
    }
    let r0 = p.cell_radius_m;
    let strain = radius_sum / samples as f64 / r0 - 1.0;
    let virial = virial_sum / pv_sum;
    assert!((virial - 1.0).abs() < 1e-3, "virial / 3PV = {virial}");
    let mut lam: f64 = 1.0;
    for _ in 0..50 {
        lam = 1.0 + pressure * 3.0 * lam * lam * v0 / (k_s * sum_l2);
    }
    let affine = lam - 1.0;
    assert!(
        strain >= affine,
        "strain {strain:.5} below the affine bound {affine:.5}"
    );
    let laplace = pressure * r0 / (2.0 * 3f64.sqrt() * k_s);
    assert!(
        (strain / laplace - 1.0).abs() < 0.2,
        "strain {strain:.5} vs Young-Laplace {laplace:.5}"
    );
}

/// The edge of the ideal triangulated sphere with `n` vertices: 2n - 4 equal equilateral
/// spherical triangles of area 4 pi R^2 / (2n - 4) (spherical excess E = 4 pi / (2n - 4), so each
/// angle is alpha = (pi + E) / 3 and the side s [rad] has cos s = cos alpha / (1 - cos alpha)),
/// each edge the chord 2 R sin(s/2).
fn ideal_edge(n: usize, radius: f64) -> f64 {
    use std::f64::consts::PI;
    let excess = 4.0 * PI / (2 * n - 4) as f64;
    let alpha = (PI + excess) / 3.0;
    let s = (alpha.cos() / (1.0 - alpha.cos())).acos();
    2.0 * radius * (0.5 * s).sin()
}

#[test]
fn the_wall_mesh_edges_are_the_ideal_triangulations_within_the_fibonacci_spread() {
    use cellsph::model::geometry::Mesh;
    // the formula's check: the icosahedron (12 vertices) is the ideal triangulation
    let r: f64 = 75e-6;
    let icosahedron = r * 4.0 / (10.0 + 2.0 * 5f64.sqrt()).sqrt();
    assert!((ideal_edge(12, r) / icosahedron - 1.0).abs() < 1e-12);
    // docs/model.md 0.5 item 1: 6.28 um is the ideal value at 2067 vertices
    assert!((ideal_edge(2067, r) - 6.28e-6).abs() < 0.005e-6);
    for n in [500, 1008, 2067, 2516] {
        let m = Mesh::fibonacci_sphere(n, r);
        // The Fibonacci mesh is irregular: its mean edge (what r_0 and "x l_w" are measured in)
        // lies above the ideal one, since of all triangles of one area the equilateral has the
        // shortest perimeter; docs/model.md 0.5 item 1 states +2.5 % at 2067 (6.44 against 6.28
        // um). Held to 0-4 % at every resolution.
        let mean = m.mean_edge();
        let ratio = mean / ideal_edge(n, r);
        assert!(
            (1.0..1.04).contains(&ratio),
            "n = {n}: mean edge {mean:e} m is {ratio} x the ideal {:e} m",
            ideal_edge(n, r)
        );
        // and its edges spread over 0.79-1.34 x the mean (ibid.; to the two digits printed)
        let (lo, hi) = m
            .bond_lengths()
            .iter()
            .fold((f64::MAX, 0.0f64), |(a, b), &x| {
                (a.min(x / mean), b.max(x / mean))
            });
        assert!(
            lo >= 0.78 && hi <= 1.35,
            "n = {n}: edges {lo:.3}-{hi:.3} x the mean"
        );
    }
}

/// The wall alone (no fluid) under an inward dead load ramped over 5 us to each of `loads` [Pa,
/// negative] and held 10 us; returns per load the mean radius over R0 and the concave fraction.
fn inward_load(bending: bool, loads: &[f64]) -> Vec<(f64, f64)> {
    use cellsph::model::measure::wrinkling::wrinkling;
    let n = 2067;
    let mut p = small_params(n, 0);
    p.term_bending = bending;
    let mut b = build(&p);
    let s = &mut b.system;
    let base = s.terms.len();
    let steps = |t: f64| (t / p.dt_s).round() as usize;
    let (mut load, mut out) = (0.0, Vec::new());
    for &target in loads {
        let (ramp, hold) = (steps(5e-6), steps(10e-6));
        let start = load;
        for step in 0..ramp + hold {
            load = start + (target - start) * ((step + 1) as f64 / ramp as f64).min(1.0);
            s.terms.truncate(base);
            s.terms
                .push(Box::new(PrescribedPressure { pressure: load }));
            s.step();
        }
        let x = &s.state.wall.x;
        let c = x.iter().copied().sum::<DVec3>() / n as f64;
        let mean_r = x.iter().map(|x| (*x - c).length()).sum::<f64>() / n as f64;
        let t = &s.topo;
        let w = wrinkling(x, 0..n, &t.triangles, &t.dihedrals, &t.phi0, &t.bonds);
        eprintln!(
            "bending {bending}, load {:.0} kPa: R/R0 {:.4}, radial spread {:.4}, concave {:.3}",
            load / 1e3,
            mean_r / p.cell_radius_m,
            w.radial_spread,
            w.concave_fraction
        );
        out.push((mean_r / p.cell_radius_m, w.concave_fraction));
    }
    out
}

#[test]
fn the_wall_shrinks_evenly_under_a_small_inward_load_and_buckles_under_a_larger_one() {
    // docs/model.md 0.9: what the fluid would have to pull with for the wall without contraction
    // to follow it inwards. Below the buckling load the sphere shrinks evenly, by the membrane's
    // Young-Laplace strain (the Fibonacci mesh 15 % softer than the ideal lattice, as under
    // turgor above); the bending stiffness holds it up to about 100 kPa, and without it the
    // same wall folds at 75 kPa. (A dead load: past the buckling load it collapses. Smooth, the
    // shrinking sphere has 0.2 % of its edges concave; buckled, 26-38 % here.)
    let p = small_params(2067, 0);
    let k_s = build(&p).system.spring_constant;
    let on = inward_load(true, &[-75e3, -125e3]);
    let strain = 1.0 - on[0].0;
    let laplace = 75e3 * p.cell_radius_m / (2.0 * 3f64.sqrt() * k_s);
    assert!(
        (strain / laplace - 1.0).abs() < 0.25,
        "even shrink {strain:.5} against Young-Laplace {laplace:.5}"
    );
    assert!(on[0].1 < 0.02, "concave fraction at 75 kPa {}", on[0].1);
    assert!(on[1].1 > 0.15, "concave fraction at 125 kPa {}", on[1].1);
    let off = inward_load(false, &[-75e3]);
    assert!(
        off[0].1 > 0.15,
        "concave fraction at 75 kPa without bending {}",
        off[0].1
    );
}
