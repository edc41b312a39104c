//! `run.json` and `running.json` as types. The writer serialises these structs; every reader
//! (`harness status`, resume, `harness simulate`, the analysis stage) deserialises them, so a
//! misspelt or missing key is an error where it is read, never a silent null. Options are
//! written as null and required on reading (`required`): an absent key is an error too.
//! Numbers that may be non-finite are `Option<f64>` (null), as in every other record.

use super::status::RunStatus;
use crate::manifest::{Protocol, Recording};
use crate::scene::Scene;
use serde::{Deserialize, Deserializer, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Reads an `Option` whose key must be present (serde takes an absent `Option` as `None`).
fn required<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    Option::<T>::deserialize(d)
}

/// `x` if finite, else `None` (written as null).
pub fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The record of a finished run (`run_id=<id>/run.json`); written last, so its presence says
/// the run is over.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    pub schema_version: u32,
    pub run_id: String,
    pub label: String,
    pub experiment: String,
    /// The manifest as it was named on the command line.
    pub manifest: String,
    pub scene: Scene,
    pub protocol: Protocol,
    pub material: String,
    #[serde(deserialize_with = "required")]
    pub ablation: Option<String>,
    /// Axis -> canonical value of the run.
    pub varying: BTreeMap<String, String>,
    /// Every parameter as the text `Params::set` takes.
    pub params: BTreeMap<String, String>,
    pub recording: Recording,
    pub code_version: String,
    pub git_rev: String,
    pub git_dirty: bool,
    pub host: String,
    pub threads: usize,
    pub jobs: usize,
    /// UTC, RFC 3339.
    pub started_at: String,
    pub ended_at: String,
    pub wall_seconds: f64,
    /// CPU time of the run's own threads [s].
    pub cpu_seconds: f64,
    /// The force terms the scene built, in evaluation order (null when the run failed).
    #[serde(deserialize_with = "required")]
    pub terms: Option<Vec<String>>,
    /// What `harness simulate --summary json` prints (null when the run failed).
    #[serde(deserialize_with = "required")]
    pub summary: Option<Summary>,
    pub status: RunStatus,
    #[serde(deserialize_with = "required")]
    pub reason: Option<String>,
}

/// The summary of a run: its status, the fresh state's window means, its cost and set-up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    pub status: RunStatus,
    #[serde(deserialize_with = "required")]
    pub reason: Option<String>,
    /// The monitor (or budget: `state-step-budget`, `state-wall-budget`) that ended the run.
    #[serde(deserialize_with = "required")]
    pub monitor: Option<String>,
    #[serde(deserialize_with = "required")]
    pub unstable_step: Option<u64>,
    #[serde(deserialize_with = "required")]
    pub unstable_t_s: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub unstable_state: Option<usize>,
    pub steady: bool,
    #[serde(deserialize_with = "required")]
    pub time_to_steady_s: Option<f64>,
    // window means of the fresh state (null unless the run ended done)
    #[serde(deserialize_with = "required")]
    pub mce_percent: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub mce_wall_radius_percent: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub mce_prescribed_percent: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub mean_pressure_pa: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub fluid_mass_kg: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub initial_fluid_mass_kg: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub fluid_mass_gain: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub volume_m3: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub wall_area_m2: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub wall_radius_m: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub fluid_radius_m: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub hoop_model_n: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub hoop_theory_n: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub mean_neighbours: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub area_m2: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub perimeter_m: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub diameter_m: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub roundness: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub rho0_kg_m3: Option<f64>,
    pub steps: u64,
    #[serde(deserialize_with = "required")]
    pub simulated_seconds: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub wall_seconds: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub steps_per_second: Option<f64>,
    pub threads: usize,
    pub n_wall: usize,
    pub n_fluid: usize,
    #[serde(deserialize_with = "required")]
    pub r0_m: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub mean_edge_m: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub h0_m: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub flux_number: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub tau_flux_s: Option<f64>,
    pub warnings: Vec<String>,
    pub limits: LimitsRecord,
    /// The seed's Table 2 reading: the MCE over a fixed window after the relaxation.
    #[serde(deserialize_with = "required")]
    pub mce_fixed_window_percent: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub pressure_fixed_window_pa: Option<f64>,
    /// Whether the fixed window's pressure reached `inflated-fraction` of the turgor.
    #[serde(deserialize_with = "required")]
    pub inflated: Option<bool>,
    pub scene: Scene,
    pub protocol: Protocol,
    pub terms: Vec<String>,
    pub pectin_pairs: usize,
    /// The fresh state and every dryness state reached.
    pub states: Vec<StateSummary>,
}

/// The time-step limits of a run (`model::limits::Limits`, non-finite values as null).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsRecord {
    #[serde(deserialize_with = "required")]
    pub acoustic_s: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub viscous_s: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub spring_s: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub damping_s: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub mass_flux_s: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub flux_relaxation_s: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub laplacian_lambda_max: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub dt_s: Option<f64>,
    pub binding: String,
    #[serde(deserialize_with = "required")]
    pub smallest_s: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub dt_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub acoustic_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub viscous_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub spring_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub damping_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub mass_flux_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub flux_relaxation_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub flux_gain: Option<f64>,
}

impl From<&crate::model::limits::Limits> for LimitsRecord {
    fn from(l: &crate::model::limits::Limits) -> LimitsRecord {
        LimitsRecord {
            acoustic_s: finite(l.acoustic_s),
            viscous_s: finite(l.viscous_s),
            spring_s: finite(l.spring_s),
            damping_s: finite(l.damping_s),
            mass_flux_s: finite(l.mass_flux_s),
            flux_relaxation_s: finite(l.flux_relaxation_s),
            laplacian_lambda_max: finite(l.laplacian_lambda_max),
            dt_s: finite(l.dt_s),
            binding: l.binding.to_string(),
            smallest_s: finite(l.smallest_s),
            dt_ratio: finite(l.dt_ratio),
            acoustic_ratio: finite(l.acoustic_ratio),
            viscous_ratio: finite(l.viscous_ratio),
            spring_ratio: finite(l.spring_ratio),
            damping_ratio: finite(l.damping_ratio),
            mass_flux_ratio: finite(l.mass_flux_ratio),
            flux_relaxation_ratio: finite(l.flux_relaxation_ratio),
            flux_gain: finite(l.flux_gain),
        }
    }
}

/// One state of the summary: target and achieved X/X0 and the aggregate's mean shape ratios.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSummary {
    pub state: usize,
    pub x_target: f64,
    #[serde(deserialize_with = "required")]
    pub x_over_x0: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub area_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub diameter_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub roundness_ratio: Option<f64>,
    #[serde(deserialize_with = "required")]
    pub mean_pressure_pa: Option<f64>,
    pub steady: bool,
    pub self_intersections: usize,
    pub cavitated: bool,
}

/// `running.json`: the only file of a run's folder while a process runs it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Running {
    pub pid: u32,
    /// The process's start time (`provenance::process_start`), so a later process that reused
    /// the pid is not taken for it.
    #[serde(deserialize_with = "required")]
    pub pid_start: Option<u64>,
    pub host: String,
    pub started_at: String,
}

/// Reads and parses a JSON record, naming the file in the error.
pub fn read<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes a JSON record atomically (pretty, one trailing newline).
pub fn write<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let v = serde_json::to_value(value).map_err(std::io::Error::other)?;
    super::publish_json(path, &v)
}
