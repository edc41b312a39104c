//! Integration tests, one binary (autotests = false) so the crate links once.

mod aggregates;
mod analysis;
mod binary;
mod checkpoint;
mod cli;
mod common;
mod dam_break;
mod drying;
mod exit_status;
mod experiments;
mod export_vtk;
mod forces;
mod fresh_states;
mod harness;
mod inflation;
mod manifest;
mod manifest_errors;
mod manifest_fuzz;
mod monitors;
mod morphometry;
mod pectin;
mod pictures;
mod report_plots;
mod run_flags;
mod slurm;
mod wall;
