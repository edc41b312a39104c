//! Integration tests, one binary (autotests = false) so the crate links once.

mod aggregates;
mod analysis;
mod cli;
mod common;
mod dam_break;
mod experiments;
mod forces;
mod harness;
mod inflation;
mod manifest;
mod monitors;
mod report_plots;
mod slurm;
mod wall;
