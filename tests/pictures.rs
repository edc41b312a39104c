//! `harness report`'s pictures of the cells (docs/outputs.md, "Pictures"): a made-up drying
//! experiment of two variants x two seeds, frames at every measured state (a cell shrinking, one
//! variant's flattening), the `allow` variant ending after its first dryness state. Reported
//! twice, and once more over the first: the same bytes; every PNG read back by a decoder written
//! here from the PNG standard, and by Pillow (tests/python/png_check.py, run by
//! `$CELLSPH_PYTHON`, default `.ci/venv/bin/python`; skipped without it unless
//! CELLSPH_REQUIRE_PYTHON=1). Without frames, no pictures and no section.

use crate::common::{push_partial, record_fixture};
use cellsph::manifest::{Experiment, FrameTime, Recording};
use cellsph::model::geometry::{Mesh, fluid_shells};
use cellsph::record::schemas::{FRAMES, STATES};
use cellsph::record::table::Table;
use cellsph::report::picture::{SIZE, raster::crc32, views};
use cellsph::report::{ReportInputs, write};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const MANIFEST: &str = r#"
name = "pictures"
[base]
scene = "single"
protocol = "drying"
[base.params]
n-wall = 200
n-fluid = 150
dryness-states = "0.7, 0.4"
[recording]
frames = ["states"]
[grid.product]
fluid-tension = ["allow", "clamp"]
wc-seed = [1, 2]
"#;

const XS: [f64; 3] = [1.0, 0.7, 0.4];
const N_WALL: usize = 200;
const N_FLUID: usize = 150;
const R: f64 = 75e-6;

/// The experiment's runs as recorded: plan, run.json, states and frames.
fn experiment(runs: &Path) -> Experiment {
    let exp = cellsph::manifest::load_str(Path::new("pictures.toml"), MANIFEST).unwrap();
    cellsph::runner::plan::write_plan(&exp, runs).unwrap();
    for run in &exp.runs {
        let d = runs.join(&exp.name).join(format!("run_id={}", run.id));
        std::fs::create_dir_all(&d).unwrap();
        let clamp = run.label.contains("clamp");
        let reached = if clamp { 3 } else { 2 };
        let (mut states, mut frames) = (Table::new(STATES), Table::new(FRAMES));
        for (k, &x) in XS.iter().enumerate().take(reached) {
            push_partial(
                &mut states,
                json!({"run_id": run.id, "state": k as u64, "x_over_x0": x,
                    "x_over_x0_target": x, "cell": 0u64}),
            );
            // the wall shrinks with the water, the clamped variant's flattens
            let s = 0.5 + 0.5 * x;
            let scale = glam::DVec3::new(s, s, if clamp { s * x } else { s });
            let wall = Mesh::fibonacci_sphere(N_WALL, R).vertices;
            let fluid = fluid_shells(N_FLUID, 0.85 * R, 1);
            for (kind, pts) in [("wall", wall), ("fluid", fluid)] {
                for (i, p) in pts.iter().enumerate() {
                    let p = *p * scale;
                    push_partial(
                        &mut frames,
                        json!({"run_id": run.id, "frame": k as u64, "t_s": 1e-5 * (k + 1) as f64,
                            "particle": i as u64, "cell": 0u64, "kind": kind,
                            "x_m": p.x, "y_m": p.y, "z_m": p.z}),
                    );
                }
            }
        }
        states
            .write_parquet(&d.join("states.parquet"), &[])
            .unwrap();
        frames
            .write_parquet(&d.join("frames.parquet"), &[])
            .unwrap();
        let mut r = record_fixture(&run.id, &run.label, 10.0, 1.0);
        r.params.insert("n-wall".into(), N_WALL.to_string());
        r.params.insert("n-fluid".into(), N_FLUID.to_string());
        r.recording = Recording {
            frames: vec![FrameTime::States],
            fields: Vec::new(),
        };
        std::fs::write(d.join("run.json"), serde_json::to_string(&r).unwrap()).unwrap();
    }
    exp
}

fn report(exp: &Experiment, runs: &Path, reports: &Path) -> Vec<PathBuf> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let inp = ReportInputs {
        runs_dir: runs,
        reports_dir: reports,
        data_dir: &data,
    };
    write(exp, &inp).unwrap()
}

/// Every file under `dir`, by its path below it, with its bytes.
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_path_buf();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// A PNG's width, height and pixels (RGB, row after row), read by the book (PNG 1.2): the
/// signature, each chunk's CRC, 8-bit RGB or 8-bit indexed with a palette, the zlib stream
/// inflated to a filter byte and a row per line (the writer uses filter 0 only).
fn decode(png: &[u8]) -> (usize, usize, Vec<[u8; 3]>) {
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as usize;
    let (mut at, mut ihdr, mut palette, mut idat) = (8, Vec::new(), Vec::new(), Vec::new());
    while at < png.len() {
        let len = be(&png[at..]);
        let (kind, data) = (&png[at + 4..at + 8], &png[at + 8..at + 8 + len]);
        assert_eq!(crc32(&[kind, data]) as usize, be(&png[at + 8 + len..]));
        match kind {
            b"IHDR" => ihdr = data.to_vec(),
            b"PLTE" => palette = data.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => assert_eq!(at + 12, png.len()),
            other => panic!("unexpected chunk {other:?}"),
        }
        at += 12 + len;
    }
    let (w, h, indexed) = (be(&ihdr), be(&ihdr[4..]), ihdr[9] == 3);
    assert_eq!(ihdr[8], 8);
    let bytes = if indexed { 1 } else { 3 };
    let raw = miniz_oxide::inflate::decompress_to_vec_zlib(&idat).unwrap();
    assert_eq!(raw.len(), h * (1 + bytes * w));
    let mut px = Vec::with_capacity(w * h);
    for row in raw.chunks(1 + bytes * w) {
        assert_eq!(row[0], 0);
        for p in row[1..].chunks(bytes) {
            px.push(if indexed {
                palette[p[0] as usize]
            } else {
                [p[0], p[1], p[2]]
            });
        }
    }
    (w, h, px)
}

#[test]
fn a_report_draws_each_variants_states_and_draws_them_the_same_twice() {
    let tmp = tempfile::tempdir().unwrap();
    let runs = tmp.path().join("runs");
    let exp = experiment(&runs);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    // a picture an earlier report drew of a variant there no longer is
    let stale = a.join("pictures/cells/gone/state00_x1.00.png");
    std::fs::create_dir_all(stale.parent().unwrap()).unwrap();
    std::fs::write(&stale, b"old").unwrap();
    report(&exp, &runs, &a);
    assert!(!stale.exists() && !stale.parent().unwrap().exists());
    report(&exp, &runs, &b);
    let first = tree(&a.join("pictures"));
    report(&exp, &runs, &a);
    assert_eq!(first, tree(&a.join("pictures")), "regenerated in place");
    assert_eq!(first, tree(&b.join("pictures")), "written elsewhere");

    let mut pngs: Vec<String> = first
        .keys()
        .filter(|p| p.extension().unwrap() == "png")
        .map(|p| p.display().to_string())
        .collect();
    pngs.sort();
    let want = [
        "cells.png",
        "cells/fluid-tension-allow/state00_x1.00.png",
        "cells/fluid-tension-allow/state01_x0.70.png",
        "cells/fluid-tension-clamp/state00_x1.00.png",
        "cells/fluid-tension-clamp/state01_x0.70.png",
        "cells/fluid-tension-clamp/state02_x0.40.png",
    ];
    assert_eq!(pngs, want);
    let md = String::from_utf8(first[Path::new("README.md")].clone()).unwrap();
    let cells = &md[md.find("## Cells").expect("a Cells section")..];
    assert!(cells.contains("![the cells"), "{cells}");
    assert!(cells.contains("wc-seed=1 of each variant"), "{cells}");
    for f in &want[1..] {
        assert!(
            cells.contains(&format!("]({f})")),
            "no link to {f}:\n{cells}"
        );
    }

    for f in &want[1..] {
        let (w, h, px) = decode(&first[Path::new(f)]);
        assert_eq!((w, h), (2 * SIZE, 294), "{f}");
        assert!(
            px.contains(&views::WALL) && px.contains(&views::FLUID),
            "{f}"
        );
    }
    // the sheet: three columns of tiles (two 128-px views side by side), a row per variant;
    // the allow variant did not reach X/X0 = 0.4, and its tile there is blank
    let (w, h, px) = decode(&first[Path::new("cells.png")]);
    assert_eq!((w, h), (6 + 3 * (256 + 6), 24 + 2 * (14 + 128 + 6)));
    let tile_is_blank = |col: usize, row: usize| {
        let (x0, y0) = (6 + col * 262, 24 + row * 148 + 14);
        (y0..y0 + 128).all(|y| (x0..x0 + 256).all(|x| px[y * w + x] == [255, 255, 255]))
    };
    assert!(tile_is_blank(2, 0));
    assert!(!tile_is_blank(1, 0) && !tile_is_blank(2, 1));
    pillow_check(&a.join("pictures"), &first);

    // without frames: no pictures, no section, and the old ones gone
    for run in &exp.runs {
        let d = runs.join(&exp.name).join(format!("run_id={}", run.id));
        std::fs::remove_file(d.join("frames.parquet")).unwrap();
    }
    report(&exp, &runs, &a);
    let after = tree(&a.join("pictures"));
    assert!(
        after.keys().all(|p| p.extension().unwrap() != "png"),
        "{after:?}"
    );
    assert!(!a.join("pictures/cells").exists());
    let md = String::from_utf8(after[Path::new("README.md")].clone()).unwrap();
    assert!(!md.contains("## Cells"), "{md}");
}

/// Pillow reads every PNG to the same size and pixels (compared by CRC-32, zlib.crc32 there).
fn pillow_check(dir: &Path, files: &BTreeMap<PathBuf, Vec<u8>>) {
    let py = std::env::var_os("CELLSPH_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".ci/venv/bin/python"));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/png_check.py");
    let pngs: Vec<&PathBuf> = files
        .keys()
        .filter(|p| p.extension().unwrap() == "png")
        .collect();
    let o = Command::new(&py)
        .arg(&script)
        .args(pngs.iter().map(|p| dir.join(p)))
        .output();
    let why = match &o {
        Err(e) => Some(format!("{}: {e}", py.display())),
        Ok(o) if o.status.code() == Some(3) => Some(String::from_utf8_lossy(&o.stderr).into()),
        Ok(_) => None,
    };
    if let Some(why) = why {
        if std::env::var("CELLSPH_REQUIRE_PYTHON").as_deref() == Ok("1") {
            panic!("png_check.py could not run and CELLSPH_REQUIRE_PYTHON=1: {why}");
        }
        eprintln!("pictures: skipped the Pillow check: {why}");
        return;
    }
    let o = o.unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{said}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let lines: Vec<&str> = said.lines().collect();
    assert_eq!(lines.len(), pngs.len(), "{said}");
    for (line, p) in lines.iter().zip(&pngs) {
        let (w, h, px) = decode(&files[*p]);
        let flat: Vec<u8> = px.concat();
        assert_eq!(
            *line,
            format!("{} {w} {h} {}", dir.join(p).display(), crc32(&[&flat])),
            "{}",
            p.display()
        );
    }
}
