//! Wall damping (seed eq. 2, F^d; docs/model.md 2.7), pairwise over the bonds:
//!
//!   full:        F_k = - gamma sum_{j in bonds(k)} (v_k - v_j)
//!   along_bond:  F_k = - gamma sum_j ((v_k - v_j) . e_kj) e_kj
//!
//! gamma [N s/m] (5e-6 for apple: about 0.5 of one bond's critical damping); v the predicted
//! velocities. Dissipative; pairwise, so it conserves momentum. Its stiffness sets the binding
//! time-step limit dt < m_w / (lambda_max gamma) (docs/model.md 0.5 item 3).

use super::{Ctx, ForceTerm, Forces, Needs, gather};
use crate::model::params::DampingModel;
use glam::DVec3;

pub struct WallDamping {
    pub gamma: f64,
    pub model: DampingModel,
}

impl ForceTerm for WallDamping {
    fn name(&self) -> &'static str {
        "wall_damping"
    }
    fn needs(&self) -> Needs {
        Needs::default()
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let (x, v) = (&ctx.state.wall.x, &ctx.state.wall.v_pred);
        let adj = &ctx.topo.adjacency;
        let (gamma, model) = (self.gamma, self.model);
        gather(&mut out.wall, |k| {
            let mut acc = DVec3::ZERO;
            for &(j, _) in adj.of(k) {
                let dv = v[k] - v[j as usize];
                acc -= match model {
                    DampingModel::Full => dv,
                    DampingModel::AlongBond => {
                        let e = (x[k] - x[j as usize]).normalize_or_zero();
                        dv.dot(e) * e
                    }
                };
            }
            gamma * acc
        });
    }
}
