//! Smoothing-length update (docs/model.md 2.13, 0.6 item 7), keeping the neighbour count as the
//! particle volume changes:
//!
//!   per_particle: h_i = h_0 ((m_i/rho_i) / vol0_i)^(1/3)
//!   uniform:      h   = h_0 (mean(m/rho) / mean(vol0))^(1/3) per cell
//!
//! vol0_i = m_i/rho_i when h was h_0: at the fresh state (`h-update-start = fresh`, the default) or
//! at the calibration after the relaxation (`relaxation`). `off` keeps h = h_0.

use crate::model::params::HUpdate;
use crate::model::state::{CellRange, FluidState};

/// Takes the particles' current volumes m_i/rho_i as the reference vol0_i (h_i = h_0 there).
pub fn set_reference_volumes(f: &mut FluidState) {
    for i in 0..f.x.len() {
        f.vol0[i] = f.m[i] / f.rho[i];
    }
}

pub fn update(f: &mut FluidState, cells: &[CellRange], h0: f64, mode: HUpdate) {
    match mode {
        HUpdate::Off => {}
        HUpdate::PerParticle => {
            for i in 0..f.x.len() {
                let vol = f.m[i] / f.rho[i];
                f.h[i] = h0 * (vol / f.vol0[i]).cbrt();
            }
        }
        HUpdate::Uniform => {
            for c in cells {
                let r = c.fluid.clone();
                let vol: f64 = r.clone().map(|i| f.m[i] / f.rho[i]).sum();
                let vol0: f64 = f.vol0[r.clone()].iter().sum();
                let h = h0 * (vol / vol0).cbrt();
                f.h[r].fill(h);
            }
        }
    }
}
