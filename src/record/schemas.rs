//! The documented schemas of every Parquet file a run writes. docs/outputs.md's column reference
//! is these tables as `harness schema` prints them.

use super::table::{ColumnDoc, Kind, columns};

/// `series.parquet`: the time series, one row per sample and cell.
pub const SERIES: &[ColumnDoc] = columns! {
    "run_id" Str "-" "run id";
    "t_s" F64 "s" "simulated time";
    "step" U64 "-" "time step";
    "phase" Str "-" "relax (flux off), inflate, drain (towards a dryness state) or dry (a dryness state relaxing)";
    "state" U64 "-" "dryness state index (0 = inflation and the fresh state)";
    "x_over_x0" F64 "-" "X/X0 the wall contraction sees (mean M / M_fresh over the cells)";
    "cell" U64 "-" "cell index";
    "fluid_mass_kg" F64 "kg" "fluid mass of the cell";
    "transferred_mass_kg" F64 "kg" "mass that crossed the wall so far";
    "mean_pressure_pa" F64 "Pa" "mass-weighted mean fluid pressure";
    "volume_m3" F64 "m^3" "volume enclosed by the wall";
    "wall_area_m2" F64 "m^2" "wall surface area";
    "kinetic_energy_j" F64 "J" "kinetic energy of all particles";
    "wall_rg_m" F64 "m" "radius of gyration of the wall";
    "wall_radius_m" F64 "m" "mean distance of wall particles from their centroid";
    "fluid_radius_m" F64 "m" "fluid boundary radius R_f (outermost 10 % of fluid)";
    "hoop_model_n" F64 "N" "spring force across the equatorial planes (mean of x, y, z)";
    "hoop_theory_n" F64 "N" "P pi R_f^2";
    "mce_percent" F64 "%" "model consistency error (headline)";
    "mce_wall_radius_percent" F64 "%" "MCE with the wall radius";
    "mce_prescribed_percent" F64 "%" "MCE with the prescribed turgor";
    "mean_neighbours" F64 "-" "mean fluid neighbours within 2h";
    "min_neighbours" U64 "-" "fewest fluid neighbours of any fluid particle";
    "min_wall_fluid_over_r0" F64 "-" "closest wall-fluid distance / r_0";
    "mean_h_m" F64 "m" "mean smoothing length";
    "fluid_volume_ratio" F64 "-" "fluid volume sum(m/rho) over the volume the wall encloses (cavitation: well below 1)";
    "min_fluid_distance_m" F64 "m" "smallest fluid-fluid distance (particles pairing up when the fluid cavitates)";
};

/// `states.parquet`: one row per (dryness state, cell) at steady state.
pub const STATES: &[ColumnDoc] = columns! {
    "run_id" Str "-" "run id";
    "state" U64 "-" "dryness state index (0 = fresh)";
    "x_over_x0_target" F64 "-" "target moisture content X/X0 of the state";
    "x_over_x0" F64 "-" "achieved X/X0 = M / M_fresh (window mean of M)";
    "turgor_target_pa" F64 "Pa" "prescribed turgor P_T(X) = P_T0 X/X0";
    "osmotic_pa" F64 "Pa" "osmotic pressure pi(X) of the osmotic protocol (null under prescribed_mass)";
    "cell" U64 "-" "cell index (null: the aggregate's mean over its cells)";
    "area_m2" F64 "m^2" "projected silhouette area A (mean of x, y, z views)";
    "perimeter_m" F64 "m" "silhouette perimeter P";
    "diameter_m" F64 "m" "equivalent diameter D = sqrt(4A/pi)";
    "roundness" F64 "-" "R = 4 pi A / P^2";
    "area_ratio" F64 "-" "A/A0 (the cell's fresh state = 1)";
    "diameter_ratio" F64 "-" "D/D0";
    "roundness_ratio" F64 "-" "R/R0";
    "mce_percent" F64 "%" "MCE, mean over the last steady window";
    "mean_pressure_pa" F64 "Pa" "mean fluid pressure, window mean";
    "fluid_mass_kg" F64 "kg" "fluid mass, window mean";
    "transferred_mass_kg" F64 "kg" "mass that crossed the wall since t = 0 (M = M(0) + this)";
    "volume_m3" F64 "m^3" "enclosed volume, window mean";
    "wall_area_m2" F64 "m^2" "wall surface area, window mean";
    "fluid_volume_ratio" F64 "-" "smallest fluid/wall volume ratio in the window (cavitation indicator)";
    "min_neighbours" U64 "-" "fewest fluid neighbours of any particle in the window (cavitation indicator)";
    "min_fluid_distance_m" F64 "m" "smallest fluid-fluid distance in the window (cavitation indicator)";
    "cavitated" Bool "-" "fluid_volume_ratio below cavitation-volume-ratio or min_neighbours below cavitation-min-neighbours";
    "radial_spread" F64 "-" "wrinkling: sigma_r / R of the wall vertices about their centroid";
    "dihedral_deviation_rad" F64 "rad" "wrinkling: mean |phi - phi_0| of the dihedrals";
    "hull_area_ratio" F64 "-" "wrinkling: wall area / area of the convex hull of its vertices";
    "concave_fraction" F64 "-" "wrinkling: fraction of edges that are valleys seen from outside";
    "concave_fraction_ratio" F64 "-" "concave_fraction relative to the cell's fresh state";
    "self_intersections" U64 "-" "bonds passing through a triangle of the same wall (0 unless folds cross)";
    "steady" Bool "-" "whether the steady-state test passed";
    "time_to_steady_s" F64 "s" "simulated time the state took to become steady, drain included (null: never)";
    "t_s" F64 "s" "simulated time at the measurement";
    "wall_seconds" F64 "s" "wall-clock time of the run up to this state";
};

/// `shapes.parquet`: ImageJ's descriptors (docs/model.md 3.1.1) of every outline of every cell in
/// every measured state; one row per (state, cell, outline), and for an aggregate a row per
/// (state, outline) with `cell` null holding the mean over the cells.
pub const SHAPES: &[ColumnDoc] = columns! {
    "run_id" Str "-" "run id";
    "state" U64 "-" "dryness state index (0 = fresh)";
    "x_over_x0_target" F64 "-" "target moisture content X/X0 of the state";
    "x_over_x0" F64 "-" "achieved X/X0 (as in states.parquet)";
    "cell" U64 "-" "cell index (null: the aggregate's mean over its cells)";
    "outline" Str "-" "projection_x, projection_y, projection_z (the silhouette along that axis) or section_x, section_y, section_z (the cut through the wall's centroid normal to that axis)";
    "area_m2" F64 "m^2" "Area A";
    "perimeter_m" F64 "m" "Perimeter P (marching-squares contour)";
    "equivalent_diameter_m" F64 "m" "sqrt(4A/pi)";
    "feret_m" F64 "m" "Feret: largest caliper width";
    "min_feret_m" F64 "m" "MinFeret: smallest caliper width";
    "major_m" F64 "m" "Major axis of the ellipse with the outline's second moments and area";
    "minor_m" F64 "m" "Minor axis of that ellipse";
    "aspect_ratio" F64 "-" "AR = Major / Minor";
    "circularity" F64 "-" "Circ. = 4 pi A / P^2 (states.parquet's roundness, per outline)";
    "roundness" F64 "-" "Round = 4 A / (pi Major^2) (ImageJ)";
    "solidity" F64 "-" "Solidity = A / convex-hull area";
    "compactness" F64 "-" "sqrt(4A/pi) / Major";
    "area_ratio" F64 "-" "A over the same cell's and outline's fresh A (0 where that is 0)";
    "perimeter_ratio" F64 "-" "P / P0";
    "equivalent_diameter_ratio" F64 "-" "equivalent diameter over the fresh one";
    "feret_ratio" F64 "-" "Feret / Feret0";
    "min_feret_ratio" F64 "-" "MinFeret / MinFeret0";
    "major_ratio" F64 "-" "Major / Major0";
    "minor_ratio" F64 "-" "Minor / Minor0";
    "aspect_ratio_ratio" F64 "-" "AR / AR0";
    "circularity_ratio" F64 "-" "Circ. / Circ.0";
    "roundness_ratio" F64 "-" "Round / Round0";
    "solidity_ratio" F64 "-" "Solidity / Solidity0";
    "compactness_ratio" F64 "-" "compactness over the fresh one";
};

/// `frames.parquet`: particle frames; the optional columns are present only when asked for.
pub const FRAMES: &[ColumnDoc] = columns! {
    "run_id" Str "-" "run id";
    "frame" U64 "-" "frame index";
    "t_s" F64 "s" "simulated time of the frame";
    "particle" U64 "-" "particle index within its kind";
    "cell" U64 "-" "cell index";
    "kind" Str "-" "wall or fluid";
    "x_m" F64 "m" "position x";
    "y_m" F64 "m" "position y";
    "z_m" F64 "m" "position z";
};

/// Optional frame columns, by the recording field that asks for them.
pub const FRAME_FIELDS: &[(&str, &[ColumnDoc])] = &[
    (
        "velocity",
        columns! {
            "vx_m_s" F64 "m/s" "velocity x";
            "vy_m_s" F64 "m/s" "velocity y";
            "vz_m_s" F64 "m/s" "velocity z";
        },
    ),
    (
        "density",
        columns! { "rho_kg_m3" F64 "kg/m^3" "SPH density (fluid; null for wall)"; },
    ),
    (
        "pressure",
        columns! { "p_pa" F64 "Pa" "EOS pressure (fluid; null for wall)"; },
    ),
    ("mass", columns! { "m_kg" F64 "kg" "particle mass"; }),
    (
        "smoothing_length",
        columns! { "h_m" F64 "m" "smoothing length (fluid; null for wall)"; },
    ),
];

/// The fixed columns of `plan.parquet` (then one `p_<key>` column per parameter, `-` as `_`,
/// typed float64, uint64, bool or string as the parameter is).
pub const PLAN: &[ColumnDoc] = columns! {
    "run_id" Str "-" "run id";
    "label" Str "-" "readable label: the axis values of the run";
    "scene" Str "-" "scene";
    "protocol" Str "-" "protocol";
    "material" Str "-" "material parameter set";
    "ablation" Str "-" "ablation name (null when the grid has none)";
    "varying" Str "-" "axis=value pairs of the run, space separated";
};

/// The kind of the `p_<key>` column of a parameter: a list is its text.
pub fn param_kind(value_text: &str, choices: &[&str], list: bool) -> Kind {
    if list {
        Kind::Str
    } else if choices == ["true", "false"] {
        Kind::Bool
    } else if !choices.is_empty() {
        Kind::Str
    } else if value_text.contains(['e', '.']) {
        Kind::F64
    } else {
        Kind::U64
    }
}

/// Markdown table of a schema.
pub fn markdown(schema: &[ColumnDoc]) -> String {
    let mut s = String::from("| column | type | unit | meaning |\n|---|---|---|---|\n");
    for c in schema {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            c.name,
            c.kind.name(),
            c.unit,
            c.doc
        ));
    }
    s
}

/// What `harness schema` prints: every Parquet file's columns (the generated tables of
/// docs/outputs.md).
pub fn reference_markdown() -> String {
    let mut text = String::new();
    for (name, schema) in [
        ("series.parquet", SERIES),
        ("states.parquet", STATES),
        ("shapes.parquet", SHAPES),
        ("frames.parquet", FRAMES),
        ("plan.parquet", PLAN),
    ] {
        text.push_str(&format!("#### `{name}`\n\n{}\n", markdown(schema)));
        if name == "frames.parquet" {
            text.push_str(
                "Optional frame columns, present when `recording.fields` asks for them:\n\n",
            );
            let all: Vec<_> = FRAME_FIELDS
                .iter()
                .flat_map(|(_, c)| c.iter().copied())
                .collect();
            text.push_str(&markdown(&all));
            text.push('\n');
        }
    }
    text
}
