//! A prescribed internal pressure on the wall (validation scenes: the wall alone under a known
//! load, docs/model.md 7 item 4):
//!
//!   F_k = P dV/dx_k,   dV/dx_k = (1/3) sum of the area vectors of k's triangles   (E = -P V)
//!
//! P [Pa] outward; V the volume the cell's outward triangles enclose. Exactly the work-conjugate
//! of the volume, so the equilibrium minimises E_wall - P V.

use super::{Ctx, ForceTerm, Forces, Needs};

pub struct PrescribedPressure {
    pub pressure: f64,
}

impl ForceTerm for PrescribedPressure {
    fn name(&self) -> &'static str {
        "prescribed_pressure"
    }
    fn needs(&self) -> Needs {
        Needs::default()
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let x = &ctx.state.wall.x;
        for tri in &ctx.topo.triangles {
            let [a, b, c] = tri.map(|i| x[i as usize]);
            let area_vec = 0.5 * (b - a).cross(c - a);
            for &v in tri {
                out.wall[v as usize] += self.pressure / 3.0 * area_vec;
            }
        }
    }
    fn energy(&self, ctx: &Ctx) -> Option<f64> {
        let x = &ctx.state.wall.x;
        Some(-self.pressure * crate::model::measure::enclosed_volume(x, &ctx.topo.triangles))
    }
}
