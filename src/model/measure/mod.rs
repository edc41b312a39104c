//! Measurements of docs/model.md 3: enclosed volume, wall area, centroid and radius of gyration,
//! the fluid boundary radius, the hoop forces and the MCE (hoop.rs), and the projected
//! silhouette's area and perimeter with D and R (silhouette.rs).

pub mod convex_hull;
pub mod hoop;
pub mod morphometry;
pub mod raster;
pub mod section;
pub mod silhouette;
pub mod wrinkling;

use glam::DVec3;

/// Volume enclosed by outward-oriented triangles [m^3] (divergence theorem about the centroid of
/// the vertices, which keeps the round-off small for cells far from the origin).
pub fn enclosed_volume(x: &[DVec3], triangles: &[[u32; 3]]) -> f64 {
    let c = vertex_centroid(x, triangles);
    triangles
        .iter()
        .map(|t| {
            let [a, b, d] = t.map(|i| x[i as usize] - c);
            a.dot(b.cross(d))
        })
        .sum::<f64>()
        / 6.0
}

/// Sum of triangle areas [m^2].
pub fn surface_area(x: &[DVec3], triangles: &[[u32; 3]]) -> f64 {
    triangles.iter().map(|t| triangle_area(x, t)).sum()
}

/// Area of one triangle [m^2].
#[inline]
pub fn triangle_area(x: &[DVec3], t: &[u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| x[i as usize]);
    0.5 * (b - a).cross(c - a).length()
}

/// The longest edge of the triangles [m].
pub fn longest_edge(x: &[DVec3], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .flat_map(|t| {
            let [a, b, c] = t.map(|i| x[i as usize]);
            [(a - b).length(), (b - c).length(), (c - a).length()]
        })
        .fold(0.0, f64::max)
}

/// Mean of the vertices that the triangles use.
pub fn vertex_centroid(x: &[DVec3], triangles: &[[u32; 3]]) -> DVec3 {
    let (lo, hi) = index_span(triangles);
    if hi <= lo {
        return DVec3::ZERO;
    }
    x[lo..hi].iter().copied().sum::<DVec3>() / (hi - lo) as f64
}

/// The contiguous vertex range a cell's triangles use.
fn index_span(triangles: &[[u32; 3]]) -> (usize, usize) {
    let mut lo = u32::MAX;
    let mut hi = 0;
    for t in triangles {
        for &i in t {
            lo = lo.min(i);
            hi = hi.max(i);
        }
    }
    if triangles.is_empty() {
        (0, 0)
    } else {
        (lo as usize, hi as usize + 1)
    }
}

/// Radius of gyration of points about their centroid [m].
pub fn radius_of_gyration(x: &[DVec3]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let c = x.iter().copied().sum::<DVec3>() / x.len() as f64;
    (x.iter().map(|p| (*p - c).length_squared()).sum::<f64>() / x.len() as f64).sqrt()
}

/// Mean distance from `centre` of the outermost `fraction` of the points: the fluid boundary
/// radius R_f of the MCE (docs/model.md 0.5 item 5) [m].
pub fn boundary_radius(x: &[DVec3], centre: DVec3, fraction: f64) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let mut d: Vec<f64> = x.iter().map(|p| (*p - centre).length()).collect();
    let n = ((fraction * d.len() as f64).ceil() as usize).clamp(1, d.len());
    let k = d.len() - n;
    d.select_nth_unstable_by(k, f64::total_cmp);
    d[k..].iter().sum::<f64>() / n as f64
}

/// The 2-D shape descriptors of the seed (docs/model.md 3.1), averaged over the x, y and z views.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Shape {
    /// Projected area A [m^2].
    pub area: f64,
    /// Perimeter P of the outline [m].
    pub perimeter: f64,
    /// Equivalent diameter D = sqrt(4A/pi) [m].
    pub diameter: f64,
    /// Roundness R = 4 pi A / P^2 [-].
    pub roundness: f64,
}

pub fn shape(x: &[DVec3], triangles: &[[u32; 3]], pixels_per_radius: usize) -> Shape {
    use silhouette::{Axis, silhouette};
    shape_of(
        [Axis::X, Axis::Y, Axis::Z].map(|axis| silhouette(x, triangles, axis, pixels_per_radius)),
    )
}

/// [`Shape`] from the silhouettes along x, y and z, already drawn (a state's morphometry draws
/// them: its projections' area and perimeter are theirs).
pub fn shape_of(views: [silhouette::Outline; 3]) -> Shape {
    let mut s = Shape::default();
    for o in views {
        s.area += o.area / 3.0;
        s.perimeter += o.perimeter / 3.0;
        s.diameter += (4.0 * o.area / std::f64::consts::PI).sqrt() / 3.0;
        s.roundness += 4.0 * std::f64::consts::PI * o.area / (o.perimeter * o.perimeter) / 3.0;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::Mesh;

    #[test]
    fn sphere_mesh_volume_and_area_converge_to_the_sphere() {
        let r = 75e-6;
        let m = Mesh::fibonacci_sphere(2067, r);
        let shifted: Vec<DVec3> = m
            .vertices
            .iter()
            .map(|p| *p + DVec3::new(3e-4, 0.0, 0.0))
            .collect();
        let v = enclosed_volume(&shifted, &m.triangles);
        let a = surface_area(&shifted, &m.triangles);
        let pi = std::f64::consts::PI;
        // inscribed polyhedron: slightly below the sphere, by ~(l/R)^2 / 8
        assert!((v / (4.0 / 3.0 * pi * r * r * r) - 1.0).abs() < 3e-3, "{v}");
        assert!((a / (4.0 * pi * r * r) - 1.0).abs() < 3e-3, "{a}");
        assert!((radius_of_gyration(&m.vertices) - r).abs() < 1e-12);
    }

    #[test]
    fn boundary_radius_takes_the_outer_fraction() {
        let pts: Vec<DVec3> = (1..=10).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        assert_eq!(boundary_radius(&pts, DVec3::ZERO, 0.2), 9.5);
        assert_eq!(boundary_radius(&pts, DVec3::ZERO, 0.01), 10.0);
    }
}
