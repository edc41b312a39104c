//! `harness export --vtk` (docs/outputs.md, "ParaView"): a tiny single cell and a tiny pair,
//! frames at the start, at 1 us and at the end with every field, exported; the files checked
//! from Rust (they exist, one per frame, the same bytes twice) and opened by VTK's own reader in
//! Python (tests/python/vtk_check.py, run by `$CELLSPH_PYTHON`, default `.ci/venv/bin/python`):
//! points, triangles, vertices, every field and the .pvd's times against frames.parquet. Without
//! that interpreter or its `vtk` package the Python half says it skipped, unless
//! CELLSPH_REQUIRE_PYTHON=1, which makes a skip a failure. Then bad input: exit 2, the file
//! named, nothing written.

use crate::binary::{assert_exit, harness, plan, run, stderr, tiny};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

const RECORDING: &str = r#"
[recording]
frames = ["start", 1e-6, "end"]
fields = ["velocity", "pressure", "density", "mass", "smoothing_length"]
[grid.product]
scene = ["single", "pair"]
"#;

const N_WALL: usize = 200;

/// What frames.parquet holds for one frame, read here independently of the exporter.
#[derive(Debug, Default)]
struct FrameFacts {
    t_s: f64,
    /// (kind is wall, particle) -> (cell, x, y, z)
    points: BTreeMap<(bool, u64), (u64, [f64; 3])>,
}

/// The frames of a frames.parquet by frame index, and its column names.
fn read_frames(path: &Path) -> (BTreeMap<u64, FrameFacts>, Vec<String>) {
    use arrow::array::{Array, Float64Array, StringArray, UInt64Array};
    let f = std::fs::File::open(path).unwrap();
    let reader = ParquetRecordBatchReaderBuilder::try_new(f)
        .unwrap()
        .build()
        .unwrap();
    let mut frames: BTreeMap<u64, FrameFacts> = BTreeMap::new();
    let mut names = Vec::new();
    for batch in reader {
        let b = batch.unwrap();
        names = b
            .schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect();
        let u = |n: &str| {
            b.column_by_name(n)
                .unwrap()
                .as_any()
                .downcast_ref::<UInt64Array>()
                .unwrap()
                .clone()
        };
        let x = |n: &str| {
            b.column_by_name(n)
                .unwrap()
                .as_any()
                .downcast_ref::<Float64Array>()
                .unwrap()
                .clone()
        };
        let kind = b
            .column_by_name("kind")
            .unwrap()
            .as_any()
            .downcast_ref::<StringArray>()
            .unwrap()
            .clone();
        let (frame, particle, cell) = (u("frame"), u("particle"), u("cell"));
        let (t, px, py, pz) = (x("t_s"), x("x_m"), x("y_m"), x("z_m"));
        for i in 0..b.num_rows() {
            let f = frames.entry(frame.value(i)).or_default();
            f.t_s = t.value(i);
            let key = (kind.value(i) == "wall", particle.value(i));
            f.points.insert(
                key,
                (cell.value(i), [px.value(i), py.value(i), pz.value(i)]),
            );
        }
    }
    (frames, names)
}

/// The values of every `attr="..."` in `text`, in order.
fn attributes<'a>(text: &'a str, attr: &str) -> Vec<&'a str> {
    let key = format!(" {attr}=\"");
    text.match_indices(&key)
        .map(|(at, _)| {
            let rest = &text[at + key.len()..];
            &rest[..rest.find('"').unwrap()]
        })
        .collect()
}

/// The Rust-side checks of one run's exported folder against its frames.parquet: a file per
/// frame and the .pvd, nothing else; the .pvd's times and files, in frame order; each file's
/// counts of points, vertices and triangles.
fn check_export(run_dir: &Path, vtk_dir: &Path, cells: usize) {
    let (frames, _) = read_frames(&run_dir.join("frames.parquet"));
    let mut names: Vec<String> = std::fs::read_dir(vtk_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = frames.keys().map(|i| format!("frame_{i:06}.vtp")).collect();
    want.push("frames.pvd".into());
    assert_eq!(names, want, "{}", vtk_dir.display());
    let pvd = std::fs::read_to_string(vtk_dir.join("frames.pvd")).unwrap();
    let times: Vec<f64> = attributes(&pvd, "timestep")
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
    let t_s: Vec<f64> = frames.values().map(|f| f.t_s).collect();
    assert_eq!(
        times, t_s,
        "the .pvd's times are not the frames' simulated times"
    );
    assert_eq!(attributes(&pvd, "file"), want[..want.len() - 1]);
    for (i, f) in &frames {
        let vtp = std::fs::read_to_string(vtk_dir.join(format!("frame_{i:06}.vtp"))).unwrap();
        let n_wall = f.points.keys().filter(|(wall, _)| *wall).count();
        let count = |attr: &str| -> usize { attributes(&vtp, attr)[0].parse().unwrap() };
        assert_eq!(count("NumberOfPoints"), f.points.len(), "frame {i}");
        assert_eq!(count("NumberOfVerts"), f.points.len() - n_wall, "frame {i}");
        assert_eq!(
            count("NumberOfPolys"),
            cells * (2 * N_WALL - 4),
            "frame {i}"
        );
        assert_eq!(n_wall, cells * N_WALL, "frame {i}");
    }
}

/// The expectations of vtk_check.py for one run's exported folder.
fn expectations(run_dir: &Path, vtk_dir: &Path, cells: usize) -> Value {
    check_export(run_dir, vtk_dir, cells);
    let (frames, names) = read_frames(&run_dir.join("frames.parquet"));
    let mut arrays = json!({"cell": 1, "kind": 1});
    for (col, arr, comps) in [
        ("vx_m_s", "v_m_s", 3),
        ("rho_kg_m3", "rho_kg_m3", 1),
        ("p_pa", "p_pa", 1),
        ("m_kg", "m_kg", 1),
        ("h_m", "h_m", 1),
    ] {
        assert!(names.iter().any(|n| n == col), "frames.parquet lacks {col}");
        arrays[arr] = json!(comps);
    }
    let frames: Vec<Value> = frames
        .iter()
        .map(|(index, f)| {
            // wall first, each kind by particle index: the order of the points in the file
            let n_wall = f.points.keys().filter(|(wall, _)| *wall).count();
            let walls = f.points.iter().filter(|((wall, _), _)| *wall);
            let fluid = f.points.iter().filter(|((wall, _), _)| !*wall);
            let pts: Vec<&(u64, [f64; 3])> = walls.chain(fluid).map(|(_, v)| v).collect();
            let file = format!("frame_{index:06}.vtp");
            assert!(vtk_dir.join(&file).exists(), "no {file}");
            json!({
                "file": file,
                "t_s": f.t_s,
                "n_wall": n_wall,
                "n_fluid": pts.len() - n_wall,
                "cell": pts.iter().map(|(c, _)| *c).collect::<Vec<_>>(),
                "first": pts[0].1,
                "last": pts[pts.len() - 1].1,
            })
        })
        .collect();
    json!({
        "dir": vtk_dir,
        "cells": cells,
        "n_wall_per_cell": N_WALL,
        "arrays": arrays,
        "fluid_only": ["rho_kg_m3", "p_pa", "h_m"],
        "frames": frames,
    })
}

/// Every file under `dir` (relative path -> bytes).
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

/// The interpreter of vtk_check.py, or why it cannot run (a skip, or a failure under
/// CELLSPH_REQUIRE_PYTHON=1).
fn python() -> Result<PathBuf, String> {
    let py = std::env::var_os("CELLSPH_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".ci/venv/bin/python"));
    let probe = Command::new(&py)
        .args(["-c", "import vtkmodules.vtkIOXML"])
        .output();
    match probe {
        Err(e) => Err(format!("{}: {e}", py.display())),
        Ok(o) if !o.status.success() => Err(format!(
            "{} has no vtk package: {}",
            py.display(),
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or_default()
        )),
        Ok(_) => Ok(py),
    }
}

fn skip_or_fail(why: &str) {
    if std::env::var("CELLSPH_REQUIRE_PYTHON").as_deref() == Ok("1") {
        panic!("vtk_check.py could not run and CELLSPH_REQUIRE_PYTHON=1: {why}");
    }
    eprintln!("export_vtk: skipped the VTK reader check: {why}");
}

fn export(args: &[&dyn AsRef<OsStr>]) -> std::process::Output {
    harness()
        .arg("export")
        .args(args.iter().map(|a| a.as_ref()))
        .output()
        .unwrap()
}

#[test]
fn export_writes_a_paraview_time_series_that_vtk_reads() {
    let dir = tempfile::tempdir().unwrap();
    let m = tiny(dir.path(), RECORDING);
    let out = dir.path().join("runs");
    assert_exit(&run(&m, &out, &[]), 0, "the tiny single cell and pair");
    let exp = plan(&m);
    let exp_dir = out.join(&exp.name);
    let clock = std::time::Instant::now();
    let o = export(&[&exp_dir, &"--vtk"]);
    let took = clock.elapsed();
    assert_exit(&o, 0, "export");
    let vtk = exp_dir.join("vtk");
    let mut runs = Vec::new();
    for r in &exp.runs {
        // a progress line per run
        assert!(
            stderr(&o).contains(&format!("export: {} ", r.id)),
            "{}",
            stderr(&o)
        );
        let d = vtk.join(&r.id);
        assert!(d.join("frames.pvd").exists(), "no {}", d.display());
        runs.push(expectations(
            &cellsph::record::run_dir(&out, &exp.name, &r.id),
            &d,
            r.scene.n_cells(),
        ));
    }
    let written = files(&vtk);
    // three frames and a .pvd per run, and nothing else (no staging left)
    assert_eq!(written.len(), 2 * 4, "{:?}", written.keys());
    eprintln!(
        "export_vtk: {} runs exported in {:.3} s: {}",
        runs.len(),
        took.as_secs_f64(),
        written
            .iter()
            .map(|(p, b)| format!("{} {} B", p.display(), b.len()))
            .collect::<Vec<_>>()
            .join(", ")
    );

    // the same runs give the same bytes, and one run alone its own folder
    let again = dir.path().join("again");
    let o = export(&[&m, &"--vtk", &"--records", &out, &"--out", &again]);
    assert_exit(&o, 0, "export of the manifest");
    assert_eq!(files(&again), written, "the bytes differ between exports");
    let one = dir.path().join("one");
    let id = exp.runs[1].id.as_str();
    let o = export(&[&exp_dir, &"--vtk", &"--run", &id, &"--out", &one]);
    assert_exit(&o, 0, "export of one run");
    let names: Vec<String> = std::fs::read_dir(&one)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec![id.to_string()]);

    // VTK's own reader
    let py = match python() {
        Ok(py) => py,
        Err(why) => return skip_or_fail(&why),
    };
    let expect = dir.path().join("expect.json");
    std::fs::write(&expect, json!({ "runs": runs }).to_string()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/vtk_check.py");
    let o = Command::new(&py)
        .arg(&script)
        .arg(&expect)
        .output()
        .unwrap();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "vtk_check.py:\n{said}");
    assert!(
        said.contains("vtk_check: ok, 2 runs, 6 frame files"),
        "{said}"
    );
}

/// A copy of the run folder `from` as run `id` of the experiment folder `exp`, changed by `edit`.
fn fake_run(from: &Path, exp: &Path, id: &str, edit: impl FnOnce(&Path)) {
    let d = exp.join(format!("run_id={id}"));
    std::fs::create_dir_all(&d).unwrap();
    for f in ["run.json", "frames.parquet"] {
        std::fs::copy(from.join(f), d.join(f)).unwrap();
    }
    edit(&d);
}

#[test]
fn export_refuses_bad_input_with_status_2_names_the_file_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = tiny(dir.path(), "[recording]\nframes = [\"end\"]\n");
    let out = dir.path().join("runs");
    assert_exit(&run(&m, &out, &[]), 0, "the tiny cell");
    let exp = plan(&m);
    let good = cellsph::record::run_dir(&out, &exp.name, &exp.runs[0].id);
    // an experiment folder of doctored copies of the run
    let bad = dir.path().join("bad");
    let good_id = "000000000000000a";
    fake_run(&good, &bad, good_id, |_| {});
    fake_run(&good, &bad, "000000000000000b", |d| {
        std::fs::write(d.join("run.json"), "{\"status\": ").unwrap();
    });
    fake_run(&good, &bad, "000000000000000c", |d| {
        std::fs::remove_file(d.join("frames.parquet")).unwrap();
    });
    fake_run(&good, &bad, "000000000000000d", |d| {
        // a run that recorded no frames: its frames.parquet has no rows
        let t = cellsph::record::table::Table::new(cellsph::record::schemas::FRAMES);
        t.write_parquet(&d.join("frames.parquet"), &[]).unwrap();
    });
    fake_run(&good, &bad, "000000000000000e", |d| {
        // run.json says another mesh than the frames are of
        let path = d.join("run.json");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut rec: Value = serde_json::from_str(&text).unwrap();
        rec["params"]["n-wall"] = json!("180");
        std::fs::write(&path, rec.to_string()).unwrap();
    });
    let json = |id: &str| format!("{}/run_id={id}/run.json", bad.display());
    let frames = |id: &str| format!("{}/run_id={id}/frames.parquet", bad.display());
    let cases: Vec<(&str, String)> = vec![
        (
            "0123456789abcdef",
            format!("{}/run_id=0123456789abcdef: no such run", bad.display()),
        ),
        (
            "../../../tmp/x",
            "--run \"../../../tmp/x\": a run id is 16 hex digits".into(),
        ),
        (
            "000000000000000b",
            format!("{}: ", json("000000000000000b")),
        ),
        (
            "000000000000000c",
            format!("{}: no frames", frames("000000000000000c")),
        ),
        (
            "000000000000000d",
            format!("{}: no frames", frames("000000000000000d")),
        ),
        (
            "000000000000000e",
            format!(
                "{}: frame 0 has 200 wall particles; run.json's n-wall = 180",
                frames("000000000000000e")
            ),
        ),
    ];
    let fresh = dir.path().join("fresh/vtk");
    for (id, says) in &cases {
        // alone into a folder that does not exist, and beside a good run into the default one
        for (with_good, dest) in [(false, &fresh), (true, &bad.join("vtk"))] {
            // the good run first: it is converted before the bad one is found
            let mut args: Vec<&dyn AsRef<OsStr>> = vec![&bad, &"--vtk"];
            if with_good {
                args.push(&"--run");
                args.push(&good_id);
            } else {
                args.push(&"--out");
                args.push(dest);
            }
            args.push(&"--run");
            args.push(id);
            let o = export(&args);
            assert_exit(&o, 2, &format!("export --run {id}"));
            assert!(
                stderr(&o).contains(&format!("error: {says}")),
                "--run {id}: no {says:?} in\n{}",
                stderr(&o)
            );
            assert!(!dest.exists(), "--run {id} wrote {}", dest.display());
            assert!(!dir.path().join("fresh").exists());
        }
    }
    // every problem at once; then a folder with no finished run
    let o = export(&[&bad, &"--vtk"]);
    assert_exit(&o, 2, "export of every doctored run");
    for id in ["000000000000000b", "000000000000000c"] {
        assert!(stderr(&o).contains(id), "{}", stderr(&o));
    }
    assert!(!bad.join("vtk").exists());
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(empty.join("run_id=00000000000000ff")).unwrap();
    let o = export(&[&empty, &"--vtk"]);
    assert_exit(&o, 2, "export of an experiment with no finished run");
    assert!(stderr(&o).contains("no finished run"), "{}", stderr(&o));
    let o = export(&[&dir.path().join("nowhere"), &"--vtk"]);
    assert_exit(&o, 2, "export of no folder");
    // the good run alone exports, into the default folder
    let o = export(&[&bad, &"--vtk", &"--run", &good_id]);
    assert_exit(&o, 0, "export of the good copy");
    assert!(bad.join("vtk").join(good_id).join("frames.pvd").exists());
}

/// An export killed (SIGKILL) with a run's files written but its frames.pvd not yet renamed into
/// place leaves no run folder under --out, only its hidden staging folder; the next export
/// clears that and writes the run whole.
#[test]
fn a_killed_export_leaves_no_run_folder_and_the_next_clears_its_staging() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let m = tiny(dir.path(), "[recording]\nframes = [\"start\", \"end\"]\n");
    let out = dir.path().join("runs");
    assert_exit(&run(&m, &out, &[]), 0, "the tiny cell");
    let exp = plan(&m);
    let exp_dir = out.join(&exp.name);
    let vtk = dir.path().join("vtk");
    let id = exp.runs[0].id.as_str();
    let o = harness()
        .args(["export", "--vtk", "--out"])
        .arg(&vtk)
        .arg(&exp_dir)
        .env(cellsph::record::KILL_AT, "write:frames.pvd")
        .output()
        .unwrap();
    assert_eq!(o.status.signal(), Some(9), "{}", stderr(&o));
    let left: Vec<String> = std::fs::read_dir(&vtk)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left.len(), 1, "{left:?}");
    assert!(
        left[0].starts_with(&format!(".{id}.")) && left[0].ends_with(".partial"),
        "{left:?}"
    );
    assert!(!vtk.join(id).exists());
    let o = export(&[&exp_dir, &"--vtk", &"--out", &vtk]);
    assert_exit(&o, 0, "the export after the kill");
    let left: Vec<String> = std::fs::read_dir(&vtk)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, vec![id.to_string()]);
    check_export(
        &cellsph::record::run_dir(&out, &exp.name, id),
        &vtk.join(id),
        1,
    );
}
