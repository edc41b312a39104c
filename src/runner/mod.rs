//! Running simulations: `simulate` (one inflation from flags). The plan executor of manifests
//! comes here too.

pub mod simulate;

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
