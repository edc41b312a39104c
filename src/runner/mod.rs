//! Running simulations: one run (`single`), one run with its records (`execute`), and the plan
//! executor over a manifest's grid (`plan`).

pub mod execute;
pub mod plan;
pub mod single;

/// Number of cores of this machine.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Sets the size of rayon's global pool once (None = all cores).
pub fn init_threads(threads: Option<usize>) -> usize {
    if let Some(n) = threads {
        // Fails only if the pool was already built, which keeps its size.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global();
    }
    rayon::current_num_threads()
}
