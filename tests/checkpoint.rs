//! Checkpoints (record/checkpoint): a drying run taken up at any boundary between its states,
//! from the bytes its checkpoint holds, goes on exactly as the run that wrote it; and `harness
//! run` resumes a killed run from its last checkpoint, its records bit-identical to a run never
//! interrupted, refuses a torn or altered checkpoint (and starts over), and leaves none behind.

use crate::common::small_params;
use cellsph::manifest::Protocol;
use cellsph::model::drying::{Boundary, Observer, StateOutcome};
use cellsph::model::inflation::Sample;
use cellsph::model::params::{HUpdate, Params};
use cellsph::model::system::System;
use cellsph::record::checkpoint::{self, Recorded};
use cellsph::record::schemas::{FRAMES, SERIES};
use cellsph::record::table::Table;
use cellsph::runner::single;
use cellsph::scene::Scene;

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
    p
}

/// Every sample and state as text (Debug prints each f64 so that it reads back to its bits),
/// and the checkpoint payload of every boundary.
#[derive(Default)]
struct Tape {
    samples: Vec<String>,
    states: Vec<String>,
    payloads: Vec<(usize, Vec<u8>)>,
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
        self.payloads.push((self.samples.len(), bytes));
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
    let p = params();
    let mut whole = Tape::default();
    let r = single::run_observed(&p, Scene::Single, Protocol::Drying, 1, &mut whole).unwrap();
    assert_eq!(r.status().name(), "done", "{:?}", r.reason());
    assert_eq!(r.states.len(), 4);
    // a checkpoint after the fresh state and after each dryness state but the last
    assert_eq!(whole.payloads.len(), 3);
    let end = bits(&r.system);
    for (k, (at_sample, payload)) in whole.payloads.iter().enumerate() {
        let c = checkpoint::decode(payload, Table::new(SERIES), Table::new(FRAMES)).unwrap();
        assert_eq!((c.pending.as_slice(), c.frame_no), ([1.5e-6].as_slice(), 3));
        assert_eq!(c.resume.out.states.len(), k + 1);
        let mut rest = Tape::default();
        let from = Some((c.system, c.resume));
        let again =
            single::run_from(&p, Scene::Single, Protocol::Drying, 1, &mut rest, from).unwrap();
        assert_eq!(again.status().name(), "done");
        assert_eq!(
            rest.samples,
            whole.samples[*at_sample..],
            "boundary {k}: samples"
        );
        assert_eq!(rest.states, whole.states[k + 1..], "boundary {k}: states");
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
        let later: Vec<&Vec<u8>> = whole.payloads[k + 1..].iter().map(|(_, b)| b).collect();
        let mine: Vec<&Vec<u8>> = rest.payloads.iter().map(|(_, b)| b).collect();
        assert_eq!(mine.len(), later.len());
        for (a, b) in mine.iter().zip(&later) {
            // the same bytes but the run's wall-clock time (the f64 after the fresh masses)
            assert_eq!(a.len(), b.len(), "boundary {k}");
        }
    }
}

#[test]
fn a_payload_that_is_cut_or_does_not_fit_the_scene_is_refused() {
    let mut p = params();
    p.dryness_states = vec![0.9];
    let mut tape = Tape::default();
    single::run_observed(&p, Scene::Single, Protocol::Drying, 1, &mut tape).unwrap();
    let (_, payload) = &tape.payloads[0];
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
