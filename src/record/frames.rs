//! Reading `frames.parquet` back, frame by frame (what `harness export` converts and `harness
//! report` draws): the columns of `schemas::FRAMES` and whichever optional columns of
//! `schemas::FRAME_FIELDS` the file has; and the wall meshes a run's frames are on ([`Walls`]).

use super::RunRecord;
use super::schemas::{FRAME_FIELDS, FRAMES};
use crate::model::geometry::Mesh;
use arrow::array::{Array, Float64Array, RecordBatchReader, StringArray, UInt64Array};
use arrow::record_batch::RecordBatch;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::Path;

/// One frame: its wall particles (by particle index), then its fluid particles.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The `frame` column.
    pub index: u64,
    pub t_s: f64,
    /// How many of the points are wall particles (they come first).
    pub n_wall: usize,
    pub cell: Vec<u64>,
    pub x: Vec<[f64; 3]>,
    /// The optional columns the file has, in the order of `FRAME_FIELDS`, nulls as NaN.
    pub columns: Vec<(&'static str, Vec<f64>)>,
}

impl Frame {
    pub fn n_fluid(&self) -> usize {
        self.x.len() - self.n_wall
    }

    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// The wall meshes of a run's frames. The triangles are not recorded: a cell's wall particles are
/// the vertices of the run's own mesh, rebuilt from its `n-wall` and `cell-radius`, cell after
/// cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walls {
    /// Wall particles per cell (`n-wall`).
    pub n_wall: usize,
    /// The cells of the run's scene.
    pub n_cells: usize,
    pub cell_radius_m: f64,
}

impl Walls {
    /// The walls of the run whose record `rec` was read from `json` (named in errors).
    pub fn of_run(rec: &RunRecord, json: &Path) -> Result<Walls, String> {
        let param = |key: &str| -> Result<&String, String> {
            rec.params
                .get(key)
                .ok_or(format!("{}: params has no `{key}`", json.display()))
        };
        let n_wall: usize = param("n-wall")?
            .parse()
            .map_err(|e| format!("{}: params `n-wall`: {e}", json.display()))?;
        let cell_radius_m: f64 = param("cell-radius")?
            .parse()
            .map_err(|e| format!("{}: params `cell-radius`: {e}", json.display()))?;
        if n_wall < 4 || !cell_radius_m.is_finite() || cell_radius_m <= 0.0 {
            return Err(format!(
                "{}: n-wall = {n_wall}, cell-radius = {cell_radius_m} m make no closed wall mesh",
                json.display()
            ));
        }
        Ok(Walls {
            n_wall,
            n_cells: rec.scene.n_cells(),
            cell_radius_m,
        })
    }

    /// The outward triangles of every cell's wall, over the frame's point indices.
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        let mesh = Mesh::fibonacci_sphere(self.n_wall, self.cell_radius_m);
        (0..self.n_cells)
            .flat_map(|c| {
                let offset = (c * self.n_wall) as u32;
                mesh.triangles.iter().map(move |t| t.map(|i| i + offset))
            })
            .collect()
    }

    /// Whether `f` is on these walls: `n-wall` x the scene's cells wall particles, particle `k`
    /// in cell `k / n-wall`, and every fluid particle in one of the cells.
    pub fn check(&self, f: &Frame) -> Result<(), String> {
        let (n_wall, n_cells) = (self.n_wall, self.n_cells);
        let cells = |n: usize| if n == 1 { "" } else { "s" };
        let want = n_wall * n_cells;
        if f.n_wall != want {
            return Err(format!(
                "frame {} has {} wall particles; run.json's n-wall = {n_wall} and its scene's {n_cells} cell{} make {want}: the frame is not of this run's mesh",
                f.index,
                f.n_wall,
                cells(n_cells)
            ));
        }
        if let Some(k) = (0..f.n_wall).find(|&k| f.cell[k] != (k / n_wall) as u64) {
            return Err(format!(
                "frame {}: wall particle {k} is in cell {}, not {} (each cell's wall is n-wall = {n_wall} particles, cell after cell)",
                f.index,
                f.cell[k],
                k / n_wall
            ));
        }
        if let Some(k) = (f.n_wall..f.x.len()).find(|&k| f.cell[k] >= n_cells as u64) {
            return Err(format!(
                "frame {}: fluid particle {} is in cell {}, and the run has {n_cells} cell{}",
                f.index,
                k - f.n_wall,
                f.cell[k],
                cells(n_cells)
            ));
        }
        Ok(())
    }
}

/// The rows of the file, column by column.
#[derive(Default)]
struct Rows {
    frame: Vec<u64>,
    t_s: Vec<f64>,
    particle: Vec<u64>,
    cell: Vec<u64>,
    wall: Vec<bool>,
    x: Vec<[f64; 3]>,
    optional: Vec<(&'static str, Vec<f64>)>,
}

/// Reads every frame of `path`, in frame order. Errors name the file.
pub fn read(path: &Path) -> Result<Vec<Frame>, String> {
    read_frames(path).map_err(|e| format!("{}: {e}", path.display()))
}

fn read_frames(path: &Path) -> Result<Vec<Frame>, String> {
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| format!("not a Parquet file: {e}"))?
        .build()
        .map_err(|e| e.to_string())?;
    let mut rows = Rows::default();
    let optional: Vec<&'static str> = {
        let schema = reader.schema();
        for c in FRAMES.iter().filter(|c| c.name != "run_id") {
            if schema.field_with_name(c.name).is_err() {
                return Err(format!("no column `{}`", c.name));
            }
        }
        FRAME_FIELDS
            .iter()
            .flat_map(|(_, cols)| cols.iter().map(|c| c.name))
            .filter(|n| schema.field_with_name(n).is_ok())
            .collect()
    };
    rows.optional = optional.iter().map(|n| (*n, Vec::new())).collect();
    for batch in reader {
        let batch = batch.map_err(|e| e.to_string())?;
        append(&mut rows, &batch)?;
    }
    group(rows)
}

fn append(rows: &mut Rows, b: &RecordBatch) -> Result<(), String> {
    let column = |name: &str| b.column_by_name(name).ok_or(format!("no column `{name}`"));
    let u64s = |name: &str| -> Result<Vec<u64>, String> {
        let a = column(name)?;
        let a = a
            .as_any()
            .downcast_ref::<UInt64Array>()
            .ok_or(format!("column `{name}` is not uint64"))?;
        if a.null_count() > 0 {
            return Err(format!("column `{name}` has nulls"));
        }
        Ok(a.values().to_vec())
    };
    // nulls as NaN
    let f64s = |name: &str| -> Result<Vec<f64>, String> {
        let a = column(name)?;
        let a = a
            .as_any()
            .downcast_ref::<Float64Array>()
            .ok_or(format!("column `{name}` is not float64"))?;
        Ok(a.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    };
    let kind = column("kind")?;
    let kind = kind
        .as_any()
        .downcast_ref::<StringArray>()
        .ok_or("column `kind` is not a string")?;
    for k in kind.iter() {
        rows.wall.push(match k {
            Some("wall") => true,
            Some("fluid") => false,
            other => return Err(format!("`kind` {other:?} is neither wall nor fluid")),
        });
    }
    rows.frame.extend(u64s("frame")?);
    rows.particle.extend(u64s("particle")?);
    rows.cell.extend(u64s("cell")?);
    let t = f64s("t_s")?;
    if t.iter().any(|t| !t.is_finite()) {
        return Err("column `t_s` has a null".into());
    }
    rows.t_s.extend(t);
    let (x, y, z) = (f64s("x_m")?, f64s("y_m")?, f64s("z_m")?);
    rows.x.extend((0..x.len()).map(|i| [x[i], y[i], z[i]]));
    for (name, v) in &mut rows.optional {
        v.extend(f64s(name)?);
    }
    Ok(())
}

/// The rows as frames: by frame index, wall before fluid, each kind by particle index, which
/// must run 0, 1, ... with no gap or repeat.
fn group(rows: Rows) -> Result<Vec<Frame>, String> {
    let mut order: Vec<usize> = (0..rows.frame.len()).collect();
    order.sort_by_key(|&i| (rows.frame[i], !rows.wall[i], rows.particle[i]));
    let mut frames = Vec::new();
    for chunk in order.chunk_by(|&a, &b| rows.frame[a] == rows.frame[b]) {
        let index = rows.frame[chunk[0]];
        let t_s = rows.t_s[chunk[0]];
        if let Some(&i) = chunk.iter().find(|&&i| rows.t_s[i] != t_s) {
            return Err(format!(
                "frame {index} has two times, {t_s} s and {} s",
                rows.t_s[i]
            ));
        }
        let n_wall = chunk.iter().filter(|&&i| rows.wall[i]).count();
        for (kind, part) in [("wall", &chunk[..n_wall]), ("fluid", &chunk[n_wall..])] {
            if let Some((k, &i)) = part
                .iter()
                .enumerate()
                .find(|&(k, &i)| rows.particle[i] != k as u64)
            {
                return Err(format!(
                    "frame {index}: {kind} particle {} where {k} should be (the {kind} particles are not 0..{})",
                    rows.particle[i],
                    part.len()
                ));
            }
        }
        frames.push(Frame {
            index,
            t_s,
            n_wall,
            cell: chunk.iter().map(|&i| rows.cell[i]).collect(),
            x: chunk.iter().map(|&i| rows.x[i]).collect(),
            columns: rows
                .optional
                .iter()
                .map(|(n, v)| (*n, chunk.iter().map(|&i| v[i]).collect()))
                .collect(),
        });
    }
    Ok(frames)
}
