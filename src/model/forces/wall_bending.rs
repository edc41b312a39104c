//! Wall bending (seed eq. 2, F^b; docs/model.md 2.8): a signed dihedral angle on every interior mesh
//! edge, harmonic in the angle,
//!
//!   E_b = k_b wrap(phi - phi_0)^2 / 2,   F_a = - k_b wrap(phi - phi_0) d phi / d x_a
//!
//! for the edge (j, k) shared by triangles (i, j, k) and (j, k, l); phi by the Blondel & Karplus
//! (1996) convention with F = x_i - x_j, G = x_j - x_k, H = x_l - x_k, A = F x G, B = H x G,
//! phi = atan2((B x A) . G / |G|, A . B). phi_0 = the initial angle (near +-pi on the sphere, so the
//! difference is always wrapped into (-pi, pi]). k_b [N m/rad]; zero force on the initial mesh.

use super::{Ctx, ForceTerm, Forces, Needs, gather, scratch_prefix};
use crate::model::parallel;
use glam::DVec3;
use std::f64::consts::{PI, TAU};

pub struct WallBending {
    pub k_b: f64,
}

/// The signed dihedral angle of (i, j, k, l) [rad].
pub fn dihedral_angle(xi: DVec3, xj: DVec3, xk: DVec3, xl: DVec3) -> f64 {
    let (f, g, h) = (xi - xj, xj - xk, xl - xk);
    let (a, b) = (f.cross(g), h.cross(g));
    let y = b.cross(a).dot(g) / g.length();
    y.atan2(a.dot(b))
}

/// The angle and its gradient with respect to (x_i, x_j, x_k, x_l).
pub fn dihedral_gradient(xi: DVec3, xj: DVec3, xk: DVec3, xl: DVec3) -> (f64, [DVec3; 4]) {
    let ([y, x], grad) = dihedral_parts(xi, xj, xk, xl);
    (y.atan2(x), grad)
}

/// The arguments (y, x) of phi = atan2(y, x) and the gradient of phi. Kept apart from the atan2
/// so the force pass can call atan2 in a loop of its own: with the libm call inside the
/// geometry loop the bending pass ran 3x slower (50 ns a dihedral against 17 ns, measured).
#[inline(always)]
pub fn dihedral_parts(xi: DVec3, xj: DVec3, xk: DVec3, xl: DVec3) -> ([f64; 2], [DVec3; 4]) {
    let (f, g, h) = (xi - xj, xj - xk, xl - xk);
    let (a, b) = (f.cross(g), h.cross(g));
    let (a2, b2) = (a.length_squared(), b.length_squared());
    let gl = g.length();
    if a2 == 0.0 || b2 == 0.0 || gl == 0.0 {
        return ([b.cross(a).dot(g) / gl, a.dot(b)], [DVec3::ZERO; 4]);
    }
    // three reciprocals instead of five divisions
    let (inv_a2, inv_b2, inv_gl) = (1.0 / a2, 1.0 / b2, 1.0 / gl);
    let yx = [b.cross(a).dot(g) * inv_gl, a.dot(b)];
    let di = (-gl * inv_a2) * a;
    let dl = (gl * inv_b2) * b;
    let fg = (f.dot(g) * inv_a2 * inv_gl) * a;
    let hg = (h.dot(g) * inv_b2 * inv_gl) * b;
    let dj = -di + fg - hg;
    let dk = -dl - fg + hg;
    (yx, [di, dj, dk, dl])
}

/// phi - phi_0 wrapped into (-pi, pi]. Both angles come from atan2, so the difference lies in
/// (-2 pi, 2 pi) and one shift suffices (no fmod in the loop); larger inputs are reduced first.
#[inline]
pub fn wrap_angle(d: f64) -> f64 {
    let mut d = if d.abs() < TAU { d } else { d % TAU };
    if d > PI {
        d -= TAU;
    } else if d <= -PI {
        d += TAU;
    }
    d
}

impl ForceTerm for WallBending {
    fn name(&self) -> &'static str {
        "wall_bending"
    }
    fn needs(&self) -> Needs {
        Needs::default()
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let x = &ctx.state.wall.x;
        let t = ctx.topo;
        // per-dihedral forces on its four vertices into the scratch buffer (in parallel), then
        // each particle gathers its slots in a fixed order
        let mut slots_buf = std::mem::take(&mut out.scratch);
        let mut yx_buf = std::mem::take(&mut out.scratch_scalar);
        let slots = scratch_prefix(&mut slots_buf, 4 * t.dihedrals.len(), DVec3::ZERO);
        let yx = scratch_prefix(&mut yx_buf, 2 * t.dihedrals.len(), 0.0);
        let (slots4, yx2) = (slots.as_chunks_mut::<4>().0, yx.as_chunks_mut::<2>().0);
        parallel::for_each_mut2(slots4, yx2, |e, s, yx| {
            let p = t.dihedrals[e].map(|i| x[i as usize]);
            let (args, grad) = dihedral_parts(p[0], p[1], p[2], p[3]);
            *yx = args;
            *s = grad;
        });
        parallel::for_each_mut2(slots4, yx2, |e, s, yx| {
            let c = -self.k_b * wrap_angle(yx[0].atan2(yx[1]) - t.phi0[e]);
            s.iter_mut().for_each(|g| *g *= c);
        });
        let incidence = &t.dihedral_slots;
        gather(&mut out.wall, |k| {
            incidence.of(k).iter().map(|&e| slots[e as usize]).sum()
        });
        out.scratch = slots_buf;
        out.scratch_scalar = yx_buf;
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let x = &ctx.state.wall.x;
        let t = ctx.topo;
        Some(
            t.dihedrals
                .iter()
                .zip(&t.phi0)
                .map(|(d, phi0)| {
                    let p = d.map(|i| x[i as usize]);
                    let w = wrap_angle(dihedral_angle(p[0], p[1], p[2], p[3]) - phi0);
                    0.5 * self.k_b * w * w
                })
                .sum(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        for (d, w) in [
            (0.5, 0.5),
            (PI, PI),
            (-PI, PI),
            (3.5, 3.5 - TAU),
            (-3.5, TAU - 3.5),
            (6.0, 6.0 - TAU),
            (-6.0, TAU - 6.0),
            (7.0, 7.0 - TAU),
            (-20.0, -20.0 + 3.0 * TAU),
        ] {
            assert!(
                (wrap_angle(d) - w).abs() < 1e-12,
                "{d}: {} vs {w}",
                wrap_angle(d)
            );
        }
    }
}
