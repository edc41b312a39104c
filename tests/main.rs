//! Integration tests, one binary (autotests = false) so the crate links once.

mod cli;
mod common;
mod forces;
mod inflation;
mod monitors;
mod wall;
