//! The part of a `System` that changes as it runs, and nothing else: what a resumed run needs
//! so that its next step reads the same bits an uninterrupted run's would. The rest (topology,
//! force terms, kernel, EOS, dt, h_0, the constants of the flux and the hoop force) is built
//! again from the run's parameters, as the first attempt built it.
//!
//! Saved: time and step; every particle array the step or a measurement reads (positions,
//! velocities, predicted velocities, accelerations, masses, densities, pressures, h, rho_0,
//! vol0, the kernel-gradient correction); the per-cell flux, pressure and wall area of the last
//! evaluation; X/X0 of the contraction; the h update in force (it switches on at the fresh
//! state); 1/h if uniform; and what the neighbour lists were built from (they are rebuilt from
//! it: the same rows, the same next rebuild). Left out: scratch recomputed before it is read
//! (forces, the packed position-mass array, the triangle areas) and the profile.

use super::codec::{Dec, Enc, Res};
use crate::model::params::{HUpdate, ParamValue};
use crate::model::system::{CellFlux, System};
use crate::model::verlet::References;
use glam::{DMat3, DVec3};

/// A System's changing state as read from a checkpoint, checked against the System it is put
/// into before any of it is ([`Snapshot::apply`]).
#[derive(Clone, Debug)]
pub struct Snapshot {
    t: f64,
    step: u64,
    wall: [Vec<DVec3>; 4],
    fluid_vec: [Vec<DVec3>; 4],
    fluid: [Vec<f64>; 7],
    grad_corr: Vec<DMat3>,
    x_over_x0: f64,
    h_update: HUpdate,
    uniform_inv_h: Option<f64>,
    flux: Vec<CellFlux>,
    mean_pressure: Vec<f64>,
    wall_area: Vec<f64>,
    refs: References,
}

pub fn encode(e: &mut Enc, sys: &System) {
    let s = &sys.state;
    let (w, f) = (&s.wall, &s.fluid);
    e.f64(s.t);
    e.u64(s.step);
    for v in [&w.x, &w.v, &w.v_pred, &w.a] {
        e.vec3s(v);
    }
    for v in [&f.x, &f.v, &f.v_pred, &f.a] {
        e.vec3s(v);
    }
    for v in [&f.m, &f.rho, &f.p, &f.p_rho2, &f.h, &f.rho0, &f.vol0] {
        e.f64s(v);
    }
    e.mat3s(&f.grad_corr);
    e.f64(sys.x_over_x0);
    e.str(&sys.h_update.show());
    e.opt(sys.uniform_inv_h, Enc::f64);
    e.seq(&sys.flux, flux);
    e.f64s(&sys.mean_pressure);
    e.f64s(&sys.wall_area);
    let (xw, xf) = sys.nb.reference_positions();
    e.vec3s(xw);
    e.vec3s(xf);
    e.f64s(sys.nb.reference_h());
    e.u64(sys.nb.rebuilds);
}

fn flux(e: &mut Enc, f: &CellFlux) {
    // every field named, so a new one does not compile until it is saved here too
    let CellFlux {
        on,
        permeability,
        osmotic,
        rho0,
        transferred,
        drain_to,
        drain_drive,
        last_rate,
        sign_flips,
    } = f;
    e.bool(*on);
    for x in [permeability, osmotic, rho0, transferred] {
        e.f64(*x);
    }
    e.opt(*drain_to, Enc::f64);
    e.f64(*drain_drive);
    e.f64(*last_rate);
    e.u64(*sign_flips);
}

fn read_flux(d: &mut Dec) -> Res<CellFlux> {
    Ok(CellFlux {
        on: d.bool()?,
        permeability: d.f64()?,
        osmotic: d.f64()?,
        rho0: d.f64()?,
        transferred: d.f64()?,
        drain_to: d.opt(Dec::f64)?,
        drain_drive: d.f64()?,
        last_rate: d.f64()?,
        sign_flips: d.u64()?,
    })
}

pub fn decode(d: &mut Dec) -> Res<Snapshot> {
    let t = d.f64()?;
    let step = d.u64()?;
    let mut vecs =
        || -> Res<[Vec<DVec3>; 4]> { Ok([d.vec3s()?, d.vec3s()?, d.vec3s()?, d.vec3s()?]) };
    let wall = vecs()?;
    let fluid_vec = vecs()?;
    let mut fluid: [Vec<f64>; 7] = Default::default();
    for v in &mut fluid {
        *v = d.f64s()?;
    }
    let grad_corr = d.mat3s()?;
    let x_over_x0 = d.f64()?;
    let name = d.str()?;
    let h_update = HUpdate::parse_value(&name)?;
    Ok(Snapshot {
        t,
        step,
        wall,
        fluid_vec,
        fluid,
        grad_corr,
        x_over_x0,
        h_update,
        uniform_inv_h: d.opt(Dec::f64)?,
        flux: d.seq(read_flux)?,
        mean_pressure: d.f64s()?,
        wall_area: d.f64s()?,
        refs: References {
            x_wall: d.vec3s()?,
            x_fluid: d.vec3s()?,
            h: d.f64s()?,
            rebuilds: d.u64()?,
        },
    })
}

impl Snapshot {
    /// Simulated time and step at the checkpoint.
    pub fn time(&self) -> (f64, u64) {
        (self.t, self.step)
    }

    /// Puts the snapshot into `sys`, a System built from the run's parameters; refused, with
    /// `sys` untouched, when a count does not match it (a checkpoint of another scene).
    pub fn apply(self, sys: &mut System) -> Res<()> {
        let (nw, nf, nc) = (
            sys.state.n_wall(),
            sys.state.n_fluid(),
            sys.state.cells.len(),
        );
        let refs_built = self.refs.rebuilds > 0;
        let fits = self.wall.iter().all(|v| v.len() == nw)
            && self.fluid_vec.iter().all(|v| v.len() == nf)
            && self.fluid.iter().all(|v| v.len() == nf)
            && (self.grad_corr.is_empty() || self.grad_corr.len() == nf)
            && self.flux.len() == sys.flux.len()
            && self.mean_pressure.len() == sys.mean_pressure.len()
            && self.wall_area.len() == sys.wall_area.len()
            && (!refs_built
                || (self.refs.x_wall.len() == nw
                    && self.refs.x_fluid.len() == nf
                    && self.refs.h.len() == nf));
        if !fits {
            return Err(format!(
                "it does not fit the scene ({nw} wall, {nf} fluid particles, {nc} cells)"
            ));
        }
        let s = &mut sys.state;
        s.t = self.t;
        s.step = self.step;
        let [x, v, v_pred, a] = self.wall;
        (s.wall.x, s.wall.v, s.wall.v_pred, s.wall.a) = (x, v, v_pred, a);
        let f = &mut s.fluid;
        let [x, v, v_pred, a] = self.fluid_vec;
        (f.x, f.v, f.v_pred, f.a) = (x, v, v_pred, a);
        let [m, rho, p, p_rho2, h, rho0, vol0] = self.fluid;
        (f.m, f.rho, f.p, f.p_rho2, f.h, f.rho0, f.vol0) = (m, rho, p, p_rho2, h, rho0, vol0);
        f.grad_corr = self.grad_corr;
        sys.x_over_x0 = self.x_over_x0;
        sys.h_update = self.h_update;
        sys.uniform_inv_h = self.uniform_inv_h;
        sys.flux = self.flux;
        sys.mean_pressure = self.mean_pressure;
        sys.wall_area = self.wall_area;
        sys.nb
            .rebuild_from(&sys.state, self.refs, crate::model::kernel::Kernel::SUPPORT);
        Ok(())
    }
}
