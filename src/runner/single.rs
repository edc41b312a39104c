//! One run of a scene (one cell, a pair or a quad) under its protocol (inflation, or inflation
//! then drying), timed, with its summary. Both `harness simulate` and the plan executor drive runs
//! through here; what happens to the samples (series rows, frames, a progress bar) is the
//! caller's observer.

use crate::manifest::Protocol;
use crate::model::drying::{self, DryingConfig, Resume, StateOutcome};
use crate::model::inflation::{Outcome, Sample, Status};
use crate::model::limits::Limits;
use crate::model::params::{HUpdate, HUpdateStart, Params};
use crate::model::system::System;
use crate::record::checkpoint::system::Snapshot;
use crate::record::run_json::{LimitsRecord, StateSummary, finite};
use crate::record::{RunStatus, Summary};
use crate::scene::{self, Scene};
use serde_json::Value;
use std::time::Instant;

pub struct SimulateResult {
    pub outcome: Outcome,
    pub limits: Limits,
    pub params: Params,
    pub wall_seconds: f64,
    pub threads: usize,
    pub warnings: Vec<String>,
    pub n_wall: usize,
    pub n_fluid: usize,
    pub r0_m: f64,
    pub mean_edge_m: f64,
    pub derived: crate::model::derived::Derived,
    /// The system as the run left it (for the last frame).
    pub system: System,
    pub scene: Scene,
    pub protocol: Protocol,
    /// The terms the scene built, in evaluation order.
    pub terms: Vec<&'static str>,
    /// Pectin pairs of an aggregate (0 for one cell).
    pub pectin_pairs: usize,
    /// The fresh state and every dryness state reached, measured cell by cell.
    pub states: Vec<StateOutcome>,
}

/// The drying settings of the parameters; `protocol = inflation` measures the fresh state only.
pub fn drying_config(p: &Params, protocol: Protocol, sys: &System) -> DryingConfig {
    DryingConfig {
        states: match protocol {
            Protocol::Inflation => Vec::new(),
            Protocol::Drying => p.dryness_states.clone(),
        },
        protocol: p.drying_protocol,
        fresh_mass: p.fresh_mass,
        initial_mass: (0..sys.state.cells.len())
            .map(|c| sys.state.fluid_mass(c))
            .collect(),
        turgor0: p.turgor_pa,
        min_time: p.state_min_time_s,
        max_time: p.state_max_time_s,
        cavitation_volume_ratio: p.cavitation_volume_ratio,
        cavitation_min_neighbours: p.cavitation_min_neighbours,
        checkpoint_every: if p.checkpoint_every_s > 0.0 {
            ((p.checkpoint_every_s / p.dt_s).round() as u64).max(1)
        } else {
            0
        },
        h_update_at_fresh: match p.h_update_start {
            HUpdateStart::Fresh if p.h_update != HUpdate::Off => Some(p.h_update),
            _ => None,
        },
    }
}

/// Builds the scene and runs its protocol; `observe` sees every sample and may stop the run.
pub fn run(
    p: &Params,
    scene_kind: Scene,
    protocol: Protocol,
    threads: usize,
    mut observe: &mut dyn FnMut(&Sample, &System) -> bool,
) -> Result<SimulateResult, Vec<String>> {
    run_observed(p, scene_kind, protocol, threads, &mut observe)
}

/// [`run`] with an observer that also sees every state as it is measured.
pub fn run_observed(
    p: &Params,
    scene_kind: Scene,
    protocol: Protocol,
    threads: usize,
    observe: &mut dyn drying::Observer,
) -> Result<SimulateResult, Vec<String>> {
    run_from(p, scene_kind, protocol, threads, observe, None).map_err(|e| match e {
        RunError::Invalid(errs) => errs,
        RunError::Misfit(why) => vec![why],
    })
}

/// Why [`run_from`] did not run.
#[derive(Debug)]
pub enum RunError {
    /// The parameters do not make a scene.
    Invalid(Vec<String>),
    /// The checkpoint to resume from does not fit the scene (nothing was simulated).
    Misfit(String),
}

/// [`run_observed`], resumed from a checkpoint's System snapshot and protocol position when
/// `from` has them (the scene is built from the parameters as always, then the snapshot put
/// into it).
pub fn run_from(
    p: &Params,
    scene_kind: Scene,
    protocol: Protocol,
    threads: usize,
    observe: &mut dyn drying::Observer,
    from: Option<(Snapshot, Resume)>,
) -> Result<SimulateResult, RunError> {
    let start = Instant::now();
    let dries = protocol == Protocol::Drying;
    let mut built = scene::build(p, scene_kind, dries).map_err(RunError::Invalid)?;
    let terms = scene::term_names(p, scene_kind.n_cells(), dries);
    let pectin_pairs = built.pectin_pairs;
    let cfg = scene::inflation_config(p, &built);
    let dry = drying_config(p, protocol, &built.system);
    let resume = match from {
        Some((snapshot, resume)) => {
            snapshot
                .apply(&mut built.system)
                .map_err(RunError::Misfit)?;
            Some(resume)
        }
        None => None,
    };
    let outcome = drying::run(&mut built.system, &cfg, &dry, observe, resume);
    let status = outcome.status.clone();
    let mut outcome_inflation = outcome.inflation;
    // a drying run's status, steps and simulated time are the whole run's
    outcome_inflation.status = status;
    outcome_inflation.steps = built.system.state.step;
    outcome_inflation.simulated_s = built.system.state.t;
    Ok(SimulateResult {
        outcome: outcome_inflation,
        scene: scene_kind,
        protocol,
        terms,
        pectin_pairs,
        states: outcome.states,
        limits: built.limits,
        params: p.clone(),
        wall_seconds: start.elapsed().as_secs_f64(),
        threads,
        warnings: built.warnings,
        n_wall: built.system.state.n_wall(),
        n_fluid: built.system.state.n_fluid(),
        r0_m: built.r0_m,
        mean_edge_m: built.mean_edge_m,
        derived: built.derived,
        system: built.system,
    })
}

impl SimulateResult {
    pub fn status(&self) -> RunStatus {
        match self.outcome.status {
            Status::Done => RunStatus::Done,
            Status::Unstable { .. } => RunStatus::Unstable,
            Status::BudgetExceeded { .. } => RunStatus::BudgetExceeded,
            Status::Stopped { .. } => RunStatus::Stopped,
        }
    }

    pub fn reason(&self) -> Option<String> {
        match &self.outcome.status {
            Status::Done => None,
            Status::Unstable {
                monitor,
                detail,
                step,
                t_s,
                ..
            } => Some(format!(
                "{monitor}: {detail} (step {step}, t = {:.4} us)",
                t_s * 1e6
            )),
            Status::BudgetExceeded {
                budget,
                detail,
                step,
                t_s,
                ..
            } => Some(format!(
                "{budget} budget: {detail} (step {step}, t = {:.4} us)",
                t_s * 1e6
            )),
            Status::Stopped { reason, .. } => Some(reason.clone()),
        }
    }

    /// Which monitor (or budget: `state-step-budget`, `state-wall-budget`) ended the run, and
    /// where: (monitor, step, t, state).
    fn ended_by(&self) -> (Option<String>, Option<u64>, Option<f64>, Option<usize>) {
        match &self.outcome.status {
            Status::Unstable {
                monitor,
                step,
                t_s,
                state,
                ..
            } => (Some(monitor.clone()), Some(*step), Some(*t_s), Some(*state)),
            Status::BudgetExceeded {
                budget,
                step,
                t_s,
                state,
                ..
            } => {
                let key = if budget == "steps" {
                    "state-step-budget"
                } else {
                    "state-wall-budget"
                };
                (Some(key.to_string()), Some(*step), Some(*t_s), Some(*state))
            }
            _ => (None, None, None, None),
        }
    }

    pub fn summary(&self) -> Summary {
        let o = &self.outcome;
        let s = &o.summary;
        let sh = &o.shape;
        let done = matches!(o.status, Status::Done);
        let (monitor, unstable_step, unstable_t_s, unstable_state) = self.ended_by();
        // the fresh state's window means stand only for a run that ended done
        let num = |x: f64| if done { finite(x) } else { None };
        let fixed = o.fixed_window.as_ref();
        let bar = self.params.inflated_fraction * self.params.turgor_pa;
        Summary {
            status: self.status(),
            reason: self.reason(),
            monitor,
            unstable_step,
            unstable_t_s,
            unstable_state,
            steady: o.steady,
            time_to_steady_s: o.time_to_steady_s,
            mce_percent: num(s.mce_percent),
            mce_wall_radius_percent: num(s.mce_wall_radius_percent),
            mce_prescribed_percent: num(s.mce_prescribed_percent),
            mean_pressure_pa: num(s.mean_pressure_pa),
            fluid_mass_kg: num(s.fluid_mass_kg),
            initial_fluid_mass_kg: finite(o.initial_fluid_mass_kg),
            fluid_mass_gain: num(s.fluid_mass_kg / o.initial_fluid_mass_kg - 1.0),
            volume_m3: num(s.volume_m3),
            wall_area_m2: num(s.wall_area_m2),
            wall_radius_m: num(s.wall_radius_m),
            fluid_radius_m: num(s.fluid_radius_m),
            hoop_model_n: num(s.hoop_model_n),
            hoop_theory_n: num(s.hoop_theory_n),
            mean_neighbours: num(s.mean_neighbours),
            area_m2: num(sh.area),
            perimeter_m: num(sh.perimeter),
            diameter_m: num(sh.diameter),
            roundness: num(sh.roundness),
            rho0_kg_m3: finite(o.rho0_kg_m3),
            steps: o.steps,
            simulated_seconds: finite(o.simulated_s),
            wall_seconds: finite(self.wall_seconds),
            steps_per_second: finite(o.steps as f64 / self.wall_seconds),
            threads: self.threads,
            n_wall: self.n_wall,
            n_fluid: self.n_fluid,
            r0_m: finite(self.r0_m),
            mean_edge_m: finite(self.mean_edge_m),
            h0_m: finite(self.system.h0),
            flux_number: finite(self.derived.flux_number),
            tau_flux_s: finite(self.derived.tau_flux_s),
            warnings: self.warnings.clone(),
            limits: LimitsRecord::from(&self.limits),
            mce_fixed_window_percent: fixed.and_then(|w| finite(w.mce_percent)),
            pressure_fixed_window_pa: fixed.and_then(|w| finite(w.mean_pressure_pa)),
            inflated: fixed.map(|w| w.mean_pressure_pa >= bar),
            scene: self.scene,
            protocol: self.protocol,
            terms: self.terms.iter().map(|t| t.to_string()).collect(),
            pectin_pairs: self.pectin_pairs,
            states: self.state_summaries(),
        }
    }

    /// One entry per state: target and achieved X/X0 and the aggregate's mean A/A0, D/D0, R/R0.
    fn state_summaries(&self) -> Vec<StateSummary> {
        let fresh = self.states.first();
        let ratio = |s: &StateOutcome, f: &dyn Fn(&drying::CellState) -> f64| {
            let f0 = fresh?;
            let n = s.cells.len().max(1) as f64;
            finite(
                s.cells
                    .iter()
                    .zip(&f0.cells)
                    .map(|(c, c0)| f(c) / f(c0))
                    .sum::<f64>()
                    / n,
            )
        };
        self.states
            .iter()
            .map(|s| {
                let n = s.cells.len().max(1) as f64;
                StateSummary {
                    state: s.index,
                    x_target: s.x_target,
                    x_over_x0: finite(s.cells.iter().map(|c| c.x_over_x0).sum::<f64>() / n),
                    area_ratio: ratio(s, &|c| c.shape.area),
                    diameter_ratio: ratio(s, &|c| c.shape.diameter),
                    roundness_ratio: ratio(s, &|c| c.shape.roundness),
                    mean_pressure_pa: finite(
                        s.cells
                            .iter()
                            .map(|c| c.summary.mean_pressure_pa)
                            .sum::<f64>()
                            / n,
                    ),
                    steady: s.steady,
                    self_intersections: s
                        .cells
                        .iter()
                        .map(|c| c.wrinkling.self_intersections)
                        .sum::<usize>(),
                    cavitated: s.cells.iter().any(|c| c.cavitated),
                }
            })
            .collect()
    }
}

/// The summary as lines of text (the fields a person looks at first).
pub fn summary_text(v: &Value) -> String {
    let mut out = String::new();
    for key in [
        "status",
        "reason",
        "steady",
        "mce_percent",
        "mean_pressure_pa",
        "fluid_mass_kg",
        "fluid_mass_gain",
        "diameter_m",
        "roundness",
        "steps",
        "simulated_seconds",
        "wall_seconds",
        "steps_per_second",
    ] {
        out.push_str(&format!("{key:>18}: {}\n", v[key]));
    }
    for w in v["warnings"].as_array().into_iter().flatten() {
        out.push_str(&format!("warning: {}\n", w.as_str().unwrap_or_default()));
    }
    out
}
