//! Monaghan's artificial stress against the tensile instability of SPH (Monaghan 2000, "SPH
//! without a tensile instability", J. Comput. Phys. 159; Gray, Monaghan & Swift 2001, Comput.
//! Methods Appl. Mech. Engrg. 190; docs/model.md 2.4.1), for a fluid with an isotropic pressure:
//!
//!   F_i^s = - m_i sum_j m_j (R_i + R_j) f_ij^n grad_i W(r_ij, h_ij)
//!   R_i   = eps |P_i| / rho_i^2   where P_i < 0 (tension), else 0
//!   f_ij  = W(r_ij, h_ij) / W(dp_ij, h_ij),   dp_ij = (dp_0 / h_0) h_ij
//!
//! dp_0 the fluid's placement spacing (V / N_f)^(1/3) and h_0 the initial smoothing length, so the
//! reference distance follows h under an h update. Units: R [Pa m^6/kg^2], f [-], grad W [1/m^4],
//! m [kg] -> N. In tension a pair closer than dp repels more than the pressure alone pulls (f > 1
//! grows as W does), which stops particles pairing up; at the lattice distance and beyond the
//! term fades as f^n. Symmetric in i, j, so it conserves momentum pairwise. Not a potential
//! force (R follows the pressure), so it reports no energy. It uses the plain kernel gradient
//! under `kernel-gradient = renormalised` too.

use super::{Ctx, ForceTerm, Forces, Needs, gather, scratch_prefix};
use glam::DVec3;

pub struct SphArtificialStress {
    /// eps [-] (Monaghan 2000: 0.2 for a fluid in tension).
    pub epsilon: f64,
    /// The exponent n of f_ij (Monaghan 2000: 4).
    pub exponent: i32,
    /// dp_0 / h_0 [-].
    pub spacing_over_h: f64,
}

impl SphArtificialStress {
    /// R_i of a particle with pressure `p` [Pa] and density `rho` [kg/m^3].
    pub fn r(&self, p: f64, rho: f64) -> f64 {
        if p < 0.0 {
            self.epsilon * -p / (rho * rho)
        } else {
            0.0
        }
    }
}

impl ForceTerm for SphArtificialStress {
    fn name(&self) -> &'static str {
        "sph_artificial_stress"
    }
    fn needs(&self) -> Needs {
        Needs {
            fluid_fluid: true,
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let f = &ctx.state.fluid;
        let (x, m, h) = (&f.x, &f.m, &f.h);
        let k = ctx.kernel;
        let ff = &ctx.nb.ff;
        let uniform = ctx.uniform_inv_h;
        let mut buf = std::mem::take(&mut out.scratch_scalar);
        let r = scratch_prefix(&mut buf, x.len(), 0.0);
        crate::model::parallel::for_each_mut(r, |i, ri| *ri = self.r(f.p[i], f.rho[i]));
        let r = &*r;
        // a fluid with no particle in tension feels nothing: skip the pass
        if r.iter().any(|&v| v > 0.0) {
            let s = self.spacing_over_h;
            gather(&mut out.fluid, |i| {
                let mut acc = DVec3::ZERO;
                for &j in ff.of(i) {
                    let j = j as usize;
                    let rij = r[i] + r[j];
                    if rij == 0.0 {
                        continue;
                    }
                    let d = x[i] - x[j];
                    let dist = d.length();
                    let inv_h = uniform.unwrap_or_else(|| 2.0 / (h[i] + h[j]));
                    let fij = k.w_inv(dist, inv_h) / k.w_inv(s / inv_h, inv_h);
                    let g = k.dw_over_r(dist, inv_h);
                    acc -= (m[j] * rij * fij.powi(self.exponent) * g) * d;
                }
                m[i] * acc
            });
        }
        out.scratch_scalar = buf;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kernel::Kernel;
    use crate::model::params::KernelKind;

    #[test]
    fn only_tension_is_relieved_and_the_reference_distance_scales_with_h() {
        let t = SphArtificialStress {
            epsilon: 0.2,
            exponent: 4,
            spacing_over_h: 1.1,
        };
        assert_eq!(t.r(1e5, 1000.0), 0.0);
        assert_eq!(t.r(0.0, 1000.0), 0.0);
        assert!((t.r(-1e5, 1000.0) - 0.2 * 1e5 / 1e6).abs() < 1e-15);
        // f = 1 at dp for any h: W(s h, h) / W(s h, h), the kernel's own scaling
        let k = Kernel::new(KernelKind::CubicSpline);
        for h in [1e-6, 7e-6, 1e-3] {
            let inv_h = 1.0 / h;
            let f = k.w_inv(1.1 * h, inv_h) / k.w_inv(1.1 / inv_h, inv_h);
            assert!((f - 1.0).abs() < 1e-12, "h {h}: f(dp) {f}");
        }
    }
}
