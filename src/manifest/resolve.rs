//! Layer two: the resolved experiment. Parameter values become SI numbers (a string such as
//! "6.8 um" or "5 us" is converted), axes expand into runs (product x zip groups x ablations,
//! minus exclusions), cross-field rules are checked for every run, and each run gets its
//! canonical id. All problems are reported together.

use super::raw::{Axes, RawManifest, RawValue};
use super::spec::{Experiment, FrameField, FrameTime, Material, Protocol, Recording, RunSpec};
use super::{At, Diag, id, material};
use crate::model::params::{Invalid, Params};
use crate::scene::Scene;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The file being checked (a manifest, or a material file it names) and its problems so far.
pub(super) struct Ctx<'a> {
    pub(super) file: &'a Path,
    pub(super) diags: Vec<Diag>,
}

impl Ctx<'_> {
    pub(super) fn err<T>(&mut self, at: &At<T>, key: &str, message: impl Into<String>) {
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

pub(super) fn param_info(key: &str) -> Option<crate::model::params::ParamInfo> {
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
        let checked = values
            .iter()
            .filter_map(|v| canonical(c, info, v, &dotted).map(|t| (t, v.clone())))
            .collect();
        out.push(Axis {
            key: info.key.to_string(),
            values: checked,
        });
    }
    out
}

/// (key, canonical value) assignments that one point of a dimension makes.
type Assignments = Vec<(String, String)>;

/// One dimension of the grid: a product axis, a zip group, the ablations or the cases.
struct Dim {
    /// The assignments of each point along this dimension, and its place in the file.
    points: Vec<(Assignments, At<()>)>,
}

/// The grid before expansion: its dimensions in order, and the axes they set.
#[derive(Default)]
struct Grid {
    dims: Vec<Dim>,
    /// Axis names in label order (parameter keys, `scene`, `ablation`, `case`).
    axes: Vec<String>,
    /// Parameters already on an axis (an axis may not repeat one).
    seen: Vec<String>,
    ablation_names: Vec<String>,
    case_names: Vec<String>,
}

/// The base run: what every run of the grid starts from.
struct Base {
    scene: Scene,
    protocol: Protocol,
    material: Material,
    params: Params,
    recording: Recording,
    /// Where `[base.params]` set each parameter: its canonical key -> (its dotted key as
    /// written, the value's place), so a rule it breaks is reported at its line.
    set_at: BTreeMap<String, (String, At<()>)>,
}

/// The most runs a grid may expand to unless `grid.max-runs` allows more: a thousand times the
/// largest study of experiments/, small enough that the specs and the plan of a grid at the
/// limit fit in memory many times over.
pub const DEFAULT_MAX_RUNS: u64 = 100_000;

/// The most `grid.max-runs` may allow: ten times the default.
pub const MAX_RUNS_CEILING: u64 = 1_000_000;

/// One `[[grid.exclude]]` table: (axis, value) conditions, and where it stands.
type Exclusion<'m> = (Vec<(String, String)>, &'m At<crate::manifest::raw::Entries>);

const TOP: At<()> = At {
    v: (),
    line: 1,
    col: 1,
};

/// Layer two: checks the mirror struct and expands it into runs (all problems at once).
pub fn resolve(file: &Path, m: RawManifest) -> Result<Experiment, Vec<Diag>> {
    let mut c = Ctx {
        file,
        diags: Vec::new(),
    };
    let name = experiment_name(&mut c, &m);
    let base = base_run(&mut c, &m);
    let mut grid = Grid::default();
    scene_axis(&mut c, &m, &mut grid);
    product_axes(&mut c, &m, &mut grid);
    zip_groups(&mut c, &m, &mut grid);
    ablations(&mut c, &m, &mut grid);
    cases(&mut c, &m, &mut grid);
    let excludes = exclusions(&mut c, &m, &grid);
    grid_size(&mut c, &m, &grid);
    if !c.diags.is_empty() {
        return Err(c.diags);
    }
    let runs = expand(&mut c, &grid, &base, &excludes);
    if !c.diags.is_empty() {
        return Err(c.diags);
    }
    Ok(Experiment {
        name,
        description: m.description.unwrap_or_default(),
        file: file.to_path_buf(),
        axes: grid.axes,
        runs,
    })
}

/// `name`: required, and safe as a folder name.
fn experiment_name(c: &mut Ctx, m: &RawManifest) -> String {
    match &m.name {
        None => {
            c.err(&TOP, "name", "missing: every manifest names its experiment");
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
        Some(n) if n.v.starts_with('.') => {
            c.err(
                n,
                "name",
                "may not start with '.' (`.` and `..` would name a folder outside the output \
                 folder, and a hidden folder is easy to lose)",
            );
            String::new()
        }
        Some(n) => n.v.clone(),
    }
}

/// `[base]` and `[recording]`.
fn base_run(c: &mut Ctx, m: &RawManifest) -> Base {
    let scene = Scene::ALL[choose(c, &m.scene, "base.scene", "scene", Scene::NAMES, "")];
    let protocol = Protocol::ALL[choose(
        c,
        &m.protocol,
        "base.protocol",
        "protocol",
        Protocol::NAMES,
        "",
    )];
    // the defaults, then the material's values, then the manifest's (its axes and cases last)
    let mut params = Params::default();
    let material = material_of(c, &m.material, &mut params);
    let mut set_at = BTreeMap::new();
    for (k, v) in &m.params {
        if let Some(key) = apply(c, &mut params, k, v, "base.params") {
            set_at.insert(key, (format!("base.params.{}", k.v), v.place()));
        }
    }
    if let Some(every) = &m.every {
        if every.v < 1 {
            c.err(every, "recording.every", "must be at least 1 step");
        } else {
            params.sample_every = every.v as usize;
        }
    }
    let recording = Recording {
        frames: frame_times(c, &m.frames),
        fields: frame_fields(c, &m.fields),
    };
    Base {
        scene,
        protocol,
        material,
        params,
        recording,
        set_at,
    }
}

/// `base.material`: a built-in material (apple when absent) or a user's file ending in `.toml`,
/// its path relative to the manifest's folder; sets the parameters it sets on `p`. A problem in
/// the material file is reported in that file.
fn material_of(c: &mut Ctx, field: &Option<At<String>>, p: &mut Params) -> Material {
    let (material, file, text) = match field {
        Some(f) if f.v.ends_with(".toml") => {
            let path = c.file.parent().unwrap_or(Path::new("")).join(&f.v);
            match super::read_text(&path) {
                Ok(text) => (Material::named(&f.v), path, text),
                Err(e) => {
                    c.err(
                        f,
                        "base.material",
                        format!("cannot read the material file {}: {e}", path.display()),
                    );
                    return Material::named(&f.v);
                }
            }
        }
        _ => {
            let names: Vec<&str> = material::BUILT_IN.iter().map(|(n, _)| *n).collect();
            let (name, text) = material::BUILT_IN[choose(
                c,
                field,
                "base.material",
                "material",
                &names,
                ", or a material file ending in `.toml`; only `apple` has published parameters \
                 (docs/model.md 4.5)",
            )];
            let path = PathBuf::from(format!("data/materials/{name}.toml"));
            (Material::named(name), path, text.to_string())
        }
    };
    match material::read(&file, &text) {
        Ok(read) => {
            for (k, v) in &read.params {
                p.set(k, v).expect("material::read checked the value");
            }
        }
        Err(d) => c.diags.extend(d),
    }
    material
}

/// `recording.frames`: "start", "end" or a time >= 0.
fn frame_times(c: &mut Ctx, raw: &[At<RawValue>]) -> Vec<FrameTime> {
    let mut frames = Vec::new();
    for f in raw {
        match &f.v {
            RawValue::Str(s) if s == "start" => frames.push(FrameTime::Start),
            RawValue::Str(s) if s == "end" => frames.push(FrameTime::End),
            RawValue::Str(s) if s == "states" => frames.push(FrameTime::States),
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
                    format!("`{s}` is not \"start\", \"end\", \"states\" or a time >= 0 (s, or e.g. \"5 us\")"),
                ),
            },
            _ => c.err(
                f,
                "recording.frames",
                "a frame time is \"start\", \"end\", \"states\" or a time >= 0 in s",
            ),
        }
    }
    frames
}

/// `recording.fields`, each once, in a fixed order (part of the run id).
fn frame_fields(c: &mut Ctx, raw: &[At<String>]) -> Vec<FrameField> {
    let mut fields = Vec::new();
    for f in raw {
        match FrameField::parse(&f.v) {
            Some(x) if !fields.contains(&x) => fields.push(x),
            Some(_) => c.err(f, "recording.fields", "listed twice"),
            None => c.err(
                f,
                "recording.fields",
                format!(
                    "unknown field `{}`; expected {}",
                    f.v,
                    FrameField::expected()
                ),
            ),
        }
    }
    fields.sort();
    fields
}

/// `scene` may vary like a parameter: `[grid.product] scene = ["single", "pair", "quad"]`.
fn scene_axis(c: &mut Ctx, m: &RawManifest, g: &mut Grid) {
    for (_, values) in m.product.iter().filter(|(k, _)| k.v == "scene") {
        let mut points = Vec::new();
        for v in values {
            match &v.v {
                RawValue::Str(name) if Scene::parse(name).is_some() => {
                    points.push((vec![("scene".to_string(), name.clone())], v.place()))
                }
                _ => c.err(
                    v,
                    "grid.product.scene",
                    format!("expected {}", Scene::expected()),
                ),
            }
        }
        g.axes.push("scene".to_string());
        g.dims.push(Dim { points });
    }
}

/// `[grid.product]`: one dimension per parameter axis.
fn product_axes(c: &mut Ctx, m: &RawManifest, g: &mut Grid) {
    let product: Axes = m
        .product
        .iter()
        .filter(|(k, _)| k.v != "scene")
        .cloned()
        .collect();
    for axis in check_axes(c, &product, "grid.product", &mut g.seen) {
        g.axes.push(axis.key.clone());
        g.dims.push(Dim {
            points: axis
                .values
                .iter()
                .map(|(t, at)| (vec![(axis.key.clone(), t.clone())], at.place()))
                .collect(),
        });
    }
}

/// `[[grid.zip]]`: one dimension per group, its axes varying together.
fn zip_groups(c: &mut Ctx, m: &RawManifest, g: &mut Grid) {
    for group in &m.zip {
        let axes = check_axes(c, &group.v, "grid.zip", &mut g.seen);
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
        g.axes.extend(axes.iter().map(|a| a.key.clone()));
        g.dims.push(Dim {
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
}

/// `[grid.ablations]`: one axis `ablation`, each point a set of terms switched off.
fn ablations(c: &mut Ctx, m: &RawManifest, g: &mut Grid) {
    if m.ablations.is_empty() {
        return;
    }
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
        g.ablation_names.push(name.v.clone());
        points.push((assign, name.place()));
    }
    g.axes.push("ablation".to_string());
    g.dims.push(Dim { points });
}

/// `[grid.cases.<name>]`: one axis `case`, each point its own overrides.
fn cases(c: &mut Ctx, m: &RawManifest, g: &mut Grid) {
    if m.cases.is_empty() {
        return;
    }
    let mut points = Vec::new();
    for (name, entries) in &m.cases {
        let here = format!("grid.cases.{}", name.v);
        if g.case_names.contains(&name.v) {
            c.err(name, &here, "a case of this name is already defined");
        }
        let mut assign = vec![("case".to_string(), name.v.clone())];
        for (k, v) in entries {
            if let Some(a) = case_entry(c, &g.axes, &here, k, v) {
                assign.push(a);
            }
        }
        g.case_names.push(name.v.clone());
        points.push((assign, name.place()));
    }
    g.axes.push("case".to_string());
    g.dims.push(Dim { points });
}

/// One override of a case: a parameter, `scene` or `protocol` (none that is already an axis).
fn case_entry(
    c: &mut Ctx,
    axes: &[String],
    here: &str,
    k: &At<String>,
    v: &At<RawValue>,
) -> Option<(String, String)> {
    let dotted = format!("{here}.{}", k.v);
    if k.v == "scene" && axes.iter().any(|a| a == "scene") {
        c.err(
            k,
            &dotted,
            "the scene is an axis of this grid: a case may not set it too",
        );
        return None;
    }
    if k.v == "scene" || k.v == "protocol" {
        let (known, expected) = if k.v == "scene" {
            (Scene::NAMES, Scene::expected())
        } else {
            (Protocol::NAMES, Protocol::expected())
        };
        return match &v.v {
            RawValue::Str(s) if known.contains(&s.as_str()) => Some((k.v.clone(), s.clone())),
            _ => {
                c.err(v, &dotted, format!("expected {expected}"));
                None
            }
        };
    }
    let Some(info) = param_info(&k.v) else {
        c.err(k, &dotted, "unknown parameter (see `harness params`)");
        return None;
    };
    if axes.iter().any(|a| a == info.key) {
        c.err(
            k,
            &dotted,
            "already an axis of this grid: a case may not set it too",
        );
        return None;
    }
    canonical(c, info, v, &dotted).map(|t| (info.key.to_string(), t))
}

/// The canonical text of a manifest value of parameter `info` (as `Params::get` gives it back).
pub(super) fn canonical(
    c: &mut Ctx,
    info: crate::model::params::ParamInfo,
    v: &At<RawValue>,
    dotted: &str,
) -> Option<String> {
    let mut scratch = Params::default();
    match value_text(&v.v, info.unit).and_then(|t| scratch.set(info.key, &t)) {
        Ok(()) => Some(scratch.get(info.key).unwrap_or_default()),
        Err(e) => {
            c.err(v, dotted, e);
            None
        }
    }
}

/// `[[grid.exclude]]`: each table's conditions; every key must be an axis of the grid.
fn exclusions<'m>(c: &mut Ctx, m: &'m RawManifest, g: &Grid) -> Vec<Exclusion<'m>> {
    let mut excludes = Vec::new();
    for e in &m.exclude {
        let mut conds = Vec::new();
        for (k, v) in &e.v {
            if let Some(cond) = exclusion_condition(c, g, k, v) {
                conds.push(cond);
            }
        }
        excludes.push((conds, e));
    }
    excludes
}

/// One (axis, value) condition of an exclusion.
fn exclusion_condition(
    c: &mut Ctx,
    g: &Grid,
    k: &At<String>,
    v: &At<RawValue>,
) -> Option<(String, String)> {
    let dotted = format!("grid.exclude.{}", k.v);
    if k.v == "scene" {
        return match &v.v {
            RawValue::Str(name) if g.axes.iter().any(|a| a == "scene") => {
                Some(("scene".to_string(), name.clone()))
            }
            _ => {
                c.err(
                    v,
                    "grid.exclude.scene",
                    "the scene is not an axis of this grid, or this is not a scene name",
                );
                None
            }
        };
    }
    // the named axes: a value must be one of their names
    let named = [
        (
            "case",
            &g.case_names,
            "not the name of a case in [grid.cases]",
        ),
        (
            "ablation",
            &g.ablation_names,
            "not the name of an ablation in [grid.ablations]",
        ),
    ];
    if let Some((axis, names, bad)) = named.iter().find(|n| k.v == n.0) {
        return match &v.v {
            RawValue::Str(s) if names.contains(s) => Some((axis.to_string(), s.clone())),
            _ => {
                c.err(v, &format!("grid.exclude.{axis}"), *bad);
                None
            }
        };
    }
    let Some(info) = param_info(&k.v) else {
        c.err(k, &dotted, "unknown parameter");
        return None;
    };
    if !g.axes.iter().any(|a| a == info.key) {
        c.err(
            k,
            &dotted,
            "not an axis of this grid: exclusions match axis values",
        );
        return None;
    }
    canonical(c, info, v, &dotted).map(|t| (info.key.to_string(), t))
}

/// The grid's size, the product of its dimensions' lengths, known before a run is built:
/// above `grid.max-runs` (default [`DEFAULT_MAX_RUNS`], at most [`MAX_RUNS_CEILING`]) it is an
/// error that says how many runs it would be, so no typo can expand a grid that fills the
/// memory. Exclusions only remove runs, so the product bounds what they leave.
fn grid_size(c: &mut Ctx, m: &RawManifest, g: &Grid) {
    let mut limit = DEFAULT_MAX_RUNS;
    if let Some(max) = &m.max_runs {
        match u64::try_from(max.v) {
            Ok(n) if (1..=MAX_RUNS_CEILING).contains(&n) => limit = n,
            _ => {
                c.err(
                    max,
                    "grid.max-runs",
                    format!(
                        "must be an integer in 1..={MAX_RUNS_CEILING} (got {})",
                        max.v
                    ),
                );
                return;
            }
        }
    }
    let lengths: Vec<u64> = g.dims.iter().map(|d| d.points.len() as u64).collect();
    let size = lengths.iter().try_fold(1u64, |n, &l| n.checked_mul(l));
    if size.is_none_or(|n| n > limit) {
        let shown = size.map_or_else(|| "more than 2^64".to_string(), |n| n.to_string());
        let dims: Vec<String> = lengths.iter().map(u64::to_string).collect();
        c.err(
            &TOP,
            "grid",
            format!(
                "the grid would have {shown} runs ({}), above the limit of {limit}; \
                 `grid.max-runs` raises it (up to {MAX_RUNS_CEILING})",
                dims.join(" x ")
            ),
        );
    }
}

/// Every combination of the dimensions' points, in order (the last dimension fastest).
fn combinations(dims: &[Dim]) -> Vec<Vec<usize>> {
    let mut combos: Vec<Vec<usize>> = vec![vec![]];
    for d in dims {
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
    combos
}

/// The runs of the grid: every combination not excluded, checked, with its id (a duplicate id
/// is an error, and so is an exclusion that matches nothing).
fn expand(c: &mut Ctx, g: &Grid, base: &Base, excludes: &[Exclusion]) -> Vec<RunSpec> {
    let mut runs: Vec<RunSpec> = Vec::new();
    let mut ids: BTreeMap<String, usize> = BTreeMap::new();
    let mut used_excludes = vec![false; excludes.len()];
    for combo in combinations(&g.dims) {
        let assigns: Vec<&(String, String)> = combo
            .iter()
            .enumerate()
            .flat_map(|(d, &i)| g.dims[d].points[i].0.iter())
            .collect();
        let place = combo
            .iter()
            .enumerate()
            .map(|(d, &i)| g.dims[d].points[i].1.clone())
            .next_back()
            .unwrap_or(TOP);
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
        let label = label_of(&g.axes, &assigns);
        let points: Vec<&(Assignments, At<()>)> = combo
            .iter()
            .enumerate()
            .map(|(d, &i)| &g.dims[d].points[i])
            .collect();
        let spec = run_of(c, base, &assigns, &points, &place, &label);
        let varying: Vec<(String, String)> = g
            .axes
            .iter()
            .filter_map(|k| value_of(k).map(|v| (k.clone(), v)))
            .collect();
        if let Some(&other) = ids.get(&spec.id) {
            c.err(
                &place,
                "grid",
                format!(
                    "duplicate run: {label} is the same run as {} (id {})",
                    runs[other].label, spec.id
                ),
            );
            continue;
        }
        ids.insert(spec.id.clone(), runs.len());
        runs.push(RunSpec { varying, ..spec });
    }
    for (i, used) in used_excludes.iter().enumerate() {
        if !used {
            c.err(excludes[i].1, "grid.exclude", "matches no run of the grid");
        }
    }
    if runs.is_empty() && c.diags.is_empty() {
        c.err(&TOP, "grid", "the grid has no runs left");
    }
    runs
}

/// The run of one combination: the base with the combination's assignments, validated, with
/// its id (`varying` is left for the caller). A rule the run breaks is reported where a key of
/// the rule was set: at the axis value of the run that set it, else at its `[base.params]`
/// line (once for the grid), else at `place`, the run's last axis value.
fn run_of(
    c: &mut Ctx,
    base: &Base,
    assigns: &[&(String, String)],
    points: &[&(Assignments, At<()>)],
    place: &At<()>,
    label: &str,
) -> RunSpec {
    let mut p = base.params.clone();
    let mut ablation = None;
    let (mut scene, mut protocol) = (base.scene, base.protocol);
    for (k, v) in assigns {
        match k.as_str() {
            "ablation" => ablation = Some(v.clone()),
            // names the run; its overrides follow as assignments of their own
            "case" => {}
            "scene" => scene = Scene::parse(v).expect("a checked scene name"),
            "protocol" => protocol = Protocol::parse(v).expect("a checked protocol name"),
            _ => {
                if let Err(e) = p.set(k, v) {
                    c.err(place, k, e);
                }
            }
        }
    }
    for e in crate::scene::problems(&p, scene.n_cells()) {
        report_invalid(c, base, points, place, label, e);
    }
    RunSpec {
        id: id::run_id(scene, protocol, base.material.clone(), &p, &base.recording),
        label: label.to_string(),
        scene,
        protocol,
        material: base.material.clone(),
        params: p,
        recording: base.recording.clone(),
        varying: Vec::new(),
        ablation,
    }
}

/// One broken rule of a run, at the place [`run_of`] says.
fn report_invalid(
    c: &mut Ctx,
    base: &Base,
    points: &[&(Assignments, At<()>)],
    place: &At<()>,
    label: &str,
    e: Invalid,
) {
    let on_axis = e.keys.iter().find_map(|k| {
        points
            .iter()
            .find(|(assigns, _)| assigns.iter().any(|(a, _)| a == k))
    });
    if let Some((_, at)) = on_axis {
        return c.err(at, "grid", format!("in the run {label}: {}", e.message));
    }
    if let Some((key, at)) = e.keys.iter().find_map(|k| base.set_at.get(*k)) {
        // the same in every run of the grid: said once
        let said = c
            .diags
            .iter()
            .any(|d| d.line == at.line && d.col == at.col && d.message == e.message);
        if !said {
            c.err(at, key, e.message);
        }
        return;
    }
    c.err(place, "grid", format!("in the run {label}: {}", e.message));
}

impl RunSpec {
    /// A one-run experiment's run of a given scene and protocol (`harness simulate`), labelled
    /// "base".
    pub fn base(params: Params, scene: Scene, protocol: Protocol, recording: Recording) -> RunSpec {
        let material = Material::apple();
        RunSpec {
            id: id::run_id(scene, protocol, material.clone(), &params, &recording),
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
