//! The protocol's outcome so far (the inflation's, every state measured) and the recorder's
//! tables so far (series and frames rows), encoded for a checkpoint. Every struct is taken apart
//! field by field by name, so a field added to one does not compile until it is saved here too.

use super::codec::{Dec, Enc, Res};
use crate::model::drying::{CellState, DryingOutcome, InState, StateOutcome};
use crate::model::inflation::{Outcome, Phase, Sample, Status, Summary};
use crate::model::measure::Shape;
use crate::model::measure::morphometry::Descriptors;
use crate::model::measure::wrinkling::Wrinkling;
use crate::model::steady::{SteadyTest, WindowSample};
use crate::record::table::{Table, Values};

pub fn drying(e: &mut Enc, o: &DryingOutcome) {
    let DryingOutcome {
        inflation,
        states,
        status: st,
    } = o;
    outcome(e, inflation);
    e.seq(states, state);
    status(e, st);
}

pub fn read_drying(d: &mut Dec) -> Res<DryingOutcome> {
    Ok(DryingOutcome {
        inflation: read_outcome(d)?,
        states: d.seq(read_state)?,
        status: read_status(d)?,
    })
}

fn outcome(e: &mut Enc, o: &Outcome) {
    let Outcome {
        status: st,
        steady,
        time_to_steady_s,
        summary: s,
        cells,
        shape: sh,
        initial_fluid_mass_kg,
        rho0_kg_m3,
        steps,
        simulated_s,
        fixed_window,
    } = o;
    status(e, st);
    e.bool(*steady);
    e.opt(*time_to_steady_s, Enc::f64);
    summary(e, s);
    e.seq(cells, summary);
    shape(e, sh);
    e.f64(*initial_fluid_mass_kg);
    e.f64(*rho0_kg_m3);
    e.u64(*steps);
    e.f64(*simulated_s);
    e.opt(fixed_window.as_ref(), summary);
}

fn read_outcome(d: &mut Dec) -> Res<Outcome> {
    Ok(Outcome {
        status: read_status(d)?,
        steady: d.bool()?,
        time_to_steady_s: d.opt(Dec::f64)?,
        summary: read_summary(d)?,
        cells: d.seq(read_summary)?,
        shape: read_shape(d)?,
        initial_fluid_mass_kg: d.f64()?,
        rho0_kg_m3: d.f64()?,
        steps: d.u64()?,
        simulated_s: d.f64()?,
        fixed_window: d.opt(read_summary)?,
    })
}

fn status(e: &mut Enc, s: &Status) {
    match s {
        Status::Done => e.u8(0),
        Status::Unstable {
            monitor,
            detail,
            step,
            t_s,
            state,
        }
        | Status::BudgetExceeded {
            budget: monitor,
            detail,
            step,
            t_s,
            state,
        } => {
            e.u8(if matches!(s, Status::Unstable { .. }) {
                1
            } else {
                2
            });
            e.str(monitor);
            e.str(detail);
            e.u64(*step);
            e.f64(*t_s);
            e.usize(*state);
        }
        Status::Stopped { reason, step, t_s } => {
            e.u8(3);
            e.str(reason);
            e.u64(*step);
            e.f64(*t_s);
        }
    }
}

fn read_status(d: &mut Dec) -> Res<Status> {
    Ok(match d.u8()? {
        0 => Status::Done,
        tag @ (1 | 2) => {
            let (name, detail, step, t_s, state) =
                (d.str()?, d.str()?, d.u64()?, d.f64()?, d.usize()?);
            if tag == 1 {
                Status::Unstable {
                    monitor: name,
                    detail,
                    step,
                    t_s,
                    state,
                }
            } else {
                Status::BudgetExceeded {
                    budget: name,
                    detail,
                    step,
                    t_s,
                    state,
                }
            }
        }
        3 => Status::Stopped {
            reason: d.str()?,
            step: d.u64()?,
            t_s: d.f64()?,
        },
        t => return Err(format!("no status {t}")),
    })
}

fn summary(e: &mut Enc, s: &Summary) {
    let Summary {
        mce_percent,
        mce_wall_radius_percent,
        mce_prescribed_percent,
        mean_pressure_pa,
        fluid_mass_kg,
        volume_m3,
        wall_area_m2,
        wall_radius_m,
        fluid_radius_m,
        hoop_model_n,
        hoop_theory_n,
        mean_neighbours,
        samples,
    } = s;
    for x in [
        mce_percent,
        mce_wall_radius_percent,
        mce_prescribed_percent,
        mean_pressure_pa,
        fluid_mass_kg,
        volume_m3,
        wall_area_m2,
        wall_radius_m,
        fluid_radius_m,
        hoop_model_n,
        hoop_theory_n,
        mean_neighbours,
    ] {
        e.f64(*x);
    }
    e.usize(*samples);
}

fn read_summary(d: &mut Dec) -> Res<Summary> {
    Ok(Summary {
        mce_percent: d.f64()?,
        mce_wall_radius_percent: d.f64()?,
        mce_prescribed_percent: d.f64()?,
        mean_pressure_pa: d.f64()?,
        fluid_mass_kg: d.f64()?,
        volume_m3: d.f64()?,
        wall_area_m2: d.f64()?,
        wall_radius_m: d.f64()?,
        fluid_radius_m: d.f64()?,
        hoop_model_n: d.f64()?,
        hoop_theory_n: d.f64()?,
        mean_neighbours: d.f64()?,
        samples: d.usize()?,
    })
}

fn shape(e: &mut Enc, s: &Shape) {
    let Shape {
        area,
        perimeter,
        diameter,
        roundness,
    } = s;
    [area, perimeter, diameter, roundness]
        .into_iter()
        .for_each(|x| e.f64(*x));
}

fn read_shape(d: &mut Dec) -> Res<Shape> {
    Ok(Shape {
        area: d.f64()?,
        perimeter: d.f64()?,
        diameter: d.f64()?,
        roundness: d.f64()?,
    })
}

fn state(e: &mut Enc, s: &StateOutcome) {
    let StateOutcome {
        index,
        x_target,
        turgor_target_pa,
        osmotic_pa,
        cells,
        steady,
        time_to_steady_s,
        t_s,
        wall_seconds,
    } = s;
    e.usize(*index);
    for x in [x_target, turgor_target_pa, osmotic_pa] {
        e.f64(*x);
    }
    e.seq(cells, cell);
    e.bool(*steady);
    e.opt(*time_to_steady_s, Enc::f64);
    e.f64(*t_s);
    e.f64(*wall_seconds);
}

fn read_state(d: &mut Dec) -> Res<StateOutcome> {
    Ok(StateOutcome {
        index: d.usize()?,
        x_target: d.f64()?,
        turgor_target_pa: d.f64()?,
        osmotic_pa: d.f64()?,
        cells: d.seq(read_cell)?,
        steady: d.bool()?,
        time_to_steady_s: d.opt(Dec::f64)?,
        t_s: d.f64()?,
        wall_seconds: d.f64()?,
    })
}

fn cell(e: &mut Enc, c: &CellState) {
    let CellState {
        cell,
        x_over_x0,
        summary: s,
        shape: sh,
        morphometry,
        wrinkling: w,
        fluid_volume_ratio,
        min_neighbours,
        min_fluid_distance_m,
        cavitated,
        transferred_mass_kg,
    } = c;
    e.usize(*cell);
    e.f64(*x_over_x0);
    summary(e, s);
    shape(e, sh);
    morphometry.iter().for_each(|m| descriptors(e, m));
    wrinkling(e, w);
    e.f64(*fluid_volume_ratio);
    e.usize(*min_neighbours);
    e.f64(*min_fluid_distance_m);
    e.bool(*cavitated);
    e.f64(*transferred_mass_kg);
}

fn read_cell(d: &mut Dec) -> Res<CellState> {
    Ok(CellState {
        cell: d.usize()?,
        x_over_x0: d.f64()?,
        summary: read_summary(d)?,
        shape: read_shape(d)?,
        morphometry: {
            let mut m = [Descriptors::default(); 6];
            for x in &mut m {
                *x = read_descriptors(d)?;
            }
            m
        },
        wrinkling: read_wrinkling(d)?,
        fluid_volume_ratio: d.f64()?,
        min_neighbours: d.usize()?,
        min_fluid_distance_m: d.f64()?,
        cavitated: d.bool()?,
        transferred_mass_kg: d.f64()?,
    })
}

fn descriptors(e: &mut Enc, m: &Descriptors) {
    let Descriptors {
        area,
        perimeter,
        equivalent_diameter,
        feret,
        min_feret,
        major,
        minor,
        aspect_ratio,
        circularity,
        roundness,
        solidity,
        compactness,
    } = m;
    for x in [
        area,
        perimeter,
        equivalent_diameter,
        feret,
        min_feret,
        major,
        minor,
        aspect_ratio,
        circularity,
        roundness,
        solidity,
        compactness,
    ] {
        e.f64(*x);
    }
}

fn read_descriptors(d: &mut Dec) -> Res<Descriptors> {
    Ok(Descriptors {
        area: d.f64()?,
        perimeter: d.f64()?,
        equivalent_diameter: d.f64()?,
        feret: d.f64()?,
        min_feret: d.f64()?,
        major: d.f64()?,
        minor: d.f64()?,
        aspect_ratio: d.f64()?,
        circularity: d.f64()?,
        roundness: d.f64()?,
        solidity: d.f64()?,
        compactness: d.f64()?,
    })
}

fn wrinkling(e: &mut Enc, w: &Wrinkling) {
    let Wrinkling {
        radial_spread,
        dihedral_deviation_rad,
        hull_area_ratio,
        concave_fraction,
        self_intersections,
    } = w;
    for x in [
        radial_spread,
        dihedral_deviation_rad,
        hull_area_ratio,
        concave_fraction,
    ] {
        e.f64(*x);
    }
    e.usize(*self_intersections);
}

fn read_wrinkling(d: &mut Dec) -> Res<Wrinkling> {
    Ok(Wrinkling {
        radial_spread: d.f64()?,
        dihedral_deviation_rad: d.f64()?,
        hull_area_ratio: d.f64()?,
        concave_fraction: d.f64()?,
        self_intersections: d.usize()?,
    })
}

/// A table's rows (its schema is the reader's: the columns must be the same in number and kind).
pub fn table(e: &mut Enc, t: &Table) {
    e.usize(t.cols.len());
    for c in &t.cols {
        match c {
            Values::F64(v) => {
                e.u8(0);
                e.seq(v, |e, x| e.opt(*x, Enc::f64));
            }
            Values::U64(v) => {
                e.u8(1);
                e.seq(v, |e, x| e.opt(*x, Enc::u64));
            }
            Values::Bool(v) => {
                e.u8(2);
                e.seq(v, |e, x| e.opt(*x, Enc::bool));
            }
            Values::Str(v) => {
                e.u8(3);
                e.seq(v, |e, x| e.opt(x.as_deref(), Enc::str));
            }
        }
    }
}

/// Reads the rows [`table`] wrote into `t` (an empty table of the same schema).
pub fn read_table(d: &mut Dec, t: &mut Table) -> Res<()> {
    let n = d.usize()?;
    if n != t.cols.len() {
        return Err(format!("a table of {n} columns, not {}", t.cols.len()));
    }
    let mut rows = None;
    for col in &mut t.cols {
        let tag = d.u8()?;
        let len = match (tag, col) {
            (0, Values::F64(v)) => {
                *v = d.seq(|d| d.opt(Dec::f64))?;
                v.len()
            }
            (1, Values::U64(v)) => {
                *v = d.seq(|d| d.opt(Dec::u64))?;
                v.len()
            }
            (2, Values::Bool(v)) => {
                *v = d.seq(|d| d.opt(Dec::bool))?;
                v.len()
            }
            (3, Values::Str(v)) => {
                *v = d.seq(|d| d.opt(Dec::str))?;
                v.len()
            }
            _ => {
                return Err(format!(
                    "a column of kind {tag} where the schema has another"
                ));
            }
        };
        if *rows.get_or_insert(len) != len {
            return Err("columns of different lengths".into());
        }
    }
    Ok(())
}

/// A dryness state's loop variables mid-state.
pub fn in_state(e: &mut Enc, s: &InState) {
    let InState {
        index,
        nth,
        tests,
        history,
        start_t,
        start_step,
        drain_end,
        state_wall_seconds,
    } = s;
    e.usize(*index);
    e.u64(*nth);
    e.seq(tests, |e, t| {
        e.f64(t.window);
        e.f64(t.drift_per_us);
        e.f64(t.pressure_tol);
        let w: Vec<&WindowSample> = t.samples().iter().collect();
        e.seq(&w, |e, w| {
            let WindowSample {
                t,
                volume,
                rg,
                pressure,
            } = **w;
            [t, volume, rg, pressure].into_iter().for_each(|x| e.f64(x));
        });
    });
    e.seq(history, sample);
    e.f64(*start_t);
    e.u64(*start_step);
    e.opt(*drain_end, Enc::f64);
    e.f64(*state_wall_seconds);
}

pub fn read_in_state(d: &mut Dec) -> Res<InState> {
    Ok(InState {
        index: d.usize()?,
        nth: d.u64()?,
        tests: d.seq(|d| {
            let (window, drift, tol) = (d.f64()?, d.f64()?, d.f64()?);
            let samples = d.seq(|d| {
                Ok(WindowSample {
                    t: d.f64()?,
                    volume: d.f64()?,
                    rg: d.f64()?,
                    pressure: d.f64()?,
                })
            })?;
            Ok(SteadyTest::with_samples(window, drift, tol, samples))
        })?,
        history: d.seq(read_sample)?,
        start_t: d.f64()?,
        start_step: d.u64()?,
        drain_end: d.opt(Dec::f64)?,
        state_wall_seconds: d.f64()?,
    })
}

const PHASES: [Phase; 4] = [Phase::Relax, Phase::Inflate, Phase::Drain, Phase::Dry];

fn sample(e: &mut Enc, s: &Sample) {
    let Sample {
        t_s,
        step,
        phase,
        state,
        x_over_x0,
        cell,
        fluid_mass_kg,
        transferred_mass_kg,
        mean_pressure_pa,
        volume_m3,
        wall_area_m2,
        kinetic_energy_j,
        wall_rg_m,
        wall_radius_m,
        fluid_radius_m,
        hoop_model_n,
        hoop_theory_n,
        mce_percent,
        mce_wall_radius_percent,
        mce_prescribed_percent,
        mean_neighbours,
        min_neighbours,
        min_wall_fluid_over_r0,
        mean_h_m,
        fluid_volume_ratio,
        min_fluid_distance_m,
    } = s;
    e.f64(*t_s);
    e.u64(*step);
    e.u8(PHASES.iter().position(|p| p == phase).expect("a phase") as u8);
    e.usize(*state);
    e.f64(*x_over_x0);
    e.usize(*cell);
    for x in [
        fluid_mass_kg,
        transferred_mass_kg,
        mean_pressure_pa,
        volume_m3,
        wall_area_m2,
        kinetic_energy_j,
        wall_rg_m,
        wall_radius_m,
        fluid_radius_m,
        hoop_model_n,
        hoop_theory_n,
        mce_percent,
        mce_wall_radius_percent,
        mce_prescribed_percent,
        mean_neighbours,
    ] {
        e.f64(*x);
    }
    e.usize(*min_neighbours);
    for x in [
        min_wall_fluid_over_r0,
        mean_h_m,
        fluid_volume_ratio,
        min_fluid_distance_m,
    ] {
        e.f64(*x);
    }
}

fn read_sample(d: &mut Dec) -> Res<Sample> {
    Ok(Sample {
        t_s: d.f64()?,
        step: d.u64()?,
        phase: {
            let k = d.u8()? as usize;
            *PHASES.get(k).ok_or_else(|| format!("no phase {k}"))?
        },
        state: d.usize()?,
        x_over_x0: d.f64()?,
        cell: d.usize()?,
        fluid_mass_kg: d.f64()?,
        transferred_mass_kg: d.f64()?,
        mean_pressure_pa: d.f64()?,
        volume_m3: d.f64()?,
        wall_area_m2: d.f64()?,
        kinetic_energy_j: d.f64()?,
        wall_rg_m: d.f64()?,
        wall_radius_m: d.f64()?,
        fluid_radius_m: d.f64()?,
        hoop_model_n: d.f64()?,
        hoop_theory_n: d.f64()?,
        mce_percent: d.f64()?,
        mce_wall_radius_percent: d.f64()?,
        mce_prescribed_percent: d.f64()?,
        mean_neighbours: d.f64()?,
        min_neighbours: d.usize()?,
        min_wall_fluid_over_r0: d.f64()?,
        mean_h_m: d.f64()?,
        fluid_volume_ratio: d.f64()?,
        min_fluid_distance_m: d.f64()?,
    })
}
