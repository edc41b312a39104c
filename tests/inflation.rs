//! A small cell inflates: fluid mass rises towards turgor, the mean pressure reaches the osmotic
//! pressure, the mass bookkeeping closes, and the run ends `done` at steady state.

use crate::common::{build, small_params};
use cellsph::model::inflation::{self, Phase, Status};
use cellsph::scene;

#[test]
fn small_cell_inflates_to_turgor_and_ends_done() {
    let mut p = small_params(500, 700);
    p.permeability_m_per_pa_s = 2.5e-5;
    p.max_time_s = 60e-6;
    let mut b = build(&p);
    let cfg = scene::inflation_config(&p, &b);
    let mut masses = Vec::new();
    let out = inflation::run(&mut b.system, &cfg, &mut |s, _| {
        if s.phase == Phase::Inflate {
            masses.push((s.t_s, s.fluid_mass_kg, s.transferred_mass_kg));
        }
        true
    });
    assert_eq!(out.status, Status::Done, "{:?}", out.status);
    assert!(out.steady, "not steady after {:e} s", out.simulated_s);
    let first = masses.first().unwrap();
    let last = masses.last().unwrap();
    // water came in: a turgid cell holds 10-25 % more than it started with (physics.md 0.5 item 4)
    let gain = last.1 / first.1 - 1.0;
    assert!(gain > 0.05 && gain < 0.4, "mass gain {gain}");
    // mass rises monotonically on the whole (allow ringing of 0.5 % of the gain)
    let mut peak: f64 = 0.0;
    for &(_, m, _) in &masses {
        assert!(
            m >= peak - 0.005 * (last.1 - first.1),
            "mass fell from {peak} to {m}"
        );
        peak = peak.max(m);
    }
    // bookkeeping: M(t) = M(relaxed) + transferred
    assert!((last.1 - (first.1 - first.2 + last.2)).abs() < 1e-9 * last.1);
    // pressure at turgor within the steady-state tolerance
    let pbar = out.summary.mean_pressure_pa;
    assert!(
        (pbar / p.osmotic_pa - 1.0).abs() < 0.01,
        "mean pressure {pbar}"
    );
    assert!(out.summary.mce_percent.is_finite());
}
