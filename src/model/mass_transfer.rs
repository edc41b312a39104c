//! Water transport through the wall (docs/model.md 2.11), per cell c:
//!
//!   dM_c/dt = rho_0 L_p A_c (pi_c - P_c)
//!
//! M_c fluid mass [kg], A_c current wall area [m^2], P_c the mass-weighted mean pressure [Pa],
//! pi_c the osmotic pressure [Pa], L_p [m/(Pa s)], rho_0 the (calibrated) EOS reference density
//! [kg/m^3]. The change is spread uniformly over the cell's fluid particles. The explicit update
//! is stable only for dt K rho_0 L_p A / M < 2 (docs/model.md 0.5 item 6; see limits).

use crate::model::state::FluidState;
use std::ops::Range;

/// The rate dM/dt [kg/s] of one cell.
pub fn mass_rate(rho0: f64, lp: f64, area: f64, osmotic: f64, mean_pressure: f64) -> f64 {
    rho0 * lp * area * (osmotic - mean_pressure)
}

/// Adds `dm` [kg] to the cell's fluid, spread uniformly over its particles.
pub fn distribute(f: &mut FluidState, range: Range<usize>, dm: f64) {
    let n = range.len();
    if n == 0 {
        return;
    }
    let each = dm / n as f64;
    for m in &mut f.m[range] {
        // a particle never loses more than half its mass in one step
        *m = (*m + each).max(0.5 * *m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_has_the_sign_of_the_pressure_deficit() {
        assert!(mass_rate(1000.0, 2.5e-6, 7e-8, 2e5, 0.0) > 0.0);
        assert!(mass_rate(1000.0, 2.5e-6, 7e-8, 2e5, 3e5) < 0.0);
        assert_eq!(mass_rate(1000.0, 2.5e-6, 7e-8, 2e5, 2e5), 0.0);
        // 1000 * 2.5e-6 * 7e-8 * 2e5 = 3.5e-5 kg/s
        assert!((mass_rate(1000.0, 2.5e-6, 7e-8, 2e5, 0.0) / 3.5e-5 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn distribution_adds_exactly_dm() {
        let mut f = FluidState {
            m: vec![1e-13; 10],
            ..Default::default()
        };
        distribute(&mut f, 2..8, 6e-15);
        let total: f64 = f.m.iter().sum();
        assert!((total - (1e-12 + 6e-15)).abs() < 1e-27);
        assert_eq!(f.m[0], 1e-13);
        assert!((f.m[3] - 1.01e-13).abs() < 1e-27);
    }
}
