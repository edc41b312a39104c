//! What a run simulates: the cells and their layout (layout.rs), and the force terms they need.
//! A term a scene does not need is not constructed, and the neighbour lists no built term
//! declares (`ForceTerm::needs`) are not searched.

pub mod dam_break;
pub mod layout;

pub use layout::Scene;

use crate::model::contraction_field::{FieldSpec, bond_field};
use crate::model::damping_split::PairwiseExactDamping;
use crate::model::derived::Derived;
use crate::model::forces::lj_attraction::LjAttraction;
use crate::model::forces::lj_cell_cell::LjCellCell;
use crate::model::forces::lj_form::LjForm;
use crate::model::forces::lj_repulsion::LjRepulsion;
use crate::model::forces::lj_wall_fluid::LjWallFluid;
use crate::model::forces::lj_wall_wall::LjWallWall;
use crate::model::forces::pectin_spring::{PectinSpring, pectin_pairs};
use crate::model::forces::sph_artificial_stress::SphArtificialStress;
use crate::model::forces::sph_fluid::SphPressureViscosity;
use crate::model::forces::sph_pressure::SphPressure;
use crate::model::forces::sph_viscosity::SphViscosity;
use crate::model::forces::wall_bending::WallBending;
use crate::model::forces::wall_contraction::WallContraction;
use crate::model::forces::wall_damping::WallDamping;
use crate::model::forces::wall_spring::WallSpring;
use crate::model::forces::{ForceTerm, Forces, Needs};
use crate::model::geometry::{Mesh, fluid_shells};
use crate::model::inflation::InflationConfig;
use crate::model::kernel::Kernel;
use crate::model::limits::{LimitInputs, Limits};
use crate::model::monitors::Thresholds;
use crate::model::morton;
use crate::model::neighbours::PairList;
use crate::model::params::{
    DampingIntegration, FluidTension, HScaling, HUpdate, HUpdateStart, Invalid, Params,
    WallWallMode, WcModel,
};
use crate::model::sph;
use crate::model::state::{CellRange, FluidState, State, WallState};
use crate::model::system::{CellFlux, System};
use crate::model::topology::WallTopology;
use crate::model::verlet::Neighbourhood;
use glam::DVec3;

/// A built scene: the system plus what was learnt while building it.
pub struct Built {
    pub system: System,
    pub derived: Derived,
    pub limits: Limits,
    /// Measured mean wall-bond length [m].
    pub mean_edge_m: f64,
    /// Wall-fluid r_0 [m] and attraction cut-off [m].
    pub r0_m: f64,
    pub rc_m: f64,
    pub max_circumradius_m: f64,
    /// Set-up warnings (time step near a limit, r_0 too small for the mesh holes).
    pub warnings: Vec<String>,
    /// Pectin pairs chosen between the cells (0 for one cell).
    pub pectin_pairs: usize,
}

/// What the terms' constants depend on beyond the parameters: the measured mesh and the layout.
#[derive(Clone, Debug)]
pub struct TermGeometry {
    /// Wall-fluid LJ r_0 and attraction cut-off [m].
    pub r0: f64,
    pub rc: f64,
    /// Mean rest length of the wall bonds at X/X0 = 1 [m].
    pub mean_l0: f64,
    /// The fluid's placement spacing (V / N_f)^(1/3), V the sphere it is placed in [m].
    pub fluid_spacing: f64,
    pub n_cells: usize,
    pub n_wall: usize,
    /// Whether the contraction multiplier varies over the wall.
    pub heterogeneous: bool,
    /// Pectin pairs (j, k, d0) chosen at t = 0.
    pub pectin: Vec<(u32, u32, f64)>,
    /// Whether the protocol dries the cells: without drying X/X0 stays 1, so the contraction and
    /// the self-contact of folds are not built.
    pub dries: bool,
}

/// Whether the wall contraction is switched on.
fn contraction_on(p: &Params) -> bool {
    let on = match p.wc_model {
        WcModel::RestLength => p.wc_beta > 0.0,
        WcModel::NormalPressure => p.contraction_coefficient_pa > 0.0,
    };
    p.term_contraction && on
}

/// Whether the wall-wall self-contact repulsion is built (docs/model.md 0.7: whenever the
/// contraction is heterogeneous; the normal-pressure reading buckles the wall too, 0.6 item 5).
fn wall_wall_on(p: &Params, heterogeneous: bool) -> bool {
    match p.wall_wall {
        WallWallMode::On => true,
        WallWallMode::Off => false,
        WallWallMode::Auto => {
            contraction_on(p) && (heterogeneous || p.wc_model == WcModel::NormalPressure)
        }
    }
}

/// The contraction field settings of the parameters.
pub fn field_spec(p: &Params) -> FieldSpec {
    FieldSpec {
        field: p.wc_field,
        spread: p.wc_spread,
        length: p.wc_correlation_m,
        seed: p.wc_seed,
        patches: p.wc_patches,
        patch_factor: p.wc_patch_factor,
    }
}

/// The names of the terms a scene of `n_cells` cells builds from `p`, in evaluation order, plus
/// the wall damping when it is integrated outside the force terms (`wall_damping_exact`).
pub fn term_names(p: &Params, n_cells: usize, dries: bool) -> Vec<&'static str> {
    let d = Derived::new(p);
    let g = TermGeometry {
        r0: 1.0,
        rc: 2.0,
        mean_l0: 1.0,
        fluid_spacing: 1.0,
        n_cells,
        n_wall: 0,
        heterogeneous: field_spec(p).heterogeneous() && p.wc_model == WcModel::RestLength,
        pectin: Vec::new(),
        dries,
    };
    let mut names: Vec<&'static str> = terms(p, &d, &g).iter().map(|t| t.name()).collect();
    if damping_split(p).is_some() {
        names.push("wall_damping_exact");
    }
    names
}

/// The force terms the parameters switch on, each with its constants.
pub fn terms(p: &Params, d: &Derived, g: &TermGeometry) -> Vec<Box<dyn ForceTerm>> {
    let (r0, rc) = (g.r0, g.rc);
    let mut t: Vec<Box<dyn ForceTerm>> = Vec::new();
    let (n1, n2) = (p.lj_n1 as i32, p.lj_n2 as i32);
    let lj_scale = lj_scale(p);
    let viscosity = p.term_viscosity && p.viscosity_pa_s > 0.0;
    if p.term_pressure && viscosity {
        // one pass over the fluid pairs for both (sph_fluid.rs)
        t.push(Box::new(SphPressureViscosity {
            mu: p.viscosity_pa_s,
            eta2: p.viscosity_eta2,
        }));
    } else if p.term_pressure {
        t.push(Box::new(SphPressure));
    } else if viscosity {
        t.push(Box::new(SphViscosity {
            mu: p.viscosity_pa_s,
            eta2: p.viscosity_eta2,
        }));
    }
    if p.term_pressure && p.artificial_stress > 0.0 {
        t.push(Box::new(SphArtificialStress {
            epsilon: p.artificial_stress,
            exponent: p.artificial_stress_exponent as i32,
            spacing_over_h: g.fluid_spacing / p.smoothing_length_m,
        }));
    }
    let form = |f0: f64| LjForm {
        f0: f0 * lj_scale,
        r0,
        n1,
        n2,
    };
    let repulsion = p.term_repulsion && p.lj_repulsion_n_m > 0.0;
    let attraction = p.term_attraction && p.lj_attraction_n_m > 0.0;
    if repulsion && attraction {
        // one pass over the wall-fluid pairs for both (lj_wall_fluid.rs)
        t.push(Box::new(LjWallFluid {
            repulsion: form(p.lj_repulsion_n_m),
            attraction_f0: p.lj_attraction_n_m * lj_scale,
            rc,
        }));
    } else if repulsion {
        t.push(Box::new(LjRepulsion {
            form: form(p.lj_repulsion_n_m),
        }));
    } else if attraction {
        t.push(Box::new(LjAttraction {
            form: form(p.lj_attraction_n_m),
            rc,
        }));
    }
    t.push(Box::new(WallSpring {
        k_s: d.spring_constant_n_per_m,
    }));
    if damping_on(p) && p.damping_integration == DampingIntegration::Explicit {
        t.push(Box::new(WallDamping {
            gamma: p.damping_n_s_per_m,
            model: p.damping_model,
        }));
    }
    if p.term_bending && p.bending_n_m_per_rad > 0.0 {
        t.push(Box::new(WallBending {
            k_b: p.bending_n_m_per_rad,
        }));
    }
    if g.dries && contraction_on(p) {
        t.push(Box::new(WallContraction {
            model: p.wc_model,
            k_s: d.spring_constant_n_per_m,
            beta: p.wc_beta,
            k_wc: p.contraction_coefficient_pa,
        }));
    }
    if g.dries && wall_wall_on(p, g.heterogeneous) && p.lj_repulsion_n_m > 0.0 {
        t.push(Box::new(LjWallWall {
            form: LjForm {
                f0: p.lj_repulsion_n_m * lj_scale,
                r0: p.wall_wall_range * g.mean_l0,
                n1,
                n2,
            },
            beta: rest_length_beta(p),
        }));
    }
    // aggregates only: a single cell builds no cell-cell term
    if g.n_cells > 1 && p.term_pectin && p.pectin_stiffness_n_per_m > 0.0 {
        t.push(Box::new(PectinSpring::new(
            p.pectin_stiffness_n_per_m,
            g.n_wall,
            &g.pectin,
        )));
    }
    if g.n_cells > 1 && p.term_cell_cell && p.lj_cell_cell_n_m > 0.0 {
        t.push(Box::new(LjCellCell {
            form: LjForm {
                f0: p.lj_cell_cell_n_m,
                r0: p.cell_cell_r0_gap * p.pectin_gap_m,
                n1,
                n2,
            },
        }));
    }
    t
}

/// beta_wc of the rest-length contraction, 0 when the scene has none.
fn rest_length_beta(p: &Params) -> f64 {
    if p.term_contraction && p.wc_model == WcModel::RestLength {
        p.wc_beta
    } else {
        0.0
    }
}

fn damping_on(p: &Params) -> bool {
    p.term_damping && p.damping_n_s_per_m > 0.0
}

/// The wall damping integrated outside the force terms, when the parameters ask for it.
pub fn damping_split(p: &Params) -> Option<PairwiseExactDamping> {
    (damping_on(p) && p.damping_integration == DampingIntegration::PairwiseExact).then_some(
        PairwiseExactDamping {
            gamma: p.damping_n_s_per_m,
            model: p.damping_model,
        },
    )
}

/// The factor on the wall-fluid LJ strengths (1 unless `lj-resolution-scaling`).
pub fn lj_scale(p: &Params) -> f64 {
    if p.lj_resolution_scaling {
        (2067.0 / p.n_wall as f64).powf(1.5)
    } else {
        1.0
    }
}

/// One cell at the origin: the paper's single-cell scene, with every term its parameters ask for.
pub fn single_cell(p: &Params) -> Result<Built, Vec<String>> {
    cells_at(p, &[DVec3::ZERO], true)
}

/// The paper's aggregates (docs/model.md 2.16), with every term their parameters ask for.
pub fn aggregate(p: &Params, scene: Scene) -> Result<Built, Vec<String>> {
    build(p, scene, true)
}

/// The cells of `scene` at its layout, neighbouring centres 2 R0 + t_p apart, so neighbouring
/// walls start the pectin gap t_p apart. `dries`: whether the protocol will dry them (if not, the
/// wall contraction and the fold self-contact are left out).
pub fn build(p: &Params, scene: Scene, dries: bool) -> Result<Built, Vec<String>> {
    cells_at(
        p,
        &scene.centres(2.0 * p.cell_radius_m + p.pectin_gap_m),
        dries,
    )
}

/// One cell's wall mesh and what its measured edges set: the wall-fluid r_0 and attraction
/// cut-off, and the radius the fluid is placed in.
struct CellGeometry {
    mesh: Mesh,
    mean_edge: f64,
    /// Wall-fluid LJ r_0 and attraction cut-off [m].
    r0: f64,
    rc: f64,
    max_circumradius: f64,
    /// Radius of the sphere the fluid fills [m].
    r_out: f64,
}

fn cell_geometry(p: &Params, warnings: &mut Vec<String>) -> Result<CellGeometry, Vec<String>> {
    let mesh = Mesh::fibonacci_sphere(p.n_wall, p.cell_radius_m);
    let mean_edge = mesh.mean_edge();
    let r0 = p.wall_fluid_r0_edges * mean_edge;
    let rc = p.attraction_cutoff_r0 * r0;
    let max_circumradius = mesh.max_circumradius();
    if r0 < 1.4 * max_circumradius {
        warnings.push(format!(
            "wall-fluid r_0 = {:.3} um is below 1.4 x the largest mesh-hole circumradius {:.3} um: fluid may leak (docs/model.md 0.5 item 1)",
            r0 * 1e6,
            max_circumradius * 1e6
        ));
    }
    let r_out = p.cell_radius_m - r0;
    if r_out <= 0.0 {
        return Err(vec![format!(
            "wall-fluid r_0 = {:.3} um leaves no room for fluid in a {:.3} um cell",
            r0 * 1e6,
            p.cell_radius_m * 1e6
        )]);
    }
    Ok(CellGeometry {
        mesh,
        mean_edge,
        r0,
        rc,
        max_circumradius,
        r_out,
    })
}

/// The particles at t = 0: every cell's wall mesh and fluid shells (in Morton order, so the fluid
/// pair loops read neighbours near in memory) moved to its centre.
fn initial_state(p: &Params, d: &Derived, g: &CellGeometry, centres: &[DVec3]) -> State {
    let xf = fluid_shells(p.n_fluid, g.r_out, p.seed);
    let xf = morton::apply(&xf, &morton::order(&xf, 2.0 * p.smoothing_length_m));
    let (nw1, nf1) = (g.mesh.vertices.len(), xf.len());
    let n_cells = centres.len() as u32;
    let per_cell = |n: usize| (0..n_cells).flat_map(move |c| std::iter::repeat_n(c, n));
    let wall = WallState::at_rest(
        centres
            .iter()
            .flat_map(|c| g.mesh.vertices.iter().map(move |v| *v + *c))
            .collect(),
        d.wall_particle_mass_kg,
        per_cell(nw1).collect(),
    );
    let fluid = FluidState::at_rest(
        centres
            .iter()
            .flat_map(|c| xf.iter().map(move |v| *v + *c))
            .collect(),
        d.fluid_particle_mass_kg,
        d.rho_nominal_kg_m3,
        p.smoothing_length_m,
        per_cell(nf1).collect(),
    );
    let cells = (0..centres.len())
        .map(|c| CellRange {
            wall: c * nw1..(c + 1) * nw1,
            fluid: c * nf1..(c + 1) * nf1,
        })
        .collect();
    State::at_start(wall, fluid, cells)
}

/// Every cell's bonds, triangles and dihedrals, with its own contraction multiplier when the
/// contraction is heterogeneous.
fn wall_topology(p: &Params, mesh: &Mesh, state: &State, centres: &[DVec3]) -> WallTopology {
    let nw1 = mesh.vertices.len();
    let mut topo = WallTopology::default();
    let spec = field_spec(p);
    let heterogeneous = spec.heterogeneous() && rest_length_beta(p) > 0.0;
    for (c, centre) in centres.iter().enumerate() {
        let offset = (c * nw1) as u32;
        let bonds_before = topo.bonds.len();
        topo.append(mesh, offset, &state.wall.x);
        if heterogeneous {
            let xw = &state.wall.x[c * nw1..(c + 1) * nw1];
            let vertex = spec.vertex_field(xw, *centre, c as u64);
            let b = bonds_before..topo.bonds.len();
            let xi = bond_field(&vertex, &topo.bonds[b.clone()], &topo.l0[b.clone()], offset);
            topo.wc_xi[b].copy_from_slice(&xi);
        }
    }
    topo
}

/// The neighbour lists the terms declare (the fluid-fluid one whenever there is fluid: the
/// density pass and the measurements walk it).
fn neighbourhood(
    p: &Params,
    terms: &[Box<dyn ForceTerm>],
    topo: &WallTopology,
    state: &State,
) -> Neighbourhood {
    let needs = Needs::of(terms);
    let mut nb = Neighbourhood::new(
        needs.fluid_fluid || state.n_fluid() > 0,
        needs.wall_fluid.is_some(),
        needs.wall_fluid.unwrap_or(0.0),
        p.neighbour_skin_h * p.smoothing_length_m,
    );
    nb.ww_range = needs.wall_self.unwrap_or(0.0);
    nb.wx_range = needs.wall_cross.unwrap_or(0.0);
    if nb.ww_range > 0.0 {
        nb.ww_exclude = bonded_rows(topo, state.n_wall());
    }
    nb
}

/// The per-cell mass transfer at t = 0: off (the relaxation), the parameters' law.
fn cell_flux(p: &Params, d: &Derived) -> CellFlux {
    CellFlux {
        on: false,
        permeability: p.permeability_m_per_pa_s,
        osmotic: p.osmotic_pa,
        rho0: d.rho_nominal_kg_m3,
        transferred: 0.0,
        drain_to: None,
        drain_drive: p.drain_drive_pa,
        last_rate: 0.0,
        sign_flips: 0,
    }
}

/// Particles of a scene, all its cells' walls and fluids together: about 1.5 kB each (measured
/// at 51 490 particles), so some 75 GB at the limit, a large cluster node; 2400 times a quad at
/// the paper's resolution, room for a tissue of thousands of cells.
pub const MAX_SCENE_PARTICLES: usize = 50_000_000;

/// Expected fluid-fluid neighbour pairs of a scene (the lists' entries at the start): the lists
/// index with 32 bits (4.3e9 entries), and half of that leaves room for h growing and the fluid
/// clumping during a run. The paper's cell has about 8e4.
pub const MAX_SCENE_FLUID_PAIRS: f64 = 2e9;

/// The sizes a scene of `n_cells` cells of `p` would allocate, checked against
/// [`MAX_SCENE_PARTICLES`] and [`MAX_SCENE_FLUID_PAIRS`] before anything is built (with
/// overflow-checked arithmetic, so any counts are safe to pass). The pair estimate is N_f times
/// the fluid within 2 h (1 + skin) of a particle spread evenly over the sphere of radius R0
/// (at most N_f - 1), h as the run takes it; [`Params::validate_keyed`] has the per-cell limits.
pub fn size_problems(p: &Params, n_cells: usize) -> Vec<Invalid> {
    let mut errs = Vec::new();
    let total = p
        .n_wall
        .checked_add(p.n_fluid)
        .and_then(|n| n.checked_mul(n_cells));
    if total.is_none_or(|n| n > MAX_SCENE_PARTICLES) {
        let shown = total.map_or_else(|| "more than 2^64".to_string(), |n| n.to_string());
        errs.push(Invalid {
            keys: vec!["n-wall", "n-fluid"],
            message: format!(
                "parameters `n-wall` + `n-fluid` over {n_cells} cell(s): {shown} particles, above \
                 the limit of {MAX_SCENE_PARTICLES} particles in a scene (about 1.5 kB each)"
            ),
        });
        return errs;
    }
    let nf = p.n_fluid as f64;
    let r = p.cell_radius_m;
    let h = smoothing_length(p, r);
    let reach = 2.0 * h * (1.0 + p.neighbour_skin_h.max(0.0));
    if nf > 1.0 && r > 0.0 && reach.is_finite() {
        let per_particle = (nf * (reach / r).powi(3)).min(nf - 1.0);
        let pairs = n_cells as f64 * nf * per_particle;
        if pairs > MAX_SCENE_FLUID_PAIRS {
            let keys = match p.smoothing_length_scaling {
                HScaling::Fixed => vec!["n-fluid", "smoothing-length", "cell-radius"],
                HScaling::Neighbours => vec!["n-fluid", "h-factor", "cell-radius"],
            };
            errs.push(Invalid {
                message: format!(
                    "parameter `n-fluid` with `{}` and `{}`: about {pairs:.2e} fluid neighbour \
                     pairs in the scene ({per_particle:.0} per particle at h = {h:.3e} m), above \
                     the limit of {MAX_SCENE_FLUID_PAIRS:.0e}; at a fixed `smoothing-length` the \
                     neighbour count grows with `n-fluid` (`smoothing-length-scaling = \
                     \"neighbours\"` holds it)",
                    keys[1], keys[2]
                ),
                keys,
            });
        }
    }
    errs
}

/// Every problem of `p` as the parameters of a scene of `n_cells` cells: the cross-field rules
/// and per-cell limits of [`Params::validate_keyed`], then, once each count is in its own range
/// (one cause, one message), the scene's totals of [`size_problems`].
pub fn problems(p: &Params, n_cells: usize) -> Vec<Invalid> {
    let errs = p.validate_keyed();
    if errs.is_empty() {
        size_problems(p, n_cells)
    } else {
        errs
    }
}

/// Identical cells centred at `centres`, each with its own wall, fluid, mass transfer and
/// contraction field. Fluid and wall-fluid pairs stay inside one cell; with more than one cell
/// the walls of different cells interact through the pectin springs (pairs chosen here, within
/// t_p + `pectin-pair-range` mean edges) and the cell-cell LJ repulsion.
pub fn cells_at(p: &Params, centres: &[DVec3], dries: bool) -> Result<Built, Vec<String>> {
    let errs: Vec<String> = problems(p, centres.len())
        .into_iter()
        .map(|e| e.message)
        .collect();
    if !errs.is_empty() {
        return Err(errs);
    }
    let d = Derived::new(p);
    let mut warnings = Vec::new();
    let g = cell_geometry(p, &mut warnings)?;
    // from here on h is the one the run uses (scaled with the resolution if asked)
    let p = &Params {
        smoothing_length_m: smoothing_length(p, g.r_out),
        ..p.clone()
    };
    let state = initial_state(p, &d, &g, centres);
    let topo = wall_topology(p, &g.mesh, &state, centres);
    let n_cells = centres.len();
    let pectin = if n_cells > 1 {
        pectin_pairs(
            &state.wall.x,
            &state.wall.cell,
            p.pectin_gap_m + p.pectin_pair_range_edges * g.mean_edge,
        )
    } else {
        Vec::new()
    };
    let pectin_count = pectin.len();
    let r0c = p.cell_cell_r0_gap * p.pectin_gap_m;
    if n_cells > 1 && p.term_cell_cell && r0c < 1.4 * g.max_circumradius {
        warnings.push(format!(
            "cell-cell r_0c = {:.3} um is below 1.4 x the largest mesh-hole circumradius {:.3} um: a wall particle pushed against another cell can slip through its wall",
            r0c * 1e6,
            g.max_circumradius * 1e6
        ));
    }
    let geometry = TermGeometry {
        r0: g.r0,
        rc: g.rc,
        mean_l0: topo.l0.iter().sum::<f64>() / topo.l0.len().max(1) as f64,
        fluid_spacing: (4.0 / 3.0 * std::f64::consts::PI * g.r_out.powi(3)
            / p.n_fluid.max(1) as f64)
            .cbrt(),
        n_cells,
        n_wall: state.n_wall(),
        heterogeneous: field_spec(p).heterogeneous() && rest_length_beta(p) > 0.0,
        pectin,
        dries,
    };
    let terms = terms(p, &d, &geometry);
    let nb = neighbourhood(p, &terms, &topo, &state);
    let lambda = topo.laplacian_lambda_max(state.n_wall());
    let (nw, nf) = (state.n_wall(), state.n_fluid());
    let mut system = System {
        state,
        topo,
        nb,
        terms,
        forces: Forces::zeros(nw, nf),
        kernel: Kernel::new(p.kernel),
        x_over_x0: 1.0,
        dt: p.dt_s,
        eos: match p.fluid_tension {
            FluidTension::Allow => sph::Eos::Linear {
                k: p.compression_modulus_pa,
            },
            FluidTension::Clamp => sph::Eos::LinearClamped {
                k: p.compression_modulus_pa,
            },
        },
        h0: p.smoothing_length_m,
        // an update that starts at the fresh state is switched on by the drying (drying.rs)
        h_update: match p.h_update_start {
            HUpdateStart::Relaxation => p.h_update,
            HUpdateStart::Fresh => HUpdate::Off,
        },
        kernel_gradient: p.kernel_gradient,
        flux: vec![cell_flux(p, &d); n_cells],
        mean_pressure: vec![0.0; n_cells],
        wall_area: vec![0.0; n_cells],
        spring_constant: d.spring_constant_n_per_m,
        rest_length_beta: rest_length_beta(p),
        r0_wall_fluid: g.r0,
        uniform_inv_h: None,
        wall_fixed: false,
        profile: None,
        damping_split: damping_split(p),
        triangle_area: Vec::new(),
    };
    // t = 0: densities of the placement, reference density per the rho0 mode, forces.
    system.nb.update(&system.state, Kernel::SUPPORT);
    system.state.fluid.rho = sph::density(&system.state.fluid, &system.nb, system.kernel);
    crate::model::inflation::calibrate(&mut system, p.rho0_mode, d.rho_nominal_kg_m3);
    system.evaluate();
    let limits = limits(p, &d, lambda);
    warnings.extend(limits.warnings());
    Ok(Built {
        system,
        derived: d,
        limits,
        mean_edge_m: g.mean_edge,
        r0_m: g.r0,
        rc_m: g.rc,
        max_circumradius_m: g.max_circumradius,
        warnings,
        pectin_pairs: pectin_count,
    })
}

/// The time-step limits of a run (docs/model.md 2.14) from its parameters and lambda_max of its
/// mesh's bond-graph Laplacian (the cells of an aggregate share one mesh, so one cell's serves).
pub fn limits(p: &Params, d: &Derived, lambda_max: f64) -> Limits {
    Limits::new(&LimitInputs {
        h_min: p.smoothing_length_m,
        sound_speed: d.sound_speed_m_s,
        rho: d.rho_nominal_kg_m3,
        viscosity: p.viscosity_pa_s,
        spring_constant: d.spring_constant_n_per_m,
        wall_particle_mass: d.wall_particle_mass_kg,
        damping: p.damping_n_s_per_m,
        damping_exact: damping_split(p).is_some(),
        lambda_max,
        fluid_mass: p.fluid_mass_kg,
        compression_modulus: p.compression_modulus_pa,
        permeability: p.permeability_m_per_pa_s,
        wall_area: d.sphere_area_m2,
        tau_flux: d.tau_flux_s,
        dt: p.dt_s,
    })
}

/// The limits before a scene is built: only the wall mesh is made (for its lambda_max and the h
/// a scaled smoothing length takes), which is what `harness expand` checks every run of a grid
/// with.
pub fn limits_from_mesh(p: &Params) -> Limits {
    let mesh = Mesh::fibonacci_sphere(p.n_wall, p.cell_radius_m);
    let topo = WallTopology::from_mesh(&mesh, &mesh.vertices);
    let r_out = p.cell_radius_m - p.wall_fluid_r0_edges * mesh.mean_edge();
    let p = &Params {
        smoothing_length_m: smoothing_length(p, r_out),
        ..p.clone()
    };
    limits(
        p,
        &Derived::new(p),
        topo.laplacian_lambda_max(mesh.vertices.len()),
    )
}

/// The initial smoothing length h_0 [m]: `smoothing-length`, or under
/// `smoothing-length-scaling = neighbours` h-factor x (V / N_f)^(1/3) with V = 4/3 pi r_out^3 the
/// sphere the fluid is placed in (docs/model.md 0.8: 0.8954 keeps about 18 neighbours).
pub fn smoothing_length(p: &Params, r_out: f64) -> f64 {
    match p.smoothing_length_scaling {
        HScaling::Fixed => p.smoothing_length_m,
        HScaling::Neighbours if p.n_fluid > 0 && r_out > 0.0 => {
            let v = 4.0 / 3.0 * std::f64::consts::PI * r_out.powi(3);
            p.h_factor * (v / p.n_fluid as f64).cbrt()
        }
        HScaling::Neighbours => p.smoothing_length_m,
    }
}

/// Each wall particle's bonded neighbours, sorted (left out of the self-contact pairs).
fn bonded_rows(topo: &WallTopology, n_wall: usize) -> PairList {
    let mut offsets = vec![0u32];
    let mut idx = Vec::new();
    for k in 0..n_wall {
        let mut row: Vec<u32> = topo.adjacency.of(k).iter().map(|&(j, _)| j).collect();
        row.sort_unstable();
        idx.extend(row);
        offsets.push(idx.len() as u32);
    }
    PairList { offsets, idx }
}

/// The inflation protocol's settings from the parameters.
pub fn inflation_config(p: &Params, b: &Built) -> InflationConfig {
    // the bound is on the whole system's kinetic energy: every cell's fluid counts
    let total_mass = p.fluid_mass_kg * b.system.state.cells.len() as f64;
    InflationConfig {
        relax_time: p.relax_time_s,
        min_time: p.min_time_s,
        max_time: p.max_time_s,
        window: p.steady_window_s,
        drift_per_us: p.steady_drift_per_us,
        pressure_tol: p.steady_pressure_tol,
        sample_every: p.sample_every,
        thresholds: Thresholds {
            monitor_every: p.monitor_every,
            ke_max: p.ke_blowup_fraction * 0.5 * total_mass * b.derived.sound_speed_m_s.powi(2),
            min_wall_fluid: p.penetration_fraction * b.r0_m,
            flux_flips_max: p.flux_flips,
            escape_max: p.escape_max,
            self_intersection_max: p.self_intersection_max,
            self_intersection_every: p.self_intersection_every,
            state_step_budget: p.state_step_budget,
            state_wall_budget_s: p.state_wall_budget_s,
        },
        boundary_fraction: p.boundary_fraction,
        silhouette_pixels: p.silhouette_pixels,
        rho0_mode: p.rho0_mode,
        fixed_window_at: p.mce_window_at_s,
        rho_nominal: b.derived.rho_nominal_kg_m3,
        turgor: p.turgor_pa,
    }
}

#[cfg(test)]
mod size_tests {
    use super::*;

    #[test]
    fn a_scene_is_refused_past_its_particle_and_pair_limits_and_the_paper_cell_is_not() {
        let p = Params::default();
        assert!(size_problems(&p, 4).is_empty(), "the paper's quad");
        // ten cells of 3 + 3 million particles: 60 million, above the scene's 50 million
        let big = Params {
            n_wall: 3_000_000,
            n_fluid: 3_000_000,
            ..Params::default()
        };
        let e = size_problems(&big, 10);
        assert_eq!(e.len(), 1, "{e:?}");
        assert_eq!(e[0].keys, ["n-wall", "n-fluid"]);
        assert!(
            e[0].message.contains("60000000 particles"),
            "{}",
            e[0].message
        );
        // counts whose total overflows are refused, not wrapped
        let wrap = Params {
            n_wall: usize::MAX,
            ..Params::default()
        };
        assert!(
            size_problems(&wrap, 1)[0]
                .message
                .contains("more than 2^64")
        );
        // a million fluid particles at the fixed h = 6.8 um: ~7900 neighbours each, 7.9e9 pairs
        let dense = Params {
            n_fluid: 1_000_000,
            ..Params::default()
        };
        let e = size_problems(&dense, 1);
        assert_eq!(e.len(), 1, "{e:?}");
        assert_eq!(e[0].keys, ["n-fluid", "smoothing-length", "cell-radius"]);
        // the same fluid with h scaled to its spacing keeps the paper's neighbour count
        let scaled = Params {
            smoothing_length_scaling: HScaling::Neighbours,
            ..dense
        };
        assert!(size_problems(&scaled, 1).is_empty());
    }
}
