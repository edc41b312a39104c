//! A 2-D region on square pixels, as a micrograph's binary image holds it: the common ground of
//! the projected silhouette (silhouette.rs) and the section (section.rs), measured by
//! morphometry.rs.
//!
//! [`Frame`]: the grid. Pixel size h = (half the larger extent of a box) / `pixels_per_radius`,
//! over the box plus a [`MARGIN`] of empty pixels, so every contour closes inside the grid (the
//! silhouette's rule, docs/model.md 3.1).
//!
//! [`Raster`]: per pixel a 4 x 4 supersample bit mask (samples at cell-centred offsets, so no
//! sample sits on a pixel border). A pixel's coverage is (set bits) / 16; the region as a binary
//! image is the mask of samples, 4 x finer than the pixel (sample side h / 4). Two ways to fill it:
//! - [`Raster::fill_triangle`]: OR the samples inside a triangle (inclusive edges, shared edges
//!   evaluated bitwise alike in both triangles so no crack opens): the union of the projected
//!   wall triangles, folds and front/back overlap unioned, not summed.
//! - [`Raster::fill_even_odd`]: the samples enclosed by closed loops by the even-odd rule (a loop
//!   inside a loop is a hole), by scanlines through the sample rows: a sample row at height y
//!   counts an edge crossing when exactly one endpoint has v <= y (half-open, so a vertex on the
//!   row is counted once), and a sample at x is inside when an odd number of crossings lie at or
//!   to the left of it (spans [x_2m, x_2m+1)).
//!
//! Measured from it: `area()` = set samples x (h/4)^2 (as the silhouette reports it); and the
//! marching-squares contour of the coverage field at level 0.5 (linear interpolation along the
//! cell edges joining pixel centres, saddles decided by the cell-centre mean), whose length is the
//! perimeter `P` ([`Raster::perimeter`]), and whose points and enclosed (Green's theorem) area feed
//! the convex hull, the calipers and the solidity (morphometry.rs). Every sum runs in a fixed
//! order: the numbers are bit-reproducible run to run.

/// Empty pixels around the box, so every contour closes inside the grid.
pub const MARGIN: usize = 2;
/// Supersamples per pixel side; `SS * SS` bits must fit the `u16` mask.
pub const SS: usize = 4;
const FULL: u16 = u16::MAX;
/// Sample offsets inside a pixel: cell-centred, so no sample sits on a pixel border.
const OFFSETS: [f64; SS] = [0.125, 0.375, 0.625, 0.875];
/// Iso-level 0.5 expressed as a supersample count, so inside/outside is decided exactly.
const ISO_COUNT: u32 = (SS * SS / 2) as u32;

/// The pixel grid: pixel (i, j) covers [origin + i h, origin + (i+1) h] x [.. j ..].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// World coordinates (u, v) of the grid's lower corner.
    pub origin: (f64, f64),
    /// Pixel side h, in world units.
    pub pixel: f64,
    pub nx: usize,
    pub ny: usize,
}

impl Frame {
    /// The grid over the box `lo..hi`: h = (half the larger extent) / `pixels_per_radius`, and a
    /// margin of [`MARGIN`] pixels. `None` when the box is empty, flat in both directions or not
    /// finite.
    pub fn fit(lo: (f64, f64), hi: (f64, f64), pixels_per_radius: usize) -> Option<Frame> {
        let extent = (hi.0 - lo.0).max(hi.1 - lo.1);
        // Also rejects the empty box (extent = -inf) and non-finite input.
        if !(extent > 0.0 && extent.is_finite()) {
            return None;
        }
        let h = 0.5 * extent / pixels_per_radius.max(1) as f64;
        // +1 absorbs rounding in the ceil so the far margin is never short.
        let nx = ((hi.0 - lo.0) / h).ceil() as usize + 2 * MARGIN + 1;
        let ny = ((hi.1 - lo.1) / h).ceil() as usize + 2 * MARGIN + 1;
        let origin = (lo.0 - MARGIN as f64 * h, lo.1 - MARGIN as f64 * h);
        Some(Frame {
            origin,
            pixel: h,
            nx,
            ny,
        })
    }

    /// World (u, v) to grid coordinates (pixel units from the grid's corner).
    #[inline]
    pub fn to_grid(&self, (u, v): (f64, f64)) -> (f64, f64) {
        (
            (u - self.origin.0) / self.pixel,
            (v - self.origin.1) / self.pixel,
        )
    }
}

/// A region on a [`Frame`]: 4 x 4 supersamples per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    frame: Frame,
    mask: Vec<u16>,
}

/// The integer sums of the set samples' centres, in doubled sample units (a sample (k, r) sits at
/// X = 2k + 1, Y = 2r + 1), so the central moments are exact.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct SampleSums {
    pub n: u64,
    pub x: u128,
    pub y: u128,
    pub xx: u128,
    pub yy: u128,
    pub xy: u128,
}

/// The marching-squares contour's geometry, in grid (pixel) units.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Contour {
    /// Area enclosed by the contour (Green's theorem over its segments oriented with the inside
    /// on the left; holes subtract).
    pub area: f64,
    /// The contour's vertices (edge crossings), sorted and without duplicates: a crossing shared
    /// by two cells is computed from the same two pixels in the same order, so it is bitwise one.
    pub points: Vec<(f64, f64)>,
}

impl Raster {
    /// An empty region on `frame`.
    pub fn new(frame: Frame) -> Raster {
        Raster {
            frame,
            mask: vec![0; frame.nx * frame.ny],
        }
    }

    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// Coverage of pixel (i, j): set supersamples / 16.
    pub fn coverage(&self, i: usize, j: usize) -> f64 {
        f64::from(self.mask[j * self.frame.nx + i].count_ones()) / (SS * SS) as f64
    }

    /// Supersample columns (`SS * nx`) and rows (`SS * ny`) of the binary image.
    pub fn sample_dims(&self) -> (usize, usize) {
        (SS * self.frame.nx, SS * self.frame.ny)
    }

    /// Whether supersample (column k, row r) is in the region; sample (k, r) sits at grid
    /// coordinates ((k + 0.5) / 4, (r + 0.5) / 4).
    pub fn sample(&self, k: usize, r: usize) -> bool {
        let (i, s, j, t) = (k / SS, k % SS, r / SS, r % SS);
        self.mask[j * self.frame.nx + i] >> (t * SS + s) & 1 == 1
    }

    /// Set supersamples.
    pub fn sample_count(&self) -> u64 {
        self.mask.iter().map(|m| u64::from(m.count_ones())).sum()
    }

    /// Area: set samples x (h/4)^2, in world units squared.
    pub fn area(&self) -> f64 {
        let h = self.frame.pixel;
        self.sample_count() as f64 / (SS * SS) as f64 * h * h
    }

    /// Length of the marching-squares contour of the coverage at level 0.5, in world units.
    pub fn perimeter(&self) -> f64 {
        contour_length(&self.mask, self.frame.nx, self.frame.ny) * self.frame.pixel
    }

    /// OR in the samples covered by the triangle with world vertices `tri` (inclusive edges).
    pub fn fill_triangle(&mut self, tri: [(f64, f64); 3]) {
        let (nx, ny) = (self.frame.nx, self.frame.ny);
        let f = self.frame;
        rasterise(&mut self.mask, nx, ny, tri.map(|p| f.to_grid(p)));
    }

    /// OR in the samples enclosed by `loops` (world vertices, each loop closed implicitly from
    /// its last vertex to its first) by the even-odd rule.
    pub fn fill_even_odd(&mut self, loops: &[Vec<(f64, f64)>]) {
        let (nx, ny) = (self.frame.nx, self.frame.ny);
        let (cols, rows) = (SS * nx, SS * ny);
        // In sample units: sample (k, r) sits at (k + 0.5, r + 0.5); x4 is exact.
        let s = SS as f64;
        let mut crossings: Vec<Vec<f64>> = vec![Vec::new(); rows];
        for l in loops {
            for (e, &p) in l.iter().enumerate() {
                let q = l[(e + 1) % l.len()];
                let (p, q) = (self.frame.to_grid(p), self.frame.to_grid(q));
                let (p, q) = ((s * p.0, s * p.1), (s * q.0, s * q.1));
                if p.1 == q.1 || p.1.is_nan() || q.1.is_nan() {
                    continue; // a horizontal edge crosses no row under the half-open rule
                }
                // Canonical direction (low end first), so a loop's orientation changes no bit.
                let (lo, hi) = if p.1 < q.1 { (p, q) } else { (q, p) };
                // rows with lo.y <= r + 0.5 < hi.y
                let r0 = (lo.1 - 0.5).ceil().clamp(0.0, rows as f64) as usize;
                let r1 = (hi.1 - 0.5).ceil().clamp(0.0, rows as f64) as usize;
                let slope = (hi.0 - lo.0) / (hi.1 - lo.1);
                for (r, row) in crossings.iter_mut().enumerate().take(r1).skip(r0) {
                    let y = r as f64 + 0.5;
                    row.push(lo.0 + (y - lo.1) * slope);
                }
            }
        }
        for (r, row) in crossings.iter_mut().enumerate() {
            row.sort_unstable_by(f64::total_cmp);
            let (j, t) = (r / SS, r % SS);
            for span in row.chunks_exact(2) {
                // samples with span[0] <= k + 0.5 < span[1]
                let k0 = (span[0] - 0.5).ceil().clamp(0.0, cols as f64) as usize;
                let k1 = (span[1] - 0.5).ceil().clamp(0.0, cols as f64) as usize;
                fill_span(&mut self.mask[j * nx..(j + 1) * nx], t, k0, k1);
            }
        }
    }

    /// The integer moment sums of the set samples.
    pub(crate) fn sample_sums(&self) -> SampleSums {
        // Per 4-bit row of a pixel: count, sum of (2s + 1), sum of (2s + 1)^2 over its set bits.
        let mut table = [(0u64, 0u64, 0u64); 16];
        for (nib, entry) in table.iter_mut().enumerate() {
            for s in 0..SS as u64 {
                if nib >> s & 1 == 1 {
                    let x = 2 * s + 1;
                    *entry = (entry.0 + 1, entry.1 + x, entry.2 + x * x);
                }
            }
        }
        let nx = self.frame.nx;
        let mut sums = SampleSums::default();
        for (j, row) in self.mask.chunks_exact(nx).enumerate() {
            for t in 0..SS {
                let (mut c, mut sx, mut sxx) = (0u64, 0u128, 0u128);
                for (i, &m) in row.iter().enumerate() {
                    let nib = usize::from(m >> (t * SS) & 0xF);
                    if nib == 0 {
                        continue;
                    }
                    let (n, s1, s2) = table[nib];
                    // X = 8 i + (2 s + 1)
                    let o = 8 * i as u128;
                    c += n;
                    sx += u128::from(n) * o + u128::from(s1);
                    sxx += u128::from(n) * o * o + 2 * o * u128::from(s1) + u128::from(s2);
                }
                let y = (2 * (SS * j + t) + 1) as u128;
                sums.n += c;
                sums.x += sx;
                sums.xx += sxx;
                sums.y += y * u128::from(c);
                sums.yy += y * y * u128::from(c);
                sums.xy += y * sx;
            }
        }
        sums
    }

    /// The contour's enclosed area and its vertices (grid units).
    pub(crate) fn contour(&self) -> Contour {
        let (nx, ny) = (self.frame.nx, self.frame.ny);
        // Green's theorem about the grid's centre keeps the terms small.
        let o = (0.5 * nx as f64, 0.5 * ny as f64);
        let mut area = 0.0;
        let mut points = Vec::new();
        march(&self.mask, nx, ny, |i, j, value, inside, pairs| {
            // The crossing on edge k, computed from its two pixels in a canonical order (the
            // lower-left one first), so the neighbouring cell gets the same bits.
            let (x0, y0) = (i as f64 + 0.5, j as f64 + 0.5);
            let crossing = |k: usize| {
                let (a, b) = match k {
                    0 => (0, 1),
                    1 => (1, 2),
                    2 => (3, 2),
                    _ => (0, 3),
                };
                let t = (0.5 - value[a]) / (value[b] - value[a]);
                match k {
                    0 => (x0 + t, y0),
                    1 => (x0 + 1.0, y0 + t),
                    2 => (x0 + t, y0 + 1.0),
                    _ => (x0, y0 + t),
                }
            };
            for &(k, l) in pairs {
                // Walking the cell's border counter-clockwise, the contour runs from the edge
                // where the walk leaves the inside to the edge where it enters it: inside on the
                // left.
                let (from, to) = if inside[k] && !inside[(k + 1) % 4] {
                    (k, l)
                } else {
                    (l, k)
                };
                let (a, b) = (crossing(from), crossing(to));
                area += 0.5 * ((a.0 - o.0) * (b.1 - o.1) - (b.0 - o.0) * (a.1 - o.1));
                points.push(a);
                points.push(b);
            }
        });
        points.sort_unstable_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
        points.dedup();
        Contour { area, points }
    }
}

/// Set the samples k0..k1 of sample row t (0..SS) in one pixel row.
fn fill_span(row: &mut [u16], t: usize, k0: usize, k1: usize) {
    let mut k = k0;
    while k < k1 {
        let (i, s) = (k / SS, k % SS);
        let end = (SS * (i + 1)).min(k1); // exclusive, within pixel i
        let nib = ((1u16 << (end - SS * i)) - 1) & !((1u16 << s) - 1);
        row[i] |= nib << (t * SS);
        k = end;
    }
}

/// One edge of a triangle as a half-plane test.
struct Edge {
    ax: f64,
    ay: f64,
    dx: f64,
    dy: f64,
    /// +1 or -1: which side of the edge holds the triangle.
    sign: f64,
}

impl Edge {
    /// Half-plane bounded by p-q containing `opposite`; `None` if degenerate.
    fn new(p: (f64, f64), q: (f64, f64), opposite: (f64, f64)) -> Option<Edge> {
        // Endpoints in a canonical (lexicographic) order: an edge shared by two
        // triangles, whatever their orientation or vertex duplication, then
        // evaluates to bitwise the same value in both, so with the inclusive
        // tie rule below no sample on it is lost (no cracks), and reversing a
        // triangle cannot change a single bit.
        let (a, b) = if p.0 < q.0 || (p.0 == q.0 && p.1 <= q.1) {
            (p, q)
        } else {
            (q, p)
        };
        let mut edge = Edge {
            ax: a.0,
            ay: a.1,
            dx: b.0 - a.0,
            dy: b.1 - a.1,
            sign: 1.0,
        };
        let side = edge.eval(opposite.0, opposite.1);
        if side == 0.0 || side.is_nan() {
            return None;
        }
        edge.sign = side.signum();
        Some(edge)
    }

    #[inline]
    fn eval(&self, x: f64, y: f64) -> f64 {
        self.dx * (y - self.ay) - self.dy * (x - self.ax)
    }

    /// Signed so that the triangle's side is positive.
    #[inline]
    fn side(&self, x: f64, y: f64) -> f64 {
        self.sign * self.eval(x, y)
    }

    /// Inclusive: a sample exactly on the edge belongs to the triangle.
    #[inline]
    fn contains(&self, x: f64, y: f64) -> bool {
        self.side(x, y) >= 0.0
    }
}

/// OR the supersamples covered by one triangle (in grid coordinates) into the mask.
fn rasterise(mask: &mut [u16], nx: usize, ny: usize, [p0, p1, p2]: [(f64, f64); 3]) {
    let (Some(e0), Some(e1), Some(e2)) = (
        Edge::new(p0, p1, p2),
        Edge::new(p1, p2, p0),
        Edge::new(p2, p0, p1),
    ) else {
        return; // zero projected area: casts no shadow
    };

    // Only the pixels of the triangle's bounding box; the margin keeps these in range.
    let pixel_range = |a: f64, b: f64, c: f64, n: usize| {
        let lo = a.min(b).min(c).floor().max(0.0) as usize;
        let hi = (a.max(b).max(c).floor().max(0.0) as usize).min(n - 1);
        lo..=hi
    };
    let xs = pixel_range(p0.0, p1.0, p2.0, nx);
    for j in pixel_range(p0.1, p1.1, p2.1, ny) {
        let row = &mut mask[j * nx..(j + 1) * nx];
        for i in xs.clone() {
            let m = row[i];
            if m == FULL {
                continue; // already fully shadowed by another triangle
            }
            // Classify the whole pixel from its corners first (an affine edge
            // function is extremal there), so only pixels crossed by an edge pay
            // for the 16 sample tests; this halves the cost of the bounding-box loop.
            let (x0, y0) = (i as f64, j as f64);
            let (x1, y1) = (x0 + 1.0, y0 + 1.0);
            let mut outside = false;
            let mut inside = true;
            for e in [&e0, &e1, &e2] {
                let c = [
                    e.side(x0, y0),
                    e.side(x1, y0),
                    e.side(x0, y1),
                    e.side(x1, y1),
                ];
                outside |= c.iter().all(|&v| v < 0.0);
                inside &= c.iter().all(|&v| v >= 0.0);
            }
            if outside {
                continue;
            }
            if inside {
                row[i] = FULL;
                continue;
            }
            // Branchless (non-short-circuit `&`) so the sample loop vectorises.
            let mut bits = 0u16;
            for (t, oy) in OFFSETS.iter().enumerate() {
                let y = y0 + oy;
                for (s, ox) in OFFSETS.iter().enumerate() {
                    let x = x0 + ox;
                    let hit = e0.contains(x, y) & e1.contains(x, y) & e2.contains(x, y);
                    bits |= u16::from(hit) << (t * SS + s);
                }
            }
            row[i] = m | bits;
        }
    }
}

/// Visit every marching-squares cell the contour at coverage 0.5 crosses.
///
/// Cells join four neighbouring pixel centres; corners are numbered counter-clockwise from
/// (i, j), and edge k joins corner k to corner k+1. `visit(i, j, value, inside, pairs)` gets the
/// corners' coverage and inside flags and the crossed edges joined by each segment (one pair, or
/// two at a saddle), in the order the perimeter sums them.
fn march(
    mask: &[u16],
    nx: usize,
    ny: usize,
    mut visit: impl FnMut(usize, usize, &[f64; 4], &[bool; 4], &[(usize, usize)]),
) {
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let m = [
                mask[j * nx + i],
                mask[j * nx + i + 1],
                mask[(j + 1) * nx + i + 1],
                mask[(j + 1) * nx + i],
            ];
            // Fast path for the vast majority of cells: uniform, no contour.
            if m.iter().all(|&x| x == 0) || m.iter().all(|&x| x == FULL) {
                continue;
            }
            let count = m.map(u16::count_ones);
            let inside = count.map(|c| c >= ISO_COUNT);
            if inside.iter().all(|&b| b == inside[0]) {
                continue;
            }
            let value = count.map(|c| f64::from(c) / (SS * SS) as f64);
            let crossed: [bool; 4] = std::array::from_fn(|k| inside[k] != inside[(k + 1) % 4]);
            if crossed.iter().all(|&c| c) {
                // Saddle (cases 5 and 10): diagonal corners agree. The cell-centre average
                // decides; cut off the two corners that disagree with it.
                let centre_inside = value.iter().sum::<f64>() * 0.25 >= 0.5;
                if inside[0] != centre_inside {
                    // corner 0 lies between edges 3 and 0, corner 2 between 1 and 2
                    visit(i, j, &value, &inside, &[(3, 0), (1, 2)]);
                } else {
                    visit(i, j, &value, &inside, &[(0, 1), (2, 3)]);
                }
            } else {
                // Otherwise exactly two edges are crossed: one segment.
                let mut it = (0..4).filter(|&k| crossed[k]);
                if let (Some(a), Some(b)) = (it.next(), it.next()) {
                    visit(i, j, &value, &inside, &[(a, b)]);
                }
            }
        }
    }
}

/// Length (in pixels) of the marching-squares contour at coverage 0.5.
fn contour_length(mask: &[u16], nx: usize, ny: usize) -> f64 {
    const CORNER: [(f64, f64); 4] = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    let mut length = 0.0;
    march(mask, nx, ny, |_, _, value, _, pairs| {
        // the crossing on edge k, from corner k towards corner k + 1, in cell coordinates
        let point = |k: usize| {
            let l = (k + 1) % 4;
            let t = (0.5 - value[k]) / (value[l] - value[k]);
            let (a, b) = (CORNER[k], CORNER[l]);
            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
        };
        let mut cell = 0.0;
        for &(k, l) in pairs {
            let (a, b) = (point(k), point(l));
            cell += (b.0 - a.0).hypot(b.1 - a.1);
        }
        length += cell;
    });
    length
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saddle_decided_by_cell_centre() {
        // One cell between four pixel centres; mask order is (0,0), (1,0), (0,1), (1,1).
        let bits = |n: u32| ((1u32 << n) - 1) as u16;
        let s2 = std::f64::consts::SQRT_2;
        // Diagonal 1, 12/16 with 0 elsewhere: centre 0.4375 is outside, so the two
        // inside corners are cut off: (1/2 + 1/3) sqrt 2 (the other pairing gives 5/3).
        let low = contour_length(&[FULL, 0, 0, bits(12)], 2, 2);
        assert!((low - 5.0 / 6.0 * s2).abs() < 1e-12, "{low}");
        // Diagonal 1, 1 with 4/16 elsewhere: centre 0.625 is inside, so the two
        // outside corners are cut off: 2 sqrt 2 / 3 (the other pairing gives 4 sqrt 2 / 3).
        let high = contour_length(&[FULL, bits(4), bits(4), FULL], 2, 2);
        assert!((high - 2.0 / 3.0 * s2).abs() < 1e-12, "{high}");
        // The mirror-image saddle (the other diagonal inside) behaves the same.
        let mirror = contour_length(&[0, FULL, bits(12), 0], 2, 2);
        assert!((mirror - 5.0 / 6.0 * s2).abs() < 1e-12, "{mirror}");
    }

    fn unit_frame(n: usize) -> Frame {
        Frame {
            origin: (0.0, 0.0),
            pixel: 1.0,
            nx: n,
            ny: n,
        }
    }

    #[test]
    fn even_odd_square_with_a_hole() {
        // [2, 8]^2 minus [4, 6]^2 on unit pixels: the edges fall on pixel borders, so whole pixels.
        let mut r = Raster::new(unit_frame(10));
        let sq = |a: f64, b: f64| vec![(a, a), (b, a), (b, b), (a, b)];
        let mut hole = sq(4.0, 6.0);
        hole.reverse(); // orientation is irrelevant to the even-odd rule
        r.fill_even_odd(&[sq(2.0, 8.0), hole]);
        assert_eq!(r.area(), 32.0);
        for j in 0..10 {
            for i in 0..10 {
                let inside = (2..8).contains(&i) && (2..8).contains(&j);
                let in_hole = (4..6).contains(&i) && (4..6).contains(&j);
                let want = if inside && !in_hole { 1.0 } else { 0.0 };
                assert_eq!(r.coverage(i, j), want, "pixel ({i}, {j})");
            }
        }
        let c = r.contour();
        // The contour cuts each convex pixel corner by 1/8 and each hole corner adds 1/8.
        assert!(
            (c.area - (32.0 - 4.0 / 8.0 + 4.0 / 8.0)).abs() < 1e-12,
            "{}",
            c.area
        );
        // The same region by triangles: the outer square as 4 strips, bitwise the same mask.
        let mut t = Raster::new(unit_frame(10));
        for (a, b) in [
            ([2.0, 2.0], [8.0, 4.0]),
            ([2.0, 6.0], [8.0, 8.0]),
            ([2.0, 4.0], [4.0, 6.0]),
            ([6.0, 4.0], [8.0, 6.0]),
        ] {
            t.fill_triangle([(a[0], a[1]), (b[0], a[1]), (b[0], b[1])]);
            t.fill_triangle([(a[0], a[1]), (b[0], b[1]), (a[0], b[1])]);
        }
        assert_eq!(t, r);
    }

    #[test]
    fn moments_of_a_full_pixel() {
        let mut r = Raster::new(unit_frame(3));
        r.fill_even_odd(&[vec![(1.0, 1.0), (2.0, 1.0), (2.0, 2.0), (1.0, 2.0)]]);
        let s = r.sample_sums();
        assert_eq!(s.n, 16);
        // X = 2k + 1 for k = 4..8: 9, 11, 13, 15, each in 4 rows
        assert_eq!(s.x, 4 * (9 + 11 + 13 + 15));
        assert_eq!(s.xx, 4 * (81 + 121 + 169 + 225));
        assert_eq!((s.y, s.yy), (s.x, s.xx));
        assert_eq!(s.xy, 48 * 48);
    }
}
