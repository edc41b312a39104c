//! Force terms of seed eqs. (1) and (2), one file each. A term adds into caller-owned force
//! arrays and reads a [`Ctx`]; it declares the neighbour lists it walks ([`Needs`]), so a scene
//! builds only the terms it uses and searches only the pairs they need.

pub mod gravity;
pub mod lj_attraction;
pub mod lj_cell_cell;
pub mod lj_form;
pub mod lj_repulsion;
pub mod lj_wall_fluid;
pub mod lj_wall_wall;
pub mod pectin_spring;
pub mod prescribed_pressure;
pub mod sph_artificial_stress;
pub mod sph_fluid;
pub mod sph_pressure;
pub mod sph_viscosity;
pub mod wall_bending;
pub mod wall_contraction;
pub mod wall_damping;
pub mod wall_spring;

use crate::model::kernel::Kernel;
use crate::model::state::State;
use crate::model::topology::WallTopology;
use crate::model::verlet::Neighbourhood;
use glam::DVec3;

/// Everything a force term may read.
pub struct Ctx<'a> {
    pub state: &'a State,
    pub topo: &'a WallTopology,
    pub nb: &'a Neighbourhood,
    pub kernel: Kernel,
    /// Dryness state X/X0 driving the wall contraction (1 = fresh).
    pub x_over_x0: f64,
    /// 1/h when all fluid particles share one h (saves a division per pair).
    pub uniform_inv_h: Option<f64>,
    /// Whether forces on wall particles are wanted (false when the walls are held fixed).
    pub wall_forces: bool,
}

/// Caller-owned force accumulators [N], and scratch buffers terms may use for per-pair or
/// per-element values (so no term allocates in the step). A term takes a buffer, fills it and puts
/// it back; none keeps a value in one from one call to the next.
#[derive(Clone, Debug, Default)]
pub struct Forces {
    pub wall: Vec<DVec3>,
    pub fluid: Vec<DVec3>,
    pub scratch: Vec<DVec3>,
    pub scratch_scalar: Vec<f64>,
    /// The pressure-viscosity pass's packed neighbour data (sph_fluid.rs).
    pub neighbour_records: Vec<sph_fluid::NeighbourRecord>,
}

impl Forces {
    pub fn zeros(n_wall: usize, n_fluid: usize) -> Forces {
        Forces {
            wall: vec![DVec3::ZERO; n_wall],
            fluid: vec![DVec3::ZERO; n_fluid],
            scratch: Vec::new(),
            scratch_scalar: Vec::new(),
            neighbour_records: Vec::new(),
        }
    }
    /// Zeroes the fluid forces, and the wall forces unless `walls` is false (fixed walls: their
    /// forces are neither computed nor read).
    pub fn clear(&mut self, walls: bool) {
        let zero =
            |v: &mut Vec<DVec3>| crate::model::parallel::chunks_mut(v, |_, c| c.fill(DVec3::ZERO));
        if walls {
            zero(&mut self.wall);
        }
        zero(&mut self.fluid);
    }
}

/// The neighbour lists a term walks, and how far: a scene builds exactly the lists its terms
/// declare, each searched to the largest range any term asks of it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Needs {
    /// Fluid-fluid pairs of one cell within the kernel support (`nb.ff`).
    pub fluid_fluid: bool,
    /// Wall-fluid pairs of one cell within this range [m] (`nb.wf`).
    pub wall_fluid: Option<f64>,
    /// Non-bonded wall-wall pairs of one cell within this range [m] (`nb.ww`).
    pub wall_self: Option<f64>,
    /// Wall-wall pairs of different cells within this range [m] (`nb.wx`).
    pub wall_cross: Option<f64>,
}

impl Needs {
    /// What a set of terms needs together: every list any of them walks, to the largest range.
    pub fn of(terms: &[Box<dyn ForceTerm>]) -> Needs {
        let max = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        terms
            .iter()
            .map(|t| t.needs())
            .fold(Needs::default(), |a, b| Needs {
                fluid_fluid: a.fluid_fluid || b.fluid_fluid,
                wall_fluid: max(a.wall_fluid, b.wall_fluid),
                wall_self: max(a.wall_self, b.wall_self),
                wall_cross: max(a.wall_cross, b.wall_cross),
            })
    }
}

pub trait ForceTerm: Send + Sync {
    fn name(&self) -> &'static str;
    /// The neighbour lists this term walks (none: it reads only the wall topology or nothing).
    fn needs(&self) -> Needs;
    /// Adds this term's forces into `out`.
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces);
    /// Potential energy of a conservative term [J]; `None` for dissipative terms.
    fn energy(&self, _ctx: &Ctx) -> Option<f64> {
        None
    }
}

/// The first `n` items of a scratch buffer, grown with `fill` if it is shorter (the items are
/// stale: the caller overwrites the ones it reads). Terms of different sizes share a buffer, so it
/// keeps its longest length: resizing it to each term's length refilled the growth every step, a
/// serial memset of up to 0.6 MB for the paper cell during which the other rayon worker fell
/// asleep (2 % of the 2-thread step in the fill, more in waking the worker).
pub(crate) fn scratch_prefix<T: Clone>(buf: &mut Vec<T>, n: usize, fill: T) -> &mut [T] {
    if buf.len() < n {
        buf.resize(n, fill);
    }
    &mut buf[..n]
}

/// Adds per-particle gathered contributions in parallel: `out[i] += f(i)`.
pub(crate) fn gather(out: &mut [DVec3], f: impl Fn(usize) -> DVec3 + Sync) {
    crate::model::parallel::for_each_mut(out, |i, o| *o += f(i));
}
