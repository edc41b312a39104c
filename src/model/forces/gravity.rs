//! Uniform gravity on the fluid (the dam-break benchmark; the cell model has none):
//!
//!   F_i = m_i g,   g [m/s^2], m_i [kg] -> N.
//!
//! Conservative, with potential E = - sum_i m_i g . x_i.

use super::{Ctx, Field, ForceTerm, Forces, Needs};
use glam::DVec3;
use rayon::prelude::*;

pub struct Gravity {
    pub g: DVec3,
}

impl ForceTerm for Gravity {
    fn name(&self) -> &'static str {
        "gravity"
    }
    fn reads(&self) -> &'static [Field] {
        &[Field::Position, Field::Mass]
    }
    fn needs(&self) -> Needs {
        Needs::default()
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let m = &ctx.state.fluid.m;
        out.fluid
            .par_iter_mut()
            .zip(m.par_iter())
            .with_min_len(1024)
            .for_each(|(f, m)| *f += *m * self.g);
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
