//! cellsph: the coupled SPH + coarse-grained model of plant cells drying (Rathnayaka et al.),
//! driven as an experiment harness. See README.md; the model is docs/model.md.

pub mod analysis;
pub mod bench;
pub mod cli;
pub mod huge_pages;
pub mod manifest;
pub mod model;
pub(crate) mod named;
pub mod record;
pub mod report;
pub mod runner;
pub mod scene;
pub mod slurm;
pub mod verbs;
