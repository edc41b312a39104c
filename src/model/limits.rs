//! Time-step limits of docs/model.md 2.14, computed for every run before step 0, and their ratio to
//! the step used. The binding one for the apple cell is the pairwise wall damping (docs/model.md 0.5
//! item 3): dt < m_w / (lambda_max gamma), lambda_max the largest eigenvalue of the bond-graph
//! Laplacian of the actual mesh (computed, 9-12 on Fibonacci meshes).

use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct Limits {
    /// 0.25 h / c_s [s].
    pub acoustic_s: f64,
    /// 0.125 rho h^2 / mu [s].
    pub viscous_s: f64,
    /// 2 / omega_max, omega_max^2 = k_s lambda_max / m_w [s].
    pub spring_s: f64,
    /// m_w / (lambda_max gamma) [s]; not a limit (not considered for `binding`) when the damping
    /// is integrated exactly (`damping-integration = pairwise_exact`).
    pub damping_s: f64,
    /// Gain bound of the explicit flux update, 2 M / (K rho L_p A) [s] (docs/model.md 0.5 item 6).
    pub mass_flux_s: f64,
    /// 2 tau_flux [s] (docs/model.md 2.11).
    pub flux_relaxation_s: f64,
    /// lambda_max of the bond-graph Laplacian [-].
    pub laplacian_lambda_max: f64,
    /// The time step used [s].
    pub dt_s: f64,
    /// Name of the smallest limit.
    pub binding: &'static str,
    /// The smallest limit [s].
    pub smallest_s: f64,
    /// dt / smallest limit [-].
    pub dt_ratio: f64,
    /// dt over each limit [-] (the damping's too when it is integrated exactly and does not bind).
    pub acoustic_ratio: f64,
    pub viscous_ratio: f64,
    pub spring_ratio: f64,
    pub damping_ratio: f64,
    pub mass_flux_ratio: f64,
    pub flux_relaxation_ratio: f64,
    /// dt K rho L_p A / M, the flux-update gain (unstable above 2; flagged above 1).
    pub flux_gain: f64,
}

pub struct LimitInputs {
    pub h_min: f64,
    pub sound_speed: f64,
    pub rho: f64,
    pub viscosity: f64,
    pub spring_constant: f64,
    pub wall_particle_mass: f64,
    pub damping: f64,
    /// The damping is integrated exactly, so its explicit limit does not bind.
    pub damping_exact: bool,
    pub lambda_max: f64,
    pub fluid_mass: f64,
    pub compression_modulus: f64,
    pub permeability: f64,
    pub wall_area: f64,
    pub tau_flux: f64,
    pub dt: f64,
}

impl Limits {
    pub fn new(i: &LimitInputs) -> Limits {
        let inf = |x: f64| {
            if x.is_finite() && x > 0.0 {
                x
            } else {
                f64::INFINITY
            }
        };
        let acoustic = inf(0.25 * i.h_min / i.sound_speed);
        let viscous = inf(0.125 * i.rho * i.h_min * i.h_min / i.viscosity);
        let spring = inf(2.0 / (i.spring_constant * i.lambda_max / i.wall_particle_mass).sqrt());
        let damping = inf(i.wall_particle_mass / (i.lambda_max * i.damping));
        let gain_per_s =
            i.compression_modulus * i.rho * i.permeability * i.wall_area / i.fluid_mass;
        let mass_flux = inf(2.0 / gain_per_s);
        let flux_relax = inf(2.0 * i.tau_flux);
        let all = [
            ("acoustic", acoustic),
            ("viscous", viscous),
            ("spring", spring),
            (
                "damping",
                if i.damping_exact {
                    f64::INFINITY
                } else {
                    damping
                },
            ),
            ("mass_flux", mass_flux),
            ("flux_relaxation", flux_relax),
        ];
        let (binding, smallest) =
            all.into_iter().fold(
                ("none", f64::INFINITY),
                |a, b| if b.1 < a.1 { b } else { a },
            );
        Limits {
            acoustic_s: acoustic,
            viscous_s: viscous,
            spring_s: spring,
            damping_s: damping,
            mass_flux_s: mass_flux,
            flux_relaxation_s: flux_relax,
            laplacian_lambda_max: i.lambda_max,
            dt_s: i.dt,
            binding,
            smallest_s: smallest,
            dt_ratio: i.dt / smallest,
            acoustic_ratio: i.dt / acoustic,
            viscous_ratio: i.dt / viscous,
            spring_ratio: i.dt / spring,
            damping_ratio: i.dt / damping,
            mass_flux_ratio: i.dt / mass_flux,
            flux_relaxation_ratio: i.dt / flux_relax,
            flux_gain: i.dt * gain_per_s,
        }
    }

    /// Warnings for a step above half the smallest limit or a flux gain above 1.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if self.dt_ratio > 0.5 {
            w.push(format!(
                "dt = {:.3e} s is {:.2} of the {} limit {:.3e} s (above 0.5)",
                self.dt_s, self.dt_ratio, self.binding, self.smallest_s
            ));
        }
        if self.flux_gain > 1.0 {
            w.push(format!(
                "flux-update gain dt K rho L_p A / M = {:.3} > 1 (explicit flux unstable above 2)",
                self.flux_gain
            ));
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn apple_limits_match_physics_2_14() {
        let mut inputs = LimitInputs {
            h_min: 6.8e-6,
            sound_speed: 141.4,
            rho: 1000.0,
            viscosity: 0.1,
            spring_constant: 249.4,
            wall_particle_mass: 8.549e-14,
            damping: 5e-6,
            damping_exact: false,
            lambda_max: 10.0,
            fluid_mass: 1.767e-9,
            compression_modulus: 20e6,
            permeability: 2.5e-6,
            wall_area: 7.069e-8,
            tau_flux: 3.1e-6,
            dt: 1e-9,
        };
        let l = Limits::new(&inputs);
        assert!((l.acoustic_s / 1.2e-8 - 1.0).abs() < 0.02);
        assert!((l.viscous_s / 5.8e-8 - 1.0).abs() < 0.01);
        assert!((l.damping_s / 1.71e-9 - 1.0).abs() < 0.01);
        assert_eq!(l.binding, "damping");
        assert!(l.dt_ratio > 0.5 && l.dt_ratio < 0.7);
        // 2 M / (K rho L_p A) = 2 * 1.767e-9 / (20e6 * 1000 * 2.5e-6 * 7.069e-8) = 1.0e-6 s
        assert!((l.mass_flux_s / 1.0e-6 - 1.0).abs() < 0.01);
        // integrated exactly, the damping is reported but the spring limit binds
        inputs.damping_exact = true;
        let l = Limits::new(&inputs);
        assert!((l.damping_s / 1.71e-9 - 1.0).abs() < 0.01);
        assert_eq!(l.binding, "spring");
    }
}
