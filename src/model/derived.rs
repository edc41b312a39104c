//! Derived quantities of docs/model.md 4.2, computed from [`Params`] (and the measured mesh edge),
//! never typed in.

use crate::model::params::{Params, SpringModel};
use serde::Serialize;
use std::f64::consts::PI;

#[derive(Clone, Debug, Serialize)]
pub struct Derived {
    /// Sphere volume (4/3) pi R0^3 [m^3].
    pub sphere_volume_m3: f64,
    /// Sphere area 4 pi R0^2 [m^2].
    pub sphere_area_m2: f64,
    /// Density implied by the initial fluid mass in the sphere [kg/m^3] (1000 for apple).
    pub rho_nominal_kg_m3: f64,
    /// Initial moisture content X0 = M_fluid / M_wall (dry basis) [kg/kg].
    pub x0_dry_basis: f64,
    /// Initial fluid particle mass [kg].
    pub fluid_particle_mass_kg: f64,
    /// Wall particle mass [kg].
    pub wall_particle_mass_kg: f64,
    /// Wall area per particle [m^2].
    pub wall_area_per_particle_m2: f64,
    /// Spring constant from G and t by the chosen model [N/m].
    pub spring_constant_n_per_m: f64,
    /// Area modulus of the triangular network K_2D = (sqrt 3 / 2) k_s [N/m].
    pub area_modulus_n_per_m: f64,
    /// Artificial sound speed sqrt(K / rho_nominal) [m/s].
    pub sound_speed_m_s: f64,
    /// Fresh membrane tension P_T R0 / 2 [N/m].
    pub fresh_tension_n_per_m: f64,
    /// Fresh areal strain T / K_2D [-].
    pub fresh_areal_strain: f64,
    /// Turgor force per wall particle P_T A / N_w [N].
    pub turgor_force_per_wall_particle_n: f64,
    /// Hydraulic capacitance estimate C = M (1/K + 3 R0 / (4 K_2D)) [kg/Pa] (docs/model.md 2.11).
    pub capacitance_kg_per_pa: f64,
    /// Acoustic time R0 / c_s [s].
    pub acoustic_time_s: f64,
    /// Flux time constant tau = C / (rho L_p A) [s] (infinite when L_p = 0).
    pub tau_flux_s: f64,
    /// Flux number S = t_acoustic / tau_flux [-] (docs/model.md 2.11).
    pub flux_number: f64,
}

impl Derived {
    pub fn new(p: &Params) -> Derived {
        let r = p.cell_radius_m;
        let volume = 4.0 / 3.0 * PI * r.powi(3);
        let area = 4.0 * PI * r * r;
        let rho = p.fluid_mass_kg / volume;
        let k_s = spring_constant(p);
        let k2d = 3f64.sqrt() / 2.0 * k_s;
        let c_s = (p.compression_modulus_pa / rho).sqrt();
        let tension = p.turgor_pa * r / 2.0;
        let capacitance =
            p.fluid_mass_kg * (1.0 / p.compression_modulus_pa + 3.0 * r / (4.0 * k2d));
        let tau = capacitance / (rho * p.permeability_m_per_pa_s * area);
        let t_ac = r / c_s;
        Derived {
            sphere_volume_m3: volume,
            sphere_area_m2: area,
            rho_nominal_kg_m3: rho,
            x0_dry_basis: p.fluid_mass_kg / p.wall_mass_kg,
            fluid_particle_mass_kg: p.fluid_mass_kg / p.n_fluid.max(1) as f64,
            wall_particle_mass_kg: p.wall_mass_kg / p.n_wall as f64,
            wall_area_per_particle_m2: area / p.n_wall as f64,
            spring_constant_n_per_m: k_s,
            area_modulus_n_per_m: k2d,
            sound_speed_m_s: c_s,
            fresh_tension_n_per_m: tension,
            fresh_areal_strain: tension / k2d,
            turgor_force_per_wall_particle_n: p.turgor_pa * area / p.n_wall as f64,
            capacitance_kg_per_pa: capacitance,
            acoustic_time_s: t_ac,
            tau_flux_s: tau,
            flux_number: t_ac / tau,
        }
    }
}

/// k_s from G and t (docs/model.md 2.6): A = 4Gt/sqrt 3, B = Gt, C = Et with E = 2G(1 + 1/3).
pub fn spring_constant(p: &Params) -> f64 {
    let (g, t) = (p.shear_modulus_pa, p.wall_thickness_m);
    match p.spring_model {
        SpringModel::Triangular => 4.0 * g * t / 3f64.sqrt(),
        SpringModel::Shear => g * t,
        SpringModel::Young => 2.0 * g * (1.0 + 1.0 / 3.0) * t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn apple_values_of_physics_4_2() {
        let d = Derived::new(&Params::default());
        let close = |a: f64, b: f64, tol: f64| (a / b - 1.0).abs() < tol;
        assert!(close(d.sphere_volume_m3, 1.767e-12, 1e-3));
        assert!(close(d.sphere_area_m2, 7.069e-8, 1e-3));
        assert!(close(d.rho_nominal_kg_m3, 1000.0, 1e-3));
        assert!(close(d.x0_dry_basis, 10.0, 1e-9));
        assert!(close(d.fluid_particle_mass_kg, 5.733e-13, 1e-3));
        assert!(close(d.wall_particle_mass_kg, 8.549e-14, 1e-3));
        assert!(close(d.wall_area_per_particle_m2, 3.42e-11, 2e-3));
        assert!(close(d.sound_speed_m_s, 141.4, 1e-3));
        assert!(close(d.spring_constant_n_per_m, 249.4, 1e-3));
        assert!(close(d.fresh_tension_n_per_m, 7.5, 1e-9));
        assert!(close(d.fresh_areal_strain, 0.0347, 1e-2));
        assert!(close(d.turgor_force_per_wall_particle_n, 6.84e-6, 1e-2));
        assert!(close(d.capacitance_kg_per_pa, 5.5e-16, 2e-2));
        assert!(close(d.acoustic_time_s, 0.53e-6, 1e-2));
        assert!(close(d.tau_flux_s, 3.1e-6, 2e-2));
        for (model, k) in [(SpringModel::Shear, 108.0), (SpringModel::Young, 288.0)] {
            let p = Params {
                spring_model: model,
                ..Params::default()
            };
            assert!(close(spring_constant(&p), k, 1e-2));
        }
    }
}
