//! `harness report` on recorded-looking fixtures (issue 20): the real ablation manifest (8 variants
//! x 3 contraction-field seeds, some runs ending early) and the resolution manifest (a numeric
//! sweep in four modes), with their plan written by the runner and states and run.json made up.
//! The README.md tables are pinned to golden files (the plots may change, the tables not), and the
//! same inputs give the same bytes.
//!
//! `CELLSPH_REPORT_PLOTS_OUT=DIR` copies the rendered reports to DIR (to look at them);
//! `CELLSPH_BLESS=1` rewrites the golden files (only when a table is meant to change).

use crate::common::{push_partial, record_fixture};
use cellsph::manifest::Experiment;
use cellsph::model::measure::morphometry::Outline;
use cellsph::record::RunStatus;
use cellsph::record::schemas::{SHAPES, STATES};
use cellsph::record::table::Table;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The dryness states the ablation manifest asks for, fresh first.
const XS: [f64; 10] = [1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1];

fn manifest(name: &str) -> Experiment {
    let rel = format!("experiments/{name}.toml");
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(&rel)).unwrap();
    // a relative path: the README names it, and the golden files must not depend on the checkout
    cellsph::manifest::load_str(Path::new(&rel), &text).unwrap()
}

fn value<'a>(run: &'a cellsph::manifest::RunSpec, key: &str) -> &'a str {
    run.varying
        .iter()
        .find(|(k, _)| k == key)
        .map_or("", |(_, v)| v.as_str())
}

fn write_run(dir: &Path, id: &str, label: &str, states: Vec<serde_json::Value>, rec: (f64, f64)) {
    let d = dir.join(format!("run_id={id}"));
    let mut t = Table::new(STATES);
    let mut shapes = Table::new(SHAPES);
    for s in states {
        for row in shape_rows(&s) {
            push_partial(&mut shapes, row);
        }
        push_partial(&mut t, s);
    }
    t.write_parquet(&d.join("states.parquet"), &[]).unwrap();
    shapes
        .write_parquet(&d.join("shapes.parquet"), &[])
        .unwrap();
    let mut r = record_fixture(id, label, rec.0, rec.1);
    // a negative MCE stands for a run that ended unstable; NaN for a done run without an MCE
    if rec.1 < 0.0 {
        r.status = RunStatus::Unstable;
    }
    if rec.1.is_nan()
        && let Some(s) = r.summary.as_mut()
    {
        s.mce_percent = None;
    }
    std::fs::write(d.join("run.json"), serde_json::to_string(&r).unwrap()).unwrap();
}

/// A states row's shapes.parquet rows, made up from it: the projections have its area,
/// perimeter, diameter and Circ. (states.parquet's roundness) and their ratios, ImageJ's Round
/// is the square root of Circ.; the sections are 2 % smaller in area.
fn shape_rows(s: &serde_json::Value) -> Vec<serde_json::Value> {
    let f = |k: &str| s.get(k).and_then(|v| v.as_f64());
    let mut rows = Vec::new();
    for outline in Outline::ALL.map(Outline::name) {
        let scale = if outline.starts_with("section") {
            0.98
        } else {
            1.0
        };
        let mut r = json!({"run_id": s["run_id"], "state": s["state"], "x_over_x0": s["x_over_x0"],
            "x_over_x0_target": s["x_over_x0_target"], "cell": s["cell"], "outline": outline});
        let mut put = |k: &str, v: Option<f64>| {
            if let Some(v) = v {
                r[k] = json!(v);
            }
        };
        put("area_m2", f("area_m2").map(|a| a * scale));
        put("perimeter_m", f("perimeter_m"));
        put(
            "equivalent_diameter_m",
            f("diameter_m").map(|d| d * scale.sqrt()),
        );
        put("circularity", f("roundness"));
        put("roundness", f("roundness").map(f64::sqrt));
        put("area_ratio", f("area_ratio"));
        put("equivalent_diameter_ratio", f("diameter_ratio"));
        put("circularity_ratio", f("roundness_ratio"));
        // P = sqrt(4 pi A / Circ.)
        put(
            "perimeter_ratio",
            f("area_ratio")
                .zip(f("roundness_ratio"))
                .map(|(a, r)| (a / r).sqrt()),
        );
        put("roundness_ratio", f("roundness_ratio").map(f64::sqrt));
        rows.push(r);
    }
    rows
}

/// The ablation: per variant a shrinkage rate, per seed a small offset; the variants without WC
/// under `fluid-tension = allow` end at X/X0 = 0.3, and no-wb's seed 3 at 0.3 (so 0.2 has two
/// seeds), as the recorded runs did.
pub fn ablation(runs: &Path) -> Experiment {
    let exp = manifest("ablation");
    cellsph::runner::plan::write_plan(&exp, runs).unwrap();
    let dir = runs.join(&exp.name);
    for run in &exp.runs {
        let seed: f64 = value(run, "wc-seed").parse().unwrap();
        let clamp = value(run, "fluid-tension") == "clamp";
        let ablation = run.ablation.as_deref().unwrap_or("");
        let (rate, round) = match (ablation, clamp) {
            ("full", _) => (0.70, 0.20),
            ("no-wb", _) => (0.62, 0.28),
            ("no-wc", false) => (0.35, 0.05),
            ("no-wc-no-wb", false) => (0.25, 0.07),
            ("no-wc", true) => (0.12, 0.10),
            _ => (0.05, 0.12),
        };
        let driest = match (ablation, clamp) {
            ("no-wc" | "no-wc-no-wb", false) => 0.3,
            ("no-wb", _) if seed == 3.0 => 0.3,
            ("no-wb", _) => 0.2,
            _ => 0.1,
        };
        let states = XS
            .iter()
            .enumerate()
            .filter(|(_, x)| **x > driest - 1e-9)
            .map(|(k, &x)| {
                let d = 1.0 - x;
                let area_ratio = 1.0 - rate * d + 0.015 * (seed - 2.0) * d * (1.0 + seed);
                let roundness_ratio = 1.0 - round * d * d - 0.01 * (seed - 1.5) * d;
                let area = 2.0e-8 * area_ratio;
                let roundness = 0.8 * roundness_ratio;
                let perimeter = (4.0 * std::f64::consts::PI * area / roundness).sqrt();
                json!({"run_id": run.id, "state": k as u64, "x_over_x0": x, "x_over_x0_target": x,
                    "cell": 0u64, "area_m2": area, "perimeter_m": perimeter,
                    "diameter_m": (4.0 * area / std::f64::consts::PI).sqrt(), "roundness": roundness,
                    "area_ratio": area_ratio, "diameter_ratio": area_ratio.sqrt(),
                    "roundness_ratio": roundness_ratio})
            })
            .collect();
        let wall = 60.0 + 40.0 * seed + 100.0 * rate;
        let mce = if driest > 0.1 { -1.0 } else { 5.0 + rate };
        write_run(&dir, &run.id, &run.label, states, (wall, mce));
    }
    exp
}

/// The resolution sweep: MCE falling and wall time rising with n-wall, in each of the four modes
/// (smoothing-length scaling x kernel gradient), one run without an MCE; inflation only, so a
/// fresh state per run.
pub fn resolution(runs: &Path) -> Experiment {
    let exp = manifest("resolution");
    cellsph::runner::plan::write_plan(&exp, runs).unwrap();
    let dir = runs.join(&exp.name);
    for run in &exp.runs {
        let n: f64 = value(run, "n-wall").parse().unwrap();
        let mode = match (
            value(run, "smoothing-length-scaling"),
            value(run, "kernel-gradient"),
        ) {
            ("fixed", "standard") => 0.0,
            ("fixed", _) => 1.0,
            (_, "standard") => 2.0,
            _ => 3.0,
        };
        let states = vec![json!({"run_id": run.id, "state": 0u64, "x_over_x0": 1.0,
            "x_over_x0_target": 1.0, "cell": 0u64, "area_m2": 2.0e-8, "area_ratio": 1.0})];
        // one done run without an MCE: its group has no mean to plot
        let mce = if n == 1451.0 && mode == 3.0 {
            f64::NAN
        } else {
            12000.0 / n + 1.5 * mode - 4.0
        };
        write_run(
            &dir,
            &run.id,
            &run.label,
            states,
            (n * n * 1e-4 * (1.0 + 0.1 * mode), mce),
        );
    }
    exp
}

/// `data/` with the real files and a made-up source stating the shape ratios at four X/X0 (the
/// real data state none, so the charts would show no experimental points).
pub fn data(dir: &Path) -> PathBuf {
    let real = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let data = dir.join("data");
    std::fs::create_dir_all(data.join("experimental")).unwrap();
    std::fs::create_dir_all(data.join("paper")).unwrap();
    std::fs::create_dir_all(data.join("qualitative")).unwrap();
    for f in [
        "experimental/apple_cell_morphology.csv",
        "paper/published_model_results.csv",
        "qualitative/apple_trends.csv",
    ] {
        std::fs::copy(real.join(f), data.join(f)).unwrap();
    }
    let mut csv = String::from("material,source,x_over_x0,metric,value,unit,value_type,note\n");
    for (src, k) in [("hand_a", 0.0f64), ("hand_b", 0.05)] {
        for x in [0.8f64, 0.6, 0.4, 0.2] {
            let d = 1.0 - x;
            csv.push_str(&format!(
                "apple,{src},{x},A/A0,{:.3},-,stated,\napple,{src},{x},D/D0,{:.3},-,stated,\napple,{src},{x},R/R0,{:.3},-,stated,\n",
                1.0 - (0.6 + k) * d,
                (1.0 - (0.6 + k) * d).sqrt(),
                1.0 - (0.15 + k) * d * d
            ));
        }
    }
    std::fs::write(data.join("experimental/hand.csv"), csv).unwrap();
    data
}

/// Renders the reports of `exps` (each alone, then all together) into `reports`; returns every
/// file written, by its path below `reports`, with its bytes.
pub fn render(
    exps: &[Experiment],
    runs: &Path,
    data: &Path,
    reports: &Path,
) -> BTreeMap<String, Vec<u8>> {
    let inputs = cellsph::report::ReportInputs {
        runs_dir: runs,
        reports_dir: reports,
        data_dir: data,
    };
    let mut files = Vec::new();
    for exp in exps {
        files.extend(cellsph::report::write(exp, &inputs).unwrap());
    }
    files.extend(cellsph::report::write_all(exps, &inputs).unwrap());
    files
        .into_iter()
        .map(|f| {
            let rel = f
                .strip_prefix(reports)
                .unwrap()
                .to_string_lossy()
                .to_string();
            (rel, std::fs::read(&f).unwrap())
        })
        .collect()
}

/// The fixture's reports, rendered once.
pub fn fixture_reports(tmp: &Path) -> BTreeMap<String, Vec<u8>> {
    let runs = tmp.join("runs");
    let exps = [ablation(&runs), resolution(&runs)];
    render(&exps, &runs, &data(tmp), &tmp.join("reports"))
}

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/report_plots")
        .join(format!("{}.README.md", name.replace('/', "_")))
}

#[test]
fn report_tables_match_the_golden_files_and_the_bytes_repeat() {
    let tmp = tempfile::tempdir().unwrap();
    let a = fixture_reports(tmp.path());
    let again = tempfile::tempdir().unwrap();
    let b = fixture_reports(again.path());
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (name, bytes) in &a {
        assert!(b[name] == *bytes, "{name} differs between two renderings");
    }
    if let Some(out) = std::env::var_os("CELLSPH_REPORT_PLOTS_OUT") {
        for (name, bytes) in &a {
            let p = Path::new(&out).join(name);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, bytes).unwrap();
        }
    }
    let bless = std::env::var_os("CELLSPH_BLESS").is_some();
    let readmes: Vec<&String> = a.keys().filter(|n| n.ends_with("README.md")).collect();
    assert_eq!(readmes.len(), 3, "{readmes:?}");
    for name in readmes {
        let path = golden(name.trim_end_matches("/README.md"));
        if bless {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &a[name]).unwrap();
        }
        let want = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (CELLSPH_BLESS=1 writes it)", path.display()));
        let got = String::from_utf8(a[name].clone()).unwrap();
        assert!(
            got == want,
            "{name} differs from {}: the tables must not change",
            path.display()
        );
    }
}

/// The labels of an SVG's legend with their x, and the SVG's width.
fn legend(svg: &str) -> (Vec<(f64, String)>, f64) {
    let attr = |tag: &str, name: &str| -> f64 {
        let k = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        tag[k..k + tag[k..].find('"').unwrap()].parse().unwrap()
    };
    let width = attr(svg.lines().next().unwrap(), "width");
    let start = svg.find("<g class=\"legend\">").expect("a legend");
    let labels = svg[start..]
        .lines()
        .filter(|l| l.starts_with("<text"))
        .map(|l| {
            let text = &l[l.find('>').unwrap() + 1..l.rfind("</text>").unwrap()];
            (attr(l, "x"), text.replace("&amp;", "&"))
        })
        .collect();
    (labels, width)
}

#[test]
fn the_fixture_charts_pool_seeds_and_show_every_legend_entry_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let files = fixture_reports(tmp.path());
    let svgs: Vec<(&String, String)> = files
        .iter()
        .filter(|(n, _)| n.ends_with(".svg"))
        .map(|(n, b)| (n, String::from_utf8(b.clone()).unwrap()))
        .collect();
    assert_eq!(
        svgs.len(),
        17,
        "{:?}",
        svgs.iter().map(|(n, _)| n).collect::<Vec<_>>()
    );
    for (name, svg) in &svgs {
        let (labels, width) = legend(svg);
        assert!(!labels.is_empty(), "{name}");
        for (x, text) in &labels {
            let end = x + cellsph::report::svg::text_width(text, cellsph::report::svg::FONT_SIZE);
            assert!(end <= width, "{name}: {text:?} ends at {end} > {width}");
        }
        // no two lines of a chart alike
        let mut styles: Vec<String> = svg
            .lines()
            .filter(|l| l.starts_with("<polyline"))
            .map(|l| l[..l.find(" points=").unwrap()].to_string())
            .collect();
        let n = styles.len();
        styles.sort();
        styles.dedup();
        assert_eq!(styles.len(), n, "{name}: two lines drawn alike");
    }
    for measure in [
        "a_a0_area_projection",
        "d_d0_equivalent_section",
        "r_r0_circularity_projection",
        "r_r0_imagej_round_section",
    ] {
        let name = format!("ablation/{measure}_vs_dryness.svg");
        let svg = String::from_utf8(files[&name].clone()).unwrap();
        // 8 variants x 3 seeds: one line and one band per variant
        assert_eq!(svg.matches("<polyline").count(), 8, "{name}");
        assert_eq!(svg.matches("<polygon class=\"band\"").count(), 8, "{name}");
        let (labels, _) = legend(&svg);
        assert_eq!(
            labels.len(),
            10,
            "{name}: 8 variants, 2 sources: {labels:?}"
        );
        assert!(
            labels.iter().all(|(_, l)| !l.contains("wc-seed")),
            "{labels:?}"
        );
        assert!(labels.iter().any(|(_, l)| l == "hand_b"));
    }
}
