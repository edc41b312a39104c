//! The dam-break timing scene does real SPH: its internal forces conserve momentum, its bulk
//! starts at rest density, and its tank holds the fluid.

use cellsph::scene::dam_break::{DamBreak, G, RHO0, TANK};
use glam::DVec3;

#[test]
fn lattice_and_tank_have_the_peers_counts_and_the_bulk_starts_at_rest_density() {
    let case = DamBreak::new(8);
    let sys = case.build();
    assert_eq!(sys.state.n_fluid(), 512);
    // one layer around a 16 x 10 x 8 interior, open top
    assert_eq!(sys.state.n_wall(), 18 * 11 * 10 - 16 * 10 * 8);
    let dx = case.dx();
    let f = &sys.state.fluid;
    let mut interior = 0;
    for i in 0..f.x.len() {
        let q = f.x[i] / dx;
        if [q.x, q.y, q.z].iter().all(|&c| c > 1.0 && c < 7.0) {
            interior += 1;
            assert!((f.rho[i] / RHO0 - 1.0).abs() < 1e-12, "rho {}", f.rho[i]);
            assert!(f.p[i].abs() < 1e-6 * RHO0 * G, "p {}", f.p[i]);
        } else {
            // fewer neighbours: under-dense, and the clamp holds P at zero
            assert!(f.rho[i] < RHO0 && f.p[i] == 0.0);
        }
    }
    // every particle at least one spacing in from a face has all 26 neighbours within 2 dx
    assert_eq!(interior, 6 * 6 * 6);
}

#[test]
fn without_the_tank_the_fluid_centre_of_mass_falls_freely() {
    let case = DamBreak::new(8);
    let mut sys = case.build();
    // take the tank away: only gravity and the fluid's own pairwise forces remain
    for x in &mut sys.state.wall.x {
        *x -= DVec3::new(0.0, 100.0, 0.0);
    }
    // jitter the lattice so pressure and viscosity are far from zero
    let mut rng = cellsph::model::rng::SplitMix64::new(3);
    for x in &mut sys.state.fluid.x {
        *x += DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.05 * case.dx();
    }
    sys.evaluate();
    let steps = 200;
    for _ in 0..steps {
        sys.step();
    }
    let f = &sys.state.fluid;
    let m: f64 = f.m.iter().sum();
    let p: DVec3 = f.v.iter().zip(&f.m).map(|(v, m)| *v * *m).sum();
    let expected = -G * sys.state.t;
    let vmax =
        f.v.iter()
            .map(|v| (*v - DVec3::new(0.0, expected, 0.0)).length())
            .fold(0.0, f64::max);
    assert!(
        vmax > 1e-3,
        "the jitter should set the fluid moving: {vmax}"
    );
    let v_com = p / m;
    assert!(
        (v_com.y - expected).abs() < 1e-9 * G * sys.state.t,
        "{} vs {expected}",
        v_com.y
    );
    assert!(v_com.x.abs() < 1e-12 && v_com.z.abs() < 1e-12, "{v_com}");
}

#[test]
fn the_tank_holds_the_collapsing_column() {
    let case = DamBreak::new(8);
    let mut sys = case.build();
    let dx = case.dx();
    for _ in 0..300 {
        sys.step();
    }
    let f = &sys.state.fluid;
    let front = f.x.iter().map(|x| x.x).fold(0.0, f64::max);
    assert!(
        front > 1.0 + 0.5 * dx,
        "the column should have started to collapse: front {front}"
    );
    for x in &f.x {
        assert!(x.is_finite());
        assert!(
            x.x > 0.0 && x.x < TANK[0] && x.y > 0.0 && x.z > 0.0 && x.z < TANK[2],
            "{x}"
        );
    }
    let closest =
        f.x.iter()
            .flat_map(|a| sys.state.wall.x.iter().map(move |b| (*a - *b).length()))
            .fold(f64::MAX, f64::min);
    assert!(
        closest > 0.5 * dx,
        "fluid {closest} from a boundary particle"
    );
}
