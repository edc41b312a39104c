//! Neighbour search: a uniform cell list (counting sort of particles into cubic cells) and Verlet
//! lists built from it with a skin, rebuilt only once some particle has moved half the skin
//! (docs/model.md 2.1). Lists are compressed rows, each particle's neighbours in ascending index
//! order, so every sum over them runs in a fixed order whatever the thread count.

use crate::model::parallel;
use glam::DVec3;
use rayon::prelude::*;
use std::ops::Range;

/// Particles sorted into cubic cells of side `cell`.
#[derive(Clone, Debug)]
pub struct CellGrid {
    origin: DVec3,
    inv_cell: f64,
    dims: [usize; 3],
    /// start[c]..start[c+1] indexes `items` for cell c
    start: Vec<u32>,
    items: Vec<u32>,
    /// The points in `items` order, so a scan over a run of cells reads memory in sequence.
    sorted: Vec<DVec3>,
}

impl CellGrid {
    pub fn build(points: &[DVec3], cell: f64) -> CellGrid {
        assert!(cell > 0.0);
        let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
        for p in points {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if points.is_empty() {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        // A blown-up particle can stretch the box enormously: then widen the cells so the grid
        // never holds more than a few cells per point (the search stays exact, only slower).
        let max_cells = (8 * points.len()).max(4096) as f64;
        let span = (hi - lo).max(DVec3::splat(cell));
        let wanted = (span.x / cell + 1.0) * (span.y / cell + 1.0) * (span.z / cell + 1.0);
        let cell = if wanted.is_finite() && wanted <= max_cells {
            cell
        } else if span.is_finite() {
            cell.max((span.x * span.y * span.z / max_cells).cbrt())
        } else {
            f64::MAX / 4.0
        };
        let inv_cell = 1.0 / cell;
        let ext = (hi - lo) * inv_cell;
        let dims = [ext.x, ext.y, ext.z].map(|e| {
            if e.is_finite() {
                (e.floor() as usize + 1).min(1 << 20)
            } else {
                1
            }
        });
        let mut grid = CellGrid {
            origin: lo,
            inv_cell,
            dims,
            start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            items: vec![0; points.len()],
            sorted: Vec::new(),
        };
        let cells: Vec<usize> = points
            .par_iter()
            .with_min_len(4096)
            .map(|p| grid.cell_of(*p))
            .collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 0..grid.start.len() - 1 {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        grid.sorted = grid.items.iter().map(|&i| points[i as usize]).collect();
        grid
    }

    fn coords(&self, p: DVec3) -> [usize; 3] {
        let q = (p - self.origin) * self.inv_cell;
        let mut c = [0usize; 3];
        for (a, v) in [q.x, q.y, q.z].into_iter().enumerate() {
            c[a] = if v.is_finite() && v > 0.0 {
                (v as usize).min(self.dims[a] - 1)
            } else {
                0
            };
        }
        c
    }

    fn cell_of(&self, p: DVec3) -> usize {
        let [x, y, z] = self.coords(p);
        (z * self.dims[1] + y) * self.dims[0] + x
    }

    /// The indices j of every point with |points[j] - q| < radius, ascending, into `out`.
    pub fn neighbours_of(&self, q: DVec3, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let r2 = radius * radius;
        let lo = self.coords(q - DVec3::splat(radius));
        let hi = self.coords(q + DVec3::splat(radius));
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                // one contiguous run of cells along x
                let row = (z * self.dims[1] + y) * self.dims[0];
                let (a, b) = (
                    self.start[row + lo[0]] as usize,
                    self.start[row + hi[0] + 1] as usize,
                );
                for (p, &j) in self.sorted[a..b].iter().zip(&self.items[a..b]) {
                    if (*p - q).length_squared() < r2 {
                        out.push(j);
                    }
                }
            }
        }
        // ascending j: the pair loops then read neighbour data in memory order
        out.sort_unstable();
    }
}

/// Neighbour lists in compressed rows.
#[derive(Clone, Debug, Default)]
pub struct PairList {
    pub offsets: Vec<u32>,
    pub idx: Vec<u32>,
}

impl PairList {
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.idx[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    pub fn total(&self) -> usize {
        self.idx.len()
    }

    /// Lists for `queries` against `points` within `radius`, keeping pairs that `keep(i, j)` allows.
    pub fn build(
        queries: &[DVec3],
        points: &[DVec3],
        radius: f64,
        keep: impl Fn(usize, usize) -> bool + Sync,
    ) -> PairList {
        let mut list = PairList::default();
        list.rebuild(queries, points, radius, keep);
        list
    }

    /// [`Self::build`] into this list's storage, which keeps its capacity: a rebuild then
    /// neither allocates its lists nor faults their pages in again.
    pub fn rebuild(
        &mut self,
        queries: &[DVec3],
        points: &[DVec3],
        radius: f64,
        keep: impl Fn(usize, usize) -> bool + Sync,
    ) {
        const CHUNK: usize = 512;
        // cells of half the radius: the 5^3 cells around a query hold 15.6 r^3 of space to test
        // against its 4.2 r^3 sphere, where cells of side r (3^3 of them) hold 27 r^3; the list
        // build of the n = 27 dam break took 9.2 ms instead of 16.1 on one thread
        let grid = CellGrid::build(points, 0.5 * radius.max(1e-12));
        // a chunk's indices are sized from the last build's entries per query, so rarely regrow
        let rows = self.offsets.len().saturating_sub(1).max(1);
        let per_query = self.idx.len().div_ceil(rows) + 4;
        // each chunk of queries fills its own (row lengths, indices), one chunk a job; the
        // chunks are then copied into place in order, so the lists do not depend on the thread
        // count
        let mut chunks = vec![(Vec::new(), Vec::new()); queries.len().div_ceil(CHUNK)];
        parallel::for_each_job(&mut chunks, |c, (lens, idx): &mut (Vec<u32>, Vec<u32>)| {
            let qs = &queries[c * CHUNK..((c + 1) * CHUNK).min(queries.len())];
            lens.reserve(qs.len());
            idx.reserve(qs.len() * per_query);
            let mut buf = Vec::new();
            for (k, q) in qs.iter().enumerate() {
                let i = c * CHUNK + k;
                grid.neighbours_of(*q, radius, &mut buf);
                let before = idx.len();
                idx.extend(buf.iter().copied().filter(|&j| keep(i, j as usize)));
                lens.push((idx.len() - before) as u32);
            }
        });
        // where each chunk's indices start
        let mut base = Vec::with_capacity(chunks.len());
        let mut total = 0usize;
        for (_, part) in &chunks {
            base.push(total as u32);
            total += part.len();
        }
        let PairList { offsets, idx } = self;
        // the storage keeps its length from the last build: only growth is filled
        offsets.resize(queries.len() + 1, 0);
        idx.resize(total, 0);
        offsets[0] = 0;
        let mut pieces = Vec::with_capacity(chunks.len());
        let mut rest = &mut idx[..];
        for ((_, part), rows) in chunks.iter().zip(offsets[1..].chunks_mut(CHUNK)) {
            let (here, after) = rest.split_at_mut(part.len());
            pieces.push((here, rows));
            rest = after;
        }
        parallel::for_each_job(&mut pieces, |c, (here, rows)| {
            let (lens, part) = &chunks[c];
            here.copy_from_slice(part);
            let mut acc = base[c];
            for (o, l) in rows.iter_mut().zip(lens) {
                acc += l;
                *o = acc;
            }
        });
    }

    /// Lists built block by block: queries of `blocks[b].0` are searched against the points of
    /// `blocks[b].1` only (one cell's particles against the same cell's), so no pair across
    /// blocks is ever looked at. The query blocks must tile `0..queries.len()` in order; `keep`
    /// sees global indices.
    pub fn build_blocks(
        queries: &[DVec3],
        points: &[DVec3],
        blocks: &[(Range<usize>, Range<usize>)],
        radius: f64,
        keep: impl Fn(usize, usize) -> bool + Sync,
    ) -> PairList {
        let mut list = PairList::default();
        list.rebuild_blocks(queries, points, blocks, radius, keep);
        list
    }

    /// [`Self::build_blocks`] into this list's storage (see [`Self::rebuild`]). One block of all
    /// the queries against points from index 0 (a one-cell scene, the dam break) is built in place.
    pub fn rebuild_blocks(
        &mut self,
        queries: &[DVec3],
        points: &[DVec3],
        blocks: &[(Range<usize>, Range<usize>)],
        radius: f64,
        keep: impl Fn(usize, usize) -> bool + Sync,
    ) {
        if let [(q, p)] = blocks
            && *q == (0..queries.len())
            && p.start == 0
        {
            self.rebuild(queries, &points[p.clone()], radius, keep);
            return;
        }
        self.offsets.clear();
        self.idx.clear();
        self.offsets.push(0);
        let mut part = PairList::default();
        for (q, p) in blocks {
            assert_eq!(
                q.start,
                self.offsets.len() - 1,
                "query blocks tile in order"
            );
            part.rebuild(&queries[q.clone()], &points[p.clone()], radius, |i, j| {
                keep(q.start + i, p.start + j)
            });
            let base = self.idx.len() as u32;
            self.offsets
                .extend(part.offsets[1..].iter().map(|o| base + o));
            self.idx.extend(part.idx.iter().map(|j| j + p.start as u32));
        }
        assert_eq!(
            self.offsets.len(),
            queries.len() + 1,
            "query blocks cover all"
        );
    }

    /// For each entry, the row (query) that holds it.
    pub fn owners(&self) -> Vec<u32> {
        let mut o = Vec::with_capacity(self.idx.len());
        for i in 0..self.offsets.len() - 1 {
            o.extend(std::iter::repeat_n(i as u32, self.of(i).len()));
        }
        o
    }

    /// The transposed lists (for each of `n_points` points, the queries that list it) and, for
    /// each of their entries, the position in `self.idx` of the
    /// same pair (so a per-pair value computed along these lists can be summed along the
    /// transposed ones without computing it again).
    pub fn transpose_with_entries(&self, n_points: usize) -> (PairList, Vec<u32>) {
        let mut offsets = vec![0u32; n_points + 1];
        for &j in &self.idx {
            offsets[j as usize + 1] += 1;
        }
        for k in 0..n_points {
            offsets[k + 1] += offsets[k];
        }
        let mut fill = offsets.clone();
        let mut idx = vec![0u32; self.idx.len()];
        let mut entry = vec![0u32; self.idx.len()];
        // queries visited in ascending order, so each transposed row is sorted
        for i in 0..self.offsets.len() - 1 {
            let first = self.offsets[i];
            for (e, &j) in self.of(i).iter().enumerate() {
                let slot = fill[j as usize] as usize;
                idx[slot] = i as u32;
                entry[slot] = first + e as u32;
                fill[j as usize] += 1;
            }
        }
        (PairList { offsets, idx }, entry)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rng::SplitMix64;

    #[test]
    fn a_far_outlier_does_not_blow_up_the_grid() {
        let mut pts: Vec<DVec3> = (0..100).map(|i| DVec3::splat(i as f64 * 1e-6)).collect();
        pts.push(DVec3::new(1e30, -1e30, 1e30));
        let grid = CellGrid::build(&pts, 1e-5);
        assert!(grid.start.len() < 10_000);
        let list = PairList::build(&pts, &pts, 2e-6, |i, j| i != j);
        assert_eq!(list.of(50), &[49, 51]);
        assert!(list.of(100).is_empty());
    }

    #[test]
    fn cell_list_finds_exactly_the_brute_force_pairs() {
        let mut rng = SplitMix64::new(7);
        let pts: Vec<DVec3> = (0..600)
            .map(|_| DVec3::new(rng.uniform(), rng.uniform(), rng.uniform() * 0.3) * 1e-4)
            .collect();
        let radius = 1.3e-5;
        let list = PairList::build(&pts, &pts, radius, |i, j| i != j);
        for i in 0..pts.len() {
            let brute: Vec<u32> = (0..pts.len())
                .filter(|&j| j != i && (pts[i] - pts[j]).length() < radius)
                .map(|j| j as u32)
                .collect();
            assert_eq!(list.of(i), brute.as_slice());
        }
        let (t, entry) = list.transpose_with_entries(pts.len());
        for k in 0..pts.len() {
            for (e, &i) in t.of(k).iter().enumerate() {
                let src = entry[t.offsets[k] as usize + e] as usize;
                assert_eq!(
                    list.idx[src] as usize, k,
                    "entry map points at the same pair"
                );
                assert!(list.offsets[i as usize] as usize <= src);
                assert!(src < list.offsets[i as usize + 1] as usize);
            }
        }
        for i in 0..pts.len() {
            assert_eq!(
                t.of(i),
                list.of(i),
                "symmetric lists transpose to themselves"
            );
        }
    }

    #[test]
    fn a_rebuild_into_used_storage_and_by_blocks_finds_the_brute_force_pairs() {
        let mut rng = SplitMix64::new(11);
        let pts: Vec<DVec3> = (0..500)
            .map(|_| DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 1e-4)
            .collect();
        let brute = |radius: f64, within: &dyn Fn(usize, usize) -> bool| -> Vec<Vec<u32>> {
            (0..pts.len())
                .map(|i| {
                    (0..pts.len())
                        .filter(|&j| j != i && within(i, j) && (pts[i] - pts[j]).length() < radius)
                        .map(|j| j as u32)
                        .collect()
                })
                .collect()
        };
        let rows = |l: &PairList| (0..pts.len()).map(|i| l.of(i).to_vec()).collect::<Vec<_>>();
        // the storage of a longer list, then of a shorter one: what was there must not leak
        let mut list = PairList::build(&pts, &pts, 3e-5, |i, j| i != j);
        for radius in [1.5e-5, 2.5e-5] {
            list.rebuild(&pts, &pts, radius, |i, j| i != j);
            assert_eq!(rows(&list), brute(radius, &|_, _| true));
            // one block of everything takes the in-place path
            list.rebuild_blocks(&pts, &pts, &[(0..500, 0..500)], radius, |i, j| i != j);
            assert_eq!(rows(&list), brute(radius, &|_, _| true));
            // two blocks (two cells) never pair across
            let blocks = [(0..200, 0..200), (200..500, 200..500)];
            list.rebuild_blocks(&pts, &pts, &blocks, radius, |i, j| i != j);
            assert_eq!(rows(&list), brute(radius, &|i, j| (i < 200) == (j < 200)));
        }
    }
}
