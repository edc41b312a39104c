//! Every way a manifest can be wrong is reported with its key, line and column (docs/manifests.md:
//! "every problem is reported at once as `file:line:column: `key`: message`").
//!
//! `BAD` lists every file of tests/manifests/ with every diagnostic it must give, no more and no
//! fewer. `SITES` lists every place in src/manifest/*.rs that makes a diagnostic (each call of
//! `.err(` and each `Diag { .. }` built outside the two `err` functions), named by its function
//! and a fragment of its source text, with the diagnostics that prove a bad manifest reaches it.
//! `every_error_site_is_listed_and_reached` reads the sources, so a new error site that no entry
//! covers fails the suite until a bad manifest reaches it (or it is listed as unreachable, with
//! the reason).

use cellsph::manifest::raw::RawManifest;
use cellsph::manifest::{self, At, Diag};
use std::path::{Path, PathBuf};

/// (line, column, key, a fragment of the message)
type Expected = (usize, usize, &'static str, &'static str);

/// Every bad manifest under tests/manifests/ and every diagnostic it gives.
const BAD: &[(&str, &[Expected])] = &[
    (
        "bad_syntax.toml",
        &[(3, 6, "base", "TOML syntax: unclosed table, expected `]`")],
    ),
    (
        "bad_types_top.toml",
        &[
            (1, 1, "name", "missing: every manifest names its experiment"),
            (1, 8, "name", "expected a string, found integer"),
            (2, 15, "description", "expected a string, found array"),
            (3, 8, "base", "expected a table, found integer"),
            (4, 13, "recording", "expected a table, found string"),
            (5, 8, "grid", "expected a table, found float"),
        ],
    ),
    (
        "bad_types_base.toml",
        &[
            (3, 9, "base.scene", "expected a string, found integer"),
            (4, 12, "base.protocol", "expected a string, found boolean"),
            (5, 12, "base.material", "expected a string, found array"),
            (6, 10, "base.params", "expected a table, found integer"),
            (
                7,
                1,
                "base.colour",
                "unknown key; expected one of: scene, protocol, material, params",
            ),
        ],
    ),
    (
        "bad_types_params.toml",
        &[
            (
                3,
                10,
                "base.params.n-wall",
                "expected a number, string or boolean, found array",
            ),
            (
                4,
                11,
                "base.params.n-fluid",
                "expected a number, string or boolean, found table",
            ),
            (5, 6, "base.params.dt", "`inf` is not a finite number"),
            (
                6,
                11,
                "base.params.wc-seed",
                "integer `7FFFFFFFFFFFFFFFF` out of range",
            ),
        ],
    ),
    (
        "bad_types_recording.toml",
        &[
            (
                3,
                9,
                "recording.every",
                "expected an integer number of steps, found string",
            ),
            (4, 10, "recording.frames", "expected an array, found string"),
            (5, 10, "recording.fields", "expected an array, found string"),
            (
                6,
                1,
                "recording.often",
                "unknown key; expected one of: every, frames, fields",
            ),
        ],
    ),
    (
        "bad_types_recording_items.toml",
        &[
            (
                3,
                9,
                "recording.every",
                "expected a number, string or boolean, found array",
            ),
            (
                4,
                20,
                "recording.frames",
                "expected a number, string or boolean, found array",
            ),
            (
                5,
                23,
                "recording.fields",
                "expected a string, found integer",
            ),
        ],
    ),
    (
        "bad_recording_every_float.toml",
        &[(
            3,
            9,
            "recording.every",
            "expected an integer number of steps, found float",
        )],
    ),
    (
        "bad_recording_values.toml",
        &[
            (3, 9, "recording.every", "must be at least 1 step"),
            (
                4,
                20,
                "recording.frames",
                "a frame time is \"start\", \"end\", \"states\" or a time >= 0 in s",
            ),
            (
                4,
                24,
                "recording.frames",
                "a frame time is \"start\", \"end\", \"states\" or a time >= 0 in s",
            ),
            (
                4,
                33,
                "recording.frames",
                "`later` is not \"start\", \"end\", \"states\" or a time >= 0 (s, or e.g. \"5 us\")",
            ),
            (4, 42, "recording.frames", "`5 kg` is not \"start\""),
            (4, 50, "recording.frames", "`5us` is not \"start\""),
            (
                4,
                57,
                "recording.frames",
                "a frame time is \"start\", \"end\", \"states\" or a time >= 0 in s",
            ),
            (5, 23, "recording.fields", "listed twice"),
            (
                5,
                35,
                "recording.fields",
                "unknown field `colour`; expected one of: velocity, density, pressure, mass, smoothing_length",
            ),
        ],
    ),
    (
        "bad_types_grid.toml",
        &[
            (3, 11, "grid.product", "expected a table, found integer"),
            (4, 7, "grid.zip", "expected an array, found table"),
            (5, 13, "grid.ablations", "expected a table, found array"),
            (6, 9, "grid.cases", "expected a table, found string"),
            (7, 11, "grid.exclude", "expected an array, found integer"),
            (
                8,
                1,
                "grid.sweep",
                "unknown key; expected one of: product, zip, ablations, cases, exclude, max-runs",
            ),
            (
                9,
                12,
                "grid.max-runs",
                "expected a number, string or boolean, found array",
            ),
        ],
    ),
    (
        "bad_types_grid_items.toml",
        &[
            (3, 8, "grid.zip", "expected a table, found integer"),
            // a follow-on of the next one: the axis had a value, of the wrong type
            (3, 13, "grid.zip.n-wall", "an axis needs at least one value"),
            (
                3,
                23,
                "grid.zip.n-wall",
                "expected a number, string or boolean, found array",
            ),
            (
                3,
                41,
                "grid.zip.n-fluid",
                "expected an array, found integer",
            ),
            (4, 12, "grid.exclude", "expected a table, found string"),
            (
                4,
                40,
                "grid.exclude.wc-seed",
                "expected a number, string or boolean, found array",
            ),
            (
                6,
                16,
                "grid.product.permeability",
                "expected an array, found float",
            ),
            (
                7,
                1,
                "grid.product.viscosity",
                "an axis needs at least one value",
            ),
            (
                7,
                14,
                "grid.product.viscosity",
                "expected a number, string or boolean, found array",
            ),
            (
                9,
                8,
                "grid.ablations.full",
                "expected an array, found string",
            ),
            (
                10,
                9,
                "grid.ablations.some",
                "expected a string, found integer",
            ),
            (12, 9, "grid.cases.stiff", "expected a table, found integer"),
            (
                14,
                10,
                "grid.cases.soft.n-wall",
                "expected a number, string or boolean, found array",
            ),
        ],
    ),
    (
        "bad_grid_axes.toml",
        &[
            (
                3,
                20,
                "grid.product.scene",
                "expected one of: single, pair, quad",
            ),
            (
                3,
                30,
                "grid.product.scene",
                "expected one of: single, pair, quad",
            ),
            (
                4,
                1,
                "grid.product.no-such",
                "unknown parameter (see `harness params`)",
            ),
            (
                5,
                21,
                "grid.product.max-time",
                "unit `kPa` does not fit this parameter (its unit is s)",
            ),
            (
                8,
                1,
                "grid.zip.wc_seed",
                "this parameter already varies on another axis",
            ),
            (9, 1, "grid.zip", "an empty zip group"),
            (
                10,
                1,
                "grid.zip",
                "axes that vary together need equal lengths: `n-fluid` has 1, `n-wall` has 2",
            ),
            (
                14,
                1,
                "grid.zip.colour",
                "unknown parameter (see `harness params`)",
            ),
        ],
    ),
    (
        "bad_ablations.toml",
        &[(
            4,
            25,
            "grid.ablations.no-colour",
            "unknown force term `colour`; expected one of: ",
        )],
    ),
    (
        "bad_cases_entries.toml",
        &[
            (
                3,
                9,
                "grid.cases.a.scene",
                "expected one of: single, pair, quad",
            ),
            (
                4,
                12,
                "grid.cases.a.protocol",
                "expected one of: inflation, drying",
            ),
            (
                5,
                13,
                "grid.cases.a.viscosity",
                "parameter `viscosity`: `fast` is not a number",
            ),
            (
                6,
                6,
                "grid.cases.a.dt",
                "unit `um` does not fit this parameter (its unit is s)",
            ),
        ],
    ),
    (
        "bad_case.toml",
        &[
            (
                5,
                1,
                "grid.cases.a.permeability",
                "already an axis of this grid: a case may not set it too",
            ),
            (
                7,
                9,
                "grid.cases.b.scene",
                "expected one of: single, pair, quad",
            ),
            (
                8,
                1,
                "grid.cases.b.no-such",
                "unknown parameter (see `harness params`)",
            ),
        ],
    ),
    (
        "bad_case_scene_axis.toml",
        &[(
            6,
            1,
            "grid.cases.quad.scene",
            "the scene is an axis of this grid: a case may not set it too",
        )],
    ),
    (
        "bad_exclude.toml",
        &[
            (
                8,
                9,
                "grid.exclude.scene",
                "the scene is not an axis of this grid",
            ),
            (
                9,
                8,
                "grid.exclude.case",
                "not the name of a case in [grid.cases]",
            ),
            (
                10,
                12,
                "grid.exclude.ablation",
                "not the name of an ablation in [grid.ablations]",
            ),
            (11, 1, "grid.exclude.no-such", "unknown parameter"),
            (
                12,
                1,
                "grid.exclude.viscosity",
                "not an axis of this grid: exclusions match axis values",
            ),
            (
                13,
                16,
                "grid.exclude.permeability",
                "parameter `permeability`: `fast` is not a number",
            ),
        ],
    ),
    (
        "bad_exclude_unused.toml",
        &[
            (4, 1, "grid.exclude", "matches no run of the grid"),
            // an empty exclusion matches nothing either
            (6, 1, "grid.exclude", "matches no run of the grid"),
        ],
    ),
    (
        "bad_no_runs_left.toml",
        &[(1, 1, "grid", "the grid has no runs left")],
    ),
    (
        "bad_name.toml",
        &[(
            1,
            8,
            "name",
            "use letters, digits, '-', '_' or '.' (it names the output folder)",
        )],
    ),
    (
        "bad_duplicate_key.toml",
        &[(4, 1, "base.params.n-wall", "TOML syntax: duplicate key")],
    ),
    (
        "bad_base_dt.toml",
        &[(
            3,
            6,
            "base.params.dt",
            "parameter `dt` must be finite and > 0 (got -4e-9)",
        )],
    ),
    (
        "bad_name_dots.toml",
        &[(
            1,
            8,
            "name",
            "may not start with '.' (`.` and `..` would name a folder outside",
        )],
    ),
    (
        "bad_grid_too_large.toml",
        &[(
            1,
            1,
            "grid",
            "the grid would have 125000 runs (50 x 50 x 50), above the limit of 100000; \
             `grid.max-runs` raises it (up to 1000000)",
        )],
    ),
    (
        "bad_max_runs.toml",
        &[(
            3,
            12,
            "grid.max-runs",
            "must be an integer in 1..=1000000 (got 0)",
        )],
    ),
    (
        "bad_max_runs_float.toml",
        &[(
            3,
            12,
            "grid.max-runs",
            "expected an integer number of runs, found float",
        )],
    ),
    (
        "bad_limits.toml",
        &[
            (
                3,
                10,
                "base.params.n-wall",
                "parameter `n-wall`: 2000000000 particles is above the limit of 5000000",
            ),
            (
                4,
                21,
                "base.params.silhouette-pixels",
                "parameter `silhouette-pixels`: 4001 pixels per radius is above the limit of 4000",
            ),
            (
                5,
                14,
                "base.params.wc-patches",
                "parameter `wc-patches`: 10001 caps is above the limit of 10000",
            ),
        ],
    ),
    (
        "bad_scene_pairs.toml",
        &[(
            5,
            11,
            "base.params.n-fluid",
            "fluid neighbour pairs in the scene",
        )],
    ),
    (
        "bad_name_missing.toml",
        &[(1, 1, "name", "missing: every manifest names its experiment")],
    ),
    (
        "bad_base_names.toml",
        &[
            (
                3,
                12,
                "base.protocol",
                "unknown protocol `dry`; expected one of: inflation, drying",
            ),
            (
                4,
                12,
                "base.material",
                "unknown material `pear`; expected one of: apple, or a material file ending in `.toml`; \
                 only `apple` has published parameters",
            ),
        ],
    ),
    (
        "bad_unknown_scene.toml",
        &[(
            3,
            9,
            "base.scene",
            "unknown scene `triple`; expected one of: single, pair, quad",
        )],
    ),
    (
        "bad_units.toml",
        &[
            (
                3,
                6,
                "base.params.dt",
                "unit `um` does not fit this parameter (its unit is s)",
            ),
            (
                4,
                20,
                "base.params.smoothing-length",
                "unit `furlong` does not fit this parameter (its unit is m)",
            ),
        ],
    ),
    (
        "bad_wrong_type.toml",
        &[(
            3,
            10,
            "base.params.n-wall",
            "parameter `n-wall`: `many` is not a non-negative integer",
        )],
    ),
    (
        "bad_unknown_key.toml",
        &[(
            4,
            1,
            "base.sceen",
            "unknown key; expected one of: scene, protocol, material, params",
        )],
    ),
    (
        "bad_many.toml",
        &[
            (
                3,
                1,
                "colour",
                "unknown key; expected one of: name, description, base, recording, grid",
            ),
            (
                5,
                1,
                "base.params.no-such-parameter",
                "unknown parameter (see `harness params`)",
            ),
            (
                6,
                10,
                "base.params.kernel",
                "parameter `kernel`: `gaussian` is not one of: cubic_spline, wendland",
            ),
            (
                8,
                25,
                "grid.product.permeability",
                "parameter `permeability`: `fast` is not a number",
            ),
        ],
    ),
    (
        "bad_empty_axis.toml",
        &[(
            3,
            1,
            "grid.product.permeability",
            "an axis needs at least one value",
        )],
    ),
    (
        "bad_duplicate_run.toml",
        &[(
            3,
            29,
            "grid",
            "duplicate run: smoothing-length=6.8e-6 is the same run as smoothing-length=6.8e-6",
        )],
    ),
    (
        "bad_out_of_range.toml",
        &[(
            6,
            13,
            "grid",
            "in the run dt=-1e-9: parameter `dt` must be finite and > 0 (got -1e-9)",
        )],
    ),
    (
        "bad_invalid_in_grid.toml",
        &[
            // at the bad dt of each run that has it
            (
                3,
                13,
                "grid",
                "in the run dt=-1e-9 wc-seed=1: parameter `dt` must be finite and > 0",
            ),
            (
                3,
                13,
                "grid",
                "in the run dt=-1e-9 wc-seed=2: parameter `dt` must be finite and > 0",
            ),
        ],
    ),
    (
        "bad_base_invalid.toml",
        &[
            // at the value that breaks the rule, once for the grid
            (
                3,
                10,
                "base.params.n-wall",
                "parameter `n-wall` must be >= 12 (got 5)",
            ),
            (
                4,
                9,
                "base.params.lj-n1",
                "parameters `lj-n1` > `lj-n2` > 0 required (got 2, 6)",
            ),
        ],
    ),
];

fn manifests_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/manifests")
}

/// The diagnostics of one bad manifest, or what is wrong when it loads.
fn diags_of(file: &str) -> Result<Vec<Diag>, String> {
    match manifest::load(&manifests_dir().join(file)) {
        Ok(exp) => Err(format!(
            "{file}: loads ({} runs: {}); it should not",
            exp.runs.len(),
            exp.runs
                .iter()
                .map(|r| format!("{} {}", r.scene.name(), r.label))
                .collect::<Vec<_>>()
                .join(", ")
        )),
        Err(d) => Ok(d),
    }
}

/// Checks that `diags` are exactly `expected` (in any order), each at its line and column.
fn check(what: &str, diags: &[Diag], expected: &[Expected]) -> Vec<String> {
    let mut problems = Vec::new();
    let mut used = vec![false; diags.len()];
    for &(line, col, key, says) in expected {
        let hit = diags.iter().enumerate().position(|(i, d)| {
            !used[i] && d.line == line && d.col == col && d.key == key && d.message.contains(says)
        });
        match hit {
            Some(i) => used[i] = true,
            None => problems.push(format!(
                "{what}: no diagnostic {line}:{col}: `{key}`: ...{says}..."
            )),
        }
    }
    for (d, _) in diags.iter().zip(&used).filter(|(_, u)| !**u) {
        problems.push(format!("{what}: unexpected diagnostic {d}"));
    }
    problems
}

#[test]
fn each_bad_manifest_reports_every_problem_at_its_key_line_and_column() {
    let mut problems = Vec::new();
    for (file, expected) in BAD {
        let diags = match diags_of(file) {
            Ok(d) => d,
            Err(e) => {
                problems.push(e);
                continue;
            }
        };
        problems.extend(check(file, &diags, expected));
        let path = manifests_dir().join(file);
        for d in &diags {
            assert_eq!(d.file, path, "{d}");
            // the one line a person reads: file:line:column: `key`: message
            assert_eq!(
                d.to_string(),
                format!(
                    "{}:{}:{}: `{}`: {}",
                    path.display(),
                    d.line,
                    d.col,
                    d.key,
                    d.message
                )
            );
        }
    }
    // and no bad manifest is left out of the table
    let mut listed: Vec<&str> = BAD.iter().map(|(f, _)| *f).collect();
    listed.sort();
    let mut on_disk: Vec<String> = std::fs::read_dir(manifests_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    on_disk.sort();
    if on_disk != listed {
        problems.push(format!(
            "every file of tests/manifests/ is in BAD, once: on disk {on_disk:?}, in BAD {listed:?}"
        ));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// A manifest file that cannot be read: one diagnostic, without a place in a file.
fn unreadable() -> Vec<Diag> {
    let path = manifests_dir().join("no_such_manifest.toml");
    manifest::load(&path).expect_err("there is no such file")
}

#[test]
fn a_manifest_that_cannot_be_read_is_one_diagnostic() {
    let d = unreadable();
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!((d[0].line, d[0].col, d[0].key.as_str()), (0, 0, ""));
    assert!(
        d[0].message.contains("cannot read the manifest"),
        "{}",
        d[0]
    );
}

/// Two cases of one name: a file cannot say it (TOML refuses a key twice), a `RawManifest`
/// built in code can.
fn twice_named_case() -> Vec<Diag> {
    let at = |v: &str, line, col| At {
        v: v.to_string(),
        line,
        col,
    };
    let m = RawManifest {
        name: Some(at("twice", 1, 8)),
        cases: vec![(at("a", 2, 13), Vec::new()), (at("a", 3, 13), Vec::new())],
        ..Default::default()
    };
    manifest::resolve::resolve(Path::new("built.toml"), m).expect_err("a case defined twice")
}

#[test]
fn a_case_defined_twice_is_reported_at_the_second() {
    let diags = twice_named_case();
    let problems = check(
        "two cases named a",
        &diags,
        &[(
            3,
            13,
            "grid.cases.a",
            "a case of this name is already defined",
        )],
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // and a file that tries it is a TOML error at the second header's key
    let d = manifest::load_str(
        Path::new("t.toml"),
        "name = \"x\"\n[grid.cases.a]\n[grid.cases.a]\n",
    )
    .unwrap_err();
    assert_eq!((d.len(), d[0].line, d[0].col), (1, 3, 13), "{d:#?}");
    assert!(d[0].message.contains("duplicate key"), "{}", d[0]);
    assert_eq!(d[0].key, "grid.cases.a", "{}", d[0]);
}

fn materials_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/materials")
}

/// The manifest of `material_diags`: `material = "<material>"` at line 3, column 12.
fn material_manifest(material: &str) -> String {
    format!("name = \"m\"\n[base]\nmaterial = \"{material}\"\n")
}

/// The diagnostics of a manifest in tests/fixtures/materials/ naming `material`.
fn material_diags(material: &str) -> Vec<Diag> {
    let path = materials_dir().join("m.toml");
    manifest::load_str(&path, &material_manifest(material)).expect_err(material)
}

/// Every bad `material = "..."` and every diagnostic it gives: (the value, the file they are in
/// under tests/fixtures/materials/, the diagnostics). The manifest `m.toml` is never on disk.
const BAD_MATERIALS: &[(&str, &str, &[Expected])] = &[
    (
        "pear",
        "m.toml",
        &[(
            3,
            12,
            "base.material",
            "unknown material `pear`; expected one of: apple, or a material file ending in `.toml`",
        )],
    ),
    (
        "bad_invalid.toml",
        "m.toml",
        &[(
            1,
            1,
            "grid",
            "in the run base: parameter `n-wall` must be >= 12 (got 5)",
        )],
    ),
    (
        "no_such_material.toml",
        "m.toml",
        &[(3, 12, "base.material", "cannot read the material file ")],
    ),
    (
        "bad_syntax.toml",
        "bad_syntax.toml",
        &[(2, 8, "params", "TOML syntax: unclosed table, expected `]`")],
    ),
    (
        "bad_types.toml",
        "bad_types.toml",
        &[
            (2, 8, "name", "expected a string, found integer"),
            (3, 15, "description", "expected a string, found array"),
            (
                4,
                1,
                "colour",
                "unknown key; expected one of: name, description, params",
            ),
            (5, 10, "params", "expected a table, found integer"),
        ],
    ),
    (
        "bad_params.toml",
        "bad_params.toml",
        &[
            (
                1,
                1,
                "name",
                "missing: every material file names its material",
            ),
            (
                4,
                41,
                "params.cell-radius.unit",
                "this parameter's unit is `m`, not `Pa` (see `harness params`)",
            ),
            (
                5,
                27,
                "params.shear-modulus.value",
                "unit `um` does not fit this parameter (its unit is Pa)",
            ),
            (
                6,
                20,
                "params.n-wall.value",
                "parameter `n-wall`: `many` is not a non-negative integer",
            ),
            (
                7,
                1,
                "params.cell-size",
                "unknown parameter (see `harness params`)",
            ),
            (
                8,
                1,
                "params.turgor",
                "missing `source`: every parameter of a material has a value, its unit and its source",
            ),
            (
                9,
                57,
                "params.viscosity.colour",
                "unknown key; expected one of: value, unit, source, note",
            ),
            (10, 1, "params.cell_radius", "`cell-radius` is set twice"),
            (
                11,
                14,
                "params.pectin-gap",
                "expected a table, found string",
            ),
            (
                12,
                28,
                "params.wall-thickness.value",
                "expected a number, string or boolean, found array",
            ),
            (
                12,
                40,
                "params.wall-thickness.unit",
                "expected a string, found integer",
            ),
            (
                12,
                52,
                "params.wall-thickness.source",
                "expected a string, found integer",
            ),
            (
                12,
                62,
                "params.wall-thickness.note",
                "expected a string, found boolean",
            ),
        ],
    ),
];

#[test]
fn each_bad_material_is_reported_in_its_file_at_its_key_line_and_column() {
    let mut problems = Vec::new();
    for (material, file, expected) in BAD_MATERIALS {
        let diags = material_diags(material);
        problems.extend(check(material, &diags, expected));
        let path = materials_dir().join(file);
        for d in &diags {
            assert_eq!(d.file, path, "{material}: {d}");
            assert!(
                d.to_string()
                    .starts_with(&format!("{}:{}:{}: ", path.display(), d.line, d.col)),
                "{d}"
            );
        }
    }
    // and no bad material of the folder is left out of the table
    let mut listed: Vec<&str> = BAD_MATERIALS.iter().map(|(m, _, _)| *m).collect();
    listed.retain(|m| materials_dir().join(m).exists());
    listed.sort();
    let mut on_disk: Vec<String> = std::fs::read_dir(materials_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("bad_"))
        .collect();
    on_disk.sort();
    if on_disk != listed {
        problems.push(format!(
            "every bad_*.toml of tests/fixtures/materials/ is in BAD_MATERIALS, once: on disk \
             {on_disk:?}, in BAD_MATERIALS {listed:?}"
        ));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn a_bad_material_is_status_2_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let (manifest, out) = (dir.path().join("m.toml"), dir.path().join("runs"));
    std::fs::copy(
        materials_dir().join("bad_params.toml"),
        dir.path().join("mine.toml"),
    )
    .unwrap();
    std::fs::write(&manifest, material_manifest("mine.toml")).unwrap();
    for verb in ["expand", "run"] {
        let o = crate::binary::harness()
            .args([verb.as_ref(), manifest.as_os_str(), "--out".as_ref()])
            .arg(&out)
            .output()
            .unwrap();
        crate::binary::assert_exit(&o, 2, verb);
        let said = crate::binary::stderr(&o);
        let at = format!(
            "{}:4:41: `params.cell-radius.unit`",
            dir.path().join("mine.toml").display()
        );
        assert!(said.contains(&at), "{verb}: {said}");
        assert!(!out.exists(), "{verb} wrote {}", out.display());
    }
}

/// How an error site is reached.
enum Reach {
    /// By these diagnostics of `BAD` (or of the built manifests above): (key, message fragment),
    /// the key with `*` for any one dotted segment.
    By(&'static [(&'static str, &'static str)]),
    /// Never, for this reason.
    Never(&'static str),
}
use Reach::{By, Never};

/// (file under src/manifest/, function, a fragment of the call's source text, how it is reached)
const SITES: &[(&str, &str, &str, Reach)] = &[
    // raw.rs: the file as written
    (
        "raw.rs",
        "table",
        "expected a table, found",
        By(&[
            ("base", "expected a table"),
            ("recording", "expected a table"),
            ("grid", "expected a table"),
            ("base.params", "expected a table"),
            ("grid.product", "expected a table"),
            ("grid.zip", "expected a table"),
            ("grid.ablations", "expected a table"),
            ("grid.cases", "expected a table"),
            ("grid.cases.*", "expected a table"),
            ("grid.exclude", "expected a table"),
        ]),
    ),
    (
        "raw.rs",
        "string",
        "expected a string, found",
        By(&[
            ("name", "expected a string"),
            ("description", "expected a string"),
            ("base.scene", "expected a string"),
            ("base.protocol", "expected a string"),
            ("base.material", "expected a string"),
            ("recording.fields", "expected a string"),
            ("grid.ablations.*", "expected a string"),
        ]),
    ),
    (
        "raw.rs",
        "scalar",
        "out of range",
        By(&[("base.params.wc-seed", "out of range")]),
    ),
    (
        "raw.rs",
        "scalar",
        "is not a finite number",
        By(&[("base.params.dt", "`inf` is not a finite number")]),
    ),
    (
        "raw.rs",
        "scalar",
        "expected a number, string or boolean",
        By(&[
            ("base.params.*", "expected a number, string or boolean"),
            ("recording.every", "expected a number, string or boolean"),
            ("recording.frames", "expected a number, string or boolean"),
            ("grid.product.*", "expected a number, string or boolean"),
            ("grid.zip.*", "expected a number, string or boolean"),
            ("grid.cases.*.*", "expected a number, string or boolean"),
            ("grid.exclude.*", "expected a number, string or boolean"),
        ]),
    ),
    (
        "raw.rs",
        "array",
        "expected an array, found",
        By(&[
            ("recording.frames", "expected an array"),
            ("recording.fields", "expected an array"),
            ("grid.product.*", "expected an array"),
            ("grid.zip", "expected an array"),
            ("grid.zip.*", "expected an array"),
            ("grid.ablations.*", "expected an array"),
            ("grid.exclude", "expected an array"),
        ]),
    ),
    (
        "raw.rs",
        "recording",
        "expected an integer number of steps",
        By(&[
            (
                "recording.every",
                "expected an integer number of steps, found string",
            ),
            (
                "recording.every",
                "expected an integer number of steps, found float",
            ),
        ]),
    ),
    (
        "raw.rs",
        "unknown",
        "unknown key; expected one of",
        By(&[
            ("colour", "unknown key"),
            ("base.*", "unknown key"),
            ("recording.*", "unknown key"),
            ("grid.*", "unknown key"),
        ]),
    ),
    (
        "raw.rs",
        "document",
        "TOML syntax",
        By(&[
            ("base", "TOML syntax: unclosed table"),
            ("base.params.n-wall", "TOML syntax: duplicate key"),
        ]),
    ),
    // mod.rs: the file itself
    (
        "mod.rs",
        "load",
        "cannot read the manifest",
        By(&[("", "cannot read the manifest")]),
    ),
    // material.rs: a material file (a missing one is resolve.rs's)
    (
        "material.rs",
        "read",
        "missing: every material file names its material",
        By(&[("name", "missing: every material file names its material")]),
    ),
    (
        "material.rs",
        "read",
        "unknown parameter (see `harness params`)",
        By(&[("params.*", "unknown parameter (see `harness params`)")]),
    ),
    (
        "material.rs",
        "read",
        "is set twice",
        By(&[("params.*", "`cell-radius` is set twice")]),
    ),
    (
        "material.rs",
        "read",
        "this parameter's unit is",
        By(&[("params.*.unit", "this parameter's unit is `m`, not `Pa`")]),
    ),
    (
        "material.rs",
        "entries_of",
        "missing `{field}`",
        By(&[("params.*", "missing `source`")]),
    ),
    // resolve.rs: the runs
    (
        "resolve.rs",
        "apply",
        "unknown parameter (see `harness params`)",
        By(&[("base.params.*", "unknown parameter (see `harness params`)")]),
    ),
    (
        "resolve.rs",
        "apply",
        "value, &dotted, e",
        By(&[
            ("base.params.*", "is not a non-negative integer"),
            ("base.params.*", "is not one of"),
            ("base.params.*", "does not fit this parameter"),
        ]),
    ),
    (
        "resolve.rs",
        "choose",
        "unknown {what}",
        By(&[
            ("base.scene", "unknown scene `triple`"),
            ("base.protocol", "unknown protocol `dry`"),
            ("base.material", "unknown material `pear`"),
        ]),
    ),
    (
        "resolve.rs",
        "check_axes",
        "unknown parameter (see `harness params`)",
        By(&[
            ("grid.product.*", "unknown parameter (see `harness params`)"),
            ("grid.zip.*", "unknown parameter (see `harness params`)"),
        ]),
    ),
    (
        "resolve.rs",
        "check_axes",
        "this parameter already varies on another axis",
        By(&[("grid.zip.*", "already varies on another axis")]),
    ),
    (
        "resolve.rs",
        "check_axes",
        "an axis needs at least one value",
        By(&[("grid.product.*", "an axis needs at least one value")]),
    ),
    (
        "resolve.rs",
        "experiment_name",
        "missing: every manifest names its experiment",
        By(&[("name", "missing: every manifest names its experiment")]),
    ),
    (
        "resolve.rs",
        "experiment_name",
        "use letters, digits",
        By(&[("name", "use letters, digits")]),
    ),
    (
        "resolve.rs",
        "material_of",
        "cannot read the material file",
        By(&[("base.material", "cannot read the material file")]),
    ),
    (
        "resolve.rs",
        "base_run",
        "must be at least 1 step",
        By(&[("recording.every", "must be at least 1 step")]),
    ),
    (
        "resolve.rs",
        "frame_times",
        "or a time >= 0 (s, or e.g.",
        By(&[
            ("recording.frames", "`later` is not"),
            ("recording.frames", "`5 kg` is not"),
            ("recording.frames", "`5us` is not"),
        ]),
    ),
    (
        "resolve.rs",
        "frame_times",
        "or a time >= 0 in s",
        By(&[("recording.frames", "or a time >= 0 in s")]),
    ),
    (
        "resolve.rs",
        "frame_fields",
        "listed twice",
        By(&[("recording.fields", "listed twice")]),
    ),
    (
        "resolve.rs",
        "frame_fields",
        "unknown field",
        By(&[("recording.fields", "unknown field `colour`")]),
    ),
    (
        "resolve.rs",
        "scene_axis",
        "Scene::expected()",
        By(&[("grid.product.scene", "expected one of: single, pair, quad")]),
    ),
    (
        "resolve.rs",
        "zip_groups",
        "an empty zip group",
        By(&[("grid.zip", "an empty zip group")]),
    ),
    (
        "resolve.rs",
        "zip_groups",
        "need equal lengths",
        By(&[("grid.zip", "need equal lengths")]),
    ),
    (
        "resolve.rs",
        "ablations",
        "unknown force term",
        By(&[("grid.ablations.*", "unknown force term `colour`")]),
    ),
    (
        "resolve.rs",
        "cases",
        "a case of this name is already defined",
        By(&[("grid.cases.a", "a case of this name is already defined")]),
    ),
    (
        "resolve.rs",
        "case_entry",
        "expected {expected}",
        By(&[
            ("grid.cases.*.scene", "expected one of: single, pair, quad"),
            (
                "grid.cases.*.protocol",
                "expected one of: inflation, drying",
            ),
        ]),
    ),
    (
        "resolve.rs",
        "case_entry",
        "unknown parameter (see `harness params`)",
        By(&[("grid.cases.*.*", "unknown parameter (see `harness params`)")]),
    ),
    (
        "resolve.rs",
        "case_entry",
        "already an axis of this grid: a case may not set it too",
        By(&[("grid.cases.*.permeability", "already an axis of this grid")]),
    ),
    (
        "resolve.rs",
        "case_entry",
        "the scene is an axis of this grid",
        By(&[("grid.cases.*.scene", "the scene is an axis of this grid")]),
    ),
    (
        "resolve.rs",
        "canonical",
        "v, dotted, e",
        By(&[
            ("grid.product.*", "is not a number"),
            ("grid.product.*", "does not fit this parameter"),
            ("grid.cases.*.*", "is not a number"),
            ("grid.cases.*.*", "does not fit this parameter"),
            ("grid.exclude.*", "is not a number"),
        ]),
    ),
    (
        "resolve.rs",
        "exclusion_condition",
        "the scene is not an axis of this grid",
        By(&[(
            "grid.exclude.scene",
            "the scene is not an axis of this grid",
        )]),
    ),
    (
        "resolve.rs",
        "exclusion_condition",
        "*bad",
        By(&[
            (
                "grid.exclude.case",
                "not the name of a case in [grid.cases]",
            ),
            (
                "grid.exclude.ablation",
                "not the name of an ablation in [grid.ablations]",
            ),
        ]),
    ),
    (
        "resolve.rs",
        "exclusion_condition",
        "\"unknown parameter\"",
        By(&[("grid.exclude.*", "unknown parameter")]),
    ),
    (
        "resolve.rs",
        "exclusion_condition",
        "not an axis of this grid: exclusions match axis values",
        By(&[("grid.exclude.*", "not an axis of this grid")]),
    ),
    (
        "resolve.rs",
        "expand",
        "duplicate run",
        By(&[("grid", "duplicate run")]),
    ),
    (
        "resolve.rs",
        "expand",
        "matches no run of the grid",
        By(&[("grid.exclude", "matches no run of the grid")]),
    ),
    (
        "resolve.rs",
        "expand",
        "the grid has no runs left",
        By(&[("grid", "the grid has no runs left")]),
    ),
    (
        "resolve.rs",
        "run_of",
        "place, k, e",
        Never(
            "every assignment's value is text Params::set has already accepted for that key \
             (canonical() checks it on a scratch Params; an ablation sets `false`), so setting \
             it again cannot fail",
        ),
    ),
    (
        "resolve.rs",
        "report_invalid",
        "at, \"grid\"",
        By(&[("grid", "in the run dt=-1e-9 wc-seed=1: ")]),
    ),
    (
        "resolve.rs",
        "report_invalid",
        "at, key, e.message",
        By(&[
            ("base.params.n-wall", "must be >= 12"),
            ("base.params.n-wall", "above the limit of 5000000"),
            ("base.params.n-fluid", "fluid neighbour pairs"),
        ]),
    ),
    (
        "resolve.rs",
        "report_invalid",
        "place, \"grid\"",
        By(&[("grid", "in the run base: parameter `n-wall` must be >= 12")]),
    ),
    (
        "resolve.rs",
        "experiment_name",
        "may not start with",
        By(&[("name", "may not start with '.'")]),
    ),
    (
        "resolve.rs",
        "grid_size",
        "must be an integer in 1..=",
        By(&[("grid.max-runs", "must be an integer in 1..=")]),
    ),
    (
        "resolve.rs",
        "grid_size",
        "the grid would have",
        By(&[("grid", "the grid would have 125000 runs")]),
    ),
    (
        "raw.rs",
        "grid",
        "expected an integer number of runs",
        By(&[("grid.max-runs", "expected an integer number of runs")]),
    ),
];

/// `src` with its comments blanked (strings kept, every byte where it was).
fn code_only(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = b.to_vec();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    out[i] = b' ';
                    i += 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    String::from_utf8(out).expect("blanking keeps UTF-8 (comments become spaces)")
}

/// The text between the bracket at `open` and its match (strings and char literals skipped).
fn bracketed(code: &str, open: usize) -> &str {
    let b = code.as_bytes();
    let (o, c) = (b[open], if b[open] == b'(' { b')' } else { b'}' });
    let mut depth = 0;
    let mut i = open;
    while i < b.len() {
        match b[i] {
            b'"' => {
                i += 1;
                while b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
            }
            // a char literal such as '(' (a lifetime has no closing quote)
            b'\'' if b.get(i + 2) == Some(&b'\'') => i += 2,
            x if x == o => depth += 1,
            x if x == c => {
                depth -= 1;
                if depth == 0 {
                    return &code[open + 1..i];
                }
            }
            _ => {}
        }
        i += 1;
    }
    panic!("no closing bracket for the one at byte {open}");
}

/// The name of the function whose body holds byte `at`.
fn function_at(code: &str, at: usize) -> String {
    let mut end = at;
    while let Some(i) = code[..end].rfind("fn ") {
        let before = code[..i].chars().next_back();
        if before.is_none_or(|c| !(c.is_alphanumeric() || c == '_')) {
            return code[i + 3..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
        }
        end = i;
    }
    String::new()
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// One place in the sources that makes a diagnostic: (file, line, function, its text).
type Site = (String, usize, String, String);

/// Every `.err(...)` call with arguments, and every `Diag { ... }` built outside an `err`
/// function, in src/manifest/*.rs.
fn error_sites() -> Vec<Site> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/manifest");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    let mut sites = Vec::new();
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let code = code_only(&std::fs::read_to_string(&path).unwrap());
        let line_of = |at: usize| code[..at].matches('\n').count() + 1;
        for (at, _) in code.match_indices(".err(") {
            let open = at + ".err".len();
            let args = bracketed(&code, open);
            if args.trim().is_empty() {
                continue; // Result::err()
            }
            sites.push((
                name.clone(),
                line_of(at),
                function_at(&code, at),
                one_line(args),
            ));
        }
        for (at, _) in code.match_indices("Diag {") {
            let before = code[..at].trim_end();
            if before.ends_with("struct") || before.ends_with("for") {
                continue; // the type and its impls
            }
            let func = function_at(&code, at);
            if func == "err" {
                continue; // the two `err` functions every site calls
            }
            let body = bracketed(&code, at + "Diag ".len());
            sites.push((name.clone(), line_of(at), func, one_line(body)));
        }
    }
    sites
}

/// Whether `key` fits `pattern` (`*`: any one dotted segment).
fn key_fits(pattern: &str, key: &str) -> bool {
    let (p, k): (Vec<&str>, Vec<&str>) = (pattern.split('.').collect(), key.split('.').collect());
    p.len() == k.len() && p.iter().zip(&k).all(|(p, k)| *p == "*" || p == k)
}

/// Every diagnostic the bad manifests and the built ones give.
fn every_diagnostic() -> Vec<Diag> {
    let mut all: Vec<Diag> = BAD
        .iter()
        .flat_map(|(f, _)| diags_of(f).unwrap_or_default())
        .collect();
    all.extend(twice_named_case());
    all.extend(unreadable());
    all.extend(BAD_MATERIALS.iter().flat_map(|(m, _, _)| material_diags(m)));
    all
}

#[test]
fn every_error_site_is_listed_and_reached() {
    let sites = error_sites();
    let mut problems = Vec::new();
    // every site of the sources is one entry of SITES, and every entry one site
    for (file, line, func, text) in &sites {
        let n = SITES
            .iter()
            .filter(|(f, fun, frag, _)| f == file && fun == func && text.contains(frag))
            .count();
        if n != 1 {
            problems.push(format!(
                "src/manifest/{file}:{line} in fn {func}: {n} entries of SITES fit this error site \
                 (add one, with a bad manifest under tests/manifests/ that reaches it): {text}"
            ));
        }
    }
    for (file, func, frag, _) in SITES {
        let n = sites
            .iter()
            .filter(|(f, _, fun, text)| f == file && fun == func && text.contains(frag))
            .count();
        if n != 1 {
            problems.push(format!(
                "SITES entry ({file}, fn {func}, {frag:?}) fits {n} error sites of the sources"
            ));
        }
    }
    // every entry is reached by what the bad manifests report
    let all = every_diagnostic();
    let mut never = 0;
    for (file, func, frag, reach) in SITES {
        match reach {
            By(diags) => {
                for (key, says) in *diags {
                    if !all
                        .iter()
                        .any(|d| key_fits(key, &d.key) && d.message.contains(says))
                    {
                        problems.push(format!(
                            "({file}, fn {func}, {frag:?}) is not reached: no diagnostic `{key}`: ...{says}..."
                        ));
                    }
                }
            }
            Never(why) => {
                assert!(!why.is_empty());
                never += 1;
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(
        sites.len() >= 40,
        "the scan found only {} error sites: is it still reading src/manifest?",
        sites.len()
    );
    assert_eq!(never, 1, "one site is unreachable (run_of's p.set)");
}

/// (the walker helper a key is passed to, the level pattern it checks)
fn walker_levels() -> Vec<(String, String)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/manifest/raw.rs");
    let code = code_only(&std::fs::read_to_string(path).unwrap());
    let mut levels = Vec::new();
    for helper in ["table", "string", "scalar", "array", "entries", "axes"] {
        for (at, _) in code.match_indices(&format!(".{helper}(")) {
            let args = bracketed(&code, at + helper.len() + 1);
            let Some((_, last)) = args.rsplit_once(',') else {
                continue;
            };
            let last = last.trim();
            let level = if let Some(lit) = last.strip_prefix('"') {
                lit.trim_end_matches('"').to_string()
            } else {
                // `&key`: the `let key = format!("...")` before it in the same function
                let func_start = code[..at].rfind("fn ").unwrap_or(0);
                let Some(let_at) = code[func_start..at].rfind("let key = format!(") else {
                    continue;
                };
                let fmt = bracketed(&code, func_start + let_at + "let key = format!".len());
                let lit = fmt.split('"').nth(1).unwrap_or_default();
                if lit.starts_with("{prefix}") {
                    continue; // inside entries/axes: the levels their callers name
                }
                lit.replace("{}", "*")
            };
            levels.push((helper.to_string(), level));
        }
    }
    levels
}

#[test]
fn every_level_of_the_file_refuses_a_value_of_the_wrong_type() {
    let levels = walker_levels();
    let all = every_diagnostic();
    let has = |key: &str, says: &str| {
        all.iter()
            .any(|d| key_fits(key, &d.key) && d.message.starts_with(says))
    };
    let mut missing = Vec::new();
    for (helper, level) in &levels {
        let wanted: Vec<(String, &str)> = match helper.as_str() {
            "table" => vec![(level.clone(), "expected a table")],
            "string" => vec![(level.clone(), "expected a string")],
            "array" => vec![(level.clone(), "expected an array")],
            "scalar" => vec![(level.clone(), "expected a number, string or boolean")],
            "entries" => vec![(format!("{level}.*"), "expected a number, string or boolean")],
            "axes" => vec![
                (format!("{level}.*"), "expected an array"),
                (format!("{level}.*"), "expected a number, string or boolean"),
            ],
            _ => unreachable!(),
        };
        for (key, says) in wanted {
            if !has(&key, says) {
                missing.push(format!("`{key}` ({helper}): no \"{says}...\" diagnostic"));
            }
        }
    }
    assert!(
        levels.len() >= 25,
        "the scan found only {} levels: {levels:?}",
        levels.len()
    );
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}

/// The bad inputs of issue 23, each given to `harness expand` as a new user did: exit status 2,
/// the key and line named, and nothing written under the output folder or beside it.
#[test]
fn bad_input_that_once_escaped_or_exhausted_the_machine_is_status_2_with_nothing_written() {
    let axes: String = (0..10)
        .map(|i| {
            let values: Vec<String> = (1..=13).map(|v| (100 * i + v).to_string()).collect();
            format!(
                "{} = [{}]\n",
                [
                    "seed",
                    "wc-seed",
                    "wc-patches",
                    "n-wall",
                    "n-fluid",
                    "sample-every",
                    "monitor-every",
                    "self-intersection-every",
                    "lj-n1",
                    "silhouette-pixels"
                ][i],
                values.join(", ")
            )
        })
        .collect();
    let cases: [(&str, String, &str); 4] = [
        (
            "dots",
            "name = \"..\"\n".into(),
            "1:8: `name`: may not start with '.'",
        ),
        (
            "huge",
            "name = \"huge\"\n[base.params]\nn-wall = 2000000000\n".into(),
            "3:10: `base.params.n-wall`: parameter `n-wall`: 2000000000 particles is above the \
             limit of 5000000",
        ),
        (
            "grid",
            format!("name = \"grid\"\n[grid.product]\n{axes}"),
            "1:1: `grid`: the grid would have 137858491849 runs (13 x 13 x 13 x 13 x 13 x 13 x 13 \
             x 13 x 13 x 13), above the limit of 100000",
        ),
        (
            "dt",
            "name = \"dt\"\n[base.params]\nn-wall = 500\ndt = 0\n".into(),
            "4:6: `base.params.dt`: parameter `dt` must be finite and > 0",
        ),
    ];
    for (what, text, says) in cases {
        let dir = tempfile::tempdir().unwrap();
        let manifest = dir.path().join("m.toml");
        let out = dir.path().join("out");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(&manifest, text).unwrap();
        let o = crate::binary::harness()
            .args(["expand".as_ref(), manifest.as_os_str(), "--out".as_ref()])
            .arg(&out)
            .output()
            .unwrap();
        crate::binary::assert_exit(&o, 2, what);
        let said = crate::binary::stderr(&o);
        assert!(said.contains(says), "{what}: {said}");
        let mut left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        left.sort();
        assert_eq!(
            left,
            ["m.toml", "out"],
            "{what}: written beside the output folder"
        );
        assert_eq!(
            std::fs::read_dir(&out).unwrap().count(),
            0,
            "{what}: written under it"
        );
    }
}
