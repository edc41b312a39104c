//! SPH density and equation of state (docs/model.md 2.2, 2.3).
//!
//!   rho_i = sum_j m_j W(r_ij, h_ij)   over fluid of the same cell, j = i included   [kg/m^3]
//!   P_i   = K (rho_i / rho_0,i - 1)                                                  [Pa]
//!   (or the Tait form of [`Eos::Tait`] in the dam-break benchmark)
//!
//! Summation density (not continuity) because particle masses change with mass transfer.

use crate::model::kernel::Kernel;
use crate::model::parallel;
use crate::model::params::KernelKind;
use crate::model::state::{FluidState, PositionMass};
use crate::model::verlet::Neighbourhood;
use glam::{DMat3, DVec3};

/// Summation density of every fluid particle.
pub fn density(f: &FluidState, nb: &Neighbourhood, kernel: Kernel) -> Vec<f64> {
    let mut rho = vec![0.0; f.x.len()];
    density_into(f, nb, kernel, &mut rho);
    rho
}

pub fn density_into(f: &FluidState, nb: &Neighbourhood, kernel: Kernel, rho: &mut [f64]) {
    let uniform = uniform_inv_h(&f.h);
    // the kernel known at compile time, so its `match` folds out of the pair loop
    match kernel.kind {
        KernelKind::CubicSpline => {
            density_pass(f, nb, Kernel::new(KernelKind::CubicSpline), uniform, rho)
        }
        KernelKind::Wendland => {
            density_pass(f, nb, Kernel::new(KernelKind::Wendland), uniform, rho)
        }
    }
}

#[inline(always)]
fn density_pass(
    f: &FluidState,
    nb: &Neighbourhood,
    kernel: Kernel,
    uniform: Option<f64>,
    rho: &mut [f64],
) {
    let (x, m, h) = (&f.x, &f.m, &f.h);
    let at = |j: usize| (x[j], m[j]);
    parallel::for_each_mut(rho, |i, out| {
        *out = density_of(i, at, h, nb, kernel, uniform)
    });
}

/// rho_i = sum_j m_j W(r_ij, h_ij) over i's neighbours and i itself, in list order; `at(j)` is
/// particle j's position and mass (from two arrays, or from one packed record).
#[inline(always)]
fn density_of(
    i: usize,
    at: impl Fn(usize) -> (DVec3, f64),
    h: &[f64],
    nb: &Neighbourhood,
    kernel: Kernel,
    uniform: Option<f64>,
) -> f64 {
    let ((xi, mi), hi) = (at(i), h[i]);
    let mut s = mi * kernel.w(0.0, hi);
    for &j in nb.ff.of(i) {
        let j = j as usize;
        let inv_h = uniform.unwrap_or_else(|| 2.0 / (hi + h[j]));
        let (xj, mj) = at(j);
        // zero beyond the support: no branch needed
        s += mj * kernel.w_inv((xi - xj).length(), inv_h);
    }
    s
}

/// Density, pressure and P/rho^2 of every particle in one parallel pass (what `evaluate`
/// uses: one region instead of two, the per-particle values written while hot). Equal to
/// [`density_into`] followed by [`pressure_into`].
pub fn density_and_pressure(
    f: &mut FluidState,
    nb: &Neighbourhood,
    kernel: Kernel,
    uniform: Option<f64>,
    eos: Eos,
) {
    match kernel.kind {
        KernelKind::CubicSpline => {
            density_pressure_pass(f, nb, Kernel::new(KernelKind::CubicSpline), uniform, eos)
        }
        KernelKind::Wendland => {
            density_pressure_pass(f, nb, Kernel::new(KernelKind::Wendland), uniform, eos)
        }
    }
}

#[inline(always)]
fn density_pressure_pass(
    f: &mut FluidState,
    nb: &Neighbourhood,
    kernel: Kernel,
    uniform: Option<f64>,
    eos: Eos,
) {
    let FluidState {
        x,
        m,
        h,
        rho,
        rho0,
        p,
        p_rho2,
        xm,
        ..
    } = f;
    let (x, m, h, rho0) = (&*x, &*m, &*h, &*rho0);
    p_rho2.resize(rho.len(), 0.0);
    // each neighbour's position and mass read from one packed record
    xm.resize(x.len(), PositionMass::default());
    parallel::for_each_mut(xm, |i, q| *q = PositionMass { x: x[i], m: m[i] });
    let at = |j: usize| {
        let q = &xm[j];
        (q.x, q.m)
    };
    parallel::for_each_mut3(rho, p, p_rho2, |i, out, p, pr2| {
        let s = density_of(i, at, h, nb, kernel, uniform);
        *out = s;
        *p = eos.pressure(s, rho0[i]);
        *pr2 = *p / (s * s);
    });
}

/// The renormalisation matrices of the kernel gradient (Bonet & Lok 1999; docs/model.md 0.8):
///
///   L_i = ( sum_j V_j grad_i W_ij (x_j - x_i)^T )^-1,   V_j = m_j / rho_j   [-]
///
/// over i's fluid neighbours, so that sum_j V_j (f_j - f_i) L_i grad_i W_ij is the exact gradient
/// of any linear field f. Where the sum is near singular (a particle with too few neighbours, or
/// all of them in a plane: det below 1e-3 of the full-neighbourhood value 1) L_i is the identity.
pub fn gradient_correction(
    f: &mut FluidState,
    nb: &Neighbourhood,
    kernel: Kernel,
    uniform: Option<f64>,
) {
    let FluidState {
        x,
        m,
        h,
        rho,
        grad_corr,
        ..
    } = f;
    let (x, m, h, rho) = (&*x, &*m, &*h, &*rho);
    grad_corr.resize(x.len(), DMat3::IDENTITY);
    parallel::for_each_mut(grad_corr, |i, out| {
        let (xi, hi) = (x[i], h[i]);
        let mut mat = DMat3::ZERO;
        for &j in nb.ff.of(i) {
            let j = j as usize;
            let d = xi - x[j];
            let inv_h = uniform.unwrap_or_else(|| 2.0 / (hi + h[j]));
            // grad_i W_ij = g d, and x_j - x_i = -d
            let g = kernel.dw_over_r(d.length(), inv_h);
            let v = m[j] / rho[j];
            mat -= DMat3::from_cols(d * d.x, d * d.y, d * d.z) * (v * g);
        }
        let det = mat.determinant();
        *out = if det.is_finite() && det > 1e-3 {
            mat.inverse()
        } else {
            DMat3::IDENTITY
        };
    });
}

/// 1/h when every particle has the same h (then no pair needs a division for it).
pub fn uniform_inv_h(h: &[f64]) -> Option<f64> {
    let first = *h.first()?;
    h.iter().all(|&x| x == first).then(|| 1.0 / first)
}

/// Equation of state of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Eos {
    /// P = K (rho / rho_0 - 1), K [Pa] (the cell model, docs/model.md 2.3).
    Linear { k: f64 },
    /// max(0, K (rho / rho_0 - 1)): the cell model with no fluid tension (`fluid-tension = clamp`,
    /// docs/model.md 0.6 item 4).
    LinearClamped { k: f64 },
    /// Tait: P = B ((rho / rho_0)^gamma - 1), clamped at P >= 0, B [Pa] (the dam-break benchmark;
    /// the clamp is SPlisHSPlasH's WCSPH, since a summation density is deficient at a free surface).
    Tait { b: f64, gamma: i32 },
}

impl Eos {
    #[inline(always)]
    pub fn pressure(&self, rho: f64, rho0: f64) -> f64 {
        match *self {
            Eos::Linear { k } => k * (rho / rho0 - 1.0),
            Eos::LinearClamped { k } => (k * (rho / rho0 - 1.0)).max(0.0),
            Eos::Tait { b, gamma } => (b * ((rho / rho0).powi(gamma) - 1.0)).max(0.0),
        }
    }
}

/// Pressure and P / rho^2 of every particle from its density.
pub fn pressure_into(f: &mut FluidState, eos: Eos) {
    let FluidState {
        rho,
        rho0,
        p,
        p_rho2,
        ..
    } = f;
    p_rho2.resize(rho.len(), 0.0);
    parallel::for_each_mut2(p, p_rho2, |i, p, pr2| {
        *p = eos.pressure(rho[i], rho0[i]);
        *pr2 = *p / (rho[i] * rho[i]);
    });
}

/// Mass-weighted mean pressure of the fluid particles in `range` [Pa].
pub fn mean_pressure(f: &FluidState, range: std::ops::Range<usize>) -> f64 {
    let (mut pm, mut m) = (0.0, 0.0);
    for i in range {
        pm += f.p[i] * f.m[i];
        m += f.m[i];
    }
    if m > 0.0 { pm / m } else { 0.0 }
}
