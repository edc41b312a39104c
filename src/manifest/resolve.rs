//! Layer two: the resolved experiment. Parameter values become SI numbers (a string such as
//! "6.8 um" or "5 us" is converted), axes expand into runs (product x zip groups x ablations,
//! minus exclusions), cross-field rules are checked for every run, and each run gets its
//! canonical id. All problems are reported together.

use super::raw::{Axes, RawManifest, RawValue};
use super::{At, Diag, id};
use crate::model::params::Params;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a run simulates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scene {
    /// One cell at the origin.
    Single,
    /// Two cells along x, the pectin gap apart.
    Pair,
    /// Four cells on a 2 x 2 square in the xy plane.
    Quad,
}

/// How a run drives its scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// Flux-off relaxation, then inflation to turgor until steady (physics.md 0.5).
    Inflation,
    /// Inflation, then every dryness state of `dryness-states` (physics.md 2.12, 0.6).
    Drying,
}

impl Scene {
    /// Every scene, in the order of `NAMES`.
    pub const ALL: &[Scene] = &[Scene::Single, Scene::Pair, Scene::Quad];
    pub const NAMES: &[&str] = &["single", "pair", "quad"];
    pub fn name(self) -> &'static str {
        Scene::NAMES[self as usize]
    }
    pub fn n_cells(self) -> usize {
        match self {
            Scene::Single => 1,
            Scene::Pair => 2,
            Scene::Quad => 4,
        }
    }
}

impl Protocol {
    /// Every protocol, in the order of `NAMES`.
    pub const ALL: &[Protocol] = &[Protocol::Inflation, Protocol::Drying];
    pub const NAMES: &[&str] = &["inflation", "drying"];
    pub fn name(self) -> &'static str {
        Protocol::NAMES[self as usize]
    }
}

/// When a particle frame is recorded.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrameTime {
    Start,
    End,
    /// At the first sample at or after this simulated time [s].
    At(f64),
}

/// Extra per-particle fields a frame may hold (x, y, z always).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrameField {
    Velocity,
    Density,
    Pressure,
    Mass,
    SmoothingLength,
}

impl FrameField {
    pub const NAMES: &[&str] = &[
        "velocity",
        "density",
        "pressure",
        "mass",
        "smoothing_length",
    ];
    fn parse(s: &str) -> Option<FrameField> {
        Some(match s {
            "velocity" => FrameField::Velocity,
            "density" => FrameField::Density,
            "pressure" => FrameField::Pressure,
            "mass" => FrameField::Mass,
            "smoothing_length" => FrameField::SmoothingLength,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        FrameField::NAMES[self as usize]
    }
}

#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Recording {
    pub frames: Vec<FrameTime>,
    pub fields: Vec<FrameField>,
}

/// One fully resolved run of the grid.
#[derive(Clone, Debug)]
pub struct RunSpec {
    pub id: String,
    pub label: String,
    pub scene: Scene,
    pub protocol: Protocol,
    pub material: String,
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

struct Ctx<'a> {
    file: &'a Path,
    diags: Vec<Diag>,
}

impl Ctx<'_> {
    fn err<T>(&mut self, at: &At<T>, key: &str, message: impl Into<String>) {
        self.diags.push(Diag {
            file: self.file.to_path_buf(),
            line: at.line,
            col: at.col,
            key: key.to_string(),
            message: message.into(),
        });
    }
}

/// Decimal exponents of the unit suffixes a string value may carry, by the parameter's unit.
fn unit_exponent(param_unit: &str, suffix: &str) -> Option<i32> {
    let table: &[(&str, i32)] = match param_unit {
        "m" => &[("m", 0), ("mm", -3), ("um", -6), ("µm", -6), ("nm", -9)],
        "s" => &[("s", 0), ("ms", -3), ("us", -6), ("µs", -6), ("ns", -9)],
        "Pa" => &[("Pa", 0), ("kPa", 3), ("MPa", 6)],
        "kg" => &[("kg", 0), ("g", -3)],
        other => return (suffix == other).then_some(0),
    };
    table.iter().find(|(s, _)| *s == suffix).map(|(_, e)| *e)
}

/// `num` x 10^shift, shifted in the decimal text so "6.8 um" is exactly the number 6.8e-6.
fn shift_decimal(num: &str, shift: i32) -> Option<f64> {
    let (mantissa, exp) = match num.find(['e', 'E']) {
        Some(i) => (&num[..i], num[i + 1..].parse::<i32>().ok()?),
        None => (num, 0),
    };
    mantissa.parse::<f64>().ok()?;
    format!("{mantissa}e{}", exp + shift).parse().ok()
}

/// The text `Params::set` takes for a manifest value of parameter `key` with unit `unit`.
fn value_text(v: &RawValue, unit: &str) -> Result<String, String> {
    Ok(match v {
        RawValue::Int(n) => n.to_string(),
        RawValue::Float(x) => format!("{x:e}"),
        RawValue::Bool(b) => b.to_string(),
        RawValue::Str(s) => {
            let s = s.trim();
            let split = s.find(|c: char| c.is_whitespace());
            match split.map(|i| (&s[..i], s[i..].trim())) {
                Some((num, suffix)) if num.parse::<f64>().is_ok() => {
                    let e = unit_exponent(unit, suffix).ok_or_else(|| {
                        format!("unit `{suffix}` does not fit this parameter (its unit is {unit})")
                    })?;
                    format!("{:e}", shift_decimal(num, e).unwrap_or(f64::NAN))
                }
                _ => s.to_string(),
            }
        }
    })
}

fn param_info(key: &str) -> Option<crate::model::params::ParamInfo> {
    let norm = key.replace('_', "-");
    Params::info().into_iter().find(|i| i.key == norm)
}

/// Ablation term names and the switch each turns off.
fn term_key(term: &str) -> Option<&'static str> {
    Params::info()
        .into_iter()
        .map(|i| i.key)
        .find(|k| k.strip_prefix("term-") == Some(term))
}

fn term_names() -> Vec<&'static str> {
    Params::info()
        .into_iter()
        .filter_map(|i| i.key.strip_prefix("term-"))
        .collect()
}

/// Applies one manifest value to `p`; returns the canonical key.
fn apply(
    c: &mut Ctx,
    p: &mut Params,
    key: &At<String>,
    value: &At<RawValue>,
    where_: &str,
) -> Option<String> {
    let dotted = format!("{where_}.{}", key.v);
    let Some(info) = param_info(&key.v) else {
        c.err(key, &dotted, "unknown parameter (see `harness params`)");
        return None;
    };
    match value_text(&value.v, info.unit).and_then(|t| p.set(info.key, &t)) {
        Ok(()) => Some(info.key.to_string()),
        Err(e) => {
            c.err(value, &dotted, e);
            None
        }
    }
}

/// The index in `names` of an optional named choice (0, the default, when absent); an unknown
/// name is reported and the default used so checking can go on.
fn choose(
    c: &mut Ctx,
    field: &Option<At<String>>,
    key: &str,
    what: &str,
    names: &[&str],
    hint: &str,
) -> usize {
    let Some(f) = field else { return 0 };
    match names.iter().position(|n| *n == f.v) {
        Some(i) => i,
        None => {
            c.err(
                f,
                key,
                format!(
                    "unknown {what} `{}`; expected one of: {}{hint}",
                    f.v,
                    names.join(", ")
                ),
            );
            0
        }
    }
}

/// One axis: a parameter key and its values, as checked text.
struct Axis {
    key: String,
    values: Vec<(String, At<RawValue>)>,
}

fn check_axes(c: &mut Ctx, axes: &Axes, where_: &str, seen: &mut Vec<String>) -> Vec<Axis> {
    let mut out = Vec::new();
    for (key, values) in axes {
        let dotted = format!("{where_}.{}", key.v);
        let Some(info) = param_info(&key.v) else {
            c.err(key, &dotted, "unknown parameter (see `harness params`)");
            continue;
        };
        if seen.iter().any(|k| k == info.key) {
            c.err(
                key,
                &dotted,
                "this parameter already varies on another axis",
            );
            continue;
        }
        seen.push(info.key.to_string());
        if values.is_empty() {
            c.err(key, &dotted, "an axis needs at least one value");
            continue;
        }
        let mut checked = Vec::new();
        for v in values {
            let mut scratch = Params::default();
            match value_text(&v.v, info.unit).and_then(|t| scratch.set(info.key, &t)) {
                Ok(()) => checked.push((scratch.get(info.key).unwrap_or_default(), v.clone())),
                Err(e) => c.err(v, &dotted, e),
            }
        }
        out.push(Axis {
            key: info.key.to_string(),
            values: checked,
        });
    }
    out
}

/// One dimension of the grid: a product axis, a zip group, or the ablations.
/// (key, canonical value) assignments that one point of a dimension makes.
type Assignments = Vec<(String, String)>;

struct Dim {
    /// The assignments of each point along this dimension, and its place in the file.
    points: Vec<(Assignments, At<()>)>,
}

pub fn resolve(file: &Path, m: RawManifest) -> Result<Experiment, Vec<Diag>> {
    let mut c = Ctx {
        file,
        diags: Vec::new(),
    };
    let top = At {
        v: (),
        line: 1,
        col: 1,
    };
    let name = match &m.name {
        None => {
            c.err(&top, "name", "missing: every manifest names its experiment");
            String::new()
        }
        Some(n)
            if n.v.is_empty()
                || !n
                    .v
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch)) =>
        {
            c.err(
                n,
                "name",
                "use letters, digits, '-', '_' or '.' (it names the output folder)",
            );
            String::new()
        }
        Some(n) => n.v.clone(),
    };
    let scene = Scene::ALL[choose(&mut c, &m.scene, "base.scene", "scene", Scene::NAMES, "")];
    let protocol = Protocol::ALL[choose(
        &mut c,
        &m.protocol,
        "base.protocol",
        "protocol",
        Protocol::NAMES,
        "",
    )];
    choose(
        &mut c,
        &m.material,
        "base.material",
        "material",
        &["apple"],
        "; only `apple` has published parameters (physics.md 4.5)",
    );
    let material = "apple".to_string();
    // base parameters
    let mut base = Params::default();
    for (k, v) in &m.params {
        apply(&mut c, &mut base, k, v, "base.params");
    }
    // recording
    if let Some(every) = &m.every {
        if every.v < 1 {
            c.err(every, "recording.every", "must be at least 1 step");
        } else {
            base.sample_every = every.v as usize;
        }
    }
    let mut frames = Vec::new();
    for f in &m.frames {
        match &f.v {
            RawValue::Str(s) if s == "start" => frames.push(FrameTime::Start),
            RawValue::Str(s) if s == "end" => frames.push(FrameTime::End),
            RawValue::Int(n) if *n >= 0 => frames.push(FrameTime::At(*n as f64)),
            RawValue::Float(x) if *x >= 0.0 => frames.push(FrameTime::At(*x)),
            RawValue::Str(s) => match value_text(&f.v, "s")
                .ok()
                .and_then(|t| t.parse::<f64>().ok())
            {
                Some(t) if t >= 0.0 && s.contains(' ') => frames.push(FrameTime::At(t)),
                _ => c.err(
                    f,
                    "recording.frames",
                    format!("`{s}` is not \"start\", \"end\" or a time >= 0 (s, or e.g. \"5 us\")"),
                ),
            },
            _ => c.err(
                f,
                "recording.frames",
                "a frame time is \"start\", \"end\" or a time >= 0 in s",
            ),
        }
    }
    let mut fields = Vec::new();
    for f in &m.fields {
        match FrameField::parse(&f.v) {
            Some(x) if !fields.contains(&x) => fields.push(x),
            Some(_) => c.err(f, "recording.fields", "listed twice"),
            None => c.err(
                f,
                "recording.fields",
                format!(
                    "unknown field `{}`; expected one of: {}",
                    f.v,
                    FrameField::NAMES.join(", ")
                ),
            ),
        }
    }
    fields.sort();
    let recording = Recording { frames, fields };

    // grid
    let mut seen = Vec::new();
    let mut dims: Vec<Dim> = Vec::new();
    let mut axes_order: Vec<String> = Vec::new();
    // `scene` may vary like a parameter: [grid.product] scene = ["single", "pair", "quad"]
    let (scene_axis, product): (Axes, Axes) =
        m.product.iter().cloned().partition(|(k, _)| k.v == "scene");
    for (_, values) in &scene_axis {
        let mut points = Vec::new();
        for v in values {
            match &v.v {
                RawValue::Str(name) if Scene::NAMES.contains(&name.as_str()) => {
                    points.push((vec![("scene".to_string(), name.clone())], v.place()))
                }
                _ => c.err(
                    v,
                    "grid.product.scene",
                    format!("expected one of: {}", Scene::NAMES.join(", ")),
                ),
            }
        }
        axes_order.push("scene".to_string());
        dims.push(Dim { points });
    }
    for axis in check_axes(&mut c, &product, "grid.product", &mut seen) {
        axes_order.push(axis.key.clone());
        dims.push(Dim {
            points: axis
                .values
                .iter()
                .map(|(t, at)| (vec![(axis.key.clone(), t.clone())], at.place()))
                .collect(),
        });
    }
    for group in &m.zip {
        let axes = check_axes(&mut c, &group.v, "grid.zip", &mut seen);
        if axes.is_empty() {
            if group.v.is_empty() {
                c.err(group, "grid.zip", "an empty zip group");
            }
            continue;
        }
        let n = axes[0].values.len();
        if let Some(bad) = axes.iter().find(|a| a.values.len() != n) {
            c.err(
                group,
                "grid.zip",
                format!(
                    "axes that vary together need equal lengths: `{}` has {n}, `{}` has {}",
                    axes[0].key,
                    bad.key,
                    bad.values.len()
                ),
            );
            continue;
        }
        axes_order.extend(axes.iter().map(|a| a.key.clone()));
        dims.push(Dim {
            points: (0..n)
                .map(|i| {
                    let at = &axes[0].values[i].1;
                    (
                        axes.iter()
                            .map(|a| (a.key.clone(), a.values[i].0.clone()))
                            .collect(),
                        at.place(),
                    )
                })
                .collect(),
        });
    }
    let mut ablation_names = Vec::new();
    if !m.ablations.is_empty() {
        let mut points = Vec::new();
        for (name, terms) in &m.ablations {
            let mut assign = vec![("ablation".to_string(), name.v.clone())];
            for t in terms {
                match term_key(&t.v) {
                    Some(k) => assign.push((k.to_string(), "false".to_string())),
                    None => c.err(
                        t,
                        &format!("grid.ablations.{}", name.v),
                        format!(
                            "unknown force term `{}`; expected one of: {}",
                            t.v,
                            term_names().join(", ")
                        ),
                    ),
                }
            }
            ablation_names.push(name.v.clone());
            points.push((assign, name.place()));
        }
        axes_order.push("ablation".to_string());
        dims.push(Dim { points });
    }
    // named cases: one axis "case", each point its own overrides
    let mut case_names = Vec::new();
    if !m.cases.is_empty() {
        let mut points = Vec::new();
        for (name, entries) in &m.cases {
            let here = format!("grid.cases.{}", name.v);
            if case_names.contains(&name.v) {
                c.err(name, &here, "a case of this name is already defined");
            }
            let mut assign = vec![("case".to_string(), name.v.clone())];
            for (k, v) in entries {
                let dotted = format!("{here}.{}", k.v);
                let named = |names: &[&str]| match &v.v {
                    RawValue::Str(s) if names.contains(&s.as_str()) => Some(s.clone()),
                    _ => None,
                };
                if k.v == "scene" || k.v == "protocol" {
                    let names = if k.v == "scene" {
                        Scene::NAMES
                    } else {
                        Protocol::NAMES
                    };
                    match named(names) {
                        Some(s) => assign.push((k.v.clone(), s)),
                        None => c.err(v, &dotted, format!("expected one of: {}", names.join(", "))),
                    }
                    continue;
                }
                let Some(info) = param_info(&k.v) else {
                    c.err(k, &dotted, "unknown parameter (see `harness params`)");
                    continue;
                };
                if axes_order.iter().any(|a| a == info.key) {
                    c.err(
                        k,
                        &dotted,
                        "already an axis of this grid: a case may not set it too",
                    );
                    continue;
                }
                let mut scratch = Params::default();
                match value_text(&v.v, info.unit).and_then(|t| scratch.set(info.key, &t)) {
                    Ok(()) => assign.push((
                        info.key.to_string(),
                        scratch.get(info.key).unwrap_or_default(),
                    )),
                    Err(e) => c.err(v, &dotted, e),
                }
            }
            case_names.push(name.v.clone());
            points.push((assign, name.place()));
        }
        axes_order.push("case".to_string());
        dims.push(Dim { points });
    }
    // exclusions: keys must be axes
    let mut excludes: Vec<(Vec<(String, String)>, &At<_>)> = Vec::new();
    for e in &m.exclude {
        let mut conds = Vec::new();
        for (k, v) in &e.v {
            if k.v == "scene" {
                match &v.v {
                    RawValue::Str(name) if axes_order.iter().any(|a| a == "scene") => {
                        conds.push(("scene".to_string(), name.clone()))
                    }
                    _ => c.err(
                        v,
                        "grid.exclude.scene",
                        "the scene is not an axis of this grid, or this is not a scene name",
                    ),
                }
                continue;
            }
            // the named axes: a value must be one of their names
            let named = [
                (
                    "case",
                    &case_names,
                    "not the name of a case in [grid.cases]",
                ),
                (
                    "ablation",
                    &ablation_names,
                    "not the name of an ablation in [grid.ablations]",
                ),
            ];
            if let Some((axis, names, bad)) = named.iter().find(|n| k.v == n.0) {
                match &v.v {
                    RawValue::Str(s) if names.contains(s) => {
                        conds.push((axis.to_string(), s.clone()))
                    }
                    _ => c.err(v, &format!("grid.exclude.{axis}"), *bad),
                }
                continue;
            }
            let Some(info) = param_info(&k.v) else {
                c.err(k, &format!("grid.exclude.{}", k.v), "unknown parameter");
                continue;
            };
            if !axes_order.iter().any(|a| a == info.key) {
                c.err(
                    k,
                    &format!("grid.exclude.{}", k.v),
                    "not an axis of this grid: exclusions match axis values",
                );
                continue;
            }
            let mut scratch = Params::default();
            match value_text(&v.v, info.unit).and_then(|t| scratch.set(info.key, &t)) {
                Ok(()) => conds.push((
                    info.key.to_string(),
                    scratch.get(info.key).unwrap_or_default(),
                )),
                Err(err) => c.err(v, &format!("grid.exclude.{}", k.v), err),
            }
        }
        excludes.push((conds, e));
    }
    if !c.diags.is_empty() {
        return Err(c.diags);
    }

    // expansion: the Cartesian product of the dimensions, in order
    let mut combos: Vec<Vec<usize>> = vec![vec![]];
    for d in &dims {
        combos = combos
            .into_iter()
            .flat_map(|prefix| {
                (0..d.points.len()).map(move |i| {
                    let mut v = prefix.clone();
                    v.push(i);
                    v
                })
            })
            .collect();
    }
    let mut runs: Vec<RunSpec> = Vec::new();
    let mut ids: BTreeMap<String, usize> = BTreeMap::new();
    let mut used_excludes = vec![false; excludes.len()];
    for combo in combos {
        let assigns: Vec<&(String, String)> = combo
            .iter()
            .enumerate()
            .flat_map(|(d, &i)| dims[d].points[i].0.iter())
            .collect();
        let place = combo
            .iter()
            .enumerate()
            .map(|(d, &i)| dims[d].points[i].1.clone())
            .next_back()
            .unwrap_or(top.clone());
        let value_of = |key: &str| {
            assigns
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.clone())
        };
        if let Some(ei) = excludes.iter().position(|(conds, _)| {
            !conds.is_empty()
                && conds
                    .iter()
                    .all(|(k, v)| value_of(k).as_deref() == Some(v.as_str()))
        }) {
            used_excludes[ei] = true;
            continue;
        }
        let mut p = base.clone();
        let mut ablation = None;
        let (mut scene, mut protocol) = (scene, protocol);
        for (k, v) in &assigns {
            if k == "ablation" {
                ablation = Some(v.clone());
            } else if k == "case" {
                // names the run; its overrides follow as assignments of their own
            } else if k == "scene" {
                scene = Scene::ALL[Scene::NAMES.iter().position(|n| n == v).unwrap_or(0)];
            } else if k == "protocol" {
                protocol = Protocol::ALL[Protocol::NAMES.iter().position(|n| n == v).unwrap_or(0)];
            } else if let Err(e) = p.set(k, v) {
                c.err(&place, k, e);
            }
        }
        for e in p.validate() {
            c.err(
                &place,
                "grid",
                format!("in the run {}: {e}", label_of(&axes_order, &assigns)),
            );
        }
        let varying: Vec<(String, String)> = axes_order
            .iter()
            .filter_map(|k| value_of(k).map(|v| (k.clone(), v)))
            .collect();
        let id = id::run_id(scene, protocol, &material, &p, &recording);
        if let Some(&other) = ids.get(&id) {
            c.err(
                &place,
                "grid",
                format!(
                    "duplicate run: {} is the same run as {} (id {id})",
                    label_of(&axes_order, &assigns),
                    runs[other].label
                ),
            );
            continue;
        }
        ids.insert(id.clone(), runs.len());
        runs.push(RunSpec {
            id,
            label: label_of(&axes_order, &assigns),
            scene,
            protocol,
            material: material.clone(),
            params: p,
            recording: recording.clone(),
            varying,
            ablation,
        });
    }
    for (i, used) in used_excludes.iter().enumerate() {
        if !used {
            c.err(excludes[i].1, "grid.exclude", "matches no run of the grid");
        }
    }
    if runs.is_empty() && c.diags.is_empty() {
        c.err(&top, "grid", "the grid has no runs left");
    }
    if !c.diags.is_empty() {
        return Err(c.diags);
    }
    Ok(Experiment {
        name,
        description: m.description.unwrap_or_default(),
        file: file.to_path_buf(),
        axes: axes_order,
        runs,
    })
}

impl RunSpec {
    /// A one-run experiment's run from parameters alone (`harness simulate`).
    pub fn from_params(params: Params, recording: Recording) -> RunSpec {
        RunSpec::with_scene(params, Scene::Single, Protocol::Inflation, recording)
    }

    /// A one-run experiment's run of a given scene and protocol.
    pub fn with_scene(
        params: Params,
        scene: Scene,
        protocol: Protocol,
        recording: Recording,
    ) -> RunSpec {
        let material = "apple".to_string();
        RunSpec {
            id: id::run_id(scene, protocol, &material, &params, &recording),
            label: "base".into(),
            scene,
            protocol,
            material,
            params,
            recording,
            varying: Vec::new(),
            ablation: None,
        }
    }
}

fn label_of(axes: &[String], assigns: &[&(String, String)]) -> String {
    let parts: Vec<String> = axes
        .iter()
        .filter_map(|k| {
            assigns
                .iter()
                .find(|(a, _)| a == k)
                .map(|(_, v)| format!("{k}={v}"))
        })
        .collect();
    if parts.is_empty() {
        "base".to_string()
    } else {
        parts.join(" ")
    }
}
