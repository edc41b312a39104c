//! The polars stage: lazy scans over `runs/<experiment>/` (plan, run.json as a table, series,
//! states, frames), joined on the run id, and the result tables a researcher publishes (tables.rs).
//! Reads only Parquet, run.json and reference CSVs; never runs the simulation.

pub mod reference;
pub mod tables;

use crate::record::schemas::{FRAMES, SERIES, STATES};
use crate::record::table::{ColumnDoc, Kind};
use polars::prelude::*;
use std::path::{Path, PathBuf};

/// The tables of one experiment's outputs, by the names `harness query` registers.
pub struct Outputs {
    pub dir: PathBuf,
    pub plan: LazyFrame,
    pub runs: LazyFrame,
    pub series: LazyFrame,
    pub states: LazyFrame,
    pub frames: LazyFrame,
}

pub type Result<T> = std::result::Result<T, String>;

fn pe(e: PolarsError) -> String {
    e.to_string()
}

/// An empty frame with a documented schema (an experiment with no such file yet).
fn empty(schema: &[ColumnDoc]) -> LazyFrame {
    let cols: Vec<Column> = schema
        .iter()
        .map(|c| {
            let dt = match c.kind {
                Kind::F64 => DataType::Float64,
                Kind::U64 => DataType::UInt64,
                Kind::Bool => DataType::Boolean,
                Kind::Str => DataType::String,
            };
            Column::from(Series::new_empty(c.name.into(), &dt))
        })
        .collect();
    DataFrame::new(0, cols).expect("empty frame").lazy()
}

/// Scans every `run_id=*/<file>` of the experiment folder, in run-id order.
fn scan_runs_file(dir: &Path, file: &str, schema: &[ColumnDoc]) -> Result<LazyFrame> {
    let mut paths: Vec<PathBuf> = run_dirs(dir)?
        .into_iter()
        .map(|d| d.join(file))
        .filter(|p| p.exists())
        .collect();
    paths.sort();
    if paths.is_empty() {
        return Ok(empty(schema));
    }
    let refs: Vec<PlRefPath> = paths
        .iter()
        .map(|p| PlRefPath::try_from_path(p).map_err(pe))
        .collect::<Result<_>>()?;
    let args = ScanArgsParquet {
        allow_missing_columns: true,
        ..Default::default()
    };
    LazyFrame::scan_parquet_files(refs.into_iter().collect(), args).map_err(pe)
}

/// The run folders of an experiment folder, sorted.
pub fn run_dirs(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_dir()
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("run_id="))
        })
        .collect();
    v.sort();
    Ok(v)
}

/// run.json of every run as a table: identity, status, cost, summary numbers, limits.
fn runs_table(dir: &Path) -> Result<LazyFrame> {
    let mut recs = Vec::new();
    for d in run_dirs(dir)? {
        if let Ok(text) = std::fs::read_to_string(d.join("run.json"))
            && let Ok(v) = serde_json::from_str::<serde_json::Value>(&text)
        {
            recs.push(v);
        }
    }
    // one column of every record, by its path of keys in run.json
    let at = |path: &[&str]| -> Vec<&serde_json::Value> {
        recs.iter()
            .map(|r| path.iter().fold(r, |v, p| &v[*p]))
            .collect()
    };
    let s = |path: &[&str]| -> Vec<Option<String>> {
        at(path)
            .into_iter()
            .map(|v| v.as_str().map(str::to_string))
            .collect()
    };
    let f =
        |path: &[&str]| -> Vec<Option<f64>> { at(path).into_iter().map(|v| v.as_f64()).collect() };
    let b = |path: &[&str]| -> Vec<Option<bool>> {
        at(path).into_iter().map(|v| v.as_bool()).collect()
    };
    // "k/n": how many of a run's states (the fresh one and every dryness state) were steady
    let states_steady: Vec<Option<String>> = at(&["summary", "states"])
        .into_iter()
        .map(|v| {
            let st = v.as_array()?;
            let k = st.iter().filter(|s| s["steady"] == true).count();
            Some(format!("{k}/{}", st.len()))
        })
        .collect();
    let mut ratio_cols = Vec::new();
    for l in ["acoustic", "viscous", "spring", "damping", "mass_flux"] {
        ratio_cols.push(Column::new(
            format!("dt_over_{l}").into(),
            f(&["summary", "limits", &format!("{l}_ratio")]),
        ));
    }
    let mut cols = vec![
        Column::new("run_id".into(), s(&["run_id"])),
        Column::new("label".into(), s(&["label"])),
        Column::new("status".into(), s(&["status"])),
        Column::new("reason".into(), s(&["reason"])),
        Column::new("monitor".into(), s(&["summary", "monitor"])),
        Column::new("unstable_step".into(), f(&["summary", "unstable_step"])),
        Column::new("unstable_t_s".into(), f(&["summary", "unstable_t_s"])),
        Column::new("unstable_state".into(), f(&["summary", "unstable_state"])),
        Column::new("states_steady".into(), states_steady),
        Column::new("steady".into(), b(&["summary", "steady"])),
        Column::new(
            "time_to_steady_s".into(),
            f(&["summary", "time_to_steady_s"]),
        ),
        Column::new("mce_percent".into(), f(&["summary", "mce_percent"])),
        Column::new(
            "mce_fixed_window_percent".into(),
            f(&["summary", "mce_fixed_window_percent"]),
        ),
        Column::new("inflated".into(), b(&["summary", "inflated"])),
        Column::new(
            "mean_pressure_pa".into(),
            f(&["summary", "mean_pressure_pa"]),
        ),
        Column::new("fluid_mass_kg".into(), f(&["summary", "fluid_mass_kg"])),
        Column::new("steps".into(), f(&["summary", "steps"])),
        Column::new(
            "simulated_seconds".into(),
            f(&["summary", "simulated_seconds"]),
        ),
        Column::new("n_wall".into(), f(&["summary", "n_wall"])),
        Column::new("n_fluid".into(), f(&["summary", "n_fluid"])),
        Column::new("wall_seconds".into(), f(&["wall_seconds"])),
        Column::new("cpu_seconds".into(), f(&["cpu_seconds"])),
        Column::new("threads".into(), f(&["threads"])),
        Column::new("flux_number".into(), f(&["summary", "flux_number"])),
        Column::new("dt_s".into(), f(&["summary", "limits", "dt_s"])),
        Column::new(
            "limit_acoustic_s".into(),
            f(&["summary", "limits", "acoustic_s"]),
        ),
        Column::new(
            "limit_viscous_s".into(),
            f(&["summary", "limits", "viscous_s"]),
        ),
        Column::new(
            "limit_spring_s".into(),
            f(&["summary", "limits", "spring_s"]),
        ),
        Column::new(
            "limit_damping_s".into(),
            f(&["summary", "limits", "damping_s"]),
        ),
        Column::new(
            "limit_mass_flux_s".into(),
            f(&["summary", "limits", "mass_flux_s"]),
        ),
        Column::new("limit_binding".into(), s(&["summary", "limits", "binding"])),
        Column::new("dt_ratio".into(), f(&["summary", "limits", "dt_ratio"])),
        Column::new("flux_gain".into(), f(&["summary", "limits", "flux_gain"])),
        Column::new("git_rev".into(), s(&["git_rev"])),
    ];
    cols.extend(ratio_cols);
    Ok(DataFrame::new(recs.len(), cols).map_err(pe)?.lazy())
}

impl Outputs {
    /// Opens `dir` = `runs/<experiment>` (it must hold a plan.parquet).
    pub fn open(dir: &Path) -> Result<Outputs> {
        let plan_path = dir.join("plan.parquet");
        if !plan_path.exists() {
            return Err(format!(
                "{}: no plan.parquet (run `harness expand` or `harness run` first)",
                dir.display()
            ));
        }
        let plan = LazyFrame::scan_parquet(
            PlRefPath::try_from_path(&plan_path).map_err(pe)?,
            ScanArgsParquet::default(),
        )
        .map_err(pe)?;
        // only the runs of the current plan: a run folder left by an older version of the
        // manifest (other parameters, so another id) is not part of this experiment's tables
        let ids = plan
            .clone()
            .select([col("run_id")])
            .collect()
            .map_err(pe)?
            .column("run_id")
            .map_err(pe)?
            .as_materialized_series()
            .clone();
        // the ids as one list value (a bare Series literal is a column, which is_in deprecates)
        let current =
            |lf: LazyFrame| lf.filter(col("run_id").is_in(lit(ids.clone()).implode(false), false));
        // a run is named by the current plan's label: a manifest that gained an axis since
        // the run was recorded (its id unchanged, the axis at its default) names it anew
        let runs = current(runs_table(dir)?)
            .join(
                plan.clone()
                    .select([col("run_id"), col("label").alias("plan_label")]),
                [col("run_id")],
                [col("run_id")],
                JoinArgs::new(JoinType::Left),
            )
            .with_column(coalesce(&[col("plan_label"), col("label")]).alias("label"))
            .drop(Selector::ByName {
                names: ["plan_label".into()].into(),
                strict: true,
            });
        Ok(Outputs {
            dir: dir.to_path_buf(),
            plan,
            runs,
            series: current(scan_runs_file(dir, "series.parquet", SERIES)?),
            states: current(scan_runs_file(dir, "states.parquet", STATES)?),
            frames: current(scan_runs_file(dir, "frames.parquet", FRAMES)?),
        })
    }

    /// Registers the tables by name for SQL.
    pub fn sql_context(&self) -> polars::sql::SQLContext {
        let ctx = polars::sql::SQLContext::new();
        ctx.register("plan", self.plan.clone());
        ctx.register("runs", self.runs.clone());
        ctx.register("series", self.series.clone());
        ctx.register("states", self.states.clone());
        ctx.register("frames", self.frames.clone());
        ctx
    }

    /// Runs one SQL query over the registered tables.
    pub fn query(&self, sql: &str) -> Result<DataFrame> {
        let mut ctx = self.sql_context();
        ctx.execute(sql).map_err(pe)?.collect().map_err(pe)
    }
}

/// A column as f64 values (nulls as None), casting integers.
pub fn f64s(df: &DataFrame, name: &str) -> Result<Vec<Option<f64>>> {
    let c = df.column(name).map_err(pe)?;
    let c = c.cast(&DataType::Float64).map_err(pe)?;
    let ca = c.f64().map_err(pe)?;
    Ok((0..ca.len()).map(|i| ca.get(i)).collect())
}

/// A column as strings (nulls as None), casting other types to text.
pub fn strs(df: &DataFrame, name: &str) -> Result<Vec<Option<String>>> {
    let c = df.column(name).map_err(pe)?;
    let c = c.cast(&DataType::String).map_err(pe)?;
    let ca = c.str().map_err(pe)?;
    Ok((0..ca.len())
        .map(|i| ca.get(i).map(str::to_string))
        .collect())
}
