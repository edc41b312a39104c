//! A fuzz test of the manifest reader (issue 23: no input may crash the program). Random
//! manifests of two kinds are read, checked and expanded by `manifest::load_str`, as `harness
//! expand` does:
//!
//! - **mutants** of every manifest of experiments/ and tests/manifests/: the edits a typing hand
//!   or a broken file makes (bytes deleted, lines duplicated, swapped or cut, a fragment of TOML
//!   or an extreme number put in, the file truncated);
//! - **grammar-built** manifests: the manifest's own tables and keys (every parameter of
//!   `harness params`, the scene, protocol, material, recording and grid keys) with values of
//!   every TOML type, extreme numbers and unit strings among them.
//!
//! None may panic, an accepted manifest has between 1 and `grid.max-runs` runs, and a refused
//! one says where: every diagnostic at a line of the file (or 0 for the file as a whole). The
//! seeds are fixed, so a failure reproduces; its message prints the case.

use cellsph::manifest;
use cellsph::model::params::Params;
use cellsph::model::rng::SplitMix64;
use std::path::{Path, PathBuf};

/// Cases of each kind: 2 x 20 000 manifests read, about 6 s in all at the release profile (of
/// them about 1000 accepted, 39 000 refused, measured).
const CASES: usize = 20000;

/// TOML fragments a mutation puts in: syntax, types and values the reader must refuse or take.
const FRAGMENTS: &[&str] = &[
    "[",
    "]",
    "\"",
    "'",
    "=",
    "\n",
    "#",
    ",",
    "{",
    "}",
    ".",
    "..",
    "[[grid.exclude]]\n",
    "[grid.product]\n",
    "[grid]\nmax-runs = 1000000\n",
    "[base.params]\n",
    "[grid.cases.x]\n",
    "1e308",
    "-1e308",
    "1e-320",
    "-0",
    "nan",
    "inf",
    "-inf",
    "0",
    "-1",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "1_000_000_000",
    "0x7fffffff",
    "true",
    "\"5 us\"",
    "\"-1 um\"",
    "\"1e400 Pa\"",
    "\"\"",
    "[1, \"a\"]",
    "[]",
    "[[]]",
    "{}",
    "{ a = 1 }",
    "\u{0}",
    "é",
    "\u{feff}",
    "\r\n",
    "\t",
    "name = \"..\"\n",
    "n-wall = 2000000000\n",
    "dryness-states = \"0.9, 0.9\"\n",
    "scene = [\"single\", \"single\"]\n",
];

fn pick<'a, T>(r: &mut SplitMix64, xs: &'a [T]) -> &'a T {
    &xs[(r.next_u64() % xs.len() as u64) as usize]
}

fn below(r: &mut SplitMix64, n: usize) -> usize {
    (r.next_u64() % n.max(1) as u64) as usize
}

/// The manifests the mutants start from.
fn corpus() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = ["experiments", "tests/manifests"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root.join(d)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 40, "the corpus: {} files", files.len());
    files
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap())
        .collect()
}

/// One to four random edits of `text`, on characters (so the result stays a Rust string; the
/// reader's UTF-8 check is tested on bytes in manifest_errors.rs).
fn mutate(r: &mut SplitMix64, text: &str) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for _ in 0..1 + below(r, 4) {
        let n = chars.len();
        let at = below(r, n + 1);
        match below(r, 6) {
            0 => {
                let len = 1 + below(r, 12);
                chars.drain(at..(at + len).min(n));
            }
            1 | 2 => {
                let f = pick(r, FRAGMENTS);
                chars.splice(at..at, f.chars());
            }
            3 => chars.truncate(at),
            _ => {
                // a line duplicated, or two swapped
                let text: String = chars.iter().collect();
                let mut lines: Vec<&str> = text.lines().collect();
                if !lines.is_empty() {
                    let (a, b) = (below(r, lines.len()), below(r, lines.len()));
                    if r.next_u64().is_multiple_of(2) {
                        lines.insert(a, lines[b]);
                    } else {
                        lines.swap(a, b);
                    }
                }
                chars = lines.join("\n").chars().collect();
            }
        }
    }
    chars.into_iter().collect()
}

/// A value of any TOML type, often one a parameter might take.
fn value(r: &mut SplitMix64, depth: usize) -> String {
    match below(r, if depth > 1 { 8 } else { 10 }) {
        0 => (r.next_u64() % 5000).to_string(),
        1 => format!("{}", (r.next_u64() as i64)),
        2 => format!(
            "{:e}",
            (r.uniform() - 0.5) * 10f64.powi(below(r, 620) as i32 - 310)
        ),
        3 => format!("{}", r.uniform()),
        4 => {
            let unit = pick(
                r,
                &[
                    "um", "nm", "mm", "m", "us", "ns", "s", "kPa", "MPa", "Pa", "g", "kg", "x", "",
                ],
            );
            format!("\"{} {unit}\"", (r.uniform() - 0.2) * 100.0)
        }
        5 => pick(r, &["true", "false"]).to_string(),
        6 => pick(
            r,
            &[
                "\"single\"",
                "\"quad\"",
                "\"drying\"",
                "\"per_particle\"",
                "\"off\"",
                "\"states\"",
                "\"x\"",
                "\"0.9, 0.5\"",
            ],
        )
        .to_string(),
        7 => pick(r, &["nan", "inf", "-inf", "-0.0", "1e308", "5e-324"]).to_string(),
        8 => {
            let items: Vec<String> = (0..below(r, 5)).map(|_| value(r, depth + 1)).collect();
            format!("[{}]", items.join(", "))
        }
        _ => format!("{{ value = {}, unit = \"m\" }}", value(r, depth + 1)),
    }
}

/// A manifest of the manifest's own tables and keys, with random values.
fn grammar(r: &mut SplitMix64, keys: &[&str]) -> String {
    let mut m = String::new();
    if below(r, 10) > 0 {
        let name = pick(r, &["fuzz", "a.b", "..", ".", "x/y", "", "ok-1_2"]);
        m.push_str(&format!("name = \"{name}\"\n"));
    }
    if below(r, 2) == 0 {
        m.push_str(&format!("description = {}\n", value(r, 0)));
    }
    m.push_str("[base]\n");
    for key in ["scene", "protocol", "material"] {
        if below(r, 2) == 0 {
            let v = pick(
                r,
                &[
                    "\"single\"",
                    "\"pair\"",
                    "\"quad\"",
                    "\"inflation\"",
                    "\"drying\"",
                    "\"apple\"",
                    "\"none.toml\"",
                    "\"../x.toml\"",
                    "3",
                ],
            );
            m.push_str(&format!("{key} = {v}\n"));
        }
    }
    m.push_str("[base.params]\n");
    for _ in 0..below(r, 6) {
        m.push_str(&format!("{} = {}\n", pick(r, keys), value(r, 0)));
    }
    if below(r, 2) == 0 {
        m.push_str(&format!("[recording]\nevery = {}\n", value(r, 0)));
        if below(r, 2) == 0 {
            m.push_str(&format!(
                "frames = {}\nfields = {}\n",
                value(r, 0),
                value(r, 0)
            ));
        }
    }
    if below(r, 3) == 0 {
        m.push_str(&format!("[grid]\nmax-runs = {}\n", value(r, 0)));
    }
    if below(r, 2) == 0 {
        m.push_str("[grid.product]\n");
        for _ in 0..1 + below(r, 3) {
            let vals: Vec<String> = (0..1 + below(r, 4)).map(|_| value(r, 1)).collect();
            m.push_str(&format!("{} = [{}]\n", pick(r, keys), vals.join(", ")));
        }
    }
    if below(r, 4) == 0 {
        let vals: Vec<String> = (0..1 + below(r, 3)).map(|_| value(r, 1)).collect();
        m.push_str(&format!(
            "[[grid.zip]]\n{} = [{}]\n",
            pick(r, keys),
            vals.join(", ")
        ));
    }
    if below(r, 4) == 0 {
        let term = pick(
            r,
            &["\"wall-contraction\"", "\"wall-bending\"", "\"x\"", "1"],
        );
        m.push_str(&format!("[grid.ablations]\nfull = []\nno = [{term}]\n"));
    }
    if below(r, 4) == 0 {
        m.push_str(&format!(
            "[grid.cases.c]\n{} = {}\n",
            pick(r, keys),
            value(r, 0)
        ));
    }
    if below(r, 5) == 0 {
        m.push_str(&format!(
            "[[grid.exclude]]\n{} = {}\n",
            pick(r, keys),
            value(r, 0)
        ));
    }
    m
}

/// Reads `text` as a manifest: Err(the case, what went wrong) on a panic or an answer that
/// breaks the reader's promises.
fn check(text: &str) -> Result<(), String> {
    let path = Path::new("/nonexistent/fuzz/m.toml");
    let lines = text.lines().count() + 1;
    let got = std::panic::catch_unwind(|| manifest::load_str(path, text))
        .map_err(|_| format!("panicked on:\n{text}"))?;
    match got {
        Ok(exp) => {
            let n = exp.runs.len();
            if n == 0 || n as u64 > manifest::resolve::MAX_RUNS_CEILING {
                return Err(format!("{n} runs from:\n{text}"));
            }
        }
        Err(diags) => {
            if diags.is_empty() {
                return Err(format!("refused without a diagnostic:\n{text}"));
            }
            if let Some(d) = diags.iter().find(|d| d.line > lines) {
                return Err(format!("diagnostic past the file's end ({d}):\n{text}"));
            }
        }
    }
    Ok(())
}

#[test]
fn no_manifest_of_forty_thousand_random_ones_panics_and_every_refusal_says_where() {
    // the reader's own panics would print a backtrace per case: keep the failures' messages only
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let corpus = corpus();
    let info = Params::info();
    let mut keys: Vec<&str> = info.iter().map(|i| i.key).collect();
    keys.extend(["scene", "ablation", "case", "colour", "n_wall", ""]);
    let mut r = SplitMix64::new(23);
    let mut failures = Vec::new();
    let (mut accepted, mut refused) = (0, 0);
    for case in 0..2 * CASES {
        let text = if case % 2 == 0 {
            let base = pick(&mut r, &corpus).clone();
            mutate(&mut r, &base)
        } else {
            grammar(&mut r, &keys)
        };
        match check(&text) {
            Ok(()) => {
                if manifest::load_str(Path::new("m.toml"), &text).is_ok() {
                    accepted += 1;
                } else {
                    refused += 1;
                }
            }
            Err(e) => failures.push(format!("case {case}: {e}")),
        }
    }
    std::panic::set_hook(hook);
    assert!(
        failures.is_empty(),
        "{} of {} cases failed; the first:\n{}",
        failures.len(),
        2 * CASES,
        failures[0]
    );
    // the fuzzer reaches both sides of the reader, not only its syntax errors
    assert!(
        accepted >= 100 && refused >= 1000,
        "accepted {accepted}, refused {refused}"
    );
}
