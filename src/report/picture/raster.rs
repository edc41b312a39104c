//! A small deterministic RGB raster: filled rectangles and discs, triangles through a depth
//! buffer, text in the embedded font, and a PNG encoder. Everything is integer
//! pixels or f64 arithmetic in a fixed order, so the same drawing gives the same bytes.
//!
//! The PNG is written here (signature, IHDR, one zlib IDAT, IEND), deflated by miniz_oxide: pure
//! Rust with no choice of code path by CPU, so the bytes do not depend on the machine (flate2's
//! zlib-rs backend picks SIMD paths at run time), and already built for the Parquet stack with
//! these features. The `png` crate would add crc32fast's and simd-adler32's default features,
//! and the new feature sets rebuild flate2 and all of polars above it (a 25-minute build here).

use super::font;

pub type Rgb = [u8; 3];

pub const WHITE: Rgb = [255, 255, 255];
pub const BLACK: Rgb = [0, 0, 0];
pub const GREY: Rgb = [160, 160, 160];

#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    /// Row after row, top row first.
    pub px: Vec<Rgb>,
}

impl Image {
    pub fn new(width: usize, height: usize, background: Rgb) -> Image {
        Image {
            width,
            height,
            px: vec![background; width * height],
        }
    }

    pub fn get(&self, x: usize, y: usize) -> Rgb {
        self.px[y * self.width + x]
    }

    /// Sets pixel (x, y) if it is in the image.
    pub fn put(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.px[y as usize * self.width + x as usize] = c;
        }
    }

    pub fn rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: Rgb) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.put(xx, yy, c);
            }
        }
    }

    /// The pixels whose centres lie within `r` of (cx, cy) (pixel (i, j) covers [i, i+1) x
    /// [j, j+1)); a disc smaller than a pixel still marks the pixel its centre is in.
    pub fn disc(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        let (x0, x1) = ((cx - r).floor() as i64, (cx + r).ceil() as i64);
        let (y0, y1) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if dx * dx + dy * dy <= r * r {
                    self.put(x, y, c);
                }
            }
        }
        self.put(cx.floor() as i64, cy.floor() as i64, c);
    }

    /// Fills triangle `p` (pixel x, pixel y, depth; larger depth is nearer) where it is nearer
    /// than `depth` holds, either winding; `depth` has one value per pixel.
    pub fn triangle(&mut self, depth: &mut [f64], p: [[f64; 3]; 3], c: Rgb) {
        let edge = |a: [f64; 3], b: [f64; 3], x: f64, y: f64| {
            (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])
        };
        let area = edge(p[0], p[1], p[2][0], p[2][1]);
        if area == 0.0 || !area.is_finite() {
            return;
        }
        let lo = |k: usize| p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min);
        let hi = |k: usize| p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max);
        let x0 = (lo(0).floor() as i64).max(0);
        let y0 = (lo(1).floor() as i64).max(0);
        let x1 = (hi(0).ceil() as i64).min(self.width as i64 - 1);
        let y1 = (hi(1).ceil() as i64).min(self.height as i64 - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
                // barycentric weights, each of area's sign inside (shared edges drawn twice:
                // the depth test keeps the first of equal depths)
                let w = [
                    edge(p[1], p[2], fx, fy) / area,
                    edge(p[2], p[0], fx, fy) / area,
                    edge(p[0], p[1], fx, fy) / area,
                ];
                if w.iter().any(|&w| w < 0.0) {
                    continue;
                }
                let z = w[0] * p[0][2] + w[1] * p[1][2] + w[2] * p[2][2];
                let k = y as usize * self.width + x as usize;
                if z > depth[k] {
                    depth[k] = z;
                    self.px[k] = c;
                }
            }
        }
    }

    /// Copies `src` with its top-left corner at (x, y).
    pub fn blit(&mut self, src: &Image, x: i64, y: i64) {
        for j in 0..src.height {
            for i in 0..src.width {
                self.put(x + i as i64, y + j as i64, src.get(i, j));
            }
        }
    }

    /// Draws `text` with its top-left corner at (x, y); returns its width.
    pub fn text(&mut self, x: i64, y: i64, text: &str, c: Rgb) -> usize {
        for (n, ch) in text.chars().enumerate() {
            let gx = x + (n * font::ADVANCE) as i64;
            for (col, bits) in font::glyph(ch).iter().enumerate() {
                for row in 0..font::HEIGHT {
                    if bits >> row & 1 == 1 {
                        self.put(gx + col as i64, y + row as i64, c);
                    }
                }
            }
        }
        font::width(text)
    }

    /// The image as a PNG file: 8-bit, indexed on a palette of its colours (in colour order)
    /// when it has at most 256 of them (a third of the bytes to deflate), RGB otherwise; no
    /// interlace, every row unfiltered, one IDAT at zlib's best compression.
    pub fn png(&self) -> Vec<u8> {
        let mut palette = self.px.clone();
        palette.sort_unstable();
        palette.dedup();
        let indexed = palette.len() <= 256;
        let mut raw = Vec::with_capacity(self.height * (1 + 3 * self.width));
        for row in self.px.chunks(self.width.max(1)) {
            raw.push(0);
            if indexed {
                raw.extend(
                    row.iter()
                        .map(|c| palette.binary_search(c).expect("a colour of the image") as u8),
                );
            } else {
                raw.extend(row.iter().flatten());
            }
        }
        let mut ihdr = Vec::with_capacity(13);
        ihdr.extend((self.width as u32).to_be_bytes());
        ihdr.extend((self.height as u32).to_be_bytes());
        // bit depth 8, colour type 3 (indexed) or 2 (RGB), deflate, filtering by row, no
        // interlace
        ihdr.extend([8, if indexed { 3 } else { 2 }, 0, 0, 0]);
        let mut chunks: Vec<(&[u8; 4], Vec<u8>)> = vec![(b"IHDR", ihdr)];
        if indexed {
            chunks.push((b"PLTE", palette.concat()));
        }
        chunks.push((b"IDAT", miniz_oxide::deflate::compress_to_vec_zlib(&raw, 9)));
        chunks.push((b"IEND", Vec::new()));
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        for (kind, data) in chunks {
            out.extend((data.len() as u32).to_be_bytes());
            out.extend(kind);
            out.extend(&data);
            out.extend(crc32(&[kind.as_slice(), &data]).to_be_bytes());
        }
        out
    }
}

/// The CRC-32 (IEEE, reflected, as PNG and zlib's crc32) of the parts, one after the other.
pub fn crc32(parts: &[&[u8]]) -> u32 {
    let mut crc = !0u32;
    for &b in parts.iter().flat_map(|p| p.iter()) {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                0xEDB8_8320 ^ (crc >> 1)
            } else {
                crc >> 1
            };
        }
    }
    !crc
}
