//! How the particle loops are cut into rayon jobs, and how the pool's other workers stay ready
//! for them during a step ([`keep_warm`]).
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

use rayon::Yield;
use std::cell::{Cell, RefCell};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The largest leaf, in particles, of a loop over particles that sums over neighbours.
pub const LEAF: usize = 128;

/// How long a kept-warm worker polls for jobs without finding one before it returns to rayon
/// (which then puts it to sleep after its own few rounds of `sched_yield`).
pub const SPIN_LIMIT: Duration = Duration::from_millis(1);

thread_local! {
    /// On the thread that steps a system: how many of its pool's other workers are kept warm.
    static WARM: RefCell<Option<Arc<AtomicUsize>>> = const { RefCell::new(None) };
    /// How many steps this thread is inside (see [`Stepping`]).
    static STEPPING: Cell<u32> = const { Cell::new(0) };
}

/// Marks its thread as stepping a system while it lives. A worker inside a step of its own does
/// not become a poller: a poller returns to its caller only after [`SPIN_LIMIT`] without jobs,
/// so a step that took up polling while it waited for a join could stall behind another system's
/// jobs (two systems stepped side by side in one pool; nothing in the project does that).
#[must_use = "the thread counts as stepping while the guard lives"]
pub struct Stepping(());

impl Drop for Stepping {
    fn drop(&mut self) {
        STEPPING.with(|s| s.set(s.get() - 1));
    }
}

/// Keeps the other workers of the current rayon pool polling for jobs instead of sleeping, for up
/// to [`SPIN_LIMIT`] of idleness; called at every step, it restarts them once they have stopped.
///
/// Why: rayon puts a worker to sleep after about 33 rounds of `sched_yield` without work (10-20
/// µs here), and on these VMs a sleeping worker runs again only about 40 µs after it is woken
/// (`perf sched timehist`: 38 µs mean scheduling delay). The paper cell's step is 1 ms of some
/// twenty parallel regions separated by short serial stretches (the wall damping sweep, the mass
/// transfer), so its second worker slept twice a step and was off its core 27 % of the time:
/// each region after a sleep started on one thread. A polling worker takes a job within a
/// microsecond. The poll is rayon's own `yield_now` (take a job from any deque, run it), so which
/// thread runs a job changes as usual and the results do not.
///
/// Starts no poller outside a pool or in a pool of one thread. The returned guard marks this
/// thread as stepping until the step ends.
pub fn keep_warm() -> Stepping {
    STEPPING.with(|s| s.set(s.get() + 1));
    let stepping = Stepping(());
    let Some(me) = rayon::current_thread_index() else {
        return stepping;
    };
    let others = rayon::current_num_threads().saturating_sub(1);
    if others == 0 {
        return stepping;
    }
    WARM.with(|w| {
        let mut w = w.borrow_mut();
        let active = w.get_or_insert_with(|| Arc::new(AtomicUsize::new(0)));
        if active.load(Ordering::Acquire) > 0 {
            return;
        }
        active.store(others, Ordering::Release);
        let active = Arc::clone(active);
        rayon::spawn_broadcast(move |ctx| {
            if ctx.index() != me {
                if STEPPING.with(Cell::get) == 0 {
                    poll_for_jobs();
                }
                active.fetch_sub(1, Ordering::AcqRel);
            }
        });
    });
    stepping
}

/// How many workers of the current pool [`keep_warm`] keeps polling from this thread now.
pub fn warm_workers() -> usize {
    WARM.with(|w| w.borrow().as_ref().map_or(0, |a| a.load(Ordering::Acquire)))
}

/// Runs the pool's jobs as they appear until none has appeared for [`SPIN_LIMIT`].
fn poll_for_jobs() {
    let mut last_job = Instant::now();
    let mut idle_rounds = 0u32;
    loop {
        match rayon::yield_now() {
            Some(Yield::Executed) => {
                last_job = Instant::now();
                idle_rounds = 0;
            }
            Some(Yield::Idle) => {
                idle_rounds += 1;
                // let the OS run anything else that is waiting, now and then
                if idle_rounds.is_multiple_of(64) {
                    if last_job.elapsed() > SPIN_LIMIT {
                        return;
                    }
                    std::thread::yield_now();
                } else {
                    std::hint::spin_loop();
                }
            }
            None => return,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    fn pool(n: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    }

    #[test]
    fn kept_warm_workers_run_jobs_and_stop_by_themselves_once_idle() {
        pool(3).install(|| {
            let _step = keep_warm();
            assert_eq!(warm_workers(), 2, "both other workers poll");
            // a second call while they poll starts no more
            let _step = keep_warm();
            assert!(warm_workers() <= 2);
            // the pool still runs parallel work, with the usual result
            let s: u64 = (0..100_000u64).into_par_iter().map(|i| i * i).sum();
            assert_eq!(s, (0..100_000u64).map(|i| i * i).sum::<u64>());
            // idle for far longer than SPIN_LIMIT: they return to rayon
            let t = Instant::now();
            while warm_workers() > 0 && t.elapsed() < Duration::from_secs(5) {
                std::thread::sleep(SPIN_LIMIT);
            }
            assert_eq!(warm_workers(), 0, "the pollers stopped");
            // and the next call starts them again
            let _step = keep_warm();
            assert_eq!(warm_workers(), 2);
        });
    }

    #[test]
    fn nothing_is_kept_warm_outside_a_pool_or_in_a_pool_of_one() {
        let step = keep_warm();
        assert_eq!(warm_workers(), 0);
        assert_eq!(STEPPING.with(Cell::get), 1);
        drop(step);
        assert_eq!(STEPPING.with(Cell::get), 0, "the guard ends the step");
        pool(1).install(|| {
            let _step = keep_warm();
            assert_eq!(warm_workers(), 0);
        });
    }
}
