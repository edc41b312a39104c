use super::raster::{Image, WHITE, crc32};
use super::views::{self, Camera, FLUID, Style, View, WALL};
use super::*;
use crate::model::geometry::{Mesh, fluid_shells};
use crate::scene::Scene;
use glam::DVec3;

const R: f64 = 75e-6;
/// The sphere's radius in pixels in these tests.
const R_PX: f64 = 100.0;

/// One cell: `n_wall` wall particles on the sphere of radius R, `n_fluid` inside, every point's
/// coordinates scaled by `scale` (a flattened cell: z by less than 1).
fn cell(n_wall: usize, n_fluid: usize, scale: DVec3) -> (Frame, Walls) {
    let walls = Walls {
        n_wall,
        n_cells: 1,
        cell_radius_m: R,
    };
    let wall = Mesh::fibonacci_sphere(n_wall, R).vertices;
    let fluid = fluid_shells(n_fluid, 0.85 * R, 1);
    let x: Vec<[f64; 3]> = wall
        .iter()
        .chain(&fluid)
        .map(|p| (*p * scale).to_array())
        .collect();
    let frame = Frame {
        index: 0,
        t_s: 0.0,
        n_wall,
        cell: vec![0; x.len()],
        x,
        columns: Vec::new(),
    };
    (frame, walls)
}

fn camera(f: &Frame) -> Camera {
    Camera {
        centre: views::wall_centroid(f),
        m_per_px: R / R_PX,
        size: SIZE,
    }
}

/// (distance from the picture's centre in pixels, angle from screen right, counter-clockwise)
/// of every pixel of colour `c`.
fn pixels_of(img: &Image, c: [u8; 3]) -> Vec<(f64, f64)> {
    let half = 0.5 * img.width as f64;
    let mut v = Vec::new();
    for y in 0..img.height {
        for x in 0..img.width {
            if img.get(x, y) == c {
                let (dx, dy) = (x as f64 + 0.5 - half, half - (y as f64 + 0.5));
                v.push(((dx * dx + dy * dy).sqrt(), dy.atan2(dx).to_degrees()));
            }
        }
    }
    v
}

#[test]
fn a_spheres_section_is_a_green_ring_of_its_radius_around_blue() {
    let (f, walls) = cell(400, 300, DVec3::ONE);
    let style = Style::of_run(&walls, &f, View::ALONG_Y);
    let img = views::section(&f, &style, &camera(&f));
    let disc = style.wall_r_m / (R / R_PX);
    let green = pixels_of(&img, WALL);
    assert!(green.len() > 500, "{} green pixels", green.len());
    for &(d, a) in &green {
        assert!(
            (d - R_PX).abs() <= disc + 1.5,
            "green at {d:.1} px, {a:.0} deg"
        );
    }
    // a closed ring: every 10 degrees of it has wall
    for bin in 0..36 {
        let lo = -180.0 + 10.0 * bin as f64;
        assert!(
            green.iter().any(|&(_, a)| a >= lo && a < lo + 10.0),
            "no wall between {lo} and {} deg",
            lo + 10.0
        );
    }
    let blue = pixels_of(&img, FLUID);
    assert!(blue.len() > 500, "{} blue pixels", blue.len());
    for &(d, _) in &blue {
        assert!(d < R_PX, "fluid at {d:.1} px, outside the wall");
    }
}

#[test]
fn a_flattened_cells_section_has_its_outline() {
    let (f, walls) = cell(400, 300, DVec3::new(1.0, 1.0, 0.6));
    let style = Style::of_run(&walls, &f, View::ALONG_Y);
    let img = views::section(&f, &style, &camera(&f));
    let disc = style.wall_r_m / (R / R_PX);
    let green = pixels_of(&img, WALL);
    let near = |angle: f64| -> Vec<f64> {
        green
            .iter()
            .filter(|&&(_, a)| (a - angle).abs() < 5.0)
            .map(|&(d, _)| d)
            .collect()
    };
    // z is up: the top and bottom of the ring come in to 0.6 R, its sides stay at R
    for angle in [90.0, -90.0] {
        let d = near(angle);
        assert!(!d.is_empty(), "no wall at {angle} deg");
        assert!(
            d.iter().all(|&d| (d - 0.6 * R_PX).abs() <= disc + 1.5),
            "{angle} deg: {d:?}"
        );
    }
    for angle in [0.0, 180.0, -180.0] {
        assert!(
            near(angle).iter().all(|&d| (d - R_PX).abs() <= disc + 1.5),
            "{angle} deg"
        );
    }
    let (round, _) = cell(400, 300, DVec3::ONE);
    assert_ne!(img, views::section(&round, &style, &camera(&round)));
}

#[test]
fn a_spheres_outside_view_covers_its_disc_and_is_shaded() {
    let (f, walls) = cell(400, 0, DVec3::ONE);
    let style = Style::of_run(&walls, &f, View::ALONG_Y);
    let img = views::outside(&f, &walls.triangles(), &style, &camera(&f));
    let half = 0.5 * SIZE as f64;
    let mut colours = std::collections::BTreeSet::new();
    for y in 0..SIZE {
        for x in 0..SIZE {
            let (dx, dy) = (x as f64 + 0.5 - half, half - (y as f64 + 0.5));
            let d = (dx * dx + dy * dy).sqrt();
            let c = img.get(x, y);
            if d < R_PX - 2.0 {
                assert_ne!(c, WHITE, "a hole at ({x}, {y}), {d:.1} px from the centre");
                colours.insert(c);
            } else if d > R_PX + 0.5 {
                assert_eq!(c, WHITE, "wall at ({x}, {y}), {d:.1} px from the centre");
            }
        }
    }
    // flat shading: the facets in many shades, the lamp's side (upper left) brighter
    assert!(colours.len() > 15, "{} colours", colours.len());
    let at = |dx: f64, dy: f64| img.get((half + dx) as usize, (half - dy) as usize)[1];
    assert!(at(-40.0, 40.0) > at(40.0, -40.0));
}

#[test]
fn the_view_looks_along_the_axis_the_cells_spread_least() {
    let view = |s: Scene| View::for_centres(&s.centres(158e-6));
    assert_eq!(view(Scene::Single), View::ALONG_Y);
    assert_eq!(view(Scene::Pair), View::ALONG_Y);
    assert_eq!(view(Scene::Quad), View::ALONG_Z);
    let column = [
        DVec3::ZERO,
        DVec3::new(0.0, 1.0, 1.0),
        DVec3::new(0.0, 2.0, 0.0),
    ];
    assert_eq!(View::for_centres(&column), View::ALONG_X);
    for v in [View::ALONG_X, View::ALONG_Y, View::ALONG_Z] {
        assert_eq!(v.right.cross(v.up), v.toward, "{} is mirrored", v.name);
    }
}

/// The pixels of a PNG this module wrote, read back by the book (PNG 1.2): the signature, the
/// chunks and their CRCs, IHDR's size and format (8-bit RGB, or 8-bit indexed with a PLTE),
/// the inflated rows and their filter bytes.
fn decode(png: &[u8]) -> Image {
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let (mut at, mut size, mut idat, mut palette) = (8, None, Vec::new(), None);
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    loop {
        let len = be(&png[at..]) as usize;
        let (kind, data) = (&png[at + 4..at + 8], &png[at + 8..at + 8 + len]);
        assert_eq!(crc32(&[kind, data]), be(&png[at + 8 + len..]), "{kind:?}");
        at += 12 + len;
        match kind {
            b"IHDR" => {
                assert!(
                    [[8, 2, 0, 0, 0], [8, 3, 0, 0, 0]].contains(&data[8..].try_into().unwrap())
                );
                size = Some((be(data) as usize, be(&data[4..]) as usize, data[9] == 3));
            }
            b"PLTE" => {
                assert!(data.len() % 3 == 0 && data.len() <= 3 * 256);
                palette = Some(
                    data.chunks(3)
                        .map(|c| [c[0], c[1], c[2]])
                        .collect::<Vec<_>>(),
                );
            }
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => break,
            other => panic!("chunk {other:?}"),
        }
    }
    assert_eq!(at, png.len(), "bytes after IEND");
    let (w, h, indexed) = size.expect("an IHDR");
    assert_eq!(indexed, palette.is_some(), "a PLTE if and only if indexed");
    let bytes = if indexed { 1 } else { 3 };
    let raw = miniz_oxide::inflate::decompress_to_vec_zlib(&idat).expect("zlib");
    assert_eq!(raw.len(), h * (1 + bytes * w));
    let mut img = Image::new(w, h, WHITE);
    for (y, row) in raw.chunks(1 + bytes * w).enumerate() {
        assert_eq!(row[0], 0, "row {y} filtered");
        for x in 0..w {
            let p = &row[1 + bytes * x..];
            img.px[y * w + x] = match &palette {
                Some(pal) => pal[p[0] as usize],
                None => [p[0], p[1], p[2]],
            };
        }
    }
    img
}

#[test]
fn pngs_decode_to_their_pixels_and_the_same_frame_gives_the_same_bytes() {
    // the CRC-32 check value of the standard (and of zlib.crc32)
    assert_eq!(crc32(&[b"1234", b"56789"]), 0xCBF4_3926);
    let (f, walls) = cell(300, 200, DVec3::new(1.0, 0.9, 0.8));
    let style = Style::of_run(&walls, &f, View::ALONG_Y);
    let render = || {
        let cam = camera(&f);
        let mut img = Image::new(2 * SIZE, SIZE + 9, WHITE);
        img.blit(&views::section(&f, &style, &cam), 0, 0);
        img.blit(
            &views::outside(&f, &walls.triangles(), &style, &cam),
            SIZE as i64,
            0,
        );
        img.text(1, SIZE as i64 + 1, "X/X0 = 0.70 ~{}", raster::BLACK);
        img
    };
    let (a, b) = (render(), render());
    assert_eq!(a.png(), b.png());
    let back = decode(&a.png());
    assert_eq!((back.width, back.height), (2 * SIZE, SIZE + 9));
    assert_eq!(back, a);
    assert_eq!(a.png()[25], 3, "a few colours: indexed");
    // over 256 colours: RGB
    let mut ramp = Image::new(40, 30, WHITE);
    for (k, p) in ramp.px.iter_mut().enumerate() {
        *p = [(k % 256) as u8, (k / 256) as u8 * 50, 7];
    }
    assert_eq!(decode(&ramp.png()), ramp);
    assert_eq!(ramp.png()[25], 2);
}

#[test]
fn variant_folders_are_distinct_file_names() {
    let mut taken = Vec::new();
    for v in [
        "no-wc fluid-tension=clamp",
        "no-wc fluid-tension-clamp",
        "All runs",
    ] {
        let s = unique_slug(v, &taken);
        taken.push(s);
    }
    assert_eq!(
        taken,
        [
            "no-wc_fluid-tension-clamp",
            "no-wc_fluid-tension-clamp-2",
            "all_runs"
        ]
    );
}
