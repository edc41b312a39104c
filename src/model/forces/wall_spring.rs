//! Wall stiff force (seed eq. 2, F^e; docs/model.md 2.6): harmonic bonds of the triangulated network,
//!
//!   E_kj = k_s (r_kj - l0_kj)^2 / 2,   F_k = - sum_{j in bonds(k)} k_s (r_kj - l0_kj) x_kj / r_kj
//!
//! k_s [N/m] from G and t (default 4 G t / sqrt 3 = 249 N/m), l0 = initial bond length [m].
//! The contraction of the rest length during drying is a separate term (wall_contraction).

use super::{Ctx, ForceTerm, Forces, Needs, gather};
use glam::DVec3;

pub struct WallSpring {
    pub k_s: f64,
}

impl ForceTerm for WallSpring {
    fn name(&self) -> &'static str {
        "wall_spring"
    }
    fn needs(&self) -> Needs {
        Needs::default()
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let x = &ctx.state.wall.x;
        let (adj, l0) = (&ctx.topo.adjacency, &ctx.topo.l0);
        let k_s = self.k_s;
        gather(&mut out.wall, |k| {
            let mut acc = DVec3::ZERO;
            for &(j, b) in adj.of(k) {
                let d = x[k] - x[j as usize];
                let r = d.length();
                acc -= (k_s * (r - l0[b as usize]) / r) * d;
            }
            acc
        });
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let x = &ctx.state.wall.x;
        let t = ctx.topo;
        Some(
            t.bonds
                .iter()
                .zip(&t.l0)
                .map(|(&[a, b], l0)| {
                    let s = (x[a as usize] - x[b as usize]).length() - l0;
                    0.5 * self.k_s * s * s
                })
                .sum(),
        )
    }
}
