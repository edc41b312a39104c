//! What one run of a grid is: its scene, protocol, material, parameters and recording, with its
//! canonical id (id.rs; resolve.rs makes runs); and the experiment, the runs of one manifest. The words of every enum come from
//! one list each (`named_enum!`); a material is data (material.rs).

use crate::model::params::Params;
use crate::named::named_enum;
use crate::scene::Scene;
use std::path::PathBuf;

named_enum! {
    /// How a run drives its scene.
    pub enum Protocol {
        /// Flux-off relaxation, then inflation to turgor until steady (docs/model.md 0.5).
        Inflation = "inflation",
        /// Inflation, then every dryness state of `dryness-states` (docs/model.md 2.12, 0.6).
        Drying = "drying",
    }
}

/// The parameter set a run starts from (material.rs reads it), by the name its run id and records
/// give it: a built-in material's (data/materials/<name>.toml; `apple`, the seed's Table 1, is the
/// only published one, docs/model.md 4.5) or, for a user's file, its path as the manifest writes
/// it (ending in `.toml`, so it never reads as a built-in name, and a run from it never has a
/// built-in's id).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Material {
    name: String,
}

impl Material {
    pub fn named(name: &str) -> Material {
        Material { name: name.into() }
    }

    /// The seed's apple cell, whose values are the parameters' defaults.
    pub fn apple() -> Material {
        Material::named("apple")
    }

    pub fn name(&self) -> &str {
        &self.name
    }
}

impl std::fmt::Display for Material {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name)
    }
}

named_enum! {
    /// Extra per-particle fields a frame may hold (x, y, z always).
    pub enum FrameField {
        Velocity = "velocity",
        Density = "density",
        Pressure = "pressure",
        Mass = "mass",
        SmoothingLength = "smoothing_length",
    }
}

/// When a particle frame is recorded.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrameTime {
    Start,
    End,
    /// At every measured state (the fresh state, then each dryness state), as it was measured.
    States,
    /// At the first sample at or after this simulated time [s].
    At(f64),
}

/// What a run records beyond its series and states. Part of the run id (its JSON form).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recording {
    pub frames: Vec<FrameTime>,
    pub fields: Vec<FrameField>,
}

impl Recording {
    /// No frames.
    pub fn none() -> Recording {
        Recording {
            frames: Vec::new(),
            fields: Vec::new(),
        }
    }
}

/// One fully resolved run of the grid.
#[derive(Clone, Debug)]
pub struct RunSpec {
    pub id: String,
    pub label: String,
    pub scene: Scene,
    pub protocol: Protocol,
    pub material: Material,
    pub params: Params,
    pub recording: Recording,
    /// The axis values of this run, canonical text, in axis order (ablation last).
    pub varying: Vec<(String, String)>,
    pub ablation: Option<String>,
}

#[derive(Clone, Debug)]
pub struct Experiment {
    pub name: String,
    pub description: String,
    pub file: PathBuf,
    /// Keys that vary across the grid (parameter keys, then "ablation").
    pub axes: Vec<String>,
    pub runs: Vec<RunSpec>,
}

impl Experiment {
    /// The one-run experiment `name` of `spec` (`harness simulate`).
    pub fn single(name: &str, description: &str, spec: RunSpec) -> Experiment {
        Experiment {
            name: name.into(),
            description: description.into(),
            file: "<flags>".into(),
            axes: Vec::new(),
            runs: vec![spec],
        }
    }
}
