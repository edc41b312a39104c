//! The two views of a frame, orthographic: the particles in a slab through the wall's centroid
//! (the seed paper's sectioned side views, Figs. 9 and 12) and the wall seen from outside,
//! flat-shaded. A picture is square, centred on the centroid of the frame's wall particles.

use super::raster::{GREY, Image, Rgb, WHITE};
use crate::record::frames::{Frame, Walls};
use glam::DVec3;

pub const WALL: Rgb = [34, 139, 34];
pub const FLUID: Rgb = [30, 100, 220];
/// The outside view's wall where the light falls square on it.
const WALL_LIT: Rgb = [90, 200, 90];
/// The share of the outside view's light that reaches faces turned away from the lamp.
const AMBIENT: f64 = 0.25;
/// Steps of the lamp's light: enough for a smooth sphere, few enough for a palette PNG.
const SHADES: f64 = 32.0;

/// A viewing direction: screen right, screen up, and toward the viewer (right x up = toward,
/// so no view is a mirror image).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub right: DVec3,
    pub up: DVec3,
    pub toward: DVec3,
    pub name: &'static str,
}

impl View {
    /// A side view, the view of a single cell.
    pub const ALONG_Y: View = View {
        right: DVec3::X,
        up: DVec3::Z,
        toward: DVec3::NEG_Y,
        name: "looking along +y (x right, z up)",
    };
    pub const ALONG_X: View = View {
        right: DVec3::Y,
        up: DVec3::Z,
        toward: DVec3::X,
        name: "looking along -x (y right, z up)",
    };
    pub const ALONG_Z: View = View {
        right: DVec3::X,
        up: DVec3::Y,
        toward: DVec3::Z,
        name: "looking along -z (x right, y up)",
    };

    /// The view along the axis in which the cell centres spread least, so that one slab cuts
    /// every cell of a planar aggregate; ties (one cell, a pair) go to the side view.
    pub fn for_centres(centres: &[DVec3]) -> View {
        let spread = |k: usize| {
            let v = centres.iter().map(|c| c[k]);
            v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
        };
        let s = [spread(0), spread(1), spread(2)].map(|s| if s.is_finite() { s } else { 0.0 });
        let least = s.iter().copied().fold(f64::INFINITY, f64::min);
        let tol = 1e-9 * s.iter().copied().fold(0.0, f64::max);
        [(1, View::ALONG_Y), (0, View::ALONG_X), (2, View::ALONG_Z)]
            .into_iter()
            .find(|&(k, _)| s[k] <= least + tol)
            .map_or(View::ALONG_Y, |(_, v)| v)
    }
}

/// How a run's frames are drawn: the view, the section's slab and the particles' disc sizes,
/// all from the run's fresh geometry so every state of a run is drawn alike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    pub view: View,
    /// Half the thickness of the section's slab [m].
    pub slab_half_m: f64,
    /// Radii of a wall and a fluid particle's disc [m]: half their mean spacings.
    pub wall_r_m: f64,
    pub fluid_r_m: f64,
}

impl Style {
    /// The style of a run on `walls` whose first frame is `first`.
    pub fn of_run(walls: &Walls, first: &Frame, view: View) -> Style {
        let r = walls.cell_radius_m;
        let pi = std::f64::consts::PI;
        // the mean spacing of n points on the fresh sphere, and of the fluid in its ball
        let wall = (4.0 * pi * r * r / walls.n_wall as f64).sqrt();
        let per_cell = first.n_fluid() as f64 / walls.n_cells.max(1) as f64;
        let fluid = if per_cell >= 1.0 {
            (4.0 / 3.0 * pi * r.powi(3) / per_cell).cbrt()
        } else {
            wall
        };
        Style {
            view,
            // 1.5 wall spacings thick: thinner, the slab misses some of the cut wall's particles
            // (they are a spacing apart) and the ring has gaps; much thicker, the wall's curve
            // away from the cut and the fluid behind it blur the outline
            slab_half_m: 0.75 * wall,
            wall_r_m: 0.5 * wall,
            fluid_r_m: 0.5 * fluid,
        }
    }
}

/// Where a picture looks and at what scale: square, `size` pixels a side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub centre: DVec3,
    pub m_per_px: f64,
    pub size: usize,
}

impl Camera {
    /// Pixel x, pixel y and depth (larger is nearer the viewer) of point `x`.
    fn project(&self, view: &View, x: DVec3) -> [f64; 3] {
        let d = x - self.centre;
        let half = 0.5 * self.size as f64;
        [
            half + d.dot(view.right) / self.m_per_px,
            half - d.dot(view.up) / self.m_per_px,
            d.dot(view.toward),
        ]
    }
}

fn point(x: [f64; 3]) -> Option<DVec3> {
    let p = DVec3::from_array(x);
    p.is_finite().then_some(p)
}

/// The centroid of the frame's wall particles (the origin if it has none).
pub fn wall_centroid(f: &Frame) -> DVec3 {
    let pts: Vec<DVec3> = f.x[..f.n_wall].iter().filter_map(|&x| point(x)).collect();
    if pts.is_empty() {
        return DVec3::ZERO;
    }
    pts.iter().copied().sum::<DVec3>() / pts.len() as f64
}

/// How far the frame's walls reach from `centre` across the screen of `view`, in either
/// direction, with a wall particle's disc [m]: the half-width a picture needs.
pub fn half_extent(f: &Frame, style: &Style, centre: DVec3) -> f64 {
    let v = &style.view;
    f.x[..f.n_wall]
        .iter()
        .filter_map(|&x| point(x))
        .map(|p| {
            let d = p - centre;
            d.dot(v.right).abs().max(d.dot(v.up).abs())
        })
        .fold(0.0, f64::max)
        + style.wall_r_m
}

/// The section: every particle within the slab (normal to the view, through the camera's
/// centre) as a disc of its spacing, the fluid first and the wall over it, each from the far
/// side of the slab to the near one.
pub fn section(f: &Frame, style: &Style, cam: &Camera) -> Image {
    let mut img = Image::new(cam.size, cam.size, WHITE);
    let mut drawn: Vec<(bool, f64, usize, [f64; 3])> =
        f.x.iter()
            .enumerate()
            .filter_map(|(k, &x)| {
                let p = cam.project(&style.view, point(x)?);
                (p[2].abs() <= style.slab_half_m).then_some((k < f.n_wall, p[2], k, p))
            })
            .collect();
    drawn.sort_by(|a, b| {
        (a.0, a.1, a.2)
            .partial_cmp(&(b.0, b.1, b.2))
            .expect("finite")
    });
    for (wall, _, _, p) in drawn {
        let (r, c) = if wall {
            (style.wall_r_m, WALL)
        } else {
            (style.fluid_r_m, FLUID)
        };
        img.disc(p[0], p[1], r / cam.m_per_px, c);
    }
    img
}

/// The outside view: the walls' triangles nearest the viewer, each one green shaded by the
/// cosine of its normal to a lamp above and to the left of the viewer (Lambert, flat).
pub fn outside(f: &Frame, triangles: &[[u32; 3]], style: &Style, cam: &Camera) -> Image {
    let v = &style.view;
    let lamp = (v.toward + 0.6 * v.up - 0.5 * v.right).normalize();
    let mut img = Image::new(cam.size, cam.size, WHITE);
    let mut depth = vec![f64::NEG_INFINITY; cam.size * cam.size];
    for t in triangles {
        let Some(corners) = t
            .iter()
            .map(|&i| f.x.get(i as usize).and_then(|&x| point(x)))
            .collect::<Option<Vec<DVec3>>>()
        else {
            continue;
        };
        let n = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
        if n.length() == 0.0 {
            continue;
        }
        let lambert = (n.normalize().dot(lamp).max(0.0) * SHADES).round() / SHADES;
        let light = AMBIENT + (1.0 - AMBIENT) * lambert;
        let c = WALL_LIT.map(|k| (k as f64 * light).round() as u8);
        let p = [0, 1, 2].map(|k| cam.project(v, corners[k]));
        img.triangle(&mut depth, p, c);
    }
    img
}

/// A thin grey frame around the image's edge.
pub fn border(img: &mut Image) {
    let (w, h) = (img.width as i64, img.height as i64);
    img.rect(0, 0, w, 1, GREY);
    img.rect(0, h - 1, w, 1, GREY);
    img.rect(0, 0, 1, h, GREY);
    img.rect(w - 1, 0, 1, h, GREY);
}
