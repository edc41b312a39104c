//! Small scenes shared by the tests.

use cellsph::model::params::Params;
use cellsph::scene::{self, Built};

/// A small cell (hundreds of particles) with h scaled to keep the paper's neighbour count.
pub fn small_params(n_wall: usize, n_fluid: usize) -> Params {
    let mut p = Params {
        n_wall,
        n_fluid,
        ..Params::default()
    };
    // h = 0.8954 x the fluid placement spacing keeps ~17 neighbours (physics.md 0.8)
    let spacing = (4.0 / 3.0 * std::f64::consts::PI * (72e-6f64).powi(3) / n_fluid as f64).cbrt();
    if n_fluid > 0 {
        // (without fluid the spacing is infinite, and so would the lists' skin of 0.1 h be)
        p.smoothing_length_m = 0.8954 * spacing;
    }
    // The published LJ strengths hold turgor at the paper's 2067-particle wall; a coarser wall has
    // larger holes and more load per particle (it leaks at 500 without this).
    p.lj_resolution_scaling = n_wall < 2067;
    p
}

pub fn build(p: &Params) -> Built {
    scene::single_cell(p).expect("valid scene")
}

/// The tiny grid's manifest head (200 wall / 250 fluid particles, a 1 us relaxation and 1-2 us of
/// inflation), as a literal so tests can `concat!` their own sections onto it.
#[macro_export]
macro_rules! tiny_manifest {
    () => {
        r#"
name = "tiny"
[base.params]
n-wall = 200
n-fluid = 250
smoothing-length = "13 um"
lj-resolution-scaling = true
relax-time = "1 us"
max-time = "2 us"
min-time = "1 us"
"#
    };
}
