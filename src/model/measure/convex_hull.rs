//! The area of the 3-D convex hull of a point set, by an incremental hull that visits the points
//! in their input order (Clarkson & Shor 1989; O'Rourke, "Computational Geometry in C", 4.3).
//!
//! Why our own: the `chull` crate iterates hash sets seeded per process, so the same wall gave
//! `hull_area_ratio` values differing in their last digits between two runs of one binary
//! (issue 23). Here every choice (the starting tetrahedron, the order the points are added, the
//! order of the faces and of the sum) is fixed by the input, so the same points give the same
//! bits. `chull` stays as a dev-dependency: the tests check this hull against it.

use glam::DVec3;
use std::collections::HashSet;

/// A point closer to a face's plane than this (in units of the scaled set, whose farthest point
/// from the centroid is at 1) does not see the face: it lies on the hull already.
const EPS: f64 = 1e-10;

struct Face {
    v: [usize; 3],
    /// Outward unit normal and the plane's offset, n . x = d on the face.
    n: DVec3,
    d: f64,
    /// Twice the face's area (in scaled units).
    area2: f64,
}

impl Face {
    /// The face a, b, c, turned so that `inside` lies below its plane.
    fn new(p: &[DVec3], [a, b, c]: [usize; 3], inside: DVec3) -> Face {
        let cr = (p[b] - p[a]).cross(p[c] - p[a]);
        let area2 = cr.length();
        let n = cr / area2;
        let f = Face {
            v: [a, b, c],
            n,
            d: n.dot(p[a]),
            area2,
        };
        if f.height(inside) > 0.0 {
            Face::new(p, [a, c, b], inside)
        } else {
            f
        }
    }

    /// Signed distance of x above the face's plane.
    fn height(&self, x: DVec3) -> f64 {
        self.n.dot(x) - self.d
    }
}

/// Area of the convex hull of `points` [m^2]; NaN when the points span no volume (fewer than four,
/// or all on one plane).
pub fn hull_area(points: &[DVec3]) -> f64 {
    if points.len() < 4 {
        return f64::NAN;
    }
    // scaled to order 1 about the centroid, so that EPS is relative to the set's size
    let c = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let scale = points.iter().map(|p| (*p - c).length()).fold(0.0, f64::max);
    if !(scale > 0.0 && scale.is_finite()) {
        return f64::NAN;
    }
    let p: Vec<DVec3> = points.iter().map(|x| (*x - c) / scale).collect();
    let Some(start) = tetrahedron(&p) else {
        return f64::NAN;
    };
    let inside = start.iter().map(|&i| p[i]).sum::<DVec3>() / 4.0;
    let [a, b, c3, d] = start;
    let mut faces: Vec<Face> = [[a, b, c3], [a, b, d], [a, c3, d], [b, c3, d]]
        .into_iter()
        .map(|f| Face::new(&p, f, inside))
        .collect();
    let mut edges: HashSet<(usize, usize)> = HashSet::new();
    let mut horizon: Vec<(usize, usize)> = Vec::new();
    for (i, &x) in p.iter().enumerate() {
        if start.contains(&i) {
            continue;
        }
        let visible: Vec<bool> = faces.iter().map(|f| f.height(x) > EPS).collect();
        if !visible.contains(&true) {
            continue;
        }
        // the horizon: edges of visible faces whose other face is not visible. The set is only
        // queried, never iterated, so its hash order cannot reach the result.
        edges.clear();
        horizon.clear();
        for (f, _) in faces.iter().zip(&visible).filter(|(_, v)| **v) {
            for k in 0..3 {
                edges.insert((f.v[k], f.v[(k + 1) % 3]));
            }
        }
        for (f, _) in faces.iter().zip(&visible).filter(|(_, v)| **v) {
            for k in 0..3 {
                let (u, w) = (f.v[k], f.v[(k + 1) % 3]);
                if !edges.contains(&(w, u)) {
                    horizon.push((u, w));
                }
            }
        }
        let mut keep = visible.iter();
        faces.retain(|_| !*keep.next().unwrap());
        // each horizon edge keeps its visible face's orientation, so the new face faces out
        faces.extend(
            horizon
                .iter()
                .map(|&(u, w)| Face::new(&p, [u, w, i], inside)),
        );
    }
    0.5 * faces.iter().map(|f| f.area2).sum::<f64>() * scale * scale
}

/// Four points spanning a tetrahedron, chosen from the input order alone: the first point of
/// least x, the farthest from it, the farthest from their line, the farthest from their plane.
fn tetrahedron(p: &[DVec3]) -> Option<[usize; 4]> {
    let argmax = |key: &dyn Fn(DVec3) -> f64| {
        let mut best = (0, f64::NEG_INFINITY);
        for (i, &x) in p.iter().enumerate() {
            let k = key(x);
            if k > best.1 {
                best = (i, k);
            }
        }
        best
    };
    let (a, _) = argmax(&|x| -x.x);
    let (b, _) = argmax(&|x| (x - p[a]).length_squared());
    let ab = p[b] - p[a];
    let (c, lc) = argmax(&|x| ab.cross(x - p[a]).length_squared());
    let n = ab.cross(p[c] - p[a]);
    // NaN (a non-finite point) fails too
    if lc.sqrt() <= EPS * ab.length() || lc.is_nan() {
        return None;
    }
    let n = n.normalize();
    let (d, ld) = argmax(&|x| n.dot(x - p[a]).abs());
    (ld > EPS).then_some([a, b, c, d])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rng::SplitMix64;

    /// The hull area by `chull`, on the same scaled points (its tolerances are absolute).
    fn chull_area(points: &[DVec3]) -> f64 {
        let c = points.iter().copied().sum::<DVec3>() / points.len() as f64;
        let scale = points.iter().map(|p| (*p - c).length()).fold(0.0, f64::max);
        let pts: Vec<Vec<f64>> = points
            .iter()
            .map(|p| {
                let q = (*p - c) / scale;
                vec![q.x, q.y, q.z]
            })
            .collect();
        let hull = chull::ConvexHullWrapper::try_new(&pts, None).unwrap();
        let (v, idx) = hull.vertices_indices();
        let q = |i: usize| DVec3::new(v[i][0], v[i][1], v[i][2]);
        idx.chunks(3)
            .map(|t| 0.5 * (q(t[1]) - q(t[0])).cross(q(t[2]) - q(t[0])).length())
            .sum::<f64>()
            * scale
            * scale
    }

    fn random_in_cube(rng: &mut SplitMix64, n: usize, half: f64) -> Vec<DVec3> {
        (0..n)
            .map(|_| DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 * half - half)
            .collect()
    }

    #[test]
    fn the_hull_of_a_box_with_points_inside_is_the_box() {
        let mut rng = SplitMix64::new(3);
        let (a, b, c) = (2e-5, 3e-5, 5e-5);
        let mut x = random_in_cube(&mut rng, 300, 1e-5);
        for i in 0..8 {
            let s = |k: usize| if i >> k & 1 == 1 { 1.0 } else { -1.0 };
            x.insert(37 * i, DVec3::new(s(0) * a, s(1) * b, s(2) * c));
        }
        let want = 8.0 * (a * b + b * c + c * a);
        let got = hull_area(&x);
        assert!((got / want - 1.0).abs() < 1e-12, "{got} against {want}");
    }

    #[test]
    fn the_hull_of_a_regular_tetrahedron_and_degenerate_sets() {
        let x = [
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(1.0, -1.0, -1.0),
            DVec3::new(-1.0, 1.0, -1.0),
            DVec3::new(-1.0, -1.0, 1.0),
        ];
        // edge 2 sqrt 2: four equilateral faces of sqrt(3)/4 (2 sqrt 2)^2 = 2 sqrt 3
        let want = 8.0 * 3f64.sqrt();
        assert!((hull_area(&x) / want - 1.0).abs() < 1e-14);
        let flat: Vec<DVec3> = (0..20)
            .map(|i| DVec3::new(i as f64, (i * i % 7) as f64, 0.0))
            .collect();
        assert!(hull_area(&flat).is_nan());
        assert!(hull_area(&x[..3]).is_nan());
        assert!(hull_area(&[DVec3::ONE; 6]).is_nan());
    }

    #[test]
    fn the_hull_agrees_with_the_chull_crate_and_gives_the_same_bits_every_time() {
        let mut rng = SplitMix64::new(11);
        // a cloud, and a wrinkled sphere (radius modulated by 10 %) like a drying wall
        let cloud = random_in_cube(&mut rng, 2000, 4e-5);
        let wrinkled: Vec<DVec3> = crate::model::geometry::Mesh::fibonacci_sphere(2067, 75e-6)
            .vertices
            .iter()
            .map(|v| *v * (1.0 + 0.1 * (7.0 * v.x / 75e-6).sin() * (5.0 * v.z / 75e-6).cos()))
            .collect();
        for x in [cloud, wrinkled] {
            let (ours, theirs) = (hull_area(&x), chull_area(&x));
            assert!(
                (ours / theirs - 1.0).abs() < 1e-12,
                "{ours} against {theirs}"
            );
            assert_eq!(hull_area(&x).to_bits(), ours.to_bits());
            // the area does not depend on the order of the points (to rounding)
            let mut r = x.clone();
            r.reverse();
            assert!((hull_area(&r) / ours - 1.0).abs() < 1e-12);
        }
    }
}
