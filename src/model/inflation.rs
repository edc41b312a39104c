//! The inflation protocol (seed section 3.2.3; docs/model.md 0.5, 2.11, 2.15): a flux-off relaxation
//! that lets the shell placement settle, then the reference density is calibrated, then water
//! enters through the wall, dM/dt = rho_0 L_p A (pi - P), until the cell is steady (or the time
//! runs out). Samples of the time series go to an observer (the caller records them); the MCE and
//! the other measurements are averaged over the last steady window.

use crate::model::measure::{self, Shape, hoop};
use crate::model::monitors::Thresholds;
use crate::model::params::Rho0Mode;
use crate::model::sph;
pub use crate::model::status::Status;
use crate::model::steady::{SteadyTest, WindowSample};
use crate::model::system::System;
use crate::model::watch::Watch;
use glam::DVec3;
use serde::Serialize;

#[derive(Clone, Debug)]
pub struct InflationConfig {
    pub relax_time: f64,
    pub min_time: f64,
    pub max_time: f64,
    pub window: f64,
    pub drift_per_us: f64,
    pub pressure_tol: f64,
    pub sample_every: usize,
    pub thresholds: Thresholds,
    pub boundary_fraction: f64,
    pub silhouette_pixels: usize,
    pub rho0_mode: Rho0Mode,
    pub rho_nominal: f64,
    pub turgor: f64,
    /// End of the fixed MCE window after the relaxation [s] (`mce-window-at`).
    pub fixed_window_at: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Relax,
    Inflate,
    /// Water leaves towards the next dryness state (Protocol A's drain).
    Drain,
    /// A dryness state relaxing to steady state.
    Dry,
}

/// One row of the time series, per cell.
#[derive(Clone, Debug, Serialize)]
pub struct Sample {
    pub t_s: f64,
    pub step: u64,
    pub phase: Phase,
    /// Dryness state index (0 = inflation and the fresh state).
    pub state: usize,
    /// The X/X0 the wall contraction sees now.
    pub x_over_x0: f64,
    pub cell: usize,
    pub fluid_mass_kg: f64,
    pub transferred_mass_kg: f64,
    pub mean_pressure_pa: f64,
    pub volume_m3: f64,
    pub wall_area_m2: f64,
    pub kinetic_energy_j: f64,
    pub wall_rg_m: f64,
    pub wall_radius_m: f64,
    pub fluid_radius_m: f64,
    pub hoop_model_n: f64,
    pub hoop_theory_n: f64,
    /// Headline MCE: spring force across the equator vs P pi R_f^2 [%].
    pub mce_percent: f64,
    /// Variant with the wall radius in F_theory [%].
    pub mce_wall_radius_percent: f64,
    /// Variant with the prescribed turgor P_T in F_theory [%].
    pub mce_prescribed_percent: f64,
    pub mean_neighbours: f64,
    pub min_neighbours: usize,
    pub min_wall_fluid_over_r0: f64,
    pub mean_h_m: f64,
    /// Fluid volume sum(m/rho) over the volume the wall encloses (cavitation below ~0.8).
    pub fluid_volume_ratio: f64,
    /// Smallest fluid-fluid distance (particles pairing up when the fluid cavitates) [m].
    pub min_fluid_distance_m: f64,
}

/// Window means of the last steady window (or of the last window when never steady).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Summary {
    pub mce_percent: f64,
    pub mce_wall_radius_percent: f64,
    pub mce_prescribed_percent: f64,
    pub mean_pressure_pa: f64,
    pub fluid_mass_kg: f64,
    pub volume_m3: f64,
    pub wall_area_m2: f64,
    pub wall_radius_m: f64,
    pub fluid_radius_m: f64,
    pub hoop_model_n: f64,
    pub hoop_theory_n: f64,
    pub mean_neighbours: f64,
    pub samples: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    pub status: Status,
    pub steady: bool,
    /// Inflation time (after the relaxation) at which the cell became steady [s].
    pub time_to_steady_s: Option<f64>,
    pub summary: Summary,
    /// The same window means, cell by cell.
    pub cells: Vec<Summary>,
    pub shape: Shape,
    /// Fluid mass after the relaxation, before inflation [kg].
    pub initial_fluid_mass_kg: f64,
    /// Calibrated reference density [kg/m^3].
    pub rho0_kg_m3: f64,
    pub steps: u64,
    pub simulated_s: f64,
    /// Window means over the fixed window ending `mce-window-at` after the relaxation (None
    /// when the run ended before it).
    pub fixed_window: Option<Summary>,
}

/// Sets the EOS reference density from the current summation densities (docs/model.md 2.3) and the
/// h-update reference volumes; returns the cell's flux-law rho_0.
pub fn calibrate(sys: &mut System, mode: Rho0Mode, rho_nominal: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let cells = sys.state.cells.clone();
    let f = &mut sys.state.fluid;
    for c in &cells {
        let r = c.fluid.clone();
        let (mut mr, mut m) = (0.0, 0.0);
        for i in r.clone() {
            mr += f.m[i] * f.rho[i];
            m += f.m[i];
        }
        let mean = if m > 0.0 { mr / m } else { rho_nominal };
        for i in r {
            f.rho0[i] = match mode {
                Rho0Mode::Nominal => rho_nominal,
                Rho0Mode::Calibrated => mean,
                Rho0Mode::PerParticle => f.rho[i],
            };
            f.vol0[i] = f.m[i] / f.rho[i];
        }
        out.push(if mode == Rho0Mode::Nominal {
            rho_nominal
        } else {
            mean
        });
    }
    sph::pressure_into(f, sys.eos);
    for (c, cell) in cells.iter().enumerate() {
        sys.mean_pressure[c] = sph::mean_pressure(&sys.state.fluid, cell.fluid.clone());
    }
    out
}

/// Measures cell `c` now.
pub fn sample(sys: &System, c: usize, phase: Phase, cfg: &InflationConfig) -> Sample {
    let s = &sys.state;
    let cell = &s.cells[c];
    let xw = &s.wall.x[cell.wall.clone()];
    let xf = &s.fluid.x[cell.fluid.clone()];
    let tris = &sys.topo.triangles[sys.topo.cell_triangles[c].clone()];
    let centre = xw.iter().copied().sum::<DVec3>() / xw.len() as f64;
    let wall_radius = xw.iter().map(|p| (*p - centre).length()).sum::<f64>() / xw.len() as f64;
    let r_f = measure::boundary_radius(xf, centre, cfg.boundary_fraction);
    let p = sys.mean_pressure[c];
    // bonds of this cell only
    let rest = sys.rest_lengths();
    let (bonds, rest): (Vec<[u32; 2]>, Vec<f64>) = sys
        .topo
        .bonds
        .iter()
        .zip(&rest)
        .filter(|(b, _)| cell.wall.contains(&(b[0] as usize)))
        .map(|(b, l)| (*b, *l))
        .unzip();
    let f_model = hoop::model_hoop_force(&s.wall.x, &bonds, &rest, sys.spring_constant, centre);
    let f_theory = hoop::theory_hoop_force(p, r_f);
    let (mut n_sum, mut n_min) = (0usize, usize::MAX);
    let (mut d_min, mut ff_min) = (f64::INFINITY, f64::INFINITY);
    let mut fluid_volume = 0.0;
    for i in cell.fluid.clone() {
        fluid_volume += s.fluid.m[i] / s.fluid.rho[i];
        let mut n = 0;
        for &j in sys.nb.ff.of(i) {
            let j = j as usize;
            let r = (s.fluid.x[i] - s.fluid.x[j]).length();
            ff_min = ff_min.min(r);
            if r < 2.0 * 0.5 * (s.fluid.h[i] + s.fluid.h[j]) {
                n += 1;
            }
        }
        n_sum += n;
        n_min = n_min.min(n);
        for &k in sys.nb.fw.of(i) {
            d_min = d_min.min((s.fluid.x[i] - s.wall.x[k as usize]).length());
        }
    }
    let nf = cell.fluid.len().max(1) as f64;
    let volume = measure::enclosed_volume(&s.wall.x, tris);
    Sample {
        t_s: s.t,
        step: s.step,
        phase,
        state: 0,
        x_over_x0: sys.x_over_x0,
        cell: c,
        fluid_mass_kg: s.fluid_mass(c),
        transferred_mass_kg: sys.flux[c].transferred,
        mean_pressure_pa: p,
        volume_m3: volume,
        wall_area_m2: sys.wall_area[c],
        kinetic_energy_j: s.kinetic_energy(),
        wall_rg_m: measure::radius_of_gyration(xw),
        wall_radius_m: wall_radius,
        fluid_radius_m: r_f,
        hoop_model_n: f_model,
        hoop_theory_n: f_theory,
        mce_percent: hoop::mce_percent(f_model, f_theory),
        mce_wall_radius_percent: hoop::mce_percent(
            f_model,
            hoop::theory_hoop_force(p, wall_radius),
        ),
        mce_prescribed_percent: hoop::mce_percent(
            f_model,
            hoop::theory_hoop_force(cfg.turgor, r_f),
        ),
        mean_neighbours: n_sum as f64 / nf,
        min_neighbours: if n_min == usize::MAX { 0 } else { n_min },
        min_wall_fluid_over_r0: if d_min.is_finite() {
            d_min / sys.r0_wall_fluid
        } else {
            f64::MAX
        },
        mean_h_m: s.fluid.h[cell.fluid.clone()].iter().sum::<f64>() / nf,
        fluid_volume_ratio: fluid_volume / volume,
        min_fluid_distance_m: ff_min,
    }
}

pub fn summarise(window: &[Sample]) -> Summary {
    let n = window.len().max(1) as f64;
    let mean = |f: &dyn Fn(&Sample) -> f64| window.iter().map(f).sum::<f64>() / n;
    Summary {
        mce_percent: mean(&|s| s.mce_percent),
        mce_wall_radius_percent: mean(&|s| s.mce_wall_radius_percent),
        mce_prescribed_percent: mean(&|s| s.mce_prescribed_percent),
        mean_pressure_pa: mean(&|s| s.mean_pressure_pa),
        fluid_mass_kg: mean(&|s| s.fluid_mass_kg),
        volume_m3: mean(&|s| s.volume_m3),
        wall_area_m2: mean(&|s| s.wall_area_m2),
        wall_radius_m: mean(&|s| s.wall_radius_m),
        fluid_radius_m: mean(&|s| s.fluid_radius_m),
        hoop_model_n: mean(&|s| s.hoop_model_n),
        hoop_theory_n: mean(&|s| s.hoop_theory_n),
        mean_neighbours: mean(&|s| s.mean_neighbours),
        samples: window.len(),
    }
}

/// Runs relaxation and inflation of every cell of `sys`. `observe` sees every sample and returns
/// `false` to stop the run.
pub fn run(
    sys: &mut System,
    cfg: &InflationConfig,
    observe: &mut dyn FnMut(&Sample, &System) -> bool,
) -> Outcome {
    let n_cells = sys.state.cells.len();
    let mut tests: Vec<SteadyTest> = (0..n_cells)
        .map(|_| SteadyTest::new(cfg.window, cfg.drift_per_us, cfg.pressure_tol))
        .collect();
    let mut history: Vec<Sample> = Vec::new();
    let mut phase = Phase::Relax;
    let mut inflate_start = sys.state.t;
    let mut rho0 = vec![cfg.rho_nominal; n_cells];
    let mut status = Status::Done;
    let mut steady = false;
    let mut time_to_steady = None;
    let mut initial_mass = sys.state.fluid.m.iter().sum::<f64>();
    let start_step = sys.state.step;
    let watch = Watch::start(&cfg.thresholds, 0, None);
    for f in &mut sys.flux {
        f.on = false;
    }
    if cfg.relax_time <= 0.0 {
        phase = Phase::Inflate;
    }
    let switch_to_inflation = |sys: &mut System, rho0: &mut Vec<f64>| {
        *rho0 = calibrate(sys, cfg.rho0_mode, cfg.rho_nominal);
        for (c, f) in sys.flux.iter_mut().enumerate() {
            f.on = true;
            f.rho0 = rho0[c];
        }
    };
    if phase == Phase::Inflate {
        switch_to_inflation(sys, &mut rho0);
    }
    loop {
        // phase change at the end of the relaxation
        if phase == Phase::Relax && sys.state.t >= cfg.relax_time * (1.0 - 1e-12) {
            switch_to_inflation(sys, &mut rho0);
            initial_mass = sys.state.fluid.m.iter().sum::<f64>();
            phase = Phase::Inflate;
            inflate_start = sys.state.t;
            tests.iter_mut().for_each(SteadyTest::clear);
        }
        let steps_done = sys.state.step - start_step;
        if let Some(end) = watch.check(sys, steps_done) {
            status = end;
            break;
        }
        if steps_done.is_multiple_of(cfg.sample_every as u64) {
            let mut all_steady = phase == Phase::Inflate;
            let mut stop = false;
            for (c, test) in tests.iter_mut().enumerate() {
                let smp = sample(sys, c, phase, cfg);
                test.push(WindowSample {
                    t: smp.t_s,
                    volume: smp.volume_m3,
                    rg: smp.wall_rg_m,
                    pressure: smp.mean_pressure_pa,
                });
                let osm = sys.flux[c].on.then_some(sys.flux[c].osmotic);
                all_steady &= test.steady(osm);
                stop |= !observe(&smp, sys);
                history.push(smp);
            }
            if stop {
                status = Status::Stopped {
                    reason: "stopped by the caller".into(),
                    step: sys.state.step,
                    t_s: sys.state.t,
                };
                break;
            }
            let t_in = sys.state.t - inflate_start;
            if all_steady && t_in >= cfg.min_time && t_in >= cfg.fixed_window_at {
                steady = true;
                time_to_steady = Some(t_in);
                break;
            }
            if phase == Phase::Inflate && t_in >= cfg.max_time {
                break;
            }
        }
        sys.step();
    }
    // window means over the last window (per cell; the summary averages the cells)
    let t_end = sys.state.t;
    let window: Vec<Sample> = history
        .iter()
        .filter(|s| s.phase == Phase::Inflate && t_end - s.t_s <= cfg.window * (1.0 + 1e-9))
        .cloned()
        .collect();
    let window = if window.is_empty() {
        history.last().cloned().into_iter().collect()
    } else {
        window
    };
    // the fixed window: samples of the inflation ending cfg.fixed_window_at after the relaxation
    let at = inflate_start + cfg.fixed_window_at;
    let fixed: Vec<Sample> = history
        .iter()
        .filter(|s| {
            s.phase == Phase::Inflate
                && s.t_s <= at * (1.0 + 1e-12)
                && at - s.t_s <= cfg.window * (1.0 + 1e-9)
        })
        .cloned()
        .collect();
    let fixed_window =
        (matches!(status, Status::Done) && t_end >= at * (1.0 - 1e-12)).then(|| summarise(&fixed));
    let shape = if matches!(status, Status::Done) {
        measure::shape(
            &sys.state.wall.x,
            &sys.topo.triangles[sys.topo.cell_triangles[0].clone()],
            cfg.silhouette_pixels,
        )
    } else {
        Shape::default()
    };
    let cells = (0..n_cells)
        .map(|c| {
            let w: Vec<Sample> = window.iter().filter(|s| s.cell == c).cloned().collect();
            summarise(&w)
        })
        .collect();
    Outcome {
        status,
        steady,
        time_to_steady_s: time_to_steady,
        summary: summarise(&window),
        cells,
        shape,
        initial_fluid_mass_kg: initial_mass,
        rho0_kg_m3: rho0.iter().sum::<f64>() / n_cells.max(1) as f64,
        steps: sys.state.step - start_step,
        simulated_s: sys.state.t,
        fixed_window,
    }
}
