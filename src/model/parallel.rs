//! How the particle loops are shared between the pool's threads ([`for_each_chunk`] and its
//! slice forms), and how the pool's other workers stay ready for them during a step
//! ([`keep_warm`]).
//!
//! A rayon loop cuts n items on 2 threads into about four leaves, and splits further only where a
//! thread steals. On a shared host one core is often slowed by another tenant for a whole pass,
//! and the other core then waits for the slow core's last leaf. Capping a leaf at `LEAF` items let
//! the free core take over all but the last `LEAF` of the slow core's work (n = 27 dam break,
//! `harness bench dam-break --threads 2 --scaling`, 600 steps, 10 blocks, binaries alternated:
//! 1.81-1.85x uncapped, 1.86-1.92x with leaves of 128; 1024, 512, 256 and 64 lay between).
//!
//! But at the end of every rayon loop the thread that runs out of leaves waits in `join`, and
//! rayon puts it to sleep after 10-20 µs; on these VMs it runs again some 40 µs after the wake-up.
//! So the step's loops run on [`for_each_chunk`] instead: contiguous shares claimed in chunks of at
//! most `LEAF` that shrink to [`MIN_CHUNK`] as a share runs out, taken over from the back by a
//! thread that is done, and a first thread that polls for the others instead of sleeping.
//!
//! Which thread runs an item changes from run to run, never how: every such loop writes each
//! item's own result, so the bits do not depend on it.

use rayon::Yield;
use std::cell::{Cell, RefCell};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The largest chunk, in items, that [`for_each_chunk`] hands out.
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
                if idle_rounds.is_multiple_of(YIELD_EVERY) && last_job.elapsed() > SPIN_LIMIT {
                    return;
                }
                pause(idle_rounds);
            }
            None => return,
        }
    }
}

/// A polling thread gives its core to the OS every this many rounds.
const YIELD_EVERY: u32 = 64;

/// One round of polling: a spin-loop hint, or every [`YIELD_EVERY`] rounds a `sched_yield`, so that
/// anything else waiting for the core (another run's thread, the thread being waited for) runs.
fn pause(round: u32) {
    if round.is_multiple_of(YIELD_EVERY) {
        std::thread::yield_now();
    } else {
        std::hint::spin_loop();
    }
}

/// The smallest chunk [`for_each_chunk`] hands out: the last chunks of a loop shrink to this, so
/// the thread that finishes first waits for at most this many of the other's items.
pub const MIN_CHUNK: usize = 16;

/// Runs `body(range)` over chunks that cover 0..n, on all workers of the current pool, and returns
/// when all have run. Each worker owns one contiguous share of 0..n and runs it front to back in
/// chunks; a worker done with its own share takes chunks from the back of the share with most left.
///
/// Why not a rayon `for_each`: at the end of a rayon loop the thread that runs out of leaves waits
/// in `join` for the other's last leaf, and rayon puts a waiting thread to sleep after 10-20 µs;
/// it then runs again only about 40 µs after it is woken on these VMs. On the n = 27 dam break
/// on 2 threads a thread slept that way nearly three times a step (`perf record -e
/// sched:sched_switch`: 844 sleeps in `join` in 310 steps, most at the ends of the pressure and
/// density passes). Here the chunks shrink from [`LEAF`] to [`MIN_CHUNK`] items as a share runs
/// out, so the threads finish within a few microseconds of each other, and the thread that
/// finishes first polls for the others (giving its core away every 64 rounds, as
/// [`keep_warm`]'s pollers do) instead of sleeping. A worker that starts late finds its share
/// taken over; one that never starts is not waited for.
///
/// The shares are contiguous so that each core streams through its own part of the arrays, as
/// with rayon's halves; handing out chunks in turn from one counter interleaved the cores and
/// made the dam break's step about 8 % slower.
///
/// `body` must be safe to call for any index from any thread; which thread runs an index changes
/// from run to run. Loops whose items write only their own results therefore keep their bits.
pub fn for_each_chunk(n: usize, body: impl Fn(std::ops::Range<usize>) + Sync) {
    chunk_loop(n, MIN_CHUNK, LEAF, body);
}

/// `body(i, &mut a[i])` for every i, each item a chunk of its own: for loops of few items that
/// are each a large piece of work (a neighbour-list build's chunks of queries).
pub fn for_each_job<A: Send>(a: &mut [A], body: impl Fn(usize, &mut A) + Sync) {
    let da = Disjoint::new(a);
    // SAFETY: chunk_loop hands out disjoint ranges
    chunk_loop(da.len, 1, 1, |r| {
        let start = r.start;
        for (k, a) in unsafe { da.chunk(r) }.iter_mut().enumerate() {
            body(start + k, a);
        }
    });
}

/// [`for_each_chunk`] with chunks of `min..=max` items (a share's last may be shorter).
fn chunk_loop(n: usize, min: usize, max: usize, body: impl Fn(std::ops::Range<usize>) + Sync) {
    let threads = rayon::current_num_threads();
    if threads <= 1 || n <= min {
        if n > 0 {
            body(0..n);
        }
        return;
    }
    let shares = Shares::new(n, threads, min, max);
    let work = |me: usize| {
        while let Some(r) = shares.claim(me) {
            body(r);
        }
    };
    let helper = || {
        let me = shares.started.fetch_add(1, Ordering::AcqRel) + 1;
        // counted even if `body` panics, so the first thread does not poll for it forever
        let _done = Finished(&shares.finished);
        work(me);
    };
    rayon::join(
        || {
            work(0);
            shares.wait_for_started_helpers();
        },
        || spread(threads - 1, &helper),
    );
}

/// Runs `helper` on `k` workers: one here, the rest as jobs that idle workers steal.
fn spread(k: usize, helper: &(impl Fn() + Sync)) {
    if k <= 1 {
        helper();
    } else {
        rayon::join(helper, || spread(k - 1, helper));
    }
}

/// At most this many shares: the first workers own one each, any further ones only take from
/// the back of the others' (so a loop allocates nothing).
const MAX_SHARES: usize = 16;

/// The shared state of one [`for_each_chunk`]: what is left of each worker's share, as
/// `lo << 32 | hi`, claimed from the front by its owner and from the back by the others.
struct Shares {
    left: [Padded; MAX_SHARES],
    /// How many of `left` are in use.
    shares: usize,
    /// The chunk sizes, in items.
    min: usize,
    max: usize,
    /// Helpers that have begun claiming, and those that have stopped.
    started: AtomicUsize,
    finished: AtomicUsize,
}

impl Shares {
    fn new(n: usize, threads: usize, min: usize, max: usize) -> Self {
        assert!(n < u32::MAX as usize, "a loop of fewer than 2^32 items");
        let shares = threads.min(MAX_SHARES);
        let left = std::array::from_fn(|t| {
            let (lo, hi) = if t < shares {
                (n * t / shares, n * (t + 1) / shares)
            } else {
                (0, 0)
            };
            Padded(AtomicU64::new(((lo as u64) << 32) | hi as u64))
        });
        Shares {
            left,
            shares,
            min,
            max,
            started: AtomicUsize::new(0),
            finished: AtomicUsize::new(0),
        }
    }

    /// The next chunk for worker `me`: from the front of its own share, else from the back of
    /// the share with most left. A chunk is half of what is left of the share, between `min` and
    /// `max` items.
    fn claim(&self, me: usize) -> Option<std::ops::Range<usize>> {
        if me < self.shares
            && let Some(r) = self.take(me, true)
        {
            return Some(r);
        }
        loop {
            let (victim, most) = (0..self.shares)
                .map(|t| {
                    let (lo, hi) = unpack(self.left[t].load(Ordering::Relaxed));
                    (t, hi.saturating_sub(lo))
                })
                .max_by_key(|&(_, left)| left)?;
            if most == 0 {
                return None;
            }
            if let Some(r) = self.take(victim, false) {
                return Some(r);
            }
        }
    }

    /// A chunk off the front (`front`) or back of share `t`, or None once it is empty.
    fn take(&self, t: usize, front: bool) -> Option<std::ops::Range<usize>> {
        let share = &self.left[t];
        let mut cur = share.load(Ordering::Relaxed);
        loop {
            let (lo, hi) = unpack(cur);
            if lo >= hi {
                return None;
            }
            let size = ((hi - lo) / 2).clamp(self.min, self.max).min(hi - lo);
            let (r, next) = if front {
                (lo..lo + size, (lo + size, hi))
            } else {
                (hi - size..hi, (lo, hi - size))
            };
            let next = ((next.0 as u64) << 32) | next.1 as u64;
            match share.compare_exchange_weak(cur, next, Ordering::Relaxed, Ordering::Relaxed) {
                Ok(_) => return Some(r),
                Err(now) => cur = now,
            }
        }
    }

    /// Polls until every helper that has started has finished (its last chunk). rayon's `join`
    /// then finds the helpers' jobs done, or runs a helper no worker took, which finds nothing.
    /// The memory the helpers wrote is published by `join` itself.
    fn wait_for_started_helpers(&self) {
        let mut rounds = 0u32;
        while self.started.load(Ordering::Acquire) != self.finished.load(Ordering::Acquire) {
            rounds += 1;
            pause(rounds);
        }
    }
}

/// One share's counter on cache lines of its own: an owner's claims then do not take the line
/// from the other owners' cores (128 bytes, as the adjacent-line prefetcher pairs lines).
#[repr(align(128))]
struct Padded(AtomicU64);

impl std::ops::Deref for Padded {
    type Target = AtomicU64;
    fn deref(&self) -> &AtomicU64 {
        &self.0
    }
}

fn unpack(v: u64) -> (usize, usize) {
    ((v >> 32) as usize, (v & 0xffff_ffff) as usize)
}

/// Counts a helper as finished when it goes out of scope.
struct Finished<'a>(&'a AtomicUsize);

impl Drop for Finished<'_> {
    fn drop(&mut self) {
        self.0.fetch_add(1, Ordering::AcqRel);
    }
}

/// A slice that [`chunks_mut`] and its kin hand out in disjoint chunks to several threads at once.
struct Disjoint<T> {
    ptr: *mut T,
    len: usize,
}

// SAFETY: the chunk loops give each index to exactly one chunk, so no two threads touch one item
unsafe impl<T: Send> Sync for Disjoint<T> {}
unsafe impl<T: Send> Send for Disjoint<T> {}

impl<T> Disjoint<T> {
    fn new(s: &mut [T]) -> Self {
        Disjoint {
            ptr: s.as_mut_ptr(),
            len: s.len(),
        }
    }

    /// SAFETY: no other reference into `r` may exist while the returned slice lives.
    #[allow(clippy::mut_from_ref)]
    unsafe fn chunk(&self, r: std::ops::Range<usize>) -> &mut [T] {
        assert!(r.start <= r.end && r.end <= self.len);
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(r.start), r.end - r.start) }
    }
}

/// `body(start, &mut a[start..end])` for disjoint chunks covering `a`, as [`for_each_chunk`].
pub fn chunks_mut<A: Send>(a: &mut [A], body: impl Fn(usize, &mut [A]) + Sync) {
    let da = Disjoint::new(a);
    // SAFETY: for_each_chunk hands out disjoint ranges
    for_each_chunk(da.len, |r| body(r.start, unsafe { da.chunk(r) }));
}

/// As [`chunks_mut`], with the same chunk of two slices of one length.
pub fn chunks_mut2<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    body: impl Fn(usize, &mut [A], &mut [B]) + Sync,
) {
    assert_eq!(a.len(), b.len(), "slices of one length");
    let (da, db) = (Disjoint::new(a), Disjoint::new(b));
    // SAFETY: for_each_chunk hands out disjoint ranges
    for_each_chunk(da.len, |r| unsafe {
        body(r.start, da.chunk(r.clone()), db.chunk(r))
    });
}

/// As [`chunks_mut`], with the same chunk of three slices of one length.
pub fn chunks_mut3<A: Send, B: Send, C: Send>(
    a: &mut [A],
    b: &mut [B],
    c: &mut [C],
    body: impl Fn(usize, &mut [A], &mut [B], &mut [C]) + Sync,
) {
    assert!(
        a.len() == b.len() && b.len() == c.len(),
        "slices of one length"
    );
    let (da, db, dc) = (Disjoint::new(a), Disjoint::new(b), Disjoint::new(c));
    // SAFETY: for_each_chunk hands out disjoint ranges
    for_each_chunk(da.len, |r| unsafe {
        body(
            r.start,
            da.chunk(r.clone()),
            db.chunk(r.clone()),
            dc.chunk(r),
        )
    });
}

/// `body(i, &mut a[i])` for every i, as [`for_each_chunk`].
pub fn for_each_mut<A: Send>(a: &mut [A], body: impl Fn(usize, &mut A) + Sync) {
    chunks_mut(a, |s, a| {
        for (k, a) in a.iter_mut().enumerate() {
            body(s + k, a);
        }
    });
}

/// `body(i, &mut a[i], &mut b[i])` for every i, as [`for_each_chunk`].
pub fn for_each_mut2<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    body: impl Fn(usize, &mut A, &mut B) + Sync,
) {
    chunks_mut2(a, b, |s, a, b| {
        for (k, (a, b)) in a.iter_mut().zip(b).enumerate() {
            body(s + k, a, b);
        }
    });
}

/// `body(i, &mut a[i], &mut b[i], &mut c[i])` for every i, as [`for_each_chunk`].
pub fn for_each_mut3<A: Send, B: Send, C: Send>(
    a: &mut [A],
    b: &mut [B],
    c: &mut [C],
    body: impl Fn(usize, &mut A, &mut B, &mut C) + Sync,
) {
    chunks_mut3(a, b, c, |s, a, b, c| {
        for (k, (a, (b, c))) in a.iter_mut().zip(b.iter_mut().zip(c)).enumerate() {
            body(s + k, a, b, c);
        }
    });
}

/// The largest of `values` by `nan_max`'s rule for non-negative numbers (NaN wins), kept as
/// bits: for f64 >= +0 and NaN of either sign the integer order of the bits is that order, so
/// threads can fold their chunks' maxima in with one `fetch_max` each, in any order, exactly.
pub struct MaxNonNegative(AtomicU64);

impl MaxNonNegative {
    pub fn new() -> Self {
        MaxNonNegative(AtomicU64::new(0.0f64.to_bits()))
    }
    /// Folds in `v`, which must be >= +0 or NaN.
    pub fn fold(&self, v: f64) {
        debug_assert!(v.is_nan() || v.is_sign_positive());
        self.0.fetch_max(v.to_bits(), Ordering::Relaxed);
    }
    pub fn get(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }
}

impl Default for MaxNonNegative {
    fn default() -> Self {
        Self::new()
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

    /// How often each index of 0..n was handed out by `for_each_chunk`, and whether the chunks
    /// kept within MIN_CHUNK..=LEAF items (the last of a share may be shorter).
    fn hand_out(n: usize) -> (Vec<usize>, usize) {
        let seen: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
        let longest = AtomicUsize::new(0);
        for_each_chunk(n, |r| {
            longest.fetch_max(r.len(), Ordering::Relaxed);
            for i in r {
                seen[i].fetch_add(1, Ordering::Relaxed);
            }
        });
        let seen = seen.into_iter().map(AtomicUsize::into_inner).collect();
        (seen, longest.into_inner())
    }

    #[test]
    fn the_chunk_loop_runs_every_index_once_on_any_pool() {
        for threads in [1, 2, 3, MAX_SHARES + 1] {
            pool(threads).install(|| {
                let _step = keep_warm();
                for n in [0, 1, MIN_CHUNK, MIN_CHUNK + 1, 1000, 19_683] {
                    let (seen, longest) = hand_out(n);
                    assert!(seen.iter().all(|&c| c == 1), "{threads} threads, n = {n}");
                    if threads > 1 && n > MIN_CHUNK {
                        assert!(longest <= LEAF, "{threads} threads, n = {n}: {longest}");
                    }
                }
            });
        }
        // outside any pool: rayon's global pool
        assert!(hand_out(5000).0.iter().all(|&c| c == 1));
    }

    #[test]
    fn the_chunk_loops_write_each_item_as_the_serial_loop_does() {
        let n = 10_007;
        let f = |i: usize| (i as f64 * 0.37).sin();
        pool(2).install(|| {
            let _step = keep_warm();
            let (mut a, mut b, mut c) = (vec![0.0; n], vec![0usize; n], vec![0.0; n]);
            for_each_mut3(&mut a, &mut b, &mut c, |i, a, b, c| {
                *a = f(i);
                *b = i;
                *c = -f(i);
            });
            assert!((0..n).all(|i| a[i] == f(i) && b[i] == i && c[i] == -f(i)));
            for_each_mut2(&mut a, &mut b, |i, a, b| {
                *a += 1.0;
                *b += i;
            });
            assert!((0..n).all(|i| a[i] == f(i) + 1.0 && b[i] == 2 * i));
            chunks_mut(&mut c, |s, c| {
                for (k, c) in c.iter_mut().enumerate() {
                    *c = (s + k) as f64;
                }
            });
            assert!((0..n).all(|i| c[i] == i as f64));
            // one job an item
            let mut jobs = vec![0usize; 37];
            for_each_job(&mut jobs, |i, j| *j += i * i);
            assert!((0..37).all(|i| jobs[i] == i * i));
        });
    }

    #[test]
    fn a_worker_that_never_starts_is_not_waited_for() {
        use std::sync::atomic::AtomicBool;
        let p = pool(2);
        let release = Arc::new(AtomicBool::new(false));
        let busy = Arc::new(AtomicBool::new(false));
        // the other worker is held in a job of its own for the whole loop
        let (r, b) = (Arc::clone(&release), Arc::clone(&busy));
        p.spawn(move || {
            b.store(true, Ordering::Release);
            while !r.load(Ordering::Acquire) {
                std::thread::sleep(Duration::from_micros(100));
            }
        });
        while !busy.load(Ordering::Acquire) {
            std::thread::yield_now();
        }
        let seen = p.install(|| hand_out(5000).0);
        release.store(true, Ordering::Release);
        assert!(
            seen.iter().all(|&c| c == 1),
            "the first thread ran both shares"
        );
    }

    #[test]
    fn a_panic_in_the_chunk_loop_reaches_the_caller() {
        let r = std::panic::catch_unwind(|| {
            pool(2).install(|| {
                for_each_chunk(10_000, |r| assert!(!r.contains(&7777), "item 7777"));
            })
        });
        assert!(r.is_err());
    }

    #[test]
    fn the_folded_maximum_is_the_serial_nan_max_in_any_order() {
        let v: Vec<f64> = (0..5000)
            .map(|i| ((i * 7919) % 1013) as f64 * 1e-3)
            .collect();
        let serial = v
            .iter()
            .fold(0.0, |m, &x| crate::model::verlet::nan_max(m, x));
        let m = MaxNonNegative::new();
        pool(2).install(|| for_each_chunk(v.len(), |r| r.for_each(|i| m.fold(v[i]))));
        assert_eq!(m.get().to_bits(), serial.to_bits());
        assert_eq!(MaxNonNegative::new().get().to_bits(), 0.0f64.to_bits());
        let m = MaxNonNegative::new();
        for x in [0.5, f64::NAN, f64::INFINITY, -f64::NAN, 2.0] {
            m.fold(x);
        }
        assert!(m.get().is_nan(), "a NaN is kept, as nan_max keeps it");
    }
}
