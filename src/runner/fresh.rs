//! Shared fresh states (docs/outputs.md, "Shared fresh states"). Drying runs whose parameters
//! differ only in what the drying alone reads (`manifest::id::FRESH_FREE`: the contraction
//! field's seed, the dryness states, ...) inflate to the same fresh state, bit for bit. The first
//! of them to measure it writes its checkpoint at that boundary a second time, as
//! `<experiment>/.fresh/<key>.ckpt`; a run of the same key that has no checkpoint of its own
//! takes it up from there instead of inflating, the inflation's series rows and frames relabelled
//! with its own run id. Its records are then those it would have written inflating itself (the
//! wall-clock times aside: its states count on from the lender's time at the fresh state, as a
//! resumed run's do), which tests/fresh_states.rs holds to the bit.

use crate::manifest::{Experiment, RunSpec};
use crate::record::checkpoint::{self, Contents, Progress};
use crate::record::table::{Table, Values};
use crate::record::{self, RunState};
use crate::record::{experiment_dir, schemas::SERIES};
use std::path::{Path, PathBuf};

/// The folder of an experiment's shared fresh states.
pub const DIR: &str = ".fresh";

/// The key of a run's fresh state (none for a run that does not dry).
pub fn key(spec: &RunSpec) -> Option<String> {
    crate::manifest::id::fresh_key(
        spec.scene,
        spec.protocol,
        spec.material.clone(),
        &spec.params,
        &spec.recording,
    )
}

/// Where the fresh state of `key` is shared.
pub fn path(out: &Path, experiment: &str, key: &str) -> PathBuf {
    experiment_dir(out, experiment)
        .join(DIR)
        .join(format!("{key}.ckpt"))
}

/// Shares the checkpoint `payload` of the boundary after the fresh state under `key`, unless
/// one is there already (a run of the same key got there first: the same state).
pub fn lend(path: &Path, key: &str, progress: &Progress, payload: &[u8]) -> std::io::Result<()> {
    if path.exists() {
        return Ok(());
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    checkpoint::write(path, key, progress, payload)
}

/// The fresh state shared under `key`, checked whole (checksum, format, binary, key) and with
/// its rows relabelled as run `run_id`'s, and the id of the run that lent it; `Ok(None)` when
/// none is shared, `Err` saying why one was refused.
pub fn borrow(
    path: &Path,
    key: &str,
    run_id: &str,
    frames: Table,
) -> Result<Option<(Contents, String)>, String> {
    let Some((_, payload)) = checkpoint::read(path, key)? else {
        return Ok(None);
    };
    let mut c = checkpoint::decode(&payload, Table::new(SERIES), frames)?;
    if c.resume.out.states.len() != 1 || c.resume.inside.is_some() {
        return Err("not the boundary after the fresh state".into());
    }
    let lender = match c.series.col_mut("run_id") {
        Values::Str(v) => v.first().cloned().flatten(),
        _ => None,
    }
    .ok_or("no series rows")?;
    relabel(&mut c.series, run_id);
    relabel(&mut c.frames, run_id);
    Ok(Some((c, lender)))
}

fn relabel(t: &mut Table, run_id: &str) {
    if let Values::Str(v) = t.col_mut("run_id") {
        v.iter_mut().for_each(|x| *x = Some(run_id.to_string()));
    }
}

/// Removes an experiment's shared fresh states once no run of its plan is left to take one up
/// (every run's record says it is over).
pub fn clear_when_over(out: &Path, exp: &Experiment) {
    let over = |r: &RunSpec| {
        let dir = record::run_dir(out, &exp.name, &r.id);
        matches!(record::run_state(&dir), RunState::Ended(..))
    };
    if exp.runs.iter().all(over) {
        let _ = std::fs::remove_dir_all(experiment_dir(out, &exp.name).join(DIR));
    }
}
