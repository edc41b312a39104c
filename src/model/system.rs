//! A system ready to integrate: particle state, wall topology, neighbour lists, the force terms
//! a scene chose, and the per-cell mass-transfer settings. The integrator (integrator.rs) steps
//! it; protocols (inflation.rs) drive it; measurements read it.

use crate::model::forces::{Ctx, ForceTerm, Forces};
use crate::model::kernel::Kernel;
use crate::model::measure;
use crate::model::parallel;
use crate::model::params::{HUpdate, KernelGradient};
use crate::model::sph;
use crate::model::state::State;
use crate::model::topology::WallTopology;
use crate::model::verlet::{Displacement, Neighbourhood};

/// Mass transfer of one cell (docs/model.md 2.11).
#[derive(Clone, Debug)]
pub struct CellFlux {
    /// Whether water crosses the wall now (off during the relaxation).
    pub on: bool,
    /// L_p [m/(Pa s)].
    pub permeability: f64,
    /// Osmotic pressure pi [Pa].
    pub osmotic: f64,
    /// Reference density of the flux law [kg/m^3] (the calibrated rho_0).
    pub rho0: f64,
    /// Mass that has crossed the wall so far [kg] (bookkeeping: M(t) = M(0) + transferred).
    pub transferred: f64,
    /// Protocol A's drain: water leaves at dM/dt = -rho_0 L_p A Psi_d until the cell's fluid mass
    /// is this [kg] (then the drain ends, exactly at it). Takes the place of the osmotic law.
    pub drain_to: Option<f64>,
    /// The constant drive Psi_d of the drain [Pa].
    pub drain_drive: f64,
    /// The last step's osmotic-law rate dM/dt [kg/s], and for how many steps in a row it has
    /// changed sign: the explicit update past its gain bound (docs/model.md 0.5 item 6) overshoots
    /// every step, while a stable one rings over hundreds of steps at the slowest.
    pub last_rate: f64,
    pub sign_flips: u64,
}

pub struct System {
    pub state: State,
    pub topo: WallTopology,
    pub nb: Neighbourhood,
    pub terms: Vec<Box<dyn ForceTerm>>,
    pub forces: Forces,
    pub kernel: Kernel,
    /// Dryness state that drives the wall contraction.
    pub x_over_x0: f64,
    pub dt: f64,
    pub eos: sph::Eos,
    pub h0: f64,
    pub h_update: HUpdate,
    /// Standard or renormalised kernel gradient in the pressure force.
    pub kernel_gradient: KernelGradient,
    pub flux: Vec<CellFlux>,
    /// Per cell, from the last force evaluation: mass-weighted mean pressure [Pa] and wall area [m^2].
    pub mean_pressure: Vec<f64>,
    pub wall_area: Vec<f64>,
    /// Spring constant k_s [N/m] (for the hoop force).
    pub spring_constant: f64,
    /// beta_wc of the rest-length contraction, 0 when the scene has none (for the hoop force).
    pub rest_length_beta: f64,
    /// Wall-fluid LJ r_0 [m].
    pub r0_wall_fluid: f64,
    /// 1/h while every fluid particle has the same h, refreshed in `evaluate`.
    pub uniform_inv_h: Option<f64>,
    /// Per-phase wall time of the steps, when profiling (`harness bench --profile`).
    pub profile: Option<crate::model::profile::Profile>,
    /// Wall particles held in place (boundary particles of a benchmark tank): not integrated,
    /// and the forces on them are not computed.
    pub wall_fixed: bool,
    /// The wall damping when it is integrated bond by bond between the kick and the drift
    /// (`damping-integration = pairwise_exact`); then it is not among `terms`.
    pub damping_split: Option<crate::model::damping_split::PairwiseExactDamping>,
    /// Scratch: the area of every wall triangle at the last evaluation [m^2].
    pub triangle_area: Vec<f64>,
}

/// What a system of fluid between held boundary particles needs to be built: no wall mechanics,
/// no flux, h fixed at `h` (the dam break's tank, the test blocks of the SPH terms).
pub struct FixedWallSystem {
    pub state: State,
    pub nb: Neighbourhood,
    pub terms: Vec<Box<dyn ForceTerm>>,
    pub kernel: Kernel,
    pub dt: f64,
    pub eos: sph::Eos,
    pub h: f64,
    /// The boundary particles' LJ r_0 [m].
    pub r0_wall_fluid: f64,
}

impl System {
    /// A [`FixedWallSystem`] with its first evaluation done.
    pub fn with_fixed_walls(b: FixedWallSystem) -> System {
        let (nw, nf) = (b.state.wall.x.len(), b.state.fluid.x.len());
        let mut sys = System {
            state: b.state,
            topo: WallTopology {
                cell_triangles: std::iter::once(0..0).collect(),
                ..Default::default()
            },
            nb: b.nb,
            terms: b.terms,
            forces: Forces::zeros(nw, nf),
            kernel: b.kernel,
            x_over_x0: 1.0,
            dt: b.dt,
            eos: b.eos,
            h0: b.h,
            h_update: HUpdate::Off,
            kernel_gradient: KernelGradient::Standard,
            flux: Vec::new(),
            mean_pressure: vec![0.0],
            wall_area: vec![0.0],
            spring_constant: 0.0,
            rest_length_beta: 0.0,
            r0_wall_fluid: b.r0_wall_fluid,
            uniform_inv_h: None,
            wall_fixed: true,
            damping_split: None,
            triangle_area: Vec::new(),
            profile: None,
        };
        sys.evaluate();
        sys
    }

    pub fn ctx(&self) -> Ctx<'_> {
        Ctx {
            state: &self.state,
            topo: &self.topo,
            nb: &self.nb,
            kernel: self.kernel,
            x_over_x0: self.x_over_x0,
            uniform_inv_h: self.uniform_inv_h,
            wall_forces: !self.wall_fixed,
        }
    }

    /// Charges the time since the last mark to `phase` when profiling.
    #[inline]
    pub fn mark(&mut self, phase: &'static str) {
        if let Some(p) = &mut self.profile {
            p.mark(phase);
        }
    }

    /// Density, pressure, all forces and the accelerations at the current positions (using the
    /// predicted velocities already in `v_pred`).
    pub fn evaluate(&mut self) {
        self.evaluate_then_kick(None, None);
    }

    /// [`Self::evaluate`], and with `Some(dt/2)` the step's last kick v += dt/2 a in the same
    /// pass as the accelerations (one pass over the particles instead of two). `moved`: the
    /// displacements since the last list build, if the drift measured them.
    pub(crate) fn evaluate_then_kick(&mut self, kick: Option<f64>, moved: Option<Displacement>) {
        // with the h update off, h never changes after the scene is built
        let h_fixed = self.h_update == HUpdate::Off;
        let rebuilt = self
            .nb
            .update_moved(&self.state, Kernel::SUPPORT, moved, h_fixed);
        self.mark(if rebuilt {
            "neighbour rebuilds"
        } else {
            "neighbour list check"
        });
        // with the h update off, h never changes: one scan at the first evaluation is enough (a
        // serial scan between parallel regions lets the idle worker fall asleep)
        if self.h_update != HUpdate::Off || self.uniform_inv_h.is_none() {
            self.uniform_inv_h = sph::uniform_inv_h(&self.state.fluid.h);
        }
        if self.nb.want_ff || !self.state.fluid.x.is_empty() {
            sph::density_and_pressure(
                &mut self.state.fluid,
                &self.nb,
                self.kernel,
                self.uniform_inv_h,
                self.eos,
            );
            self.mark("density and pressure");
            if self.kernel_gradient == KernelGradient::Renormalised {
                sph::gradient_correction(
                    &mut self.state.fluid,
                    &self.nb,
                    self.kernel,
                    self.uniform_inv_h,
                );
                self.mark("kernel gradient correction");
            }
        }
        let mut forces = std::mem::take(&mut self.forces);
        forces.clear(!self.wall_fixed);
        self.mark("clear forces");
        {
            let mut profile = self.profile.take();
            let ctx = self.ctx();
            for term in &self.terms {
                term.add_forces(&ctx, &mut forces);
                if let Some(p) = &mut profile {
                    p.mark(term.name());
                }
            }
            self.profile = profile;
        }
        let s = &mut self.state;
        let (w, fl) = (&mut s.wall, &mut s.fluid);
        // fixed walls keep a = 0 and v = 0 (their forces are not computed either)
        if !self.wall_fixed {
            let inv_mw = 1.0 / w.mass;
            let fw = &forces.wall;
            parallel::for_each_mut2(&mut w.a, &mut w.v, |k, a, v| {
                *a = fw[k] * inv_mw;
                if let Some(half) = kick {
                    *v += half * *a;
                }
            });
        }
        let (ff, m) = (&forces.fluid, &fl.m);
        parallel::for_each_mut2(&mut fl.a, &mut fl.v, |i, a, v| {
            *a = ff[i] / m[i];
            if let Some(half) = kick {
                *v += half * *a;
            }
        });
        self.forces = forces;
        // per-cell pressure and area feed the mass transfer and the measurements of cell scenes;
        // a scene without mass transfer (the dam break) needs neither
        let cells = if self.flux.is_empty() {
            0
        } else {
            s.cells.len()
        };
        if cells > 0 {
            // the triangle areas in parallel (a serial pass here also lets the idle worker fall
            // asleep before the last kick), each cell's sum then in triangle order, so the area
            // is the bits of measure::surface_area
            let (x, tris) = (&s.wall.x, &self.topo.triangles);
            self.triangle_area.resize(tris.len(), 0.0);
            parallel::for_each_mut(&mut self.triangle_area, |k, a| {
                *a = measure::triangle_area(x, &tris[k])
            });
        }
        for c in 0..cells {
            self.mean_pressure[c] = sph::mean_pressure(&s.fluid, s.cells[c].fluid.clone());
            self.wall_area[c] = self.triangle_area[self.topo.cell_triangles[c].clone()]
                .iter()
                .sum();
        }
        self.mark(if kick.is_some() {
            "accelerations and last kick, cell pressure and area"
        } else {
            "accelerations, cell pressure and area"
        });
    }

    /// Current rest length of every bond: l0 (1 - min(0.8, beta (1 - X/X0) xi)) [m].
    pub fn rest_lengths(&self) -> Vec<f64> {
        let e = self.rest_length_beta * (1.0 - self.x_over_x0);
        self.topo
            .l0
            .iter()
            .zip(&self.topo.wc_xi)
            .map(|(l, xi)| l * (1.0 - (e * xi).clamp(0.0, 0.8)))
            .collect()
    }

    /// Total potential energy of the conservative terms [J].
    pub fn potential_energy(&self) -> f64 {
        let ctx = self.ctx();
        self.terms.iter().filter_map(|t| t.energy(&ctx)).sum()
    }

    /// Number of fluid-fluid pairs within the current support (for pair-rate figures).
    pub fn fluid_pairs_in_support(&self) -> usize {
        let f = &self.state.fluid;
        (0..f.x.len())
            .map(|i| {
                self.nb
                    .ff
                    .of(i)
                    .iter()
                    .filter(|&&j| {
                        let j = j as usize;
                        (f.x[i] - f.x[j]).length() < Kernel::SUPPORT * 0.5 * (f.h[i] + f.h[j])
                    })
                    .count()
            })
            .sum()
    }
}
