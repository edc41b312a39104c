//! The polars stage on small fixtures whose answers are known by hand: an RMSE, a join on X/X0,
//! the two X/X0 regimes, a Pareto front, and SQL over plan and states.

use crate::common::{push_partial, record_fixture};
use cellsph::analysis::Outputs;
use cellsph::analysis::definitions::{self, Measure, OutlineKind};
use cellsph::analysis::reference::RefPoint;
use cellsph::analysis::tables;
use cellsph::analysis::versus::{self, Comparison};
use cellsph::model::measure::morphometry::Outline;
use cellsph::record::schemas::{SHAPES, STATES};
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
        for s in states.clone() {
            push_partial(&mut t, s);
        }
        t.write_parquet(&d.join("states.parquet"), &[]).unwrap();
        // the same descriptors on every outline, so each kind's mean over its axes is them
        let mut shapes = Table::new(SHAPES);
        for s in &states {
            for outline in Outline::ALL.map(Outline::name) {
                let mut row = s.clone();
                let keep = [
                    "run_id",
                    "state",
                    "x_over_x0",
                    "x_over_x0_target",
                    "cell",
                    "area_m2",
                    "area_ratio",
                ];
                row.as_object_mut()
                    .unwrap()
                    .retain(|k, _| keep.contains(&k.as_str()));
                row["outline"] = json!(outline);
                push_partial(&mut shapes, row);
            }
        }
        shapes
            .write_parquet(&d.join("shapes.parquet"), &[])
            .unwrap();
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
    let states = versus::state_rows(&out).unwrap();
    assert_eq!(states.len(), 4);
    // outline unknown: compared on projections and on sections
    let p = |x: Option<f64>, metric: &str, value: f64| RefPoint {
        material: "apple".into(),
        source: "hand".into(),
        x_over_x0: x,
        metric: metric.into(),
        definition: None,
        outline: None,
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
    let cmp = versus::compare(&states, &refs, "apple");
    let a_ratio: Vec<&Comparison> = cmp
        .iter()
        .filter(|c| {
            c.run_id.starts_with('a')
                && c.measure.metric == "A/A0"
                && c.measure.outline == OutlineKind::Section
        })
        .collect();
    assert_eq!(a_ratio.len(), 3);
    assert_eq!(
        cmp.iter().filter(|c| c.run_id.starts_with('a')).count(),
        8,
        "A's 4 points, each on projections and on sections"
    );
    assert!(
        a_ratio
            .iter()
            .any(|c| !c.x_stated && (c.x_over_x0 - 0.2).abs() < 1e-12)
    );
    assert_eq!(
        cmp.iter().filter(|c| c.run_id.starts_with('b')).count(),
        2,
        "a fresh-only run is not compared with an end-of-drying point (its area on both outlines)"
    );
    let labels = tables::plan_labels(&out).unwrap();
    let t = versus::error_summary(&cmp, &labels);
    let row = |variant: &str, metric: &str, outline: &str| {
        t.rows
            .iter()
            .find(|r| r[0] == variant && r[1] == metric && r[3] == outline)
            .cloned()
            .unwrap_or_else(|| panic!("{variant} {metric} {outline}: {:#?}", t.rows))
    };
    // A, A/A0: errors 0.1, 0.2, 0.1 -> mean 0.1333, RMSE sqrt(0.02) = 0.1414, max 0.2; X/X0 >=
    // 0.3: only 0.5 -> 0.1; X/X0 < 0.3: 0.2 and 0.1 -> RMSE sqrt(0.025) = 0.1581
    let all = row("A", "A/A0", "section");
    assert_eq!(
        all[4..11].to_vec(),
        ["1", "3", "0.1333", "0.1414", "0.2000", "0.1000", "0.1581"]
    );
    assert!(all[11].contains("1 at the driest state"));
    assert_eq!(row("A", "A/A0", "projection")[4..11], all[4..11]);
    assert_eq!(row("B", "area", "section")[6], "1000");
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
        .find(|f| f.ends_with("a_a0_area_projection_vs_dryness.svg"))
        .expect("area chart");
    let svg = std::fs::read_to_string(area).unwrap();
    // run A: 3 states, run B: 1, the experiment: 2 points
    assert_eq!(svg.matches("<circle").count(), 6, "{svg}");
    assert!(svg.contains(">hand<"));
    let readme = std::fs::read_to_string(&files[0]).unwrap();
    // a CSV without definition and outline columns does not say: both outlines are compared
    for outline in ["projection", "section"] {
        assert!(
            readme.contains(&format!(
                "| A | A/A0 | area | {outline} | 1 | 2 | 0.1500 | 0.1581 | 0.2000 | 0.1000 | 0.2000 |  |"
            )),
            "{readme}"
        );
        assert!(
            readme.contains(&format!(
                "| A/A0 | hand | 0.2000 | area (candidate) | {outline} (candidate) | A/A0 | 0.3 | 0.5000 |  |"
            )),
            "{readme}"
        );
    }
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
    let m = Measure {
        metric: "A/A0",
        definition: definitions::candidates("A/A0").unwrap()[0],
        outline: OutlineKind::Projection,
    };
    let row = |run: &str, state: u64, x: f64, ratio: f64| versus::StateRow {
        run_id: run.into(),
        state,
        x_over_x0: x,
        metrics: vec![(m, ratio)],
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
        definition: None,
        outline: Some(OutlineKind::Projection),
        value: 0.4,
        unit: "-".into(),
    };
    let tables = versus::shape_by_dryness(&states, &labels, std::slice::from_ref(&end), "apple");
    let (_, t) = tables.iter().find(|(k, _)| *k == m).unwrap();
    assert_eq!(t.title, "A/A0 (area, projection) against X/X0");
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
        [
            "0.2000",
            "0.5000",
            "0.9400",
            "0.4 (hand; end of drying; definition not stated)"
        ]
    );
    // the point said projection: the section table has no measured value and no experiment
    let sections = tables
        .iter()
        .find(|(k, _)| k.metric == "A/A0" && k.outline == OutlineKind::Section)
        .unwrap();
    assert!(sections.1.rows.iter().all(|r| r.last().unwrap().is_empty()));
    // the inflation-only case has no column; the end-of-drying point meets the driest state (0.2)
    // of f1 and w1, not f2's last (0.5), nor i1's fresh state
    let cmp = versus::compare(&states, &[end], "apple");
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

#[test]
fn an_experimental_csv_says_what_each_metric_measured_and_a_name_it_cannot_mean_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("e.csv");
    let head = "material,source,x_over_x0,metric,definition,outline,value,unit,value_type,note\n";
    std::fs::write(
        &csv,
        format!("{head}apple,s,,R/R0,imagej_round,section,1.05,-,stated,\napple,s,1.0,roundness,unknown,,0.76,-,stated,\n"),
    )
    .unwrap();
    let refs = cellsph::analysis::reference::experimental(&csv).unwrap();
    assert_eq!(refs[0].definition.map(|d| d.name), Some("imagej_round"));
    assert_eq!(refs[0].outline, Some(OutlineKind::Section));
    assert_eq!(refs[0].definitions().len(), 1);
    assert_eq!((refs[1].definition, refs[1].outline), (None, None));
    assert_eq!(
        refs[1]
            .definitions()
            .iter()
            .map(|d| d.name)
            .collect::<Vec<_>>(),
        ["imagej_round", "circularity"]
    );
    assert_eq!(refs[1].outlines().len(), 2);
    for (row, needle) in [
        (
            "apple,s,,R/R0,roundish,section,1.05,-,stated,",
            "row 2: `definition` is `roundish`; `R/R0` is one of: imagej_round, circularity, unknown",
        ),
        (
            "apple,s,,R/R0,circularity,slice,1.05,-,stated,",
            "row 2: `outline` is `slice`, not projection, section or unknown",
        ),
        (
            "apple,s,,volume,unknown,unknown,1,-,stated,",
            "row 2: `metric` is `volume`, not a metric the model computes",
        ),
    ] {
        std::fs::write(&csv, format!("{head}{row}\n")).unwrap();
        let err = cellsph::analysis::reference::experimental(&csv).unwrap_err();
        assert!(err.contains(needle), "{err}");
        assert!(err.contains("e.csv"), "{err}");
    }
}

/// The committed fresh means of Karunasena 2014 against each other (the question: which
/// definitions do they fit?). The figures are the data's, computed here; the tolerances are the
/// ones docs/model.md 3.1.1 states for means over many cells: within 2 % agrees, beyond 5 % not.
#[test]
fn the_committed_fresh_means_fit_imagej_elongation_and_compactness_and_an_equivalent_diameter() {
    let csv =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data/experimental/apple_cell_morphology.csv");
    let refs = cellsph::analysis::reference::experimental(&csv).unwrap();
    let get = |m: &str| {
        refs.iter()
            .find(|p| p.source == "karunasena2014_dt" && p.metric == m && p.x_over_x0 == Some(1.0))
            .map(|p| p.value)
    };
    let rows = definitions::fresh_consistency(get);
    let mismatch = |a: &str| {
        rows.iter()
            .find(|r| r.assumption.starts_with(a))
            .unwrap_or_else(|| panic!("{a}: {rows:#?}"))
            .mismatch()
    };
    // "Feret diameter" 160 um is sqrt(4A/pi) of 20000 um^2 (159.6), not an ellipse's Major (192)
    assert!(mismatch("equivalent").abs() < 0.02, "{rows:#?}");
    assert!(mismatch("feret_max") > 0.05, "{rows:#?}");
    // elongation 1.45 as AR and compactness 0.84 as sqrt(4A/pi)/Major agree (1/sqrt 1.45 = 0.830)
    assert!(mismatch("sqrt(4A/pi)/Major").abs() < 0.02, "{rows:#?}");
    // roundness 0.76 fits none: Circ. of the means 0.70, Round as 1/AR 0.69, as compactness^2 0.71
    for a in [
        "circularity",
        "imagej_round: 1/AR",
        "imagej_round: compactness",
    ] {
        assert!(mismatch(a) < -0.05, "{a}: {rows:#?}");
    }
}
