//! Cell-cell Lennard-Jones repulsion across the middle lamella (seed eq. 4, F^rc; docs/model.md 2.10):
//!
//!   F_j = f_0^c [ (r_0c/r)^n1 - (r_0c/r)^n2 ] / r^2 x_jk   for r < r_0c, else 0
//!
//! between wall particles j and k of different cells (all such pairs, not only the pectin pairs);
//! F_k = -F_j. r_0c = t_p / 2 (4 um for apple, "half of the initial pectin layer gap"),
//! f_0^c [N m] = 1e-10 (20x the wall-fluid f_0^r, so cells cannot pass through each other).
//! Potential E = f_0^c [s^n1/n1 - s^n2/n2] - E(r_0c), s = r_0c/r. Only aggregates build it.

use super::lj_form::{LjForm, add_wall_wall, wall_wall_energy};
use super::{Ctx, ForceTerm, Forces, Needs};

pub struct LjCellCell {
    pub form: LjForm,
}

impl ForceTerm for LjCellCell {
    fn name(&self) -> &'static str {
        "lj_cell_cell"
    }
    fn needs(&self) -> Needs {
        Needs {
            wall_cross: Some(self.form.r0),
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        if ctx.wall_forces {
            add_wall_wall(ctx, out, &ctx.nb.wx, &self.form, self.form.r0);
        }
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        Some(wall_wall_energy(ctx, &ctx.nb.wx, &self.form, self.form.r0))
    }
}
