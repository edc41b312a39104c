//! How the particle loops are cut into rayon jobs.
//!
//! rayon's adaptive splitter cuts a loop of n items on 2 threads into about four leaves, and
//! splits further only where a thread steals. On a shared host one core is often slowed by
//! another tenant for a whole pass; the other core then finishes its own leaves and waits for
//! the slow core's last leaf, up to n/4 items. Capping a leaf at `LEAF` items lets the free core
//! take over all but the last `LEAF` of the slow core's work, for one rayon job (well under a
//! microsecond) per leaf. The cap changes which thread sums a particle, never how: every capped
//! loop writes each particle's own result, so the bits do not depend on it.
//!
//! Measured on the n = 27 dam break (`harness bench dam-break --threads 2 --scaling`, 600 steps,
//! 10 blocks, binaries alternated): the interleaved 1 -> 2 thread speed-up was 1.81-1.85x
//! uncapped and 1.86-1.92x with leaves of 128 in one set of runs, 1.80-1.91x and 1.84-1.89x in
//! another; leaves of 1024, 512, 256 and 64 lay between. The 1-thread step time is unchanged.

/// The largest leaf, in particles, of a loop over particles that sums over neighbours.
pub const LEAF: usize = 128;
