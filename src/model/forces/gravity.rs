//! Uniform gravity on the fluid (the dam-break benchmark; the cell model has none):
//!
//!   F_i = m_i g,   g [m/s^2], m_i [kg] -> N.
//!
//! Conservative, with potential E = - sum_i m_i g . x_i.

use super::{Ctx, ForceTerm, Forces, Needs};
use glam::DVec3;

pub struct Gravity {
    pub g: DVec3,
}

impl ForceTerm for Gravity {
    fn name(&self) -> &'static str {
        "gravity"
    }
    fn needs(&self) -> Needs {
        Needs::default()
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let m = &ctx.state.fluid.m;
        crate::model::parallel::for_each_mut(&mut out.fluid, |i, f| *f += m[i] * self.g);
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let f = &ctx.state.fluid;
        Some(
            -f.x.iter()
                .zip(&f.m)
                .map(|(x, m)| m * self.g.dot(*x))
                .sum::<f64>(),
        )
    }
}
