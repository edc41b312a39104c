//! The result tables: MCE per run and against each swept parameter, model versus experiment
//! (signed error, RMSE, largest error; overall and in the paper's two regimes), error against run
//! time with the Pareto front, stability, and the paper's published numbers beside ours.

use super::reference::RefPoint;
use super::{Outputs, Result, f64s, strs};
use polars::prelude::*;

/// A finished table: a title, one line saying what it shows, and its cells as text.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultTable {
    pub title: String,
    pub description: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl ResultTable {
    pub fn markdown(&self) -> String {
        let cell = |c: &String| c.replace('|', "\\|");
        let row = |r: &[String]| r.iter().map(cell).collect::<Vec<_>>().join(" | ");
        let mut s = format!(
            "| {} |\n|{}|\n",
            row(&self.header),
            vec!["---"; self.header.len()].join("|")
        );
        for r in &self.rows {
            s.push_str(&format!("| {} |\n", row(r)));
        }
        s
    }
}

/// A number with 4 significant digits (fixed text, so reports are byte-stable); "" for none.
pub fn num(x: Option<f64>) -> String {
    match x {
        None => String::new(),
        Some(v) if !v.is_finite() => String::new(),
        Some(0.0) => "0".into(),
        Some(v) if (1e-3..1e5).contains(&v.abs()) => {
            let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
            format!("{v:.digits$}")
        }
        Some(v) => format!("{v:.3e}"),
    }
}

/// Root-mean-square of the values.
pub fn rmse(errors: &[f64]) -> Option<f64> {
    (!errors.is_empty())
        .then(|| (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt())
}

/// Which points lie on the Pareto front of (error, cost), both to be minimised: no other point is
/// at least as good in both and better in one.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(e, c)| {
            !points
                .iter()
                .any(|&(e2, c2)| e2 <= e && c2 <= c && (e2 < e || c2 < c))
        })
        .collect()
}

/// The paper's two regimes: agreement good for X/X0 >= 0.3, poorer below (seed 3.3).
pub fn regime(x_over_x0: f64) -> &'static str {
    if x_over_x0 >= 0.3 - 1e-9 {
        "X/X0 >= 0.3"
    } else {
        "X/X0 < 0.3"
    }
}

/// The `p_<key>` columns of the plan whose value differs between runs.
pub fn varying_params(plan: &DataFrame) -> Vec<String> {
    plan.get_column_names()
        .into_iter()
        .filter(|n| n.starts_with("p_"))
        .filter(|n| {
            plan.column(n)
                .ok()
                .and_then(|c| c.n_unique().ok())
                .unwrap_or(0)
                > 1
        })
        .map(|n| n.to_string())
        .collect()
}

fn collect(lf: LazyFrame) -> Result<DataFrame> {
    lf.collect().map_err(|e| e.to_string())
}

/// runs joined with the plan's varying parameters, sorted by label.
pub fn runs_with_params(out: &Outputs) -> Result<(DataFrame, Vec<String>)> {
    let plan = collect(out.plan.clone())?;
    let varying = varying_params(&plan);
    let mut cols: Vec<Expr> = vec![col("run_id")];
    cols.extend(varying.iter().map(|v| col(v.as_str())));
    let joined = out
        .runs
        .clone()
        .join(
            plan.lazy().select(cols),
            [col("run_id")],
            [col("run_id")],
            JoinArgs::new(JoinType::Left),
        )
        .sort(["label", "run_id"], SortMultipleOptions::default());
    Ok((collect(joined)?, varying))
}

/// MCE per run with the parameters that vary, its wall time and steps.
pub fn mce(out: &Outputs) -> Result<ResultTable> {
    let (df, varying) = runs_with_params(out)?;
    let mut header = vec!["run_id".to_string(), "label".into()];
    header.extend(
        varying
            .iter()
            .map(|v| v.trim_start_matches("p_").replace('_', "-")),
    );
    header.extend(["status", "MCE (%)", "steady", "wall (s)", "steps"].map(String::from));
    let ids = strs(&df, "run_id")?;
    let labels = strs(&df, "label")?;
    let vcols: Vec<Vec<Option<String>>> = varying
        .iter()
        .map(|v| strs(&df, v))
        .collect::<Result<_>>()?;
    let status = strs(&df, "status")?;
    let mce = f64s(&df, "mce_percent")?;
    let steady = strs(&df, "steady")?;
    let wall = f64s(&df, "wall_seconds")?;
    let steps = f64s(&df, "steps")?;
    let rows = (0..df.height())
        .map(|i| {
            let mut r = vec![
                ids[i].clone().unwrap_or_default(),
                labels[i].clone().unwrap_or_default(),
            ];
            r.extend(vcols.iter().map(|c| c[i].clone().unwrap_or_default()));
            r.push(status[i].clone().unwrap_or_default());
            r.push(num(mce[i]));
            r.push(steady[i].clone().unwrap_or_default());
            r.push(num(wall[i]));
            r.push(steps[i].map(|s| format!("{s:.0}")).unwrap_or_default());
            r
        })
        .collect();
    Ok(ResultTable {
        title: "MCE per run".into(),
        description: "The model consistency error of each run (mean over its last steady window), with the parameters that vary, its status, wall time and steps.".into(),
        header,
        rows,
    })
}

/// One row of the MCE against a swept parameter, as numbers: the modes' values, the parameter's
/// value, and the MCE and wall time over the runs of that combination that ended done.
#[derive(Clone, Debug, PartialEq)]
pub struct MceGroup {
    pub modes: Vec<String>,
    pub value: Option<f64>,
    pub mce_mean: Option<f64>,
    pub mce_min: Option<f64>,
    pub mce_max: Option<f64>,
    pub wall_mean: Option<f64>,
    pub runs: Option<f64>,
}

/// The MCE against one swept parameter: mean, min and max MCE and mean wall time per value, for
/// each combination of the `modes` (varying parameters that name a variant, such as
/// `kernel-gradient`: averaging over them would mix studies), over the runs that ended done;
/// sorted by the modes' values, then the parameter's.
pub fn mce_groups(out: &Outputs, param: &str, modes: &[String]) -> Result<Vec<MceGroup>> {
    let (df, _) = runs_with_params(out)?;
    let mut keys: Vec<Expr> = modes.iter().map(|m| col(m.as_str())).collect();
    keys.push(col(param));
    let mut order: Vec<&str> = modes.iter().map(String::as_str).collect();
    order.push(param);
    let grouped = df
        .lazy()
        .filter(col("status").eq(lit("done")))
        .group_by(keys)
        .agg([
            col("mce_percent").mean().alias("mce_mean"),
            col("mce_percent").min().alias("mce_min"),
            col("mce_percent").max().alias("mce_max"),
            col("wall_seconds").mean().alias("wall_mean"),
            col("run_id").count().alias("runs"),
        ])
        .sort(order, SortMultipleOptions::default());
    let g = collect(grouped)?;
    let vals = f64s(&g, param)?;
    let mode_vals: Vec<Vec<Option<String>>> =
        modes.iter().map(|m| strs(&g, m)).collect::<Result<_>>()?;
    let (mean, min, max, wall, n) = (
        f64s(&g, "mce_mean")?,
        f64s(&g, "mce_min")?,
        f64s(&g, "mce_max")?,
        f64s(&g, "wall_mean")?,
        f64s(&g, "runs")?,
    );
    Ok((0..g.height())
        .map(|i| MceGroup {
            modes: mode_vals
                .iter()
                .map(|c| c[i].clone().unwrap_or_default())
                .collect(),
            value: vals[i],
            mce_mean: mean[i],
            mce_min: min[i],
            mce_max: max[i],
            wall_mean: wall[i],
            runs: n[i],
        })
        .collect())
}

/// MCE against one swept parameter ([`mce_groups`] as a table). The rows start with the modes'
/// values, then the parameter's; the value of smallest |MCE| is marked within each combination.
pub fn mce_by_parameter(out: &Outputs, param: &str, modes: &[String]) -> Result<ResultTable> {
    Ok(mce_table(param, modes, &mce_groups(out, param, modes)?))
}

/// The table of [`mce_by_parameter`] from its groups.
pub fn mce_table(param: &str, modes: &[String], groups: &[MceGroup]) -> ResultTable {
    let key = param.trim_start_matches("p_").replace('_', "-");
    let best = |i: usize| {
        groups
            .iter()
            .enumerate()
            .filter(|(_, g)| g.modes == groups[i].modes)
            .filter_map(|(k, g)| g.mce_mean.map(|m| (k, m.abs())))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
            == Some(i)
    };
    let rows = groups
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let mut r = g.modes.clone();
            r.extend([
                num(g.value),
                format!(
                    "{}{}",
                    num(g.mce_mean),
                    if best(i) { " (smallest abs MCE)" } else { "" }
                ),
                num(g.mce_min),
                num(g.mce_max),
                num(g.wall_mean),
                g.runs.map(|x| format!("{x:.0}")).unwrap_or_default(),
            ]);
            r
        })
        .collect();
    let mut header: Vec<String> = modes
        .iter()
        .map(|m| m.trim_start_matches("p_").replace('_', "-"))
        .collect();
    header.extend([
        key.clone(),
        "MCE mean (%)".into(),
        "MCE min (%)".into(),
        "MCE max (%)".into(),
        "wall mean (s)".into(),
        "runs".into(),
    ]);
    ResultTable {
        title: format!("MCE against {key}"),
        description: if modes.is_empty() {
            format!(
                "The MCE of the runs that ended done, grouped by {key}, with the value of smallest |MCE| marked."
            )
        } else {
            format!(
                "The MCE of the runs that ended done, grouped by {} and {key}, with the value of smallest |MCE| marked in each group.",
                modes
                    .iter()
                    .map(|m| m.trim_start_matches("p_").replace('_', "-"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        },
        header,
        rows,
    }
}

/// One model value against one reference point.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub run_id: String,
    pub metric: String,
    pub source: String,
    pub x_over_x0: f64,
    /// Whether the source stated X/X0 (otherwise compared with the experiment's driest state).
    pub x_stated: bool,
    pub model: f64,
    pub experiment: f64,
}

/// A state of a run: its X/X0 and each metric in the reference data's units.
#[derive(Clone, Debug)]
pub struct StateRow {
    pub run_id: String,
    pub state: u64,
    pub x_over_x0: f64,
    pub metrics: Vec<(&'static str, f64)>,
}

/// The model's value of each reference metric, in the reference units (µm, µm², ratios): per
/// run and state, the one cell of a single-cell run, or an aggregate's mean over its cells (the
/// row with `cell` null). X/X0 is the state's target (exact under the prescribed-mass protocol).
pub fn state_rows(out: &Outputs) -> Result<Vec<StateRow>> {
    let aggregates = collect(
        out.states
            .clone()
            .filter(col("cell").is_null())
            .select([col("run_id")])
            .unique(None, UniqueKeepStrategy::First),
    )?;
    let aggregate_ids: Vec<String> = strs(&aggregates, "run_id")?.into_iter().flatten().collect();
    let df = collect(
        out.states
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
            .sort(["run_id", "state"], SortMultipleOptions::default()),
    )?;
    let ids = strs(&df, "run_id")?;
    let state = f64s(&df, "state")?;
    let x = f64s(&df, "x_over_x0_target")?;
    let get = |n: &str| f64s(&df, n);
    let (area, diam, per, round) = (
        get("area_m2")?,
        get("diameter_m")?,
        get("perimeter_m")?,
        get("roundness")?,
    );
    let (ar, dr, rr) = (
        get("area_ratio")?,
        get("diameter_ratio")?,
        get("roundness_ratio")?,
    );
    let mut rows = Vec::new();
    for i in 0..df.height() {
        let mut metrics = Vec::new();
        let mut push = |name: &'static str, v: Option<f64>, scale: f64| {
            if let Some(v) = v {
                metrics.push((name, v * scale));
            }
        };
        push("area", area[i], 1e12);
        push("feret_diameter", diam[i], 1e6);
        push("perimeter", per[i], 1e6);
        push("roundness", round[i], 1.0);
        push("A/A0", ar[i], 1.0);
        push("D/D0", dr[i], 1.0);
        push("R/R0", rr[i], 1.0);
        rows.push(StateRow {
            run_id: ids[i].clone().unwrap_or_default(),
            state: state[i].unwrap_or(0.0) as u64,
            x_over_x0: x[i].unwrap_or(f64::NAN),
            metrics,
        });
    }
    Ok(rows)
}

/// Joins states with reference points on metric and X/X0 (to 1e-6); a point whose X/X0 the
/// source does not state is compared with the experiment's driest state, in each run that
/// reached it.
pub fn compare(states: &[StateRow], refs: &[RefPoint], material: &str) -> Vec<Comparison> {
    let mut out = Vec::new();
    let mut runs: Vec<&str> = states.iter().map(|s| s.run_id.as_str()).collect();
    runs.dedup();
    let driest = states
        .iter()
        .map(|s| s.x_over_x0)
        .fold(f64::INFINITY, f64::min);
    for run in runs {
        let rs: Vec<&StateRow> = states.iter().filter(|s| s.run_id == run).collect();
        for p in refs.iter().filter(|p| p.material == material) {
            let (row, stated) = match p.x_over_x0 {
                Some(x) => (
                    rs.iter().find(|s| (s.x_over_x0 - x).abs() < 1e-6).copied(),
                    true,
                ),
                // an unstated X/X0 is the end of the source's drying: the experiment's driest
                // state stands for it, so a run that ended before that state is not compared
                None => (
                    rs.iter()
                        .find(|s| (s.x_over_x0 - driest).abs() < 1e-6 && s.x_over_x0 < 1.0 - 1e-9)
                        .copied(),
                    false,
                ),
            };
            let Some(row) = row else { continue };
            if let Some(&(_, model)) = row.metrics.iter().find(|(m, _)| *m == p.metric) {
                out.push(Comparison {
                    run_id: run.to_string(),
                    metric: p.metric.clone(),
                    source: p.source.clone(),
                    x_over_x0: row.x_over_x0,
                    x_stated: stated,
                    model,
                    experiment: p.value,
                });
            }
        }
    }
    out
}

/// (run id, label) of every planned run, in plan order.
pub fn plan_labels(out: &Outputs) -> Result<Vec<(String, String)>> {
    let plan = collect(out.plan.clone().select([col("run_id"), col("label")]))?;
    Ok(strs(&plan, "run_id")?
        .into_iter()
        .zip(strs(&plan, "label")?)
        .filter_map(|(id, l)| Some((id?, l.unwrap_or_default())))
        .collect())
}

/// Whether a parameter (as a key, `wc-seed`, or a plan column, `p_wc_seed`) is a seed: it names
/// a sample, not a setting, so runs differing only in it are repeats of one variant.
pub fn is_seed(name: &str) -> bool {
    name.ends_with("seed")
}

/// The variant a run's label names: the label without its seed tokens (`wc-seed=2`), so that the
/// seeds of one variant pool into one column.
pub fn variant_of(label: &str) -> String {
    let tokens: Vec<&str> = label
        .split_whitespace()
        .filter(|t| !is_seed(t.split('=').next().unwrap_or("")))
        .collect();
    if tokens.is_empty() {
        "all runs".into()
    } else {
        tokens.join(" ")
    }
}

/// One variant's value of a metric at one dryness state, over the runs (its seeds) that reached
/// the state: their mean, smallest and largest value and how many there are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pooled {
    pub x_over_x0: f64,
    pub mean: f64,
    pub min: f64,
    pub max: f64,
    pub n: usize,
}

/// One variant (runs that differ only in a seed, [`variant_of`]) and its pooled values of one
/// metric, wettest state first; `runs` counts the runs that gave any of them.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantPool {
    pub variant: String,
    pub runs: usize,
    pub points: Vec<Pooled>,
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

/// Per variant, in plan order (`labels`: run id and label of every planned run), one metric
/// pooled over its seeds at every dryness state its runs reached. With `dried_only` a variant
/// none of whose runs went below X/X0 = 1 (an inflation case beside drying ones) is left out.
pub fn pool_by_variant(
    states: &[StateRow],
    labels: &[(String, String)],
    metric: &str,
    dried_only: bool,
) -> Vec<VariantPool> {
    let of_run: std::collections::HashMap<&str, String> = labels
        .iter()
        .map(|(id, l)| (id.as_str(), variant_of(l)))
        .collect();
    let variant = |run: &str| of_run.get(run);
    let mut variants: Vec<&String> = Vec::new();
    for (id, _) in labels {
        if let Some(v) = variant(id)
            && states
                .iter()
                .any(|s| s.run_id == *id && (!dried_only || s.x_over_x0 < 1.0 - 1e-9))
            && !variants.contains(&v)
        {
            variants.push(v);
        }
    }
    let xs = dryness_states(states);
    variants
        .into_iter()
        .map(|v| {
            let mine: Vec<(&StateRow, f64)> = states
                .iter()
                .filter(|s| variant(&s.run_id) == Some(v))
                .filter_map(|s| {
                    let (_, value) = s.metrics.iter().find(|(m, _)| *m == metric)?;
                    Some((s, *value))
                })
                .collect();
            let mut runs: Vec<&str> = mine.iter().map(|(s, _)| s.run_id.as_str()).collect();
            runs.sort();
            runs.dedup();
            VariantPool {
                variant: v.clone(),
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

/// Per shape ratio (A/A0, D/D0, R/R0), one table: a row per dryness state, a column per variant
/// (its seeds pooled: mean, and the range and run count when more than one run has the state),
/// and the experimental values beside them: at their stated X/X0, or, when the source does not
/// state it (the end of its drying), in the driest row. Runs that ended early give the states
/// they finished; variants that never dried get no column. `labels` maps run ids to labels, in
/// plan order (the column order).
pub fn shape_by_dryness(
    states: &[StateRow],
    labels: &[(String, String)],
    refs: &[RefPoint],
    material: &str,
) -> Vec<ResultTable> {
    let xs = dryness_states(states);
    let driest = xs.last().copied().unwrap_or(1.0);
    let mut tables = Vec::new();
    for metric in ["A/A0", "D/D0", "R/R0"] {
        // a variant that never dried (an inflation case beside drying ones) has nothing to show
        let pools = pool_by_variant(states, labels, metric, true);
        let mut rows = Vec::new();
        for &x in &xs {
            let mut row = vec![num(Some(x))];
            for v in &pools {
                let p = v.points.iter().find(|p| (p.x_over_x0 - x).abs() < 1e-6);
                row.push(p.map(pooled).unwrap_or_default());
            }
            let experiment: Vec<String> = refs
                .iter()
                .filter(|p| p.material == material && p.metric == metric)
                .filter_map(|p| match p.x_over_x0 {
                    Some(px) if (px - x).abs() < 1e-6 => {
                        Some(format!("{} ({})", p.value, p.source))
                    }
                    None if (x - driest).abs() < 1e-6 && x < 1.0 - 1e-9 => {
                        Some(format!("{} ({}, end of drying)", p.value, p.source))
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
        tables.push(ResultTable {
            title: format!("{metric} against X/X0"),
            description: format!("{metric} at each dryness state per variant: the mean over its seeds, with the range and the number of runs in brackets when more than one run reached the state (runs that ended early give the states they finished); an aggregate's value is its mean over its cells. Experimental values stand at their stated X/X0, or, when the source does not state it (the end of its drying), in the driest row."),
            header,
            rows,
        });
    }
    tables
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

/// Per run and metric: signed mean error, RMSE and largest |error|, over all points and per regime.
pub fn error_summary(cmp: &[Comparison]) -> ResultTable {
    let mut keys: Vec<(String, String)> = cmp
        .iter()
        .map(|c| (c.run_id.clone(), c.metric.clone()))
        .collect();
    keys.sort();
    keys.dedup();
    let mut rows = Vec::new();
    for (run, metric) in keys {
        let sel: Vec<&Comparison> = cmp
            .iter()
            .filter(|c| c.run_id == run && c.metric == metric)
            .collect();
        for (scope, filter) in [
            ("all", None),
            ("X/X0 >= 0.3", Some("X/X0 >= 0.3")),
            ("X/X0 < 0.3", Some("X/X0 < 0.3")),
        ] {
            let errs: Vec<f64> = sel
                .iter()
                .filter(|c| filter.is_none_or(|f| regime(c.x_over_x0) == f))
                .map(|c| c.model - c.experiment)
                .collect();
            if errs.is_empty() {
                continue;
            }
            let unstated = sel
                .iter()
                .filter(|c| !c.x_stated && filter.is_none_or(|f| regime(c.x_over_x0) == f))
                .count();
            rows.push(vec![
                run[..8.min(run.len())].to_string(),
                metric.clone(),
                scope.to_string(),
                errs.len().to_string(),
                num(Some(errs.iter().sum::<f64>() / errs.len() as f64)),
                num(rmse(&errs)),
                num(errs
                    .iter()
                    .map(|e| e.abs())
                    .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))))),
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
        description: "Per run and metric, model minus experiment: signed mean error, RMSE and largest absolute error over all points and in the paper's two regimes; points whose X/X0 the source does not state (the end of its drying) are compared with the experiment's driest state (X/X0 < 1) in the runs that reached it.".into(),
        header: ["run", "metric", "scope", "points", "mean error", "RMSE", "max abs error", "note"].map(String::from).to_vec(),
        rows,
    }
}

/// One run's error and cost, as the error-against-run-time tables show them.
#[derive(Clone, Debug)]
pub struct CostRow {
    pub run_id: String,
    pub label: String,
    pub status: String,
    /// |MCE| [%] of a done run.
    pub abs_mce: Option<f64>,
    pub wall_s: Option<f64>,
    pub cpu_s: Option<f64>,
    pub steps: Option<f64>,
    pub particles: Option<f64>,
}

/// The error and cost of every run of an experiment, sorted by label.
pub fn cost_rows(out: &Outputs) -> Result<Vec<CostRow>> {
    let (df, _) = runs_with_params(out)?;
    let (ids, labels, status) = (
        strs(&df, "run_id")?,
        strs(&df, "label")?,
        strs(&df, "status")?,
    );
    let (mce, wall, cpu, steps) = (
        f64s(&df, "mce_percent")?,
        f64s(&df, "wall_seconds")?,
        f64s(&df, "cpu_seconds")?,
        f64s(&df, "steps")?,
    );
    let (nw, nf) = (f64s(&df, "n_wall")?, f64s(&df, "n_fluid")?);
    Ok((0..df.height())
        .map(|i| {
            let done = status[i].as_deref() == Some("done");
            CostRow {
                run_id: ids[i].clone().unwrap_or_default(),
                label: labels[i].clone().unwrap_or_default(),
                status: status[i].clone().unwrap_or_default(),
                abs_mce: mce[i].filter(|_| done).map(f64::abs),
                wall_s: wall[i],
                cpu_s: cpu[i],
                steps: steps[i],
                particles: nw[i].zip(nf[i]).map(|(a, b)| a + b),
            }
        })
        .collect())
}

/// The rows of an error-against-run-time table, `prefix` first (the experiment, when several
/// share one table), with the Pareto front over all of them marked.
fn cost_table_rows(rows: &[(Vec<String>, &CostRow)]) -> Vec<Vec<String>> {
    let done: Vec<usize> = (0..rows.len())
        .filter(|&i| rows[i].1.abs_mce.is_some() && rows[i].1.wall_s.is_some())
        .collect();
    let pts: Vec<(f64, f64)> = done
        .iter()
        .map(|&i| {
            (
                rows[i].1.abs_mce.unwrap_or(0.0),
                rows[i].1.wall_s.unwrap_or(0.0),
            )
        })
        .collect();
    let front = pareto_front(&pts);
    rows.iter()
        .enumerate()
        .map(|(i, (prefix, r))| {
            let on = done.iter().position(|&j| j == i).map(|k| front[k]);
            let mut v = prefix.clone();
            v.extend([
                r.run_id.clone(),
                r.label.clone(),
                r.status.clone(),
                num(r.abs_mce),
                num(r.wall_s),
                num(r.cpu_s),
                r.steps.map(|s| format!("{s:.0}")).unwrap_or_default(),
                r.particles.map(|p| format!("{p:.0}")).unwrap_or_default(),
                match on {
                    Some(true) => "yes".into(),
                    Some(false) => "no".into(),
                    None => String::new(),
                },
            ]);
            v
        })
        .collect()
}

const COST_HEADER: [&str; 9] = [
    "run_id",
    "label",
    "status",
    "|MCE| (%)",
    "wall (s)",
    "cpu (s)",
    "steps",
    "particles",
    "pareto",
];

/// Error (|MCE|) against cost per run of one experiment, with its accuracy/cost Pareto front.
pub fn cost(out: &Outputs) -> Result<ResultTable> {
    let rows = cost_rows(out)?;
    let tagged: Vec<(Vec<String>, &CostRow)> = rows.iter().map(|r| (Vec::new(), r)).collect();
    Ok(ResultTable {
        title: "Error against run time".into(),
        description: "Per run its error (|MCE|) and cost (wall and CPU seconds, steps, particles); `pareto` marks the runs no other run beats on both error and wall time.".into(),
        header: COST_HEADER.map(String::from).to_vec(),
        rows: cost_table_rows(&tagged),
    })
}

/// Error against run time over the runs of several experiments, with one Pareto front over all.
pub fn cost_across(experiments: &[(String, Vec<CostRow>)]) -> ResultTable {
    let tagged: Vec<(Vec<String>, &CostRow)> = experiments
        .iter()
        .flat_map(|(name, rows)| rows.iter().map(move |r| (vec![name.clone()], r)))
        .collect();
    let mut header = vec!["experiment".to_string()];
    header.extend(COST_HEADER.map(String::from));
    ResultTable {
        title: "Error against run time across all runs".into(),
        description: "Every run of the experiments reported together: its error (|MCE|, the inflation's steady window) and cost (wall and CPU seconds, steps, particles); `pareto` marks the runs no other run of any of them beats on both error and wall time.".into(),
        header,
        rows: cost_table_rows(&tagged),
    }
}

/// Per run: status, reason, where it stopped, the time-step limits and their ratio to dt.
pub fn stability(out: &Outputs) -> Result<ResultTable> {
    let (df, _) = runs_with_params(out)?;
    let s = |n: &str| strs(&df, n);
    let f = |n: &str| f64s(&df, n);
    let (ids, labels, status, reason, monitor, binding, states_steady) = (
        s("run_id")?,
        s("label")?,
        s("status")?,
        s("reason")?,
        s("monitor")?,
        s("limit_binding")?,
        s("states_steady")?,
    );
    let (step, t, state, dt, ratio, flux, steady) = (
        f("unstable_step")?,
        f("unstable_t_s")?,
        f("unstable_state")?,
        f("dt_s")?,
        f("dt_ratio")?,
        f("flux_number")?,
        s("steady")?,
    );
    let ratios: Vec<Vec<Option<f64>>> = [
        "dt_over_acoustic",
        "dt_over_viscous",
        "dt_over_spring",
        "dt_over_damping",
        "dt_over_mass_flux",
    ]
    .iter()
    .map(|n| f(n))
    .collect::<Result<_>>()?;
    let whole = |x: Option<f64>| x.map(|x| format!("{x:.0}")).unwrap_or_default();
    let rows = (0..df.height())
        .map(|i| {
            let mut r = vec![
                ids[i].clone().unwrap_or_default(),
                labels[i].clone().unwrap_or_default(),
                status[i].clone().unwrap_or_default(),
                monitor[i].clone().unwrap_or_default(),
                whole(step[i]),
                num(t[i]),
                whole(state[i]),
                num(dt[i]),
            ];
            r.extend(ratios.iter().map(|l| num(l[i])));
            r.push(format!(
                "{} ({})",
                num(ratio[i]),
                binding[i].clone().unwrap_or_default()
            ));
            r.push(num(flux[i]));
            r.push(steady[i].clone().unwrap_or_default());
            r.push(states_steady[i].clone().unwrap_or_default());
            r.push(reason[i].clone().unwrap_or_default().replace('|', "/"));
            r
        })
        .collect();
    Ok(ResultTable {
        title: "Stability".into(),
        description: "Per run its status (done, unstable, budget_exceeded, failed, stopped), the monitor or budget that ended it with the step, simulated time and state (0: the inflation to fresh), dt and its ratio to each time-step limit of docs/model.md 2.14 (acoustic, viscous, spring, damping, mass flux) and to the smallest, the flux number S = t_acoustic / tau_flux, whether the inflation reached steady state, and how many of the run's states did. The damping ratio is not a limit when the damping is integrated exactly (the default), so it is left out of the smallest.".into(),
        header: ["run_id", "label", "status", "monitor", "step", "t (s)", "state", "dt (s)", "dt/acoustic", "dt/viscous", "dt/spring", "dt/damping", "dt/mass flux", "dt/smallest", "S", "steady", "states steady", "reason"].map(String::from).to_vec(),
        rows,
    })
}

/// The paper's published numbers beside ours where a study matches (permeability by L_p,
/// smoothing length by h, resolution by n_wall/n_fluid). With `cases_only` (a manifest of named
/// cases) a published value is compared only with runs that set it away from its default: every
/// other case holds the default without studying it.
pub fn paper(
    out: &Outputs,
    published: &[std::collections::BTreeMap<String, String>],
    cases_only: bool,
) -> Result<Option<ResultTable>> {
    let (df, varying) = runs_with_params(out)?;
    let mce = f64s(&df, "mce_percent")?;
    let fixed = f64s(&df, "mce_fixed_window_percent")?;
    let inflated = strs(&df, "inflated")?;
    let status = strs(&df, "status")?;
    let col_of = |n: &str| -> Result<Option<Vec<Option<f64>>>> {
        if df.get_column_names().iter().any(|c| c.as_str() == n) {
            Ok(Some(f64s(&df, n)?))
        } else {
            Ok(None)
        }
    };
    let lp = col_of("p_permeability")?;
    let h = col_of("p_smoothing_length")?;
    let (nw, nf) = (col_of("n_wall")?, col_of("n_fluid")?);
    let mut rows = Vec::new();
    for p in published {
        let study = p.get("study").cloned().unwrap_or_default();
        let value = p.get("value").cloned().unwrap_or_default();
        let d = crate::model::params::Params::default();
        let default = match study.as_str() {
            "permeability" => value
                .parse::<f64>()
                .is_ok_and(|v| (v / d.permeability_m_per_pa_s - 1.0).abs() < 1e-9),
            "smoothing_length" => value
                .parse::<f64>()
                .is_ok_and(|h| (h * 1e-6 / d.smoothing_length_m - 1.0).abs() < 1e-9),
            "resolution" => value == format!("{}/{}", d.n_wall, d.n_fluid),
            _ => false,
        };
        if cases_only && default {
            continue;
        }
        let matches: Vec<usize> = (0..df.height())
            .filter(|&i| match study.as_str() {
                "permeability" if varying.iter().any(|v| v == "p_permeability") => {
                    let v: f64 = value.parse().unwrap_or(f64::NAN);
                    lp.as_ref()
                        .and_then(|c| c[i])
                        .is_some_and(|x| (x / v - 1.0).abs() < 1e-9)
                }
                "smoothing_length" if varying.iter().any(|v| v == "p_smoothing_length") => {
                    let v: f64 = value.parse::<f64>().unwrap_or(f64::NAN) * 1e-6;
                    h.as_ref()
                        .and_then(|c| c[i])
                        .is_some_and(|x| (x / v - 1.0).abs() < 1e-9)
                }
                "resolution" if varying.iter().any(|v| v == "p_n_wall") => {
                    let mut it = value
                        .split('/')
                        .map(|s| s.parse::<f64>().unwrap_or(f64::NAN));
                    let (a, b) = (it.next().unwrap_or(f64::NAN), it.next().unwrap_or(f64::NAN));
                    nw.as_ref().and_then(|c| c[i]) == Some(a)
                        && nf.as_ref().and_then(|c| c[i]) == Some(b)
                }
                _ => false,
            })
            .collect();
        if matches.is_empty() {
            continue;
        }
        // Table 2 is a reading at a fixed time after the relaxation (docs/model.md 0.8)
        let table2 = study == "permeability";
        let ours: Vec<String> = matches
            .iter()
            .map(|&i| match status[i].as_deref() {
                Some("done") if table2 && inflated[i].as_deref() == Some("false") => {
                    "not inflated".to_string()
                }
                Some("done") if table2 => num(fixed[i]),
                Some("done") => num(mce[i]),
                other => other.unwrap_or("").to_string(),
            })
            .collect();
        rows.push(vec![
            study,
            p.get("parameter").cloned().unwrap_or_default(),
            value,
            p.get("metric").cloned().unwrap_or_default(),
            p.get("metric_value").cloned().unwrap_or_default(),
            ours.join(", "),
        ]);
    }
    Ok((!rows.is_empty()).then(|| ResultTable {
        title: "The paper's numbers beside ours".into(),
        description: "Published model results (seed Table 2 and sections 3.1-3.2) beside this experiment's runs with the same parameter value: our MCE in % (for the permeability, Table 2's reading: the MCE over the window ending `mce-window-at` after the relaxation, and \"not inflated\" below `inflated-fraction` of turgor there), or the run's status.".into(),
        header: ["study", "parameter", "value", "metric", "paper", "ours"].map(String::from).to_vec(),
        rows,
    }))
}
