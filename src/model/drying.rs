//! The drying protocol (seed sections 2.4, 3.3; docs/model.md 2.12, 0.6): inflation to the fresh
//! turgid state (inflation.rs), then each dryness state X/X0 of the list in turn, relaxed to
//! steady state and measured cell by cell. X/X0 = M / M_fresh (the solid mass is constant), with
//! M_fresh the inflated fluid mass (or the initial one, `fresh-mass`). Turgor P_T(X) = P_T0 X/X0
//! and osmotic pressure pi(X) = P_T(X) per state.
//!
//! - prescribed_mass (Protocol A, default): the cell drains through its wall at the L_p law with a
//!   constant drive, dM/dt = -rho_0 L_p A Psi_d, until M = M_fresh X/X0 exactly; then the flux is
//!   off while the cell relaxes. X/X0 is exact.
//! - osmotic (Protocol B): pi = P_T(X) and dM/dt = rho_0 L_p A (pi - P) runs; the state is steady
//!   when volume, radius of gyration and the pressure-vs-pi balance are; the achieved X/X0 is
//!   recorded (docs/model.md 0.6 item 9: it cannot hit a target).
//!
//! In both, the wall contraction follows the cell's current X/X0 (the mean over the cells of an
//! aggregate), so it grows smoothly during the drain. Steady state: volume and radius-of-gyration
//! drift below the tolerance over the window (docs/model.md 0.6 item 8; a kinetic-energy test never
//! passes), tested once the drain has ended and `state-min-time` has passed.

use crate::model::inflation::{self, InflationConfig, Outcome, Phase, Sample, Status, Summary};
use crate::model::measure::morphometry::{self, Descriptors};
use crate::model::measure::silhouette::Outline;
use crate::model::measure::{self, Shape, wrinkling::Wrinkling};
use crate::model::params::{DryingProtocol, FreshMass, HUpdate};
use crate::model::smoothing;
use crate::model::steady::{SteadyTest, WindowSample};
use crate::model::system::System;
use crate::model::watch::Watch;
use serde::Serialize;
use std::time::Instant;

#[derive(Clone, Debug)]
pub struct DryingConfig {
    /// Dryness states after the fresh one, decreasing.
    pub states: Vec<f64>,
    pub protocol: DryingProtocol,
    pub fresh_mass: FreshMass,
    /// Fluid mass of each cell at t = 0 [kg] (for `fresh-mass = initial`).
    pub initial_mass: Vec<f64>,
    /// P_T0 [Pa].
    pub turgor0: f64,
    pub min_time: f64,
    pub max_time: f64,
    pub cavitation_volume_ratio: f64,
    pub cavitation_min_neighbours: usize,
    /// The smoothing-length update to switch on once the fresh state is measured, its reference
    /// volumes the fresh ones (`h-update-start = fresh`, docs/model.md 2.13); None when it runs
    /// from the relaxation on, or not at all.
    pub h_update_at_fresh: Option<HUpdate>,
    /// Steps between checkpoints inside a dryness state (`checkpoint-every`; 0: only at the
    /// boundaries between states).
    pub checkpoint_every: u64,
}

/// One cell at one dryness state.
#[derive(Clone, Debug, Serialize)]
pub struct CellState {
    pub cell: usize,
    /// Achieved X/X0 = M / M_fresh (window mean of M).
    pub x_over_x0: f64,
    pub summary: Summary,
    pub shape: Shape,
    /// ImageJ's descriptors of the six outlines, in `morphometry::Outline::ALL` order
    /// (docs/model.md 3.1.1); `shapes.parquet`, not run.json.
    #[serde(skip)]
    pub morphometry: [Descriptors; 6],
    pub wrinkling: Wrinkling,
    /// Window minimum of the fluid/wall volume ratio, the neighbour count and the nearest
    /// fluid-fluid distance [m].
    pub fluid_volume_ratio: f64,
    pub min_neighbours: usize,
    pub min_fluid_distance_m: f64,
    /// Whether a cavitation indicator crossed its threshold in the window.
    pub cavitated: bool,
    /// Mass that crossed this cell's wall since t = 0 [kg] (M = M(0) + transferred).
    pub transferred_mass_kg: f64,
}

/// One dryness state, measured.
#[derive(Clone, Debug, Serialize)]
pub struct StateOutcome {
    pub index: usize,
    /// Target X/X0.
    pub x_target: f64,
    /// P_T(X) and pi(X) [Pa].
    pub turgor_target_pa: f64,
    pub osmotic_pa: f64,
    pub cells: Vec<CellState>,
    pub steady: bool,
    /// Time from the start of the state (drain included) to steady state [s].
    pub time_to_steady_s: Option<f64>,
    /// Simulated time at the measurement [s].
    pub t_s: f64,
    /// Wall-clock time of the run when this state was measured [s].
    pub wall_seconds: f64,
}

#[derive(Clone, Debug)]
pub struct DryingOutcome {
    pub inflation: Outcome,
    /// The fresh state (index 0) and each dryness state reached, in order.
    pub states: Vec<StateOutcome>,
    pub status: Status,
}

/// Measures every cell over the samples of a steady window.
fn measure_state(
    sys: &System,
    cfg: &InflationConfig,
    dry: &DryingConfig,
    window: &[Sample],
    fresh: &[f64],
) -> Vec<CellState> {
    let s = &sys.state;
    let t = &sys.topo;
    (0..s.cells.len())
        .map(|c| {
            let w: Vec<Sample> = window.iter().filter(|x| x.cell == c).cloned().collect();
            let summary = inflation::summarise(&w);
            let tris = &t.triangles[t.cell_triangles[c].clone()];
            let range = s.cells[c].wall.clone();
            let in_cell = |i: u32| range.contains(&(i as usize));
            let (dihedrals, phi0): (Vec<[u32; 4]>, Vec<f64>) = t
                .dihedrals
                .iter()
                .zip(&t.phi0)
                .filter(|(d, _)| in_cell(d[1]))
                .map(|(d, p)| (*d, *p))
                .unzip();
            let bonds: Vec<[u32; 2]> = t.bonds.iter().filter(|b| in_cell(b[0])).copied().collect();
            // ImageJ's descriptors of the six outlines; the first three are the silhouettes the
            // seed's A, P, D and R average (drawn once for both)
            let centroid = measure::vertex_centroid(&s.wall.x, tris);
            let morph = morphometry::measure_all(&s.wall.x, tris, centroid, cfg.silhouette_pixels)
                .map(|(_, d)| d);
            let min = |f: &dyn Fn(&Sample) -> f64| w.iter().map(f).fold(f64::INFINITY, f64::min);
            let fluid_volume_ratio = min(&|x| x.fluid_volume_ratio);
            let min_neighbours = w.iter().map(|x| x.min_neighbours).min().unwrap_or(0);
            CellState {
                cell: c,
                x_over_x0: summary.fluid_mass_kg / fresh[c],
                shape: measure::shape_of(std::array::from_fn(|k| Outline {
                    area: morph[k].area,
                    perimeter: morph[k].perimeter,
                })),
                morphometry: morph,
                wrinkling: measure::wrinkling::wrinkling(
                    &s.wall.x, range, tris, &dihedrals, &phi0, &bonds,
                ),
                fluid_volume_ratio,
                min_neighbours,
                min_fluid_distance_m: min(&|x| x.min_fluid_distance_m),
                cavitated: fluid_volume_ratio < dry.cavitation_volume_ratio
                    || min_neighbours < dry.cavitation_min_neighbours,
                transferred_mass_kg: sys.flux[c].transferred,
                summary,
            }
        })
        .collect()
}

/// The samples of the last `window` seconds, kept as they arrive: what a state is measured over.
/// Older samples are dropped on the way, so a long state holds one window, not its whole history.
#[derive(Clone)]
struct RecentSamples {
    window: f64,
    samples: std::collections::VecDeque<Sample>,
}

impl RecentSamples {
    fn new(window: f64) -> RecentSamples {
        RecentSamples {
            window,
            samples: Default::default(),
        }
    }

    /// Adds the newest sample and drops those more than a window older (the newest is kept).
    fn push(&mut self, s: Sample) {
        let t = s.t_s;
        self.samples.push_back(s);
        while self
            .samples
            .front()
            .is_some_and(|o| t - o.t_s > self.window * (1.0 + 1e-9))
        {
            self.samples.pop_front();
        }
    }

    fn to_vec(&self) -> Vec<Sample> {
        self.samples.iter().cloned().collect()
    }
}

/// What the caller of [`run`] sees: every sample, and every state as it is measured. A closure
/// `FnMut(&Sample, &System) -> bool` is an observer of the samples alone.
pub trait Observer {
    /// A sample of the time series (one per cell); `false` stops the run.
    fn sample(&mut self, s: &Sample, sys: &System) -> bool;
    /// A state measured (the fresh state, then each dryness state), the system as it was.
    fn state(&mut self, _state: &StateOutcome, _sys: &System) {}
    /// A point the run can be resumed from: a boundary between two states, after
    /// [`Self::state`] (not after the last state), or every `checkpoint_every` steps inside a
    /// dryness state. What [`Boundary`] holds and the System are all the rest of the run
    /// reads, so a checkpoint of them resumes it ([`Resume`]).
    fn boundary(&mut self, _at: &Boundary, _sys: &System) {}
    /// Whether the run is asked to stop (a signal, src/runner/interrupt.rs), and why: inside a
    /// dryness state it then ends at the top of the next step with a checkpoint there
    /// ([`Self::boundary`]), during the inflation at the next sample, with none.
    fn interrupted(&mut self) -> Option<String> {
        None
    }
}

/// The protocol's position at a point it can be resumed from: the outcome so far (its states
/// are the ones measured, so the next is `dry.states[out.states.len() - 1]`), the fresh masses,
/// and inside a state that state loop's own variables. At a boundary between states the loop's
/// variables are not yet made, so nothing else of `run` is needed to go on.
pub struct Boundary<'a> {
    pub out: &'a DryingOutcome,
    pub fresh: &'a [f64],
    /// Wall-clock time of the run so far [s] (a resumed run's states count on from it).
    pub wall_seconds: f64,
    pub inside: Option<InState>,
}

/// A dryness state's loop variables at the top of one of its steps: with the System, what the
/// rest of the state reads.
#[derive(Clone, Debug)]
pub struct InState {
    /// The state's index (1: the first dryness state).
    pub index: usize,
    /// Which checkpoint inside the state this is (1: the first).
    pub nth: u64,
    pub tests: Vec<SteadyTest>,
    /// The samples of the last window (what the state is measured over).
    pub history: Vec<Sample>,
    pub start_t: f64,
    pub start_step: u64,
    pub drain_end: Option<f64>,
    /// Wall-clock time the state has run [s] (its `state-wall-budget` counts on from it).
    pub state_wall_seconds: f64,
}

/// A run taken up where it was checkpointed: its System restored as it was there, by the caller.
#[derive(Clone, Debug)]
pub struct Resume {
    pub out: DryingOutcome,
    pub fresh: Vec<f64>,
    pub wall_seconds: f64,
    pub inside: Option<InState>,
}

impl<F: FnMut(&Sample, &System) -> bool> Observer for F {
    fn sample(&mut self, s: &Sample, sys: &System) -> bool {
        self(s, sys)
    }
}

/// A dryness state's water transfer: Protocol A drains each cell to `x_target` of its fresh mass
/// with the flux off; Protocol B lets the flux law run against the osmotic pressure `turgor`.
fn set_state_flux(
    sys: &mut System,
    protocol: DryingProtocol,
    fresh: &[f64],
    x_target: f64,
    turgor: f64,
) {
    for (c, f) in sys.flux.iter_mut().enumerate() {
        match protocol {
            DryingProtocol::PrescribedMass => {
                f.on = false;
                f.drain_to = Some(fresh[c] * x_target);
            }
            DryingProtocol::Osmotic => {
                f.on = true;
                f.osmotic = turgor;
            }
        }
    }
}

/// The inflation to the fresh state and its measurement: the outcome with the fresh state, and
/// the fresh masses (none when the run ended before it).
fn to_fresh(
    sys: &mut System,
    cfg: &InflationConfig,
    dry: &DryingConfig,
    observe: &mut dyn Observer,
    clock: &Instant,
) -> (DryingOutcome, Option<Vec<f64>>) {
    let mut fresh_window = RecentSamples::new(cfg.window);
    let infl = inflation::run(sys, cfg, &mut |smp, sys| {
        fresh_window.push(smp.clone());
        observe.sample(smp, sys) && observe.interrupted().is_none()
    });
    let mut out = DryingOutcome {
        status: infl.status.clone(),
        inflation: infl,
        states: Vec::new(),
    };
    if !matches!(out.status, Status::Done) {
        return (out, None);
    }
    let fresh: Vec<f64> = match dry.fresh_mass {
        FreshMass::Inflated => out
            .inflation
            .cells
            .iter()
            .map(|c| c.fluid_mass_kg)
            .collect(),
        FreshMass::Initial => dry.initial_mass.clone(),
    };
    let w0 = fresh_window.to_vec();
    drop(fresh_window);
    sys.x_over_x0 = mean_x(sys, &fresh).min(1.0);
    out.states.push(StateOutcome {
        index: 0,
        x_target: 1.0,
        turgor_target_pa: dry.turgor0,
        osmotic_pa: sys.flux.first().map_or(dry.turgor0, |f| f.osmotic),
        cells: measure_state(sys, cfg, dry, &w0, &fresh),
        steady: out.inflation.steady,
        time_to_steady_s: out.inflation.time_to_steady_s,
        t_s: sys.state.t,
        wall_seconds: clock.elapsed().as_secs_f64(),
    });
    observe.state(out.states.last().expect("the fresh state"), sys);
    if let Some(mode) = dry.h_update_at_fresh {
        smoothing::set_reference_volumes(&mut sys.state.fluid);
        sys.h_update = mode;
    }
    (out, Some(fresh))
}

/// A boundary between two states, shown to the observer: nothing of a state loop to keep.
fn between_states(
    observe: &mut dyn Observer,
    out: &DryingOutcome,
    fresh: &[f64],
    wall_seconds: f64,
    sys: &System,
) {
    let at = Boundary {
        out,
        fresh,
        wall_seconds,
        inside: None,
    };
    observe.boundary(&at, sys);
}

/// Inflates, then dries through every state. `observe` sees every sample (with its state index)
/// and may stop the run, and sees every state as it is measured and every boundary between two.
/// With `resume`, the run goes on from that boundary (`sys` restored as it was there).
pub fn run(
    sys: &mut System,
    cfg: &InflationConfig,
    dry: &DryingConfig,
    observe: &mut dyn Observer,
    resume: Option<Resume>,
) -> DryingOutcome {
    let clock = Instant::now();
    let resumed = resume.is_some();
    let (mut out, fresh, wall_before, mut inside) = match resume {
        Some(r) => (r.out, r.fresh, r.wall_seconds, r.inside),
        None => match to_fresh(sys, cfg, dry, observe, &clock) {
            (out, Some(fresh)) => (out, fresh, 0.0, None),
            (out, None) => return out,
        },
    };
    let wall = || wall_before + clock.elapsed().as_secs_f64();
    let n_cells = sys.state.cells.len();
    // a resumed run starts at the boundary its checkpoint was taken at
    if !resumed && !dry.states.is_empty() {
        between_states(observe, &out, &fresh, wall(), sys);
    }
    let measured = out.states.len().saturating_sub(1);
    for (k, &x_target) in dry.states.iter().enumerate().skip(measured) {
        let index = k + 1;
        let turgor = dry.turgor0 * x_target;
        let osmotic = dry.protocol == DryingProtocol::Osmotic;
        // a run resumed inside this state takes up its loop variables (and its flux, in the
        // System) where they were; else the state starts here
        let within = inside.take().filter(|s| s.index == index);
        let mut resumed_here = within.is_some();
        let (mut tests, mut history, start_t, start_step, mut drain_end, watch, mut nth) =
            match within {
                Some(s) => (
                    s.tests,
                    RecentSamples {
                        window: cfg.window,
                        samples: s.history.into(),
                    },
                    s.start_t,
                    s.start_step,
                    s.drain_end,
                    Watch::resume(&cfg.thresholds, index, Some(x_target), s.state_wall_seconds),
                    s.nth,
                ),
                None => {
                    set_state_flux(sys, dry.protocol, &fresh, x_target, turgor);
                    let tests: Vec<SteadyTest> = (0..n_cells)
                        .map(|_| SteadyTest::new(cfg.window, cfg.drift_per_us, cfg.pressure_tol))
                        .collect();
                    let watch = Watch::start(&cfg.thresholds, index, Some(x_target));
                    let (t, step) = (sys.state.t, sys.state.step);
                    (
                        tests,
                        RecentSamples::new(cfg.window),
                        t,
                        step,
                        None,
                        watch,
                        0,
                    )
                }
            };
        let (mut steady, mut time_to_steady) = (false, None);
        loop {
            // a checkpoint every `checkpoint_every` steps of the state, at the top of a step (not
            // again at the step a resumed run starts from: that is the checkpoint it read), and
            // one wherever the run is interrupted, so the next run goes on from this very step
            // (not counted in `nth`, which numbers the checkpoints an uninterrupted run writes)
            let every = dry.checkpoint_every;
            let at_step = sys.state.step - start_step;
            let periodic =
                every > 0 && at_step > 0 && at_step.is_multiple_of(every) && !resumed_here;
            let interrupted = observe.interrupted();
            if periodic || interrupted.is_some() {
                nth += u64::from(periodic);
                let at = Boundary {
                    out: &out,
                    fresh: &fresh,
                    wall_seconds: wall(),
                    inside: Some(InState {
                        index,
                        nth,
                        tests: tests.clone(),
                        history: history.to_vec(),
                        start_t,
                        start_step,
                        drain_end,
                        state_wall_seconds: watch.elapsed(),
                    }),
                };
                observe.boundary(&at, sys);
            }
            if let Some(why) = interrupted {
                out.status = Status::Stopped {
                    reason: format!("{why}: checkpointed in state {index}"),
                    step: sys.state.step,
                    t_s: sys.state.t,
                };
                return out;
            }
            resumed_here = false;
            let draining = sys.flux.iter().any(|f| f.drain_to.is_some());
            if !draining && drain_end.is_none() {
                drain_end = Some(sys.state.t);
                tests.iter_mut().for_each(SteadyTest::clear);
            }
            let steps_done = sys.state.step - start_step;
            if let Some(end) = watch.check(sys, steps_done) {
                out.status = end;
                return out;
            }
            if steps_done.is_multiple_of(cfg.sample_every as u64) {
                let phase = if draining { Phase::Drain } else { Phase::Dry };
                let mut all_steady = !draining;
                let mut stop = false;
                for (c, test) in tests.iter_mut().enumerate() {
                    let mut smp = inflation::sample(sys, c, phase, cfg);
                    smp.state = index;
                    test.push(WindowSample {
                        t: smp.t_s,
                        volume: smp.volume_m3,
                        rg: smp.wall_rg_m,
                        pressure: smp.mean_pressure_pa,
                    });
                    all_steady &= test.steady(osmotic.then_some(turgor));
                    stop |= !observe.sample(&smp, sys);
                    history.push(smp);
                }
                if stop {
                    out.status = Status::Stopped {
                        reason: "stopped by the caller".into(),
                        step: sys.state.step,
                        t_s: sys.state.t,
                    };
                    return out;
                }
                let since_drain = drain_end.map_or(0.0, |t| sys.state.t - t);
                if all_steady && since_drain >= dry.min_time {
                    steady = true;
                    time_to_steady = Some(sys.state.t - start_t);
                    break;
                }
                // the drain always finishes (a state is never measured half-drained: a slow drain
                // is bounded by the state's budget instead); the relaxation after it is bounded
                if drain_end.is_some() && since_drain >= dry.max_time {
                    break;
                }
            }
            // the masses change only in a step where water crosses a wall (a serial sum over the
            // fluid between parallel regions is worth skipping once the drain is over)
            let crossing = sys.flux.iter().any(|f| f.on || f.drain_to.is_some());
            sys.step();
            if crossing {
                sys.x_over_x0 = mean_x(sys, &fresh).min(1.0);
            }
        }
        for f in &mut sys.flux {
            f.drain_to = None;
        }
        let w = history.to_vec();
        out.states.push(StateOutcome {
            index,
            x_target,
            turgor_target_pa: turgor,
            osmotic_pa: if osmotic { turgor } else { f64::NAN },
            cells: measure_state(sys, cfg, dry, &w, &fresh),
            steady,
            time_to_steady_s: time_to_steady,
            t_s: sys.state.t,
            wall_seconds: wall(),
        });
        observe.state(out.states.last().expect("this state"), sys);
        if index < dry.states.len() {
            between_states(observe, &out, &fresh, wall(), sys);
        }
    }
    out
}

/// The mean over the cells of M / M_fresh.
fn mean_x(sys: &System, fresh: &[f64]) -> f64 {
    let n = sys.state.cells.len();
    (0..n)
        .map(|c| sys.state.fluid_mass(c) / fresh[c])
        .sum::<f64>()
        / n as f64
}
