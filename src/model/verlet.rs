//! Verlet neighbour lists of a scene with a skin: fluid-fluid pairs within 2 h_max + skin and
//! wall-fluid pairs within the LJ range + skin, both within one cell only (the seed's SPH and
//! wall-fluid sums never cross cells). Rebuilt when some particle has moved half the skin since
//! the last build, or the smoothing length grew into the skin.

use crate::model::neighbours::PairList;
use crate::model::state::State;
use glam::DVec3;
use rayon::prelude::*;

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
    /// Which lists this scene needs.
    pub want_ff: bool,
    pub want_wf: bool,
    /// Interaction ranges the lists were built for (without skin) [m].
    pub ff_range: f64,
    pub wf_range: f64,
    pub skin: f64,
    x_fluid_ref: Vec<DVec3>,
    x_wall_ref: Vec<DVec3>,
    h_max_ref: f64,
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
        let h_max = h_max(s);
        if !self.x_fluid_ref.is_empty() && !self.stale(s, h_max, support) {
            return false;
        }
        self.build(s, h_max, support);
        true
    }

    /// Rebuilds the lists now (benchmarks time the build with this).
    pub fn force_rebuild(&mut self, s: &State, support: f64) {
        self.build(s, h_max(s), support);
    }

    fn stale(&self, s: &State, h_max: f64, support: f64) -> bool {
        // a maximum is exact whatever the split, so this reduction may run in parallel
        let max_disp = |now: &[DVec3], then: &[DVec3]| {
            now.par_iter()
                .zip(then.par_iter())
                .with_min_len(4096)
                .map(|(a, b)| (*a - *b).length_squared())
                .reduce(|| 0.0, nan_max)
                .sqrt()
        };
        let d = nan_max(
            max_disp(&s.fluid.x, &self.x_fluid_ref),
            max_disp(&s.wall.x, &self.x_wall_ref),
        );
        let growth = support * (h_max - self.h_max_ref).max(0.0);
        // a non-finite displacement also forces a rebuild (the monitors then end the run)
        let margin = 2.0 * d + growth;
        margin >= self.skin || margin.is_nan()
    }

    fn build(&mut self, s: &State, h_max: f64, support: f64) {
        let (fc, wc) = (&s.fluid.cell, &s.wall.cell);
        self.ff_range = support * h_max;
        if self.want_ff {
            self.ff = PairList::build(&s.fluid.x, &s.fluid.x, self.ff_range + self.skin, |i, j| {
                i != j && fc[i] == fc[j]
            });
        }
        if self.want_wf {
            self.fw = PairList::build(&s.fluid.x, &s.wall.x, self.wf_range + self.skin, |i, k| {
                fc[i] == wc[k]
            });
            (self.wf, self.wf_entry) = self.fw.transpose_with_entries(s.n_wall());
            self.fw_owner = self.fw.owners();
        } else {
            self.fw = PairList {
                offsets: vec![0; s.n_fluid() + 1],
                idx: vec![],
            };
            self.wf = PairList {
                offsets: vec![0; s.n_wall() + 1],
                idx: vec![],
            };
            self.wf_entry.clear();
            self.fw_owner.clear();
        }
        if !self.want_ff {
            self.ff = PairList {
                offsets: vec![0; s.n_fluid() + 1],
                idx: vec![],
            };
        }
        self.x_fluid_ref = s.fluid.x.clone();
        self.x_wall_ref = s.wall.x.clone();
        self.h_max_ref = h_max;
        self.rebuilds += 1;
    }
}

/// The larger of two numbers, NaN if either is (f64::max would drop the NaN).
fn nan_max(a: f64, b: f64) -> f64 {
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
