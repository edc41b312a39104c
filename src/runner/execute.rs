//! One run of a plan: simulate, then publish its records. While it runs, the run's folder holds
//! only `running.json`; the records (the tables, then `run.json`, whose `status` says the run is
//! over) are written into a staging folder beside it, which then replaces the run's folder in one
//! rename (`record::publish_dir`). A run killed at any moment leaves nothing a reader could
//! mistake for a finished one, and no table of an unfinished run.

use crate::manifest::{FrameField, FrameTime, RunSpec};
use crate::model::drying::{Boundary, CellState, Observer, Resume, StateOutcome};
use crate::model::inflation::Sample;
use crate::model::measure::morphometry::Outline;
use crate::model::system::System;
use crate::record::checkpoint::{self, system::Snapshot};
use crate::record::rows::{ShapeId, ShapeRow, StateRow};
use crate::record::run_json::finite;
use crate::record::schemas::{FRAME_FIELDS, FRAMES, SERIES, SHAPES, STATES};
use crate::record::table::{Table, Values};
use crate::record::{self, RUNNING, RunRecord, RunStatus, Running, Summary, lock, provenance};
use crate::runner::single::{self, RunError};
use crate::runner::{fresh, interrupt};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

#[derive(Clone, Debug)]
pub struct Execution {
    pub status: RunStatus,
    pub reason: Option<String>,
    /// The summary (as `harness simulate --summary json` prints it); none when the run failed.
    pub summary: Option<Summary>,
}

/// What the caller is told while a run goes on.
pub type Progress<'a> = &'a (dyn Fn(&Sample) + Sync);

pub struct Context<'a> {
    pub experiment: &'a str,
    pub manifest: &'a Path,
    pub out: &'a Path,
    pub threads: usize,
    pub jobs: usize,
    /// Leave the run's checkpoint once its records are published (`--keep-checkpoints`).
    pub keep_checkpoints: bool,
}

pub fn run_dir(ctx: &Context, spec: &RunSpec) -> PathBuf {
    record::run_dir(ctx.out, ctx.experiment, &spec.id)
}

/// Runs `spec` on its own pool of `ctx.threads` threads and writes its records.
pub fn execute(ctx: &Context, spec: &RunSpec, progress: Progress) -> Execution {
    let dir = run_dir(ctx, spec);
    let staged = record::staging_dir(ctx.out, ctx.experiment, &spec.id);
    let started_at = provenance::now_rfc3339();
    let clock = Instant::now();
    if let Err(e) = prepare(ctx, spec, &dir, &staged, &started_at) {
        return failed(format!("cannot prepare {}: {e}", dir.display()));
    }
    record::kill_point("prepared");
    let tids = Arc::new(Mutex::new(Vec::new()));
    let tids_in = tids.clone();
    let pool = match rayon::ThreadPoolBuilder::new()
        .num_threads(ctx.threads.max(1))
        .start_handler(move |_| {
            if let Some(t) = provenance::thread_id() {
                tids_in.lock().expect("tid list").push(t);
            }
        })
        .build()
    {
        Ok(p) => p,
        Err(e) => return failed(format!("cannot start {} threads: {e}", ctx.threads)),
    };
    let metadata = metadata(ctx, spec);
    let ckpt = checkpoint::path(ctx.out, ctx.experiment, &spec.id);
    let shared = fresh::key(spec).map(|k| (fresh::path(ctx.out, ctx.experiment, &k), k));
    let files = Files {
        own: &ckpt,
        fresh: shared.as_ref().map(|(p, k)| (p.as_path(), k.as_str())),
    };
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pool.install(|| simulate_and_record(spec, &staged, files, &metadata, progress))
    }));
    let cpu: f64 = tids
        .lock()
        .map(|t| t.iter().map(|&id| provenance::thread_cpu_seconds(id)).sum())
        .unwrap_or(0.0);
    drop(pool);
    let exec = match result {
        Ok(Ok(e)) => e,
        Ok(Err(msg)) => failed(msg),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panic".into());
            failed(format!("panicked: {msg}"))
        }
    };
    if let Some(signal) = interrupt::requested()
        && exec.status == RunStatus::Stopped
    {
        // asked to stop (a Slurm task near its time limit): nothing is published, the run is
        // left as a killed one is (its running.json, its checkpoint), and the next `harness
        // run` or submission resumes it from the checkpoint it wrote at the signal
        let _ = std::fs::remove_dir_all(&staged);
        let resumes = if ckpt.exists() {
            "the next harness run or submission resumes it from its checkpoint"
        } else {
            "no checkpoint yet (still inflating): the next harness run or submission starts it over"
        };
        return Execution {
            status: RunStatus::Stopped,
            reason: Some(format!(
                "interrupted by {}, not finished: {resumes}",
                interrupt::name(signal)
            )),
            summary: None,
        };
    }
    let record = RunRecord {
        schema_version: crate::manifest::id::SCHEMA_VERSION,
        run_id: spec.id.clone(),
        label: spec.label.clone(),
        experiment: ctx.experiment.to_string(),
        manifest: ctx.manifest.display().to_string(),
        scene: spec.scene,
        protocol: spec.protocol,
        material: spec.material.name().to_string(),
        ablation: spec.ablation.clone(),
        varying: spec.varying.iter().cloned().collect(),
        params: spec
            .params
            .entries()
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
        recording: spec.recording.clone(),
        code_version: provenance::CODE_VERSION.to_string(),
        git_rev: provenance::GIT_REV.to_string(),
        git_dirty: provenance::GIT_DIRTY == "true",
        host: provenance::host(),
        threads: ctx.threads,
        jobs: ctx.jobs,
        started_at,
        ended_at: provenance::now_rfc3339(),
        wall_seconds: clock.elapsed().as_secs_f64(),
        cpu_seconds: cpu,
        terms: exec.summary.as_ref().map(|s| s.terms.clone()),
        summary: exec.summary.clone(),
        status: exec.status,
        reason: exec.reason.clone(),
    };
    if let Err(e) = record::run_json::write(&staged.join(record::RUN_JSON), &record) {
        let _ = std::fs::remove_dir_all(&staged);
        return failed(format!("cannot write run.json: {e}"));
    }
    // the in-progress folder (running.json) goes with the swap
    if let Err(e) = record::publish_dir(&staged, &dir) {
        let _ = std::fs::remove_dir_all(&staged);
        return failed(format!("cannot publish {}: {e}", dir.display()));
    }
    // the run is over (whatever its status): its checkpoint has nothing left to resume. A kill
    // before this leaves one beside a finished run, which `clear_finished_checkpoints` removes
    if !ctx.keep_checkpoints {
        let _ = checkpoint::remove(&ckpt);
    }
    exec
}

/// Removes the checkpoints of an experiment's runs that are over (their run.json published) and
/// that no live process holds: what a run killed between publishing its records and removing
/// its checkpoint left.
pub fn clear_finished_checkpoints(out: &Path, experiment: &str) {
    let dir = record::experiment_dir(out, experiment).join(checkpoint::DIR);
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(id) = name
            .strip_prefix("run_id=")
            .and_then(|n| n.strip_suffix(".ckpt"))
        else {
            continue;
        };
        let run = record::run_dir(out, experiment, id);
        if record::is_run_id(id)
            && matches!(record::run_state(&run), record::RunState::Ended(..))
            && !lock::is_held(&run)
        {
            let _ = checkpoint::remove(&e.path());
        }
    }
}

/// Clears what an interrupted attempt left (its folder and its staging), marks the run as
/// running, and makes the empty staging folder.
fn prepare(
    ctx: &Context,
    spec: &RunSpec,
    dir: &Path,
    staged: &Path,
    started_at: &str,
) -> std::io::Result<()> {
    if dir.exists() {
        std::fs::remove_dir_all(dir)?;
    }
    record::clear_staging(ctx.out, ctx.experiment, &spec.id)?;
    std::fs::create_dir_all(dir)?;
    let running = Running {
        pid: std::process::id(),
        pid_start: provenance::process_start(std::process::id()),
        host: provenance::host(),
        started_at: started_at.to_string(),
    };
    record::run_json::write(&dir.join(RUNNING), &running)?;
    std::fs::create_dir_all(staged)
}

fn failed(reason: String) -> Execution {
    Execution {
        status: RunStatus::Failed,
        reason: Some(reason),
        summary: None,
    }
}

fn metadata(ctx: &Context, spec: &RunSpec) -> Vec<(String, String)> {
    let params: serde_json::Map<String, Value> = spec
        .params
        .entries()
        .into_iter()
        .map(|(k, v)| (k.to_string(), Value::String(v)))
        .collect();
    vec![
        ("cellsph.run_id".into(), spec.id.clone()),
        ("cellsph.label".into(), spec.label.clone()),
        ("cellsph.experiment".into(), ctx.experiment.to_string()),
        (
            "cellsph.schema_version".into(),
            crate::manifest::id::SCHEMA_VERSION.to_string(),
        ),
        ("cellsph.params".into(), Value::Object(params).to_string()),
        ("cellsph.git_rev".into(), provenance::GIT_REV.to_string()),
    ]
}

/// Frame columns for the fields a recording asks for.
fn frame_schema(fields: &[FrameField]) -> Vec<crate::record::table::ColumnDoc> {
    let mut s = FRAMES.to_vec();
    for f in fields {
        if let Some((_, cols)) = FRAME_FIELDS.iter().find(|(n, _)| *n == f.name()) {
            s.extend_from_slice(cols);
        }
    }
    s
}

/// The rows of `states.parquet`: per state, one per cell and (for an aggregate) one with `cell`
/// null holding the mean over the cells. Ratios are to the same cell's fresh state.
pub fn state_rows(run_id: &str, states: &[StateOutcome]) -> Vec<StateRow> {
    let Some(fresh) = states.first() else {
        return Vec::new();
    };
    let mut rows = Vec::new();
    for st in states {
        let cells: Vec<StateRow> = st
            .cells
            .iter()
            .zip(&fresh.cells)
            .map(|(c, c0)| cell_row(run_id, st, c, c0))
            .collect();
        let mean = (cells.len() > 1).then(|| StateRow::mean_of(&cells));
        rows.extend(cells);
        rows.extend(mean);
    }
    rows
}

/// The rows of `shapes.parquet`: per state and outline ([`Outline::ALL`] order), one per cell
/// and (for an aggregate) one with `cell` null holding the mean over the cells. Ratios are to the
/// same cell's and outline's fresh state.
pub fn shape_rows(run_id: &str, states: &[StateOutcome]) -> Vec<ShapeRow> {
    let Some(fresh) = states.first() else {
        return Vec::new();
    };
    let mut rows = Vec::new();
    for st in states {
        for (k, outline) in Outline::ALL.iter().enumerate() {
            let cells: Vec<ShapeRow> = st
                .cells
                .iter()
                .zip(&fresh.cells)
                .map(|(c, c0)| {
                    let id = ShapeId {
                        run_id,
                        state: st.index as u64,
                        x_over_x0_target: st.x_target,
                        x_over_x0: finite(c.x_over_x0),
                        cell: Some(c.cell as u64),
                        outline: outline.name(),
                    };
                    ShapeRow::new(id, &c.morphometry[k], &c0.morphometry[k])
                })
                .collect();
            let mean = (cells.len() > 1).then(|| ShapeRow::mean_of(&cells));
            rows.extend(cells);
            rows.extend(mean);
        }
    }
    rows
}

/// The row of cell `c` in state `st` (`c0`: the same cell's fresh state).
fn cell_row(run_id: &str, st: &StateOutcome, c: &CellState, c0: &CellState) -> StateRow {
    let (sh, sh0, w) = (&c.shape, &c0.shape, &c.wrinkling);
    StateRow {
        run_id: run_id.to_string(),
        state: st.index as u64,
        x_over_x0_target: st.x_target,
        x_over_x0: finite(c.x_over_x0),
        turgor_target_pa: st.turgor_target_pa,
        osmotic_pa: finite(st.osmotic_pa),
        cell: Some(c.cell as u64),
        area_m2: finite(sh.area),
        perimeter_m: finite(sh.perimeter),
        diameter_m: finite(sh.diameter),
        roundness: finite(sh.roundness),
        area_ratio: finite(sh.area / sh0.area),
        diameter_ratio: finite(sh.diameter / sh0.diameter),
        roundness_ratio: finite(sh.roundness / sh0.roundness),
        mce_percent: finite(c.summary.mce_percent),
        mean_pressure_pa: finite(c.summary.mean_pressure_pa),
        fluid_mass_kg: finite(c.summary.fluid_mass_kg),
        transferred_mass_kg: finite(c.transferred_mass_kg),
        volume_m3: finite(c.summary.volume_m3),
        wall_area_m2: finite(c.summary.wall_area_m2),
        fluid_volume_ratio: finite(c.fluid_volume_ratio),
        min_neighbours: Some(c.min_neighbours as u64),
        min_fluid_distance_m: finite(c.min_fluid_distance_m),
        cavitated: c.cavitated,
        radial_spread: finite(w.radial_spread),
        dihedral_deviation_rad: finite(w.dihedral_deviation_rad),
        hull_area_ratio: finite(w.hull_area_ratio),
        concave_fraction: finite(w.concave_fraction),
        concave_fraction_ratio: finite(w.concave_fraction / c0.wrinkling.concave_fraction),
        self_intersections: w.self_intersections as u64,
        steady: st.steady,
        time_to_steady_s: st.time_to_steady_s,
        t_s: st.t_s,
        wall_seconds: st.wall_seconds,
    }
}

/// Appends one frame of every particle to `t`.
fn push_frame(t: &mut Table, run_id: &str, frame: u64, sys: &System, fields: &[FrameField]) {
    let s = &sys.state;
    let (nw, nf) = (s.n_wall(), s.n_fluid());
    let n = nw + nf;
    let pos = |i: usize| {
        if i < nw {
            s.wall.x[i]
        } else {
            s.fluid.x[i - nw]
        }
    };
    let vel = |i: usize| {
        if i < nw {
            s.wall.v[i]
        } else {
            s.fluid.v[i - nw]
        }
    };
    let fluid = |i: usize, v: &[f64]| if i < nw { None } else { Some(v[i - nw]) };
    macro_rules! fill {
        ($col:literal, $values:ident, $f:expr) => {
            if let Values::$values(c) = t.col_mut($col) {
                c.extend((0..n).map($f));
            }
        };
    }
    fill!("run_id", Str, |_| Some(run_id.to_string()));
    fill!("frame", U64, |_| Some(frame));
    fill!("t_s", F64, |_| Some(s.t));
    fill!("particle", U64, |i| Some(
        if i < nw { i } else { i - nw } as u64
    ));
    fill!("cell", U64, |i| Some(if i < nw {
        s.wall.cell[i]
    } else {
        s.fluid.cell[i - nw]
    } as u64));
    fill!("kind", Str, |i| Some(
        if i < nw { "wall" } else { "fluid" }.to_string()
    ));
    fill!("x_m", F64, |i| Some(pos(i).x));
    fill!("y_m", F64, |i| Some(pos(i).y));
    fill!("z_m", F64, |i| Some(pos(i).z));
    for f in fields {
        match f {
            FrameField::Velocity => {
                fill!("vx_m_s", F64, |i| Some(vel(i).x));
                fill!("vy_m_s", F64, |i| Some(vel(i).y));
                fill!("vz_m_s", F64, |i| Some(vel(i).z));
            }
            FrameField::Density => fill!("rho_kg_m3", F64, |i| fluid(i, &s.fluid.rho)),
            FrameField::Pressure => fill!("p_pa", F64, |i| fluid(i, &s.fluid.p)),
            FrameField::Mass => fill!("m_kg", F64, |i| if i < nw {
                Some(s.wall.mass)
            } else {
                Some(s.fluid.m[i - nw])
            }),
            FrameField::SmoothingLength => fill!("h_m", F64, |i| fluid(i, &s.fluid.h)),
        }
    }
}

/// The observer of a run: every sample a series row (and the progress bar), and the frames the
/// recording asks for at their times and at every measured state; a checkpoint at every
/// boundary between states.
struct Recorder<'a> {
    spec: &'a RunSpec,
    progress: Progress<'a>,
    series: Table,
    frames: Table,
    /// Frame times still to come [s], in order.
    pending: Vec<f64>,
    at_states: bool,
    frame_no: u64,
    /// A series row that did not fit the schema (ends the run).
    bad_row: Option<String>,
    /// Where the run's checkpoint goes (and its fresh state is shared), and what became of the
    /// last write that failed (the run goes on without it: a full disk costs the resume, not the
    /// run).
    checkpoint: Files<'a>,
    checkpoint_error: Option<String>,
}

/// A run's checkpoint, and where the fresh state of its key is shared (runner/fresh.rs).
#[derive(Clone, Copy)]
struct Files<'a> {
    own: &'a Path,
    fresh: Option<(&'a Path, &'a str)>,
}

impl<'a> Recorder<'a> {
    /// A recorder with no rows yet.
    fn new(spec: &'a RunSpec, progress: Progress<'a>, checkpoint: Files<'a>) -> Recorder<'a> {
        let frame_times = &spec.recording.frames;
        let mut pending: Vec<f64> = frame_times
            .iter()
            .filter_map(|f| match f {
                FrameTime::Start => Some(0.0),
                FrameTime::At(t) => Some(*t),
                FrameTime::End | FrameTime::States => None,
            })
            .collect();
        pending.sort_by(f64::total_cmp);
        pending.dedup();
        Recorder {
            spec,
            progress,
            series: Table::new(SERIES),
            frames: Table::new(&frame_schema(&spec.recording.fields)),
            pending,
            at_states: frame_times.contains(&FrameTime::States),
            frame_no: 0,
            bad_row: None,
            checkpoint,
            checkpoint_error: None,
        }
    }

    /// The run's checkpoint, checked and read into this recorder (its rows and frame
    /// bookkeeping) and what the protocol resumes from; `Err` says why a checkpoint there was
    /// refused (then it is removed and the run starts over).
    fn restore(&mut self) -> Result<Option<(Snapshot, Resume)>, String> {
        let Some((_, payload)) = checkpoint::read(self.checkpoint.own, &self.spec.id)? else {
            return Ok(None);
        };
        let frames = Table::new(&frame_schema(&self.spec.recording.fields));
        let c = checkpoint::decode(&payload, Table::new(SERIES), frames)?;
        Ok(Some(self.take(c)))
    }

    /// The fresh state another run of this run's key shared, read into this recorder, and a note
    /// saying so; none when there is none, or it was refused (the note says why; the run then
    /// inflates itself).
    fn borrow(&mut self) -> (Option<(Snapshot, Resume)>, Option<String>) {
        let Some((path, key)) = self.checkpoint.fresh else {
            return (None, None);
        };
        let frames = Table::new(&frame_schema(&self.spec.recording.fields));
        match fresh::borrow(path, key, &self.spec.id, frames) {
            Ok(None) => (None, None),
            Ok(Some((c, lender))) => (
                Some(self.take(c)),
                Some(format!("took its fresh state from run {lender} ({key})")),
            ),
            Err(why) => (
                None,
                Some(format!(
                    "the shared fresh state {key} was refused ({why}): inflated"
                )),
            ),
        }
    }

    /// Takes a checkpoint's rows and frame bookkeeping; what the protocol resumes from.
    fn take(&mut self, c: checkpoint::Contents) -> (Snapshot, Resume) {
        self.series = c.series;
        self.frames = c.frames;
        self.pending = c.pending;
        self.frame_no = c.frame_no;
        (c.system, c.resume)
    }
}

impl Recorder<'_> {
    fn frame(&mut self, sys: &System) {
        let fields = &self.spec.recording.fields;
        push_frame(&mut self.frames, &self.spec.id, self.frame_no, sys, fields);
        self.frame_no += 1;
    }
}

impl Observer for Recorder<'_> {
    fn sample(&mut self, s: &Sample, sys: &System) -> bool {
        let mut row = serde_json::to_value(s).expect("sample serialises");
        row["run_id"] = Value::String(self.spec.id.clone());
        if let Err(e) = self.series.push_json(&row) {
            self.bad_row = Some(format!("a series row: {e}"));
            return false;
        }
        if s.cell == 0 {
            while self
                .pending
                .first()
                .is_some_and(|&t| s.t_s >= t * (1.0 - 1e-9))
            {
                self.pending.remove(0);
                self.frame(sys);
            }
            (self.progress)(s);
        }
        true
    }

    fn state(&mut self, _state: &StateOutcome, sys: &System) {
        if self.at_states {
            self.frame(sys);
        }
    }

    fn interrupted(&mut self) -> Option<String> {
        interrupt::requested().map(|s| format!("interrupted by {}", interrupt::name(s)))
    }

    fn boundary(&mut self, at: &Boundary, sys: &System) {
        let rec = checkpoint::Recorded {
            series: &self.series,
            frames: &self.frames,
            pending: &self.pending,
            frame_no: self.frame_no,
        };
        let payload = checkpoint::encode(sys, at, &rec);
        let progress = checkpoint::Progress {
            measured: at.out.states.len() as u32,
            states: self.spec.params.dryness_states.len() as u32,
            nth: at.inside.as_ref().map_or(0, |s| s.nth as u32),
            t_s: sys.state.t,
            step: sys.state.step,
        };
        let written = checkpoint::write(self.checkpoint.own, &self.spec.id, &progress, &payload);
        if let Err(e) = written {
            self.checkpoint_error = Some(format!(
                "a checkpoint at step {} was not written: {e}",
                progress.step
            ));
        }
        // the boundary after the fresh state: shared with the runs of the same key
        if let Some((path, key)) = self.checkpoint.fresh
            && at.out.states.len() == 1
            && at.inside.is_none()
            && let Err(e) = fresh::lend(path, key, &progress, &payload)
        {
            self.checkpoint_error = Some(format!("the fresh state was not shared: {e}"));
        }
    }
}

fn simulate_and_record(
    spec: &RunSpec,
    dir: &Path,
    files: Files,
    metadata: &[(String, String)],
    progress: Progress,
) -> Result<Execution, String> {
    let threads = rayon::current_num_threads();
    let frame_times = &spec.recording.frames;
    let ckpt = files.own;
    checkpoint::remove_partials(ckpt);
    let mut notes = Vec::new();
    let mut rec = Recorder::new(spec, progress, files);
    // a checkpoint refused (unreadable, or not fitting the scene) is removed and the run starts
    // over with an empty recorder, saying why
    let start_over = |why: String, notes: &mut Vec<String>| {
        *notes = vec![format!("its checkpoint was refused ({why}): started over")];
        let _ = checkpoint::remove(ckpt);
        Recorder::new(spec, progress, files)
    };
    let from = rec.restore().unwrap_or_else(|why| {
        rec = start_over(why, &mut notes);
        None
    });
    let from = if let Some((snapshot, _)) = &from {
        let (t, step) = snapshot.time();
        notes.push(format!(
            "resumed from its checkpoint at step {step}, t = {:.4} us",
            t * 1e6
        ));
        from
    } else {
        // no checkpoint of its own: the fresh state another run of its key shared, if any
        let (borrowed, note) = rec.borrow();
        notes.extend(note);
        borrowed
    };
    let run = |rec: &mut Recorder, from| {
        single::run_from(&spec.params, spec.scene, spec.protocol, threads, rec, from)
    };
    let mut res = match run(&mut rec, from) {
        Ok(r) => r,
        Err(RunError::Invalid(errs)) => return Err(errs.join("; ")),
        Err(RunError::Misfit(why)) => {
            rec = start_over(why, &mut notes);
            run(&mut rec, None).map_err(|e| format!("{e:?}"))?
        }
    };
    res.warnings.extend(notes);
    res.warnings.extend(rec.checkpoint_error.take());
    if let Some(e) = rec.bad_row.take() {
        return Err(e);
    }
    if frame_times.contains(&FrameTime::End) {
        rec.frame(&res.system);
    }
    let Recorder { series, frames, .. } = rec;
    let mut states = Table::new(STATES);
    for row in state_rows(&spec.id, &res.states) {
        states
            .push_row(&row)
            .map_err(|e| format!("a states row: {e}"))?;
    }
    let mut shapes = Table::new(SHAPES);
    for row in shape_rows(&spec.id, &res.states) {
        shapes
            .push_row(&row)
            .map_err(|e| format!("a shapes row: {e}"))?;
    }
    let io = |e: std::io::Error, what: &str| format!("cannot write {what}: {e}");
    frames
        .write_parquet(&dir.join("frames.parquet"), metadata)
        .map_err(|e| io(e, "frames.parquet"))?;
    series
        .write_parquet(&dir.join("series.parquet"), metadata)
        .map_err(|e| io(e, "series.parquet"))?;
    states
        .write_parquet(&dir.join("states.parquet"), metadata)
        .map_err(|e| io(e, "states.parquet"))?;
    shapes
        .write_parquet(&dir.join("shapes.parquet"), metadata)
        .map_err(|e| io(e, "shapes.parquet"))?;
    Ok(Execution {
        status: res.status(),
        reason: res.reason(),
        summary: Some(res.summary()),
    })
}
