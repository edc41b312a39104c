//! Verlet neighbour lists of a scene with a skin: fluid-fluid pairs within 2 h_ij + skin
//! (h_ij = (h_i + h_j)/2, so with a per-particle h the lists stay as short as the neighbourhoods:
//! one large h does not lengthen every particle's list) and
//! wall-fluid pairs within the LJ range + skin, both searched cell by cell (the seed's SPH and
//! wall-fluid sums never cross cells, so one cell's fluid never looks at another's); when a scene
//! asks for them, non-bonded wall-wall pairs of one cell (self-contact of a folding wall) and
//! wall-wall pairs of different cells (cell-cell repulsion). Rebuilt when some particle has moved
//! half the skin since the last build, or the smoothing length grew into the skin.

use crate::model::neighbours::PairList;
use crate::model::parallel::{self, MaxNonNegative};
use crate::model::state::{CellRange, FluidState, State, WallState};
use glam::DVec3;
use rayon::prelude::*;
use std::ops::Range;

/// The largest displacement of a wall and of a fluid particle since the last list build [m]
/// (NaN if some position is not finite), measured by the drift that moved them, so the stale
/// check needs no pass over the particles of its own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Displacement {
    pub wall: f64,
    pub fluid: f64,
}

/// What a list build was built from: the positions and smoothing lengths at the build, and
/// how many builds there have been (0: none yet, the references empty).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct References {
    pub x_wall: Vec<DVec3>,
    pub x_fluid: Vec<DVec3>,
    pub h: Vec<f64>,
    pub rebuilds: u64,
}

#[derive(Clone, Debug, Default)]
pub struct Neighbourhood {
    /// Fluid i -> fluid j (j != i, same cell).
    pub ff: PairList,
    /// Fluid i -> wall k (same cell).
    pub fw: PairList,
    /// Wall k -> fluid i (the transpose of `fw`).
    pub wf: PairList,
    /// For each entry of `wf`, the position of the same pair in `fw.idx`.
    pub wf_entry: Vec<u32>,
    /// For each entry of `fw`, the fluid particle whose row holds it.
    pub fw_owner: Vec<u32>,
    /// Wall k -> wall j of the same cell, not bonded (empty unless `ww_range > 0`).
    pub ww: PairList,
    /// Wall k -> wall j of another cell (empty unless `wx_range > 0`).
    pub wx: PairList,
    /// Which lists this scene needs.
    pub want_ff: bool,
    pub want_wf: bool,
    /// Ranges of the wall-wall lists without skin [m]; 0 = not searched.
    pub ww_range: f64,
    pub wx_range: f64,
    /// Bonded neighbours of each wall particle, left out of `ww` (sorted rows).
    pub ww_exclude: PairList,
    /// The walls never move (a benchmark tank): their displacement is not checked.
    pub walls_fixed: bool,
    /// Interaction ranges the lists were built for (without skin) [m].
    pub ff_range: f64,
    pub wf_range: f64,
    pub skin: f64,
    x_fluid_ref: Vec<DVec3>,
    x_wall_ref: Vec<DVec3>,
    /// Each fluid particle's h at the last build (its growth eats into the skin).
    h_ref: Vec<f64>,
    pub rebuilds: u64,
}

impl Neighbourhood {
    pub fn new(want_ff: bool, want_wf: bool, wf_range: f64, skin: f64) -> Neighbourhood {
        Neighbourhood {
            want_ff,
            want_wf,
            wf_range,
            skin,
            ..Default::default()
        }
    }

    /// Rebuilds the lists if needed; returns whether it did.
    pub fn update(&mut self, s: &State, support: f64) -> bool {
        self.update_moved(s, support, None, false)
    }

    /// [`Self::update`] with the displacements since the last build already measured (by the
    /// drift, against [`Self::reference_positions`]) and, with `h_fixed`, no h changed since the
    /// build: the check then reads no particle at all.
    pub fn update_moved(
        &mut self,
        s: &State,
        support: f64,
        moved: Option<Displacement>,
        h_fixed: bool,
    ) -> bool {
        if self.rebuilds > 0 && !self.stale(s, support, moved, h_fixed) {
            return false;
        }
        self.build(s, h_max(s), support);
        true
    }

    /// The wall and fluid positions at the last build (empty before the first).
    pub fn reference_positions(&self) -> (&[DVec3], &[DVec3]) {
        (&self.x_wall_ref, &self.x_fluid_ref)
    }

    /// Each fluid particle's h at the last build (empty before the first).
    pub fn reference_h(&self) -> &[f64] {
        &self.h_ref
    }

    /// Builds the lists again from what an earlier build was built from (a checkpoint's
    /// reference positions and h, and its build count), so a resumed run has the lists an
    /// uninterrupted one had: the same rows in the same order (each sorted by index), the same
    /// references for the next stale check. `s` gives the cells and the particle counts.
    pub fn rebuild_from(&mut self, s: &State, refs: References, support: f64) {
        let References {
            x_wall,
            x_fluid,
            h,
            rebuilds,
        } = refs;
        if rebuilds > 0 {
            let at = State {
                wall: WallState {
                    x: x_wall,
                    cell: s.wall.cell.clone(),
                    ..Default::default()
                },
                fluid: FluidState {
                    x: x_fluid,
                    h,
                    cell: s.fluid.cell.clone(),
                    ..Default::default()
                },
                cells: s.cells.clone(),
                ..Default::default()
            };
            self.build(&at, h_max(&at), support);
        }
        self.rebuilds = rebuilds;
    }

    /// Rebuilds the lists now (benchmarks time the build with this).
    pub fn force_rebuild(&mut self, s: &State, support: f64) {
        self.build(s, h_max(s), support);
    }

    fn stale(&self, s: &State, support: f64, moved: Option<Displacement>, h_fixed: bool) -> bool {
        // unmeasured (a force evaluation outside a step): wall and fluid side by side, one
        // fork-join instead of two in a row; fixed walls never move
        let fixed = self.walls_fixed;
        let Displacement { wall, fluid } = moved.unwrap_or_else(|| {
            let (wall, fluid) = rayon::join(
                || (!fixed).then(|| max_displacement(&s.wall.x, &self.x_wall_ref)),
                || max_displacement(&s.fluid.x, &self.x_fluid_ref),
            );
            Displacement {
                wall: wall.unwrap_or(0.0),
                fluid,
            }
        });
        let d = nan_max(fluid, if fixed { 0.0 } else { wall });
        // a pair's support 2 h_ij grows by at most 2 x the largest growth of one h
        let dh = if h_fixed {
            0.0
        } else {
            let dh = s.fluid.h.par_iter().zip(self.h_ref.par_iter());
            dh.with_min_len(4096)
                .map(|(h, hr)| h - hr)
                .reduce(|| 0.0, nan_max)
        };
        let growth = support * dh.max(0.0);
        // a non-finite displacement also forces a rebuild (the monitors then end the run)
        let margin = 2.0 * d + growth;
        margin >= self.skin || margin.is_nan()
    }

    fn build(&mut self, s: &State, h_max: f64, support: f64) {
        let wc = &s.wall.cell;
        let blocks = |q: fn(&CellRange) -> Range<usize>, p: fn(&CellRange) -> Range<usize>| {
            s.cells.iter().map(|c| (q(c), p(c))).collect::<Vec<_>>()
        };
        let fluid = |c: &CellRange| c.fluid.clone();
        let wall = |c: &CellRange| c.wall.clone();
        self.ff_range = support * h_max;
        let empty = |n: usize| PairList {
            offsets: vec![0; n + 1],
            idx: vec![],
        };
        let (skin, ff_range, ww_range, wx_range) =
            (self.skin, self.ff_range, self.ww_range, self.wx_range);
        let (want_ff, want_wf, wf_range) = (self.want_ff, self.want_wf, self.wf_range);
        let Neighbourhood {
            ff,
            fw,
            wf,
            wf_entry,
            fw_owner,
            ww,
            wx,
            ww_exclude: excl,
            ..
        } = self;
        // every list is rebuilt into its old storage (PairList::rebuild): no allocation, no
        // page faults; a list a scene does not search is empty, one row per particle
        let fluid_fluid = || {
            if want_ff {
                let (x, h) = (&s.fluid.x, &s.fluid.h);
                ff.rebuild_blocks(x, x, &blocks(fluid, fluid), ff_range + skin, |i, j| {
                    let reach = support * 0.5 * (h[i] + h[j]) + skin;
                    i != j && (x[i] - x[j]).length_squared() < reach * reach
                });
            } else {
                *ff = empty(s.n_fluid());
            }
        };
        let wall_wall = || {
            if ww_range > 0.0 {
                let x = &s.wall.x;
                ww.rebuild_blocks(x, x, &blocks(wall, wall), ww_range + skin, |k, j| {
                    k != j
                        && (excl.idx.is_empty() || excl.of(k).binary_search(&(j as u32)).is_err())
                });
            } else {
                *ww = empty(s.n_wall());
            }
            if wx_range > 0.0 {
                let x = &s.wall.x;
                wx.rebuild(x, x, wx_range + skin, |k, j| wc[k] != wc[j]);
            } else {
                *wx = empty(s.n_wall());
            }
        };
        let fluid_wall = || {
            if want_wf {
                fw.rebuild_blocks(
                    &s.fluid.x,
                    &s.wall.x,
                    &blocks(fluid, wall),
                    wf_range + skin,
                    |_, _| true,
                );
                let fw = &*fw;
                rayon::join(
                    || (*wf, *wf_entry) = fw.transpose_with_entries(s.n_wall()),
                    || *fw_owner = fw.owners(),
                );
            } else {
                *fw = empty(s.n_fluid());
                *wf = empty(s.n_wall());
                wf_entry.clear();
                fw_owner.clear();
            }
        };
        // the lists side by side: each build's serial parts (its cell grid's counting sort, the
        // fluid-wall transpose) then overlap another's parallel search
        rayon::join(fluid_fluid, || rayon::join(wall_wall, fluid_wall));
        self.x_fluid_ref.clone_from(&s.fluid.x);
        self.x_wall_ref.clone_from(&s.wall.x);
        self.h_ref.clone_from(&s.fluid.h);
        self.rebuilds += 1;
    }
}

/// max |now_i - then_i| [m] over the shorter of the two, NaN if any difference is not finite.
/// A maximum is exact whatever the split, so each chunk's is folded in as the drift folds its
/// own (`integrator::kick_drift`).
pub(crate) fn max_displacement(now: &[DVec3], then: &[DVec3]) -> f64 {
    let d2 = MaxNonNegative::new();
    parallel::for_each_chunk(now.len().min(then.len()), |r| {
        let m = r.fold(0.0, |m, i| nan_max(m, (now[i] - then[i]).length_squared()));
        d2.fold(m);
    });
    d2.get().sqrt()
}

/// The larger of two numbers, NaN if either is (f64::max would drop the NaN).
pub(crate) fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// The largest fluid smoothing length [m].
fn h_max(s: &State) -> f64 {
    s.fluid.h.iter().copied().fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rng::SplitMix64;
    use crate::model::state::{CellRange, FluidState, WallState};

    fn cloud(rng: &mut SplitMix64, n: usize) -> Vec<DVec3> {
        (0..n)
            .map(|_| DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 10.0)
            .collect()
    }

    /// One cell of wall particles at `wall` and fluid at `fluid` with smoothing lengths `h`.
    fn one_cell(wall: Vec<DVec3>, fluid: Vec<DVec3>, h: Vec<f64>) -> State {
        let (nw, nf) = (wall.len(), fluid.len());
        State {
            wall: WallState {
                x: wall,
                cell: vec![0; nw],
                ..Default::default()
            },
            fluid: FluidState {
                x: fluid,
                h,
                cell: vec![0; nf],
                ..Default::default()
            },
            cells: vec![CellRange {
                wall: 0..nw,
                fluid: 0..nf,
            }],
            ..Default::default()
        }
    }

    #[test]
    fn the_drift_measured_stale_check_decides_as_the_full_one() {
        let mut rng = SplitMix64::new(11);
        let (nw, nf) = (150, 250);
        let mut s = one_cell(cloud(&mut rng, nw), cloud(&mut rng, nf), vec![0.6; nf]);
        let (support, skin) = (2.0, 0.4);
        let mut nb = Neighbourhood::new(true, true, 1.0, skin);
        assert!(nb.update(&s, support), "the first update builds");
        let built = s.clone();
        // one particle moved by a fraction of the skin (the threshold is half the skin), the
        // others jiggled well inside it; wall and fluid in turn, and a non-finite position
        for (trial, frac) in [0.1, 0.45, 0.4999, 0.5, 0.5001, 0.8, f64::NAN]
            .into_iter()
            .enumerate()
        {
            for wall in [false, true] {
                s.clone_from(&built);
                for x in s.wall.x.iter_mut().chain(s.fluid.x.iter_mut()) {
                    *x += DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.05 * skin;
                }
                let moved = if wall { &mut s.wall.x } else { &mut s.fluid.x };
                let k = trial * 17 % moved.len();
                moved[k] = built_x(&built, wall, k) + DVec3::new(0.6, 0.0, -0.8) * frac * skin;
                let (rw, rf) = nb.reference_positions();
                let d = Displacement {
                    wall: max_displacement(&s.wall.x, rw),
                    fluid: max_displacement(&s.fluid.x, rf),
                };
                let full = nb.stale(&s, support, None, false);
                assert_eq!(nb.stale(&s, support, Some(d), true), full, "{frac} {wall}");
                assert_eq!(nb.stale(&s, support, Some(d), false), full, "{frac} {wall}");
                // exactly at the threshold the rounding of |x - x_ref| decides; both agree anyway
                if frac != 0.5 {
                    assert_eq!(full, frac >= 0.5 || frac.is_nan(), "{frac} {wall}");
                }
            }
        }
    }

    #[test]
    fn lists_rebuilt_from_their_references_are_the_lists_built_there() {
        let mut rng = SplitMix64::new(5);
        let (nw, nf) = (120, 200);
        let h: Vec<f64> = (0..nf).map(|_| 0.5 + 0.2 * rng.uniform()).collect();
        let mut s = one_cell(cloud(&mut rng, nw), cloud(&mut rng, nf), h);
        let mut nb = Neighbourhood::new(true, true, 1.0, 0.4);
        nb.ww_range = 0.8;
        nb.update(&s, 2.0);
        nb.update(&s, 2.0);
        // the particles moved on inside the skin (no rebuild): the lists are still the old ones
        for x in s.wall.x.iter_mut().chain(s.fluid.x.iter_mut()) {
            *x += DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.05;
        }
        assert!(!nb.update(&s, 2.0));
        let (w, f) = nb.reference_positions();
        let refs = References {
            x_wall: w.to_vec(),
            x_fluid: f.to_vec(),
            h: nb.reference_h().to_vec(),
            rebuilds: nb.rebuilds,
        };
        let mut again = Neighbourhood::new(true, true, 1.0, 0.4);
        again.ww_range = 0.8;
        again.rebuild_from(&s, refs, 2.0);
        let rows = |n: &Neighbourhood| {
            [&n.ff, &n.fw, &n.wf, &n.ww, &n.wx].map(|l| (l.offsets.clone(), l.idx.clone()))
        };
        assert_eq!(rows(&again), rows(&nb));
        assert_eq!(
            (
                &again.wf_entry,
                &again.fw_owner,
                again.rebuilds,
                again.ff_range
            ),
            (&nb.wf_entry, &nb.fw_owner, nb.rebuilds, nb.ff_range)
        );
        assert_eq!(again.reference_positions(), nb.reference_positions());
        assert_eq!(again.reference_h(), nb.reference_h());
        assert!(nb.ff.idx.len() > nf && !nb.fw.idx.is_empty() && !nb.ww.idx.is_empty());
    }

    fn built_x(s: &State, wall: bool, k: usize) -> DVec3 {
        if wall { s.wall.x[k] } else { s.fluid.x[k] }
    }
}
