//! `harness export PATH --vtk`: every run's frames as a ParaView time series (docs/outputs.md,
//! "ParaView"). The wall's triangles are not recorded; they are the run's own mesh, rebuilt
//! from its `n-wall` and `cell-radius` (a cell's wall particles are its mesh's vertices, cell
//! after cell), and a frame whose wall particles do not fit it is refused.
//!
//! Nothing is written unless every run converts: the inputs are checked first (every run.json
//! and frames.parquet, all problems at once), each run's files are written into a hidden
//! staging folder of `--out`, and the staging folders replace the runs' folders only once all
//! are complete. Bad input leaves `--out` as it was (and does not make it).

use super::{Error, load};
use crate::cli::ExportArgs;
use crate::record::frames::{self, Frame, Walls};
use crate::record::schemas::FRAME_FIELDS;
use crate::record::vtk::{PointArray, PolyData, Values};
use crate::record::{self, PARTIAL, RunRecord, is_run_id};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The collection file of a run's folder.
pub const PVD: &str = "frames.pvd";

/// The file of frame `index` in a run's folder.
pub fn frame_file(index: u64) -> String {
    format!("frame_{index:06}.vtp")
}

/// A run to export, its inputs checked.
struct Source {
    id: String,
    label: String,
    frames: PathBuf,
    walls: Walls,
}

pub fn export(args: ExportArgs) -> Result<(), Error> {
    if !args.vtk {
        return Err(Error::bad("export: name the format (--vtk)"));
    }
    let dir = if args.path.is_file() {
        args.records.join(load(&args.path)?.name)
    } else if args.path.is_dir() {
        args.path.clone()
    } else {
        return Err(Error::bad(format!(
            "{}: no such experiment folder or manifest",
            args.path.display()
        )));
    };
    let out = args.out.clone().unwrap_or_else(|| dir.join("vtk"));
    let sources = sources(&dir, &args.runs)?;
    let made = missing_ancestors(&out);
    std::fs::create_dir_all(&out)
        .map_err(|e| Error::Failed(format!("cannot make {}: {e}", out.display())))?;
    // what exports of gone processes of this host left in `out` (a live export's stays)
    let _ = record::clear_dead_staging_in(&out, ".");
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    // one bar over the frames of the run being converted (drawn on a terminal only)
    let bar = ProgressBar::with_draw_target(
        None,
        if args.quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        },
    );
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{elapsed_precise}] {bar:30} {pos}/{len} frames")
            .expect("static template"),
    );
    let result = (|| {
        for s in &sources {
            let stage = out.join(format!(".{}.{}{PARTIAL}", s.id, std::process::id()));
            let _ = std::fs::remove_dir_all(&stage);
            std::fs::create_dir(&stage)
                .map_err(|e| Error::Failed(format!("cannot make {}: {e}", stage.display())))?;
            staged.push((stage.clone(), out.join(&s.id)));
            bar.set_prefix(format!("{} {}", &s.id[..8], s.label));
            let (n, points, triangles) = convert(s, &stage, &bar)?;
            bar.suspend(|| {
                eprintln!(
                    "export: {} {}: {n} frame{} ({points} points, {triangles} triangles in the last)",
                    s.id,
                    s.label,
                    if n == 1 { "" } else { "s" }
                )
            });
        }
        Ok(())
    })();
    bar.finish_and_clear();
    if let Err(e) = result {
        for (stage, _) in &staged {
            let _ = std::fs::remove_dir_all(stage);
        }
        for d in made.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
        return Err(e);
    }
    for (stage, dest) in &staged {
        record::publish_dir(stage, dest).map_err(|e| {
            let _ = std::fs::remove_dir_all(stage);
            Error::Failed(format!("cannot publish {}: {e}", dest.display()))
        })?;
    }
    eprintln!(
        "export: {} run{} under {} (open <run id>/{PVD} in ParaView)",
        sources.len(),
        if sources.len() == 1 { "" } else { "s" },
        out.display()
    );
    Ok(())
}

/// The runs asked for (every run folder of `dir` with a run.json when none is named), each
/// checked: a readable run.json with the mesh's parameters, and a frames.parquet. Every problem
/// is reported, not only the first.
fn sources(dir: &Path, ids: &[String]) -> Result<Vec<Source>, Error> {
    let mut problems = Vec::new();
    let mut chosen: Vec<String> = Vec::new();
    if ids.is_empty() {
        let dirs = crate::analysis::run_dirs(dir).map_err(Error::bad)?;
        for d in dirs {
            let name = d.file_name().unwrap_or_default().to_string_lossy();
            let id = name.trim_start_matches("run_id=");
            if !is_run_id(id) {
                eprintln!("export: skipping {}: not a run id", d.display());
            } else if !d.join(record::RUN_JSON).exists() {
                eprintln!(
                    "export: skipping {}: no run.json ({})",
                    d.display(),
                    record::run_state(&d).name()
                );
            } else {
                chosen.push(id.to_string());
            }
        }
        if chosen.is_empty() {
            return Err(Error::bad(format!(
                "{}: no finished run (no run_id=*/run.json) to export",
                dir.display()
            )));
        }
    } else {
        for id in ids {
            if !is_run_id(id) {
                problems.push(format!(
                    "--run {id:?}: a run id is 16 hex digits (as `harness expand` lists them)"
                ));
            } else if !chosen.contains(id) {
                chosen.push(id.clone());
            }
        }
    }
    let mut out = Vec::new();
    for id in chosen {
        match source(dir, &id) {
            Ok(s) => out.push(s),
            Err(e) => problems.push(e),
        }
    }
    if problems.is_empty() {
        Ok(out)
    } else {
        Err(Error::BadInput(problems))
    }
}

fn source(dir: &Path, id: &str) -> Result<Source, String> {
    let run = dir.join(format!("run_id={id}"));
    let json = run.join(record::RUN_JSON);
    if !json.exists() {
        return Err(if run.is_dir() {
            format!(
                "{}: no such run: the run has not finished ({})",
                json.display(),
                record::run_state(&run).name()
            )
        } else {
            format!("{}: no such run", run.display())
        });
    }
    let rec: RunRecord = record::run_json::read(&json)?;
    let walls = Walls::of_run(&rec, &json)?;
    let frames = run.join("frames.parquet");
    if !frames.exists() {
        return Err(format!(
            "{}: no frames: the run recorded no frames.parquet",
            frames.display()
        ));
    }
    Ok(Source {
        id: id.to_string(),
        label: rec.label.clone(),
        frames,
        walls,
    })
}

/// Writes one run's frames and its collection into `stage`, each file through `record::publish`
/// (a temporary name, synced, renamed); the frame count, and the points and triangles of the
/// last frame.
fn convert(s: &Source, stage: &Path, bar: &ProgressBar) -> Result<(usize, usize, usize), Error> {
    let frames = frames::read(&s.frames).map_err(Error::bad)?;
    if frames.is_empty() {
        return Err(Error::bad(format!(
            "{}: no frames (the run's recording.frames asked for none)",
            s.frames.display()
        )));
    }
    let triangles = s.walls.triangles();
    let write = |name: &str, text: String| {
        let path = stage.join(name);
        record::publish(&path, |file| file.write_all(text.as_bytes()))
            .map_err(|e| Error::Failed(format!("cannot write {}: {e}", path.display())))
    };
    bar.set_length(frames.len() as u64);
    bar.set_position(0);
    let mut datasets = Vec::new();
    let mut last = (0, 0);
    for f in &frames {
        s.walls
            .check(f)
            .map_err(|e| Error::bad(format!("{}: {e}", s.frames.display())))?;
        let pd = poly_data(f, &triangles);
        pd.check()
            .map_err(|e| Error::bad(format!("{}: frame {}: {e}", s.frames.display(), f.index)))?;
        let name = frame_file(f.index);
        write(&name, pd.to_vtp())?;
        datasets.push((f.t_s, name));
        last = (pd.points.len(), pd.triangles.len());
        bar.inc(1);
    }
    // the index last: a staging folder with a frames.pvd has all its frames
    write(PVD, crate::record::vtk::pvd(&datasets))?;
    Ok((frames.len(), last.0, last.1))
}

/// One frame as PolyData: the wall's triangles and the fluid's vertices over all the points, with
/// `cell`, `kind` (0 wall, 1 fluid) and every optional column of the frame as point data
/// (velocity as the vector `v_m_s`; a null, such as a wall particle's density, as NaN).
fn poly_data(f: &Frame, triangles: &[[u32; 3]]) -> PolyData {
    let n = f.x.len();
    let mut point_data = vec![
        PointArray {
            name: "cell".into(),
            components: 1,
            values: Values::I32(f.cell.iter().map(|&c| c as i32).collect()),
        },
        PointArray {
            name: "kind".into(),
            components: 1,
            values: Values::U8((0..n).map(|k| u8::from(k >= f.n_wall)).collect()),
        },
    ];
    let scalar = |name: &str, v: &[f64]| PointArray {
        name: name.into(),
        components: 1,
        values: Values::F64(v.to_vec()),
    };
    for (field, cols) in FRAME_FIELDS {
        let present: Vec<&[f64]> = cols.iter().filter_map(|c| f.column(c.name)).collect();
        if *field == "velocity" && present.len() == 3 {
            point_data.push(PointArray {
                name: "v_m_s".into(),
                components: 3,
                values: Values::F64(
                    (0..n)
                        .flat_map(|k| [present[0][k], present[1][k], present[2][k]])
                        .collect(),
                ),
            });
        } else {
            for c in cols.iter() {
                if let Some(v) = f.column(c.name) {
                    point_data.push(scalar(c.name, v));
                }
            }
        }
    }
    PolyData {
        points: f.x.clone(),
        verts: (f.n_wall as u32..n as u32).collect(),
        triangles: triangles.to_vec(),
        point_data,
    }
}

/// `path` and those of its ancestors that do not exist yet, outermost first: what
/// `create_dir_all` makes, and a refused export removes again.
fn missing_ancestors(path: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = path
        .ancestors()
        .take_while(|p| !p.as_os_str().is_empty() && !p.exists())
        .map(Path::to_path_buf)
        .collect();
    v.reverse();
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_ids_are_16_lower_hex_digits() {
        assert!(is_run_id("0123456789abcdef"));
        for bad in [
            "",
            "0123456789abcde",
            "0123456789abcdef0",
            "0123456789ABCDEF",
            "../../etc/passwd",
            "0123456789abcde/",
            "..3456789abcdef0",
        ] {
            assert!(!is_run_id(bad), "{bad}");
        }
    }

    #[test]
    fn missing_ancestors_are_listed_outermost_first() {
        let tmp = tempfile::tempdir().unwrap();
        let p = tmp.path().join("a/b/c");
        assert_eq!(
            missing_ancestors(&p),
            vec![tmp.path().join("a"), tmp.path().join("a/b"), p.clone()]
        );
        assert!(missing_ancestors(tmp.path()).is_empty());
    }
}
