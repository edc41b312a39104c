//! This machine's limits, measured on one core (issue 24: where the step stands against them):
//! the peak rate of fused multiply-adds in f64 and f32, at 256 and 512 bits, and the rate of
//! 64-byte loads at random indices into a 2 MB array (a neighbour list's gathers of particle
//! records from an array the size of a cell's particle data, which does not fit in L1).
//!
//! `cargo run --release --example machine_limits` (pin it with `taskset -c 1` on a busy
//! machine). Each figure is the best of seven repetitions.

use std::hint::black_box;
use std::time::Instant;

/// Independent FMA chains: enough to cover the FMA latency (4 cycles) on two pipes, and few
/// enough that they and the two operands fit in the 16 registers of AVX2 (more spill to memory
/// and halve the rate).
const CHAINS: usize = 12;

/// The best of seven timings of `f`, in seconds.
fn best(mut f: impl FnMut()) -> f64 {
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

    /// `iters` rounds of CHAINS independent 256-bit f64 FMAs; returns a value so none is dead.
    #[target_feature(enable = "avx2,fma")]
    pub fn fma_f64_256(iters: u64) -> f64 {
        let (a, b) = (_mm256_set1_pd(0.999_999), _mm256_set1_pd(1e-9));
        let mut acc = [_mm256_set1_pd(1.0); CHAINS];
        for _ in 0..iters {
            for x in acc.iter_mut() {
                *x = _mm256_fmadd_pd(*x, a, b);
            }
        }
        let mut out = [0.0; 4];
        let s = acc
            .iter()
            .fold(_mm256_setzero_pd(), |s, x| _mm256_add_pd(s, *x));
        // SAFETY: `out` holds four f64
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), s) };
        out.iter().sum()
    }

    #[target_feature(enable = "avx2,fma")]
    pub fn fma_f32_256(iters: u64) -> f32 {
        let (a, b) = (_mm256_set1_ps(0.999_9), _mm256_set1_ps(1e-6));
        let mut acc = [_mm256_set1_ps(1.0); CHAINS];
        for _ in 0..iters {
            for x in acc.iter_mut() {
                *x = _mm256_fmadd_ps(*x, a, b);
            }
        }
        let mut out = [0.0; 8];
        let s = acc
            .iter()
            .fold(_mm256_setzero_ps(), |s, x| _mm256_add_ps(s, *x));
        // SAFETY: `out` holds eight f32
        unsafe { _mm256_storeu_ps(out.as_mut_ptr(), s) };
        out.iter().sum()
    }

    #[target_feature(enable = "avx512f")]
    pub fn fma_f64_512(iters: u64) -> f64 {
        let (a, b) = (_mm512_set1_pd(0.999_999), _mm512_set1_pd(1e-9));
        let mut acc = [_mm512_set1_pd(1.0); CHAINS];
        for _ in 0..iters {
            for x in acc.iter_mut() {
                *x = _mm512_fmadd_pd(*x, a, b);
            }
        }
        _mm512_reduce_add_pd(
            acc.iter()
                .fold(_mm512_setzero_pd(), |s, x| _mm512_add_pd(s, *x)),
        )
    }

    #[target_feature(enable = "avx512f")]
    pub fn fma_f32_512(iters: u64) -> f32 {
        let (a, b) = (_mm512_set1_ps(0.999_9), _mm512_set1_ps(1e-6));
        let mut acc = [_mm512_set1_ps(1.0); CHAINS];
        for _ in 0..iters {
            for x in acc.iter_mut() {
                *x = _mm512_fmadd_ps(*x, a, b);
            }
        }
        _mm512_reduce_add_ps(
            acc.iter()
                .fold(_mm512_setzero_ps(), |s, x| _mm512_add_ps(s, *x)),
        )
    }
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
        let flops = |lanes: usize| (iters * CHAINS as u64 * lanes as u64 * 2) as f64;
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            // SAFETY: the features were detected
            let t = best(|| {
                black_box(unsafe { x86::fma_f64_256(black_box(iters)) });
            });
            rows.push(("f64 FMA, 256-bit".into(), flops(4) / t / 1e9, "GFLOP/s"));
            let t = best(|| {
                black_box(unsafe { x86::fma_f32_256(black_box(iters)) });
            });
            rows.push(("f32 FMA, 256-bit".into(), flops(8) / t / 1e9, "GFLOP/s"));
        }
        if is_x86_feature_detected!("avx512f") {
            let t = best(|| {
                black_box(unsafe { x86::fma_f64_512(black_box(iters)) });
            });
            rows.push(("f64 FMA, 512-bit".into(), flops(8) / t / 1e9, "GFLOP/s"));
            let t = best(|| {
                black_box(unsafe { x86::fma_f32_512(black_box(iters)) });
            });
            rows.push(("f32 FMA, 512-bit".into(), flops(16) / t / 1e9, "GFLOP/s"));
        }
    }
    // 2 MB of 64-byte records and 4 M random indices into them (SplitMix64)
    let n = (2 << 20) / 64;
    let records: Vec<Record> = (0..n).map(|i| Record([i as f64; 8])).collect();
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let idx: Vec<u32> = (0..(4 << 20))
        .map(|_| {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) % n as u64) as u32
        })
        .collect();
    let t = best(|| {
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
