//! Hoop forces and the model consistency error (seed footnote 3; docs/model.md 3.2, 0.5 item 5):
//!
//!   F_model(n) = sum over bonds (a, b) crossing the plane through the wall centroid c normal to n
//!                of T_ab |e_ab . n|,   T_ab = k_s (r_ab - l_ab)     [N] (spring force only)
//!   F_theory   = P pi R^2                                          [N] (Young-Laplace)
//!   MCE        = (mean_n F_model - F_theory) / F_theory x 100 %
//!
//! n over the x, y and z planes; P the mass-weighted mean fluid pressure. The headline uses the
//! fluid boundary radius R_f (mean radius of the outermost 10 % of fluid particles); with the wall
//! radius the MCE carries a geometric bias (R_f/R_w)^2 - 1 of about -9 %, so that variant, and the
//! one with the prescribed turgor in place of P, are logged beside it.

use glam::DVec3;

/// Mean over the three coordinate planes through `c` of the spring force across the plane [N].
/// `rest` is each bond's current rest length (contracted, when the wall contracts).
pub fn model_hoop_force(x: &[DVec3], bonds: &[[u32; 2]], rest: &[f64], k_s: f64, c: DVec3) -> f64 {
    let mut total = 0.0;
    for n in [DVec3::X, DVec3::Y, DVec3::Z] {
        for (&[a, b], l) in bonds.iter().zip(rest) {
            let (pa, pb) = (x[a as usize], x[b as usize]);
            let (sa, sb) = ((pa - c).dot(n), (pb - c).dot(n));
            if (sa < 0.0) != (sb < 0.0) {
                let d = pa - pb;
                let r = d.length();
                total += k_s * (r - l) * (d.dot(n) / r).abs();
            }
        }
    }
    total / 3.0
}

/// F_theory = P pi R^2 [N].
pub fn theory_hoop_force(pressure: f64, radius: f64) -> f64 {
    pressure * std::f64::consts::PI * radius * radius
}

/// (F_model - F_theory) / F_theory in percent (NaN-free: 0 when F_theory is 0 and so is F_model).
pub fn mce_percent(f_model: f64, f_theory: f64) -> f64 {
    if f_theory == 0.0 {
        if f_model == 0.0 {
            0.0
        } else {
            f64::MAX.copysign(f_model)
        }
    } else {
        (f_model - f_theory) / f_theory * 100.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::Mesh;

    #[test]
    fn a_uniformly_stretched_sphere_has_the_laplace_hoop_force() {
        // Stretch a mesh uniformly by s: each bond carries k_s (s-1) l0. For the ideal triangular
        // lattice the force across a great circle is T 2 pi R with T = sqrt(3)/2 k_s (s-1) ... i.e.
        // P = 2T/R gives F_theory = P pi R^2 = 2 pi R T. Compare with the mesh sum to 3 %.
        let r0 = 75e-6;
        let m = Mesh::fibonacci_sphere(2067, r0);
        let l0 = m.bond_lengths();
        let s = 1.017;
        let x: Vec<DVec3> = m.vertices.iter().map(|p| *p * s).collect();
        let k_s = 249.4;
        let f = model_hoop_force(&x, &m.bonds, &l0, k_s, DVec3::ZERO);
        // membrane tension of a uniformly strained triangular network: T = K2D * areal strain / ...
        // equivalently the energy balance P dV = dE gives P = k_s (s-1) sum l0^2 / (3 s^2 V0)
        let sum_l2: f64 = l0.iter().map(|l| l * l).sum();
        let v0 = crate::model::measure::enclosed_volume(&m.vertices, &m.triangles);
        let p = k_s * (s - 1.0) * sum_l2 / (3.0 * s * s * v0);
        let ft = theory_hoop_force(p, r0 * s);
        assert!((f / ft - 1.0).abs() < 0.03, "model {f} theory {ft}");
    }
}
