//! The charts `harness report` draws, from made-up states and groups: seeds pooled into one line
//! and one band per variant, and plotted numbers that are the numbers, not their table text.

use super::*;
use crate::analysis::definitions::{self, Measure, OutlineKind};
use crate::analysis::reference::RefPoint;
use crate::analysis::tables::MceGroup;
use crate::analysis::versus::StateRow;

const XS: [f64; 5] = [1.0, 0.8, 0.6, 0.4, 0.2];

/// A/A0 of the section outlines.
fn area_ratio() -> Measure {
    Measure {
        metric: "A/A0",
        definition: definitions::candidates("A/A0").unwrap()[0],
        outline: OutlineKind::Section,
    }
}

/// The value of variant `v`, seed `s` at `x` (seed 3 of variant 1 ends before 0.2).
fn value(v: usize, s: usize, x: f64) -> f64 {
    1.0 - (0.1 + 0.1 * v as f64) * (1.0 - x) + 0.0123 * (s as f64 - 2.0) * (1.0 - x) * s as f64
}

/// 6 variants x 3 seeds, and with `single` a 7th variant of one run (seed 1), labels as the
/// planner writes them.
fn ablation(single: bool) -> (Vec<StateRow>, Vec<(String, String)>) {
    let (mut states, mut labels) = (Vec::new(), Vec::new());
    for s in 1..=3 {
        for v in 0..7 {
            if v == 6 && (s > 1 || !single) {
                continue;
            }
            let id = format!("run-v{v}-s{s}");
            labels.push((id.clone(), format!("wc-seed={s} ablation=variant-{v}")));
            for (k, &x) in XS.iter().enumerate() {
                if v == 1 && s == 3 && x < 0.3 {
                    continue;
                }
                states.push(StateRow {
                    run_id: id.clone(),
                    state: k as u64,
                    x_over_x0: x,
                    metrics: vec![(area_ratio(), value(v, s, x))],
                });
            }
        }
    }
    // the tables read states sorted by run id
    states.sort_by(|a, b| (&a.run_id, a.state).cmp(&(&b.run_id, b.state)));
    (states, labels)
}

fn experiment() -> Vec<RefPoint> {
    [(0.8, 0.9), (0.4, 0.7)]
        .map(|(x, value)| RefPoint {
            material: "apple".into(),
            source: "hand".into(),
            x_over_x0: Some(x),
            metric: "A/A0".into(),
            definition: None,
            outline: None,
            value,
            unit: "-".into(),
        })
        .to_vec()
}

#[test]
fn six_variants_of_three_seeds_are_six_lines_through_the_mean_in_min_max_bands() {
    let (states, labels) = ablation(false);
    assert_eq!(labels.len(), 18);
    let chart = shape_chart(&states, &labels, &experiment(), "apple", &area_ratio());
    check_pooled(&chart, 6);
    let svg = chart.render();
    assert_eq!(svg.matches("<polyline").count(), 6);
    assert_eq!(svg.matches("<polygon class=\"band\"").count(), 6);
    assert_eq!(chart.render(), svg, "the same bytes twice");
    // a variant of one run beside them is a plain line
    let (states, labels) = ablation(true);
    let chart = shape_chart(&states, &labels, &experiment(), "apple", &area_ratio());
    check_pooled(&chart, 7);
    let svg = chart.render();
    assert_eq!(svg.matches("<polyline").count(), 7);
    assert_eq!(svg.matches("<polygon class=\"band\"").count(), 6);
}

/// `n` lines, one per variant, through the mean of its seeds at each X/X0, each in a band from
/// their smallest to their largest value (variant 6: one run, no band); the experiment as points.
fn check_pooled(chart: &Chart, n: usize) {
    let lines: Vec<&Line> = chart.series.iter().filter(|s| s.line).collect();
    assert_eq!(lines.len(), n, "one line per variant, not per run");
    for (v, line) in lines.iter().enumerate() {
        let seeds: Vec<usize> = if v == 6 { vec![1] } else { vec![1, 2, 3] };
        assert!(
            line.name.starts_with(&format!("ablation=variant-{v}")),
            "{}",
            line.name
        );
        assert!(!line.name.contains("wc-seed"), "{}", line.name);
        assert_eq!(line.points.len(), XS.len(), "{}", line.name);
        for (k, &x) in XS.iter().enumerate() {
            let vals: Vec<f64> = seeds
                .iter()
                .filter(|&&s| !(v == 1 && s == 3 && x < 0.3))
                .map(|&s| value(v, s, x))
                .collect();
            let mean = vals.iter().sum::<f64>() / vals.len() as f64;
            let (lo, hi) = vals
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &y| (a.min(y), b.max(y)));
            assert_eq!(line.points[k].0, x);
            assert!(
                (line.points[k].1 - mean).abs() < 1e-12,
                "{} at {x}",
                line.name
            );
            if v == 6 {
                assert!(line.band.is_empty(), "a variant of one run is a plain line");
                continue;
            }
            assert_eq!(
                line.band.len(),
                XS.len(),
                "{}: a band point per state",
                line.name
            );
            assert_eq!(line.band[k], (x, lo, hi), "{} at {x}", line.name);
            assert!(lo < hi || vals.len() == 1 || x == 1.0);
        }
    }
    let points: Vec<&Line> = chart.series.iter().filter(|s| !s.line).collect();
    assert_eq!(points.len(), 1, "the experiment stays points");
    assert_eq!(points[0].points, vec![(0.8, 0.9), (0.4, 0.7)]);
}

#[test]
fn sweep_lines_plot_the_numbers_not_their_table_text() {
    let g = |modes: &[&str], value: f64, mean: Option<f64>, runs: f64| MceGroup {
        modes: modes.iter().map(|m| m.to_string()).collect(),
        value: Some(value),
        mce_mean: mean,
        mce_min: mean.map(|m| m - 0.5),
        mce_max: mean.map(|m| m + 0.25),
        wall_mean: Some(value * 1e7 + 0.123456),
        runs: Some(runs),
    };
    // 4 significant digits in the table ("2.500e-6", "1.235 (smallest abs MCE)"), full here
    let groups = vec![
        g(&["fixed"], 2.5e-6, Some(1.23456789), 1.0),
        g(&["fixed"], 2.5e-5, Some(-3.04159265), 1.0),
        g(&["fixed"], 2.5e-4, None, 1.0),
        g(&["neighbours"], 2.5e-6, Some(7.7777777), 3.0),
        g(&["neighbours"], 2.5e-5, Some(8.8888888), 3.0),
    ];
    let mce = sweep_chart(&groups, "permeability", true, Sweep::Mce);
    assert_eq!(mce.series.len(), 2);
    assert_eq!(mce.series[0].name, "mean MCE, fixed");
    assert_eq!(
        mce.series[0].points,
        vec![(2.5e-6, 1.23456789), (2.5e-5, -3.04159265)],
        "a group without a mean has no point"
    );
    assert!(mce.series[0].band.is_empty(), "one run per group: no band");
    assert_eq!(
        mce.series[1].band,
        vec![
            (2.5e-6, 7.7777777 - 0.5, 7.7777777 + 0.25),
            (2.5e-5, 8.8888888 - 0.5, 8.8888888 + 0.25)
        ],
        "several runs (seeds) per group: their range"
    );
    let wall = sweep_chart(&groups, "permeability", false, Sweep::WallTime);
    assert_eq!(wall.series[1].name, "mean wall time, neighbours");
    assert_eq!(
        wall.series[1].points[0],
        (2.5e-6, groups[3].wall_mean.unwrap())
    );
    assert!(wall.series.iter().all(|s| s.band.is_empty()));
}
