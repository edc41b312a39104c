//! Running simulations: one run (`single`), one run with its records (`execute`), and the plan
//! executor over a manifest's grid (`plan`).

pub mod execute;
pub mod plan;
pub mod single;

/// Number of cores of this machine.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
