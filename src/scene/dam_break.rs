//! The peers' 3-D dam break (`../shared/bench/peers/README.md`), a timing scene: the same work
//! SPlisHSPlasH and PySPH do on it, done by cellsph's own terms, so steps can be timed side by side.
//!
//! - A fluid cube of n^3 particles on a cubic lattice of spacing dx = 1/n m at (i + 1/2) dx in
//!   one corner of a 2 x 1.2 x 1 m tank (y up), rho_0 = 1000 kg/m^3, g = -9.81 m/s^2 in y.
//! - Cubic spline with h = dx (support 2 dx, 26 neighbours in the bulk), summation density,
//!   Tait EOS P = B ((rho/rho_0)^7 - 1), B = rho_0 c_0^2 / 7, c_0 = 10 sqrt(2 g 1 m), clamped at
//!   P >= 0 as SPlisHSPlasH's WCSPH does; Morris viscosity with mu = rho_0 nu, nu = 1e-3 m^2/s
//!   (PySPH's laminar term).
//! - Fixed dt = 0.25 h / (1.1 c_0), kick-drift-kick.
//! - The tank: one layer of fixed boundary particles at (i + 1/2) dx outside the interior (floor
//!   and four side walls, open top), repelling the fluid with the wall-fluid LJ repulsion,
//!   r_0 = dx (zero force at the initial gap), f_0 = 8 rho_0 g (1 m) dx^3, so that f_0 / r_0 is
//!   eight times the hydrostatic load rho_0 g (1 m) dx^2 of a boundary particle under the cube.
//!
//! The particle mass is rho_0 / (lattice sum of W) so the bulk starts at rho_0 exactly (a
//! summation density on a lattice is not rho_0 for m = rho_0 dx^3). Boundary particles do not
//! enter the density, so the fluid next to the walls and the free surface starts under-dense and
//! the clamp holds its pressure at zero. Particles are stored in Morton order.

use crate::model::forces::ForceTerm;
use crate::model::forces::gravity::Gravity;
use crate::model::forces::lj_form::LjForm;
use crate::model::forces::lj_repulsion::LjRepulsion;
use crate::model::forces::sph_fluid::SphPressureViscosity;
use crate::model::kernel::Kernel;
use crate::model::morton;
use crate::model::params::KernelKind;
use crate::model::sph::Eos;
use crate::model::state::{CellRange, FluidState, State, WallState};
use crate::model::system::{FixedWallSystem, System};
use crate::model::verlet::Neighbourhood;
use glam::DVec3;

pub const RHO0: f64 = 1000.0;
pub const G: f64 = 9.81;
/// Tank interior [m] (x, y up, z).
pub const TANK: [f64; 3] = [2.0, 1.2, 1.0];

#[derive(Clone, Debug)]
pub struct DamBreak {
    /// Fluid particles per side of the unit cube.
    pub n: usize,
    /// Verlet skin as a multiple of h.
    pub skin_h: f64,
}

impl DamBreak {
    pub fn new(n: usize) -> DamBreak {
        DamBreak { n, skin_h: 0.1 }
    }

    pub fn sound_speed(&self) -> f64 {
        10.0 * (2.0 * G * 1.0f64).sqrt()
    }
    pub fn dx(&self) -> f64 {
        1.0 / self.n as f64
    }
    pub fn dt(&self) -> f64 {
        0.25 * self.dx() / (1.1 * self.sound_speed())
    }

    /// The fluid lattice, in Morton order.
    pub fn fluid_positions(&self) -> Vec<DVec3> {
        let (n, dx) = (self.n, self.dx());
        let mut x = Vec::with_capacity(n * n * n);
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    x.push(DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * dx);
                }
            }
        }
        let perm = morton::order(&x, 2.0 * dx);
        morton::apply(&x, &perm)
    }

    /// One layer of boundary particles around the tank interior, open top, in Morton order.
    pub fn boundary_positions(&self) -> Vec<DVec3> {
        let dx = self.dx();
        let dims = TANK.map(|l| (l / dx).round() as i64);
        let mut x = Vec::new();
        for i in -1..=dims[0] {
            for j in -1..dims[1] {
                for k in -1..=dims[2] {
                    let inside = i >= 0 && i < dims[0] && j >= 0 && k >= 0 && k < dims[2];
                    if !inside {
                        x.push(DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * dx);
                    }
                }
            }
        }
        let perm = morton::order(&x, 2.0 * dx);
        morton::apply(&x, &perm)
    }

    pub fn build(&self) -> System {
        let (dx, c0) = (self.dx(), self.sound_speed());
        let h = dx;
        let kernel = Kernel::new(KernelKind::CubicSpline);
        // bulk lattice sum of W: the mass that makes a bulk particle's density rho_0
        let mut wsum = 0.0;
        for i in -2i32..=2 {
            for j in -2i32..=2 {
                for k in -2i32..=2 {
                    let r = DVec3::new(i as f64, j as f64, k as f64).length() * dx;
                    wsum += kernel.w(r, h);
                }
            }
        }
        let m = RHO0 / wsum;
        let xf = self.fluid_positions();
        let xw = self.boundary_positions();
        let (nf, nw) = (xf.len(), xw.len());
        let state = State::at_start(
            WallState::at_rest(xw, m, vec![0; nw]),
            FluidState::at_rest(xf, m, RHO0, h, vec![0; nf]),
            vec![CellRange {
                wall: 0..nw,
                fluid: 0..nf,
            }],
        );
        let f0 = 8.0 * RHO0 * G * 1.0 * dx * dx * dx;
        let terms: Vec<Box<dyn ForceTerm>> = vec![
            Box::new(SphPressureViscosity {
                mu: RHO0 * 1e-3,
                eta2: 0.01,
            }),
            Box::new(LjRepulsion {
                form: LjForm {
                    f0,
                    r0: dx,
                    n1: 12,
                    n2: 6,
                },
            }),
            Box::new(Gravity {
                g: DVec3::new(0.0, -G, 0.0),
            }),
        ];
        let mut nb = Neighbourhood::new(true, true, dx, self.skin_h * h);
        nb.walls_fixed = true;
        System::with_fixed_walls(FixedWallSystem {
            state,
            nb,
            terms,
            kernel,
            dt: self.dt(),
            eos: Eos::Tait {
                b: RHO0 * c0 * c0 / 7.0,
                gamma: 7,
            },
            h,
            r0_wall_fluid: dx,
        })
    }
}
