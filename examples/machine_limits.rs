//! This machine's limits, measured on one core (issue 24: where the step stands against them):
//! the peak rate of fused multiply-adds in f64 and f32, at 256 and 512 bits, and the rate of
//! 64-byte loads at random indices into a 2 MB array (a neighbour list's gathers of particle
//! records from an array the size of a cell's particle data, which does not fit in L1).
//!
//! `cargo run --release --example machine_limits` (pin it with `taskset -c 1` on a busy
//! machine). Each figure is the best of seven repetitions.

use cellsph::model::rng::SplitMix64;
use std::hint::black_box;
use std::time::Instant;

/// Independent FMA chains: enough to cover the FMA latency (4 cycles) on two pipes, and few
/// enough that they and the two operands fit in the 16 registers of AVX2 (more spill to memory
/// and halve the rate).
const CHAINS: usize = 12;

/// The best of seven timings of `f`, in seconds.
fn best(f: &dyn Fn()) -> f64 {
    (0..7)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::CHAINS;
    use std::arch::x86_64::*;
    use std::hint::black_box;

    /// `$name(iters)`: `iters` rounds of CHAINS independent FMAs on the vectors `$set1` makes
    /// (`$fma` multiplies and adds them), the accumulators kept alive by `black_box`.
    macro_rules! fma_rounds {
        ($name:ident, $features:literal, $set1:ident, $fma:ident, $a:expr, $b:expr) => {
            #[target_feature(enable = $features)]
            pub fn $name(iters: u64) {
                let (a, b) = ($set1($a), $set1($b));
                let mut acc = [$set1(1.0); CHAINS];
                for _ in 0..iters {
                    for x in acc.iter_mut() {
                        *x = $fma(*x, a, b);
                    }
                }
                black_box(acc);
            }
        };
    }

    fma_rounds!(
        f64_256,
        "avx2,fma",
        _mm256_set1_pd,
        _mm256_fmadd_pd,
        0.999_999,
        1e-9
    );
    fma_rounds!(
        f32_256,
        "avx2,fma",
        _mm256_set1_ps,
        _mm256_fmadd_ps,
        0.999_9,
        1e-6
    );
    fma_rounds!(
        f64_512,
        "avx512f",
        _mm512_set1_pd,
        _mm512_fmadd_pd,
        0.999_999,
        1e-9
    );
    fma_rounds!(
        f32_512,
        "avx512f",
        _mm512_set1_ps,
        _mm512_fmadd_ps,
        0.999_9,
        1e-6
    );
}

/// One 64-byte record, aligned to a cache line.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Record([f64; 8]);

/// Sums the records at `idx`: one 64-byte load per index, the indices known in advance (as a
/// neighbour list's are), so the loads can overlap.
fn gather(records: &[Record], idx: &[u32]) -> f64 {
    let mut acc = [0.0f64; 8];
    for &i in idx {
        let r = &records[i as usize].0;
        for k in 0..8 {
            acc[k] += r[k];
        }
    }
    acc.iter().sum()
}

fn main() {
    let iters = 20_000_000u64;
    let mut rows: Vec<(String, f64, &str)> = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        // the best rate of `rounds` on vectors of `lanes` values
        let mut fma = |what: &str, lanes: u64, rounds: &dyn Fn()| {
            let flops = (iters * CHAINS as u64 * lanes * 2) as f64;
            rows.push((what.into(), flops / best(rounds) / 1e9, "GFLOP/s"));
        };
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            // SAFETY (each call): the features were detected
            fma("f64 FMA, 256-bit", 4, &|| unsafe {
                x86::f64_256(black_box(iters))
            });
            fma("f32 FMA, 256-bit", 8, &|| unsafe {
                x86::f32_256(black_box(iters))
            });
        }
        if is_x86_feature_detected!("avx512f") {
            fma("f64 FMA, 512-bit", 8, &|| unsafe {
                x86::f64_512(black_box(iters))
            });
            fma("f32 FMA, 512-bit", 16, &|| unsafe {
                x86::f32_512(black_box(iters))
            });
        }
    }
    // 2 MB of 64-byte records and 4 M random indices into them
    let n = (2 << 20) / 64;
    let records: Vec<Record> = (0..n).map(|i| Record([i as f64; 8])).collect();
    let mut rng = SplitMix64::new(24);
    let idx: Vec<u32> = (0..(4 << 20))
        .map(|_| (rng.next_u64() % n as u64) as u32)
        .collect();
    let t = best(&|| {
        black_box(gather(black_box(&records), black_box(&idx)));
    });
    let loads = idx.len() as f64 / t;
    rows.push((
        "64-byte loads at random indices, 2 MB array".into(),
        loads / 1e6,
        "M loads/s",
    ));
    rows.push(("  the same as bandwidth".into(), loads * 64.0 / 1e9, "GB/s"));
    println!("| one core of this machine | rate | unit |\n|---|---|---|");
    for (what, v, unit) in rows {
        println!("| {what} | {v:.1} | {unit} |");
    }
}
