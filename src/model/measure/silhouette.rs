//! Projected silhouette of a closed triangulated cell wall, as a bright-field
//! microscope image shows it: the orthographic shadow of the wall onto the
//! plane normal to a viewing axis.
//!
//! Measures the shadow's area `A` and outline length `P` (docs/model.md 3.1:
//! they feed the equivalent diameter `D = sqrt(4A/pi)` and the roundness
//! `R = 4 pi A / P^2`).
//!
//! Method: every triangle is projected onto the plane and the union of the
//! projections is rasterised onto a grid of square pixels covering the
//! bounding box plus a 2-pixel empty margin, pixel size = (half the larger
//! extent) / `pixels_per_radius`. Each pixel holds a 4x4 supersample bit mask,
//! so overlapping triangles (front and back wall, folds) are unioned rather
//! than summed; the coverage fraction is the number of set bits / 16.
//! `A` = sum(coverage) * pixel area. `P` = length of the marching-squares
//! contour of the coverage field at iso-level 0.5, with linear interpolation
//! along cell edges, summed over the whole grid (holes' outlines count too).
//! The grid is nx x ny pixels fitted to the box (padding it to a square would
//! only add empty pixels). Known bias, independent of resolution: on smooth
//! curves the contour reads ~0.4 % long (linear interpolation of a
//! box-filtered edge wiggles), so a perfect circle gives roundness ~0.992.
//!
//! A convex hull of the projected vertices is deliberately not used: it
//! bridges over the concave wrinkles of a drying cell, overestimating `A`,
//! underestimating `P` and so reporting a shrivelled cell as round.

use glam::DVec3;

/// Viewing axis: the silhouette is the orthographic projection onto the plane normal to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// In-plane coordinates with the viewing axis dropped. The cyclic choice
    /// (X: (y,z), Y: (z,x), Z: (x,y)) keeps (u, v, axis) right-handed.
    #[inline]
    fn project(self, p: DVec3) -> (f64, f64) {
        match self {
            Axis::X => (p.y, p.z),
            Axis::Y => (p.z, p.x),
            Axis::Z => (p.x, p.y),
        }
    }
}

/// Area and perimeter of a silhouette, in the units of the input positions
/// (squared for the area).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outline {
    pub area: f64,
    pub perimeter: f64,
}

/// Empty pixels around the bounding box, so every contour closes inside the grid.
const MARGIN: usize = 2;
/// Supersamples per pixel side; `SS * SS` bits must fit the `u16` mask.
const SS: usize = 4;
const FULL: u16 = u16::MAX;
/// Sample offsets inside a pixel: cell-centred, so no sample sits on a pixel border.
const OFFSETS: [f64; SS] = [0.125, 0.375, 0.625, 0.875];
/// Iso-level 0.5 expressed as a supersample count, so inside/outside is decided exactly.
const ISO_COUNT: u32 = (SS * SS / 2) as u32;

/// Area and perimeter of the orthographic silhouette of the mesh viewed along `axis`.
///
/// pixels_per_radius: grid resolution relative to the object's projected extent; the spec asks pixel <= R/200, so default 200.
///
/// Only vertices referenced by `triangles` set the bounding box. Triangle
/// orientation is irrelevant. An empty or edge-on (zero-area) mesh gives
/// zero area and perimeter. Panics if a triangle indexes past `positions`.
pub fn silhouette(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    axis: Axis,
    pixels_per_radius: usize,
) -> Outline {
    const NONE: Outline = Outline {
        area: 0.0,
        perimeter: 0.0,
    };
    let vertex = |i: u32| axis.project(positions[i as usize]);

    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for &i in triangles.iter().flatten() {
        let (u, v) = vertex(i);
        lo = (lo.0.min(u), lo.1.min(v));
        hi = (hi.0.max(u), hi.1.max(v));
    }
    let extent = (hi.0 - lo.0).max(hi.1 - lo.1);
    // Also rejects the empty mesh (extent = -inf) and non-finite input.
    if !(extent > 0.0 && extent.is_finite()) {
        return NONE;
    }

    let h = 0.5 * extent / pixels_per_radius.max(1) as f64;
    // +1 absorbs rounding in the ceil so the far margin is never short.
    let nx = ((hi.0 - lo.0) / h).ceil() as usize + 2 * MARGIN + 1;
    let ny = ((hi.1 - lo.1) / h).ceil() as usize + 2 * MARGIN + 1;
    let origin = (lo.0 - MARGIN as f64 * h, lo.1 - MARGIN as f64 * h);
    let to_grid = |i: u32| {
        let (u, v) = vertex(i);
        ((u - origin.0) / h, (v - origin.1) / h)
    };

    let mut mask = vec![0u16; nx * ny];
    for tri in triangles {
        rasterise(&mut mask, nx, ny, tri.map(to_grid));
    }

    let samples: u64 = mask.iter().map(|m| u64::from(m.count_ones())).sum();
    Outline {
        area: samples as f64 / (SS * SS) as f64 * h * h,
        perimeter: contour_length(&mask, nx, ny) * h,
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

/// Length (in pixels) of the marching-squares contour at coverage 0.5.
///
/// Cells join four neighbouring pixel centres; corners are numbered
/// counter-clockwise from (i, j), and edge k joins corner k to corner k+1.
fn contour_length(mask: &[u16], nx: usize, ny: usize) -> f64 {
    const CORNER: [(f64, f64); 4] = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    let mut length = 0.0;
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
            let mut point = [None; 4];
            for k in 0..4 {
                let l = (k + 1) % 4;
                if inside[k] != inside[l] {
                    let t = (0.5 - value[k]) / (value[l] - value[k]);
                    let (a, b) = (CORNER[k], CORNER[l]);
                    point[k] = Some((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            let seg = |a: Option<(f64, f64)>, b: Option<(f64, f64)>| match (a, b) {
                (Some(a), Some(b)) => (b.0 - a.0).hypot(b.1 - a.1),
                _ => 0.0,
            };

            match point {
                // Saddle (cases 5 and 10): diagonal corners agree. The cell-centre
                // average decides; cut off the two corners that disagree with it.
                [Some(_), Some(_), Some(_), Some(_)] => {
                    let centre_inside = value.iter().sum::<f64>() * 0.25 >= 0.5;
                    if inside[0] != centre_inside {
                        // corner 0 lies between edges 3 and 0, corner 2 between 1 and 2
                        length += seg(point[3], point[0]) + seg(point[1], point[2]);
                    } else {
                        length += seg(point[0], point[1]) + seg(point[2], point[3]);
                    }
                }
                // Otherwise exactly two edges are crossed: one segment.
                _ => {
                    let mut it = point.into_iter().flatten();
                    if let (Some(a), Some(b)) = (it.next(), it.next()) {
                        length += seg(Some(a), Some(b));
                    }
                }
            }
        }
    }
    length
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const RES: usize = 200;
    const R: f64 = 75e-6;

    fn rel(got: f64, want: f64) -> f64 {
        ((got - want) / want).abs()
    }

    fn roundness(o: Outline) -> f64 {
        4.0 * PI * o.area / (o.perimeter * o.perimeter)
    }

    /// UV sphere: poles plus `rings - 1` latitude rings of `segs` vertices;
    /// 2 * segs * (rings - 1) triangles, all wound outward.
    fn uv_sphere(r: f64, segs: u32, rings: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut pos = vec![DVec3::new(0.0, 0.0, r), DVec3::new(0.0, 0.0, -r)];
        for k in 1..rings {
            let theta = PI * f64::from(k) / f64::from(rings);
            for s in 0..segs {
                let phi = 2.0 * PI * f64::from(s) / f64::from(segs);
                pos.push(
                    r * DVec3::new(
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    ),
                );
            }
        }
        let at = |k: u32, s: u32| 2 + (k - 1) * segs + s % segs;
        let mut tris = Vec::new();
        for s in 0..segs {
            tris.push([0, at(1, s), at(1, s + 1)]);
            for k in 1..rings - 1 {
                tris.push([at(k, s), at(k + 1, s), at(k + 1, s + 1)]);
                tris.push([at(k, s), at(k + 1, s + 1), at(k, s + 1)]);
            }
            tris.push([1, at(rings - 1, s + 1), at(rings - 1, s)]);
        }
        (pos, tris)
    }

    /// With 64 segments and 32 rings the outline along every axis is a regular
    /// 64-gon of circumradius r (the limb runs through vertex meridians/equator).
    const SEGS: u32 = 64;
    const RINGS: u32 = 32;
    fn polygon_area(r: f64) -> f64 {
        let n = f64::from(SEGS);
        0.5 * n * r * r * (2.0 * PI / n).sin()
    }
    fn polygon_perimeter(r: f64) -> f64 {
        let n = f64::from(SEGS);
        2.0 * n * r * (PI / n).sin()
    }

    fn reversed(tris: &[[u32; 3]]) -> Vec<[u32; 3]> {
        tris.iter().map(|&[a, b, c]| [c, b, a]).collect()
    }

    #[test]
    fn flat_square() {
        let pos = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .map(|(x, y)| DVec3::new(x, y, 0.0));
        // Shared vertices, and the same square with the diagonal's vertices duplicated.
        let shared = [[0, 1, 2], [0, 2, 3]];
        let dup_pos = [pos[0], pos[1], pos[2], pos[0], pos[2], pos[3]];
        let dup = [[0, 1, 2], [3, 4, 5]];
        for out in [
            silhouette(&pos, &shared, Axis::Z, RES),
            silhouette(&dup_pos, &dup, Axis::Z, RES),
        ] {
            assert!(rel(out.area, 4.0) < 1e-3, "{out:?}");
            assert!(rel(out.perimeter, 8.0) < 5e-3, "{out:?}");
            // The edges fall on pixel borders, so the area is exact unless samples on
            // the shared diagonal (x == y exactly) are dropped by both triangles.
            assert!(
                (out.area - 4.0).abs() < 1e-9,
                "crack along the diagonal: {out:?}"
            );
        }
        // Seen edge-on the sheet casts no shadow.
        let edge_on = silhouette(&pos, &shared, Axis::X, RES);
        assert_eq!(
            edge_on,
            Outline {
                area: 0.0,
                perimeter: 0.0
            }
        );
    }

    #[test]
    fn sphere_along_each_axis() {
        let (pos, tris) = uv_sphere(R, SEGS, RINGS);
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            let out = silhouette(&pos, &tris, axis, RES);
            assert!(rel(out.area, polygon_area(R)) < 5e-3, "{axis:?} {out:?}");
            assert!(rel(out.area, PI * R * R) < 1e-2, "{axis:?} {out:?}");
            assert!(rel(out.perimeter, 2.0 * PI * R) < 1e-2, "{axis:?} {out:?}");
            assert!(
                rel(out.perimeter, polygon_perimeter(R)) < 5e-3,
                "{axis:?} {out:?}"
            );
            assert!((roundness(out) - 1.0).abs() < 1e-2, "{axis:?} {out:?}");
        }
    }

    #[test]
    fn concave_l_shape_is_not_a_hull() {
        // Three unit squares: [0,1]x[0,1], [1,2]x[0,1], [0,1]x[1,2].
        let pos = [
            (0.0, 0.0),
            (1.0, 0.0),
            (2.0, 0.0),
            (0.0, 1.0),
            (1.0, 1.0),
            (2.0, 1.0),
            (0.0, 2.0),
            (1.0, 2.0),
        ]
        .map(|(x, y)| DVec3::new(x, y, 0.0));
        let tris = [
            [0, 1, 4],
            [0, 4, 3],
            [1, 2, 5],
            [1, 5, 4],
            [3, 4, 7],
            [3, 7, 6],
        ];
        let out = silhouette(&pos, &tris, Axis::Z, RES);
        // The convex hull would give area 3.5 and perimeter 4 + 2 sqrt 2 = 6.83.
        assert!(rel(out.area, 3.0) < 2e-3, "{out:?}");
        assert!(rel(out.perimeter, 8.0) < 1e-2, "{out:?}");
    }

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

    #[test]
    fn orientation_does_not_matter() {
        let (pos, tris) = uv_sphere(R, SEGS, RINGS);
        // Every other triangle flipped: an inconsistently wound mesh.
        let mixed: Vec<[u32; 3]> = tris
            .iter()
            .enumerate()
            .map(|(n, &[a, b, c])| if n % 2 == 0 { [a, b, c] } else { [a, c, b] })
            .collect();
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            let out = silhouette(&pos, &tris, axis, RES);
            assert!(out.area > 0.9 * PI * R * R, "{axis:?} {out:?}");
            assert_eq!(
                silhouette(&pos, &reversed(&tris), axis, RES),
                out,
                "{axis:?}"
            );
            assert_eq!(silhouette(&pos, &mixed, axis, RES), out, "{axis:?}");
        }
    }

    #[test]
    fn ellipse_two_to_one() {
        let (pos, tris) = uv_sphere(R, SEGS, RINGS);
        let pos: Vec<DVec3> = pos
            .iter()
            .map(|p| DVec3::new(2.0 * p.x, p.y, p.z))
            .collect();
        let out = silhouette(&pos, &tris, Axis::Z, RES);
        let (a, b) = (2.0 * R, R);
        let h = ((a - b) / (a + b)).powi(2);
        let ramanujan = PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
        assert!(rel(out.area, PI * a * b) < 1e-2, "{out:?}");
        assert!(rel(out.perimeter, ramanujan) < 1e-2, "{out:?}");
        // Viewed along the long axis it is the round 64-gon again.
        let end_on = silhouette(&pos, &tris, Axis::X, RES);
        assert!(rel(end_on.area, polygon_area(R)) < 5e-3, "{end_on:?}");
    }
}
