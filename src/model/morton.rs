//! Morton (Z-order) ordering of particles: sorting particles by the interleaved bits of their
//! cell coordinates puts particles that are near in space near in memory, so a neighbour loop
//! touches a few cache lines per particle instead of scattering over the whole array. Scenes
//! place their particles in this order; the cell grid then holds each cell's particles as one
//! ascending, mostly contiguous index run.

use glam::DVec3;

/// Spreads the low 21 bits of `v` to every third bit.
fn spread(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | x << 32) & 0x1f00000000ffff;
    x = (x | x << 16) & 0x1f0000ff0000ff;
    x = (x | x << 8) & 0x100f00f00f00f00f;
    x = (x | x << 4) & 0x10c30c30c30c30c3;
    x = (x | x << 2) & 0x1249249249249249;
    x
}

/// The Morton code of integer cell coordinates (each below 2^21).
pub fn code(c: [u64; 3]) -> u64 {
    spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2
}

/// A permutation putting `points` in Morton order of cells of side `cell` (stable: points in
/// one cell keep their relative order).
pub fn order(points: &[DVec3], cell: f64) -> Vec<usize> {
    let lo = points.iter().fold(DVec3::splat(f64::MAX), |a, p| a.min(*p));
    let key = |p: DVec3| {
        let q = ((p - lo) / cell).max(DVec3::ZERO);
        code([q.x as u64, q.y as u64, q.z as u64])
    };
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by_key(|&i| key(points[i]));
    idx
}

/// `v` reordered so that element k is `v[perm[k]]`.
pub fn apply<T: Copy>(v: &[T], perm: &[usize]) -> Vec<T> {
    perm.iter().map(|&i| v[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_interleave_bits_and_order_a_lattice_in_z_curves() {
        assert_eq!(code([1, 0, 0]), 1);
        assert_eq!(code([0, 1, 0]), 2);
        assert_eq!(code([0, 0, 1]), 4);
        assert_eq!(code([3, 3, 3]), 63);
        assert_eq!(code([(1 << 21) - 1, 0, 0]), 0x1249249249249249);
        // a 4^3 lattice: every aligned 2x2x2 block is 8 consecutive entries
        let pts: Vec<DVec3> = (0..64)
            .map(|i| DVec3::new((i % 4) as f64, ((i / 4) % 4) as f64, (i / 16) as f64))
            .collect();
        let perm = order(&pts, 1.0);
        for block in perm.chunks(8) {
            let c0 = (pts[block[0]] / 2.0).floor();
            assert!(block.iter().all(|&i| (pts[i] / 2.0).floor() == c0));
        }
        let mut sorted = perm.clone();
        sorted.sort();
        assert_eq!(sorted, (0..64).collect::<Vec<_>>());
    }
}
