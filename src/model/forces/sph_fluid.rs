//! The SPH pressure (sph_pressure.rs) and Morris viscosity (sph_viscosity.rs) forces evaluated
//! in one pass over the fluid-fluid pairs (seed eq. 1, F^p + F^v; docs/model.md 2.4):
//!
//!   F_i = - m_i sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij
//!         + m_i sum_j m_j (mu_i + mu_j)/(rho_i rho_j) (x_ij . grad_i W_ij)/(r_ij^2 + eta^2) v_ij
//!
//! Both need the same r_ij and (1/r) dW/dr per pair, and a pair's neighbour data is loaded once
//! instead of twice, so a scene with both terms on uses this one. The two single-term files stay
//! the reference: a test holds this pass equal to their sum. Units as there: N.
//!
//! The pass first copies what it reads of each neighbour into one 64-byte record
//! ([`NeighbourRecord`]) and m_j/rho_j into a scratch array, so a neighbour costs one cache line
//! and one division less; each term is the same floating-point expression, so the bits are
//! those of reading the state's arrays.
//!
//! With `kernel-gradient = renormalised` the pressure part uses (L_i + L_j)/2 grad_i W_ij
//! (sph::gradient_correction); the viscosity keeps the plain kernel (its Morris form is a
//! Laplacian estimate, not a gradient).

use super::{Ctx, ForceTerm, Forces, Needs, gather, scratch_prefix};
use crate::model::kernel::Kernel;
use crate::model::params::KernelKind;
use glam::DVec3;

pub struct SphPressureViscosity {
    /// Dynamic viscosity mu [Pa s] (uniform).
    pub mu: f64,
    /// eta^2 / h_ij^2.
    pub eta2: f64,
}

impl SphPressureViscosity {
    /// The pass with the kernel known at compile time (so its `match` folds away).
    #[inline(always)]
    fn pass<const CORR: bool>(&self, ctx: &Ctx, out: &mut Forces, k: Kernel) {
        let f = &ctx.state.fluid;
        let (m, rho, h) = (&f.m, &f.rho, &f.h);
        let corr = &f.grad_corr;
        let ff = &ctx.nb.ff;
        let (two_mu, eta2) = (2.0 * self.mu, self.eta2);
        let uniform = ctx.uniform_inv_h;
        // each neighbour's position, mass, velocity and P/rho^2 in one cache line, and m/rho
        // apart: one division a particle instead of one a pair, the same quotient
        let mut rec = std::mem::take(&mut out.neighbour_records);
        let mut m_rho_buf = std::mem::take(&mut out.scratch_scalar);
        let (x, v, pr) = (&f.x, &f.v_pred, &f.p_rho2);
        rec.resize(x.len(), NeighbourRecord::default());
        let m_rho = scratch_prefix(&mut m_rho_buf, x.len(), 0.0);
        crate::model::parallel::for_each_mut2(&mut rec, m_rho, |i, r, mr| {
            *r = NeighbourRecord {
                x: x[i],
                m: m[i],
                v: v[i],
                p_rho2: pr[i],
            };
            *mr = m[i] / rho[i];
        });
        gather(&mut out.fluid, |i| {
            let NeighbourRecord {
                x: xi,
                v: vi,
                p_rho2: pri,
                ..
            } = rec[i];
            let hi = h[i];
            let (mut acc_p, mut acc_v) = (DVec3::ZERO, DVec3::ZERO);
            for &j in ff.of(i) {
                let j = j as usize;
                let q = &rec[j];
                let d = xi - q.x;
                let r2 = d.length_squared();
                let inv_h = uniform.unwrap_or_else(|| 2.0 / (hi + h[j]));
                // zero beyond the support; (1/r) dW/dr is finite at r = 0
                let g = k.dw_over_r(r2.sqrt(), inv_h);
                let dp = if CORR {
                    0.5 * (corr[i] * d + corr[j] * d)
                } else {
                    d
                };
                acc_p -= (q.m * (pri + q.p_rho2) * g) * dp;
                let xdw = r2 * g;
                acc_v += (m_rho[j] * xdw / (r2 + eta2 / (inv_h * inv_h))) * (vi - q.v);
            }
            m[i] * (acc_p + (two_mu / rho[i]) * acc_v)
        });
        out.neighbour_records = rec;
        out.scratch_scalar = m_rho_buf;
    }
}

/// A fluid particle's position [m], mass [kg], predicted velocity [m/s] and P/rho^2
/// [Pa m^6/kg^2] in one 64-byte cache line: what the pass reads of each neighbour but m/rho.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub struct NeighbourRecord {
    pub x: DVec3,
    pub m: f64,
    pub v: DVec3,
    pub p_rho2: f64,
}

impl ForceTerm for SphPressureViscosity {
    fn name(&self) -> &'static str {
        "sph_pressure_viscosity"
    }
    fn needs(&self) -> Needs {
        Needs {
            fluid_fluid: true,
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let corr = !ctx.state.fluid.grad_corr.is_empty();
        let (cubic, wendland) = (
            Kernel::new(KernelKind::CubicSpline),
            Kernel::new(KernelKind::Wendland),
        );
        match (ctx.kernel.kind, corr) {
            (KernelKind::CubicSpline, false) => self.pass::<false>(ctx, out, cubic),
            (KernelKind::CubicSpline, true) => self.pass::<true>(ctx, out, cubic),
            (KernelKind::Wendland, false) => self.pass::<false>(ctx, out, wendland),
            (KernelKind::Wendland, true) => self.pass::<true>(ctx, out, wendland),
        }
    }
}
