//! Stability monitors (docs/model.md 2.14; issue 2): each looks for one way a run goes wrong and,
//! when it sees it, names it so the run ends `unstable` with the reason and the step.
//!
//! - `non_finite`: a position, velocity, density or pressure is NaN or infinite;
//! - `kinetic_energy`: kinetic energy above a fraction of (1/2) M c_s^2 (the fluid moving at a
//!   sizeable fraction of the sound speed is a blow-up, not physics at this scale);
//! - `penetration`: a wall-fluid pair closer than a fraction of r_0 (the LJ wall is failing);
//! - `flux_oscillation`: a cell's osmotic flux changing sign `flux-flips` steps in a row (the
//!   explicit flux update past its gain bound overshoots every step and rings at MPa long before
//!   the kinetic energy grows; a mean-pressure bound cannot tell it from the 1-1.5 MPa a coarse
//!   cell reaches legitimately under the wall contraction);
//! - `escape`: more than `escape-max` fluid particles outside their cell's wall (confirmed by the
//!   winding number);
//! - `self_intersection`: more than `self-intersection-max` wall bonds passing through a wall
//!   triangle (measure/wrinkling.rs), checked every `self-intersection-every` steps since the
//!   search costs about five steps.
//!
//! watch.rs runs them at their cadences, with the per-state budgets.

use crate::model::state::State;
use crate::model::system::CellFlux;
use crate::model::topology::WallTopology;
use crate::model::verlet::Neighbourhood;
use glam::DVec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Instability {
    pub monitor: &'static str,
    pub detail: String,
}

#[derive(Clone, Debug)]
pub struct Thresholds {
    /// Steps between checks of the cheap monitors.
    pub monitor_every: usize,
    /// Kinetic energy bound [J].
    pub ke_max: f64,
    /// Closest allowed wall-fluid distance [m].
    pub min_wall_fluid: f64,
    /// Steps in a row of a flux changing sign before it counts as oscillating.
    pub flux_flips_max: u64,
    /// Fluid particles allowed outside their wall.
    pub escape_max: usize,
    /// Wall bonds allowed through a wall triangle.
    pub self_intersection_max: usize,
    /// Steps between self-intersection checks.
    pub self_intersection_every: usize,
    /// Steps per state (0: no budget).
    pub state_step_budget: u64,
    /// Wall-clock seconds per state (0: no budget).
    pub state_wall_budget_s: f64,
}

/// Runs every monitor; the first that fires is returned.
pub fn check(
    s: &State,
    topo: &WallTopology,
    nb: &Neighbourhood,
    th: &Thresholds,
) -> Option<Instability> {
    non_finite(s)
        .or_else(|| kinetic_energy(s, th.ke_max))
        .or_else(|| penetration(s, nb, th.min_wall_fluid))
        .or_else(|| escape(s, topo, nb, th.escape_max))
}

/// Wall bonds that pass through a wall triangle (of their own cell or another's), beyond `max`.
/// The detail says how many cross their own wall (folding through itself) and how many only
/// another cell's (one wall slipping through its neighbour's).
pub fn self_intersection(s: &State, topo: &WallTopology, max: usize) -> Option<Instability> {
    use crate::model::measure::wrinkling::self_intersections;
    let n = self_intersections(&s.wall.x, &topo.triangles, &topo.bonds);
    if n <= max {
        return None;
    }
    let own: usize = if s.cells.len() > 1 {
        (0..s.cells.len())
            .map(|c| {
                let w = s.cells[c].wall.clone();
                let bonds: Vec<[u32; 2]> = topo
                    .bonds
                    .iter()
                    .filter(|b| w.contains(&(b[0] as usize)))
                    .copied()
                    .collect();
                self_intersections(
                    &s.wall.x,
                    &topo.triangles[topo.cell_triangles[c].clone()],
                    &bonds,
                )
            })
            .sum()
    } else {
        n
    };
    Some(Instability {
        monitor: "self_intersection",
        detail: format!(
            "{n} wall bonds pass through a wall triangle (bound {max}): {own} through their own \
             cell's wall, {} through another cell's only",
            n.saturating_sub(own)
        ),
    })
}

pub fn non_finite(s: &State) -> Option<Instability> {
    let bad_vec = |v: &[DVec3]| v.iter().position(|p| !p.is_finite());
    let bad = |v: &[f64]| v.iter().position(|p| !p.is_finite());
    let found = [
        ("wall position", bad_vec(&s.wall.x)),
        ("wall velocity", bad_vec(&s.wall.v)),
        ("fluid position", bad_vec(&s.fluid.x)),
        ("fluid velocity", bad_vec(&s.fluid.v)),
        ("fluid density", bad(&s.fluid.rho)),
        ("fluid pressure", bad(&s.fluid.p)),
        ("fluid mass", bad(&s.fluid.m)),
    ];
    found.into_iter().find_map(|(what, i)| {
        i.map(|i| Instability {
            monitor: "non_finite",
            detail: format!("{what} of particle {i} is not finite"),
        })
    })
}

pub fn kinetic_energy(s: &State, ke_max: f64) -> Option<Instability> {
    let ke = s.kinetic_energy();
    (ke > ke_max).then(|| Instability {
        monitor: "kinetic_energy",
        detail: format!("kinetic energy {ke:.3e} J above the bound {ke_max:.3e} J"),
    })
}

/// A cell whose osmotic flux has changed sign at least `max` steps in a row.
pub fn flux_oscillation(flux: &[CellFlux], max: u64) -> Option<Instability> {
    flux.iter().enumerate().find_map(|(c, f)| {
        (f.sign_flips >= max).then(|| Instability {
            monitor: "flux_oscillation",
            detail: format!(
                "the flux of cell {c} changed sign {} steps in a row (bound {max}): the explicit \
                 flux update is past its gain bound (stable only while dt K rho L_p A / M < 2)",
                f.sign_flips
            ),
        })
    })
}

pub fn penetration(s: &State, nb: &Neighbourhood, min_dist: f64) -> Option<Instability> {
    let (xf, xw) = (&s.fluid.x, &s.wall.x);
    let mut worst: Option<(f64, usize, usize)> = None;
    for (i, x) in xf.iter().enumerate() {
        for &k in nb.fw.of(i) {
            let r = (*x - xw[k as usize]).length();
            if r < min_dist && worst.is_none_or(|w| r < w.0) {
                worst = Some((r, i, k as usize));
            }
        }
    }
    worst.map(|(r, i, k)| Instability {
        monitor: "penetration",
        detail: format!(
            "fluid {i} and wall {k} are {:.3} um apart (bound {:.3} um)",
            r * 1e6,
            min_dist * 1e6
        ),
    })
}

/// Outward vertex normals (sum of adjacent triangle area vectors).
pub fn vertex_normals(x: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; x.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| x[i as usize]);
        let av = (b - a).cross(c - a);
        for &v in t {
            n[v as usize] += av;
        }
    }
    n
}

/// Winding number of the closed triangle mesh around `p` (1 inside, 0 outside), from the sum of
/// solid angles (Van Oosterom & Strackee 1983).
pub fn winding_number(p: DVec3, x: &[DVec3], triangles: &[[u32; 3]]) -> f64 {
    let mut omega = 0.0;
    for t in triangles {
        let [a, b, c] = t.map(|i| x[i as usize] - p);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        omega += 2.0 * num.atan2(den);
    }
    omega / (4.0 * std::f64::consts::PI)
}

/// More than `max` fluid particles outside their cell's wall (see [`outside_particles`]).
pub fn escape(
    s: &State,
    topo: &WallTopology,
    nb: &Neighbourhood,
    max: usize,
) -> Option<Instability> {
    let found = outside_particles(s, topo, nb, max.saturating_add(1), true);
    let &(i, c) = found.outside.first()?;
    (found.outside.len() > max).then(|| Instability {
        monitor: "escape",
        detail: format!(
            "{} fluid particles are outside their wall (bound {max}); the first, fluid particle \
             {i}, outside the wall of cell {c}",
            found.outside.len()
        ),
    })
}

/// The fluid particles found outside their cell's wall, as (particle, cell), and how many
/// winding numbers the search evaluated.
pub struct Outside {
    pub outside: Vec<(usize, usize)>,
    pub evaluations: usize,
}

/// Up to `limit` fluid particles outside their cell's wall. Only particles that look outside
/// (beyond the nearest wall particle along its normal, or, with no wall particle in range, far
/// from the wall's centre) pay for the winding number (< 1/2 outside). With `grouped`, particles
/// with no wall particle in range share one per group ([`FarGroups`]); without, each pays its own
/// (the reference the grouped search is tested against).
pub fn outside_particles(
    s: &State,
    topo: &WallTopology,
    nb: &Neighbourhood,
    limit: usize,
    grouped: bool,
) -> Outside {
    let (xf, xw) = (&s.fluid.x, &s.wall.x);
    let normals = vertex_normals(xw, &topo.triangles);
    let mut found = Outside {
        outside: Vec::new(),
        evaluations: 0,
    };
    // built the first time a far particle needs them (a healthy cell never does)
    let mut groups: Option<FarGroups> = None;
    for (c, cell) in s.cells.iter().enumerate() {
        let tris = &topo.triangles[topo.cell_triangles[c].clone()];
        let centre = xw[cell.wall.clone()].iter().copied().sum::<DVec3>() / cell.wall.len() as f64;
        let r_in = xw[cell.wall.clone()]
            .iter()
            .map(|p| (*p - centre).length())
            .fold(f64::MAX, f64::min);
        // the groups are built the first time a far particle of this cell needs them
        let mut joined = !grouped;
        for i in cell.fluid.clone() {
            let nearest = nb.fw.of(i).iter().map(|&k| k as usize).min_by(|&a, &b| {
                (xf[i] - xw[a])
                    .length_squared()
                    .total_cmp(&(xf[i] - xw[b]).length_squared())
            });
            let suspicious = match nearest {
                Some(k) => (xf[i] - xw[k]).dot(normals[k]) > 0.0,
                None => (xf[i] - centre).length() > 0.9 * r_in,
            };
            if !suspicious {
                continue;
            }
            if nearest.is_none() && !joined {
                groups.get_or_insert_with(|| FarGroups::new(xf.len())).join(
                    s,
                    nb,
                    c,
                    crate::model::measure::longest_edge(xw, tris),
                );
                joined = true;
            }
            let mut eval = || {
                found.evaluations += 1;
                winding_number(xf[i], xw, tris)
            };
            // a particle near the wall is in no group: it pays its own
            let w = match (&mut groups, nearest) {
                (Some(g), None) => g.winding_number(i, eval),
                _ => eval(),
            };
            if w < 0.5 {
                found.outside.push((i, c));
                if found.outside.len() >= limit {
                    return found;
                }
            }
        }
    }
    found
}

/// Groups of fluid particles that provably have the same winding number, so that one
/// evaluation (4000 triangles at the paper's resolution) serves the group. A particle with an
/// empty wall-fluid list is farther than the list range R from every wall particle of its cell
/// (the lists hold the pairs within R + skin and are rebuilt before any pair closes by the
/// skin). Two such particles a distance d apart: every point between them is within d/2 of one
/// of them, so farther than R - d/2 from every wall particle, and every point of a wall triangle
/// lies within the triangle's longest edge L of a wall particle. So when R - d/2 > L the segment
/// does not touch the wall, and the winding number, an integer off the wall, is the same at both
/// ends. Neighbour pairs that pass this test are joined (union-find); in a fresh or flattened
/// cell most of the interior is one group.
struct FarGroups {
    parent: Vec<u32>,
    /// The winding number of each group root, once evaluated (NaN before).
    value: Vec<f64>,
}

impl FarGroups {
    fn new(n: usize) -> FarGroups {
        FarGroups {
            parent: (0..n as u32).collect(),
            value: vec![f64::NAN; n],
        }
    }

    fn root(&mut self, mut i: usize) -> usize {
        while self.parent[i] as usize != i {
            let up = self.parent[self.parent[i] as usize];
            self.parent[i] = up;
            i = up as usize;
        }
        i
    }

    /// Joins the far-from-wall neighbour pairs of cell `c` whose segment cannot touch its wall
    /// (longest triangle edge `l_max`). Without wall-fluid lists nothing is known, nothing joins.
    fn join(&mut self, s: &State, nb: &Neighbourhood, c: usize, l_max: f64) {
        if !nb.want_wf || nb.wf_range <= 0.0 || nb.fw.offsets.is_empty() {
            return;
        }
        let x = &s.fluid.x;
        // R - d/2 > L  <=>  d < 2 (R - L)
        let d_max = 2.0 * (nb.wf_range - l_max);
        if d_max <= 0.0 {
            return;
        }
        for i in s.cells[c].fluid.clone() {
            if !nb.fw.of(i).is_empty() {
                continue;
            }
            for &j in nb.ff.of(i) {
                let j = j as usize;
                if j > i && nb.fw.of(j).is_empty() && (x[i] - x[j]).length() < d_max {
                    let (a, b) = (self.root(i), self.root(j));
                    if a != b {
                        self.parent[a.max(b)] = a.min(b) as u32;
                    }
                }
            }
        }
    }

    /// The winding number of particle `i`'s group, evaluated by `eval` at `i` the first time.
    fn winding_number(&mut self, i: usize, eval: impl FnOnce() -> f64) -> f64 {
        let r = self.root(i);
        if self.value[r].is_nan() {
            self.value[r] = eval();
        }
        self.value[r]
    }
}
