//! Morris et al. (1997) laminar viscosity between fluid particles of one cell (seed eq. 1, F^v;
//! docs/model.md 2.4):
//!
//!   F_i^v = m_i sum_j m_j (mu_i + mu_j) / (rho_i rho_j) (x_ij . grad_i W_ij) / (r_ij^2 + eta^2) v_ij
//!
//! eta^2 = c h_ij^2 (c = 0.01 by default) guards r -> 0. mu [Pa s]; v_ij from the predicted
//! velocities. x_ij . grad W = r dW/dr <= 0, so the term damps relative motion (dissipative).

use super::{Ctx, ForceTerm, Forces, Needs, gather};
use glam::DVec3;

pub struct SphViscosity {
    /// Dynamic viscosity mu [Pa s] (uniform).
    pub mu: f64,
    /// eta^2 / h_ij^2.
    pub eta2: f64,
}

impl ForceTerm for SphViscosity {
    fn name(&self) -> &'static str {
        "sph_viscosity"
    }
    fn needs(&self) -> Needs {
        Needs {
            fluid_fluid: true,
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let f = &ctx.state.fluid;
        let (x, v, m, rho, h) = (&f.x, &f.v_pred, &f.m, &f.rho, &f.h);
        let k = ctx.kernel;
        let ff = &ctx.nb.ff;
        let two_mu = 2.0 * self.mu;
        let eta2 = self.eta2;
        let uniform = ctx.uniform_inv_h;
        gather(&mut out.fluid, |i| {
            let mut acc = DVec3::ZERO;
            for &j in ff.of(i) {
                let j = j as usize;
                let d = x[i] - x[j];
                let r2 = d.length_squared();
                let inv_h = uniform.unwrap_or_else(|| 2.0 / (h[i] + h[j]));
                // x_ij . grad W = r^2 (1/r) dW/dr (zero beyond the support); eta^2 = c h_ij^2
                let xdw = r2 * k.dw_over_r(r2.sqrt(), inv_h);
                acc += (m[j] / rho[j] * xdw / (r2 + eta2 / (inv_h * inv_h))) * (v[i] - v[j]);
            }
            (m[i] * two_mu / rho[i]) * acc
        });
    }
}
