//! Checkpoints (record/checkpoint): a drying run taken up at any boundary between its states,
//! from the bytes its checkpoint holds, goes on exactly as the run that wrote it; and `harness
//! run` resumes a killed run from its last checkpoint, its records bit-identical to a run never
//! interrupted, refuses a torn or altered checkpoint (and starts over), and leaves none behind.

use crate::common::small_params;
use crate::harness::{columns_text, names_in, run_dirs};
use cellsph::manifest::Protocol;
use cellsph::model::drying::{Boundary, Observer, StateOutcome};
use cellsph::model::inflation::Sample;
use cellsph::model::params::{HUpdate, Params};
use cellsph::model::system::System;
use cellsph::record::KILL_AT;
use cellsph::record::checkpoint::{self, Recorded};
use cellsph::record::schemas::STATES;
use cellsph::record::schemas::{FRAMES, SERIES};
use cellsph::record::table::Table;
use cellsph::runner::single;
use cellsph::scene::Scene;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// A small cell dried to three states, the h update switched on at the fresh state.
fn params() -> Params {
    let mut p = small_params(300, 400);
    p.relax_time_s = 1e-6;
    p.min_time_s = 1e-6;
    p.max_time_s = 2e-6;
    p.permeability_m_per_pa_s = 2.5e-5;
    p.dryness_states = vec![0.9, 0.8, 0.7];
    p.state_min_time_s = 1e-6;
    p.state_max_time_s = 2e-6;
    p.h_update = HUpdate::PerParticle;
    // checkpoints inside the states too, every 100 steps (a drain here lasts 125-175)
    p.checkpoint_every_s = 0.4e-6;
    p
}

/// Every sample and state as text (Debug prints each f64 so that it reads back to its bits),
/// and the checkpoint payload of every boundary (how many samples came before it, whether it is
/// inside a state).
#[derive(Default)]
struct Tape {
    samples: Vec<String>,
    states: Vec<String>,
    payloads: Vec<(usize, bool, Vec<u8>)>,
}

impl Observer for Tape {
    fn sample(&mut self, s: &Sample, _: &System) -> bool {
        self.samples.push(format!("{s:?}"));
        true
    }
    fn state(&mut self, st: &StateOutcome, _: &System) {
        let st = StateOutcome {
            wall_seconds: 0.0,
            ..st.clone()
        };
        self.states.push(format!("{st:?}"));
    }
    fn boundary(&mut self, at: &Boundary, sys: &System) {
        let (series, frames) = (Table::new(SERIES), Table::new(FRAMES));
        let rec = Recorded {
            series: &series,
            frames: &frames,
            pending: &[1.5e-6],
            frame_no: 3,
        };
        let bytes = checkpoint::encode(sys, at, &rec);
        let inside = at.inside.is_some();
        self.payloads.push((self.samples.len(), inside, bytes));
    }
}

/// The final particle state as bits.
fn bits(sys: &System) -> Vec<u64> {
    let (w, f) = (&sys.state.wall, &sys.state.fluid);
    let v3 = w.x.iter().chain(&w.v).chain(&f.x).chain(&f.v);
    v3.flat_map(|v| v.to_array())
        .chain(f.m.iter().chain(&f.h).chain(&f.rho).copied())
        .map(f64::to_bits)
        .chain([sys.state.step, sys.nb.rebuilds])
        .collect()
}

#[test]
fn a_run_resumed_from_each_boundarys_checkpoint_goes_on_exactly_as_the_run_that_wrote_it() {
    resumes_exactly(&params(), Scene::Single);
}

#[test]
fn an_aggregate_resumed_from_its_checkpoint_goes_on_exactly_as_the_run_that_wrote_it() {
    // a quad: pectin springs and cell-cell repulsion (the lists across cells) as well
    let mut p = small_params(200, 250);
    p.relax_time_s = 1e-6;
    p.min_time_s = 1e-6;
    p.max_time_s = 2e-6;
    p.dryness_states = vec![0.9, 0.8];
    p.state_min_time_s = 1e-6;
    p.state_max_time_s = 2e-6;
    p.checkpoint_every_s = 1e-6;
    resumes_exactly(&p, Scene::Quad);
}

/// Runs `p` whole, then from each of its checkpoints, and asserts the resumed runs went on
/// exactly as the whole one did.
fn resumes_exactly(p: &Params, scene: Scene) {
    let p = p.clone();
    let mut whole = Tape::default();
    let r = single::run_observed(&p, scene, Protocol::Drying, 1, &mut whole).unwrap();
    assert_eq!(r.status().name(), "done", "{:?}", r.reason());
    let n = p.dryness_states.len();
    assert_eq!(r.states.len(), n + 1);
    // a checkpoint after the fresh state and after each dryness state but the last, and some
    // inside the states
    let boundaries = whole
        .payloads
        .iter()
        .filter(|(_, inside, _)| !inside)
        .count();
    assert_eq!(boundaries, n);
    assert!(
        whole.payloads.len() > 2 * n,
        "{} checkpoints",
        whole.payloads.len()
    );
    // some of them in a drain, some in the relaxation after it
    for phase in ["Drain", "Dry"] {
        let next = |at: usize| whole.samples.get(at).is_some_and(|s| s.contains(phase));
        assert!(
            whole
                .payloads
                .iter()
                .any(|(at, inside, _)| *inside && next(*at)),
            "no checkpoint in a {phase} phase"
        );
    }
    let end = bits(&r.system);
    for (k, (at_sample, _, payload)) in whole.payloads.iter().enumerate() {
        let c = checkpoint::decode(payload, Table::new(SERIES), Table::new(FRAMES)).unwrap();
        assert_eq!((c.pending.as_slice(), c.frame_no), ([1.5e-6].as_slice(), 3));
        let measured = c.resume.out.states.len();
        let mut rest = Tape::default();
        let from = Some((c.system, c.resume));
        let again = single::run_from(&p, scene, Protocol::Drying, 1, &mut rest, from).unwrap();
        assert_eq!(again.status().name(), "done");
        assert_eq!(
            rest.samples,
            whole.samples[*at_sample..],
            "boundary {k}: samples"
        );
        assert_eq!(
            rest.states,
            whole.states[measured..],
            "boundary {k}: states"
        );
        assert!(bits(&again.system) == end, "boundary {k}: the final state");
        // the outcome the records are made of: every state, the fresh one from the checkpoint
        let text = |s: &[StateOutcome]| -> Vec<String> {
            s.iter()
                .map(|s| {
                    format!(
                        "{:?}",
                        StateOutcome {
                            wall_seconds: 0.0,
                            ..s.clone()
                        }
                    )
                })
                .collect()
        };
        assert_eq!(text(&again.states), text(&r.states), "boundary {k}");
        assert_eq!(
            format!("{:?}", again.outcome.summary),
            format!("{:?}", r.outcome.summary)
        );
        // resumed runs write the same checkpoints at the boundaries after theirs
        let later: Vec<&Vec<u8>> = whole.payloads[k + 1..].iter().map(|(.., b)| b).collect();
        let mine: Vec<&Vec<u8>> = rest.payloads.iter().map(|(.., b)| b).collect();
        assert_eq!(mine.len(), later.len());
        for (a, b) in mine.iter().zip(&later) {
            // the same contents but the run's wall-clock times
            let read = |b: &[u8]| {
                let c = checkpoint::decode(b, Table::new(SERIES), Table::new(FRAMES)).unwrap();
                (
                    format!("{:?}", c.system),
                    text(&c.resume.out.states),
                    c.resume.fresh,
                )
            };
            assert_eq!(a.len(), b.len(), "boundary {k}");
            assert!(
                read(a) == read(b),
                "boundary {k}: a later checkpoint differs"
            );
        }
    }
}

#[test]
fn a_payload_that_is_cut_or_does_not_fit_the_scene_is_refused() {
    let mut p = params();
    p.dryness_states = vec![0.9];
    let mut tape = Tape::default();
    single::run_observed(&p, Scene::Single, Protocol::Drying, 1, &mut tape).unwrap();
    let (_, _, payload) = &tape.payloads[0];
    for cut in [0, 1, payload.len() / 3, payload.len() - 1] {
        let c = checkpoint::decode(&payload[..cut], Table::new(SERIES), Table::new(FRAMES));
        assert!(c.is_err(), "a payload cut at {cut} read");
    }
    let mut longer = payload.clone();
    longer.push(0);
    assert!(checkpoint::decode(&longer, Table::new(SERIES), Table::new(FRAMES)).is_err());
    // a checkpoint of a cell of another resolution does not fit this one's scene
    let c = checkpoint::decode(payload, Table::new(SERIES), Table::new(FRAMES)).unwrap();
    let other = small_params(200, 250);
    let r = single::run_from(
        &Params {
            dryness_states: vec![0.9],
            ..other
        },
        Scene::Single,
        Protocol::Drying,
        1,
        &mut Tape::default(),
        Some((c.system, c.resume)),
    );
    assert!(matches!(r, Err(single::RunError::Misfit(_))));
}

/// A tiny drying run of three states (tests/slurm.rs lengthens it).
pub const DRYING: &str = r#"
name = "ck"
[base]
scene = "single"
protocol = "drying"
[base.params]
n-wall = 300
n-fluid = 400
smoothing-length = "11.6 um"
lj-resolution-scaling = true
relax-time = "1 us"
max-time = "2 us"
min-time = "1 us"
permeability = 2.5e-5
dryness-states = "0.9, 0.8, 0.7"
state-min-time = "2 us"
state-max-time = "3 us"
h-update = "per_particle"
checkpoint-every = "0.5 us"
[recording]
every = 25
frames = ["start", 6e-6, "states", "end"]
fields = ["pressure", "smoothing_length", "velocity"]
"#;

fn harness() -> Command {
    Command::new(env!("CARGO_BIN_EXE_harness"))
}

/// `harness run` of the manifest `m` into `out`, with `env` set.
fn run_cmd(m: &Path, out: &Path, env: &[(&str, &str)]) -> Command {
    let mut c = harness();
    c.arg("run")
        .arg(m)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--threads", "1"]);
    for (k, v) in env {
        c.env(k, v);
    }
    c
}

/// The experiment's checkpoint folder and what is in it.
fn checkpoints(out: &Path) -> (PathBuf, Vec<String>) {
    let dir = out.join("ck").join(checkpoint::DIR);
    (dir.clone(), names_in(&dir))
}

/// The records of a run never interrupted (made once, shared by the tests).
fn reference() -> &'static Path {
    static REF: OnceLock<tempfile::TempDir> = OnceLock::new();
    REF.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let m = dir.path().join("m.toml");
        std::fs::write(&m, DRYING).unwrap();
        let out = dir.path().join("runs");
        let r = run_cmd(&m, &out, &[]).output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        dir
    })
    .path()
}

/// Asserts the records under `out` are the reference's, bit for bit (the wall-clock times of
/// states.parquet aside), that the run's summary notes `note`, and that no checkpoint is left.
fn assert_same_as_reference(out: &Path, note: &str, case: &str) {
    let (a, b) = (
        run_dirs(&reference().join("runs"), "ck"),
        run_dirs(out, "ck"),
    );
    assert_eq!(a.len(), 1);
    assert_eq!(
        a.iter().map(|d| d.file_name()).collect::<Vec<_>>(),
        b.iter().map(|d| d.file_name()).collect::<Vec<_>>()
    );
    let (a, b) = (&a[0], &b[0]);
    for f in ["series.parquet", "frames.parquet", "shapes.parquet"] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{case}: {f} differs byte for byte"
        );
    }
    let skip = ["wall_seconds"];
    let (ca, cb) = (
        columns_text(&a.join("states.parquet"), &skip),
        columns_text(&b.join("states.parquet"), &skip),
    );
    assert_eq!(ca.len(), STATES.len() - skip.len());
    for ((name, x), (_, y)) in ca.iter().zip(&cb) {
        assert_eq!(x, y, "{case}: states column {name}");
    }
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(b.join("run.json")).unwrap()).unwrap();
    assert_eq!(rec["status"], "done", "{case}");
    let notes = rec["summary"]["warnings"].to_string();
    assert!(notes.contains(note), "{case}: {notes}");
    let (_, left) = checkpoints(out);
    assert!(left.is_empty(), "{case}: {left:?} left behind");
}

#[test]
fn a_killed_drying_run_resumes_from_its_last_checkpoint_to_the_same_bits() {
    // the reference's own run left no checkpoint
    let (_, left) = checkpoints(&reference().join("runs"));
    assert!(left.is_empty(), "{left:?}");
    let rec =
        std::fs::read_to_string(run_dirs(&reference().join("runs"), "ck")[0].join("run.json"));
    assert!(
        !rec.unwrap().contains("its checkpoint"),
        "an uninterrupted run resumed nothing"
    );
    // killed (SIGKILL) just after the checkpoint after state 1 was renamed into place, and the
    // second inside state 2; in the middle of writing the one after state 2 (the last one
    // inside state 2 then is the last whole one) and the first inside state 3; and from
    // outside, as soon as the first checkpoint appeared. With what harness status says then.
    for (case, shows) in [
        ("checkpoint:2", "checkpoint after state 1 of 3"),
        ("checkpoint:2.2", "checkpoint in state 2 of 3"),
        ("checkpoint-torn:3", "checkpoint in state 2 of 3"),
        ("checkpoint-torn:3.1", "checkpoint after state 2 of 3"),
        ("outside", "checkpoint"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let m = dir.path().join("m.toml");
        std::fs::write(&m, DRYING).unwrap();
        let out = dir.path().join("runs");
        let (ckdir, _) = checkpoints(&out);
        if case == "outside" {
            let mut child = run_cmd(&m, &out, &[]).spawn().unwrap();
            let start = std::time::Instant::now();
            while !names_in(&ckdir).iter().any(|n| n.ends_with(".ckpt")) {
                assert!(start.elapsed().as_secs() < 120, "no checkpoint appeared");
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
            child.kill().unwrap();
            child.wait().unwrap();
        } else {
            let killed = run_cmd(&m, &out, &[(KILL_AT, case)]).output().unwrap();
            assert_eq!(
                killed.status.signal(),
                Some(9),
                "{case}: the hook kills the run"
            );
        }
        let names = names_in(&ckdir);
        assert_eq!(
            names.iter().filter(|n| n.ends_with(".ckpt")).count(),
            1,
            "{case}"
        );
        if case.starts_with("checkpoint-torn") {
            assert!(names.iter().any(|n| n.ends_with(".partial")), "{names:?}");
        }
        let text = String::from_utf8_lossy(
            &harness()
                .arg("status")
                .arg(&m)
                .arg("--out")
                .arg(&out)
                .output()
                .unwrap()
                .stdout,
        )
        .to_string();
        assert!(text.contains("interrupted  1"), "{case}: {text}");
        assert!(text.contains(shows), "{case}: {text}");
        // resumed on one thread, or on two (the bits do not depend on the thread count)
        let again = if case == "checkpoint:2.2" {
            let mut c = harness();
            c.arg("run").arg(&m).arg("--out").arg(&out);
            c.args(["--quiet", "--threads", "2", "--oversubscribe"]);
            c.output().unwrap()
        } else {
            run_cmd(&m, &out, &[]).output().unwrap()
        };
        let err = String::from_utf8_lossy(&again.stderr);
        assert!(
            again.status.success() && err.contains("1 done"),
            "{case}: {err}"
        );
        assert_same_as_reference(&out, "resumed from its checkpoint", case);
    }
}

#[test]
fn a_torn_or_altered_checkpoint_is_refused_and_the_run_starts_over() {
    type Spoil = fn(&mut Vec<u8>);
    let cases: [(&str, Spoil); 3] = [
        ("cut short", |b| b.truncate(b.len() / 2)),
        ("one bit flipped", |b| {
            let k = b.len() / 2;
            b[k] ^= 0x10
        }),
        ("empty", |b| b.clear()),
    ];
    for (case, spoil) in cases {
        let dir = tempfile::tempdir().unwrap();
        let m = dir.path().join("m.toml");
        std::fs::write(&m, DRYING).unwrap();
        let out = dir.path().join("runs");
        let killed = run_cmd(&m, &out, &[(KILL_AT, "checkpoint:2")])
            .output()
            .unwrap();
        assert_eq!(killed.status.signal(), Some(9));
        let (ckdir, names) = checkpoints(&out);
        let file = ckdir.join(&names[0]);
        let mut bytes = std::fs::read(&file).unwrap();
        spoil(&mut bytes);
        std::fs::write(&file, bytes).unwrap();
        let again = run_cmd(&m, &out, &[]).output().unwrap();
        let err = String::from_utf8_lossy(&again.stderr);
        assert!(
            again.status.success() && err.contains("1 done"),
            "{case}: {err}"
        );
        assert_same_as_reference(&out, "its checkpoint was refused", case);
    }
}

#[test]
fn keep_checkpoints_leaves_a_finished_runs_checkpoint_until_a_run_without_it() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    std::fs::write(&m, DRYING).unwrap();
    let out = dir.path().join("runs");
    let r = run_cmd(&m, &out, &[])
        .arg("--keep-checkpoints")
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (_, kept) = checkpoints(&out);
    assert_eq!(kept.len(), 1, "{kept:?}");
    // the run is done and its records are a run's never interrupted
    let (a, b) = (
        run_dirs(&reference().join("runs"), "ck"),
        run_dirs(&out, "ck"),
    );
    assert!(
        std::fs::read(a[0].join("series.parquet")).unwrap()
            == std::fs::read(b[0].join("series.parquet")).unwrap()
    );
    // the next run without the flag simulates nothing and removes it
    let again = run_cmd(&m, &out, &[]).output().unwrap();
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        err.contains("0 done") && err.contains("1 already recorded"),
        "{err}"
    );
    assert!(checkpoints(&out).1.is_empty());
}
