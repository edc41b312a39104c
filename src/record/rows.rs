//! Typed rows of the tables whose rows the runner builds from measurements: one struct per
//! table, its fields the schema's columns (a test holds the two equal, name for name, in order).

use crate::model::measure::morphometry::Descriptors;
use serde::Serialize;

/// One row of `states.parquet` (schemas::STATES): a cell in a dryness state, or with `cell`
/// null the aggregate's mean over its cells.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StateRow {
    pub run_id: String,
    pub state: u64,
    pub x_over_x0_target: f64,
    pub x_over_x0: Option<f64>,
    pub turgor_target_pa: f64,
    pub osmotic_pa: Option<f64>,
    pub cell: Option<u64>,
    pub area_m2: Option<f64>,
    pub perimeter_m: Option<f64>,
    pub diameter_m: Option<f64>,
    pub roundness: Option<f64>,
    pub area_ratio: Option<f64>,
    pub diameter_ratio: Option<f64>,
    pub roundness_ratio: Option<f64>,
    pub mce_percent: Option<f64>,
    pub mean_pressure_pa: Option<f64>,
    pub fluid_mass_kg: Option<f64>,
    pub transferred_mass_kg: Option<f64>,
    pub volume_m3: Option<f64>,
    pub wall_area_m2: Option<f64>,
    pub fluid_volume_ratio: Option<f64>,
    pub min_neighbours: Option<u64>,
    pub min_fluid_distance_m: Option<f64>,
    pub cavitated: bool,
    pub radial_spread: Option<f64>,
    pub dihedral_deviation_rad: Option<f64>,
    pub hull_area_ratio: Option<f64>,
    pub concave_fraction: Option<f64>,
    pub concave_fraction_ratio: Option<f64>,
    pub self_intersections: u64,
    pub steady: bool,
    pub time_to_steady_s: Option<f64>,
    pub t_s: f64,
    pub wall_seconds: f64,
}

/// One row of `shapes.parquet` (schemas::SHAPES): one outline of a cell in a state, or with
/// `cell` null the aggregate's mean over its cells. Every descriptor and its ratio to the fresh
/// state, in the order of `morphometry::Descriptors`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShapeRow {
    pub run_id: String,
    pub state: u64,
    pub x_over_x0_target: f64,
    pub x_over_x0: Option<f64>,
    pub cell: Option<u64>,
    pub outline: &'static str,
    pub area_m2: f64,
    pub perimeter_m: f64,
    pub equivalent_diameter_m: f64,
    pub feret_m: f64,
    pub min_feret_m: f64,
    pub major_m: f64,
    pub minor_m: f64,
    pub aspect_ratio: f64,
    pub circularity: f64,
    pub roundness: f64,
    pub solidity: f64,
    pub compactness: f64,
    pub area_ratio: f64,
    pub perimeter_ratio: f64,
    pub equivalent_diameter_ratio: f64,
    pub feret_ratio: f64,
    pub min_feret_ratio: f64,
    pub major_ratio: f64,
    pub minor_ratio: f64,
    pub aspect_ratio_ratio: f64,
    pub circularity_ratio: f64,
    pub roundness_ratio: f64,
    pub solidity_ratio: f64,
    pub compactness_ratio: f64,
}

impl ShapeRow {
    /// The row of descriptors `d` whose fresh-state values are `d0`.
    pub fn new(id: ShapeId, d: &Descriptors, d0: &Descriptors) -> ShapeRow {
        let r = d.ratio_to(d0);
        ShapeRow {
            run_id: id.run_id.to_string(),
            state: id.state,
            x_over_x0_target: id.x_over_x0_target,
            x_over_x0: id.x_over_x0,
            cell: id.cell,
            outline: id.outline,
            area_m2: d.area,
            perimeter_m: d.perimeter,
            equivalent_diameter_m: d.equivalent_diameter,
            feret_m: d.feret,
            min_feret_m: d.min_feret,
            major_m: d.major,
            minor_m: d.minor,
            aspect_ratio: d.aspect_ratio,
            circularity: d.circularity,
            roundness: d.roundness,
            solidity: d.solidity,
            compactness: d.compactness,
            area_ratio: r.area,
            perimeter_ratio: r.perimeter,
            equivalent_diameter_ratio: r.equivalent_diameter,
            feret_ratio: r.feret,
            min_feret_ratio: r.min_feret,
            major_ratio: r.major,
            minor_ratio: r.minor,
            aspect_ratio_ratio: r.aspect_ratio,
            circularity_ratio: r.circularity,
            roundness_ratio: r.roundness,
            solidity_ratio: r.solidity,
            compactness_ratio: r.compactness,
        }
    }

    /// The aggregate's row over its cells' rows of one state and outline: every number the
    /// mean in cell order (a ratio too: the mean of the cells' ratios), `cell` null.
    pub fn mean_of(cells: &[ShapeRow]) -> ShapeRow {
        let n = cells.len() as f64;
        let mean = |f: fn(&ShapeRow) -> f64| cells.iter().map(f).sum::<f64>() / n;
        let x: Option<Vec<f64>> = cells.iter().map(|r| r.x_over_x0).collect();
        let first = &cells[0];
        ShapeRow {
            run_id: first.run_id.clone(),
            state: first.state,
            x_over_x0_target: first.x_over_x0_target,
            x_over_x0: x.map(|x| x.iter().sum::<f64>() / n),
            cell: None,
            outline: first.outline,
            area_m2: mean(|r| r.area_m2),
            perimeter_m: mean(|r| r.perimeter_m),
            equivalent_diameter_m: mean(|r| r.equivalent_diameter_m),
            feret_m: mean(|r| r.feret_m),
            min_feret_m: mean(|r| r.min_feret_m),
            major_m: mean(|r| r.major_m),
            minor_m: mean(|r| r.minor_m),
            aspect_ratio: mean(|r| r.aspect_ratio),
            circularity: mean(|r| r.circularity),
            roundness: mean(|r| r.roundness),
            solidity: mean(|r| r.solidity),
            compactness: mean(|r| r.compactness),
            area_ratio: mean(|r| r.area_ratio),
            perimeter_ratio: mean(|r| r.perimeter_ratio),
            equivalent_diameter_ratio: mean(|r| r.equivalent_diameter_ratio),
            feret_ratio: mean(|r| r.feret_ratio),
            min_feret_ratio: mean(|r| r.min_feret_ratio),
            major_ratio: mean(|r| r.major_ratio),
            minor_ratio: mean(|r| r.minor_ratio),
            aspect_ratio_ratio: mean(|r| r.aspect_ratio_ratio),
            circularity_ratio: mean(|r| r.circularity_ratio),
            roundness_ratio: mean(|r| r.roundness_ratio),
            solidity_ratio: mean(|r| r.solidity_ratio),
            compactness_ratio: mean(|r| r.compactness_ratio),
        }
    }
}

/// What names a [`ShapeRow`]: the run, the state, the cell and the outline.
#[derive(Clone, Copy, Debug)]
pub struct ShapeId<'a> {
    pub run_id: &'a str,
    pub state: u64,
    pub x_over_x0_target: f64,
    pub x_over_x0: Option<f64>,
    pub cell: Option<u64>,
    pub outline: &'static str,
}

impl StateRow {
    /// The aggregate's row over its cells' rows (all of one state): numbers averaged in cell
    /// order (null if any is), flags any, self-intersections summed, the neighbour count the
    /// least; `cell` null.
    pub fn mean_of(cells: &[StateRow]) -> StateRow {
        let first = &cells[0];
        let mean = |f: fn(&StateRow) -> Option<f64>| -> Option<f64> {
            let xs: Option<Vec<f64>> = cells.iter().map(f).collect();
            xs.map(|xs| xs.iter().sum::<f64>() / xs.len() as f64)
        };
        StateRow {
            run_id: first.run_id.clone(),
            state: first.state,
            x_over_x0_target: first.x_over_x0_target,
            x_over_x0: mean(|r| r.x_over_x0),
            turgor_target_pa: first.turgor_target_pa,
            osmotic_pa: first.osmotic_pa,
            cell: None,
            area_m2: mean(|r| r.area_m2),
            perimeter_m: mean(|r| r.perimeter_m),
            diameter_m: mean(|r| r.diameter_m),
            roundness: mean(|r| r.roundness),
            area_ratio: mean(|r| r.area_ratio),
            diameter_ratio: mean(|r| r.diameter_ratio),
            roundness_ratio: mean(|r| r.roundness_ratio),
            mce_percent: mean(|r| r.mce_percent),
            mean_pressure_pa: mean(|r| r.mean_pressure_pa),
            fluid_mass_kg: mean(|r| r.fluid_mass_kg),
            transferred_mass_kg: mean(|r| r.transferred_mass_kg),
            volume_m3: mean(|r| r.volume_m3),
            wall_area_m2: mean(|r| r.wall_area_m2),
            fluid_volume_ratio: mean(|r| r.fluid_volume_ratio),
            min_neighbours: cells.iter().filter_map(|r| r.min_neighbours).min(),
            min_fluid_distance_m: mean(|r| r.min_fluid_distance_m),
            cavitated: cells.iter().any(|r| r.cavitated),
            radial_spread: mean(|r| r.radial_spread),
            dihedral_deviation_rad: mean(|r| r.dihedral_deviation_rad),
            hull_area_ratio: mean(|r| r.hull_area_ratio),
            concave_fraction: mean(|r| r.concave_fraction),
            concave_fraction_ratio: mean(|r| r.concave_fraction_ratio),
            self_intersections: cells.iter().map(|r| r.self_intersections).sum(),
            steady: first.steady,
            time_to_steady_s: first.time_to_steady_s,
            t_s: first.t_s,
            wall_seconds: first.wall_seconds,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys<T: Serialize>(row: &T) -> Vec<String> {
        match serde_json::to_value(row).unwrap() {
            serde_json::Value::Object(m) => m.keys().cloned().collect(),
            _ => panic!("a row is an object"),
        }
    }

    pub(crate) fn row(cell: u64, area: f64) -> StateRow {
        StateRow {
            run_id: "r".into(),
            state: 1,
            x_over_x0_target: 0.5,
            x_over_x0: Some(0.5),
            turgor_target_pa: 1e5,
            osmotic_pa: None,
            cell: Some(cell),
            area_m2: Some(area),
            perimeter_m: Some(1.0),
            diameter_m: Some(1.0),
            roundness: Some(1.0),
            area_ratio: Some(1.0),
            diameter_ratio: Some(1.0),
            roundness_ratio: Some(1.0),
            mce_percent: None,
            mean_pressure_pa: Some(1.0),
            fluid_mass_kg: Some(1.0),
            transferred_mass_kg: Some(1.0),
            volume_m3: Some(1.0),
            wall_area_m2: Some(1.0),
            fluid_volume_ratio: Some(1.0),
            min_neighbours: Some(10 + cell),
            min_fluid_distance_m: Some(1.0),
            cavitated: cell == 1,
            radial_spread: Some(1.0),
            dihedral_deviation_rad: Some(1.0),
            hull_area_ratio: Some(1.0),
            concave_fraction: Some(1.0),
            concave_fraction_ratio: Some(1.0),
            self_intersections: cell,
            steady: true,
            time_to_steady_s: None,
            t_s: 1.0,
            wall_seconds: 1.0,
        }
    }

    #[test]
    fn state_rows_are_the_states_schema() {
        let mut names: Vec<String> = super::super::schemas::STATES
            .iter()
            .map(|c| c.name.to_string())
            .collect();
        let mut got = keys(&row(0, 1.0));
        names.sort();
        got.sort();
        assert_eq!(got, names);
    }

    #[test]
    fn shape_rows_are_the_shapes_schema() {
        let d = Descriptors {
            area: 2.0,
            ..Descriptors::default()
        };
        let id = ShapeId {
            run_id: "r",
            state: 0,
            x_over_x0_target: 1.0,
            x_over_x0: Some(1.0),
            cell: Some(0),
            outline: "section_z",
        };
        let mut names: Vec<String> = super::super::schemas::SHAPES
            .iter()
            .map(|c| c.name.to_string())
            .collect();
        let mut got = keys(&ShapeRow::new(id, &d, &d));
        names.sort();
        got.sort();
        assert_eq!(got, names);
        // a ratio to a zero fresh value reads 0; to itself 1
        let row = ShapeRow::new(id, &d, &d);
        assert_eq!((row.area_ratio, row.feret_ratio), (1.0, 0.0));
    }

    #[test]
    fn an_aggregate_row_averages_numbers_and_pools_flags_and_counts() {
        let cells = [row(0, 1.0), row(1, 2.0), row(2, 4.0)];
        let m = StateRow::mean_of(&cells);
        assert_eq!(m.cell, None);
        assert_eq!(m.area_m2, Some(7.0 / 3.0));
        assert_eq!(m.mce_percent, None);
        assert_eq!(m.min_neighbours, Some(10));
        assert!(m.cavitated);
        assert_eq!(m.self_intersections, 3);
        let mut one_null = cells.clone();
        one_null[2].area_m2 = None;
        assert_eq!(StateRow::mean_of(&one_null).area_m2, None);
    }
}
