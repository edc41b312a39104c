//! Kick-drift-kick leapfrog (docs/model.md 2.14), one step of dt for wall and fluid alike:
//!
//!   v^{n+1/2} = v^n + dt/2 a^n;   x^{n+1} = x^n + dt v^{n+1/2}
//!   mass transfer, smoothing-length update, neighbour-list check
//!   forces at x^{n+1} with v* = v^{n+1/2} + dt/2 a^n in the velocity-dependent terms
//!   v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}   (in the pass that computes a^{n+1})
//!
//! With `damping-integration = pairwise_exact` the wall damping is not in a^n: the wall's
//! v^{n+1/2} is damped exactly over dt (damping_split.rs) after its kick and before its drift.

use crate::model::mass_transfer;
use crate::model::parallel::{self, MaxNonNegative};
use crate::model::smoothing;
use crate::model::state::{CellRange, FluidState};
use crate::model::system::{CellFlux, System};
use crate::model::verlet::{Displacement, nan_max};
use glam::DVec3;

impl System {
    pub fn step(&mut self) {
        let _stepping = crate::model::parallel::keep_warm();
        let dt = self.dt;
        let half = 0.5 * dt;
        if let Some(p) = &mut self.profile {
            p.start();
        }
        let s = &mut self.state;
        let (w, f) = (&mut s.wall, &mut s.fluid);
        let (bonds, damping, fixed) = (&self.topo.bonds, &self.damping_split, self.wall_fixed);
        // each drift also measures how far its particles are from where the neighbour lists
        // were built, so the lists' stale check needs no pass of its own
        let (wall_ref, fluid_ref) = self.nb.reference_positions();
        let wall = || match (fixed, damping) {
            (true, _) => Some(0.0),
            (false, Some(damping)) => {
                for (v, a) in w.v.iter_mut().zip(&w.a) {
                    *v += half * *a;
                }
                damping.apply(bonds, &w.x, &mut w.v, w.mass, dt);
                let measure = wall_ref.len() == w.x.len();
                let mut d2 = 0.0;
                for (k, (x, (vp, (v, a)))) in
                    w.x.iter_mut()
                        .zip(w.v_pred.iter_mut().zip(w.v.iter().zip(&w.a)))
                        .enumerate()
                {
                    *x += dt * *v;
                    *vp = *v + half * *a;
                    if measure {
                        d2 = nan_max(d2, (*x - wall_ref[k]).length_squared());
                    }
                }
                measure.then(|| d2.sqrt())
            }
            (false, None) => kick_drift(&mut w.x, &mut w.v, &mut w.v_pred, &w.a, dt, wall_ref),
        };
        // wall and fluid side by side: one fork-join instead of two in a row. The mass transfer
        // (serial sums over each cell's fluid) rides on the fluid side, in the shadow of the
        // wall's serial damping sweep, instead of as a serial stretch after the join.
        let (flux, cells) = (&mut self.flux, &s.cells);
        let (wall_area, mean_pressure) = (&self.wall_area, &self.mean_pressure);
        let (d_wall, d_fluid) = rayon::join(wall, || {
            let d = kick_drift(&mut f.x, &mut f.v, &mut f.v_pred, &f.a, dt, fluid_ref);
            transfer_mass(flux, f, cells, wall_area, mean_pressure, dt);
            d
        });
        let moved = d_wall
            .zip(d_fluid)
            .map(|(wall, fluid)| Displacement { wall, fluid });
        self.mark("kick, drift, mass transfer");
        let s = &mut self.state;
        smoothing::update(&mut s.fluid, &s.cells, self.h0, self.h_update);
        self.mark("smoothing length");
        // the last kick v += dt/2 a rides in the pass that computes a
        self.evaluate_then_kick(Some(half), moved);
        let s = &mut self.state;
        s.t += dt;
        s.step += 1;
    }
}

/// Water across each cell's wall over dt (docs/model.md 2.11): protocol A's drain while it lasts,
/// else the osmotic law, spread uniformly over the cell's fluid particles.
fn transfer_mass(
    flux: &mut [CellFlux],
    f: &mut FluidState,
    cells: &[CellRange],
    wall_area: &[f64],
    mean_pressure: &[f64],
    dt: f64,
) {
    let mass = |f: &FluidState, c: usize| f.mass_of(cells[c].fluid.clone());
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

/// v += dt/2 a; x += dt v; v_pred = v + dt/2 a. Returns max |x - x_ref| [m] when `x_ref` holds
/// a reference position for every particle (NaN if some position is not finite), else None.
fn kick_drift(
    x: &mut [DVec3],
    v: &mut [DVec3],
    v_pred: &mut [DVec3],
    a: &[DVec3],
    dt: f64,
    x_ref: &[DVec3],
) -> Option<f64> {
    let half = 0.5 * dt;
    let step = |x: &mut DVec3, v: &mut DVec3, vp: &mut DVec3, a: &DVec3| {
        *v += half * *a;
        *x += dt * *v;
        *vp = *v + half * *a;
    };
    let measure = x_ref.len() == x.len();
    let d2 = MaxNonNegative::new();
    parallel::chunks_mut3(x, v, v_pred, |s, x, v, vp| {
        let mut m = 0.0;
        for (k, (x, (v, vp))) in x.iter_mut().zip(v.iter_mut().zip(vp)).enumerate() {
            step(x, v, vp, &a[s + k]);
            if measure {
                m = nan_max(m, (*x - x_ref[s + k]).length_squared());
            }
        }
        d2.fold(m);
    });
    measure.then(|| d2.get().sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::verlet::max_displacement;

    #[test]
    fn the_drift_measures_the_displacement_from_the_reference_exactly() {
        let n = 3000;
        let p = |i: usize, s: f64| DVec3::new((i as f64 * s).sin(), (i as f64 * 0.7).cos(), 0.1);
        let x_ref: Vec<DVec3> = (0..n).map(|i| p(i, 1.3)).collect();
        let mut x: Vec<DVec3> = x_ref.iter().map(|r| *r + 1e-3 * p(7, 0.1)).collect();
        let mut v: Vec<DVec3> = (0..n).map(|i| p(i, 2.9)).collect();
        let a: Vec<DVec3> = (0..n).map(|i| p(i, 0.37) * 50.0).collect();
        let mut vp = vec![DVec3::ZERO; n];
        let (x0, v0) = (x.clone(), v.clone());
        let dt = 1e-3;
        let d = kick_drift(&mut x, &mut v, &mut vp, &a, dt, &x_ref);
        // the leapfrog update itself
        for i in 0..n {
            let vh = v0[i] + 0.5 * dt * a[i];
            assert_eq!(v[i], vh);
            assert_eq!(x[i], x0[i] + dt * vh);
            assert_eq!(vp[i], vh + 0.5 * dt * a[i]);
        }
        // the same bits as the stale check's own pass
        assert_eq!(d, Some(max_displacement(&x, &x_ref)));
        assert!(d.unwrap() > 0.0);
        // no reference (before the first list build): the update still runs, nothing measured
        let (mut x2, mut v2) = (x0.clone(), v0.clone());
        assert_eq!(kick_drift(&mut x2, &mut v2, &mut vp, &a, dt, &[]), None);
        assert_eq!(x2, x);
        // a non-finite position is reported, not dropped by the maximum
        let mut x3 = x0.clone();
        x3[1234].z = f64::NAN;
        let d = kick_drift(&mut x3, &mut v0.clone(), &mut vp, &a, dt, &x_ref);
        assert!(d.unwrap().is_nan());
    }
}
