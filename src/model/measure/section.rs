//! The cell cut by a plane, as a microscope section (or a confocal slice) sees it: the wall mesh
//! intersected with the plane through the centroid normal to x, y or z, and the region that the
//! cut encloses.
//!
//! Method:
//! - Every triangle whose vertices lie on both sides of the plane gives one segment. A vertex
//!   exactly on the plane counts as above it (d >= 0): a symbolic perturbation, so that every
//!   triangle is cut by two edges or none, and a vertex on the plane gives a zero-length piece
//!   rather than a gap. The crossing on an edge is computed from its two vertices in the order of
//!   their indices, so the two triangles that share the edge get bitwise the same point.
//! - Segments are chained through the edges they share into loops (a closed manifold mesh gives
//!   closed loops; a folded wall gives several, possibly nested or crossing). The chaining sorts
//!   (edge, segment) pairs, so it never depends on a hash order. An edge cut by one triangle only
//!   (a mesh with a boundary) ends a chain: the chain is kept, closed implicitly, and counted in
//!   `open_chains`; an edge cut by more than two triangles (non-manifold) is paired in segment
//!   order.
//! - The enclosed region is filled by the even-odd rule (raster.rs) on the grid of the projection
//!   along the same axis ([`projection_frame`]: the same pixel size as the silhouette, and the
//!   projection's box contains every section).
//!
//! In-plane coordinates are those of the projection (`Axis::project`: X -> (y, z), Y -> (z, x),
//! Z -> (x, y)).

use super::raster::Raster;
use super::silhouette::{Axis, projection_frame};
use glam::DVec3;

/// The loops cut by one plane.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Section {
    /// Closed polygons in in-plane coordinates (each closes from its last vertex to its first).
    pub loops: Vec<Vec<(f64, f64)>>,
    /// Chains that ended on an edge cut by one triangle only (0 for a closed mesh).
    pub open_chains: usize,
}

/// The mesh cut by the plane normal to `axis` through `centre`.
///
/// Panics if a triangle indexes past `positions`.
pub fn section(positions: &[DVec3], triangles: &[[u32; 3]], axis: Axis, centre: DVec3) -> Section {
    let w0 = axis.depth(centre);
    let d = |i: u32| axis.depth(positions[i as usize]) - w0;
    // The crossing on the edge (a, b), a < b.
    let crossing = |a: u32, b: u32| {
        let (da, db) = (d(a), d(b));
        let t = da / (da - db);
        let (pa, pb) = (positions[a as usize], positions[b as usize]);
        axis.project(pa + t * (pb - pa))
    };
    // segment s joins edges ends[s][0] and ends[s][1]
    let mut ends: Vec<[(u32, u32); 2]> = Vec::new();
    for t in triangles {
        let above = t.map(|i| d(i) >= 0.0);
        let mut cut = [(0, 0); 2];
        let mut n = 0;
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            if above[e] != above[(e + 1) % 3] && n < 2 {
                cut[n] = (a.min(b), a.max(b));
                n += 1;
            }
        }
        if n == 2 {
            ends.push(cut);
        }
    }
    // (edge, segment, which end), sorted: the segments meeting at an edge are adjacent.
    let mut at: Vec<((u32, u32), usize, usize)> = ends
        .iter()
        .enumerate()
        .flat_map(|(s, e)| [(e[0], s, 0), (e[1], s, 1)])
        .collect();
    at.sort_unstable();
    // next[s][end] = the (segment, end) met across that end's edge
    let mut next = vec![[None; 2]; ends.len()];
    let mut k = 0;
    while k < at.len() {
        let mut m = k + 1;
        while m < at.len() && at[m].0 == at[k].0 {
            m += 1;
        }
        for pair in at[k..m].chunks_exact(2) {
            let ((_, s, e), (_, s2, e2)) = (pair[0], pair[1]);
            next[s][e] = Some((s2, e2));
            next[s2][e2] = Some((s, e));
        }
        k = m;
    }

    let mut out = Section::default();
    let mut used = vec![false; ends.len()];
    for start in 0..ends.len() {
        if used[start] {
            continue;
        }
        // Walk forwards from the start's end 1; if the walk stops on an open edge, walk
        // backwards from its end 0 too, so an open chain is taken whole.
        let mut forward = walk(&ends, &next, &mut used, start, 1);
        let closed = forward.closed;
        if !closed {
            let back = walk(&ends, &next, &mut used, start, 0);
            out.open_chains += 1;
            // back runs from the start's end-1 edge outwards through its end 0: reversed it
            // ends where forward begins
            let mut edges = back.edges;
            edges.reverse();
            // [.., end 0, end 1] of the start segment, which forward begins with
            edges.truncate(edges.len() - 2);
            edges.extend(forward.edges);
            forward.edges = edges;
        }
        out.loops
            .push(forward.edges.iter().map(|&(a, b)| crossing(a, b)).collect());
    }
    out
}

struct Walk {
    /// The edges crossed, in order (for a closed loop the first is not repeated at the end).
    edges: Vec<(u32, u32)>,
    closed: bool,
}

/// Follow the chain from segment `start`, leaving through its end `exit`.
fn walk(
    ends: &[[(u32, u32); 2]],
    next: &[[Option<(usize, usize)>; 2]],
    used: &mut [bool],
    start: usize,
    exit: usize,
) -> Walk {
    used[start] = true;
    let mut edges = vec![ends[start][1 - exit], ends[start][exit]];
    let (mut s, mut e) = (start, exit);
    loop {
        match next[s][e] {
            Some((s2, _)) if s2 == start => {
                edges.pop(); // back at the first edge
                return Walk {
                    edges,
                    closed: true,
                };
            }
            Some((s2, e2)) if !used[s2] => {
                used[s2] = true;
                s = s2;
                e = 1 - e2;
                edges.push(ends[s][e]);
            }
            _ => {
                return Walk {
                    edges,
                    closed: false,
                };
            }
        }
    }
}

/// The region the section encloses, on the grid of the projection along `axis`; `None` when the
/// projection has no area (an empty or degenerate mesh). A plane that misses the mesh gives an
/// empty region.
pub fn section_raster(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    axis: Axis,
    centre: DVec3,
    pixels_per_radius: usize,
) -> Option<Raster> {
    let frame = projection_frame(positions, triangles, axis, pixels_per_radius)?;
    let mut raster = Raster::new(frame);
    raster.fill_even_odd(&section(positions, triangles, axis, centre).loops);
    Some(raster)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube [0, 1]^3 as 12 outward triangles.
    fn cube() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let p = (0..8)
            .map(|i| DVec3::new((i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2 & 1) as f64))
            .collect();
        let quads = [
            [0, 2, 3, 1], // z = 0
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        let t = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        (p, t)
    }

    #[test]
    fn cube_cut_through_its_centre_is_one_square_loop() {
        let (p, t) = cube();
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            let s = section(&p, &t, axis, DVec3::splat(0.5));
            assert_eq!(s.open_chains, 0);
            assert_eq!(s.loops.len(), 1, "{axis:?} {s:?}");
            let l = &s.loops[0];
            // the shoelace area of the loop is the unit square's
            let a: f64 = (0..l.len())
                .map(|k| {
                    let (p, q) = (l[k], l[(k + 1) % l.len()]);
                    0.5 * (p.0 * q.1 - q.0 * p.1)
                })
                .sum();
            assert!((a.abs() - 1.0).abs() < 1e-12, "{axis:?} {a}");
            let r = section_raster(&p, &t, axis, DVec3::splat(0.5), 50).unwrap();
            assert!((r.area() - 1.0).abs() < 1e-12, "{axis:?} {}", r.area());
        }
    }

    #[test]
    fn plane_through_vertices_and_missing_the_mesh() {
        // The octahedron with its 4 equatorial vertices on the plane z = 0: they count as
        // above, so only the lower faces are cut, exactly through those vertices.
        let p = [
            DVec3::X,
            DVec3::Y,
            DVec3::NEG_X,
            DVec3::NEG_Y,
            DVec3::Z,
            DVec3::NEG_Z,
        ];
        let t: Vec<[u32; 3]> = (0..4u32)
            .flat_map(|k| [[k, (k + 1) % 4, 4], [(k + 1) % 4, k, 5]])
            .collect();
        let s = section(&p, &t, Axis::Z, DVec3::ZERO);
        assert_eq!((s.loops.len(), s.open_chains), (1, 0), "{s:?}");
        let mut corners = s.loops[0].clone();
        corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(corners, [(-1.0, 0.0), (0.0, -1.0), (0.0, 1.0), (1.0, 0.0)]);
        let r = section_raster(&p, &t, Axis::Z, DVec3::ZERO, 100).unwrap();
        // the square of diagonal 2; the raster's error is below one sample per sample row
        let h = r.frame().pixel;
        assert!((r.area() - 2.0).abs() < 2.0 * h / 4.0 * 2.0, "{}", r.area());
        let miss = section_raster(&p, &t, Axis::Z, DVec3::splat(2.0), 50).unwrap();
        assert_eq!(miss.area(), 0.0);
    }

    #[test]
    fn open_mesh_gives_an_open_chain() {
        let (p, mut t) = cube();
        t.truncate(10); // drop the x = 1 face: a box open on one side
        let s = section(&p, &t, Axis::Z, DVec3::splat(0.5));
        assert_eq!(s.open_chains, 1, "{s:?}");
        assert_eq!(s.loops.len(), 1);
        // three walls cut, the chain closed implicitly across the opening
        let r = section_raster(&p, &t, Axis::Z, DVec3::splat(0.5), 50).unwrap();
        assert!((r.area() - 1.0).abs() < 1e-12, "{}", r.area());
    }
}
