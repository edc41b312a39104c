//! The wall-fluid LJ repulsion (lj_repulsion.rs) and attraction (lj_attraction.rs) in one pass
//! (seed eqs. 1 and 2, F^r + F^a; docs/model.md 2.5):
//!
//!   F_i = f_0^r [ (r_0/r)^n1 - (r_0/r)^n2 ] / r^2 x_ik   for r < r_0
//!   F_i = f_0^a [ (r_0/r)^n1 - (r_0/r)^n2 ] / r^2 x_ik   for r_0 <= r < r_c,   F_k = -F_i
//!
//! A pair lies in one range or the other, so it costs one evaluation of the LJ form with f_0
//! chosen by range, instead of one pass per term over the same lists. The two single-term files
//! stay the reference: a test holds this pass equal to their sum. f_0 [N m], r [m] -> N.

use super::lj_form::{LjForm, add_wall_fluid_pairs, wall_fluid_energy};
use super::{Ctx, ForceTerm, Forces, Needs};

pub struct LjWallFluid {
    /// The repulsion's form (f_0^r, r_0, n1, n2).
    pub repulsion: LjForm,
    /// f_0^a [N m]; the attraction shares r_0 and the exponents.
    pub attraction_f0: f64,
    /// Attraction cut-off r_c [m].
    pub rc: f64,
}

impl ForceTerm for LjWallFluid {
    fn name(&self) -> &'static str {
        "lj_wall_fluid"
    }
    fn needs(&self) -> Needs {
        Needs {
            wall_fluid: Some(self.rc.max(self.repulsion.r0)),
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let unit = LjForm {
            f0: 1.0,
            ..self.repulsion
        };
        let (r02, rc2) = (unit.r0 * unit.r0, self.rc * self.rc);
        let (f_r, f_a) = (self.repulsion.f0, self.attraction_f0);
        add_wall_fluid_pairs(ctx, out, |r2| {
            // one form in both ranges: f_0^r inside r_0, f_0^a out to r_c, zero beyond
            let f0 = if r2 < r02 {
                f_r
            } else if r2 < rc2 {
                f_a
            } else {
                0.0
            };
            if r2 > 0.0 { f0 * unit.scalar(r2) } else { 0.0 }
        });
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let rep = self.repulsion;
        let att = LjForm {
            f0: self.attraction_f0,
            ..rep
        };
        let (cut_r, cut_a) = (rep.energy(rep.r0), att.energy(self.rc));
        Some(wall_fluid_energy(ctx, self.rc.max(rep.r0), |r| {
            let e_r = if r < rep.r0 {
                rep.energy(r) - cut_r
            } else {
                0.0
            };
            let e_a = if r < self.rc {
                att.energy(r.max(rep.r0)) - cut_a
            } else {
                0.0
            };
            e_r + e_a
        }))
    }
}
