//! Kick-drift-kick leapfrog (physics.md 2.14), one step of dt for wall and fluid alike:
//!
//!   v^{n+1/2} = v^n + dt/2 a^n;   x^{n+1} = x^n + dt v^{n+1/2}
//!   mass transfer, smoothing-length update, neighbour-list check
//!   forces at x^{n+1} with v* = v^{n+1/2} + dt/2 a^n in the velocity-dependent terms
//!   v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}   (in the pass that computes a^{n+1})
//!
//! With `damping-integration = pairwise_exact` the wall damping is not in a^n: the wall's
//! v^{n+1/2} is damped exactly over dt (damping_split.rs) after its kick and before its drift.

use crate::model::mass_transfer;
use crate::model::smoothing;
use crate::model::state::{CellRange, FluidState};
use crate::model::system::{CellFlux, System};
use rayon::prelude::*;

impl System {
    pub fn step(&mut self) {
        crate::model::parallel::keep_warm();
        let dt = self.dt;
        let half = 0.5 * dt;
        if let Some(p) = &mut self.profile {
            p.start();
        }
        let s = &mut self.state;
        let (w, f) = (&mut s.wall, &mut s.fluid);
        let (bonds, damping, fixed) = (&self.topo.bonds, &self.damping_split, self.wall_fixed);
        let wall = || match (fixed, damping) {
            (true, _) => {}
            (false, Some(damping)) => {
                for (v, a) in w.v.iter_mut().zip(&w.a) {
                    *v += half * *a;
                }
                damping.apply(bonds, &w.x, &mut w.v, w.mass, dt);
                for ((x, v), (vp, a)) in w.x.iter_mut().zip(&w.v).zip(w.v_pred.iter_mut().zip(&w.a))
                {
                    *x += dt * *v;
                    *vp = *v + half * *a;
                }
            }
            (false, None) => kick_drift(&mut w.x, &mut w.v, &mut w.v_pred, &w.a, dt),
        };
        // wall and fluid side by side: one fork-join instead of two in a row. The mass transfer
        // (serial sums over each cell's fluid) rides on the fluid side, in the shadow of the
        // wall's serial damping sweep, instead of as a serial stretch after the join.
        let (flux, cells) = (&mut self.flux, &s.cells);
        let (wall_area, mean_pressure) = (&self.wall_area, &self.mean_pressure);
        rayon::join(wall, || {
            kick_drift(&mut f.x, &mut f.v, &mut f.v_pred, &f.a, dt);
            transfer_mass(flux, f, cells, wall_area, mean_pressure, dt);
        });
        self.mark("kick, drift, mass transfer");
        let s = &mut self.state;
        smoothing::update(&mut s.fluid, &s.cells, self.h0, self.h_update);
        self.mark("smoothing length");
        // the last kick v += dt/2 a rides in the pass that computes a
        self.evaluate_then_kick(Some(half));
        let s = &mut self.state;
        s.t += dt;
        s.step += 1;
    }
}

/// Water across each cell's wall over dt (physics.md 2.11): protocol A's drain while it lasts,
/// else the osmotic law, spread uniformly over the cell's fluid particles.
fn transfer_mass(
    flux: &mut [CellFlux],
    f: &mut FluidState,
    cells: &[CellRange],
    wall_area: &[f64],
    mean_pressure: &[f64],
    dt: f64,
) {
    // the cell's fluid mass, summed as State::fluid_mass sums it
    let mass = |f: &FluidState, c: usize| -> f64 { f.m[cells[c].fluid.clone()].iter().sum() };
    for (c, flux) in flux.iter_mut().enumerate() {
        if let Some(target) = flux.drain_to {
            let before = mass(f, c);
            let rate = -flux.rho0 * flux.permeability * wall_area[c] * flux.drain_drive;
            // the last step takes exactly what is left, so the state's X/X0 is exact
            let dm = (rate * dt).max(target - before).min(0.0);
            mass_transfer::distribute(f, cells[c].fluid.clone(), dm);
            flux.transferred += mass(f, c) - before;
            if before + dm <= target {
                flux.drain_to = None;
            }
        } else if flux.on && flux.permeability > 0.0 {
            let rate = mass_transfer::mass_rate(
                flux.rho0,
                flux.permeability,
                wall_area[c],
                flux.osmotic,
                mean_pressure[c],
            );
            let before = mass(f, c);
            mass_transfer::distribute(f, cells[c].fluid.clone(), rate * dt);
            flux.transferred += mass(f, c) - before;
            flux.sign_flips = if rate * flux.last_rate < 0.0 {
                flux.sign_flips + 1
            } else {
                0
            };
            flux.last_rate = rate;
        }
    }
}

/// v += dt/2 a; x += dt v; v_pred = v + dt/2 a.
fn kick_drift(
    x: &mut [glam::DVec3],
    v: &mut [glam::DVec3],
    v_pred: &mut [glam::DVec3],
    a: &[glam::DVec3],
    dt: f64,
) {
    let half = 0.5 * dt;
    x.par_iter_mut()
        .zip(v.par_iter_mut())
        .zip(v_pred.par_iter_mut())
        .zip(a.par_iter())
        .with_min_len(512)
        .for_each(|(((x, v), vp), a)| {
            *v += half * *a;
            *x += dt * *v;
            *vp = *v + half * *a;
        });
}
