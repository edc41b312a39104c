//! Initial particle placement (docs/model.md 2.16): the wall as N_w Fibonacci points on the sphere,
//! triangulated by their convex hull (= spherical Delaunay), and the fluid as N_f points on
//! concentric Fibonacci shells inside it. Both counts are exactly what is asked.
//!
//! The hull is found by a stereographic projection from one of the points followed by a planar
//! Delaunay triangulation (delaunator): the projection maps circles on the sphere to circles in
//! the plane, so the planar Delaunay triangles are the spherical ones, and the projection point
//! closes the mesh with one fan over the planar hull.

use crate::model::rng::SplitMix64;
use glam::DVec3;
use std::collections::HashMap;

/// The wall network of one cell: vertices, bonds (hull edges), triangles (outward oriented) and
/// dihedrals (interior edges with their two opposite vertices).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<DVec3>,
    /// Outward-oriented triangles (counter-clockwise seen from outside).
    pub triangles: Vec<[u32; 3]>,
    /// Bonds (j, k), j < k.
    pub bonds: Vec<[u32; 2]>,
    /// Dihedral quadruples (i, j, k, l): edge (j, k) shared by triangles (i, j, k) and (j, k, l).
    pub dihedrals: Vec<[u32; 4]>,
}

impl Mesh {
    /// The mesh of `n` Fibonacci points on the sphere of `radius` centred at the origin.
    pub fn fibonacci_sphere(n: usize, radius: f64) -> Mesh {
        assert!(n >= 4, "a closed mesh needs at least 4 points");
        let vertices: Vec<DVec3> = fibonacci_points(n)
            .into_iter()
            .map(|u| u * radius)
            .collect();
        let triangles = sphere_hull(&vertices);
        let mut mesh = Mesh {
            vertices,
            triangles,
            ..Default::default()
        };
        mesh.build_topology();
        mesh
    }

    /// Bonds and dihedrals from the triangles.
    fn build_topology(&mut self) {
        // edge -> (third vertex of the triangle in which the edge runs a->b)
        let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &self.triangles {
            for e in 0..3 {
                let (a, b, c) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
                directed.insert((a, b), c);
            }
        }
        let mut bonds = Vec::new();
        let mut dihedrals = Vec::new();
        let mut keys: Vec<_> = directed.keys().copied().filter(|(a, b)| a < b).collect();
        keys.sort_unstable();
        for (a, b) in keys {
            bonds.push([a, b]);
            // triangle (a, b, c) and its neighbour across the edge (b, a, d)
            if let (Some(&c), Some(&d)) = (directed.get(&(a, b)), directed.get(&(b, a))) {
                dihedrals.push([c, a, b, d]);
            }
        }
        self.bonds = bonds;
        self.dihedrals = dihedrals;
    }

    /// Bond lengths of the current vertices.
    pub fn bond_lengths(&self) -> Vec<f64> {
        self.bonds
            .iter()
            .map(|&[a, b]| (self.vertices[a as usize] - self.vertices[b as usize]).length())
            .collect()
    }

    pub fn mean_edge(&self) -> f64 {
        let l = self.bond_lengths();
        l.iter().sum::<f64>() / l.len() as f64
    }

    /// Largest circumradius over the triangles: a fluid particle in that hole is this far from
    /// the three vertices, so the wall-fluid r_0 must exceed it (docs/model.md 0.5 item 1).
    pub fn max_circumradius(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                let (la, lb, lc) = ((b - c).length(), (c - a).length(), (a - b).length());
                let area2 = (b - a).cross(c - a).length();
                la * lb * lc / (2.0 * area2)
            })
            .fold(0.0, f64::max)
    }

    /// Vertex -> (neighbour, bond index) adjacency in compressed rows, neighbours in bond order.
    pub fn adjacency(&self) -> Adjacency {
        let n = self.vertices.len();
        let mut count = vec![0u32; n + 1];
        for &[a, b] in &self.bonds {
            count[a as usize + 1] += 1;
            count[b as usize + 1] += 1;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut entries = vec![(0u32, 0u32); 2 * self.bonds.len()];
        for (bi, &[a, b]) in self.bonds.iter().enumerate() {
            entries[fill[a as usize] as usize] = (b, bi as u32);
            fill[a as usize] += 1;
            entries[fill[b as usize] as usize] = (a, bi as u32);
            fill[b as usize] += 1;
        }
        Adjacency {
            offsets: count,
            entries,
        }
    }
}

/// Compressed-row vertex adjacency of a mesh.
#[derive(Clone, Debug, Default)]
pub struct Adjacency {
    pub offsets: Vec<u32>,
    /// (neighbour vertex, bond index)
    pub entries: Vec<(u32, u32)>,
}

impl Adjacency {
    #[inline]
    pub fn of(&self, k: usize) -> &[(u32, u32)] {
        &self.entries[self.offsets[k] as usize..self.offsets[k + 1] as usize]
    }

    pub fn max_degree(&self) -> usize {
        self.offsets
            .windows(2)
            .map(|w| (w[1] - w[0]) as usize)
            .max()
            .unwrap_or(0)
    }
}

/// `n` unit vectors on the golden spiral: z = 1 - (2i + 1)/n, azimuth i x golden angle.
pub fn fibonacci_points(n: usize) -> Vec<DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// Convex hull of points on a sphere centred at the origin, outward oriented.
fn sphere_hull(points: &[DVec3]) -> Vec<[u32; 3]> {
    let n = points.len();
    let pole = points[n - 1].normalize();
    // An orthonormal frame (e1, e2, pole); project from the pole onto the plane through the origin.
    let helper = if pole.x.abs() < 0.9 {
        DVec3::X
    } else {
        DVec3::Y
    };
    let e1 = helper.cross(pole).normalize();
    let e2 = pole.cross(e1);
    let projected: Vec<delaunator::Point> = points[..n - 1]
        .iter()
        .map(|p| {
            let u = p.normalize();
            let z = u.dot(pole);
            let s = 1.0 / (1.0 - z);
            delaunator::Point {
                x: u.dot(e1) * s,
                y: u.dot(e2) * s,
            }
        })
        .collect();
    let tri = delaunator::triangulate(&projected);
    let mut triangles: Vec<[u32; 3]> = tri
        .triangles
        .chunks_exact(3)
        .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
        .collect();
    // The pole closes the mesh with a fan over the planar hull.
    let hull = &tri.hull;
    for i in 0..hull.len() {
        let (a, b) = (hull[i] as u32, hull[(i + 1) % hull.len()] as u32);
        triangles.push([a, b, (n - 1) as u32]);
    }
    for t in &mut triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            t.swap(1, 2);
        }
    }
    triangles
}

/// `n` fluid positions filling the ball of radius `r_out` (the outer layer on r_out): concentric
/// shells spaced dx with counts proportional to their area, each shell a randomly rotated
/// Fibonacci set. dx solves n = (4/3) pi (r_out + dx/2)^3 / dx^3.
pub fn fluid_shells(n: usize, r_out: f64, seed: u64) -> Vec<DVec3> {
    if n == 0 {
        return Vec::new();
    }
    let u = (3.0 * n as f64 / (4.0 * std::f64::consts::PI)).cbrt() - 0.5;
    let dx = if u > 0.5 { r_out / u } else { 2.0 * r_out };
    // shells r_k = r_out - k dx while r_k > 0.3 dx; a centre particle if the core is big enough
    let mut radii = Vec::new();
    let mut r = r_out;
    while r > 0.3 * dx && radii.len() < 100_000 {
        radii.push(r);
        r -= dx;
    }
    let centre = radii.last().is_none_or(|&last| last > 0.8 * dx);
    let mut weights: Vec<f64> = radii
        .iter()
        .map(|r| 4.0 * std::f64::consts::PI * r * r / (dx * dx))
        .collect();
    if centre {
        weights.push(1.0);
    }
    let counts = apportion(&weights, n);
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::with_capacity(n);
    for (k, &c) in counts.iter().enumerate() {
        if c == 0 {
            continue;
        }
        if k == radii.len() {
            out.push(DVec3::ZERO);
            continue;
        }
        let rot = random_rotation(&mut rng);
        for p in fibonacci_points(c) {
            out.push(rot(p) * radii[k]);
        }
    }
    debug_assert_eq!(out.len(), n);
    out
}

/// Integer counts proportional to `weights`, summing to `n` (largest remainder).
fn apportion(weights: &[f64], n: usize) -> Vec<usize> {
    let total: f64 = weights.iter().sum();
    let ideal: Vec<f64> = weights.iter().map(|w| w / total * n as f64).collect();
    let mut counts: Vec<usize> = ideal.iter().map(|x| x.floor() as usize).collect();
    let mut order: Vec<usize> = (0..weights.len()).collect();
    order.sort_by(|&a, &b| {
        (ideal[b] - ideal[b].floor())
            .total_cmp(&(ideal[a] - ideal[a].floor()))
            .then(a.cmp(&b))
    });
    let mut missing = n - counts.iter().sum::<usize>();
    for &i in order.iter().cycle() {
        if missing == 0 {
            break;
        }
        counts[i] += 1;
        missing -= 1;
    }
    counts
}

/// A uniformly random rotation (from a random unit quaternion).
fn random_rotation(rng: &mut SplitMix64) -> impl Fn(DVec3) -> DVec3 {
    let q =
        glam::DQuat::from_xyzw(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalize();
    move |p| q * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_resolutions_give_closed_outward_meshes() {
        for n in [12, 100, 500, 2067, 2516] {
            let m = Mesh::fibonacci_sphere(n, 75e-6);
            assert_eq!(m.vertices.len(), n);
            // Euler: a closed genus-0 triangulation has E = 3V - 6 and F = 2V - 4
            assert_eq!(m.bonds.len(), 3 * n - 6, "n = {n}");
            assert_eq!(m.triangles.len(), 2 * n - 4, "n = {n}");
            assert_eq!(m.dihedrals.len(), m.bonds.len(), "every edge is interior");
            // outward orientation: the enclosed volume is the sphere's (minus the facet deficit)
            let vol: f64 = m
                .triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| m.vertices[i as usize]);
                    a.dot(b.cross(c)) / 6.0
                })
                .sum();
            let sphere = 4.0 / 3.0 * std::f64::consts::PI * 75e-6f64.powi(3);
            assert!(vol > 0.0 && vol < sphere);
            // an inscribed polyhedron falls short by about (l/R)^2 / 3 of the volume
            if n >= 500 {
                let deficit = 1.0 - vol / sphere;
                let l_over_r = m.mean_edge() / 75e-6;
                assert!(
                    deficit > 0.0 && deficit < 0.5 * l_over_r * l_over_r,
                    "n = {n}: {deficit}"
                );
            }
        }
    }

    #[test]
    fn mean_edge_of_the_paper_mesh_is_as_measured() {
        // docs/model.md 0.5 item 1: mean hull edge 6.44 um for N_w = 2067, largest circumradius 0.70 x mean
        let m = Mesh::fibonacci_sphere(2067, 75e-6);
        let l = m.mean_edge();
        assert!((l - 6.44e-6).abs() < 0.03e-6, "mean edge {l}");
        let ratio = m.max_circumradius() / l;
        assert!(
            ratio > 0.55 && ratio < 0.75,
            "circumradius / edge = {ratio}"
        );
    }

    #[test]
    fn fluid_has_exactly_n_points_inside() {
        for n in [1, 7, 100, 700, 3082, 3859] {
            let pts = fluid_shells(n, 68.56e-6, 3);
            assert_eq!(pts.len(), n);
            assert!(pts.iter().all(|p| p.length() <= 68.56e-6 * (1.0 + 1e-12)));
        }
        // no two particles closer than a third of the mean spacing
        let pts = fluid_shells(3082, 68.56e-6, 3);
        let dx = (4.0 / 3.0 * std::f64::consts::PI * 72e-6f64.powi(3) / 3082.0).cbrt();
        let mut dmin = f64::MAX;
        for i in 0..pts.len() {
            for j in 0..i {
                dmin = dmin.min((pts[i] - pts[j]).length());
            }
        }
        assert!(dmin > dx / 3.0, "closest pair {dmin} vs spacing {dx}");
    }
}
