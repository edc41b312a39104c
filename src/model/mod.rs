//! The physics, no I/O: parameters, geometry, particle state, kernels, neighbour search, one file
//! per force term, mass transfer, integrator, protocols, measurements, stability limits and
//! monitors.

pub mod contraction_field;
pub mod damping_split;
pub mod derived;
pub mod drying;
pub mod forces;
pub mod geometry;
pub mod inflation;
pub mod integrator;
pub mod kernel;
pub mod limits;
pub mod mass_transfer;
pub mod measure;
pub mod monitors;
pub mod morton;
pub mod neighbours;
pub mod parallel;
pub mod params;
pub mod profile;
pub mod rng;
pub mod smoothing;
pub mod sph;
pub mod state;
pub mod status;
pub mod steady;
pub mod system;
pub mod topology;
pub mod verlet;
pub mod watch;
