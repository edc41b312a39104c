//! Pectin-layer springs between neighbouring cells (seed eq. 3, F^e,pectin; docs/model.md 2.10):
//!
//!   F_j = -k_p (r_jk - d0_jk) x_jk / r_jk,   F_k = -F_j
//!
//! between wall particle j of one cell and its partner k on the neighbouring cell, pairs chosen
//! once before inflation (`pectin_pairs`: within d_pair, greedy by distance, one partner per
//! particle), d0 their initial gap [m]. k_p [N/m] = 1 for apple. Acts in tension and compression.
//! Potential E = k_p (r - d0)^2 / 2 per pair.

use super::{Ctx, ForceTerm, Forces, Needs, gather};
use glam::DVec3;

pub struct PectinSpring {
    pub k_p: f64,
    /// Per wall particle: its partner and the pair's rest gap d0 [m], if it has one.
    pub partner: Vec<Option<(u32, f64)>>,
}

impl PectinSpring {
    pub fn pairs(&self) -> usize {
        self.partner.iter().flatten().count() / 2
    }
}

/// One-to-one pairs (j, k, distance) between wall particles of different cells within `d_pair`:
/// every candidate pair sorted by distance, then taken greedily when neither end has a partner.
pub fn pectin_pairs(x: &[DVec3], cell: &[u32], d_pair: f64) -> Vec<(u32, u32, f64)> {
    let list =
        crate::model::neighbours::PairList::build(x, x, d_pair, |j, k| j < k && cell[j] != cell[k]);
    let mut cand: Vec<(f64, u32, u32)> = (0..x.len())
        .flat_map(|j| {
            list.of(j)
                .iter()
                .map(move |&k| ((x[j] - x[k as usize]).length(), j as u32, k))
        })
        .filter(|(r, _, _)| *r <= d_pair)
        .collect();
    cand.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    let mut taken = vec![false; x.len()];
    let mut out = Vec::new();
    for (r, j, k) in cand {
        if !taken[j as usize] && !taken[k as usize] {
            taken[j as usize] = true;
            taken[k as usize] = true;
            out.push((j, k, r));
        }
    }
    out
}

impl PectinSpring {
    pub fn new(k_p: f64, n_wall: usize, pairs: &[(u32, u32, f64)]) -> PectinSpring {
        let mut partner = vec![None; n_wall];
        for &(j, k, d0) in pairs {
            partner[j as usize] = Some((k, d0));
            partner[k as usize] = Some((j, d0));
        }
        PectinSpring { k_p, partner }
    }
}

impl ForceTerm for PectinSpring {
    fn name(&self) -> &'static str {
        "pectin_spring"
    }
    fn needs(&self) -> Needs {
        Needs::default()
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        if !ctx.wall_forces {
            return;
        }
        let x = &ctx.state.wall.x;
        gather(&mut out.wall, |j| match self.partner[j] {
            Some((k, d0)) => {
                let d = x[j] - x[k as usize];
                let r = d.length();
                if r > 0.0 {
                    -self.k_p * (r - d0) / r * d
                } else {
                    DVec3::ZERO
                }
            }
            None => DVec3::ZERO,
        });
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let x = &ctx.state.wall.x;
        Some(
            self.partner
                .iter()
                .enumerate()
                .filter_map(|(j, p)| p.filter(|(k, _)| *k as usize > j).map(|(k, d0)| (j, k, d0)))
                .map(|(j, k, d0)| {
                    let r = (x[j] - x[k as usize]).length();
                    0.5 * self.k_p * (r - d0) * (r - d0)
                })
                .sum(),
        )
    }
}
