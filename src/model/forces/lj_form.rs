//! The Lennard-Jones-type pair form shared by the wall-fluid repulsion and attraction (and, in
//! aggregates, the cell-cell repulsion): the Monaghan (1994) / Liu & Liu (2003) boundary force
//! (docs/model.md 2.5, seed eq. 4)
//!
//!   f(r) = f_0 [ (r_0/r)^n1 - (r_0/r)^n2 ] / r^2,   F_a = f(r_ab) x_ab,  F_b = -F_a
//!
//! f_0 in N m (the seed prints N/m; see docs/model.md 5 item 1). Its potential, with
//! dE/dr = -f(r) r, is E(r) = f_0 [ (r_0/r)^n1 / n1 - (r_0/r)^n2 / n2 ].

#[derive(Clone, Copy, Debug)]
pub struct LjForm {
    pub f0: f64,
    pub r0: f64,
    pub n1: i32,
    pub n2: i32,
}

impl LjForm {
    /// The scalar f(r) [N/m] such that the force on a is f x_ab.
    #[inline(always)]
    pub fn scalar(&self, r2: f64) -> f64 {
        let inv_r2 = 1.0 / r2;
        let s2 = self.r0 * self.r0 * inv_r2;
        // the published exponent pairs by multiplication (a powi is a libm call per pair)
        let (a, b) = match (self.n1, self.n2) {
            (12, 6) => {
                let s6 = s2 * s2 * s2;
                (s6 * s6, s6)
            }
            (12, 4) => {
                let s4 = s2 * s2;
                (s4 * s4 * s4, s4)
            }
            _ => (powi_half(s2, self.n1), powi_half(s2, self.n2)),
        };
        self.f0 * (a - b) * inv_r2
    }

    /// E(r) [J].
    pub fn energy(&self, r: f64) -> f64 {
        let s = self.r0 / r;
        self.f0 * (s.powi(self.n1) / self.n1 as f64 - s.powi(self.n2) / self.n2 as f64)
    }
}

/// s2^(n/2) for even n by repeated multiplication (the common (12,6) case), powf otherwise.
#[inline(always)]
fn powi_half(s2: f64, n: i32) -> f64 {
    if n % 2 == 0 {
        s2.powi(n / 2)
    } else {
        s2.powf(n as f64 / 2.0)
    }
}

use super::{Ctx, Forces, gather, scratch_prefix};
use glam::DVec3;

/// Adds f(r) x_ab for every wall-fluid pair of one cell with r_lo <= r < r_hi, on both sides.
pub(crate) fn add_wall_fluid(ctx: &Ctx, out: &mut Forces, form: &LjForm, r_lo: f64, r_hi: f64) {
    let (lo2, hi2) = (r_lo * r_lo, r_hi * r_hi);
    add_wall_fluid_pairs(ctx, out, |r2| {
        if r2 >= lo2 && r2 < hi2 && r2 > 0.0 {
            form.scalar(r2)
        } else {
            0.0
        }
    });
}

/// Adds `f(r^2) x_ik` to fluid i and its opposite to wall particle k for every listed
/// wall-fluid pair. Each pair is evaluated once: the fluid side gathers over its wall neighbours
/// and keeps each pair force in `out.scratch`; the wall side then sums those along the transposed
/// lists. Both sums run in a fixed order, and the pair forces are exactly opposite.
pub(crate) fn add_wall_fluid_pairs(ctx: &Ctx, out: &mut Forces, f: impl Fn(f64) -> f64 + Sync) {
    let (xf, xw) = (&ctx.state.fluid.x, &ctx.state.wall.x);
    let nb = ctx.nb;
    let fw = &nb.fw;
    if !ctx.wall_forces {
        // fixed walls (a benchmark tank): only the few fluid particles near them have pairs,
        // so the rows without any are skipped rather than read and written back unchanged
        crate::model::parallel::for_each_mut(&mut out.fluid, |i, o| {
            let row = fw.of(i);
            if row.is_empty() {
                return;
            }
            let xi = xf[i];
            let mut acc = DVec3::ZERO;
            for &k in row {
                let d = xi - xw[k as usize];
                acc += f(d.length_squared()) * d;
            }
            *o += acc;
        });
        return;
    }
    let mut pair_buf = std::mem::take(&mut out.scratch);
    let pair = scratch_prefix(&mut pair_buf, fw.total(), DVec3::ZERO);
    let owner = &nb.fw_owner;
    crate::model::parallel::for_each_mut(pair, |e, slot| {
        let d = xf[owner[e] as usize] - xw[fw.idx[e] as usize];
        *slot = f(d.length_squared()) * d;
    });
    gather(&mut out.fluid, |i| {
        let (a, b) = (fw.offsets[i] as usize, fw.offsets[i + 1] as usize);
        pair[a..b].iter().sum()
    });
    let (wf, entry) = (&nb.wf, &nb.wf_entry);
    gather(&mut out.wall, |k| {
        let (a, b) = (wf.offsets[k] as usize, wf.offsets[k + 1] as usize);
        -entry[a..b].iter().map(|&e| pair[e as usize]).sum::<DVec3>()
    });
    out.scratch = pair_buf;
}

/// Sum over wall-fluid pairs of `e(r)` for r < r_hi.
pub(crate) fn wall_fluid_energy(ctx: &Ctx, r_hi: f64, e: impl Fn(f64) -> f64) -> f64 {
    let (xf, xw) = (&ctx.state.fluid.x, &ctx.state.wall.x);
    let mut sum = 0.0;
    for (i, x) in xf.iter().enumerate() {
        for &k in ctx.nb.fw.of(i) {
            let r = (*x - xw[k as usize]).length();
            if r < r_hi {
                sum += e(r);
            }
        }
    }
    sum
}

/// Adds f(r) x_kj to wall particle k for every pair (k, j) of a full wall-wall list with
/// r < r_cut. Each row holds both directions of a pair, so every particle gathers its own
/// force in a fixed order, and the two sides are exact negatives (r^2 is the same bits).
pub(crate) fn add_wall_wall(
    ctx: &Ctx,
    out: &mut Forces,
    list: &crate::model::neighbours::PairList,
    form: &LjForm,
    r_cut: f64,
) {
    let x = &ctx.state.wall.x;
    let cut2 = r_cut * r_cut;
    gather(&mut out.wall, |k| {
        let mut acc = DVec3::ZERO;
        for &j in list.of(k) {
            let d = x[k] - x[j as usize];
            let r2 = d.length_squared();
            if r2 < cut2 && r2 > 0.0 {
                acc += form.scalar(r2) * d;
            }
        }
        acc
    });
}

/// Sum over the pairs of a full wall-wall list (each pair once) of E(r) - E(r_cut), r < r_cut.
pub(crate) fn wall_wall_energy(
    ctx: &Ctx,
    list: &crate::model::neighbours::PairList,
    form: &LjForm,
    r_cut: f64,
) -> f64 {
    let x = &ctx.state.wall.x;
    let cut = form.energy(r_cut);
    let mut sum = 0.0;
    for k in 0..x.len() {
        for &j in list.of(k) {
            let r = (x[k] - x[j as usize]).length();
            if (j as usize) > k && r < r_cut {
                sum += form.energy(r) - cut;
            }
        }
    }
    sum
}
