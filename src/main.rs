//! `harness`: parse the flags, run the verb, map its error to the exit status (docs/cli.md):
//! 0 every run done, 1 a run did not end done (or the machine refused), 2 bad input.

use clap::Parser;
use std::process::ExitCode;

// large particle arrays and neighbour lists on transparent huge pages (see huge_pages.rs)
#[global_allocator]
static ALLOC: cellsph::huge_pages::HugePages = cellsph::huge_pages::HugePages;

fn main() -> ExitCode {
    let cli = cellsph::cli::Cli::parse();
    match cellsph::verbs::dispatch(cli.verb) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            e.report();
            ExitCode::from(e.exit_code())
        }
    }
}
