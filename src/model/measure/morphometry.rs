//! Morphometry of a cell's 2-D outlines with ImageJ's definitions (Analyze > Set Measurements:
//! Area, Perimeter, Fit ellipse, Shape descriptors, Feret's diameter), issue 21.
//!
//! Outlines ([`Outline`]): the projected silhouette along x, y or z (silhouette.rs, as the
//! project's A and P are measured), and the section by the plane through the centroid normal to
//! x, y or z (section.rs), as a microscope section sees it. Both are a [`Raster`] (raster.rs):
//! pixels of side h = (half the larger projected extent) / `pixels_per_radius`, each with 4 x 4
//! binary supersamples (side h/4); a section uses the projection's grid along the same axis.
//!
//! Each number and its estimator ("the mask" = the binary image of supersamples; "the contour" =
//! the marching-squares contour of the pixel coverage at level 0.5, raster.rs):
//!
//! | field | definition | estimator |
//! |---|---|---|
//! | `area` A | | set samples x (h/4)^2 (= the silhouette's A, bitwise) |
//! | `perimeter` P | | length of the contour (= the silhouette's P, bitwise) |
//! | `equivalent_diameter` | sqrt(4A/pi) | |
//! | `feret`, `min_feret` | largest and smallest caliper width | rotating calipers over the convex hull (Andrew's monotone chain, our own: bit-reproducible) of the contour's vertices; MinFeret with one caliper flush with a hull edge, as ImageJ's `Roi.getFeretValues` |
//! | `major`, `minor` | axes of the ellipse with the region's second moments, scaled to the region's area | ImageJ's `EllipseFitter` on the mask: central moments of the samples (exact integer sums) plus each sample's own 1/12 (h/4)^2; semi-axes 2 sqrt(lambda_1,2) of the moment matrix, then both scaled by sqrt(A / (pi a b)) so the ellipse has area A: Major = 2 sqrt(A/pi) (lambda_1/lambda_2)^(1/4) |
//! | `aspect_ratio` AR | Major / Minor | |
//! | `circularity` Circ. | 4 pi A / P^2 | (docs/model.md 3.1 calls this the roundness R) |
//! | `roundness` Round | 4 A / (pi Major^2) | = Minor/Major = 1/AR for the area-scaled fit |
//! | `solidity` | A / convex-hull area | (area enclosed by the contour) / (area of its convex hull) |
//! | `compactness` | sqrt(4A/pi) / Major | = sqrt(Minor/Major) = sqrt(Round) for the area-scaled fit |
//!
//! Where this differs from ImageJ (which measures a binary image's traced outline, a polygon
//! along the pixel edges):
//! - P: ImageJ's traced-outline length (with its corner correction) is not used; the contour keeps
//!   P what the project reports (known bias: ~0.4 % long on smooth curves, docs/model.md 3.1).
//! - Feret, MinFeret, convex hull: from the contour's vertices (on the pixel-coverage level 0.5
//!   between pixel centres), not from the traced polygon's pixel corners, which stand up to half a
//!   pixel outside the edge: ImageJ's Feret and MinFeret of a digitised shape read up to ~1 pixel
//!   longer and its hull area larger by ~P h/2 (its solidity lower by ~P h/(2A)). The coverage
//!   rounds a sharp corner off, so a caliper on a corner of angle theta reads short by up to
//!   ~h / (2 tan(theta/2)) (measured: 0.46 h per corner of a square).
//! - Solidity: ImageJ divides the pixel count by the traced hull's area; here numerator and
//!   denominator are the same polygon's, so it never exceeds 1 (A itself and the contour's
//!   enclosed area differ by O(h^2) per corner). The contour's sub-pixel wiggle makes a smooth
//!   convex outline read slightly below 1: a disc 0.9994 at 200 pixels per radius, 0.998 at 50.
//! - Circ.: ImageJ clamps it to 1; not here (with the contour's P it stays below 1 anyway).
//! - Major, Minor: ImageJ's arithmetic (its angle-based closed form, with epsilons that only bite
//!   on degenerate input) is replaced by the eigenvalues of the same moment matrix; the results
//!   agree to rounding (unit test `ellipse_fitter_as_imagej`).
//!
//! scikit-image's `regionprops` (on the same mask) differs: `axis_major_length` = 4 sqrt(lambda_1)
//! of the pixel centres' covariance, without the pixel's own 1/12 and without the area scaling:
//! equal to ImageJ's only for an exact ellipse; for a square 2 s / sqrt 3 against ImageJ's
//! 2 s / sqrt(pi) (+2.3 %), and further apart the less elliptical the region.
//! `feret_diameter_max` is the largest distance between the marching-squares points of the
//! pixelated convex-hull image, `solidity` = pixel count / pixel count of the convex-hull image,
//! `perimeter` a weighted count of 4-connected border pixels. tests/morphometry.rs compares each
//! with its tolerance (tests/python/regionprops_check.py).
//!
//! An empty region (a plane that misses the wall, a degenerate mesh) gives all zeros; a ratio
//! whose denominator is zero reads 0 (as ImageJ's Circ. does for P = 0).
//!
//! API: [`measure`] one outline of a cell; [`measure_all`] its six ([`Outline::ALL`]: the
//! projections along x, y, z, then the sections normal to x, y, z); [`Descriptors::ratio_to`]
//! each field over the fresh state's (for X/X0-style ratios); [`outline_raster`] and
//! [`describe`] the region and its measurement separately.

use super::raster::{Raster, SS};
use super::section::section_raster;
use super::silhouette::{Axis, silhouette_raster};
use glam::DVec3;

/// Which 2-D outline of the cell is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outline {
    /// The orthographic silhouette on the plane normal to the axis.
    Projection(Axis),
    /// The cut by the plane normal to the axis through the centroid.
    Section(Axis),
}

impl Outline {
    /// Every outline, in the order of their names.
    pub const ALL: [Outline; 6] = [
        Outline::Projection(Axis::X),
        Outline::Projection(Axis::Y),
        Outline::Projection(Axis::Z),
        Outline::Section(Axis::X),
        Outline::Section(Axis::Y),
        Outline::Section(Axis::Z),
    ];

    /// "projection_x", ..., "section_z".
    pub fn name(self) -> &'static str {
        match self {
            Outline::Projection(Axis::X) => "projection_x",
            Outline::Projection(Axis::Y) => "projection_y",
            Outline::Projection(Axis::Z) => "projection_z",
            Outline::Section(Axis::X) => "section_x",
            Outline::Section(Axis::Y) => "section_y",
            Outline::Section(Axis::Z) => "section_z",
        }
    }
}

/// ImageJ's measurements of one outline (module doc: the estimators). Lengths in the units of the
/// positions, the area squared, the rest dimensionless.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Descriptors {
    /// A.
    pub area: f64,
    /// P.
    pub perimeter: f64,
    /// sqrt(4A/pi).
    pub equivalent_diameter: f64,
    /// Largest caliper width.
    pub feret: f64,
    /// Smallest caliper width.
    pub min_feret: f64,
    /// Major axis of the area-scaled second-moment ellipse.
    pub major: f64,
    /// Minor axis of the same ellipse.
    pub minor: f64,
    /// AR = Major / Minor.
    pub aspect_ratio: f64,
    /// Circ. = 4 pi A / P^2.
    pub circularity: f64,
    /// Round = 4 A / (pi Major^2).
    pub roundness: f64,
    /// A / convex-hull area.
    pub solidity: f64,
    /// sqrt(4A/pi) / Major.
    pub compactness: f64,
}

/// The descriptors of `outline` of the cell whose wall is `triangles` over `positions`, cut
/// through `centroid` (unused by a projection), on pixels of (half the larger projected extent)
/// / `pixels_per_radius`.
///
/// Only vertices referenced by `triangles` matter; triangle orientation is irrelevant. Panics if
/// a triangle indexes past `positions`.
pub fn measure(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    centroid: DVec3,
    outline: Outline,
    pixels_per_radius: usize,
) -> Descriptors {
    outline_raster(positions, triangles, centroid, outline, pixels_per_radius)
        .map_or_else(Descriptors::default, |r| describe(&r))
}

/// The six outlines of one cell ([`Outline::ALL`] order), each as [`measure`] gives it.
pub fn measure_all(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    centroid: DVec3,
    pixels_per_radius: usize,
) -> [(Outline, Descriptors); 6] {
    Outline::ALL.map(|o| {
        (
            o,
            measure(positions, triangles, centroid, o, pixels_per_radius),
        )
    })
}

impl Descriptors {
    /// Every field divided by the same field of `fresh` (0 where that is 0): the ratios to the
    /// cell's fresh state, e.g. Round/Round0.
    pub fn ratio_to(&self, fresh: &Descriptors) -> Descriptors {
        let r = |a: f64, b: f64| if b != 0.0 { a / b } else { 0.0 };
        Descriptors {
            area: r(self.area, fresh.area),
            perimeter: r(self.perimeter, fresh.perimeter),
            equivalent_diameter: r(self.equivalent_diameter, fresh.equivalent_diameter),
            feret: r(self.feret, fresh.feret),
            min_feret: r(self.min_feret, fresh.min_feret),
            major: r(self.major, fresh.major),
            minor: r(self.minor, fresh.minor),
            aspect_ratio: r(self.aspect_ratio, fresh.aspect_ratio),
            circularity: r(self.circularity, fresh.circularity),
            roundness: r(self.roundness, fresh.roundness),
            solidity: r(self.solidity, fresh.solidity),
            compactness: r(self.compactness, fresh.compactness),
        }
    }
}

/// The region `measure` measures; `None` for an empty or degenerate mesh.
pub fn outline_raster(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    centroid: DVec3,
    outline: Outline,
    pixels_per_radius: usize,
) -> Option<Raster> {
    match outline {
        Outline::Projection(axis) => {
            silhouette_raster(positions, triangles, axis, pixels_per_radius)
        }
        Outline::Section(axis) => {
            section_raster(positions, triangles, axis, centroid, pixels_per_radius)
        }
    }
}

/// The descriptors of a region.
pub fn describe(raster: &Raster) -> Descriptors {
    let sums = raster.sample_sums();
    if sums.n == 0 {
        return Descriptors::default();
    }
    let h = raster.frame().pixel;
    let pi = std::f64::consts::PI;
    let area = raster.area();
    let perimeter = raster.perimeter();
    let equivalent_diameter = (4.0 * area / pi).sqrt();

    let contour = raster.contour();
    let hull = convex_hull(&contour.points);
    let hull_area = polygon_area(&hull);
    let (feret, min_feret) = calipers(&hull);

    let (major, minor) = ellipse_axes(&sums, h / SS as f64, area);
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
    Descriptors {
        area,
        perimeter,
        equivalent_diameter,
        feret: feret * h,
        min_feret: min_feret * h,
        major,
        minor,
        aspect_ratio: ratio(major, minor),
        circularity: ratio(4.0 * pi * area, perimeter * perimeter),
        roundness: ratio(4.0 * area, pi * major * major),
        solidity: ratio(contour.area, hull_area),
        compactness: ratio(equivalent_diameter, major),
    }
}

/// Major and Minor (world units) of ImageJ's ellipse: the second-moment ellipse of the samples
/// (side `sample`), each with its own 1/12 sample^2, scaled to have area `area`.
fn ellipse_axes(s: &super::raster::SampleSums, sample: f64, area: f64) -> (f64, f64) {
    let n = i128::from(s.n);
    let (sx, sy) = (s.x as i128, s.y as i128);
    // central moments x n^2, exact, in doubled sample units (X = 2k + 1)
    let cxx = n * s.xx as i128 - sx * sx;
    let cyy = n * s.yy as i128 - sy * sy;
    let cxy = n * s.xy as i128 - sx * sy;
    let n2 = (n * n) as f64;
    // in sample units (/4), plus the sample's own second moment (ImageJ's 0.08333333 x bitCount)
    let own = 1.0 / 12.0;
    let u20 = cxx as f64 / n2 / 4.0 + own;
    let u02 = cyy as f64 / n2 / 4.0 + own;
    let u11 = cxy as f64 / n2 / 4.0;
    let mean = 0.5 * (u20 + u02);
    let d = (0.5 * (u20 - u02)).hypot(u11);
    let (l1, l2) = (mean + d, (mean - d).max(own * 1e-12));
    // semi-axes of the moment ellipse (x^T C^-1 x = 4), in world units
    let (a, b) = (2.0 * l1.sqrt() * sample, 2.0 * l2.sqrt() * sample);
    // ImageJ: "equalize areas"
    let scale = (area / (std::f64::consts::PI * a * b)).sqrt();
    (2.0 * a * scale, 2.0 * b * scale)
}

/// Cross product of (a - o) and (b - o): > 0 when o, a, b turn counter-clockwise.
#[inline]
fn cross(o: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
}

/// Convex hull by Andrew's monotone chain: counter-clockwise, from the lexicographically smallest
/// point, without repeated or collinear points. Fewer than 3 distinct points (or all collinear)
/// give those points' extremes (0, 1 or 2 points). Deterministic: a total order on the input
/// (`f64::total_cmp`), no hashing; NaN points are dropped.
pub fn convex_hull(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|q| !q.0.is_nan() && !q.1.is_nan())
        .collect();
    p.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * p.len());
    // the lower chain, left to right
    for &q in &p {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
            hull.pop();
        }
        hull.push(q);
    }
    // the upper chain, right to left, on top of the lower one's last point
    let floor = hull.len() + 1;
    for &q in p.iter().rev().skip(1) {
        while hull.len() >= floor && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
            hull.pop();
        }
        hull.push(q);
    }
    hull.pop(); // the first point again
    hull
}

/// Area of a simple polygon (absolute value of the shoelace sum about its first vertex).
pub fn polygon_area(poly: &[(f64, f64)]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let o = poly[0];
    let twice: f64 = (1..poly.len() - 1)
        .map(|k| cross(o, poly[k], poly[k + 1]))
        .sum();
    0.5 * twice.abs()
}

/// (Feret, MinFeret) of a convex polygon given counter-clockwise without repeated points (as
/// [`convex_hull`] returns it): the largest distance between two vertices, and the smallest
/// over the edges of the largest distance of a vertex from the edge's line (ImageJ's
/// `getFeretValues`), by rotating calipers in O(n). One point gives (0, 0), two their distance
/// and 0.
pub fn calipers(hull: &[(f64, f64)]) -> (f64, f64) {
    let d2 = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0) * (a.0 - b.0) + (a.1 - b.1) * (a.1 - b.1);
    let n = hull.len();
    match n {
        0 | 1 => return (0.0, 0.0),
        2 => return (d2(hull[0], hull[1]).sqrt(), 0.0),
        _ => {}
    }
    let mut max2 = 0.0f64;
    let mut min_width = f64::INFINITY;
    let mut j = 1;
    for i in 0..n {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        // the vertex farthest from edge a-b: the distance rises then falls around the hull
        while cross(a, b, hull[(j + 1) % n]) > cross(a, b, hull[j]) {
            j = (j + 1) % n;
        }
        max2 = max2.max(d2(a, hull[j])).max(d2(b, hull[j]));
        min_width = min_width.min(cross(a, b, hull[j]) / d2(a, b).sqrt());
    }
    (max2.sqrt(), min_width)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::measure::raster::Frame;
    use crate::model::rng::SplitMix64;

    fn points(seed: u64, n: usize) -> Vec<(f64, f64)> {
        let mut rng = SplitMix64::new(seed);
        (0..n)
            .map(|_| {
                // a lumpy cloud with some exact duplicates and collinear runs
                let x = (rng.uniform() * 20.0).round() / 2.0;
                let y = rng.uniform() * 7.0 + 0.3 * x;
                (x, y)
            })
            .collect()
    }

    /// ImageJ's getFeretValues, transcribed (no calibration: pw = ph = 1).
    fn imagej_feret(poly: &[(f64, f64)]) -> (f64, f64) {
        let n = poly.len();
        let mut diameter_sqr = 0.0;
        for i in 0..n {
            for j in i + 1..n {
                let dx = poly[i].0 - poly[j].0;
                let dy = poly[i].1 - poly[j].1;
                let dsqr = dx * dx + dy * dy;
                if dsqr > diameter_sqr {
                    diameter_sqr = dsqr;
                }
            }
        }
        let (mut x0, mut y0) = poly[n - 1];
        let mut min_feret = f64::MAX;
        for &(x, y) in poly {
            let (xprev, yprev) = (x0, y0);
            (x0, y0) = (x, y);
            let mut xnorm = y0 - yprev;
            let mut ynorm = xprev - x0;
            let f = 1.0 / (xnorm * xnorm + ynorm * ynorm).sqrt();
            xnorm *= f;
            ynorm *= f;
            let mut max_dist = 0.0;
            for &(x1, y1) in poly {
                let dist = (x1 - x0) * xnorm + (y1 - y0) * ynorm;
                if dist > max_dist {
                    max_dist = dist;
                }
            }
            if max_dist < min_feret {
                min_feret = max_dist;
            }
        }
        (diameter_sqr.sqrt(), min_feret)
    }

    #[test]
    fn hull_holds_every_point_and_calipers_match_imagej() {
        for seed in 0..20 {
            let p = points(seed, 10 + 37 * seed as usize);
            let hull = convex_hull(&p);
            assert!(hull.len() >= 3, "{seed}");
            let n = hull.len();
            for k in 0..n {
                let (a, b, c) = (hull[k], hull[(k + 1) % n], hull[(k + 2) % n]);
                assert!(
                    cross(a, b, c) > 0.0,
                    "not strictly convex ccw: seed {seed} at {k}"
                );
                assert!(p.contains(&a));
                for &q in &p {
                    assert!(cross(a, b, q) >= 0.0, "{q:?} outside edge {k}, seed {seed}");
                }
            }
            // ImageJ's O(n^2) loops over the hull give the same widths (its MinFeret computes
            // the distance with a pre-normalised normal: equal to rounding)
            // (ImageJ's "counterclockwise" is in its y-down image coordinates: clockwise here)
            let (f, w) = calipers(&hull);
            let cw: Vec<(f64, f64)> = hull.iter().rev().copied().collect();
            let (fi, wi) = imagej_feret(&cw);
            assert_eq!(f, fi, "seed {seed}");
            assert!((w - wi).abs() <= 1e-12 * wi, "seed {seed}: {w} {wi}");
            // the largest distance over all the points is a hull vertices' one
            let (fa, _) = imagej_feret(&p);
            assert_eq!(f, fa, "seed {seed}");
            // the hull does not depend on the input order
            let mut rev = p.clone();
            rev.reverse();
            assert_eq!(convex_hull(&rev), hull);
        }
    }

    #[test]
    fn hull_degenerate_inputs() {
        assert!(convex_hull(&[]).is_empty());
        assert_eq!(convex_hull(&[(1.0, 2.0), (1.0, 2.0)]), [(1.0, 2.0)]);
        let line = [(0.0, 0.0), (2.0, 2.0), (1.0, 1.0), (3.0, 3.0)];
        assert_eq!(convex_hull(&line), [(0.0, 0.0), (3.0, 3.0)]);
        assert_eq!(calipers(&convex_hull(&line)), (18f64.sqrt(), 0.0));
        let sq = [
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.5, 0.0),
            (0.5, 0.5),
        ];
        let hull = convex_hull(&sq);
        assert_eq!(hull, [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        assert_eq!(calipers(&hull), (2f64.sqrt(), 1.0));
        assert_eq!(polygon_area(&hull), 1.0);
    }

    /// ImageJ's EllipseFitter.getEllipseParam, transcribed, on a binary image (x right, y down).
    /// Its own literal for pi/2 is kept (`HALFPI = 1.5707963267949`), as are its epsilons.
    #[allow(clippy::approx_constant)]
    fn imagej_ellipse(mask: &[bool], width: usize, height: usize) -> (f64, f64) {
        let half_pi = 1.5707963267949;
        let (mut xsum, mut ysum, mut x2sum, mut y2sum, mut xysum) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut bit_count = 0usize;
        for y in 0..height {
            let (mut bitcount_of_line, mut x_sum_of_line) = (0usize, 0usize);
            for x in 0..width {
                if mask[y * width + x] {
                    bitcount_of_line += 1;
                    x_sum_of_line += x;
                    x2sum += (x * x) as f64;
                }
            }
            xsum += x_sum_of_line as f64;
            ysum += (bitcount_of_line * y) as f64;
            xysum += x_sum_of_line as f64 * y as f64;
            y2sum += (y * y) as f64 * bitcount_of_line as f64;
            bit_count += bitcount_of_line;
        }
        x2sum += 0.08333333 * bit_count as f64;
        y2sum += 0.08333333 * bit_count as f64;
        let n = bit_count as f64;
        let (x1, y1) = (xsum / n, ysum / n);
        let (x2, y2, xy) = (x2sum / n, y2sum / n, xysum / n);
        let u20 = x2 - x1 * x1;
        let u02 = y2 - y1 * y1;
        let u11 = xy - x1 * y1;
        let mut m4 = 4.0 * (u02 * u20 - u11 * u11).abs();
        if m4 < 0.000001 {
            m4 = 0.000001;
        }
        let mut a11 = u02 / m4;
        let a12 = u11 / m4;
        let mut a22 = u20 / m4;
        let mut tmp = a11 - a22;
        if tmp == 0.0 {
            tmp = 0.000001;
        }
        let mut theta = 0.5 * (2.0 * a12 / tmp).atan();
        if theta < 0.0 {
            theta += half_pi;
        }
        if a12 > 0.0 {
            theta += half_pi;
        } else if a12 == 0.0 {
            if a22 > a11 {
                theta = 0.0;
                std::mem::swap(&mut a11, &mut a22);
            } else if a11 != a22 {
                theta = half_pi;
            }
        }
        tmp = theta.sin();
        if tmp == 0.0 {
            tmp = 0.000001;
        }
        let z = a12 * theta.cos() / tmp;
        let mut major = (1.0 / (a22 + z).abs()).sqrt();
        let mut minor = (1.0 / (a11 - z).abs()).sqrt();
        let scale = (n / (std::f64::consts::PI * major * minor)).sqrt();
        major *= scale * 2.0;
        minor *= scale * 2.0;
        if major < minor {
            std::mem::swap(&mut major, &mut minor);
        }
        (major, minor)
    }

    #[test]
    fn ellipse_fitter_as_imagej() {
        let frame = Frame {
            origin: (0.0, 0.0),
            pixel: 1.0,
            nx: 40,
            ny: 30,
        };
        // a tilted ellipse, an L and a tilted thin bar: the eigenvalue form equals ImageJ's
        let ellipse: Vec<(f64, f64)> = (0..400)
            .map(|k| {
                let t = k as f64 / 400.0 * std::f64::consts::TAU;
                let (c, s) = (0.5f64.cos(), 0.5f64.sin());
                let (x, y) = (15.0 * t.cos(), 6.0 * t.sin());
                (20.0 + c * x - s * y, 15.0 + s * x + c * y)
            })
            .collect();
        let l = vec![
            (3.0, 3.0),
            (30.0, 3.0),
            (30.0, 9.0),
            (9.0, 9.0),
            (9.0, 25.0),
            (3.0, 25.0),
        ];
        let bar = vec![(5.0, 5.0), (6.0, 4.0), (35.0, 24.0), (34.0, 25.0)];
        for shape in [ellipse, l, bar] {
            let mut r = Raster::new(frame);
            r.fill_even_odd(&[shape]);
            let (w, hgt) = r.sample_dims();
            let mask: Vec<bool> = (0..hgt)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .map(|(x, y)| r.sample(x, y))
                .collect();
            let (maj, min) = imagej_ellipse(&mask, w, hgt);
            let d = describe(&r);
            // ImageJ's pixel is our sample (h/4 = 0.25); its 0.08333333 is 1/12 to 8 digits
            assert!(
                (d.major - 0.25 * maj).abs() < 1e-8 * d.major,
                "{} {}",
                d.major,
                maj
            );
            assert!(
                (d.minor - 0.25 * min).abs() < 1e-8 * d.minor,
                "{} {}",
                d.minor,
                min
            );
            assert!(
                (d.major * d.minor - 4.0 * d.area / std::f64::consts::PI).abs() < 1e-12 * d.area
            );
        }
    }
}
