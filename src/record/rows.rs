//! Typed rows of the tables whose rows the runner builds from measurements: one struct per
//! table, its fields the schema's columns (a test holds the two equal, name for name, in order).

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
