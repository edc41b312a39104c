//! Wall-fluid Lennard-Jones repulsion (seed eq. 1 F^rw and eq. 2 F^r, the same pair force;
//! docs/model.md 2.5):
//!
//!   F_i = f_0^r [ (r_0/r)^n1 - (r_0/r)^n2 ] / r^2 x_ik   for r < r_0, else 0
//!
//! between fluid i and wall particle k of the same cell; F_k = -F_i. f_0^r [N m] (5e-12 for apple),
//! r_0 = 1.0 x the mean wall-bond length by default (docs/model.md 0.5 item 1: 0.7 leaks).
//! Potential E = f_0 [s^n1/n1 - s^n2/n2] - E(r_0), s = r_0/r.

use super::lj_form::{LjForm, add_wall_fluid, wall_fluid_energy};
use super::{Ctx, ForceTerm, Forces, Needs};

pub struct LjRepulsion {
    pub form: LjForm,
}

impl ForceTerm for LjRepulsion {
    fn name(&self) -> &'static str {
        "lj_repulsion"
    }
    fn needs(&self) -> Needs {
        Needs {
            wall_fluid: Some(self.form.r0),
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        add_wall_fluid(ctx, out, &self.form, 0.0, self.form.r0);
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let cut = self.form.energy(self.form.r0);
        Some(wall_fluid_energy(ctx, self.form.r0, |r| {
            self.form.energy(r) - cut
        }))
    }
}
