//! Running simulations: one run (`single`), one run with its records (`execute`), the plan
//! executor over a manifest's grid (`plan`), the fresh states runs share (`fresh`), and a
//! signal's request to stop (`interrupt`).

pub mod execute;
pub mod fresh;
pub mod interrupt;
pub mod plan;
pub mod single;

/// Number of cores of this machine.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
