//! Integration tests, one binary (autotests = false) so the crate links once.

mod analysis;
mod cli;
mod common;
mod forces;
mod harness;
mod inflation;
mod manifest;
mod monitors;
mod wall;
