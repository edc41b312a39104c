//! Checkpoints of drying runs: a run's whole state at a boundary between dryness states, from
//! which a killed run resumes (`runner::execute`), its records bit-identical to a run never
//! interrupted.
//!
//! One file per run, `<out>/<experiment>/.checkpoints/run_id=<id>.ckpt`, beside the staging
//! folders and outside them: staging is per attempt (a killed attempt's is cleared), a checkpoint
//! outlives the attempt that wrote it. Each one replaces the last through `record::publish` (a
//! temporary name, fsync, rename), so a kill while writing leaves the previous one whole. It is
//! removed once the run's records are published, whatever the run's status.
//!
//! The file: a header (magic, format version, record schema version, run id, the git revision
//! and dirty flag of the binary, how far the run got), the payload's length, the payload
//! (system.rs, outcome.rs), then the BLAKE3 hash of all that precedes it. A file that is cut
//! short, altered, of another format, run or binary is refused, and the run starts over.

pub mod codec;
pub mod outcome;
pub mod system;

use crate::model::drying::{Boundary, Resume};
use crate::model::system::System;
use crate::record::table::Table;
use crate::record::{self, experiment_dir, provenance};
use codec::{Dec, Enc, Res};
use std::io::Write;
use std::path::{Path, PathBuf};

pub const MAGIC: &[u8; 8] = b"CSPHCKPT";
/// Bumped whenever the payload changes: an older checkpoint is then refused, not misread.
pub const FORMAT: u32 = 1;
/// The folder of an experiment's checkpoints.
pub const DIR: &str = ".checkpoints";
const HASH: usize = 32;

/// `<out>/<experiment>/.checkpoints/run_id=<id>.ckpt`.
pub fn path(out: &Path, experiment: &str, id: &str) -> PathBuf {
    experiment_dir(out, experiment)
        .join(DIR)
        .join(format!("run_id={id}.ckpt"))
}

/// How far a run got when its checkpoint was written (read from the header alone).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// States measured, the fresh one included (1: the fresh state).
    pub measured: u32,
    /// The run's dryness states after the fresh one.
    pub states: u32,
    /// 0 at a boundary between states; n for the n-th checkpoint inside state `measured`.
    pub nth: u32,
    pub t_s: f64,
    pub step: u64,
}

/// What a checkpoint holds.
pub struct Contents {
    pub system: system::Snapshot,
    pub resume: Resume,
    /// The recorder's rows so far, and its frame bookkeeping (frame times still to come, the
    /// next frame's number).
    pub series: Table,
    pub frames: Table,
    pub pending: Vec<f64>,
    pub frame_no: u64,
}

/// The recorder's part of a checkpoint.
pub struct Recorded<'a> {
    pub series: &'a Table,
    pub frames: &'a Table,
    pub pending: &'a [f64],
    pub frame_no: u64,
}

/// The payload of a checkpoint at boundary `at`.
pub fn encode(sys: &System, at: &Boundary, rec: &Recorded) -> Vec<u8> {
    let mut e = Enc::default();
    system::encode(&mut e, sys);
    outcome::drying(&mut e, at.out);
    e.f64s(at.fresh);
    e.f64(at.wall_seconds);
    e.opt(at.inside.as_ref(), outcome::in_state);
    outcome::table(&mut e, rec.series);
    outcome::table(&mut e, rec.frames);
    e.f64s(rec.pending);
    e.u64(rec.frame_no);
    e.buf
}

/// Reads a payload [`encode`] wrote; `series` and `frames` are empty tables of the schemas the
/// recorder uses.
pub fn decode(bytes: &[u8], mut series: Table, mut frames: Table) -> Res<Contents> {
    let mut d = Dec::new(bytes);
    let system = system::decode(&mut d)?;
    let resume = Resume {
        out: outcome::read_drying(&mut d)?,
        fresh: d.f64s()?,
        wall_seconds: d.f64()?,
        inside: d.opt(outcome::read_in_state)?,
    };
    outcome::read_table(&mut d, &mut series)?;
    outcome::read_table(&mut d, &mut frames)?;
    let pending = d.f64s()?;
    let frame_no = d.u64()?;
    if !d.finished() {
        return Err("bytes left over after the payload".into());
    }
    if resume.out.states.is_empty() {
        return Err("no state measured".into());
    }
    Ok(Contents {
        system,
        resume,
        series,
        frames,
        pending,
        frame_no,
    })
}

fn header(e: &mut Enc, run_id: &str, p: &Progress, payload: usize) {
    e.buf.extend_from_slice(MAGIC);
    e.u32(FORMAT);
    e.u32(crate::manifest::id::SCHEMA_VERSION);
    e.str(run_id);
    e.str(provenance::GIT_REV);
    e.str(provenance::GIT_DIRTY);
    e.u32(p.measured);
    e.u32(p.states);
    e.u32(p.nth);
    e.f64(p.t_s);
    e.u64(p.step);
    e.usize(payload);
}

/// The header's fields after the magic, as read.
struct Header {
    format: u32,
    schema: u32,
    run_id: String,
    git_rev: String,
    git_dirty: String,
    progress: Progress,
    payload: usize,
}

fn read_header(d: &mut Dec) -> Res<Header> {
    let mut magic = [0u8; 8];
    for b in &mut magic {
        *b = d.u8()?;
    }
    if &magic != MAGIC {
        return Err("not a cellsph checkpoint".into());
    }
    Ok(Header {
        format: d.u32()?,
        schema: d.u32()?,
        run_id: d.str()?,
        git_rev: d.str()?,
        git_dirty: d.str()?,
        progress: Progress {
            measured: d.u32()?,
            states: d.u32()?,
            nth: d.u32()?,
            t_s: d.f64()?,
            step: d.u64()?,
        },
        payload: d.usize()?,
    })
}

/// Writes the checkpoint of run `run_id` at `path`, replacing the last one only once it is
/// whole on disk. Test hooks (`record::KILL_AT`): `checkpoint-torn:<k>` kills the process with
/// half of the checkpoint after k states were measured in its temporary file, `checkpoint:<k>`
/// just after it is renamed into place; `<k>.<n>` for the n-th inside state k.
pub fn write(path: &Path, run_id: &str, p: &Progress, payload: &[u8]) -> std::io::Result<()> {
    let label = match p.nth {
        0 => p.measured.to_string(),
        n => format!("{}.{n}", p.measured),
    };
    let mut e = Enc::default();
    header(&mut e, run_id, p, payload.len());
    let mut h = blake3::Hasher::new();
    h.update(&e.buf);
    h.update(payload);
    let hash = h.finalize();
    record::publish(path, |f| {
        let half = payload.len() / 2;
        f.write_all(&e.buf)?;
        f.write_all(&payload[..half])?;
        f.flush()?;
        record::kill_point(&format!("checkpoint-torn:{label}"));
        f.write_all(&payload[half..])?;
        f.write_all(hash.as_bytes())
    })?;
    record::kill_point(&format!("checkpoint:{label}"));
    Ok(())
}

/// The checkpoint at `path` of run `run_id`, checked whole: `Ok(None)` if there is none, an
/// error saying why if it is refused (cut short, altered, another format, run or binary).
pub fn read(path: &Path, run_id: &str) -> Result<Option<(Progress, Vec<u8>)>, String> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cannot read it: {e}")),
    };
    let Some(body) = bytes.len().checked_sub(HASH).map(|n| &bytes[..n]) else {
        return Err(format!("{} bytes, too short", bytes.len()));
    };
    if blake3::hash(body).as_bytes() != &bytes[body.len()..] {
        return Err("its checksum does not match (cut short or altered)".into());
    }
    let mut d = Dec::new(body);
    let h = read_header(&mut d)?;
    let this = (
        FORMAT,
        crate::manifest::id::SCHEMA_VERSION,
        provenance::GIT_REV,
        provenance::GIT_DIRTY,
    );
    if (h.format, h.schema, h.git_rev.as_str(), h.git_dirty.as_str()) != this {
        return Err(format!(
            "written by another binary (format {}, schema {}, git {} dirty {})",
            h.format, h.schema, h.git_rev, h.git_dirty
        ));
    }
    if h.run_id != run_id {
        return Err(format!("of run {}, not {run_id}", h.run_id));
    }
    let at = body.len() - d.rest();
    if body.len() - at != h.payload {
        return Err(format!(
            "a payload of {} bytes, not {}",
            body.len() - at,
            h.payload
        ));
    }
    Ok(Some((h.progress, body[at..].to_vec())))
}

/// How far the run got by its checkpoint's header, unchecked (for `harness status`; a resume
/// checks the whole file).
pub fn peek(path: &Path) -> Option<Progress> {
    let mut f = std::fs::File::open(path).ok()?;
    let mut head = vec![0u8; 512];
    let n = std::io::Read::read(&mut f, &mut head).ok()?;
    read_header(&mut Dec::new(&head[..n]))
        .ok()
        .map(|h| h.progress)
}

/// Removes the checkpoint at `path` and what killed writes of it left (`<name>.<pid>.partial`).
/// The caller owns the run (holds its lock), so no other process is writing them.
pub fn remove(path: &Path) -> std::io::Result<()> {
    match std::fs::remove_file(path) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    remove_partials(path);
    Ok(())
}

/// Removes the temporary files killed writes of the checkpoint at `path` left (best effort).
pub fn remove_partials(path: &Path) {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
        return;
    };
    let prefix = format!("{}.", name.to_string_lossy());
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with(&prefix) && n.ends_with(record::PARTIAL) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}
