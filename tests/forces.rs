//! Each conservative force equals minus the finite-difference gradient of its energy, and the
//! net force on an isolated cell vanishes (Newton's third law).

use crate::common::{build, small_params};
use cellsph::model::forces::lj_attraction::LjAttraction;
use cellsph::model::forces::lj_form::LjForm;
use cellsph::model::forces::lj_repulsion::LjRepulsion;
use cellsph::model::forces::lj_wall_fluid::LjWallFluid;
use cellsph::model::forces::prescribed_pressure::PrescribedPressure;
use cellsph::model::forces::sph_fluid::SphPressureViscosity;
use cellsph::model::forces::sph_pressure::SphPressure;
use cellsph::model::forces::sph_viscosity::SphViscosity;
use cellsph::model::forces::wall_bending::WallBending;
use cellsph::model::forces::wall_contraction::WallContraction;
use cellsph::model::forces::wall_spring::WallSpring;
use cellsph::model::forces::{ForceTerm, Forces};
use cellsph::model::params::WcModel;
use cellsph::model::rng::SplitMix64;
use cellsph::model::system::System;
use glam::DVec3;

/// A small cell whose wall and fluid are jittered so every term is loaded, with fluid pushed
/// into the LJ range of the wall.
fn jittered() -> System {
    jittered_from(&small_params(200, 300))
}

fn jittered_from(p: &cellsph::model::params::Params) -> System {
    let mut s = build(p).system;
    let mut rng = SplitMix64::new(11);
    let r0 = s.r0_wall_fluid;
    for x in &mut s.state.wall.x {
        *x += DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.05 * r0;
    }
    // the outer fluid layer starts r_0 inside the wall: move it to 0.75-1.6 r_0
    let r_wall = p.cell_radius_m;
    for x in &mut s.state.fluid.x {
        let r = x.length();
        if r > r_wall - 1.5 * r0 {
            let target = r_wall - r0 * (0.75 + 0.85 * rng.uniform());
            *x *= target / r;
        }
    }
    s.nb.update(&s.state, 2.0);
    s
}

fn forces_of(s: &System, term: &dyn ForceTerm) -> Forces {
    let mut f = Forces::zeros(s.state.n_wall(), s.state.n_fluid());
    term.add_forces(&s.ctx(), &mut f);
    f
}

/// Central differences of the term's energy against its forces on `n` particles of each kind.
fn check_gradient(s: &mut System, term: &dyn ForceTerm, rel_tol: f64) {
    let f = forces_of(s, term);
    let scale = f
        .wall
        .iter()
        .chain(&f.fluid)
        .map(|v| v.length())
        .fold(0.0, f64::max);
    assert!(
        scale > 0.0,
        "{}: no force at all, the test would be vacuous",
        term.name()
    );
    let eps = 1e-11;
    let mut checked = 0;
    for kind in 0..2 {
        let n = if kind == 0 {
            s.state.n_wall()
        } else {
            s.state.n_fluid()
        };
        for i in (0..n).step_by(n / 25 + 1) {
            for axis in 0..3 {
                let e = DVec3::AXES[axis] * eps;
                fn pos(s: &mut System, kind: usize, i: usize) -> &mut DVec3 {
                    if kind == 0 {
                        &mut s.state.wall.x[i]
                    } else {
                        &mut s.state.fluid.x[i]
                    }
                }
                *pos(s, kind, i) += e;
                let up = term.energy(&s.ctx()).unwrap();
                *pos(s, kind, i) -= 2.0 * e;
                let down = term.energy(&s.ctx()).unwrap();
                *pos(s, kind, i) += e;
                let fd = -(up - down) / (2.0 * eps);
                let analytic = if kind == 0 { f.wall[i] } else { f.fluid[i] }[axis];
                assert!(
                    (fd - analytic).abs() <= rel_tol * scale,
                    "{} particle {kind}/{i} axis {axis}: -dE/dx = {fd:e}, F = {analytic:e} (scale {scale:e})",
                    term.name()
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 50);
}

#[test]
fn wall_spring_is_minus_the_gradient_of_its_energy() {
    let mut s = jittered();
    let t = WallSpring { k_s: 249.4 };
    check_gradient(&mut s, &t, 1e-5);
}

#[test]
fn lj_repulsion_and_attraction_are_minus_the_gradient_of_their_energy() {
    let mut s = jittered();
    let r0 = s.r0_wall_fluid;
    let rep = LjRepulsion {
        form: LjForm {
            f0: 5e-12,
            r0,
            n1: 12,
            n2: 6,
        },
    };
    check_gradient(&mut s, &rep, 1e-5);
    let att = LjAttraction {
        form: LjForm {
            f0: 1e-11,
            r0,
            n1: 12,
            n2: 6,
        },
        rc: 2.0 * r0,
    };
    check_gradient(&mut s, &att, 1e-5);
    // the (12, 4) exponents of Monaghan / Liu & Liu too
    let rep4 = LjRepulsion {
        form: LjForm {
            f0: 5e-12,
            r0,
            n1: 12,
            n2: 4,
        },
    };
    check_gradient(&mut s, &rep4, 1e-5);
}

#[test]
fn fused_wall_fluid_lj_pass_equals_the_two_terms_and_is_conservative() {
    let mut s = jittered();
    let r0 = s.r0_wall_fluid;
    let form = |f0| LjForm {
        f0,
        r0,
        n1: 12,
        n2: 6,
    };
    let fused = LjWallFluid {
        repulsion: form(5e-12),
        attraction_f0: 1e-11,
        rc: 2.0 * r0,
    };
    let rep = LjRepulsion { form: form(5e-12) };
    let att = LjAttraction {
        form: form(1e-11),
        rc: 2.0 * r0,
    };
    let a = forces_of(&s, &fused);
    let mut b = forces_of(&s, &rep);
    let c = forces_of(&s, &att);
    for (x, y) in b.wall.iter_mut().zip(&c.wall) {
        *x += *y;
    }
    for (x, y) in b.fluid.iter_mut().zip(&c.fluid) {
        *x += *y;
    }
    let largest = b.fluid.iter().map(|v| v.length()).fold(0.0, f64::max);
    assert!(largest > 0.0);
    for (x, y) in a
        .wall
        .iter()
        .zip(&b.wall)
        .chain(a.fluid.iter().zip(&b.fluid))
    {
        assert!((*x - *y).length() <= 1e-12 * largest, "{x} vs {y}");
    }
    let e = fused.energy(&s.ctx()).unwrap();
    let e2 = rep.energy(&s.ctx()).unwrap() + att.energy(&s.ctx()).unwrap();
    assert!((e - e2).abs() <= 1e-12 * e2.abs(), "{e} vs {e2}");
    check_gradient(&mut s, &fused, 1e-5);
}

#[test]
fn lj_pair_force_has_the_published_magnitudes() {
    // docs/model.md 2.5: f0 = 5e-12 N m, r0 = 4 um, (12,6): F(0.9 r0) = 2.3e-6 N, F(0.8 r0) = 1.7e-5 N
    let form = LjForm {
        f0: 5e-12,
        r0: 4e-6,
        n1: 12,
        n2: 6,
    };
    for (frac, expect) in [(0.9, 2.3e-6), (0.85, 6.4e-6), (0.8, 1.7e-5)] {
        let r = frac * 4e-6;
        let f = form.scalar(r * r) * r;
        assert!(
            (f / expect - 1.0).abs() < 0.05,
            "F({frac} r0) = {f:e}, expected {expect:e}"
        );
    }
    assert!(
        form.scalar((1.2 * 4e-6f64).powi(2)) < 0.0,
        "attractive beyond r0"
    );
}

#[test]
fn dihedral_bending_is_minus_the_gradient_of_its_energy_and_zero_at_rest() {
    let mut s = jittered();
    let t = WallBending { k_b: 1e-10 };
    check_gradient(&mut s, &t, 1e-5);
    let rest = build(&small_params(200, 300)).system;
    let f = forces_of(&rest, &t);
    assert!(
        f.wall.iter().all(|v| v.length() < 1e-20),
        "the initial mesh is the rest shape"
    );
}

#[test]
fn both_contraction_readings_are_minus_the_gradient_of_their_energy() {
    let mut s = jittered();
    s.x_over_x0 = 0.4;
    for model in [WcModel::RestLength, WcModel::NormalPressure] {
        let t = WallContraction {
            model,
            k_s: 249.4,
            beta: 0.4,
            k_wc: 1e4,
        };
        check_gradient(&mut s, &t, 1e-5);
    }
    let p = PrescribedPressure { pressure: 2e5 };
    check_gradient(&mut s, &p, 1e-5);
}

#[test]
fn net_force_on_an_isolated_cell_is_zero_to_round_off() {
    // explicit damping, so the damping is among the force terms (the exact one has its own test)
    let mut p = small_params(200, 300);
    p.damping_integration = cellsph::model::params::DampingIntegration::Explicit;
    let mut s = jittered_from(&p);
    let mut rng = SplitMix64::new(5);
    for v in s
        .state
        .fluid
        .v_pred
        .iter_mut()
        .chain(s.state.wall.v_pred.iter_mut())
    {
        *v = DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.01;
    }
    s.x_over_x0 = 0.5;
    // densities and pressures of the jittered positions, then every term of the scene
    s.state.fluid.rho = cellsph::model::sph::density(&s.state.fluid, &s.nb, s.kernel);
    cellsph::model::sph::pressure_into(&mut s.state.fluid, s.eos);
    let mut f = Forces::zeros(s.state.n_wall(), s.state.n_fluid());
    let ctx = s.ctx();
    let mut names = Vec::new();
    for t in &s.terms {
        t.add_forces(&ctx, &mut f);
        names.push(t.name());
    }
    for expected in [
        "sph_pressure_viscosity",
        "lj_wall_fluid",
        "wall_spring",
        "wall_damping",
        "wall_bending",
    ] {
        assert!(
            names.contains(&expected),
            "{expected} missing from {names:?}"
        );
    }
    let net: DVec3 = f.wall.iter().chain(&f.fluid).copied().sum();
    let largest = f
        .wall
        .iter()
        .chain(&f.fluid)
        .map(|v| v.length())
        .fold(0.0, f64::max);
    assert!(largest > 0.0);
    assert!(
        net.length() < 1e-12 * largest * (f.wall.len() + f.fluid.len()) as f64,
        "net {net} vs largest {largest:e}"
    );
}

#[test]
fn fused_pressure_viscosity_pass_equals_the_two_terms() {
    for (h_spread, corrected) in [(0.0, false), (0.2, false), (0.2, true)] {
        let mut s = jittered();
        let mut rng = SplitMix64::new(9);
        for v in &mut s.state.fluid.v_pred {
            *v = DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.01;
        }
        // unequal smoothing lengths take the h_ij = (h_i + h_j)/2 branch
        for h in &mut s.state.fluid.h {
            *h *= 1.0 + h_spread * (rng.uniform() - 0.5);
        }
        s.nb.update(&s.state, 2.0);
        s.uniform_inv_h = cellsph::model::sph::uniform_inv_h(&s.state.fluid.h);
        s.state.fluid.rho = cellsph::model::sph::density(&s.state.fluid, &s.nb, s.kernel);
        cellsph::model::sph::pressure_into(&mut s.state.fluid, s.eos);
        if corrected {
            let u = s.uniform_inv_h;
            cellsph::model::sph::gradient_correction(&mut s.state.fluid, &s.nb, s.kernel, u);
        }
        let (mu, eta2) = (1e-3, 0.01);
        let fused = forces_of(&s, &SphPressureViscosity { mu, eta2 });
        let mut sum = forces_of(&s, &SphPressure);
        let visc = forces_of(&s, &SphViscosity { mu, eta2 });
        for (a, b) in sum.fluid.iter_mut().zip(&visc.fluid) {
            *a += *b;
        }
        let largest = sum.fluid.iter().map(|v| v.length()).fold(0.0, f64::max);
        assert!(largest > 0.0);
        for (a, b) in fused.fluid.iter().zip(&sum.fluid) {
            assert!((*a - *b).length() <= 1e-12 * largest, "{a} vs {b}");
        }
        assert!(fused.wall.iter().all(|w| *w == DVec3::ZERO));
    }
}

#[test]
fn one_pass_density_and_pressure_equal_the_two_passes_exactly() {
    let mut s = jittered();
    let rho = cellsph::model::sph::density(&s.state.fluid, &s.nb, s.kernel);
    let mut two = s.state.fluid.clone();
    two.rho = rho;
    cellsph::model::sph::pressure_into(&mut two, s.eos);
    // with one h for all (the packed position-mass pass) and with h per pair
    let uniform = cellsph::model::sph::uniform_inv_h(&s.state.fluid.h);
    assert!(uniform.is_some());
    let mut packed = s.state.fluid.clone();
    cellsph::model::sph::density_and_pressure(&mut packed, &s.nb, s.kernel, uniform, s.eos);
    cellsph::model::sph::density_and_pressure(&mut s.state.fluid, &s.nb, s.kernel, None, s.eos);
    for one in [&s.state.fluid, &packed] {
        assert!(one.p.iter().any(|p| *p != 0.0));
        assert_eq!(one.rho, two.rho);
        assert_eq!(one.p, two.p);
        assert_eq!(one.p_rho2, two.p_rho2);
    }
}

/// The jittered cell at rest with its densities and the renormalisation matrices.
fn corrected() -> System {
    let mut s = jittered();
    let f = &mut s.state.fluid;
    f.rho = cellsph::model::sph::density(f, &s.nb, s.kernel);
    cellsph::model::sph::gradient_correction(f, &s.nb, s.kernel, None);
    s
}

#[test]
fn the_renormalised_gradient_of_a_linear_field_is_exact() {
    let s = corrected();
    let f = &s.state.fluid;
    let (a, b) = (DVec3::new(3.0, -1.5, 0.7), 2.0);
    let field = |x: DVec3| a.dot(x) * 1e5 + b;
    let (mut worst_plain, mut worst_corr, mut corrected_particles) = (0.0f64, 0.0f64, 0);
    for i in 0..f.x.len() {
        let (mut plain, mut corr) = (DVec3::ZERO, DVec3::ZERO);
        for &j in s.nb.ff.of(i) {
            let j = j as usize;
            let d = f.x[i] - f.x[j];
            let inv_h = 2.0 / (f.h[i] + f.h[j]);
            let grad = s.kernel.dw_over_r(d.length(), inv_h) * d;
            let w = f.m[j] / f.rho[j] * (field(f.x[j]) - field(f.x[i]));
            plain += w * grad;
            corr += w * (f.grad_corr[i] * grad);
        }
        let exact = a * 1e5;
        worst_plain = worst_plain.max((plain - exact).length() / exact.length());
        if f.grad_corr[i] != glam::DMat3::IDENTITY {
            corrected_particles += 1;
            worst_corr = worst_corr.max((corr - exact).length() / exact.length());
        }
    }
    assert!(
        corrected_particles > f.x.len() * 9 / 10,
        "{corrected_particles}"
    );
    assert!(worst_corr < 1e-9, "renormalised: {worst_corr:e}");
    assert!(
        worst_plain > 0.1,
        "the plain gradient is not exact here: {worst_plain:e}"
    );
}

#[test]
fn the_renormalised_pressure_force_conserves_momentum() {
    let mut s = corrected();
    let mut rng = SplitMix64::new(5);
    for p in &mut s.state.fluid.p_rho2 {
        *p = 0.2 + rng.uniform();
    }
    let f = forces_of(&s, &SphPressure);
    let net: DVec3 = f.fluid.iter().copied().sum();
    let scale: f64 = f.fluid.iter().map(|v| v.length()).sum();
    assert!(scale > 0.0);
    assert!(net.length() < 1e-12 * scale, "net {net} of {scale:e}");
    // and it is not the plain force
    let corr = std::mem::take(&mut s.state.fluid.grad_corr);
    let g = forces_of(&s, &SphPressure);
    s.state.fluid.grad_corr = corr;
    assert!(
        f.fluid
            .iter()
            .zip(&g.fluid)
            .any(|(a, b)| (*a - *b).length() > 1e-3 * a.length()),
        "the correction changes the force"
    );
}
