//! Wrinkling and self-contact indicators of one cell's wall (docs/model.md 0.7): radial spread
//! sigma_r / R, mean |phi - phi_0| of the dihedrals, mesh area / convex-hull area, the fraction of
//! concave edges (report it relative to the fresh state: the inflated Fibonacci sphere already
//! has about 0.08), and the number of bonds that pass through a triangle of the same wall (a
//! self-intersection; the wall-wall repulsion should keep it at 0).

use super::convex_hull::hull_area;
use crate::model::forces::wall_bending::{dihedral_angle, wrap_angle};
use crate::model::neighbours::CellGrid;
use glam::DVec3;

#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Wrinkling {
    /// Standard deviation of the vertex distances from the centroid over their mean [-].
    pub radial_spread: f64,
    /// Mean |wrap(phi - phi_0)| over the dihedrals [rad].
    pub dihedral_deviation_rad: f64,
    /// Wall (mesh) area over the area of the convex hull of its vertices [-] (1 when convex).
    pub hull_area_ratio: f64,
    /// Fraction of edges that are valleys seen from outside [-].
    pub concave_fraction: f64,
    /// Bonds that cross a triangle they do not belong to [-].
    pub self_intersections: usize,
}

/// The indicators of the wall whose vertices are `x[range]`, triangles `tris`, dihedrals
/// `dihedrals` with rest angles `phi0`, bonds `bonds` (global indices).
pub fn wrinkling(
    x: &[DVec3],
    range: std::ops::Range<usize>,
    tris: &[[u32; 3]],
    dihedrals: &[[u32; 4]],
    phi0: &[f64],
    bonds: &[[u32; 2]],
) -> Wrinkling {
    let xw = &x[range];
    let n = xw.len().max(1) as f64;
    let centre = xw.iter().copied().sum::<DVec3>() / n;
    let radii: Vec<f64> = xw.iter().map(|p| (*p - centre).length()).collect();
    let mean_r = radii.iter().sum::<f64>() / n;
    let sd_r = (radii.iter().map(|r| (r - mean_r).powi(2)).sum::<f64>() / n).sqrt();
    let mut dev = 0.0;
    let mut concave = 0usize;
    for (d, p0) in dihedrals.iter().zip(phi0) {
        let [c, a, b, e] = d.map(|i| x[i as usize]);
        dev += wrap_angle(dihedral_angle(c, a, b, e) - p0).abs();
        // convex edge: the edge's midpoint lies outward of the chord between the two opposite
        // vertices (on a sphere the chord cuts inside); a valley has it the other way round
        let (m_edge, m_opp) = (0.5 * (a + b), 0.5 * (c + e));
        let out = (m_edge - centre).normalize_or_zero();
        if (m_edge - m_opp).dot(out) < 0.0 {
            concave += 1;
        }
    }
    let nd = dihedrals.len().max(1) as f64;
    let area = super::surface_area(x, tris);
    Wrinkling {
        radial_spread: sd_r / mean_r,
        dihedral_deviation_rad: dev / nd,
        hull_area_ratio: area / hull_area(xw),
        concave_fraction: concave as f64 / nd,
        self_intersections: self_intersections(x, tris, bonds),
    }
}

/// Number of bonds that pass through a triangle sharing none of their ends (Moller-Trumbore
/// segment-triangle test against the triangles near the bond's midpoint).
pub fn self_intersections(x: &[DVec3], tris: &[[u32; 3]], bonds: &[[u32; 2]]) -> usize {
    if tris.is_empty() {
        return 0;
    }
    let centroid = |t: &[u32; 3]| t.iter().map(|&i| x[i as usize]).sum::<DVec3>() / 3.0;
    let cents: Vec<DVec3> = tris.iter().map(centroid).collect();
    // a bond and a triangle that cross have their midpoint and centroid within both sizes
    let size = super::longest_edge(x, tris);
    let longest = bonds
        .iter()
        .map(|[a, b]| (x[*a as usize] - x[*b as usize]).length())
        .fold(0.0, f64::max);
    let radius = size + 0.5 * longest;
    let grid = CellGrid::build(&cents, radius);
    let mut near = Vec::new();
    let mut count = 0;
    for &[a, b] in bonds {
        let (p, q) = (x[a as usize], x[b as usize]);
        grid.neighbours_of(0.5 * (p + q), radius, &mut near);
        if near.iter().any(|&t| {
            let tri = tris[t as usize];
            !tri.contains(&a)
                && !tri.contains(&b)
                && segment_hits_triangle(p, q, tri.map(|i| x[i as usize]))
        }) {
            count += 1;
        }
    }
    count
}

/// Whether the segment p-q crosses the triangle's interior.
fn segment_hits_triangle(p: DVec3, q: DVec3, [a, b, c]: [DVec3; 3]) -> bool {
    let d = q - p;
    let (e1, e2) = (b - a, c - a);
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-30 * e1.length_squared() * d.length() {
        return false;
    }
    let inv = 1.0 / det;
    let s = p - a;
    let u = inv * s.dot(h);
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = s.cross(e1);
    let v = inv * d.dot(qv);
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let t = inv * e2.dot(qv);
    (0.0..=1.0).contains(&t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::Mesh;

    #[test]
    fn a_sphere_is_smooth_and_a_pushed_through_vertex_is_an_intersection() {
        let m = Mesh::fibonacci_sphere(500, 75e-6);
        let phi0: Vec<f64> = m
            .dihedrals
            .iter()
            .map(|d| {
                let p = d.map(|i| m.vertices[i as usize]);
                dihedral_angle(p[0], p[1], p[2], p[3])
            })
            .collect();
        let w = wrinkling(
            &m.vertices,
            0..500,
            &m.triangles,
            &m.dihedrals,
            &phi0,
            &m.bonds,
        );
        // the Fibonacci vertices' centroid is 1e-5 R off the sphere's centre
        assert!(w.radial_spread < 1e-4, "{w:?}");
        assert!(w.dihedral_deviation_rad < 1e-12);
        assert!(w.concave_fraction == 0.0, "{}", w.concave_fraction);
        // the hull of points on a sphere is their own triangulation
        assert!(
            (w.hull_area_ratio - 1.0).abs() < 1e-9,
            "{}",
            w.hull_area_ratio
        );
        assert_eq!(w.self_intersections, 0);
        // push one vertex through the cell and out of the far side: its bonds now cross the
        // triangles there, and the wall's area exceeds its hull's
        let mut x = m.vertices.clone();
        x[0] = -1.1 * x[0];
        let w = wrinkling(&x, 0..500, &m.triangles, &m.dihedrals, &phi0, &m.bonds);
        assert!(w.self_intersections > 0);
        assert!(w.hull_area_ratio > 1.0);
        assert!(w.dihedral_deviation_rad > 0.0);
        // a dent (vertex pushed 20 % inward) makes valleys but no crossing
        let mut x = m.vertices.clone();
        x[0] *= 0.8;
        let w = wrinkling(&x, 0..500, &m.triangles, &m.dihedrals, &phi0, &m.bonds);
        assert_eq!(w.self_intersections, 0);
        assert!(w.concave_fraction > 0.0);
    }
}
