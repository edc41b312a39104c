//! The result tables: MCE per run and against each swept parameter, model versus experiment
//! (signed error, RMSE, largest error; overall and in the paper's two regimes), error against run
//! time with the Pareto front, stability, and the paper's published numbers beside ours.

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
            // the decade of the value as rounded to 4 digits (0.099999 is 0.1000, not 0.10000)
            let rounded: f64 = format!("{v:.3e}").parse().unwrap_or(v);
            let digits = (3 - rounded.abs().log10().floor() as i32).max(0) as usize;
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

pub(crate) fn collect(lf: LazyFrame) -> Result<DataFrame> {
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
