//! The polars stage on small fixtures whose answers are known by hand: an RMSE, a join on X/X0,
//! the two X/X0 regimes, a Pareto front, and SQL over plan and states.

use crate::common::{push_partial, record_fixture};
use cellsph::analysis::Outputs;
use cellsph::analysis::reference::RefPoint;
use cellsph::analysis::tables::{self, Comparison};
use cellsph::record::schemas::STATES;
use cellsph::record::table::Table;
use serde_json::json;
use std::path::Path;

#[test]
fn rmse_and_pareto_front_by_hand() {
    assert!((tables::rmse(&[3.0, 4.0]).unwrap() - 12.5f64.sqrt()).abs() < 1e-12);
    assert_eq!(tables::rmse(&[]), None);
    // (error, cost): (3,3) is beaten by (2,2); (1,6) by (1,5)
    let front = tables::pareto_front(&[(1.0, 5.0), (2.0, 2.0), (3.0, 1.0), (3.0, 3.0), (1.0, 6.0)]);
    assert_eq!(front, vec![true, true, true, false, false]);
    assert_eq!(tables::regime(0.3), "X/X0 >= 0.3");
    assert_eq!(tables::regime(0.29), "X/X0 < 0.3");
}

/// An experiment folder with two runs: A dried to X/X0 = 0.2, B only fresh.
fn fixture(dir: &Path) {
    let exp = dir.join("fx");
    let mut plan = Table::new(cellsph::record::schemas::PLAN);
    for (id, label) in [("aaaaaaaaaaaaaaaa", "A"), ("bbbbbbbbbbbbbbbb", "B")] {
        push_partial(
            &mut plan,
            json!({"run_id": id, "label": label, "scene": "single", "protocol": "inflation", "material": "apple", "varying": label}),
        );
    }
    plan.write_parquet(&exp.join("plan.parquet"), &[]).unwrap();
    let state = |id: &str, s: u64, x: f64, area: f64, ratio: f64| json!({"run_id": id, "state": s, "x_over_x0": x, "x_over_x0_target": x, "cell": 0u64, "area_m2": area, "area_ratio": ratio});
    let runs = [
        (
            "aaaaaaaaaaaaaaaa",
            vec![
                state("aaaaaaaaaaaaaaaa", 0, 1.0, 2.0e-8, 1.0),
                state("aaaaaaaaaaaaaaaa", 1, 0.5, 1.4e-8, 0.7),
                state("aaaaaaaaaaaaaaaa", 2, 0.2, 1.0e-8, 0.5),
            ],
            2.0,
            10.0,
        ),
        (
            "bbbbbbbbbbbbbbbb",
            vec![state("bbbbbbbbbbbbbbbb", 0, 1.0, 2.1e-8, 1.0)],
            1.0,
            20.0,
        ),
    ];
    for (id, states, mce, wall) in runs {
        let d = exp.join(format!("run_id={id}"));
        let mut t = Table::new(STATES);
        for s in states {
            push_partial(&mut t, s);
        }
        t.write_parquet(&d.join("states.parquet"), &[]).unwrap();
        let label = if id.starts_with('a') { "A" } else { "B" };
        let rec = record_fixture(id, label, wall, mce);
        std::fs::write(d.join("run.json"), serde_json::to_string(&rec).unwrap()).unwrap();
    }
}

#[test]
fn model_versus_experiment_joins_on_x_and_splits_the_regimes() {
    let tmp = tempfile::tempdir().unwrap();
    fixture(tmp.path());
    let out = Outputs::open(&tmp.path().join("fx")).unwrap();
    let states = tables::state_rows(&out).unwrap();
    assert_eq!(states.len(), 4);
    let p = |x: Option<f64>, metric: &str, value: f64| RefPoint {
        material: "apple".into(),
        source: "hand".into(),
        x_over_x0: x,
        metric: metric.into(),
        value,
        unit: "-".into(),
    };
    let refs = vec![
        p(Some(1.0), "area", 20000.0), // A: 20000 um^2 exactly; B: 21000 (+1000)
        p(Some(0.5), "A/A0", 0.6),     // A: 0.7 (+0.1)
        p(Some(0.2), "A/A0", 0.3),     // A: 0.5 (+0.2)
        p(None, "A/A0", 0.4), // end of drying: A's state at 0.2, the driest, 0.5 (+0.1); B never dried
        p(Some(0.7), "A/A0", 0.9), // no state at 0.7: no comparison
        RefPoint {
            material: "potato".into(),
            ..p(Some(1.0), "area", 1.0)
        },
    ];
    let cmp = tables::compare(&states, &refs, "apple");
    let a_ratio: Vec<&Comparison> = cmp
        .iter()
        .filter(|c| c.run_id.starts_with('a') && c.metric == "A/A0")
        .collect();
    assert_eq!(a_ratio.len(), 3);
    assert!(
        a_ratio
            .iter()
            .any(|c| !c.x_stated && (c.x_over_x0 - 0.2).abs() < 1e-12)
    );
    assert_eq!(
        cmp.iter().filter(|c| c.run_id.starts_with('b')).count(),
        1,
        "a fresh-only run is not compared with an end-of-drying point"
    );
    let t = tables::error_summary(&cmp);
    let row = |run: &str, metric: &str, scope: &str| {
        t.rows
            .iter()
            .find(|r| r[0] == run && r[1] == metric && r[2] == scope)
            .cloned()
            .unwrap_or_else(|| panic!("{run} {metric} {scope}: {:#?}", t.rows))
    };
    // A, A/A0, all: errors 0.1, 0.2, 0.1 -> mean 0.1333, RMSE sqrt(0.02) = 0.1414, max 0.2
    let all = row("aaaaaaaa", "A/A0", "all");
    assert_eq!(
        (
            all[3].as_str(),
            all[4].as_str(),
            all[5].as_str(),
            all[6].as_str()
        ),
        ("3", "0.1333", "0.1414", "0.2000")
    );
    assert!(all[7].contains("1 at the driest state"));
    // X/X0 >= 0.3: only 0.5 -> 0.1; X/X0 < 0.3: 0.2 and 0.1 -> RMSE sqrt(0.025) = 0.1581
    assert_eq!(row("aaaaaaaa", "A/A0", "X/X0 >= 0.3")[5], "0.1000");
    assert_eq!(row("aaaaaaaa", "A/A0", "X/X0 < 0.3")[5], "0.1581");
    assert_eq!(row("bbbbbbbb", "area", "all")[5], "1000");
    assert_eq!(row("aaaaaaaa", "area", "all")[5], "0");
}

#[test]
fn cost_table_marks_the_pareto_front_and_sql_joins_plan_and_states() {
    let tmp = tempfile::tempdir().unwrap();
    fixture(tmp.path());
    let out = Outputs::open(&tmp.path().join("fx")).unwrap();
    let t = tables::cost(&out).unwrap();
    // A: |MCE| 2, 10 s; B: |MCE| 1, 20 s: neither beats the other on both
    assert!(t.rows.iter().all(|r| r[8] == "yes"), "{:#?}", t.rows);
    let df = out
        .query("SELECT p.label, s.x_over_x0, s.area_ratio FROM plan p JOIN states s ON p.run_id = s.run_id WHERE s.x_over_x0 < 0.6 ORDER BY s.x_over_x0")
        .unwrap();
    assert_eq!(df.height(), 2);
    let labels = cellsph::analysis::strs(&df, "label").unwrap();
    assert_eq!(labels, vec![Some("A".to_string()), Some("A".to_string())]);
    let ratio = cellsph::analysis::f64s(&df, "area_ratio").unwrap();
    assert_eq!(ratio, vec![Some(0.5), Some(0.7)]);
    let runs = out
        .query("SELECT run_id, mce_percent FROM runs ORDER BY mce_percent")
        .unwrap();
    assert_eq!(
        cellsph::analysis::f64s(&runs, "mce_percent").unwrap(),
        vec![Some(1.0), Some(2.0)]
    );
}

#[test]
fn report_of_a_dried_run_plots_shape_against_dryness_with_the_experiment() {
    let tmp = tempfile::tempdir().unwrap();
    fixture(tmp.path());
    let data = tmp.path().join("data");
    std::fs::create_dir_all(data.join("experimental")).unwrap();
    std::fs::write(
        data.join("experimental/hand.csv"),
        "material,source,x_over_x0,metric,value,unit,value_type,note\napple,hand,0.5,A/A0,0.6,-,stated,\"a, quoted note\"\napple,hand,0.2,A/A0,0.3,-,stated,\n",
    )
    .unwrap();
    let exp = cellsph::manifest::load_str(Path::new("fx.toml"), "name = \"fx\"\n").unwrap();
    let inputs = cellsph::report::ReportInputs {
        runs_dir: tmp.path(),
        reports_dir: &tmp.path().join("reports"),
        data_dir: &data,
    };
    let files = cellsph::report::write(&exp, &inputs).unwrap();
    let area = files
        .iter()
        .find(|f| f.ends_with("area_vs_dryness.svg"))
        .expect("area chart");
    let svg = std::fs::read_to_string(area).unwrap();
    // run A: 3 states, run B: 1, the experiment: 2 points
    assert_eq!(svg.matches("<circle").count(), 6, "{svg}");
    assert!(svg.contains(">hand<"));
    let readme = std::fs::read_to_string(&files[0]).unwrap();
    assert!(
        readme.contains("| aaaaaaaa | A/A0 | X/X0 < 0.3 | 1 | 0.2000 |"),
        "{readme}"
    );
}

#[test]
fn a_run_folder_outside_the_current_plan_is_not_in_the_tables() {
    // a folder left by an older version of the manifest (another id) must not reach the reports
    let tmp = tempfile::tempdir().unwrap();
    fixture(tmp.path());
    let stale = tmp.path().join("fx/run_id=cccccccccccccccc");
    let mut t = Table::new(STATES);
    push_partial(
        &mut t,
        json!({"run_id": "cccccccccccccccc", "state": 0u64, "x_over_x0": 1.0, "x_over_x0_target": 1.0, "cell": 0u64, "area_m2": 9.0e-8, "area_ratio": 1.0}),
    );
    t.write_parquet(&stale.join("states.parquet"), &[]).unwrap();
    let rec = record_fixture("cccccccccccccccc", "old", 1.0, 50.0);
    std::fs::write(stale.join("run.json"), serde_json::to_string(&rec).unwrap()).unwrap();
    let out = Outputs::open(&tmp.path().join("fx")).unwrap();
    let ids = out
        .query("SELECT DISTINCT run_id FROM states ORDER BY run_id")
        .unwrap();
    assert_eq!(ids.height(), 2, "{ids}");
    let runs = out.query("SELECT run_id FROM runs").unwrap();
    assert_eq!(runs.height(), 2, "{runs}");
}

#[test]
fn shape_table_pools_the_seeds_of_a_variant_and_an_early_end_is_not_the_end_of_drying() {
    let row = |run: &str, state: u64, x: f64, ratio: f64| tables::StateRow {
        run_id: run.into(),
        state,
        x_over_x0: x,
        metrics: vec![("A/A0", ratio)],
    };
    // full: seed 1 dried to 0.2, seed 2 ended (unstable) after 0.5; no-wc: one seed to 0.2
    let states = vec![
        row("f1", 0, 1.0, 1.0),
        row("f1", 1, 0.5, 0.6),
        row("f1", 2, 0.2, 0.5),
        row("f2", 0, 1.0, 1.0),
        row("f2", 1, 0.5, 0.7),
        row("w1", 0, 1.0, 1.0),
        row("w1", 1, 0.5, 0.95),
        row("w1", 2, 0.2, 0.94),
        row("i1", 0, 1.0, 1.0),
    ];
    let labels: Vec<(String, String)> = [
        ("f1", "wc-seed=1 ablation=full"),
        ("f2", "wc-seed=2 ablation=full"),
        ("w1", "wc-seed=1 ablation=no-wc"),
        ("i1", "case=inflation-only"),
    ]
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .to_vec();
    assert_eq!(
        tables::variant_of("wc-seed=2 ablation=full"),
        "ablation=full"
    );
    assert_eq!(tables::variant_of("seed=3"), "all runs");
    let end = RefPoint {
        material: "apple".into(),
        source: "hand".into(),
        x_over_x0: None,
        metric: "A/A0".into(),
        value: 0.4,
        unit: "-".into(),
    };
    let t = &tables::shape_by_dryness(&states, &labels, std::slice::from_ref(&end), "apple")[0];
    assert_eq!(t.title, "A/A0 against X/X0");
    assert_eq!(
        t.header,
        ["X/X0", "ablation=full", "ablation=no-wc", "experiment"]
    );
    assert_eq!(
        t.rows[1],
        ["0.5000", "0.6500 (0.6000-0.7000, 2)", "0.9500", ""]
    );
    assert_eq!(
        t.rows[2],
        ["0.2000", "0.5000", "0.9400", "0.4 (hand, end of drying)"]
    );
    // the inflation-only case has no column; the end-of-drying point meets the driest state (0.2)
    // of f1 and w1, not f2's last (0.5), nor i1's fresh state
    let cmp = tables::compare(&states, &[end], "apple");
    let mut runs: Vec<&str> = cmp.iter().map(|c| c.run_id.as_str()).collect();
    runs.sort();
    assert_eq!(runs, ["f1", "w1"]);
    assert!(cmp.iter().all(|c| (c.x_over_x0 - 0.2).abs() < 1e-12));
}

#[test]
fn a_run_is_named_by_the_current_plan_not_by_its_record() {
    // a manifest that gained an axis at its default keeps the run's id but renames it
    let tmp = tempfile::tempdir().unwrap();
    fixture(tmp.path());
    let rec = tmp.path().join("fx/run_id=aaaaaaaaaaaaaaaa/run.json");
    let text = std::fs::read_to_string(&rec).unwrap();
    std::fs::write(
        &rec,
        text.replace("\"label\":\"A\"", "\"label\":\"old name\""),
    )
    .unwrap();
    assert!(std::fs::read_to_string(&rec).unwrap().contains("old name"));
    let out = Outputs::open(&tmp.path().join("fx")).unwrap();
    let runs = out.query("SELECT label FROM runs ORDER BY run_id").unwrap();
    assert_eq!(
        cellsph::analysis::strs(&runs, "label").unwrap(),
        vec![Some("A".to_string()), Some("B".to_string())]
    );
}
