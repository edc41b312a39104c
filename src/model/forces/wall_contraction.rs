//! Wall contraction during drying (seed eq. 2, F^c; docs/model.md 2.9, 0.6, 0.7), both readings:
//!
//!   rest_length (WC-1, default): every bond's rest length shrinks to l0 (1 - eps_b),
//!     eps_b = min(0.8, beta_wc (1 - X/X0) xi_b), i.e. an extra bond force
//!     F_k = - sum_{j in bonds(k)} k_s eps_b l0_kj e_kj           (E = sum_b k_s eps_b l0_b r_b)
//!   normal_pressure (WC-3): an inward pressure p_c = k_wc (1 - X/X0) on the wall,
//!     F_k = - p_c dV/dx_k,  dV/dx_k = (1/3) sum of the area vectors of k's triangles (E = p_c V)
//!
//! beta_wc [-], xi_b the per-bond multiplier (1 = uniform), k_wc [Pa]. Zero in the fresh state
//! (X/X0 = 1); grows as the cell dries. The cap 0.8 keeps rest lengths positive.

use super::{Ctx, ForceTerm, Forces, Needs, gather};
use crate::model::params::WcModel;
use glam::DVec3;

pub struct WallContraction {
    pub model: WcModel,
    pub k_s: f64,
    pub beta: f64,
    pub k_wc: f64,
}

impl WallContraction {
    /// Contraction strain of bond b at dryness x_over_x0.
    #[inline]
    pub fn strain(&self, x_over_x0: f64, xi: f64) -> f64 {
        (self.beta * (1.0 - x_over_x0) * xi).clamp(0.0, 0.8)
    }

    fn pressure(&self, x_over_x0: f64) -> f64 {
        self.k_wc * (1.0 - x_over_x0)
    }
}

impl ForceTerm for WallContraction {
    fn name(&self) -> &'static str {
        "wall_contraction"
    }
    fn needs(&self) -> Needs {
        Needs::default()
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let x = &ctx.state.wall.x;
        let t = ctx.topo;
        let xx0 = ctx.x_over_x0;
        if xx0 >= 1.0 {
            return;
        }
        match self.model {
            WcModel::RestLength => gather(&mut out.wall, |k| {
                let mut acc = DVec3::ZERO;
                for &(j, b) in t.adjacency.of(k) {
                    let b = b as usize;
                    let e = (x[k] - x[j as usize]).normalize_or_zero();
                    acc -= self.k_s * self.strain(xx0, t.wc_xi[b]) * t.l0[b] * e;
                }
                acc
            }),
            WcModel::NormalPressure => {
                let pc = self.pressure(xx0);
                for tri in &t.triangles {
                    let [a, b, c] = tri.map(|i| x[i as usize]);
                    let area_vec = 0.5 * (b - a).cross(c - a);
                    for &v in tri {
                        out.wall[v as usize] -= pc / 3.0 * area_vec;
                    }
                }
            }
        }
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let x = &ctx.state.wall.x;
        let t = ctx.topo;
        let xx0 = ctx.x_over_x0;
        Some(match self.model {
            WcModel::RestLength => t
                .bonds
                .iter()
                .enumerate()
                .map(|(b, &[i, j])| {
                    let r = (x[i as usize] - x[j as usize]).length();
                    self.k_s * self.strain(xx0, t.wc_xi[b]) * t.l0[b] * r
                })
                .sum(),
            WcModel::NormalPressure => {
                self.pressure(xx0) * crate::model::measure::enclosed_volume(x, &t.triangles)
            }
        })
    }
}
