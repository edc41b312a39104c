//! The report's pictures of the cells (issue 21): per variant, its first run with frames drawn
//! frame by frame, a section and an outside view side by side (`cells/<variant>/*.png`), and a
//! contact sheet of all of them (`cells.png`: a row per variant, a column per dryness state or
//! recorded frame). The wall mesh is rebuilt as `harness export` does ([`Walls`]); every picture
//! of a report has one scale, so shrinkage shows across states and variants.

pub mod font;
pub mod raster;
mod sheet;
pub mod views;

use super::Report;
use crate::analysis::{Outputs, f64s, strs, tables};
use crate::manifest::FrameTime;
use crate::record::frames::{self, Frame, Walls};
use crate::record::{self, RunRecord};
use polars::prelude::col;
use raster::Image;
use sheet::{Layout, picture, sheet};
use std::collections::BTreeMap;
use views::{Camera, Style, View};

/// Pixels a side of one view of a frame's picture; the sheet's tiles are half that.
pub const SIZE: usize = 256;
/// Room around the widest cell of the report, as a share of its half-width.
const MARGIN: f64 = 0.08;

/// Where a frame goes in the sheet: a dryness state (by -X/X0 in millionths, so the fresh state
/// comes first) or, for frames that are not states, the k-th frame the run recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Column {
    State(i64),
    Frame(usize),
}

/// One frame to draw.
struct Shot {
    column: Column,
    /// The column's heading in the sheet, and what the frame's own picture says of it.
    heading: String,
    caption: String,
    /// The picture's path in the report's folder.
    file: String,
    frame: Frame,
}

/// The run drawn for one variant.
struct Drawn {
    variant: String,
    run_id: String,
    label: String,
    style: Style,
    triangles: Vec<[u32; 3]>,
    shots: Vec<Shot>,
}

/// Draws the report's pictures and adds its `## Cells` section; a report whose runs recorded no
/// frames gets neither. Pictures a previous report left that this one did not draw are removed.
pub(super) fn cells(r: &mut Report, out: &Outputs) -> crate::analysis::Result<()> {
    let drawn = runs(out)?;
    let before = r.written.len();
    if !drawn.is_empty() {
        draw(r, &drawn)?;
    }
    let mine: Vec<std::path::PathBuf> = r.written[before..].to_vec();
    prune(&r.dir, &mine)
}

/// The variants' runs to draw: per variant (the runs that differ only in a seed), in plan order,
/// its first run with a run.json and at least one frame.
fn runs(out: &Outputs) -> crate::analysis::Result<Vec<Drawn>> {
    let targets = state_targets(out)?;
    let mut drawn: Vec<Drawn> = Vec::new();
    let mut slugs: Vec<String> = Vec::new();
    for (id, label) in tables::plan_labels(out)? {
        let variant = tables::variant_of(&label);
        if drawn.iter().any(|d| d.variant == variant) {
            continue;
        }
        let dir = out.dir.join(format!("run_id={id}"));
        let (json, parquet) = (dir.join(record::RUN_JSON), dir.join("frames.parquet"));
        if !json.exists() || !parquet.exists() {
            continue;
        }
        let rec: RunRecord = record::run_json::read(&json)?;
        let walls = Walls::of_run(&rec, &json)?;
        let frames = frames::read(&parquet)?;
        let Some(first) = frames.first() else {
            continue;
        };
        for f in &frames {
            walls
                .check(f)
                .map_err(|e| format!("{}: {e}", parquet.display()))?;
        }
        let view = View::for_centres(&rec.scene.centres(1.0));
        let style = Style::of_run(&walls, first, view);
        let xs = targets.get(&id).cloned().unwrap_or_default();
        let slug = unique_slug(&variant, &slugs);
        slugs.push(slug.clone());
        drawn.push(Drawn {
            shots: shots(&rec, frames, &xs, &slug),
            variant,
            run_id: id,
            label,
            style,
            triangles: walls.triangles(),
        });
    }
    Ok(drawn)
}

/// Per run, each measured state's X/X0 target (states.parquet; every cell's row of a state has
/// the same).
fn state_targets(out: &Outputs) -> crate::analysis::Result<BTreeMap<String, BTreeMap<u64, f64>>> {
    let df = out
        .states
        .clone()
        .select([col("run_id"), col("state"), col("x_over_x0_target")])
        .collect()
        .map_err(|e| e.to_string())?;
    let ids = strs(&df, "run_id")?;
    let (states, xs) = (f64s(&df, "state")?, f64s(&df, "x_over_x0_target")?);
    let mut map: BTreeMap<String, BTreeMap<u64, f64>> = BTreeMap::new();
    for ((id, k), x) in ids.into_iter().zip(states).zip(xs) {
        if let (Some(id), Some(k), Some(x)) = (id, k, x) {
            map.entry(id).or_default().insert(k as u64, x);
        }
    }
    Ok(map)
}

/// A run's frames with their columns. Frames map to states only when the run recorded exactly
/// one frame per measured state (`recording.frames = ["states"]`: frame k is state k); otherwise
/// a frame is the k-th of the run's `recording.frames`, named by it when they match one to one.
fn shots(rec: &RunRecord, frames: Vec<Frame>, xs: &BTreeMap<u64, f64>, slug: &str) -> Vec<Shot> {
    let spec = &rec.recording.frames;
    let by_state = matches!(spec.as_slice(), [FrameTime::States]);
    let named = spec.len() == frames.len() && !spec.contains(&FrameTime::States);
    frames
        .into_iter()
        .enumerate()
        .map(|(k, frame)| {
            let t = time(frame.t_s);
            let x = xs.get(&(k as u64)).filter(|x| by_state && x.is_finite());
            match x {
                Some(&x) => Shot {
                    column: Column::State(-(x * 1e6).round() as i64),
                    heading: format!("X/X0 = {x:.2}"),
                    caption: format!("X/X0 = {x:.2}, {t}"),
                    file: format!("cells/{slug}/state{k:02}_x{x:.2}.png"),
                    frame,
                },
                None => Shot {
                    column: Column::Frame(k),
                    heading: match (named, spec.get(k)) {
                        (true, Some(FrameTime::Start)) => "start".into(),
                        (true, Some(FrameTime::End)) => "end".into(),
                        (true, Some(FrameTime::At(at))) => format!("at {}", time(*at)),
                        _ => format!("frame {k}"),
                    },
                    caption: t,
                    file: format!("cells/{slug}/frame{:03}.png", frame.index),
                    frame,
                },
            }
        })
        .collect()
}

/// `t = ...` in microseconds, or milliseconds from 1 ms on.
fn time(t_s: f64) -> String {
    if t_s < 1e-3 {
        format!("t = {:.1} us", t_s * 1e6)
    } else {
        format!("t = {:.3} ms", t_s * 1e3)
    }
}

/// A folder name for a variant: lower-case letters, digits, '.', '-' ('=' as '-', spaces as
/// '_'), and a number after it where two variants would otherwise share one.
fn unique_slug(variant: &str, taken: &[String]) -> String {
    let base: String = variant
        .chars()
        .map(|c| match c {
            'a'..='z' | '0'..='9' | '.' | '-' => c,
            'A'..='Z' => c.to_ascii_lowercase(),
            ' ' => '_',
            _ => '-',
        })
        .collect();
    let mut slug = base.clone();
    let mut n = 2;
    while taken.contains(&slug) {
        slug = format!("{base}-{n}");
        n += 1;
    }
    slug
}

/// Writes every frame's picture and the sheet, and the README's section.
fn draw(r: &mut Report, drawn: &[Drawn]) -> crate::analysis::Result<()> {
    // one scale for the report: the widest frame of any run, about its own wall centroid
    let widest = drawn
        .iter()
        .flat_map(|d| {
            d.shots
                .iter()
                .map(|s| views::half_extent(&s.frame, &d.style, views::wall_centroid(&s.frame)))
        })
        .fold(0.0, f64::max);
    let half_m = if widest > 0.0 { widest } else { 1e-6 };
    let m_per_px = half_m * (1.0 + MARGIN) / (0.5 * SIZE as f64);
    let mut tiles: BTreeMap<(usize, Column), (Image, Image, String)> = BTreeMap::new();
    for (row, d) in drawn.iter().enumerate() {
        for s in &d.shots {
            let cam = Camera {
                centre: views::wall_centroid(&s.frame),
                m_per_px,
                size: SIZE,
            };
            let sec = views::section(&s.frame, &d.style, &cam);
            let out = views::outside(&s.frame, &d.triangles, &d.style, &cam);
            let pic = picture(d, s, &sec, &out, m_per_px);
            r.binary(&s.file, &pic.png())?;
            // the sheet's tiles drawn anew at half the size, not reduced: unblended, they keep
            // to a few colours and so to a palette PNG (a third of the bytes)
            let small = Camera {
                m_per_px: 2.0 * m_per_px,
                size: SIZE / 2,
                ..cam
            };
            let tile = (
                views::section(&s.frame, &d.style, &small),
                views::outside(&s.frame, &d.triangles, &d.style, &small),
                s.caption.clone(),
            );
            tiles.insert((row, s.column), tile);
        }
    }
    let layout = Layout::of(drawn);
    r.md.push_str(&format!(
        "## Cells\n\n{}\n\n",
        intro(drawn, m_per_px, layout.side)
    ));
    let sheet = sheet(drawn, &layout, &tiles, 2.0 * m_per_px);
    r.image(
        "cells.png",
        "the cells: a row per variant, a column per state or frame",
        &sheet.png(),
    )?;
    let slabs = distinct(drawn.iter().map(|d| slab_text(&d.style)).collect());
    let views = distinct(
        drawn
            .iter()
            .map(|d| d.style.view.name.to_string())
            .collect(),
    );
    for d in drawn {
        // states by their X/X0 after one "X/X0", frames by their headings
        let links: Vec<String> = d
            .shots
            .iter()
            .enumerate()
            .map(|(k, s)| match s.heading.strip_prefix("X/X0 = ") {
                Some(x) if k > 0 => format!("[{x}]({})", s.file),
                _ => format!("[{}]({})", s.heading, s.file),
            })
            .collect();
        let mut about = vec![format!("run {}", d.run_id)];
        about.extend(seeds(&d.label));
        if slabs.len() > 1 {
            about.push(format!("slab {}", slab_text(&d.style)));
        }
        if views.len() > 1 {
            about.push(d.style.view.name.to_string());
        }
        r.md.push_str(&format!(
            "- `{}`: {} ({})\n",
            d.variant,
            links.join(", "),
            about.join(", ")
        ));
    }
    r.md.push('\n');
    Ok(())
}

/// The values of `v`, sorted, each once.
fn distinct(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v.dedup();
    v
}

fn slab_text(style: &Style) -> String {
    format!("±{:.2} µm", style.slab_half_m * 1e6)
}

/// The seed tokens of a run's label (`wc-seed=1`), joined.
fn seeds(label: &str) -> Option<String> {
    let v: Vec<&str> = label
        .split_whitespace()
        .filter(|t| tables::is_seed(t.split('=').next().unwrap_or("")))
        .collect();
    (!v.is_empty()).then(|| v.join(" "))
}

/// The README's line on what the pictures show.
fn intro(drawn: &[Drawn], m_per_px: f64, side: bool) -> String {
    let one = |v: Vec<String>, many: &str| match v.as_slice() {
        [one] => one.clone(),
        _ => many.to_string(),
    };
    let slab = one(
        distinct(drawn.iter().map(|d| slab_text(&d.style)).collect()),
        "given per variant below",
    );
    let view = one(
        distinct(
            drawn
                .iter()
                .map(|d| d.style.view.name.to_string())
                .collect(),
        ),
        "looking along the axis in which the cells spread least (given per variant below)",
    );
    let which = match distinct(
        drawn
            .iter()
            .map(|d| seeds(&d.label).unwrap_or_default())
            .collect(),
    )
    .as_slice()
    {
        [one] if !one.is_empty() => format!(" ({one} of each variant)"),
        _ => String::new(),
    };
    let tiles = if side {
        "side by side"
    } else {
        "the section above"
    };
    format!(
        "Each picture is drawn from `frames.parquet` and shows two views of a frame side by side \
         (in the sheet's tiles {tiles}): the particles in a slab through the centroid of the wall \
         particles, normal to the view and 1.5 mean wall-particle spacings sqrt(4 pi R0^2 / \
         n-wall) thick ({slab}), each a disc of its spacing, wall green and fluid blue; and the \
         wall's triangles seen from outside, flat-shaded by a lamp at the upper left so that \
         wrinkles show. Orthographic, {view}, centred on the wall's centroid, at one scale for the \
         whole report ({:.3} µm per pixel; the sheet's tiles at half that resolution). Each \
         variant is drawn from its first run in plan order that recorded frames{which}.",
        m_per_px * 1e6
    )
}

/// Removes the pictures under `cells/` and `cells.png` that an earlier report wrote and this one
/// did not (a variant renamed, a state no longer reached), and the folders they leave empty.
fn prune(dir: &std::path::Path, written: &[std::path::PathBuf]) -> crate::analysis::Result<()> {
    let stale = |p: &std::path::Path| {
        p.extension().is_some_and(|e| e == "png") && !written.iter().any(|w| w == p)
    };
    let remove =
        |p: &std::path::Path| std::fs::remove_file(p).map_err(|e| format!("{}: {e}", p.display()));
    let sheet = dir.join("cells.png");
    if sheet.is_file() && stale(&sheet) {
        remove(&sheet)?;
    }
    let cells = dir.join("cells");
    let Ok(entries) = std::fs::read_dir(&cells) else {
        return Ok(());
    };
    let mut folders: Vec<std::path::PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    folders.sort();
    for f in folders {
        let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(&f)
            .map_err(|e| format!("{}: {e}", f.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        files.sort();
        for p in files.iter().filter(|p| p.is_file() && stale(p)) {
            remove(p)?;
        }
        // only an empty folder goes (remove_dir refuses any other)
        let _ = std::fs::remove_dir(&f);
    }
    let _ = std::fs::remove_dir(&cells);
    Ok(())
}

#[cfg(test)]
mod tests;
