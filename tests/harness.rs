//! The harness keeps its promises: nothing re-runs when outputs exist, a killed run is redone and
//! leaves no partial file behind, an unstable run does not stop the grid, and the Parquet files
//! read back with the documented schema.

use cellsph::record::schemas::{FRAMES, SERIES, SHAPES, STATES};
use cellsph::record::table::{ColumnDoc, Kind};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::{Path, PathBuf};
use std::process::Command;

const TINY: &str = concat!(
    crate::tiny_manifest!(),
    "[recording]\nframes = [\"start\", \"end\"]\nfields = [\"velocity\", \"pressure\"]\n"
);

fn harness() -> Command {
    Command::new(env!("CARGO_BIN_EXE_harness"))
}

fn write_manifest(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("m.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn run(manifest: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    harness()
        .arg("run")
        .arg(manifest)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--threads", "1"])
        .args(extra)
        .output()
        .unwrap()
}

/// What `harness status` prints for the manifest's runs under `out`.
fn status_text(manifest: &Path, out: &Path) -> String {
    let status = harness()
        .arg("status")
        .arg(manifest)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    String::from_utf8_lossy(&status.stdout).to_string()
}

/// The run folders (`run_id=*`) of an experiment, sorted; hidden staging folders left out.
pub fn run_dirs(out: &Path, exp: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(out.join(exp))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.is_dir()
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("run_id="))
        })
        .collect();
    v.sort();
    v
}

fn read_parquet(path: &Path) -> (arrow::datatypes::SchemaRef, usize, Vec<(String, String)>) {
    let f = std::fs::File::open(path).unwrap();
    let b = ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
    let kv = b
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .cloned()
        .unwrap_or_default()
        .into_iter()
        .map(|k| (k.key, k.value.unwrap_or_default()))
        .collect();
    let schema = b.schema().clone();
    let rows = b
        .build()
        .unwrap()
        .map(|batch| batch.unwrap().num_rows())
        .sum();
    (schema, rows, kv)
}

fn assert_schema(path: &Path, expected: &[ColumnDoc]) -> usize {
    let (schema, rows, kv) = read_parquet(path);
    for c in expected {
        let f = schema
            .field_with_name(c.name)
            .unwrap_or_else(|_| panic!("{}: no column {}", path.display(), c.name));
        let want = match c.kind {
            Kind::F64 => arrow::datatypes::DataType::Float64,
            Kind::U64 => arrow::datatypes::DataType::UInt64,
            Kind::Bool => arrow::datatypes::DataType::Boolean,
            Kind::Str => arrow::datatypes::DataType::Utf8,
        };
        assert_eq!(
            f.data_type(),
            &want,
            "{}: column {}",
            path.display(),
            c.name
        );
    }
    assert!(
        kv.iter().any(|(k, _)| k == "cellsph.run_id"),
        "run id in the file metadata"
    );
    assert!(
        kv.iter()
            .any(|(k, v)| k == "cellsph.params" && v.contains("n-wall"))
    );
    rows
}

#[test]
fn a_grid_runs_records_and_a_second_run_simulates_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_manifest(
        dir.path(),
        &format!("{TINY}[grid.product]\npermeability = [2.5e-5, 2.5e-6]\n"),
    );
    let out = dir.path().join("runs");
    let first = run(&m, &out, &["--jobs", "2", "--oversubscribe"]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let runs = run_dirs(&out, "tiny");
    assert_eq!(runs.len(), 2);
    for r in &runs {
        let rec: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(r.join("run.json")).unwrap()).unwrap();
        assert_eq!(rec["status"], "done");
        for key in [
            "git_rev",
            "host",
            "threads",
            "started_at",
            "ended_at",
            "wall_seconds",
            "cpu_seconds",
            "params",
        ] {
            assert!(!rec[key].is_null(), "run.json lacks {key}");
        }
        assert!(rec["cpu_seconds"].as_f64().unwrap() > 0.0);
        let n_series = assert_schema(&r.join("series.parquet"), SERIES);
        assert!(n_series > 10);
        assert_eq!(assert_schema(&r.join("states.parquet"), STATES), 1);
        // the fresh state's six outlines (three projections, three sections)
        assert_eq!(assert_schema(&r.join("shapes.parquet"), SHAPES), 6);
        let frames = assert_schema(&r.join("frames.parquet"), FRAMES);
        assert_eq!(frames, 2 * (200 + 250), "two frames of every particle");
        let (schema, _, _) = read_parquet(&r.join("frames.parquet"));
        assert!(schema.field_with_name("vx_m_s").is_ok() && schema.field_with_name("p_pa").is_ok());
        assert!(
            schema.field_with_name("rho_kg_m3").is_err(),
            "only the fields asked for"
        );
    }
    let (plan, rows, _) = read_parquet(&out.join("tiny/plan.parquet"));
    assert_eq!(rows, 2);
    assert!(plan.field_with_name("p_permeability").is_ok());
    let stamp = std::fs::metadata(runs[0].join("run.json"))
        .unwrap()
        .modified()
        .unwrap();
    let second = run(&m, &out, &[]);
    assert!(second.status.success());
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(
        err.contains("0 done") && err.contains("2 already recorded"),
        "{err}"
    );
    assert_eq!(
        std::fs::metadata(runs[0].join("run.json"))
            .unwrap()
            .modified()
            .unwrap(),
        stamp
    );
}

#[test]
fn an_unstable_run_does_not_stop_the_grid_and_leaves_finite_records() {
    let dir = tempfile::tempdir().unwrap();
    // 40 ns is twice the explicit damping limit of a 200-particle wall: that run blows up
    let m = write_manifest(
        dir.path(),
        &format!(
            "{}[grid.product]\ndt = [\"40 ns\", \"1 ns\"]\n",
            TINY.replace(
                "[recording]",
                "damping-integration = \"explicit\"\n[recording]"
            )
        ),
    );
    let out = dir.path().join("runs");
    let res = run(&m, &out, &[]);
    assert_eq!(
        res.status.code(),
        Some(1),
        "a run that did not end done makes the exit status 1"
    );
    let mut statuses = Vec::new();
    for r in run_dirs(&out, "tiny") {
        let rec: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(r.join("run.json")).unwrap()).unwrap();
        statuses.push(rec["status"].as_str().unwrap().to_string());
        if rec["status"] == "unstable" {
            assert!(rec["reason"].as_str().unwrap().contains("step"));
            let text = std::fs::read_to_string(r.join("run.json")).unwrap();
            assert!(!text.contains("NaN") && !text.contains("Infinity") && !text.contains(": inf"));
            assert!(
                assert_schema(&r.join("series.parquet"), SERIES) > 0,
                "the series up to the blow-up is kept"
            );
            assert_eq!(assert_schema(&r.join("states.parquet"), STATES), 0);
            assert_eq!(assert_schema(&r.join("shapes.parquet"), SHAPES), 0);
        }
    }
    statuses.sort();
    assert_eq!(statuses, ["done", "unstable"]);
    let text = status_text(&m, &out);
    assert!(
        text.contains("unstable     1") && text.contains("done         1"),
        "{text}"
    );
    // recorded unstable runs are not retried unless asked
    let again = run(&m, &out, &[]);
    assert!(String::from_utf8_lossy(&again.stderr).contains("2 already recorded"));
}

#[test]
fn a_killed_run_leaves_no_complete_looking_file_and_is_redone() {
    let dir = tempfile::tempdir().unwrap();
    // a run of a few seconds, killed well before it ends
    let long = TINY
        .replace("max-time = \"2 us\"", "max-time = \"40 us\"")
        .replace("min-time = \"1 us\"", "min-time = \"40 us\"");
    let m = write_manifest(dir.path(), &long);
    let out = dir.path().join("runs");
    let mut child = harness()
        .arg("run")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--threads", "1"])
        .spawn()
        .unwrap();
    // wait for the run to start, let it go on a little, then SIGKILL it
    let started = std::time::Instant::now();
    let run_dir = loop {
        let found = std::fs::read_dir(out.join("tiny")).ok().and_then(|it| {
            it.filter_map(|e| e.ok().map(|e| e.path()))
                .find(|p| p.join("running.json").exists())
        });
        if let Some(d) = found {
            break d;
        }
        assert!(started.elapsed().as_secs() < 60, "the run never started");
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    std::thread::sleep(std::time::Duration::from_millis(700));
    child.kill().unwrap();
    child.wait().unwrap();
    let names: Vec<String> = std::fs::read_dir(&run_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert!(
        !names
            .iter()
            .any(|n| n.ends_with(".parquet") || n == "run.json"),
        "{names:?}"
    );
    let status = harness()
        .arg("status")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&status.stdout).contains("interrupted  1"));
    // the next run redoes it from the start and finishes it
    let res = run(&m, &out, &[]);
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    assert!(String::from_utf8_lossy(&res.stderr).contains("1 done"));
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(rec["status"], "done");
    assert!(!run_dir.join("running.json").exists());
    assert_schema(&run_dir.join("series.parquet"), SERIES);
    // the killed attempt's staging folder is cleared, and the finished one's is gone
    let left: Vec<String> = std::fs::read_dir(out.join("tiny"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with(".run_id="))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// Two tiny quads (4 cells: pectin springs and cell-cell repulsion between them) dried to one
/// state, frames of every field: what the thread and job counts must not change.
const TINY_QUADS: &str = r#"
name = "tq"
[base]
scene = "quad"
protocol = "drying"
[base.params]
n-wall = 200
n-fluid = 250
smoothing-length = "13 um"
lj-resolution-scaling = true
relax-time = "1 us"
max-time = "2 us"
min-time = "1 us"
dryness-states = "0.9"
state-min-time = "1 us"
state-max-time = "3 us"
[recording]
every = 25
frames = ["start", 2e-6, "end"]
fields = ["velocity", "pressure", "density", "mass", "smoothing_length"]
[grid.product]
wc-seed = [1, 2]
"#;

/// The columns of a Parquet file as text, one string per column (every value, nulls included),
/// leaving out `skip`.
pub fn columns_text(path: &Path, skip: &[&str]) -> Vec<(String, String)> {
    let f = std::fs::File::open(path).unwrap();
    let reader = ParquetRecordBatchReaderBuilder::try_new(f)
        .unwrap()
        .build()
        .unwrap();
    let mut cols: Vec<(String, String)> = Vec::new();
    for batch in reader {
        let batch = batch.unwrap();
        for (k, field) in batch.schema().fields().iter().enumerate() {
            if skip.contains(&field.name().as_str()) {
                continue;
            }
            let text = format!("{:?}", batch.column(k));
            match cols.iter_mut().find(|(n, _)| n == field.name()) {
                Some((_, t)) => t.push_str(&text),
                None => cols.push((field.name().clone(), text)),
            }
        }
    }
    cols
}

#[test]
fn results_do_not_depend_on_the_threads_or_the_jobs() {
    // every particle gathers its own forces in a fixed order: 1, 2 or 3 threads and 1 or 2
    // jobs give the same bits, series, frames and states, for a drying quad (pectin and
    // cell-cell pairs across the cells included)
    let dir = tempfile::tempdir().unwrap();
    let m = write_manifest(dir.path(), TINY_QUADS);
    let outs: Vec<(PathBuf, &[&str])> = vec![
        (dir.path().join("t1"), &["--threads", "1"]),
        (
            dir.path().join("t2"),
            &["--threads", "2", "--oversubscribe"],
        ),
        (
            dir.path().join("t3"),
            &["--threads", "3", "--oversubscribe"],
        ),
        (
            dir.path().join("j2"),
            &["--jobs", "2", "--threads", "1", "--oversubscribe"],
        ),
    ];
    for (out, flags) in &outs {
        let r = harness()
            .arg("run")
            .arg(&m)
            .arg("--out")
            .arg(out)
            .arg("--quiet")
            .args(*flags)
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "{flags:?}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
    }
    let base = run_dirs(&outs[0].0, "tq");
    assert_eq!(base.len(), 2);
    for d in &base {
        // the runs really are aggregates that dried: pectin springs and a dryness state
        let rec: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("run.json")).unwrap()).unwrap();
        assert!(rec["summary"]["pectin_pairs"].as_u64().unwrap() > 0);
        assert_eq!(rec["summary"]["states"].as_array().unwrap().len(), 2);
    }
    for (out, flags) in &outs[1..] {
        let other = run_dirs(out, "tq");
        assert_eq!(other.len(), base.len(), "{flags:?}");
        for (a, b) in base.iter().zip(&other) {
            assert_eq!(a.file_name(), b.file_name(), "the same run ids");
            for f in ["series.parquet", "frames.parquet", "shapes.parquet"] {
                assert!(
                    std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
                    "{flags:?}: {f} of {} differs byte for byte",
                    a.display()
                );
            }
            // the states but their wall-clock times and the convex hull's ratio, which the
            // hull crate does not compute to the same bits twice (issue 23 replaces it)
            let skip = ["wall_seconds", "hull_area_ratio"];
            let (ca, cb) = (
                columns_text(&a.join("states.parquet"), &skip),
                columns_text(&b.join("states.parquet"), &skip),
            );
            assert_eq!(ca.len(), STATES.len() - skip.len());
            for ((name, x), (_, y)) in ca.iter().zip(&cb) {
                assert_eq!(x, y, "{flags:?}: states column {name} of {}", a.display());
            }
        }
    }
}

/// The files and folders directly in `dir`, by name.
pub fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|it| {
            it.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn a_run_killed_at_each_stage_of_publication_leaves_running_json_or_all_records_and_resumes() {
    // the stages of record::kill_point, in the order a run passes them
    let stages = [
        "prepared",
        "write:frames.parquet",
        "written:frames.parquet",
        "write:series.parquet",
        "written:states.parquet",
        "written:shapes.parquet",
        "write:run.json",
        "written:run.json",
        "swapped",
    ];
    let records = [
        "frames.parquet",
        "run.json",
        "series.parquet",
        "shapes.parquet",
        "states.parquet",
    ];
    for stage in stages {
        let dir = tempfile::tempdir().unwrap();
        let m = write_manifest(dir.path(), TINY);
        let out = dir.path().join("runs");
        let killed = harness()
            .arg("run")
            .arg(&m)
            .arg("--out")
            .arg(&out)
            .args(["--quiet", "--threads", "1"])
            .env(cellsph::record::KILL_AT, stage)
            .output()
            .unwrap();
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(
            killed.status.signal(),
            Some(9),
            "{stage}: the hook kills the run"
        );
        let dirs = run_dirs(&out, "tiny");
        assert_eq!(dirs.len(), 1, "{stage}");
        let names = names_in(&dirs[0]);
        let done = stage == "swapped";
        if done {
            assert_eq!(names, records, "{stage}: all of the records");
        } else {
            assert_eq!(names, ["running.json"], "{stage}: running.json alone");
        }
        // the next run redoes what was not finished, and leaves no staging behind
        let again = run(&m, &out, &[]);
        assert!(
            again.status.success(),
            "{stage}: {}",
            String::from_utf8_lossy(&again.stderr)
        );
        let err = String::from_utf8_lossy(&again.stderr);
        let expect = if done { "1 already recorded" } else { "1 done" };
        assert!(err.contains(expect), "{stage}: {err}");
        assert_eq!(names_in(&dirs[0]), records, "{stage}");
        // no staging is left; the lock files stay by design (docs/outputs.md, "One owner per run")
        let hidden: Vec<String> = names_in(&out.join("tiny"))
            .into_iter()
            .filter(|n| n.starts_with('.') && n != ".locks")
            .collect();
        assert!(hidden.is_empty(), "{stage}: {hidden:?}");
    }
}

#[test]
fn a_stale_running_json_whose_pid_is_now_another_process_is_redone() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_manifest(dir.path(), TINY);
    let out = dir.path().join("runs");
    // a run killed before it published, as the hook leaves it
    let killed = harness()
        .arg("run")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--threads", "1"])
        .env(cellsph::record::KILL_AT, "prepared")
        .output()
        .unwrap();
    assert!(!killed.status.success());
    let run_dir = run_dirs(&out, "tiny").remove(0);
    // its pid now belongs to a live process that is not the harness (a sleeping child)
    let mut other = Command::new("sleep").arg("60").spawn().unwrap();
    let marker = run_dir.join("running.json");
    let mut rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&marker).unwrap()).unwrap();
    rec["pid"] = other.id().into();
    std::fs::write(&marker, rec.to_string()).unwrap();
    let status = status_text(&m, &out);
    let again = run(&m, &out, &[]);
    other.kill().unwrap();
    other.wait().unwrap();
    assert!(status.contains("interrupted  1"), "{status}");
    assert!(
        String::from_utf8_lossy(&again.stderr).contains("1 done"),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
}

#[test]
fn report_is_byte_identical_twice_and_query_joins_plan_and_states() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_manifest(
        dir.path(),
        &format!("{TINY}[grid.product]\npermeability = [2.5e-5, 2.5e-6]\nwc-seed = [1, 2]\n"),
    );
    let out = dir.path().join("runs");
    assert!(
        run(&m, &out, &["--jobs", "2", "--oversubscribe"])
            .status
            .success()
    );
    let reports = dir.path().join("reports");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let report = || {
        let r = harness()
            .arg("report")
            .arg(&m)
            .arg("--out")
            .arg(&out)
            .arg("--reports")
            .arg(&reports)
            .arg("--data")
            .arg(&data)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        // every file, the pictures' folders (cells/<variant>/) included, by its path in the report
        let root = reports.join("tiny");
        let (mut files, mut todo): (Vec<(String, Vec<u8>)>, _) = (Vec::new(), vec![root.clone()]);
        while let Some(d) = todo.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    todo.push(p);
                } else {
                    let name = p.strip_prefix(&root).unwrap().to_string_lossy().to_string();
                    files.push((name, std::fs::read(&p).unwrap()));
                }
            }
        }
        files.sort();
        files
    };
    let (a, b) = (report(), report());
    assert_eq!(a, b, "the same inputs give byte-identical reports");
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    assert!(
        names.contains(&"README.md") && names.contains(&"mce_vs_permeability.svg"),
        "{names:?}"
    );
    let readme =
        String::from_utf8(a.iter().find(|(n, _)| n == "README.md").unwrap().1.clone()).unwrap();
    for section in [
        "## MCE per run",
        "## MCE against permeability",
        "## Error against run time",
        "## Stability",
        "## The paper's numbers beside ours",
        "## Model versus experiment",
    ] {
        assert!(readme.contains(section), "report lacks {section}");
    }
    // a seed names a sample, not a setting: no MCE against it
    assert!(!readme.contains("## MCE against wc-seed"), "{readme}");
    let q = harness()
        .arg("query")
        .arg(out.join("tiny"))
        .args(["--format", "csv", "--sql", "SELECT p.p_permeability, s.x_over_x0, s.mce_percent FROM plan p JOIN states s ON p.run_id = s.run_id WHERE p.p_wc_seed = 1 ORDER BY p.p_permeability"])
        .output()
        .unwrap();
    assert!(q.status.success(), "{}", String::from_utf8_lossy(&q.stderr));
    let csv = String::from_utf8(q.stdout).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "p_permeability,x_over_x0,mce_percent");
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(
        lines[1].starts_with("2.5e-6,1.0,") || lines[1].starts_with("0.0000025,1.0,"),
        "{csv}"
    );
    let bad = harness()
        .arg("query")
        .arg(out.join("tiny"))
        .args(["--sql", "SELECT nope FROM plan"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn a_run_over_its_budget_ends_budget_exceeded_and_keeps_what_it_measured() {
    let dir = tempfile::tempdir().unwrap();
    // the tiny inflation takes at most 3 us = 750 steps; its drain to X/X0 = 0.9 about 5 us more
    let m = write_manifest(
        dir.path(),
        &format!(
            "{TINY}[grid.cases.steps]\nstate-step-budget = 100\n\
             [grid.cases.clock]\nstate-wall-budget = \"0.1 s\"\nmax-time = \"40 us\"\nmin-time = \"40 us\"\n\
             [grid.cases.drying]\nprotocol = \"drying\"\ndryness-states = \"0.9\"\nstate-step-budget = 1000\n"
        ),
    );
    let out = dir.path().join("runs");
    let res = run(&m, &out, &[]);
    assert_eq!(res.status.code(), Some(1), "not done: exit status 1");
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(err.contains("3 budget exceeded"), "{err}");
    for r in run_dirs(&out, "tiny") {
        let text = std::fs::read_to_string(r.join("run.json")).unwrap();
        assert!(!text.contains("NaN") && !text.contains("Infinity"));
        let rec: serde_json::Value = serde_json::from_str(&text).unwrap();
        let s = &rec["summary"];
        let label = rec["label"].as_str().unwrap();
        assert_eq!(rec["status"], "budget_exceeded", "{label}");
        assert!(
            rec["reason"].as_str().unwrap().contains("budget"),
            "{label}"
        );
        let (monitor, step, state) = match label {
            "case=steps" => ("state-step-budget", Some(100), 0),
            "case=clock" => ("state-wall-budget", None, 0),
            "case=drying" => ("state-step-budget", None, 1),
            other => panic!("{other}"),
        };
        assert_eq!(s["monitor"], monitor, "{label}");
        assert_eq!(s["unstable_state"], state, "{label}");
        if let Some(step) = step {
            assert_eq!(s["unstable_step"], step, "the budget is exact in steps");
        }
        assert!(s["unstable_t_s"].as_f64().unwrap() > 0.0);
        assert!(assert_schema(&r.join("series.parquet"), SERIES) > 0);
        let states = assert_schema(&r.join("states.parquet"), STATES);
        assert_eq!(assert_schema(&r.join("shapes.parquet"), SHAPES), 6 * states);
        assert_eq!(
            states,
            if label == "case=drying" { 1 } else { 0 },
            "{label}: the fresh state the drying run reached is kept"
        );
        // dt over each limit, as the stability table shows it
        let l = &s["limits"];
        let ratio = l["dt_s"].as_f64().unwrap() / l["acoustic_s"].as_f64().unwrap();
        assert!((l["acoustic_ratio"].as_f64().unwrap() / ratio - 1.0).abs() < 1e-12);
    }
    let text = status_text(&m, &out);
    assert!(text.contains("budget_exceeded 3"), "{text}");
    let again = run(&m, &out, &[]);
    assert!(
        String::from_utf8_lossy(&again.stderr).contains("3 already recorded"),
        "a run over budget is not retried unless asked"
    );
}

#[test]
fn expand_warns_of_a_step_above_half_a_limit_but_plans_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_manifest(
        dir.path(),
        &format!(
            "{TINY}[grid.cases.fine]\n[grid.cases.coarse]\ndt = \"15 ns\"\ndamping-integration = \"explicit\"\n"
        ),
    );
    let res = harness()
        .arg("expand")
        .arg(&m)
        .arg("--out")
        .arg(dir.path().join("runs"))
        .output()
        .unwrap();
    assert!(res.status.success(), "a warning, not a refusal");
    let err = String::from_utf8_lossy(&res.stderr);
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert!(!warnings.is_empty(), "{err}");
    assert!(warnings.iter().all(|w| w.contains("case=coarse")), "{err}");
    assert!(
        warnings.iter().any(|w| w.contains("damping limit")),
        "explicit damping binds: {err}"
    );
    assert!(String::from_utf8_lossy(&res.stdout).contains("case=fine"));
}

#[test]
fn reporting_several_experiments_puts_every_run_on_one_error_against_time_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs");
    let first = write_manifest(
        dir.path(),
        &format!("{TINY}[grid.product]\npermeability = [2.5e-5, 2.5e-6]\n"),
    );
    let second = dir.path().join("second.toml");
    std::fs::write(
        &second,
        TINY.replace("name = \"tiny\"", "name = \"tiny-h\"")
            .replace(
                "smoothing-length = \"13 um\"",
                "smoothing-length = \"14 um\"",
            ),
    )
    .unwrap();
    for m in [&first, &second] {
        assert!(run(m, &out, &[]).status.success());
    }
    let reports = dir.path().join("reports");
    let report = || {
        let r = harness()
            .arg("report")
            .args([&first, &second])
            .arg("--out")
            .arg(&out)
            .arg("--reports")
            .arg(&reports)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        std::fs::read_to_string(reports.join("all/README.md")).unwrap()
    };
    let (a, b) = (report(), report());
    assert_eq!(a, b, "byte-identical");
    let rows: Vec<&str> = a.lines().filter(|l| l.starts_with("| tiny")).collect();
    assert_eq!(rows.len(), 3, "{a}");
    assert_eq!(
        rows.iter().filter(|l| l.starts_with("| tiny-h |")).count(),
        1
    );
    assert!(
        rows.iter().any(|l| l.trim_end().ends_with("| yes |")),
        "some run is on the front: {a}"
    );
    assert!(reports.join("all/error_vs_wall_time.svg").exists());
}
