//! Model versus experiment: each run's states measured as shapes.parquet records them, by every
//! definition and outline an experimental point may mean (definitions.rs), pooled over seeds,
//! joined with the reference points on metric and X/X0, and the tables a report shows: the
//! side-by-side comparison by definition, the fresh means checked against each other, the
//! ratios against X/X0, and the errors.

use super::definitions::{self, Descriptors, Measure, OutlineKind};
use super::reference::{RefPoint, Trend};
use super::tables::{ResultTable, collect, num, regime, rmse, variant_of};
use super::{Outputs, Result, f64s, strs};
use polars::prelude::*;
use std::collections::HashMap;

/// A state of a run: its X/X0 and the value of every measure (µm, µm², ratios).
#[derive(Clone, Debug)]
pub struct StateRow {
    pub run_id: String,
    pub state: u64,
    pub x_over_x0: f64,
    pub metrics: Vec<(Measure, f64)>,
}

impl StateRow {
    pub fn value(&self, m: &Measure) -> Option<f64> {
        self.metrics.iter().find(|(k, _)| k == m).map(|(_, v)| *v)
    }
}

/// One model value against one reference point.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub run_id: String,
    pub measure: Measure,
    pub source: String,
    pub x_over_x0: f64,
    /// Whether the source stated X/X0 (otherwise compared with the experiment's driest state).
    pub x_stated: bool,
    pub model: f64,
    pub experiment: f64,
}

/// The shapes.parquet columns a [`Descriptors`] is read from, with their scale to µm units.
const COLUMNS: [(&str, f64); 15] = [
    ("area_m2", 1e12),
    ("perimeter_m", 1e6),
    ("equivalent_diameter_m", 1e6),
    ("feret_m", 1e6),
    ("min_feret_m", 1e6),
    ("aspect_ratio", 1.0),
    ("circularity", 1.0),
    ("roundness", 1.0),
    ("compactness", 1.0),
    ("area_ratio", 1.0),
    ("perimeter_ratio", 1.0),
    ("equivalent_diameter_ratio", 1.0),
    ("feret_ratio", 1.0),
    ("circularity_ratio", 1.0),
    ("roundness_ratio", 1.0),
];

fn descriptors(v: &[f64; 15]) -> Descriptors {
    Descriptors {
        area: v[0],
        perimeter: v[1],
        equivalent_diameter: v[2],
        feret: v[3],
        min_feret: v[4],
        aspect_ratio: v[5],
        circularity: v[6],
        roundness: v[7],
        compactness: v[8],
        area_ratio: v[9],
        perimeter_ratio: v[10],
        equivalent_diameter_ratio: v[11],
        feret_ratio: v[12],
        circularity_ratio: v[13],
        roundness_ratio: v[14],
    }
}

/// Every measure of every state: per run and state, the one cell of a single-cell run, or an
/// aggregate's mean over its cells (the rows with `cell` null), each descriptor the mean over
/// the three outlines of a kind (x, y, z). X/X0 is the state's target (exact under the
/// prescribed-mass protocol). A run without shapes.parquet (recorded before it existed) has
/// no states here.
pub fn state_rows(out: &Outputs) -> Result<Vec<StateRow>> {
    let aggregates = collect(
        out.shapes
            .clone()
            .filter(col("cell").is_null())
            .select([col("run_id")])
            .unique(None, UniqueKeepStrategy::First),
    )?;
    let aggregate_ids: Vec<String> = strs(&aggregates, "run_id")?.into_iter().flatten().collect();
    let df = collect(
        out.shapes
            .clone()
            .filter(
                col("cell").is_null().or(col("cell").eq(lit(0u64)).and(
                    col("run_id")
                        .is_in(
                            lit(Series::new("ids".into(), aggregate_ids)).implode(false),
                            false,
                        )
                        .not(),
                )),
            )
            .sort(
                ["run_id", "state", "outline"],
                SortMultipleOptions::default(),
            ),
    )?;
    let ids = strs(&df, "run_id")?;
    let state = f64s(&df, "state")?;
    let x = f64s(&df, "x_over_x0_target")?;
    let outline = strs(&df, "outline")?;
    let cols: Vec<Vec<Option<f64>>> = COLUMNS
        .iter()
        .map(|(c, _)| f64s(&df, c))
        .collect::<Result<_>>()?;
    let mut rows: Vec<StateRow> = Vec::new();
    let mut i = 0;
    while i < df.height() {
        let key = (ids[i].clone(), state[i]);
        let mut sums = [[0.0f64; 15]; 2];
        let mut counts = [0usize; 2];
        let start = i;
        while i < df.height() && (ids[i].clone(), state[i]) == key {
            if let Some(kind) = outline[i].as_deref().and_then(OutlineKind::of_outline) {
                let k = kind as usize;
                for (c, (_, scale)) in COLUMNS.iter().enumerate() {
                    sums[k][c] += cols[c][i].unwrap_or(f64::NAN) * scale;
                }
                counts[k] += 1;
            }
            i += 1;
        }
        let mean = |k: usize| {
            let mut v = sums[k];
            v.iter_mut().for_each(|x| *x /= counts[k] as f64);
            descriptors(&v)
        };
        let metrics = definitions::measures(&mean(0), &mean(1))
            .into_iter()
            .filter(|(_, v)| v.is_finite())
            .collect();
        rows.push(StateRow {
            run_id: key.0.unwrap_or_default(),
            state: key.1.unwrap_or(0.0) as u64,
            x_over_x0: x[start].unwrap_or(f64::NAN),
            metrics,
        });
    }
    Ok(rows)
}

/// The driest state of `states` below X/X0 = 1, which stands for a source's unstated end of
/// drying (None: nothing dried).
fn driest(states: &[StateRow]) -> Option<f64> {
    states
        .iter()
        .map(|s| s.x_over_x0)
        .filter(|&x| x < 1.0 - 1e-9)
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.min(x))))
}

/// The X/X0 at which the model meets `p`: its own, or the driest state when it does not say.
fn meeting_x(p: &RefPoint, driest: Option<f64>) -> Option<f64> {
    p.x_over_x0.or(driest)
}

/// The measures `p` is compared under: each of its candidate definitions on each of its
/// candidate outlines.
fn measures_of(p: &RefPoint) -> Vec<Measure> {
    let Some((metric, _)) = definitions::METRICS.iter().find(|(m, _)| *m == p.metric) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for d in p.definitions() {
        for o in p.outlines() {
            out.push(Measure {
                metric,
                definition: d,
                outline: o,
            });
        }
    }
    out
}

/// Joins states with reference points on metric and X/X0 (to 1e-6), under every measure the
/// point may mean; a point whose X/X0 the source does not state is compared with the
/// experiment's driest state, in each run that reached it.
pub fn compare(states: &[StateRow], refs: &[RefPoint], material: &str) -> Vec<Comparison> {
    let mut out = Vec::new();
    let mut runs: Vec<&str> = states.iter().map(|s| s.run_id.as_str()).collect();
    runs.dedup();
    let driest = driest(states);
    for run in runs {
        let rs: Vec<&StateRow> = states.iter().filter(|s| s.run_id == run).collect();
        for p in refs.iter().filter(|p| p.material == material) {
            let Some(x) = meeting_x(p, driest) else {
                continue;
            };
            let Some(row) = rs.iter().find(|s| (s.x_over_x0 - x).abs() < 1e-6) else {
                continue;
            };
            for m in measures_of(p) {
                if let Some(model) = row.value(&m) {
                    out.push(Comparison {
                        run_id: run.to_string(),
                        measure: m,
                        source: p.source.clone(),
                        x_over_x0: row.x_over_x0,
                        x_stated: p.x_over_x0.is_some(),
                        model,
                        experiment: p.value,
                    });
                }
            }
        }
    }
    out
}

/// One variant's value of a measure at one dryness state, over the runs (its seeds) that
/// reached the state: their mean, smallest and largest value and how many there are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pooled {
    pub x_over_x0: f64,
    pub mean: f64,
    pub min: f64,
    pub max: f64,
    pub n: usize,
}

/// One variant (runs that differ only in a seed, [`variant_of`]) and its pooled values of one
/// measure, wettest state first; `runs` counts the runs that gave any of them.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantPool {
    pub variant: String,
    pub runs: usize,
    pub points: Vec<Pooled>,
}

impl VariantPool {
    pub fn at(&self, x: f64) -> Option<&Pooled> {
        self.points.iter().find(|p| (p.x_over_x0 - x).abs() < 1e-6)
    }
}

/// The dryness states of `states`, wettest first (X/X0 within 1e-6 is one state).
fn dryness_states(states: &[StateRow]) -> Vec<f64> {
    let mut xs: Vec<f64> = states.iter().map(|s| s.x_over_x0).collect();
    xs.sort_by(|a, b| b.total_cmp(a));
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    xs
}

fn pool(x_over_x0: f64, vals: &[f64]) -> Option<Pooled> {
    let n = vals.len();
    (n > 0).then(|| Pooled {
        x_over_x0,
        // one value is its own mean (not a sum divided by one), as the tables print it
        mean: if n == 1 {
            vals[0]
        } else {
            vals.iter().sum::<f64>() / n as f64
        },
        min: vals.iter().copied().fold(f64::INFINITY, f64::min),
        max: vals.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        n,
    })
}

/// The variants of `labels` (run id and label of every planned run) in plan order, those with a
/// run that `has` data, with the variant of each run.
fn variants(
    labels: &[(String, String)],
    has: impl Fn(&str) -> bool,
) -> (Vec<String>, HashMap<&str, String>) {
    let of_run: HashMap<&str, String> = labels
        .iter()
        .map(|(id, l)| (id.as_str(), variant_of(l)))
        .collect();
    let mut order: Vec<String> = Vec::new();
    for (id, _) in labels {
        if let Some(v) = of_run.get(id.as_str())
            && has(id)
            && !order.contains(v)
        {
            order.push(v.clone());
        }
    }
    (order, of_run)
}

/// The variants with states (with `dried_only`, some run of which went below X/X0 = 1: not an
/// inflation case beside drying ones).
fn state_variants<'a>(
    states: &[StateRow],
    labels: &'a [(String, String)],
    dried_only: bool,
) -> (Vec<String>, HashMap<&'a str, String>) {
    variants(labels, |id| {
        states
            .iter()
            .any(|s| s.run_id == id && (!dried_only || s.x_over_x0 < 1.0 - 1e-9))
    })
}

/// Per variant, in plan order, one measure pooled over its seeds at every dryness state its
/// runs reached. With `dried_only` a variant none of whose runs went below X/X0 = 1 is left out.
pub fn pool_by_variant(
    states: &[StateRow],
    labels: &[(String, String)],
    measure: &Measure,
    dried_only: bool,
) -> Vec<VariantPool> {
    let (order, of_run) = state_variants(states, labels, dried_only);
    let xs = dryness_states(states);
    order
        .into_iter()
        .map(|v| {
            let mine: Vec<(&StateRow, f64)> = states
                .iter()
                .filter(|s| of_run.get(s.run_id.as_str()) == Some(&v))
                .filter_map(|s| Some((s, s.value(measure)?)))
                .collect();
            let mut runs: Vec<&str> = mine.iter().map(|(s, _)| s.run_id.as_str()).collect();
            runs.sort();
            runs.dedup();
            VariantPool {
                variant: v,
                runs: runs.len(),
                points: xs
                    .iter()
                    .filter_map(|&x| {
                        let vals: Vec<f64> = mine
                            .iter()
                            .filter(|(s, _)| (s.x_over_x0 - x).abs() < 1e-6)
                            .map(|(_, value)| *value)
                            .collect();
                        pool(x, &vals)
                    })
                    .collect(),
            }
        })
        .collect()
}

/// "mean" of one value, "mean (min-max, n)" of several.
fn pooled(p: &Pooled) -> String {
    if p.n == 1 {
        num(Some(p.mean))
    } else {
        format!(
            "{} ({}-{}, {})",
            num(Some(p.mean)),
            num(Some(p.min)),
            num(Some(p.max)),
            p.n
        )
    }
}

/// Whether `p` may mean `m` (its metric, one of its definitions, one of its outlines).
pub fn may_mean(p: &RefPoint, m: &Measure) -> bool {
    p.metric == m.metric
        && p.definitions().contains(&m.definition)
        && p.outlines().contains(&m.outline)
}

/// "1.05 (karunasena2014_dt, end of drying; definition and outline not stated)".
fn experiment_cell(p: &RefPoint, end: bool) -> String {
    let unsaid: Vec<&str> = [
        p.definition.is_none().then_some("definition"),
        p.outline.is_none().then_some("outline"),
    ]
    .into_iter()
    .flatten()
    .collect();
    let mut notes = vec![p.source.clone()];
    if end {
        notes.push("end of drying".into());
    }
    if !unsaid.is_empty() {
        notes.push(format!("{} not stated", unsaid.join(" and ")));
    }
    format!("{} ({})", p.value, notes.join("; "))
}

/// The model against every experimental point of `material`, under every definition and outline
/// the point may mean, side by side: a row per point and candidate, a column per variant (its
/// seeds pooled) at the point's X/X0 (its stated one, or the driest state when the source does
/// not state it).
pub fn by_definition(
    states: &[StateRow],
    labels: &[(String, String)],
    refs: &[RefPoint],
    material: &str,
) -> Option<ResultTable> {
    let driest = driest(states);
    let (order, _) = state_variants(states, labels, false);
    let mut rows = Vec::new();
    for p in refs.iter().filter(|p| p.material == material) {
        let Some(x) = meeting_x(p, driest) else {
            continue;
        };
        for m in measures_of(p) {
            let mut row = vec![
                p.metric.clone(),
                p.source.clone(),
                if p.x_over_x0.is_some() {
                    num(Some(x))
                } else {
                    format!("end: {}", num(Some(x)))
                },
                match p.definition {
                    Some(d) => d.name.to_string(),
                    None => format!("{} (candidate)", m.definition.name),
                },
                match p.outline {
                    Some(o) => o.to_string(),
                    None => format!("{} (candidate)", m.outline),
                },
                m.definition.formula.to_string(),
                p.value.to_string(),
            ];
            let pools = pool_by_variant(states, labels, &m, false);
            row.extend(order.iter().map(|v| {
                pools
                    .iter()
                    .find(|q| q.variant == *v)
                    .and_then(|q| q.at(x))
                    .map(pooled)
                    .unwrap_or_default()
            }));
            rows.push(row);
        }
    }
    if rows.is_empty() {
        return None;
    }
    let mut header: Vec<String> = [
        "metric",
        "source",
        "X/X0",
        "definition",
        "outline",
        "formula",
        "experiment",
    ]
    .map(String::from)
    .to_vec();
    header.extend(order);
    Some(ResultTable {
        title: "Model versus experiment, by definition".into(),
        description: "Every experimental point beside the model's value under each definition and outline it may mean: the source's own where its CSV states it, every candidate (marked) where it does not. A column per variant, its seeds pooled (mean, and the range and run count when more than one run has the state); a point whose X/X0 the source does not state (the end of its drying) meets the model's driest state, in the runs that reached it. Projection and section values are means over the three outlines normal to x, y and z (docs/model.md 3.1.2).".into(),
        header,
        rows,
    })
}

/// Per source, its fresh means (X/X0 = 1) checked against each other under each definition
/// (definitions::fresh_consistency): which definitions the numbers themselves allow.
pub fn fresh_consistency(refs: &[RefPoint], material: &str) -> Option<ResultTable> {
    let mut sources: Vec<&str> = refs
        .iter()
        .filter(|p| p.material == material)
        .map(|p| p.source.as_str())
        .collect();
    sources.sort();
    sources.dedup();
    let mut rows = Vec::new();
    for src in sources {
        let get = |m: &str| {
            refs.iter()
                .find(|p| {
                    p.material == material
                        && p.source == src
                        && p.metric == m
                        && p.x_over_x0.is_some_and(|x| (x - 1.0).abs() < 1e-9)
                })
                .map(|p| p.value)
        };
        for c in definitions::fresh_consistency(get) {
            rows.push(vec![
                src.to_string(),
                c.metric.to_string(),
                c.assumption.to_string(),
                num(Some(c.implied)),
                c.stated.to_string(),
                format!("{:+.1}", 100.0 * c.mismatch()),
            ]);
        }
    }
    (!rows.is_empty()).then(|| ResultTable {
        title: "The experiment's fresh means against each other".into(),
        description: "Each source's fresh means checked against each other under each candidate definition: the value the other means imply, against the one the source states. The ellipse relations hold exactly for one elliptic outline and only roughly for means over many cells (a mean of ratios is not the ratio of means): a few per cent apart is agreement, ten is not.".into(),
        header: ["source", "metric", "if", "implied", "stated", "mismatch (%)"].map(String::from).to_vec(),
        rows,
    })
}

/// Per ratio metric, definition and outline, one table: a row per dryness state, a column per
/// variant (its seeds pooled) and the experimental values that may mean it: at their stated
/// X/X0, or, when the source does not state it (the end of its drying), in the driest row. Runs
/// that ended early give the states they finished; variants that never dried get no column.
/// `labels` maps run ids to labels, in plan order (the column order).
pub fn shape_by_dryness(
    states: &[StateRow],
    labels: &[(String, String)],
    refs: &[RefPoint],
    material: &str,
) -> Vec<(Measure, ResultTable)> {
    let xs = dryness_states(states);
    let driest = driest(states);
    let mut tables = Vec::new();
    for m in definitions::all_measures()
        .into_iter()
        .filter(|m| definitions::RATIOS.contains(&m.metric))
    {
        // a variant that never dried (an inflation case beside drying ones) has nothing to show
        let pools = pool_by_variant(states, labels, &m, true);
        let mut rows = Vec::new();
        for &x in &xs {
            let mut row = vec![num(Some(x))];
            for v in &pools {
                row.push(v.at(x).map(pooled).unwrap_or_default());
            }
            let experiment: Vec<String> = refs
                .iter()
                .filter(|p| p.material == material && may_mean(p, &m))
                .filter_map(|p| match p.x_over_x0 {
                    Some(px) if (px - x).abs() < 1e-6 => Some(experiment_cell(p, false)),
                    None if driest.is_some_and(|d| (x - d).abs() < 1e-6) => {
                        Some(experiment_cell(p, true))
                    }
                    _ => None,
                })
                .collect();
            row.push(experiment.join("; "));
            rows.push(row);
        }
        let mut header = vec!["X/X0".to_string()];
        header.extend(pools.iter().map(|v| v.variant.clone()));
        header.push("experiment".into());
        tables.push((m, ResultTable {
            title: format!("{} against X/X0", m.name()),
            description: format!("{} ({}) of the {} outlines at each dryness state per variant: the mean over its seeds, with the range and the number of runs in brackets when more than one run reached the state (runs that ended early give the states they finished); an aggregate's value is its mean over its cells. Experimental values that may mean it stand at their stated X/X0, or, when the source does not state it (the end of its drying), in the driest row.", m.metric, m.definition.formula, m.outline),
            header,
            rows,
        }));
    }
    tables
}

/// Per variant and measure, model minus experiment over the variant's runs (its seeds): signed
/// mean error, RMSE and largest |error| over all points, and the RMSE in each of the paper's
/// two regimes.
pub fn error_summary(cmp: &[Comparison], labels: &[(String, String)]) -> ResultTable {
    // variants in plan order, then measures in definitions::METRICS order
    let (order, of_run) = variants(labels, |id| cmp.iter().any(|c| c.run_id == id));
    let variant = |c: &Comparison| {
        of_run
            .get(c.run_id.as_str())
            .cloned()
            .unwrap_or_else(|| c.run_id.clone())
    };
    let measures = definitions::all_measures();
    let mut rows = Vec::new();
    for v in &order {
        for m in &measures {
            let sel: Vec<&Comparison> = cmp
                .iter()
                .filter(|c| c.measure == *m && variant(c) == *v)
                .collect();
            if sel.is_empty() {
                continue;
            }
            let errs: Vec<f64> = sel.iter().map(|c| c.model - c.experiment).collect();
            let in_regime = |r: &str| -> Vec<f64> {
                sel.iter()
                    .filter(|c| regime(c.x_over_x0) == r)
                    .map(|c| c.model - c.experiment)
                    .collect()
            };
            let unstated = sel.iter().filter(|c| !c.x_stated).count();
            let mut runs: Vec<&str> = sel.iter().map(|c| c.run_id.as_str()).collect();
            runs.sort();
            runs.dedup();
            rows.push(vec![
                v.clone(),
                m.metric.to_string(),
                m.definition.name.to_string(),
                m.outline.to_string(),
                runs.len().to_string(),
                errs.len().to_string(),
                num(Some(errs.iter().sum::<f64>() / errs.len() as f64)),
                num(rmse(&errs)),
                num(errs
                    .iter()
                    .map(|e| e.abs())
                    .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))))),
                num(rmse(&in_regime("X/X0 >= 0.3"))),
                num(rmse(&in_regime("X/X0 < 0.3"))),
                if unstated > 0 {
                    format!("{unstated} at the driest state")
                } else {
                    String::new()
                },
            ]);
        }
    }
    ResultTable {
        title: "Model versus experiment".into(),
        description: "Per variant and measure (each definition and outline an experimental point may mean), model minus experiment over the variant's runs: signed mean error, RMSE and largest absolute error over all points, and the RMSE in each of the paper's two regimes; points whose X/X0 the source does not state (the end of its drying) are compared with the experiment's driest state (X/X0 < 1) in the runs that reached it.".into(),
        header: ["variant", "metric", "definition", "outline", "runs", "points", "mean error", "RMSE", "max abs error", "RMSE X/X0 >= 0.3", "RMSE X/X0 < 0.3", "note"].map(String::from).to_vec(),
        rows,
    }
}

/// The trends of `material` as a table (None: there are none).
pub fn trends(trends: &[Trend], material: &str) -> Option<ResultTable> {
    let rows: Vec<Vec<String>> = trends
        .iter()
        .filter(|t| t.material == material)
        .map(|t| {
            vec![
                t.source.clone(),
                t.metric.clone(),
                t.direction.clone(),
                t.note.clone(),
            ]
        })
        .collect();
    (!rows.is_empty()).then(|| ResultTable {
        title: "What other sources report, without numbers".into(),
        description: "Directions of change stated by sources that give no number to compare with (data/qualitative/): they disagree with each other where noted, so a model value between them is not a miss.".into(),
        header: ["source", "metric", "direction", "note"].map(String::from).to_vec(),
        rows,
    })
}
