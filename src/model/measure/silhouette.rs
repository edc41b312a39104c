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
//! The grid, the rasteriser and the contour live in raster.rs, shared with
//! the sections (section.rs) and the shape descriptors (morphometry.rs).
//!
//! A convex hull of the projected vertices is deliberately not used: it
//! bridges over the concave wrinkles of a drying cell, overestimating `A`,
//! underestimating `P` and so reporting a shrivelled cell as round.

use super::raster::{Frame, Raster};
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
    pub fn project(self, p: DVec3) -> (f64, f64) {
        match self {
            Axis::X => (p.y, p.z),
            Axis::Y => (p.z, p.x),
            Axis::Z => (p.x, p.y),
        }
    }

    /// The coordinate along the axis (the one `project` drops).
    #[inline]
    pub fn depth(self, p: DVec3) -> f64 {
        match self {
            Axis::X => p.x,
            Axis::Y => p.y,
            Axis::Z => p.z,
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
    match silhouette_raster(positions, triangles, axis, pixels_per_radius) {
        Some(r) => Outline {
            area: r.area(),
            perimeter: r.perimeter(),
        },
        None => Outline {
            area: 0.0,
            perimeter: 0.0,
        },
    }
}

/// The grid the silhouette along `axis` is drawn on: the bounding box of the projected vertices
/// that `triangles` reference ([`Frame::fit`]); `None` for an empty, degenerate or non-finite box.
pub fn projection_frame(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    axis: Axis,
    pixels_per_radius: usize,
) -> Option<Frame> {
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for &i in triangles.iter().flatten() {
        let (u, v) = axis.project(positions[i as usize]);
        lo = (lo.0.min(u), lo.1.min(v));
        hi = (hi.0.max(u), hi.1.max(v));
    }
    Frame::fit(lo, hi, pixels_per_radius)
}

/// The silhouette as a region: the union of the projected triangles on [`projection_frame`].
pub fn silhouette_raster(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    axis: Axis,
    pixels_per_radius: usize,
) -> Option<Raster> {
    let frame = projection_frame(positions, triangles, axis, pixels_per_radius)?;
    let mut raster = Raster::new(frame);
    for tri in triangles {
        raster.fill_triangle(tri.map(|i| axis.project(positions[i as usize])));
    }
    Some(raster)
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
