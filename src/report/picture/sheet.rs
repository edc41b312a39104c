//! How the pictures are laid out: a frame's picture (its two views side by side, labelled, with
//! a scale bar) and the contact sheet (a row per variant, a column per state or frame).

use super::raster::{BLACK, Image, WHITE};
use super::{Column, Drawn, SIZE, Shot, font, views};
use std::collections::BTreeMap;

const GAP: usize = 6;
/// Two lines of text above a picture (or the sheet), one below.
const TITLE: usize = 2 * font::LINE + 4;
const CAPTION: usize = font::LINE + 4;

/// One frame's picture: the run's label and the frame's caption above, the section and the
/// outside view side by side, what they are and a scale bar below.
pub(super) fn picture(d: &Drawn, s: &Shot, sec: &Image, out: &Image, m_per_px: f64) -> Image {
    let w = 2 * SIZE;
    let mut img = Image::new(w, TITLE + SIZE + CAPTION, WHITE);
    img.text(4, 2, &fit(&d.label, w - 8), BLACK);
    img.text(4, 2 + font::LINE as i64, &fit(&s.caption, w - 8), BLACK);
    for (k, view) in [sec, out].into_iter().enumerate() {
        let mut v = view.clone();
        views::border(&mut v);
        img.blit(&v, (k * SIZE) as i64, TITLE as i64);
    }
    let y = (TITLE + SIZE + 3) as i64;
    let slab = format!("section, slab +-{:.2} um", d.style.slab_half_m * 1e6);
    img.text(4, y, &slab, BLACK);
    img.text(SIZE as i64 + 4, y, "outside", BLACK);
    scale_bar(&mut img, w as i64 - 4, y, m_per_px);
    img
}

/// A bar of a round length (1, 2 or 5 x 10^k um) near a quarter of a view's width, with its
/// length, ending at x = `right`, its text's top at `y`.
fn scale_bar(img: &mut Image, right: i64, y: i64, m_per_px: f64) {
    let want_um = 0.25 * SIZE as f64 * m_per_px * 1e6;
    let decade = 10f64.powf(want_um.log10().floor());
    let um = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .filter(|&l| l <= want_um * 1.5)
        .fold(decade, f64::max);
    let px = (um * 1e-6 / m_per_px).round() as i64;
    let text = if um >= 1.0 {
        format!("{um:.0} um")
    } else {
        format!("{um} um")
    };
    let tw = font::width(&text) as i64;
    img.text(right - tw, y, &text, BLACK);
    let x1 = right - tw - 6;
    img.rect(x1 - px, y + 2, px, 3, BLACK);
}

/// `text`, cut with ".." at the end to fit `px` pixels.
fn fit(text: &str, px: usize) -> String {
    if font::width(text) <= px {
        return text.to_string();
    }
    let keep = (px / font::ADVANCE).saturating_sub(2);
    format!("{}..", text.chars().take(keep).collect::<String>())
}

/// The sheet's columns, in order with their headings, and how a tile holds its two views.
pub(super) struct Layout {
    pub(super) columns: Vec<(Column, String)>,
    /// Side by side (few columns), or the section above the outside view (so that a row of
    /// many states is not too wide and its sections line up).
    pub(super) side: bool,
    /// Whether the columns are frames rather than states (each tile then says its time).
    pub(super) timed: bool,
}

impl Layout {
    pub(super) fn of(drawn: &[Drawn]) -> Layout {
        let mut columns: Vec<(Column, String)> = drawn
            .iter()
            .flat_map(|d| d.shots.iter().map(|s| (s.column, s.heading.clone())))
            .collect();
        columns.sort_by_key(|c| c.0);
        columns.dedup_by_key(|c| c.0);
        Layout {
            side: columns.len() <= 4,
            timed: columns.iter().any(|c| matches!(c.0, Column::Frame(_))),
            columns,
        }
    }
}

/// The contact sheet: a heading and a scale bar; the columns' headings; per variant its label
/// and a tile per column. A state a run did not reach stays blank.
pub(super) fn sheet(
    drawn: &[Drawn],
    layout: &Layout,
    tiles: &BTreeMap<(usize, Column), (Image, Image, String)>,
    m_per_px: f64,
) -> Image {
    let view = SIZE / 2;
    let (tw, th, second) = if layout.side {
        (2 * view, view, (view as i64, 0))
    } else {
        (view, 2 * view, (0, view as i64))
    };
    let row_h = CAPTION + th + if layout.timed { CAPTION } else { 0 } + GAP;
    // wide enough for the tiles, and for the longest label up to four views' width
    let label = drawn
        .iter()
        .map(|d| font::width(&d.label))
        .max()
        .unwrap_or(0);
    let width = (GAP + layout.columns.len() * (tw + GAP))
        .max(2 * SIZE)
        .max((label + 2 * GAP).min(4 * SIZE));
    let mut img = Image::new(width, TITLE + drawn.len() * row_h, WHITE);
    let what = if layout.timed {
        "a row per variant, a column per frame"
    } else {
        "a row per variant, a column per X/X0"
    };
    img.text(GAP as i64, 2, &fit(what, width - 2 * GAP), BLACK);
    scale_bar(&mut img, (width - GAP) as i64, 2, m_per_px);
    let x_of = |c: usize| (GAP + c * (tw + GAP)) as i64;
    for (c, (_, heading)) in layout.columns.iter().enumerate() {
        img.text(x_of(c), 2 + font::LINE as i64, &fit(heading, tw), BLACK);
    }
    for (row, d) in drawn.iter().enumerate() {
        let y = (TITLE + row * row_h) as i64;
        img.text(GAP as i64, y + 2, &fit(&d.label, width - 2 * GAP), BLACK);
        for (c, (col, _)) in layout.columns.iter().enumerate() {
            let Some((sec, out, caption)) = tiles.get(&(row, *col)) else {
                continue;
            };
            let (x, ty) = (x_of(c), y + CAPTION as i64);
            for (k, v) in [sec, out].into_iter().enumerate() {
                let mut v = v.clone();
                views::border(&mut v);
                img.blit(&v, x + k as i64 * second.0, ty + k as i64 * second.1);
            }
            if layout.timed {
                img.text(x, ty + th as i64 + 2, &fit(caption, tw), BLACK);
            }
        }
    }
    img
}
