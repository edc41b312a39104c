//! Wall-wall self-contact repulsion of one cell (docs/model.md 2.17, 0.7): the folds of a drying wall
//! must not pass through each other. The same Lennard-Jones form as the wall-fluid repulsion,
//!
//!   F_k = f_0 [ (r_c/r)^n1 - (r_c/r)^n2 ] / r^2 x_kj   for r < r_c, else 0,   F_j = -F_k
//!
//! between non-bonded wall particles k, j of the same cell, with f_0 = f_0^r [N m] and
//! r_c = fraction x the current mean rest length [m], which shrinks with the rest-length
//! contraction: r_c = fraction x mean(l0) x (1 - min(0.8, beta_wc (1 - X/X0))) (docs/model.md 0.7:
//! fraction 0.5). Potential E = f_0 [s^n1/n1 - s^n2/n2] - E(r_c), s = r_c/r.

use super::lj_form::{LjForm, add_wall_wall, wall_wall_energy};
use super::{Ctx, ForceTerm, Forces, Needs};

pub struct LjWallWall {
    /// f_0 and exponents; `r0` is the range at X/X0 = 1.
    pub form: LjForm,
    /// beta_wc of the rest-length contraction (0 when the rest lengths do not contract).
    pub beta: f64,
}

impl LjWallWall {
    /// The form at the current dryness (its r_0 shrinks with the mean rest length).
    pub fn form_at(&self, x_over_x0: f64) -> LjForm {
        let shrink = 1.0 - (self.beta * (1.0 - x_over_x0)).clamp(0.0, 0.8);
        LjForm {
            r0: self.form.r0 * shrink,
            ..self.form
        }
    }
}

impl ForceTerm for LjWallWall {
    fn name(&self) -> &'static str {
        "lj_wall_wall"
    }
    fn needs(&self) -> Needs {
        Needs {
            wall_self: Some(self.form.r0),
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        if ctx.wall_forces {
            let form = self.form_at(ctx.x_over_x0);
            add_wall_wall(ctx, out, &ctx.nb.ww, &form, form.r0);
        }
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let form = self.form_at(ctx.x_over_x0);
        Some(wall_wall_energy(ctx, &ctx.nb.ww, &form, form.r0))
    }
}
