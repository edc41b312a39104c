//! Wall-fluid Lennard-Jones attraction (seed eq. 1 F^a and eq. 2 F^a; docs/model.md 2.5):
//!
//!   F_i = f_0^a [ (r_0/r)^n1 - (r_0/r)^n2 ] / r^2 x_ik   for r_0 <= r < r_c, else 0
//!
//! negative there, so it pulls fluid i and wall particle k of the same cell together; it keeps the
//! wall attached to the fluid as it shrinks. f_0^a [N m] (1e-11 for apple), r_c = 2 r_0 by default.
//! Potential E = E_LJ(max(r, r_0)) - E_LJ(r_c) for r < r_c (constant inside r_0, where it exerts
//! no force).

use super::lj_form::{LjForm, add_wall_fluid, wall_fluid_energy};
use super::{Ctx, ForceTerm, Forces, Needs};

pub struct LjAttraction {
    pub form: LjForm,
    /// Cut-off r_c [m].
    pub rc: f64,
}

impl ForceTerm for LjAttraction {
    fn name(&self) -> &'static str {
        "lj_attraction"
    }
    fn needs(&self) -> Needs {
        Needs {
            wall_fluid: Some(self.rc),
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        add_wall_fluid(ctx, out, &self.form, self.form.r0, self.rc);
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let cut = self.form.energy(self.rc);
        let r0 = self.form.r0;
        Some(wall_fluid_energy(ctx, self.rc, |r| {
            self.form.energy(r.max(r0)) - cut
        }))
    }
}
