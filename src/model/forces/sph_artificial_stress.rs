//! Monaghan's artificial stress against the tensile instability of SPH (Monaghan 2000, "SPH
//! without a tensile instability", J. Comput. Phys. 159; Gray, Monaghan & Swift 2001, Comput.
//! Methods Appl. Mech. Engrg. 190; docs/model.md 2.4.1), for a fluid with an isotropic pressure:
//!
//!   F_i^s = - m_i sum_j m_j (R_i + R_j) f_ij^n grad_i W(r_ij, h_ij)
//!   R_i   = eps |P_i| / rho_i^2   where P_i < 0 (tension), else 0
//!   f_ij  = W(r_ij, h_ij) / W(dp_ij, h_ij),   dp_ij = (dp_0 / h_0) h_ij
//!
//! dp_0 the fluid's placement spacing (V / N_f)^(1/3) and h_0 the initial smoothing length, so the
//! reference distance follows h under an h update. Units: R [Pa m^6/kg^2], f [-], grad W [1/m^4],
//! m [kg] -> N. In tension a pair closer than dp repels more than the pressure alone pulls (f > 1
//! grows as W does), which stops particles pairing up; at the lattice distance and beyond the
//! term fades as f^n. Symmetric in i, j, so it conserves momentum pairwise. Not a potential
//! force (R follows the pressure), so it reports no energy. It uses the plain kernel gradient
//! under `kernel-gradient = renormalised` too.

use super::{Ctx, ForceTerm, Forces, Needs, gather, scratch_prefix};
use glam::DVec3;

pub struct SphArtificialStress {
    /// eps [-] (Monaghan 2000: 0.2 for a fluid in tension).
    pub epsilon: f64,
    /// The exponent n of f_ij (Monaghan 2000: 4).
    pub exponent: i32,
    /// dp_0 / h_0 [-].
    pub spacing_over_h: f64,
}

impl SphArtificialStress {
    /// R_i of a particle with pressure `p` [Pa] and density `rho` [kg/m^3].
    pub fn r(&self, p: f64, rho: f64) -> f64 {
        if p < 0.0 {
            self.epsilon * -p / (rho * rho)
        } else {
            0.0
        }
    }
}

impl ForceTerm for SphArtificialStress {
    fn name(&self) -> &'static str {
        "sph_artificial_stress"
    }
    fn needs(&self) -> Needs {
        Needs {
            fluid_fluid: true,
            ..Needs::default()
        }
    }
    fn add_forces(&self, ctx: &Ctx, out: &mut Forces) {
        let f = &ctx.state.fluid;
        let (x, m, h) = (&f.x, &f.m, &f.h);
        let k = ctx.kernel;
        let ff = &ctx.nb.ff;
        let uniform = ctx.uniform_inv_h;
        let mut buf = std::mem::take(&mut out.scratch_scalar);
        let r = scratch_prefix(&mut buf, x.len(), 0.0);
        crate::model::parallel::for_each_mut(r, |i, ri| *ri = self.r(f.p[i], f.rho[i]));
        let r = &*r;
        // a fluid with no particle in tension feels nothing: skip the pass
        if r.iter().any(|&v| v > 0.0) {
            let s = self.spacing_over_h;
            // W(dp_ij, h_ij): once for a uniform h, per pair otherwise (dp follows h_ij)
            let w_dp_uniform = uniform.map(|inv_h| k.w_inv(s / inv_h, inv_h));
            gather(&mut out.fluid, |i| {
                let mut acc = DVec3::ZERO;
                for &j in ff.of(i) {
                    let j = j as usize;
                    let rij = r[i] + r[j];
                    if rij == 0.0 {
                        continue;
                    }
                    let d = x[i] - x[j];
                    let dist = d.length();
                    let inv_h = uniform.unwrap_or_else(|| 2.0 / (h[i] + h[j]));
                    let w_dp = w_dp_uniform.unwrap_or_else(|| k.w_inv(s / inv_h, inv_h));
                    let fij = k.w_inv(dist, inv_h) / w_dp;
                    let g = k.dw_over_r(dist, inv_h);
                    acc -= (m[j] * rij * fij.powi(self.exponent) * g) * d;
                }
                m[i] * acc
            });
        }
        out.scratch_scalar = buf;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::forces::sph_fluid::SphPressureViscosity;
    use crate::model::kernel::Kernel;
    use crate::model::params::KernelKind;
    use crate::model::rng::SplitMix64;
    use crate::model::sph::Eos;
    use crate::model::state::{CellRange, FluidState, State, WallState};
    use crate::model::system::{FixedWallSystem, System};
    use crate::model::verlet::Neighbourhood;

    /// A free cubic block of n^3 fluid particles on a lattice of spacing dx (jittered by up to 1 %),
    /// its reference density `rho0_over_lattice` x the lattice's bulk density (above 1: the block
    /// starts in tension); with `pressure` the pressure-viscosity pass, with eps > 0 the artificial
    /// stress. h = dx / 1.117 as in the paper's cell (docs/model.md
    /// 2.4.1), where the cubic spline's W'' > 0 at the lattice distance (q > 2/3: Swegle's
    /// criterion for the tensile instability).
    fn tension_block(n: usize, eps: f64, rho0_over_lattice: f64, pressure: bool) -> System {
        let dx = 8e-6;
        let h = dx / 1.117;
        let (rho_lat, k) = (1100.0, 20e6);
        let kernel = Kernel::new(KernelKind::CubicSpline);
        let mut wsum = 0.0;
        for i in -3i32..=3 {
            for j in -3i32..=3 {
                for l in -3i32..=3 {
                    wsum += kernel.w(DVec3::new(i as f64, j as f64, l as f64).length() * dx, h);
                }
            }
        }
        let m = rho_lat / wsum;
        let mut rng = SplitMix64::new(5);
        let mut x = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for l in 0..n {
                    let jitter = DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5;
                    x.push((DVec3::new(i as f64, j as f64, l as f64) + 0.02 * jitter) * dx);
                }
            }
        }
        let nf = x.len();
        let state = State::at_start(
            WallState::at_rest(Vec::new(), m, Vec::new()),
            FluidState::at_rest(x, m, rho0_over_lattice * rho_lat, h, vec![0; nf]),
            vec![CellRange {
                wall: 0..0,
                fluid: 0..nf,
            }],
        );
        let mut terms: Vec<Box<dyn ForceTerm>> = Vec::new();
        if pressure {
            terms.push(Box::new(SphPressureViscosity {
                mu: 0.1,
                eta2: 0.01,
            }));
        }
        if eps > 0.0 {
            terms.push(Box::new(SphArtificialStress {
                epsilon: eps,
                exponent: 4,
                spacing_over_h: dx / h,
            }));
        }
        let mut nb = Neighbourhood::new(true, false, 0.0, 0.3 * h);
        nb.walls_fixed = true;
        System::with_fixed_walls(FixedWallSystem {
            state,
            nb,
            terms,
            kernel,
            dt: 4e-9,
            eos: Eos::Linear { k },
            h,
            r0_wall_fluid: dx,
        })
    }

    /// Each particle's nearest-neighbour distance over dx.
    fn nearest(sys: &System) -> Vec<f64> {
        let x = &sys.state.fluid.x;
        (0..x.len())
            .map(|i| {
                (0..x.len())
                    .filter(|&j| j != i)
                    .map(|j| (x[i] - x[j]).length())
                    .fold(f64::INFINITY, f64::min)
                    / 8e-6
            })
            .collect()
    }

    /// Runs the block of [`tension_block`] with its outer two layers held on the lattice (so the
    /// free interior cannot relieve its tension by contracting) for `steps` steps of 4 ns; returns
    /// the interior's smallest nearest-neighbour distance over dx and its mean pressure [Pa]
    /// before and after.
    fn held_block(eps: f64, rho0_over_lattice: f64, steps: usize) -> (f64, f64, f64) {
        let n = 10;
        let layer = |q: usize| {
            [q / (n * n), (q / n) % n, q % n]
                .iter()
                .map(|&c| c.min(n - 1 - c))
                .min()
                .unwrap()
        };
        let (held, free): (Vec<usize>, Vec<usize>) = (0..n * n * n).partition(|&q| layer(q) < 2);
        let mut sys = tension_block(n, eps, rho0_over_lattice, true);
        let x0 = sys.state.fluid.x.clone();
        let mean_p = |sys: &System| {
            free.iter().map(|&i| sys.state.fluid.p[i]).sum::<f64>() / free.len() as f64
        };
        let p_start = mean_p(&sys);
        for _ in 0..steps {
            sys.step();
            let f = &mut sys.state.fluid;
            for &i in &held {
                f.x[i] = x0[i];
                f.v[i] = DVec3::ZERO;
                f.v_pred[i] = DVec3::ZERO;
            }
        }
        let d = nearest(&sys);
        let min = free.iter().map(|&i| d[i]).fold(f64::INFINITY, f64::min);
        eprintln!(
            "eps {eps}, rho_0 {rho0_over_lattice} x the lattice's: nearest neighbour {min:.3} dx, P {p_start:.0} -> {:.0} Pa",
            mean_p(&sys)
        );
        (min, p_start, mean_p(&sys))
    }

    #[test]
    fn a_fluid_block_in_uniform_tension_stays_uniform_with_the_artificial_stress() {
        // Swegle's tensile instability at the paper cell's h = dp / 1.117 (docs/model.md 2.4.1):
        // in compression the plain scheme keeps its lattice (the control), in a tension of
        // 0.5 % of K (-98 kPa) it clumps within 12 us and the clumps relieve the tension (the
        // fluid opens voids); with Monaghan's eps = 0.2 the same block keeps its spacing and its
        // tension. (At -390 kPa the remedy only delays the clumping: docs/model.md 0.6 item 12.)
        let steps = 3000;
        let (min, p0, p1) = held_block(0.0, 0.98, steps);
        assert!(
            p0 > 3e5 && (p1 / p0 - 1.0).abs() < 0.05,
            "compression {p0} -> {p1} Pa"
        );
        assert!(min > 0.95, "compressed block: nearest neighbour {min} dx");
        let (min, p0, p1) = held_block(0.0, 1.005, steps);
        assert!(p0 < -8e4, "tension at the start {p0} Pa");
        assert!(
            min < 0.85,
            "plain scheme in tension: nearest neighbour {min} dx"
        );
        assert!(p1 > 0.2 * p0, "plain scheme in tension: {p0} -> {p1} Pa");
        let (min, p0, p1) = held_block(0.2, 1.005, steps);
        assert!(
            min > 0.9,
            "artificial stress in tension: nearest neighbour {min} dx"
        );
        assert!(
            p1 < 0.9 * p0,
            "artificial stress in tension: {p0} -> {p1} Pa"
        );
    }

    #[test]
    fn the_artificial_stress_conserves_momentum_and_pushes_particles_apart() {
        // alone on a jittered block in tension (its surface in deeper tension than its bulk):
        // pairwise antisymmetric, so the forces sum to zero to rounding
        let sys = tension_block(6, 0.2, 1.02, false);
        let f = &sys.forces.fluid;
        let total: DVec3 = f.iter().copied().sum();
        let scale: f64 = f.iter().map(|v| v.length()).sum();
        assert!(scale > 0.0);
        assert!(total.length() < 1e-12 * scale, "sum {total:?} of {scale:e}");
        // repulsive: the corner particle, all its neighbours inside the block, is pushed out
        let x = &sys.state.fluid.x;
        let centre = x.iter().copied().sum::<DVec3>() / x.len() as f64;
        assert!(sys.state.fluid.p[0] < 0.0);
        assert!(f[0].dot(x[0] - centre) > 0.0, "corner force {:?}", f[0]);
    }

    #[test]
    fn only_tension_is_relieved_and_the_reference_distance_scales_with_h() {
        let t = SphArtificialStress {
            epsilon: 0.2,
            exponent: 4,
            spacing_over_h: 1.1,
        };
        assert_eq!(t.r(1e5, 1000.0), 0.0);
        assert_eq!(t.r(0.0, 1000.0), 0.0);
        assert!((t.r(-1e5, 1000.0) - 0.2 * 1e5 / 1e6).abs() < 1e-15);
        // f = 1 at dp for any h: W(s h, h) / W(s h, h), the kernel's own scaling
        let k = Kernel::new(KernelKind::CubicSpline);
        for h in [1e-6, 7e-6, 1e-3] {
            let inv_h = 1.0 / h;
            let f = k.w_inv(1.1 * h, inv_h) / k.w_inv(1.1 / inv_h, inv_h);
            assert!((f - 1.0).abs() < 1e-12, "h {h}: f(dp) {f}");
        }
    }
}
