//! Command-line definitions of the verbs. Model parameters are not written out here: they come
//! from the one parameter table (`model::params`), so every parameter is a flag with its unit and
//! default in `--help`.

use crate::manifest::Protocol;
use crate::model::params::Params;
use crate::scene::Scene;
use clap::{Arg, ArgMatches, Args, Command, FromArgMatches, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "harness",
    version,
    about = "cellsph: coupled SPH + coarse-grained model of plant cells drying, as an experiment harness"
)]
pub struct Cli {
    #[command(subcommand)]
    pub verb: Verb,
}

#[derive(Subcommand, Debug)]
pub enum Verb {
    /// Validate a manifest, expand its grid, print the runs and write runs/<name>/plan.parquet.
    Expand(ExpandArgs),
    /// Run every run of a manifest that is not done, recording each to Parquet.
    Run(RunArgs),
    /// Count the runs of a manifest per state and list the failures with their reasons.
    Status(ExpandArgs),
    /// Inflate one cell to turgor from flags (a one-run experiment) and report its MCE and state.
    Simulate(SimulateArgs),
    /// SQL over an experiment's outputs (tables plan, runs, series, states, shapes, frames).
    Query(QueryArgs),
    /// Write every run's frames as a ParaView time series (VTK PolyData files and a .pvd).
    Export(ExportArgs),
    /// Rebuild reports/<experiment>/ (README.md and SVG plots) from the outputs and data/.
    Report(ReportArgs),
    /// Submit the runs that are not done to Slurm as job arrays, then a report job after them.
    Submit(SubmitArgs),
    /// One task of a submitted array (what the batch scripts of `harness submit` run).
    #[command(hide = true)]
    SlurmTask(crate::slurm::task::TaskRef),
    /// Benchmark scenes: time steps and report throughput.
    Bench(BenchArgs),
    /// List every model parameter with its unit, default and meaning.
    Params(ParamsArgs),
    /// Print the columns of every Parquet file a run writes (Markdown).
    Schema,
}

#[derive(Args, Debug)]
pub struct ParamsArgs {
    /// Print a Markdown table (as in docs/parameters.md) instead of aligned text.
    #[arg(long)]
    pub markdown: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SummaryFormat {
    Json,
    Text,
}

/// `--out`: where the records of experiments live (`<out>/<experiment>/run_id=<id>/`).
#[derive(Args, Clone, Debug)]
pub struct OutDir {
    /// Folder the runs of experiments are written under (runs/<experiment>/ below it).
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
}

/// `--reports` and `--data`: where reports go and the reference data they join against.
#[derive(Args, Clone, Debug)]
pub struct ReportDirs {
    /// Folder reports are written under (reports/<name>/).
    #[arg(long, default_value = "reports")]
    pub reports: PathBuf,
    /// Reference data folder (experimental/*.csv, paper/published_model_results.csv).
    #[arg(long, default_value = "data")]
    pub data: PathBuf,
}

#[derive(Args, Debug)]
pub struct ExpandArgs {
    /// The experiment manifest (TOML).
    pub manifest: PathBuf,
    #[command(flatten)]
    pub out: OutDir,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum QueryFormat {
    Table,
    Csv,
    Parquet,
}

#[derive(Args, Debug)]
pub struct QueryArgs {
    /// An experiment's output folder (runs/<name>) or its manifest.
    pub path: std::path::PathBuf,
    /// The query, e.g. "SELECT p.label, s.area_m2 FROM plan p JOIN states s USING (run_id)".
    #[arg(long)]
    pub sql: String,
    /// Output as an aligned table, CSV, or Parquet (Parquet needs --output).
    #[arg(long, value_enum, default_value = "table")]
    pub format: QueryFormat,
    /// Write to this file instead of stdout.
    #[arg(long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub out: OutDir,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// An experiment's output folder (runs/<name>) or its manifest.
    pub path: PathBuf,
    /// Write VTK XML files for ParaView: per run, a PolyData file per frame (the wall's
    /// triangles, the fluid's points, their fields) and frames.pvd with the simulated times
    /// (the one format there is; required).
    #[arg(long, required = true)]
    pub vtk: bool,
    /// Export only these runs (run ids, 16 hex digits) [default: every run with a run.json].
    #[arg(long = "run", value_name = "ID", num_args = 1..)]
    pub runs: Vec<String>,
    /// Folder the files are written under, one folder per run (nothing is written outside it)
    /// [default: PATH/vtk, PATH the experiment's folder].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// With a manifest as PATH: the folder its experiment was recorded under (the --out of
    /// `harness run`).
    #[arg(long, default_value = "runs")]
    pub records: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Experiment manifests.
    #[arg(required = true)]
    pub manifests: Vec<PathBuf>,
    #[command(flatten)]
    pub out: OutDir,
    #[command(flatten)]
    pub dirs: ReportDirs,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    /// The experiment manifest (TOML).
    pub manifest: PathBuf,
    #[command(flatten)]
    pub out: OutDir,
    /// Runs simulated at the same time.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Threads per run (default: the cores divided by --jobs).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Allow jobs x threads above the number of cores.
    #[arg(long)]
    pub oversubscribe: bool,
    /// Run only these run ids (prefixes are enough).
    #[arg(long, num_args = 1..)]
    pub only: Vec<String>,
    /// Stop starting runs after the first that does not end done.
    #[arg(long)]
    pub fail_fast: bool,
    /// Run again the runs recorded as unstable, failed or stopped.
    #[arg(long)]
    pub retry_failed: bool,
    /// Keep the checkpoints of the runs that end (by default each is removed once its run's
    /// records are published); a later `harness run` without it removes them.
    #[arg(long)]
    pub keep_checkpoints: bool,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct SubmitArgs {
    /// The experiment manifest (TOML).
    pub manifest: PathBuf,
    /// Submit to Slurm (the one scheduler the harness drives; required).
    #[arg(long, required = true)]
    pub slurm: bool,
    #[command(flatten)]
    pub out: OutDir,
    #[command(flatten)]
    pub dirs: ReportDirs,
    #[command(flatten)]
    pub options: crate::slurm::submit::SubmitOptions,
}

/// The arguments of `harness slurm-task`.
pub type SlurmTaskArgs = crate::slurm::task::TaskRef;

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Print the summary as one JSON object on stdout (json) or as lines of text (text).
    #[arg(long, value_enum, default_value = "text")]
    pub summary: SummaryFormat,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub out: OutDir,
    /// Simulate again even when this run is already recorded as done.
    #[arg(long)]
    pub force: bool,
    /// The scene: one cell, a pair, or a 2 x 2 quad of cells.
    #[arg(long, value_enum, default_value_t = Scene::Single)]
    pub scene: Scene,
    /// The protocol: inflation to turgor, or inflation then the dryness states.
    #[arg(long, value_enum, default_value_t = Protocol::Inflation)]
    pub protocol: Protocol,
    #[command(flatten)]
    pub params: ParamArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BenchScene {
    /// One time step of the paper-resolution cell (2067 wall / 3082 fluid by default).
    Cell,
    /// The peers' 3-D dam break (n^3 fluid particles in a 2 x 1.2 x 1 tank; see
    /// `../shared/bench/peers/README.md`), timed as SPlisHSPlasH and PySPH are.
    DamBreak,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Which scene to time.
    #[arg(value_enum)]
    pub scene: BenchScene,
    /// Timed steps (after the warm-up).
    #[arg(long, default_value_t = 200)]
    pub steps: usize,
    /// Untimed warm-up steps [default: 2000 for cell, past the violent first microseconds of
    /// the placement; 10 for dam-break, as the peers].
    #[arg(long)]
    pub warmup: Option<usize>,
    /// Also time every phase of the timed steps (ms per step per phase, in `profile_ms_per_step`;
    /// with --scaling, each phase's median ms a step on either pool and their ratio, in
    /// `profile_median_ms_per_step`).
    #[arg(long)]
    pub profile: bool,
    /// cell: how many cells (1, or the 2- or 4-cell aggregate with its pectin springs and
    /// cell-cell repulsion).
    #[arg(long, default_value_t = 1)]
    pub cells: usize,
    /// dam-break: fluid particles per side of the cube (17: 4,913; 27: 19,683; 46: 97,336).
    #[arg(long, default_value_t = 27, value_parser = clap::value_parser!(u64).range(2..=200))]
    pub n: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Measure the 1 -> --threads speed-up instead: the scene stepped in alternating blocks on a
    /// 1-thread and a --threads pool (ABBA order, every step timed), --steps steps per thread
    /// count in --blocks blocks each, so that the load of other tenants of the machine cancels.
    #[arg(long)]
    pub scaling: bool,
    /// With --scaling: blocks per thread count.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    pub blocks: u64,
    #[arg(long, value_enum, default_value = "text")]
    pub summary: SummaryFormat,
    #[command(flatten)]
    pub params: ParamArgs,
}

/// Overrides of model parameters, one `--key VALUE` flag per entry of the parameter table.
#[derive(Clone, Debug, Default)]
pub struct ParamArgs {
    pub overrides: Vec<(String, String)>,
}

impl ParamArgs {
    /// The default parameters with the overrides applied.
    pub fn resolve(&self) -> Result<Params, String> {
        let mut p = Params::default();
        for (k, v) in &self.overrides {
            p.set(k, v)?;
        }
        Ok(p)
    }
}

impl FromArgMatches for ParamArgs {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut out = ParamArgs::default();
        out.update_from_arg_matches(m)?;
        Ok(out)
    }
    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        for info in Params::info() {
            if let Some(v) = m.get_one::<String>(info.key) {
                self.overrides.push((info.key.to_string(), v.clone()));
            }
        }
        Ok(())
    }
}

impl Args for ParamArgs {
    fn augment_args(mut cmd: Command) -> Command {
        let defaults = Params::default();
        for info in Params::info() {
            let key = info.key;
            let default = defaults.get(key).unwrap_or_default();
            let unit = if info.unit == "-" {
                String::new()
            } else {
                format!(" [{}]", info.unit)
            };
            let choices = if info.choices.is_empty() {
                String::new()
            } else {
                format!(" (one of: {})", info.choices.join(", "))
            };
            let help = format!("{}{unit}{choices} [default: {default}]", info.doc.trim());
            cmd = cmd.arg(
                Arg::new(key)
                    .long(key)
                    .value_name("VALUE")
                    .help(help)
                    .help_heading("Model parameters")
                    .value_parser(move |s: &str| -> Result<String, String> {
                        Params::default().set(key, s).map(|_| s.to_string())
                    }),
            );
        }
        cmd
    }
    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}
