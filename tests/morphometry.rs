//! Morphometry (issue 21): shapes with known answers, sections of a sphere mesh, the silhouette's
//! numbers unchanged by the shared raster, and a cross-check against scikit-image's `regionprops`.
//!
//! Tolerances, from the pixel side h (the supersample side is h/4; at `pixels_per_radius` = n a
//! shape of half-extent R has h = R/n):
//! - area: a sample row meets the region in at most `spans` intervals, and each interval's
//!   sample count is off by less than one sample, so |dA| < spans x rows x (h/4)^2 with rows =
//!   height / (h/4) + 1.
//! - Feret, MinFeret: one pixel h on smooth outlines (the contour's vertices lie on segments
//!   between two adjacent pixel centres, one on each side of the level 0.5: within half a pixel
//!   of the edge); plus, where a caliper touches a corner of interior angle theta, the corner's
//!   rounding: the coverage (a box filter of width h) falls to 0.5 about h / (2 tan(theta/2))
//!   inside the tip ([`corner`]).
//! - Major, Minor, equivalent diameter: one pixel h (the moments of a region whose edge moved by
//!   less than one sample, h/4, in every row; a dilation by d changes an axis by 2d).
//! - P: the contour's known bias on smooth curves (docs/model.md 3.1: about +0.4 %) within
//!   [-0.2 %, +1 %]; the contour cuts each corner of a polygon by less than one pixel.
//! - solidity: each area moves by at most (its perimeter) x h/2 when the contour moves by h/2.
//! - ratios: the sum of the relative tolerances of their parts.
//!
//! Each test prints the measured errors (`cargo test ... -- --nocapture`).

use cellsph::model::geometry::Mesh;
use cellsph::model::measure::morphometry::{
    Descriptors, Outline, describe, measure, measure_all, outline_raster,
};
use cellsph::model::measure::raster::{Frame, Raster, SS};
use cellsph::model::measure::section::section;
use cellsph::model::measure::silhouette::{Axis, silhouette};
use cellsph::model::measure::vertex_centroid;
use glam::DVec3;
use std::f64::consts::PI;

const PPR: usize = 200;

fn rel(got: f64, want: f64) -> f64 {
    ((got - want) / want).abs()
}

/// A region drawn from polygons by the even-odd rule, on the silhouette's grid for their box.
fn polygon_raster(loops: &[Vec<(f64, f64)>], ppr: usize) -> Raster {
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for &(u, v) in loops.iter().flatten() {
        lo = (lo.0.min(u), lo.1.min(v));
        hi = (hi.0.max(u), hi.1.max(v));
    }
    let mut r = Raster::new(Frame::fit(lo, hi, ppr).unwrap());
    r.fill_even_odd(loops);
    r
}

/// An ellipse of semi-axes a, b turned by `angle`, as an n-gon.
fn ellipse(a: f64, b: f64, angle: f64, n: usize) -> Vec<(f64, f64)> {
    let (c, s) = (angle.cos(), angle.sin());
    (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            let (x, y) = (a * t.cos(), b * t.sin());
            (c * x - s * y, s * x + c * y)
        })
        .collect()
}

/// How far inside a corner of interior angle `theta` the coverage's level 0.5 can lie: where the
/// wedge is h/2 wide, a pixel centred on the bisector is about half covered.
fn corner(h: f64, theta: f64) -> f64 {
    h / (2.0 * (theta / 2.0).tan())
}

/// Tolerance of the area: `spans` intervals per sample row over `height`.
fn area_tol(r: &Raster, height: f64, spans: f64) -> f64 {
    let hs = r.frame().pixel / SS as f64;
    spans * (height / hs + 1.0) * hs * hs
}

fn check(what: &str, got: f64, want: f64, tol: f64) {
    let err = (got - want).abs();
    eprintln!(
        "{what}: got {got:.9e} want {want:.9e} |err| {err:.3e} = {:.3} tol",
        err / tol
    );
    assert!(
        err <= tol,
        "{what}: {got} vs {want}, |err| {err:e} > tol {tol:e}"
    );
}

#[test]
fn disc() {
    // A 4096-gon: its area, widths and moments are the circle's to (2 pi/4096)^2 ~ 2e-6,
    // far inside the raster's tolerance.
    let r0 = 1.0;
    let r = polygon_raster(&[ellipse(r0, r0, 0.1, 4096)], PPR);
    let h = r.frame().pixel;
    assert!((h - r0 / PPR as f64).abs() < 1e-6 * h);
    let d = describe(&r);
    check("disc A", d.area, PI * r0 * r0, area_tol(&r, 2.0 * r0, 1.0));
    check(
        "disc P",
        d.perimeter,
        2.0 * PI * r0 * 1.004,
        2.0 * PI * r0 * 0.006,
    );
    check("disc ED", d.equivalent_diameter, 2.0 * r0, h);
    check("disc Feret", d.feret, 2.0 * r0, h);
    check("disc MinFeret", d.min_feret, 2.0 * r0, h);
    check("disc Major", d.major, 2.0 * r0, h);
    check("disc Minor", d.minor, 2.0 * r0, h);
    check("disc AR", d.aspect_ratio, 1.0, 2.0 * h / (2.0 * r0));
    check("disc Round", d.roundness, 1.0, 2.0 * h / (2.0 * r0));
    check("disc Circ", d.circularity, 1.0 / 1.004 / 1.004, 0.012);
    check(
        "disc Solidity",
        d.solidity,
        1.0,
        2.0 * (2.0 * PI * r0 * h / 2.0) / (PI * r0 * r0),
    );
    check("disc compactness", d.compactness, 1.0, 2.0 * h / (2.0 * r0));
    // Solidity never exceeds 1: the contour lies inside its own hull.
    assert!(d.solidity <= 1.0, "{d:?}");
}

#[test]
fn ellipse_of_given_axes() {
    let (a, b) = (2.0, 1.0);
    let r = polygon_raster(&[ellipse(a, b, 0.5, 4096)], PPR);
    let h = r.frame().pixel;
    let d = describe(&r);
    let height = 2.0 * (a * a * 0.5f64.sin().powi(2) + b * b * 0.5f64.cos().powi(2)).sqrt();
    check("ellipse A", d.area, PI * a * b, area_tol(&r, height, 1.0));
    let hr = ((a - b) / (a + b)).powi(2);
    let ramanujan = PI * (a + b) * (1.0 + 3.0 * hr / (10.0 + (4.0 - 3.0 * hr).sqrt()));
    check(
        "ellipse P",
        d.perimeter,
        ramanujan * 1.004,
        ramanujan * 0.006,
    );
    check("ellipse Major", d.major, 2.0 * a, h);
    check("ellipse Minor", d.minor, 2.0 * b, h);
    check(
        "ellipse AR",
        d.aspect_ratio,
        a / b,
        a / b * (h / (2.0 * a) + h / (2.0 * b)),
    );
    check(
        "ellipse Round",
        d.roundness,
        b / a,
        b / a * (h / (2.0 * a) + h / (2.0 * b)),
    );
    check("ellipse Feret", d.feret, 2.0 * a, h);
    check("ellipse MinFeret", d.min_feret, 2.0 * b, h);
    check(
        "ellipse compactness",
        d.compactness,
        (b / a).sqrt(),
        h / (2.0 * b),
    );
    check("ellipse ED", d.equivalent_diameter, 2.0 * (a * b).sqrt(), h);
    assert!(d.solidity <= 1.0 && d.solidity > 1.0 - 2.0 * ramanujan * h / 2.0 / (PI * a * b));
}

#[test]
fn square() {
    let s = 2.0;
    let turn = 20f64.to_radians();
    let r = polygon_raster(
        &[ellipse(
            s / 2f64.sqrt(),
            s / 2f64.sqrt(),
            turn + PI / 4.0,
            4,
        )],
        PPR,
    );
    let h = r.frame().pixel;
    let d = describe(&r);
    check(
        "square A",
        d.area,
        s * s,
        area_tol(&r, s * (turn.cos() + turn.sin()), 1.0),
    );
    check(
        "square Feret",
        d.feret,
        s * 2f64.sqrt(),
        h / 2.0 + 2.0 * corner(h, PI / 2.0),
    );
    check("square MinFeret", d.min_feret, s, h);
    // ImageJ's area-scaled ellipse of a square is a circle of the square's area
    // (scikit-image's unscaled axes would read 2 s / sqrt 3, 2.3 % longer)
    check("square Major", d.major, 2.0 * s / PI.sqrt(), h);
    check("square Minor", d.minor, 2.0 * s / PI.sqrt(), h);
    check("square AR", d.aspect_ratio, 1.0, 2.0 * h / s);
    check("square Round", d.roundness, 1.0, 2.0 * h / s);
    check(
        "square Solidity",
        d.solidity,
        1.0,
        2.0 * 4.0 * s * h / 2.0 / (s * s),
    );
    // P: the contour cuts each corner by less than a pixel, and reads long on inclined edges as
    // on curves (+0.47 % here)
    let (p_lo, p_hi) = (4.0 * s - 4.0 * h, 4.0 * s * 1.01);
    check(
        "square P",
        d.perimeter,
        0.5 * (p_lo + p_hi),
        0.5 * (p_hi - p_lo),
    );
    let circ = |p: f64| 4.0 * PI * s * s / (p * p);
    let (c_lo, c_hi) = (circ(p_hi) * (1.0 - 1e-3), circ(p_lo) * (1.0 + 1e-3));
    check(
        "square Circ",
        d.circularity,
        0.5 * (c_lo + c_hi),
        0.5 * (c_hi - c_lo),
    );
}

#[test]
fn star_solidity_is_the_polygon_ratio() {
    // Five points, outer radius ro, inner ri: area 5 ro ri sin 36 deg over the pentagon of the
    // tips, 5/2 ro^2 sin 72 deg: solidity = ri / (ro cos 36 deg).
    let (ro, ri) = (1.0, 0.4);
    let star: Vec<(f64, f64)> = (0..10)
        .map(|k| {
            let t = PI / 2.0 + PI * k as f64 / 5.0;
            let rad = if k % 2 == 0 { ro } else { ri };
            (rad * t.cos(), rad * t.sin())
        })
        .collect();
    let r = polygon_raster(std::slice::from_ref(&star), PPR);
    let h = r.frame().pixel;
    let d = describe(&r);
    let area = 5.0 * ro * ri * (PI / 5.0).sin();
    let hull_area = 2.5 * ro * ro * (2.0 * PI / 5.0).sin();
    let edge = (ro * ro + ri * ri - 2.0 * ro * ri * (PI / 5.0).cos()).sqrt();
    let (p_star, p_hull) = (10.0 * edge, 10.0 * ro * (PI / 5.0).sin());
    let height = ro * (1.0 + (PI / 5.0).cos());
    check("star A", d.area, area, area_tol(&r, height, 3.0));
    let tol =
        ri / (ro * (PI / 5.0).cos()) * (p_star * h / 2.0 / area + p_hull * h / 2.0 / hull_area);
    check("star Solidity", d.solidity, area / hull_area, tol);
    // the calipers touch the tips (36 degrees)
    let tips = h / 2.0 + 2.0 * corner(h, PI / 5.0);
    check(
        "star Feret",
        d.feret,
        2.0 * ro * (2.0 * PI / 5.0).sin(),
        tips,
    );
    check(
        "star MinFeret",
        d.min_feret,
        ro * (1.0 + (PI / 5.0).cos()),
        tips,
    );
    // five-fold symmetry: isotropic second moments, so Major = Minor = the equivalent diameter
    check("star Major", d.major, 2.0 * (area / PI).sqrt(), h);
    check("star Round", d.roundness, 1.0, 2.0 * h / d.major);
}

/// Vertices pushed in on the +x side: a dimple of depth `depth` x R within `cone` of the +x pole.
fn dented(m: &Mesh, depth: f64, cone: f64) -> Vec<DVec3> {
    m.vertices
        .iter()
        .map(|p| {
            let alpha = (p.x / p.length()).clamp(-1.0, 1.0).acos();
            if alpha < cone {
                *p * (1.0 - depth * (0.5 * PI * alpha / cone).cos().powi(2))
            } else {
                *p
            }
        })
        .collect()
}

#[test]
fn sphere_sections() {
    let r0 = 75e-6;
    let m = Mesh::fibonacci_sphere(2067, r0);
    let c = vertex_centroid(&m.vertices, &m.triangles);
    // The wall is a convex polyhedron inscribed in the sphere: between the ball of radius rho
    // (the nearest face plane) and r0; the cut at depth w from the centre lies in the ring of
    // radii sqrt(rho^2 - w^2) .. sqrt(r0^2 - w^2) about the centre's foot.
    let rho = m
        .triangles
        .iter()
        .map(|t| {
            let [a, b, d] = t.map(|i| m.vertices[i as usize]);
            (b - a).cross(d - a).normalize().dot(a).abs()
        })
        .fold(f64::INFINITY, f64::min);
    eprintln!("chord error: 1 - rho/R = {:.3e}", 1.0 - rho / r0);
    for axis in [Axis::X, Axis::Y, Axis::Z] {
        let s = section(&m.vertices, &m.triangles, axis, c);
        assert_eq!((s.loops.len(), s.open_chains), (1, 0), "{axis:?}");
        let w = axis.depth(c);
        let (lo, hi) = ((rho * rho - w * w).sqrt(), (r0 * r0 - w * w).sqrt());
        for p in &s.loops[0] {
            let (u0, v0) = axis.project(DVec3::ZERO);
            let d = (p.0 - u0).hypot(p.1 - v0);
            assert!(
                d >= lo * (1.0 - 1e-12) && d <= hi * (1.0 + 1e-12),
                "{axis:?} {d} {lo} {hi}"
            );
        }
        let out = Outline::Section(axis);
        let r = outline_raster(&m.vertices, &m.triangles, c, out, PPR).unwrap();
        let h = r.frame().pixel;
        let d = measure(&m.vertices, &m.triangles, c, out, PPR);
        let tol_a = area_tol(&r, 2.0 * hi, 1.0);
        eprintln!("{axis:?}: {d:?}");
        assert!(
            d.area >= PI * lo * lo - tol_a && d.area <= PI * hi * hi + tol_a,
            "{d:?}"
        );
        for (what, x) in [
            ("ED", d.equivalent_diameter),
            ("Feret", d.feret),
            ("MinFeret", d.min_feret),
            ("Major", d.major),
            ("Minor", d.minor),
        ] {
            assert!(
                x >= 2.0 * lo - h && x <= 2.0 * hi + h,
                "{axis:?} {what} {x}"
            );
        }
        assert!(d.roundness >= (2.0 * lo - h) / (2.0 * hi + h), "{d:?}");
        assert!(
            d.solidity > 1.0 - 2.0 * PI * hi * h / 2.0 * 2.0 / (PI * lo * lo),
            "{d:?}"
        );
        assert!((d.circularity - 0.992).abs() < 0.01, "{d:?}");
    }
    // The dented sphere: its cut by z = c_z shows the dimple (concave: solidity and roundness
    // fall), its cut by x = c_x misses it, and the silhouette along z bridges most of it.
    let x = dented(&m, 0.4, PI / 4.0);
    let c = vertex_centroid(&x, &m.triangles);
    let round = measure(&m.vertices, &m.triangles, c, Outline::Section(Axis::Z), PPR);
    let cut = measure(&x, &m.triangles, c, Outline::Section(Axis::Z), PPR);
    let side = measure(&x, &m.triangles, c, Outline::Section(Axis::X), PPR);
    let shadow = measure(&x, &m.triangles, c, Outline::Projection(Axis::Z), PPR);
    eprintln!("sphere section_z {round:?}\ndented section_z {cut:?}\ndented section_x {side:?}");
    eprintln!("dented projection_z {shadow:?}");
    assert!(cut.solidity < round.solidity - 0.02, "{cut:?}");
    assert!(cut.roundness < round.roundness - 0.05, "{cut:?}");
    assert!(cut.solidity < shadow.solidity - 0.01, "{cut:?} {shadow:?}");
    assert!(side.roundness > 0.99 && side.solidity > 0.99, "{side:?}");
}

/// A crumpled cell wall: the 2067-vertex Fibonacci sphere with a ripple, a flattened top,
/// stretched and off the origin.
fn crumpled(n: usize, r: f64) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let m = Mesh::fibonacci_sphere(n, r);
    let x = m
        .vertices
        .iter()
        .map(|p| {
            let u = *p / r;
            let ripple =
                1.0 + 0.08 * (7.0 * u.x).sin() * (5.0 * u.y).cos() - 0.3 * u.z.max(0.0).powi(3);
            *p * ripple * DVec3::new(1.1, 0.95, 1.0) + DVec3::new(3e-4, -1e-4, 2e-5)
        })
        .collect();
    (x, m.triangles)
}

/// `silhouette()`'s area and perimeter bits recorded before the raster was factored out of
/// silhouette.rs (commit 84a74da): the recorded runs' A and P must not move.
#[test]
fn silhouette_bits_unchanged() {
    const GOLDEN: [(&str, usize, Axis, u64, u64); 12] = [
        (
            "crumpled",
            200,
            Axis::X,
            0x3e50f0999d97c50c,
            0x3f3de603a97ce748,
        ),
        (
            "crumpled",
            200,
            Axis::Y,
            0x3e52e3a1b47b7f73,
            0x3f4014f4e215db58,
        ),
        (
            "crumpled",
            200,
            Axis::Z,
            0x3e53d3616f8ba012,
            0x3f4027da33be1e1b,
        ),
        (
            "crumpled",
            37,
            Axis::X,
            0x3e50f093ce3bd2e1,
            0x3f3de52958297a23,
        ),
        (
            "crumpled",
            37,
            Axis::Y,
            0x3e52e46440dd9001,
            0x3f400f2342c93316,
        ),
        (
            "crumpled",
            37,
            Axis::Z,
            0x3e53d40972c46568,
            0x3f4026548f40e483,
        ),
        (
            "sphere",
            200,
            Axis::X,
            0x3e52f20993e56263,
            0x3f3efc4b1456f32d,
        ),
        (
            "sphere",
            200,
            Axis::Y,
            0x3e52f22e170a1748,
            0x3f3efcebaa9f12ef,
        ),
        (
            "sphere",
            200,
            Axis::Z,
            0x3e52f23f596e485d,
            0x3f3efdf37631e8fa,
        ),
        (
            "sphere",
            37,
            Axis::X,
            0x3e52f36a3637dbeb,
            0x3f3efa0c88eb0eb2,
        ),
        (
            "sphere",
            37,
            Axis::Y,
            0x3e52f3907c3056e2,
            0x3f3eff94ac70855a,
        ),
        (
            "sphere",
            37,
            Axis::Z,
            0x3e52f3faaec53a21,
            0x3f3efe2900aa3e73,
        ),
    ];
    let (cx, ct) = crumpled(2067, 75e-6);
    let m = Mesh::fibonacci_sphere(2067, 75e-6);
    for (name, ppr, axis, area, perimeter) in GOLDEN {
        let (x, t) = if name == "crumpled" {
            (&cx, &ct)
        } else {
            (&m.vertices, &m.triangles)
        };
        let o = silhouette(x, t, axis, ppr);
        assert_eq!(
            (o.area.to_bits(), o.perimeter.to_bits()),
            (area, perimeter),
            "{name} {ppr} {axis:?}: {o:?}"
        );
        // and the projection's descriptors carry exactly those A and P
        let c = vertex_centroid(x, t);
        let d = measure(x, t, c, Outline::Projection(axis), ppr);
        assert_eq!(
            (d.area, d.perimeter),
            (o.area, o.perimeter),
            "{name} {ppr} {axis:?}"
        );
    }
}

#[test]
fn measure_is_bit_reproducible_and_names_its_outlines() {
    let (x, t) = crumpled(2067, 75e-6);
    let c = vertex_centroid(&x, &t);
    let names: Vec<&str> = Outline::ALL.iter().map(|o| o.name()).collect();
    assert_eq!(
        names,
        [
            "projection_x",
            "projection_y",
            "projection_z",
            "section_x",
            "section_y",
            "section_z"
        ]
    );
    // Reversed triangles and a reordered triangle list change no bit.
    let mut reordered: Vec<[u32; 3]> = t.iter().map(|&[a, b, d]| [d, b, a]).collect();
    reordered.reverse();
    for o in Outline::ALL {
        let d = measure(&x, &t, c, o, PPR);
        assert!(
            d.area > 0.0 && d.solidity > 0.5 && d.solidity <= 1.0,
            "{o:?} {d:?}"
        );
        let again = measure(&x, &t, c, o, PPR);
        let bits = |d: &Descriptors| serde_json::to_string(d).unwrap();
        assert_eq!(bits(&d), bits(&again), "{o:?}");
        assert_eq!(d, measure(&x, &reordered, c, o, PPR), "{o:?}");
    }
    // measure_all: the six, in Outline::ALL order
    let all = measure_all(&x, &t, c, PPR);
    for (k, (o, d)) in all.iter().enumerate() {
        assert_eq!((*o, *d), (Outline::ALL[k], measure(&x, &t, c, *o, PPR)));
    }
    // ratio_to: field by field; the fresh state over itself is all ones, a zero field reads 0
    let (d, fresh) = (all[5].1, all[3].1);
    let q = d.ratio_to(&fresh);
    assert_eq!(
        (q.area, q.feret, q.roundness),
        (
            d.area / fresh.area,
            d.feret / fresh.feret,
            d.roundness / fresh.roundness
        )
    );
    let one = serde_json::to_value(fresh.ratio_to(&fresh)).unwrap();
    assert!(
        one.as_object()
            .unwrap()
            .values()
            .all(|v| v.as_f64() == Some(1.0)),
        "{one}"
    );
    assert_eq!(d.ratio_to(&Descriptors::default()), Descriptors::default());
    // An empty mesh, and a plane that misses the wall, measure zero.
    assert_eq!(
        measure(&x, &[], c, Outline::Section(Axis::Z), PPR),
        Descriptors::default()
    );
    let far = c + DVec3::new(0.0, 0.0, 1.0);
    assert_eq!(
        measure(&x, &t, far, Outline::Section(Axis::Z), PPR),
        Descriptors::default()
    );
}

/// The interpreter for the scikit-image cross-check: $CELLSPH_PYTHON, else .ci/venv/bin/python.
fn python() -> std::path::PathBuf {
    std::env::var_os("CELLSPH_PYTHON").map_or_else(
        || std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(".ci/venv/bin/python"),
        std::path::PathBuf::from,
    )
}

/// Skip (pass) when the interpreter or scikit-image is missing, unless CELLSPH_REQUIRE_PYTHON=1.
fn skip(why: &str) {
    if std::env::var("CELLSPH_REQUIRE_PYTHON").as_deref() == Ok("1") {
        panic!("CELLSPH_REQUIRE_PYTHON=1 and {why}");
    }
    eprintln!("regionprops cross-check skipped: {why}");
}

#[test]
fn regionprops_cross_check() {
    let ppr = 50;
    let m = Mesh::fibonacci_sphere(2067, 75e-6);
    let x = dented(&m, 0.4, PI / 4.0);
    let c = vertex_centroid(&x, &m.triangles);
    let star: Vec<(f64, f64)> = (0..10)
        .map(|k| {
            let t = PI * k as f64 / 5.0 + 0.3;
            let rad = if k % 2 == 0 { 1.0 } else { 0.4 };
            (rad * t.cos(), rad * t.sin())
        })
        .collect();
    let shapes: Vec<(&str, Raster)> = vec![
        ("disc", polygon_raster(&[ellipse(1.0, 1.0, 0.0, 4096)], ppr)),
        (
            "ellipse",
            polygon_raster(&[ellipse(2.0, 1.0, 0.5, 4096)], ppr),
        ),
        ("square", polygon_raster(&[ellipse(1.0, 1.0, 0.3, 4)], ppr)),
        ("star", polygon_raster(&[star], ppr)),
        (
            "dented_section_z",
            outline_raster(&x, &m.triangles, c, Outline::Section(Axis::Z), ppr).unwrap(),
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    let mut manifest = Vec::new();
    for (name, r) in &shapes {
        let (cols, rows) = r.sample_dims();
        let bytes: Vec<u8> = (0..rows)
            .flat_map(|k| (0..cols).map(move |i| (i, k)))
            .map(|(i, k)| u8::from(r.sample(i, k)))
            .collect();
        std::fs::write(dir.path().join(format!("{name}.u8")), bytes).unwrap();
        manifest.push(serde_json::json!({
            "name": name, "file": format!("{name}.u8"), "rows": rows, "cols": cols,
            "supersample": SS,
        }));
    }
    let manifest_path = dir.path().join("shapes.json");
    std::fs::write(
        &manifest_path,
        serde_json::json!({ "shapes": manifest }).to_string(),
    )
    .unwrap();
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/regionprops_check.py");
    let py = python();
    let out = match std::process::Command::new(&py)
        .arg(&script)
        .arg(&manifest_path)
        .output()
    {
        Ok(out) => out,
        Err(e) => return skip(&format!("cannot run {}: {e}", py.display())),
    };
    if out.status.code() == Some(3) {
        return skip(&format!(
            "{}: {}",
            py.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    eprintln!("scikit-image {} numpy {}", got["skimage"], got["numpy"]);
    for (name, r) in &shapes {
        let sk = &got["shapes"][name];
        let f = |k: &str| sk[k].as_f64().unwrap_or_else(|| panic!("{name} {k}: {sk}"));
        let d = describe(r);
        let h = r.frame().pixel;
        let hs = h / SS as f64;
        eprintln!("{name}: ours {d:?}\n  skimage {sk}");
        // area: the same samples counted
        assert!(rel(d.area, f("area") * hs * hs) < 1e-12, "{name} area");
        // P: scikit-image's marching squares (find_contours) on the same coverage. Ours splits a
        // saddle cell by its centre's mean; find_contours splits every saddle one way ("low": as
        // if the centre were outside) or the other ("high"). So ours equals "low" but for the
        // saddles whose centre is inside, and "high" but for the others; a saddle's two
        // splittings differ by less than 2 sqrt 2 pixels (two corner cuts, each under sqrt 2).
        // 1e-7 P: find_contours runs at level 0.5 - 1e-9 (the script's doc).
        let saddle = 2.0 * 2f64.sqrt() * h;
        let (s_in, s_out) = (f("saddles_inside"), f("saddles_outside"));
        eprintln!("  {name}: saddle cells {s_in} with the centre inside, {s_out} outside");
        let low = f("contour_length_low") * h;
        let high = f("contour_length_high") * h;
        check(
            &format!("{name} P vs find_contours low"),
            d.perimeter,
            low,
            s_in * saddle + 1e-7 * d.perimeter,
        );
        check(
            &format!("{name} P vs find_contours high"),
            d.perimeter,
            high,
            s_out * saddle + 1e-7 * d.perimeter,
        );
        // regionprops' perimeter (a weighted count of the mask's 4-connected border pixels) and
        // perimeter_crofton are other estimators: within 10 % and 3 %
        check(
            &format!("{name} P vs regionprops"),
            d.perimeter,
            f("perimeter") * hs,
            0.10 * d.perimeter,
        );
        check(
            &format!("{name} P vs Crofton"),
            d.perimeter,
            f("perimeter_crofton") * hs,
            0.03 * d.perimeter,
        );
        // Major, Minor: ImageJ's from scikit-image's eigenvalues (+ 1/12, scaled to the area)
        let (l1, l2) = (
            sk["eigvals"][0].as_f64().unwrap() + 1.0 / 12.0,
            sk["eigvals"][1].as_f64().unwrap() + 1.0 / 12.0,
        );
        let ed = 2.0 * (f("area") / PI).sqrt() * hs;
        check(
            &format!("{name} Major (ImageJ from skimage)"),
            d.major,
            ed * (l1 / l2).powf(0.25),
            1e-9 * d.major,
        );
        check(
            &format!("{name} Minor (ImageJ from skimage)"),
            d.minor,
            ed * (l2 / l1).powf(0.25),
            1e-9 * d.minor,
        );
        // scikit-image's own axes: unscaled, without the 1/12; off by the ellipse's area ratio
        let ratio = f("axis_major_length") * f("axis_minor_length") * hs * hs / (d.major * d.minor);
        eprintln!("  {name}: skimage axes' area / ours = {ratio:.6}");
        // Feret: scikit-image's from the contour of the convex-hull image of the samples (a
        // resolution of h/4), ours from the pixel coverage's: within h on a smooth outline, plus
        // the rounding of the two tips the caliper touches (the square's 90 degree corners, the
        // star's 36 degree points), which the coverage cuts and the sample mask does not
        let tip = match *name {
            "square" => PI / 2.0,
            "star" => PI / 5.0,
            _ => PI, // smooth: corner(h, pi) = 0
        };
        check(
            &format!("{name} Feret"),
            d.feret,
            f("feret_diameter_max") * hs,
            h + 2.0 * corner(h, tip),
        );
        // solidity: scikit-image's pixel count of the convex-hull image; each area within P h/2
        let tol = d.solidity * 2.0 * d.perimeter * h / 2.0 / d.area;
        check(&format!("{name} Solidity"), d.solidity, f("solidity"), tol);
    }
    // the documented difference: for the square scikit-image's axes read 2 s/sqrt 3 against
    // ImageJ's 2 s/sqrt pi
    let sq = &got["shapes"]["square"];
    let (_, r) = &shapes[2];
    let d = describe(r);
    let hs = r.frame().pixel / SS as f64;
    check(
        "square skimage Major / ours",
        sq["axis_major_length"].as_f64().unwrap() * hs / d.major,
        (PI / 3.0).sqrt(),
        2e-3,
    );
}

/// Timing of `measure` for the 2067-vertex wall at 200 pixels per radius (it runs 6 times per
/// cell per state): `cargo test --release --test integration measure_timing -- --ignored --nocapture`.
#[test]
#[ignore]
fn measure_timing() {
    let (x, t) = crumpled(2067, 75e-6);
    let c = vertex_centroid(&x, &t);
    for o in Outline::ALL {
        let mut times = Vec::new();
        for _ in 0..7 {
            let start = std::time::Instant::now();
            std::hint::black_box(measure(&x, &t, c, o, PPR));
            times.push(start.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        let s = std::time::Instant::now();
        std::hint::black_box(silhouette(&x, &t, Axis::Z, PPR));
        eprintln!(
            "{}: median {:.2} ms (min {:.2}); silhouette() alone {:.2} ms",
            o.name(),
            times[3] * 1e3,
            times[0] * 1e3,
            s.elapsed().as_secs_f64() * 1e3
        );
    }
}
