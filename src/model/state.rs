//! Particle state as structure-of-arrays: wall (CG) particles and fluid (SPH) particles, each
//! with the cell they belong to. Positions, velocities and accelerations are glam `DVec3`.

use glam::DVec3;
use std::ops::Range;

/// Wall particles of every cell.
#[derive(Clone, Debug, Default)]
pub struct WallState {
    pub x: Vec<DVec3>,
    pub v: Vec<DVec3>,
    /// Velocity predicted at the force evaluation, v^{n+1/2} + dt/2 a^n (docs/model.md 2.14).
    pub v_pred: Vec<DVec3>,
    pub a: Vec<DVec3>,
    /// Mass of one wall particle (uniform: M_wall / N_w) [kg].
    pub mass: f64,
    pub cell: Vec<u32>,
}

/// Fluid particles of every cell.
#[derive(Clone, Debug, Default)]
pub struct FluidState {
    pub x: Vec<DVec3>,
    pub v: Vec<DVec3>,
    pub v_pred: Vec<DVec3>,
    pub a: Vec<DVec3>,
    /// Particle mass [kg]; changes with mass transfer.
    pub m: Vec<f64>,
    /// Summation density [kg/m^3].
    pub rho: Vec<f64>,
    /// EOS pressure [Pa].
    pub p: Vec<f64>,
    /// P / rho^2, the per-particle factor of the pressure force [Pa m^6/kg^2].
    pub p_rho2: Vec<f64>,
    /// Smoothing length [m].
    pub h: Vec<f64>,
    /// EOS reference density of each particle [kg/m^3].
    pub rho0: Vec<f64>,
    /// Particle volume m/rho when h was h_0, for the h update [m^3].
    pub vol0: Vec<f64>,
    /// Renormalisation matrix L_i of the kernel gradient (`kernel-gradient = renormalised`;
    /// empty with the standard gradient) [-].
    pub grad_corr: Vec<glam::DMat3>,
    pub cell: Vec<u32>,
    /// Scratch: position and mass packed per particle, refreshed by the density-and-pressure
    /// pass (one cache line read per neighbour where two arrays would take two).
    pub xm: Vec<PositionMass>,
}

/// A fluid particle's position [m] and mass [kg] in one 32-byte record.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub struct PositionMass {
    pub x: DVec3,
    pub m: f64,
}

/// Index ranges of one cell's particles.
#[derive(Clone, Debug)]
pub struct CellRange {
    pub wall: Range<usize>,
    pub fluid: Range<usize>,
}

#[derive(Clone, Debug, Default)]
pub struct State {
    /// Simulated time [s].
    pub t: f64,
    pub step: u64,
    pub wall: WallState,
    pub fluid: FluidState,
    pub cells: Vec<CellRange>,
}

impl State {
    pub fn n_wall(&self) -> usize {
        self.wall.x.len()
    }
    pub fn n_fluid(&self) -> usize {
        self.fluid.x.len()
    }

    /// Total kinetic energy [J].
    pub fn kinetic_energy(&self) -> f64 {
        let w: f64 = self.wall.v.iter().map(|v| v.length_squared()).sum::<f64>() * self.wall.mass;
        let f: f64 = self
            .fluid
            .v
            .iter()
            .zip(&self.fluid.m)
            .map(|(v, m)| m * v.length_squared())
            .sum();
        0.5 * (w + f)
    }

    /// Fluid mass of one cell [kg].
    pub fn fluid_mass(&self, cell: usize) -> f64 {
        self.fluid.mass_of(self.cells[cell].fluid.clone())
    }
}

impl FluidState {
    /// Total mass of the particles in `range` [kg], summed in index order.
    pub fn mass_of(&self, range: Range<usize>) -> f64 {
        self.m[range].iter().sum()
    }
}

impl WallState {
    /// Wall particles at rest at `x`, each of mass `mass` [kg], `cell[k]` the cell of particle k.
    pub fn at_rest(x: Vec<DVec3>, mass: f64, cell: Vec<u32>) -> WallState {
        let n = x.len();
        WallState {
            x,
            v: vec![DVec3::ZERO; n],
            v_pred: vec![DVec3::ZERO; n],
            a: vec![DVec3::ZERO; n],
            mass,
            cell,
        }
    }
}

impl FluidState {
    /// Fluid particles at rest at `x`, each of mass `m` [kg] and smoothing length `h` [m], at
    /// density `rho` [kg/m^3] (also their EOS reference density, so P = 0 until the first
    /// density pass), `cell[i]` the cell of particle i.
    pub fn at_rest(x: Vec<DVec3>, m: f64, rho: f64, h: f64, cell: Vec<u32>) -> FluidState {
        let n = x.len();
        FluidState {
            x,
            v: vec![DVec3::ZERO; n],
            v_pred: vec![DVec3::ZERO; n],
            a: vec![DVec3::ZERO; n],
            m: vec![m; n],
            rho: vec![rho; n],
            p: vec![0.0; n],
            p_rho2: vec![0.0; n],
            h: vec![h; n],
            rho0: vec![rho; n],
            vol0: vec![m / rho; n],
            grad_corr: Vec::new(),
            xm: Vec::new(),
            cell,
        }
    }
}

impl State {
    /// The state at t = 0 of these particles, in these cells.
    pub fn at_start(wall: WallState, fluid: FluidState, cells: Vec<CellRange>) -> State {
        State {
            t: 0.0,
            step: 0,
            wall,
            fluid,
            cells,
        }
    }
}
