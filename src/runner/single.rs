//! One run of the inflation protocol on one cell, timed, with its summary. Both `harness
//! simulate` and the plan executor drive runs through here; what happens to the samples (series
//! rows, frames, a progress bar) is the caller's observer.

use crate::model::inflation::{self, Outcome, Sample, Status};
use crate::model::limits::Limits;
use crate::model::params::Params;
use crate::model::system::System;
use crate::scene;
use serde_json::{Value, json};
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
}

/// Builds and runs the single-cell inflation; `observe` sees every sample and may stop the run.
pub fn run(
    p: &Params,
    threads: usize,
    observe: &mut dyn FnMut(&Sample, &System) -> bool,
) -> Result<SimulateResult, Vec<String>> {
    let start = Instant::now();
    let mut built = scene::single_cell(p)?;
    let cfg = scene::inflation_config(p, &built);
    let outcome = inflation::run(&mut built.system, &cfg, observe);
    Ok(SimulateResult {
        outcome,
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

/// Replaces non-finite numbers by null so the JSON is valid and never holds NaN.
fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

impl SimulateResult {
    pub fn status_name(&self) -> &'static str {
        match self.outcome.status {
            Status::Done => "done",
            Status::Unstable { .. } => "unstable",
            Status::Stopped { .. } => "stopped",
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
            } => Some(format!(
                "{monitor}: {detail} (step {step}, t = {:.4} us)",
                t_s * 1e6
            )),
            Status::Stopped { reason, .. } => Some(reason.clone()),
        }
    }

    pub fn summary_json(&self) -> Value {
        let o = &self.outcome;
        let s = &o.summary;
        let sh = &o.shape;
        let done = matches!(o.status, Status::Done);
        let (monitor, at_step, at_t) = match &o.status {
            Status::Unstable {
                monitor, step, t_s, ..
            } => (Some(monitor.clone()), Some(*step), Some(*t_s)),
            _ => (None, None, None),
        };
        let num = |x: f64| if done { finite(x) } else { Value::Null };
        let mut v = json!({
            "status": self.status_name(),
            "reason": self.reason(),
            "monitor": monitor,
            "unstable_step": at_step,
            "unstable_t_s": at_t,
            "steady": o.steady,
            "time_to_steady_s": o.time_to_steady_s,
            "mce_percent": num(s.mce_percent),
            "mce_wall_radius_percent": num(s.mce_wall_radius_percent),
            "mce_prescribed_percent": num(s.mce_prescribed_percent),
            "mean_pressure_pa": num(s.mean_pressure_pa),
            "fluid_mass_kg": num(s.fluid_mass_kg),
            "initial_fluid_mass_kg": finite(o.initial_fluid_mass_kg),
            "fluid_mass_gain": num(s.fluid_mass_kg / o.initial_fluid_mass_kg - 1.0),
            "volume_m3": num(s.volume_m3),
            "wall_area_m2": num(s.wall_area_m2),
            "wall_radius_m": num(s.wall_radius_m),
            "fluid_radius_m": num(s.fluid_radius_m),
            "hoop_model_n": num(s.hoop_model_n),
            "hoop_theory_n": num(s.hoop_theory_n),
            "mean_neighbours": num(s.mean_neighbours),
            "area_m2": num(sh.area),
            "perimeter_m": num(sh.perimeter),
            "diameter_m": num(sh.diameter),
            "roundness": num(sh.roundness),
            "rho0_kg_m3": finite(o.rho0_kg_m3),
            "steps": o.steps,
            "simulated_seconds": finite(o.simulated_s),
            "wall_seconds": finite(self.wall_seconds),
            "steps_per_second": finite(o.steps as f64 / self.wall_seconds),
            "threads": self.threads,
            "n_wall": self.n_wall,
            "n_fluid": self.n_fluid,
            "r0_m": finite(self.r0_m),
            "mean_edge_m": finite(self.mean_edge_m),
            "flux_number": finite(self.derived.flux_number),
            "tau_flux_s": finite(self.derived.tau_flux_s),
            "warnings": self.warnings,
        });
        let limits = serde_json::to_value(&self.limits).expect("limits serialise");
        let limits: serde_json::Map<String, Value> = limits
            .as_object()
            .expect("object")
            .iter()
            .map(|(k, x)| (k.clone(), x.as_f64().map_or(x.clone(), finite)))
            .collect();
        v["limits"] = Value::Object(limits);
        v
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
