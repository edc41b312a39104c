//! The drying protocols' own promises (docs/model.md 2.12): under `drying-protocol = osmotic` each
//! state's osmotic pressure pi_s = P_T0 X_s/X0 drives the mean pressure to it and the cell's volume
//! follows its water; under `fresh-mass = initial` X/X0 is reckoned against Table 1's fluid mass.

use crate::common::small_params;
use cellsph::manifest::Protocol;
use cellsph::model::params::{DryingProtocol, FreshMass, HUpdate, HUpdateStart, Params};
use cellsph::runner::single;
use cellsph::scene::Scene;

/// The small drying cell of tests/aggregates.rs (200 wall / 250 fluid, L_p = 2.5e-5).
fn small_drying_params(states: &[f64]) -> Params {
    let mut p = small_params(200, 250);
    p.relax_time_s = 2e-6;
    p.min_time_s = 4e-6;
    p.max_time_s = 12e-6;
    p.permeability_m_per_pa_s = 2.5e-5;
    p.dryness_states = states.to_vec();
    p.state_min_time_s = 2e-6;
    p.state_max_time_s = 15e-6;
    p.h_update = HUpdate::PerParticle;
    p
}

#[test]
fn osmotic_drying_holds_each_state_at_its_osmotic_pressure() {
    // Protocol B without the wall contraction (docs/model.md 0.6 item 9's beta = 0 case): with
    // it, beta_wc = 0.4 shrinks the wall's rest volume as (1 - beta (1 - X))^3, 1.2x faster than
    // the water leaves, so each drop of X raises P above pi and drives more water out (the
    // overshoot of 0.6 item 9).
    let mut p = small_drying_params(&[0.9, 0.7, 0.4]);
    p.drying_protocol = DryingProtocol::Osmotic;
    p.term_contraction = false;
    // a turgid fresh state to start from: inflated to steady state
    p.min_time_s = 10e-6;
    p.max_time_s = 40e-6;
    // The steady test's pressure criterion is off (a state is steady on its geometry alone) and
    // no state is tested before 10 us, over 6 flux time constants tau = C / (rho_0 L_p A)
    // (1.5 us here; C the inflation's gain over P_T0): where the pressure stands then is the flux
    // law's doing, a start 20-40 kPa off pi decayed below 0.1 kPa.
    p.steady_pressure_tol = 1.0;
    p.state_min_time_s = 10e-6;
    p.state_max_time_s = 20e-6;
    let r = single::run(&p, Scene::Single, Protocol::Drying, 1, &mut |_, _| true).expect("valid");
    assert_eq!(r.status().name(), "done", "{:?}", r.reason());
    assert_eq!(r.states.len(), 4);
    let fresh = &r.states[0];
    assert!(fresh.steady, "the fresh state is not steady");
    let (m0, v0) = (
        fresh.cells[0].summary.fluid_mass_kg,
        fresh.cells[0].summary.volume_m3,
    );
    let (mut x_prev, mut v_prev) = (1.0, 1.0);
    for st in &r.states[1..] {
        let c = &st.cells[0];
        let (x, pbar) = (c.x_over_x0, c.summary.mean_pressure_pa);
        let v = c.summary.volume_m3 / v0;
        // the state's osmotic pressure is P_T0 X_s/X0 of its target (docs/model.md 2.12) ...
        let pi = p.turgor_pa * st.x_target;
        assert_eq!(st.osmotic_pa, pi);
        assert!(st.steady, "state {} not steady", st.index);
        // ... and the flux law holds the mean pressure at it: within the 0.3 % the inflation
        // reaches turgor by (docs/model.md 0.5 item 4)
        assert!(
            (pbar / pi - 1.0).abs() < 3e-3,
            "state {}: P {pbar} Pa against pi {pi} Pa",
            st.index
        );
        // water left: X/X0 = M / M_fresh falls state by state, and is what the mass says
        assert!((x - c.summary.fluid_mass_kg / m0).abs() < 1e-12);
        assert!(x < x_prev, "state {}: X/X0 {x} after {x_prev}", st.index);
        // before cavitation the cell's volume follows its water down, and never falls faster
        // than the water: the fluid expands by its EOS as P falls, V_fluid / V_fluid,fresh =
        // X (1 + P_fresh/K) / (1 + P/K), and the wall-fluid LJ layer the turgor compressed
        // reopens (docs/model.md 0.5 item 4: the gap 3.55 um at turgor, 6.44 um unloaded), which
        // only adds to the wall's volume. V/V_fresh is not within a per cent or so of X/X0 below
        // the first state: the reopening puts it 0.6, 3.3 and 8.4 % above X/X0 at pi = 180, 140
        // and 80 kPa here.
        assert!(!c.cavitated, "state {} cavitated", st.index);
        assert!(
            v < v_prev,
            "state {}: V/V_fresh {v} after {v_prev}",
            st.index
        );
        let k = p.compression_modulus_pa;
        let fluid = x * (1.0 + fresh.cells[0].summary.mean_pressure_pa / k) / (1.0 + pbar / k);
        assert!(
            v >= fluid,
            "state {}: V/V_fresh {v} below the fluid's own {fluid} (X/X0 {x})",
            st.index
        );
        x_prev = x;
        v_prev = v;
    }
}

#[test]
fn the_h_update_from_the_fresh_state_leaves_the_inflation_as_it_was_and_then_follows_the_water() {
    // issue 22: an update from the relaxation on grows h with the inflation's mass gain and moves
    // the fresh MCE (docs/model.md 0.6 item 11); from the fresh state on, the drying run's fresh
    // state is the inflation with h = h_0, bit for bit, and h then follows each particle's volume
    let p = small_drying_params(&[0.7]);
    let mut off = p.clone();
    off.h_update = HUpdate::Off;
    let fixed = single::run(&off, Scene::Single, Protocol::Inflation, 1, &mut |_, _| {
        true
    })
    .unwrap();
    let fresh = single::run(&p, Scene::Single, Protocol::Drying, 1, &mut |_, _| true).unwrap();
    assert_eq!(fresh.status().name(), "done", "{:?}", fresh.reason());
    let (a, b) = (&fixed.states[0].cells[0], &fresh.states[0].cells[0]);
    assert_eq!(
        a.summary.mce_percent.to_bits(),
        b.summary.mce_percent.to_bits(),
        "fresh MCE {} against the inflation's {}",
        b.summary.mce_percent,
        a.summary.mce_percent
    );
    assert_eq!(a.shape.area.to_bits(), b.shape.area.to_bits());
    // Protocol A drains every particle by the same fraction: h_i = h_0 (m_i/rho_i / vol0_i)^(1/3)
    // with the density near its fresh value, so the mean h sits near h_0 0.7^(1/3) = 0.888 h_0
    let f = &fresh.system.state.fluid;
    let mean_h = f.h.iter().sum::<f64>() / f.h.len() as f64 / p.smoothing_length_m;
    assert!(
        (mean_h - 0.7f64.cbrt()).abs() < 0.03,
        "mean h / h_0 at X/X0 = 0.7: {mean_h}"
    );
    // from the relaxation on, h has grown with the inflation's gain at the fresh state already
    let mut early = p.clone();
    early.h_update_start = HUpdateStart::Relaxation;
    early.dryness_states = Vec::new();
    let grown = single::run(
        &early,
        Scene::Single,
        Protocol::Inflation,
        1,
        &mut |_, _| true,
    )
    .unwrap();
    let f = &grown.system.state.fluid;
    let mean_h = f.h.iter().sum::<f64>() / f.h.len() as f64 / p.smoothing_length_m;
    let gain = grown.states[0].cells[0].summary.fluid_mass_kg / grown.outcome.initial_fluid_mass_kg;
    assert!(gain > 1.05, "inflation's mass gain {gain}");
    assert!(
        mean_h > 1.0 + 0.5 * (gain.cbrt() - 1.0),
        "mean h / h_0 after an inflation gaining {gain}: {mean_h}"
    );
}

#[test]
fn fresh_mass_initial_reckons_x_against_the_table_1_mass() {
    let mut p = small_drying_params(&[0.9]);
    p.fresh_mass = FreshMass::Initial;
    let r = single::run(&p, Scene::Single, Protocol::Drying, 1, &mut |_, _| true).expect("valid");
    assert_eq!(r.status().name(), "done", "{:?}", r.reason());
    // Table 1's fluid mass, the parameters' own (1.767e-9 kg), not the code's record of it
    let table1 = p.fluid_mass_kg;
    let fresh = &r.states[0].cells[0];
    // the fresh state holds the inflation's gain on top of it: X/X0 > 1
    assert!(
        (fresh.x_over_x0 - fresh.summary.fluid_mass_kg / table1).abs() < 1e-12,
        "fresh X/X0 {}",
        fresh.x_over_x0
    );
    assert!(fresh.x_over_x0 > 1.05, "fresh X/X0 {}", fresh.x_over_x0);
    // the drain took the cell to 0.9 of Table 1's mass, not of the inflated one
    let dry = &r.states[1].cells[0];
    assert!(
        (dry.summary.fluid_mass_kg / table1 - 0.9).abs() < 1e-9,
        "M / M_table1 = {}",
        dry.summary.fluid_mass_kg / table1
    );
    assert!((dry.x_over_x0 - 0.9).abs() < 1e-9, "X/X0 {}", dry.x_over_x0);
}

#[test]
fn each_state_measures_every_outline_and_a_section_lies_inside_its_shadow() {
    use cellsph::model::measure::morphometry::Outline;
    use cellsph::runner::execute::shape_rows;
    let p = small_drying_params(&[0.6]);
    let r = single::run(&p, Scene::Pair, Protocol::Drying, 1, &mut |_, _| true).expect("valid");
    assert_eq!(r.status().name(), "done", "{:?}", r.reason());
    for st in &r.states {
        for c in &st.cells {
            let d = &c.morphometry;
            // the projections are the silhouettes states.parquet averages: the same A
            let mean = d[0].area / 3.0 + d[1].area / 3.0 + d[2].area / 3.0;
            assert!(
                (mean / c.shape.area - 1.0).abs() < 1e-12,
                "state {} cell {}: {mean} against {}",
                st.index,
                c.cell,
                c.shape.area
            );
            // a plane's cut of a body lies inside the body's shadow on that plane (to the
            // raster's edge pixels), and through the centroid it is most of it
            for axis in 0..3 {
                let (proj, sect) = (&d[axis], &d[axis + 3]);
                assert!(
                    sect.area <= proj.area * 1.01 && sect.area > 0.5 * proj.area,
                    "state {} cell {} axis {axis}: section {} against projection {}",
                    st.index,
                    c.cell,
                    sect.area,
                    proj.area
                );
                assert!(sect.feret <= proj.feret * 1.01);
            }
        }
    }
    // the rows: 6 outlines x (2 cells + their mean) per state; the fresh state's ratios are 1,
    // and the drained state's sections are smaller than the fresh ones
    let rows = shape_rows("r", &r.states);
    assert_eq!(rows.len(), r.states.len() * Outline::ALL.len() * 3);
    for row in &rows {
        if row.state == 0 {
            for v in [
                row.area_ratio,
                row.feret_ratio,
                row.roundness_ratio,
                row.solidity_ratio,
            ] {
                assert_eq!(v, 1.0, "{} {:?}", row.outline, row.cell);
            }
        } else if row.outline.starts_with("section") {
            assert!(
                row.area_ratio < 1.0,
                "{} {:?}: {}",
                row.outline,
                row.cell,
                row.area_ratio
            );
        }
    }
}
