//! Wall damping (seed eq. 2, F^d; docs/model.md 2.7) integrated exactly bond by bond instead of as a
//! force in the explicit kick (`damping-integration = pairwise_exact`).
//!
//! The damping of one bond (k, j) alone, with equal wall-particle masses m, is linear:
//!
//!   du/dt = -(2 gamma / m) u,   u = v_k - v_j       (full form; along_bond: u's component on e_kj)
//!
//! and leaves v_k + v_j unchanged, so over a time tau its exact solution is
//! u(tau) = u(0) exp(-2 gamma tau / m), split equally between the two particles. A step of dt
//! applies it to every bond in turn, forward with tau = dt/2 and then backward with tau = dt/2
//! (Shardlow's splitting for dissipative pair forces, symmetric so second order). Each bond update
//! conserves momentum exactly and can only lower the kinetic energy, whatever dt is: the explicit
//! limit dt < m / (lambda_max gamma) (docs/model.md 0.5 item 3, 1.8 ns for the apple cell) no longer
//! applies, which lets the step grow to the acoustic and spring limits (docs/model.md 2.14: "implicit
//! or exact damping would allow 5-10 ns").
//!
//! gamma [N s/m], m [kg], velocities [m/s], dt [s]. Serial on purpose: the sweep is a Gauss-Seidel
//! pass (a bond sees the updates of the bonds before it), and for 6k bonds it costs a few tens of
//! microseconds, less than one parallel region's hand-off.

use crate::model::params::DampingModel;
use glam::DVec3;

#[derive(Clone, Copy, Debug)]
pub struct PairwiseExactDamping {
    pub gamma: f64,
    pub model: DampingModel,
}

impl PairwiseExactDamping {
    /// Damps the velocities `v` of wall particles of mass `mass` [kg] over `dt` [s], bond by bond.
    /// `x` (positions) sets the bond directions of the along-bond form.
    pub fn apply(&self, bonds: &[[u32; 2]], x: &[DVec3], v: &mut [DVec3], mass: f64, dt: f64) {
        // each half sweep: u -> u f with f = exp(-2 gamma (dt/2) / m); each particle takes half
        let keep = (-self.gamma * dt / mass).exp();
        let share = 0.5 * (1.0 - keep);
        let mut bond = |&[a, b]: &[u32; 2]| {
            let (a, b) = (a as usize, b as usize);
            let u = v[a] - v[b];
            let u = match self.model {
                DampingModel::Full => u,
                DampingModel::AlongBond => {
                    let e = (x[a] - x[b]).normalize_or_zero();
                    u.dot(e) * e
                }
            };
            let dv = share * u;
            v[a] -= dv;
            v[b] += dv;
        };
        bonds.iter().for_each(&mut bond);
        bonds.iter().rev().for_each(&mut bond);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinetic(v: &[DVec3]) -> f64 {
        v.iter().map(|v| 0.5 * v.length_squared()).sum()
    }

    #[test]
    fn one_bond_decays_exactly_and_keeps_its_momentum() {
        // u(t) = u0 exp(-2 gamma t / m) for any dt, even 100x the explicit limit m / (2 gamma)
        let d = PairwiseExactDamping {
            gamma: 5e-6,
            model: DampingModel::Full,
        };
        let m = 8.5e-14;
        let x = [DVec3::ZERO, DVec3::X];
        let mut v = [DVec3::new(1.0, -2.0, 0.5), DVec3::new(-0.5, 0.0, 0.25)];
        let (u0, p0) = (v[0] - v[1], v[0] + v[1]);
        for dt in [1e-9, 3e-8, 1e-6] {
            let mut w = v;
            d.apply(&[[0, 1]], &x, &mut w, m, dt);
            let exact = u0 * (-2.0 * d.gamma * dt / m).exp();
            assert!(
                ((w[0] - w[1]) - exact).length() <= 1e-14 * u0.length(),
                "dt {dt}"
            );
            assert!(((w[0] + w[1]) - p0).length() <= 1e-15 * p0.length());
        }
        // along the bond only the x component of u decays
        let d = PairwiseExactDamping {
            model: DampingModel::AlongBond,
            ..d
        };
        d.apply(&[[0, 1]], &x, &mut v, m, 1e-8);
        let u = v[0] - v[1];
        assert!((u.y - u0.y).abs() < 1e-15 && (u.z - u0.z).abs() < 1e-15);
        assert!((u.x - u0.x * (-2.0 * 5e-6 * 1e-8 / m).exp()).abs() < 1e-14);
    }

    #[test]
    fn a_network_conserves_momentum_loses_energy_and_matches_the_explicit_rate() {
        // a ring with chords: bonds share particles, so the sweep order matters; still exact
        // momentum, monotone energy, and at small dt the rate of the explicit force -gamma L v
        let n = 40usize;
        let mut bonds: Vec<[u32; 2]> = (0..n).map(|i| [i as u32, ((i + 1) % n) as u32]).collect();
        bonds.extend((0..n).step_by(3).map(|i| [i as u32, ((i + 7) % n) as u32]));
        let x: Vec<DVec3> = (0..n)
            .map(|i| {
                let t = i as f64 * 0.37;
                DVec3::new(t.cos(), t.sin(), 0.1 * t)
            })
            .collect();
        let v0: Vec<DVec3> = (0..n)
            .map(|i| {
                let t = i as f64;
                DVec3::new((1.3 * t).sin(), (0.7 * t).cos(), (2.1 * t).sin())
            })
            .collect();
        let m = 1.0;
        for model in [DampingModel::Full, DampingModel::AlongBond] {
            let d = PairwiseExactDamping { gamma: 1.0, model };
            let p0: DVec3 = v0.iter().copied().sum();
            let mut v = v0.clone();
            let mut e = kinetic(&v);
            for _ in 0..50 {
                d.apply(&bonds, &x, &mut v, m, 0.5);
                let p: DVec3 = v.iter().copied().sum();
                assert!((p - p0).length() < 1e-12);
                let e1 = kinetic(&v);
                assert!(e1 <= e * (1.0 + 1e-15));
                e = e1;
            }
            // small dt: dv/dt -> -(gamma/m) sum_j (v_k - v_j) (projected on e_kj along the bond)
            let dt = 1e-5;
            let mut v = v0.clone();
            d.apply(&bonds, &x, &mut v, m, dt);
            let mut rate = vec![DVec3::ZERO; n];
            for &[a, b] in &bonds {
                let (a, b) = (a as usize, b as usize);
                let mut u = v0[a] - v0[b];
                if model == DampingModel::AlongBond {
                    let e = (x[a] - x[b]).normalize();
                    u = u.dot(e) * e;
                }
                rate[a] -= u;
                rate[b] += u;
            }
            for k in 0..n {
                let got = (v[k] - v0[k]) / dt;
                assert!(
                    (got - rate[k]).length() < 1e-4 * (1.0 + rate[k].length()),
                    "{model:?} particle {k}: {got} vs {}",
                    rate[k]
                );
            }
        }
    }
}
