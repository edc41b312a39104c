//! The polars stage: lazy scans over `runs/<experiment>/` (plan, run.json as a table, series,
//! states, frames), joined on the run id, and the result tables a researcher publishes (tables.rs).
//! Reads only Parquet, run.json and reference CSVs; never runs the simulation.

pub mod definitions;
pub mod reference;
pub mod tables;
pub mod versus;

use crate::record::run_json::LimitsRecord;
use crate::record::schemas::{FRAMES, SERIES, SHAPES, STATES};
use crate::record::table::{ColumnDoc, Kind};
use crate::record::{self, RunRecord, Summary};
use polars::prelude::*;
use std::path::{Path, PathBuf};

/// The tables of one experiment's outputs, by the names `harness query` registers.
pub struct Outputs {
    pub dir: PathBuf,
    pub plan: LazyFrame,
    pub runs: LazyFrame,
    pub series: LazyFrame,
    pub states: LazyFrame,
    pub shapes: LazyFrame,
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

/// run.json of every run as a table: identity, status, cost, summary numbers, limits. A
/// run.json that does not read as a record of this version is an error naming it.
fn runs_table(dir: &Path) -> Result<LazyFrame> {
    let mut recs: Vec<RunRecord> = Vec::new();
    for d in run_dirs(dir)? {
        let path = d.join(record::RUN_JSON);
        if path.exists() {
            recs.push(record::run_json::read(&path)?);
        }
    }
    let s = |f: fn(&RunRecord) -> Option<String>| -> Vec<Option<String>> {
        recs.iter().map(f).collect()
    };
    let f = |f: fn(&RunRecord) -> Option<f64>| -> Vec<Option<f64>> { recs.iter().map(f).collect() };
    let b =
        |f: fn(&RunRecord) -> Option<bool>| -> Vec<Option<bool>> { recs.iter().map(f).collect() };
    // the summary's and its limits' numbers (null for a run with no summary)
    let sf = |f: fn(&Summary) -> Option<f64>| -> Vec<Option<f64>> {
        recs.iter()
            .map(|r| r.summary.as_ref().and_then(f))
            .collect()
    };
    let lf = |f: fn(&LimitsRecord) -> Option<f64>| -> Vec<Option<f64>> {
        recs.iter()
            .map(|r| r.summary.as_ref().and_then(|s| f(&s.limits)))
            .collect()
    };
    // "k/n": how many of a run's states (the fresh one and every dryness state) were steady
    let states_steady = s(|r| {
        let st = &r.summary.as_ref()?.states;
        let k = st.iter().filter(|s| s.steady).count();
        Some(format!("{k}/{}", st.len()))
    });
    let col = |name: &str, v: Vec<Option<f64>>| Column::new(name.into(), v);
    let cols = vec![
        Column::new("run_id".into(), s(|r| Some(r.run_id.clone()))),
        Column::new("label".into(), s(|r| Some(r.label.clone()))),
        Column::new("status".into(), s(|r| Some(r.status.name().into()))),
        Column::new("reason".into(), s(|r| r.reason.clone())),
        Column::new("monitor".into(), s(|r| r.summary.as_ref()?.monitor.clone())),
        col("unstable_step", sf(|s| s.unstable_step.map(|x| x as f64))),
        col("unstable_t_s", sf(|s| s.unstable_t_s)),
        col("unstable_state", sf(|s| s.unstable_state.map(|x| x as f64))),
        Column::new("states_steady".into(), states_steady),
        Column::new("steady".into(), b(|r| Some(r.summary.as_ref()?.steady))),
        col("time_to_steady_s", sf(|s| s.time_to_steady_s)),
        col("mce_percent", sf(|s| s.mce_percent)),
        col(
            "mce_fixed_window_percent",
            sf(|s| s.mce_fixed_window_percent),
        ),
        Column::new("inflated".into(), b(|r| r.summary.as_ref()?.inflated)),
        col("mean_pressure_pa", sf(|s| s.mean_pressure_pa)),
        col("fluid_mass_kg", sf(|s| s.fluid_mass_kg)),
        col("steps", sf(|s| Some(s.steps as f64))),
        col("simulated_seconds", sf(|s| s.simulated_seconds)),
        col("n_wall", sf(|s| Some(s.n_wall as f64))),
        col("n_fluid", sf(|s| Some(s.n_fluid as f64))),
        col("wall_seconds", f(|r| Some(r.wall_seconds))),
        col("cpu_seconds", f(|r| Some(r.cpu_seconds))),
        col("threads", f(|r| Some(r.threads as f64))),
        col("flux_number", sf(|s| s.flux_number)),
        col("dt_s", lf(|l| l.dt_s)),
        col("limit_acoustic_s", lf(|l| l.acoustic_s)),
        col("limit_viscous_s", lf(|l| l.viscous_s)),
        col("limit_spring_s", lf(|l| l.spring_s)),
        col("limit_damping_s", lf(|l| l.damping_s)),
        col("limit_mass_flux_s", lf(|l| l.mass_flux_s)),
        Column::new(
            "limit_binding".into(),
            s(|r| Some(r.summary.as_ref()?.limits.binding.clone())),
        ),
        col("dt_ratio", lf(|l| l.dt_ratio)),
        col("flux_gain", lf(|l| l.flux_gain)),
        Column::new("git_rev".into(), s(|r| Some(r.git_rev.clone()))),
        col("dt_over_acoustic", lf(|l| l.acoustic_ratio)),
        col("dt_over_viscous", lf(|l| l.viscous_ratio)),
        col("dt_over_spring", lf(|l| l.spring_ratio)),
        col("dt_over_damping", lf(|l| l.damping_ratio)),
        col("dt_over_mass_flux", lf(|l| l.mass_flux_ratio)),
    ];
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
            shapes: current(scan_runs_file(dir, "shapes.parquet", SHAPES)?),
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
        ctx.register("shapes", self.shapes.clone());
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
