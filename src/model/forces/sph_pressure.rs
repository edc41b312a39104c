//! SPH pressure force between fluid particles of one cell (seed eq. 1, F^p; docs/model.md 2.4):
//!
//!   F_i^p = - m_i sum_j m_j ( P_i / rho_i^2 + P_j / rho_j^2 ) grad_i W(r_ij, h_ij)
//!
//! with h_ij = (h_i + h_j)/2. Units: m [kg], P [Pa], rho [kg/m^3], grad W [1/m^4] -> N.
//! Symmetric in i, j, so it conserves momentum pairwise. Wall particles do not enter (the seed's
//! `ii` subscripts): the wall acts on the fluid only through the LJ terms.
//!
//! With `kernel-gradient = renormalised`, grad_i W_ij becomes (L_i + L_j)/2 grad_i W_ij
//! (sph::gradient_correction): still antisymmetric in i, j, so momentum is still conserved.

use super::{Ctx, ForceTerm, Forces, Needs, gather};
use glam::DVec3;

pub struct SphPressure;

impl ForceTerm for SphPressure {
    fn name(&self) -> &'static str {
        "sph_pressure"
    }
    fn needs(&self) -> Needs {
        Needs {
            fluid_fluid: true,
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let f = &ctx.state.fluid;
        let (x, m, pr, h) = (&f.x, &f.m, &f.p_rho2, &f.h);
        let k = ctx.kernel;
        let ff = &ctx.nb.ff;
        let uniform = ctx.uniform_inv_h;
        let corr = &f.grad_corr;
        gather(&mut out.fluid, |i| {
            let mut acc = DVec3::ZERO;
            for &j in ff.of(i) {
                let j = j as usize;
                let d = x[i] - x[j];
                let r2 = d.length_squared();
                let inv_h = uniform.unwrap_or_else(|| 2.0 / (h[i] + h[j]));
                // the kernel vanishes beyond the support and its (1/r) dW/dr is finite at r = 0
                let g = k.dw_over_r(r2.sqrt(), inv_h);
                let dp = if corr.is_empty() {
                    d
                } else {
                    0.5 * (corr[i] * d + corr[j] * d)
                };
                acc -= (m[j] * (pr[i] + pr[j]) * g) * dp;
            }
            m[i] * acc
        });
    }
}
