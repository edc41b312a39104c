//! Layer one: a struct that mirrors the manifest file. Unknown keys and wrong types are reported
//! with their line and column, all of them, not just the first.
//!
//! ```toml
//! name = "quickstart"                 # experiment name: runs go to runs/<name>/
//! description = "..."
//! [base]                              # the base run
//! scene = "single"
//! protocol = "inflation"
//! material = "apple"
//! [base.params]                       # any key of `harness params`, SI units or "6.8 um"
//! n-wall = 300
//! [recording]
//! every = 25                          # steps between series samples
//! frames = ["start", 5e-6, "end"]     # particle frames at these simulated times [s]
//! fields = ["velocity", "pressure"]   # extra particle fields in frames
//! [grid.product]                      # Cartesian product axes
//! permeability = [2.5e-5, 2.5e-6]
//! [[grid.zip]]                        # axes that vary together
//! n-wall = [300, 500]
//! n-fluid = [400, 700]
//! [grid.ablations]                    # named sets of force terms switched off
//! full = []
//! no-contraction = ["contraction"]
//! [grid.cases.stiff]                  # named runs, each its own overrides (axis "case")
//! compression-modulus = "200 MPa"
//! protocol = "drying"                 # a case may set the scene and protocol too
//! [[grid.exclude]]                    # leave out combinations matching all of these
//! permeability = 2.5e-5
//! n-wall = 500
//! [grid]
//! max-runs = 200000                   # the largest grid it may expand to (default 100000)
//! ```

use super::{At, Diag};
use std::path::Path;
use toml::de::{DeTable, DeValue};
use toml_parser::parser::{EventKind, RecursionGuard};

/// A scalar as written in the file.
#[derive(Clone, Debug, PartialEq)]
pub enum RawValue {
    Int(i64),
    Float(f64),
    Bool(bool),
    Str(String),
}

impl RawValue {
    pub fn kind(&self) -> &'static str {
        match self {
            RawValue::Int(_) => "integer",
            RawValue::Float(_) => "float",
            RawValue::Bool(_) => "boolean",
            RawValue::Str(_) => "string",
        }
    }
}

pub type Entries = Vec<(At<String>, At<RawValue>)>;
pub type Axes = Vec<(At<String>, Vec<At<RawValue>>)>;

#[derive(Clone, Debug, Default)]
pub struct RawManifest {
    pub name: Option<At<String>>,
    pub description: Option<String>,
    pub scene: Option<At<String>>,
    pub protocol: Option<At<String>>,
    pub material: Option<At<String>>,
    pub params: Entries,
    pub every: Option<At<i64>>,
    pub frames: Vec<At<RawValue>>,
    pub fields: Vec<At<String>>,
    pub product: Axes,
    pub zip: Vec<At<Axes>>,
    pub ablations: Vec<(At<String>, Vec<At<String>>)>,
    /// Named cases: each a table of overrides (parameters, `scene`, `protocol`).
    pub cases: Vec<(At<String>, Entries)>,
    pub exclude: Vec<At<Entries>>,
    /// `grid.max-runs`: the largest grid the manifest may expand to.
    pub max_runs: Option<At<i64>>,
}

/// Walks a TOML file's tables (a manifest's here, a material's in material.rs), collecting its
/// problems, each at its line and column.
pub(super) struct Walker<'a> {
    file: &'a Path,
    text: &'a str,
    /// The byte offset of each line's start (so a place costs a binary search, not a scan of
    /// the text before it).
    line_starts: Vec<usize>,
    pub(super) diags: Vec<Diag>,
}

type SpannedValue<'i> = toml::Spanned<DeValue<'i>>;

impl<'a> Walker<'a> {
    pub(super) fn new(file: &'a Path, text: &'a str) -> Walker<'a> {
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Walker {
            file,
            text,
            line_starts,
            diags: Vec::new(),
        }
    }

    /// 1-based line and column of a byte offset (as [`super::line_col`]).
    fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset);
        let start = self.line_starts[line - 1];
        let col = self
            .text
            .get(start..offset)
            .map_or(0, |l| l.chars().count())
            + 1;
        (line, col)
    }

    /// The file's top table, or None when it is not TOML (each syntax error reported, once, with
    /// the key it is in: the one thing that stops a walk).
    pub(super) fn document(&mut self) -> Option<toml::Spanned<DeTable<'a>>> {
        let (doc, errors) = DeTable::parse_recoverable(self.text);
        if errors.is_empty() {
            return Some(doc);
        }
        let keys = KeyMap::new(self.text);
        let mut seen = std::collections::BTreeSet::new();
        for e in &errors {
            let span = e.span().unwrap_or(0..0);
            if seen.insert((span.start, e.message().to_string())) {
                let key = keys.key_at(span.start);
                self.err(span, &key, format!("TOML syntax: {}", e.message()));
            }
        }
        None
    }

    pub(super) fn at<T>(&self, v: T, span: std::ops::Range<usize>) -> At<T> {
        let (line, col) = self.line_col(span.start);
        At { v, line, col }
    }

    pub(super) fn err(
        &mut self,
        span: std::ops::Range<usize>,
        key: &str,
        message: impl Into<String>,
    ) {
        let (line, col) = self.line_col(span.start);
        self.diags.push(Diag {
            file: self.file.to_path_buf(),
            line,
            col,
            key: key.to_string(),
            message: message.into(),
        });
    }

    pub(super) fn table<'t, 'i>(
        &mut self,
        v: &'t SpannedValue<'i>,
        key: &str,
    ) -> Option<&'t DeTable<'i>> {
        match v.get_ref() {
            DeValue::Table(t) => Some(t),
            other => {
                self.err(
                    v.span(),
                    key,
                    format!("expected a table, found {}", other.type_str()),
                );
                None
            }
        }
    }

    pub(super) fn string(&mut self, v: &SpannedValue, key: &str) -> Option<At<String>> {
        match v.get_ref() {
            DeValue::String(s) => Some(self.at(s.to_string(), v.span())),
            other => {
                self.err(
                    v.span(),
                    key,
                    format!("expected a string, found {}", other.type_str()),
                );
                None
            }
        }
    }

    pub(super) fn scalar(&mut self, v: &SpannedValue, key: &str) -> Option<At<RawValue>> {
        let raw = match v.get_ref() {
            DeValue::Integer(i) => {
                let text = i.as_str().replace('_', "");
                match i64::from_str_radix(
                    text.trim_start_matches("0x")
                        .trim_start_matches("0o")
                        .trim_start_matches("0b"),
                    i.radix(),
                ) {
                    Ok(n) => RawValue::Int(n),
                    Err(_) => {
                        self.err(
                            v.span(),
                            key,
                            format!("integer `{}` out of range", i.as_str()),
                        );
                        return None;
                    }
                }
            }
            DeValue::Float(f) => match f.as_str().replace('_', "").parse::<f64>() {
                Ok(x) if x.is_finite() => RawValue::Float(x),
                _ => {
                    self.err(
                        v.span(),
                        key,
                        format!("`{}` is not a finite number", f.as_str()),
                    );
                    return None;
                }
            },
            DeValue::Boolean(b) => RawValue::Bool(*b),
            DeValue::String(s) => RawValue::Str(s.to_string()),
            other => {
                self.err(
                    v.span(),
                    key,
                    format!(
                        "expected a number, string or boolean, found {}",
                        other.type_str()
                    ),
                );
                return None;
            }
        };
        Some(self.at(raw, v.span()))
    }

    fn array<'t, 'i>(
        &mut self,
        v: &'t SpannedValue<'i>,
        key: &str,
    ) -> Option<&'t [SpannedValue<'i>]> {
        match v.get_ref() {
            DeValue::Array(a) => Some(a.as_ref()),
            other => {
                self.err(
                    v.span(),
                    key,
                    format!("expected an array, found {}", other.type_str()),
                );
                None
            }
        }
    }

    fn entries(&mut self, t: &DeTable, prefix: &str) -> Entries {
        let mut out = Vec::new();
        for (k, v) in t {
            let key = format!("{prefix}.{}", k.get_ref());
            if let Some(val) = self.scalar(v, &key) {
                out.push((self.at(k.get_ref().to_string(), k.span()), val));
            }
        }
        out
    }

    fn axes(&mut self, t: &DeTable, prefix: &str) -> Axes {
        let mut out = Vec::new();
        for (k, v) in t {
            let key = format!("{prefix}.{}", k.get_ref());
            let Some(items) = self.array(v, &key) else {
                continue;
            };
            let values: Vec<At<RawValue>> =
                items.iter().filter_map(|x| self.scalar(x, &key)).collect();
            out.push((self.at(k.get_ref().to_string(), k.span()), values));
        }
        out
    }

    /// `[recording]`: every, frames, fields.
    fn recording(&mut self, t: &DeTable, m: &mut RawManifest) {
        let w = self; // the walker, named as in `parse`
        for (rk, rv) in t {
            match rk.get_ref().as_ref() {
                "every" => {
                    if let Some(s) = w.scalar(rv, "recording.every") {
                        match s.v {
                            RawValue::Int(n) => {
                                m.every = Some(At {
                                    v: n,
                                    line: s.line,
                                    col: s.col,
                                })
                            }
                            other => w.err(
                                rv.span(),
                                "recording.every",
                                format!(
                                    "expected an integer number of steps, found {}",
                                    other.kind()
                                ),
                            ),
                        }
                    }
                }
                "frames" => {
                    if let Some(items) = w.array(rv, "recording.frames") {
                        m.frames = items
                            .iter()
                            .filter_map(|x| w.scalar(x, "recording.frames"))
                            .collect();
                    }
                }
                "fields" => {
                    if let Some(items) = w.array(rv, "recording.fields") {
                        m.fields = items
                            .iter()
                            .filter_map(|x| w.string(x, "recording.fields"))
                            .collect();
                    }
                }
                _ => w.unknown(rk, "recording", &["every", "frames", "fields"]),
            }
        }
    }

    /// `[grid]`: product, zip, ablations, cases, exclude, max-runs.
    fn grid(&mut self, t: &DeTable, m: &mut RawManifest) {
        let w = self; // the walker, named as in `parse`
        for (gk, gv) in t {
            match gk.get_ref().as_ref() {
                "product" => {
                    if let Some(pt) = w.table(gv, "grid.product") {
                        m.product = w.axes(pt, "grid.product");
                    }
                }
                "zip" => {
                    let Some(items) = w.array(gv, "grid.zip") else {
                        continue;
                    };
                    for item in items {
                        if let Some(zt) = w.table(item, "grid.zip") {
                            let axes = w.axes(zt, "grid.zip");
                            m.zip.push(w.at(axes, item.span()));
                        }
                    }
                }
                "ablations" => {
                    let Some(at) = w.table(gv, "grid.ablations") else {
                        continue;
                    };
                    for (ak, av) in at {
                        let key = format!("grid.ablations.{}", ak.get_ref());
                        let Some(items) = w.array(av, &key) else {
                            continue;
                        };
                        let terms = items.iter().filter_map(|x| w.string(x, &key)).collect();
                        m.ablations
                            .push((w.at(ak.get_ref().to_string(), ak.span()), terms));
                    }
                }
                "cases" => {
                    let Some(ct) = w.table(gv, "grid.cases") else {
                        continue;
                    };
                    for (ck, cv) in ct {
                        let key = format!("grid.cases.{}", ck.get_ref());
                        let Some(t) = w.table(cv, &key) else {
                            continue;
                        };
                        let e = w.entries(t, &key);
                        m.cases.push((w.at(ck.get_ref().to_string(), ck.span()), e));
                    }
                }
                "exclude" => {
                    let Some(items) = w.array(gv, "grid.exclude") else {
                        continue;
                    };
                    for item in items {
                        if let Some(et) = w.table(item, "grid.exclude") {
                            let e = w.entries(et, "grid.exclude");
                            m.exclude.push(w.at(e, item.span()));
                        }
                    }
                }
                "max-runs" => {
                    if let Some(s) = w.scalar(gv, "grid.max-runs") {
                        match s.v {
                            RawValue::Int(n) => {
                                m.max_runs = Some(At {
                                    v: n,
                                    line: s.line,
                                    col: s.col,
                                })
                            }
                            other => w.err(
                                gv.span(),
                                "grid.max-runs",
                                format!(
                                    "expected an integer number of runs, found {}",
                                    other.kind()
                                ),
                            ),
                        }
                    }
                }
                _ => w.unknown(
                    gk,
                    "grid",
                    &[
                        "product",
                        "zip",
                        "ablations",
                        "cases",
                        "exclude",
                        "max-runs",
                    ],
                ),
            }
        }
    }

    pub(super) fn unknown(
        &mut self,
        k: &toml::Spanned<toml::de::DeString>,
        prefix: &str,
        allowed: &[&str],
    ) {
        let key = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        self.err(
            k.span(),
            &key,
            format!("unknown key; expected one of: {}", allowed.join(", ")),
        );
    }
}

/// Parses the manifest text into the mirror struct, with the problems found on the way (the
/// struct holds what could be read, so layer two can report its problems too). A TOML syntax
/// error is the only thing that stops it.
pub fn parse(file: &Path, text: &str) -> Result<(RawManifest, Vec<Diag>), Vec<Diag>> {
    let mut w = Walker::new(file, text);
    let Some(doc) = w.document() else {
        return Err(w.diags);
    };
    let mut m = RawManifest::default();
    const TOP: &[&str] = &["name", "description", "base", "recording", "grid"];
    for (k, v) in doc.get_ref() {
        match k.get_ref().as_ref() {
            "name" => m.name = w.string(v, "name"),
            "description" => m.description = w.string(v, "description").map(|s| s.v),
            "base" => {
                let Some(t) = w.table(v, "base") else {
                    continue;
                };
                for (bk, bv) in t {
                    match bk.get_ref().as_ref() {
                        "scene" => m.scene = w.string(bv, "base.scene"),
                        "protocol" => m.protocol = w.string(bv, "base.protocol"),
                        "material" => m.material = w.string(bv, "base.material"),
                        "params" => {
                            if let Some(pt) = w.table(bv, "base.params") {
                                m.params = w.entries(pt, "base.params");
                            }
                        }
                        _ => w.unknown(bk, "base", &["scene", "protocol", "material", "params"]),
                    }
                }
            }
            "recording" => {
                if let Some(t) = w.table(v, "recording") {
                    w.recording(t, &mut m);
                }
            }
            "grid" => {
                if let Some(t) = w.table(v, "grid") {
                    w.grid(t, &mut m);
                }
            }
            _ => w.unknown(k, "", TOP),
        }
    }
    Ok((m, w.diags))
}

/// One statement of a TOML text: a table header or a key-value (an inline table's too), the
/// bytes it spans and its dotted key.
struct Statement {
    start: usize,
    end: usize,
    path: Vec<String>,
}

/// The dotted key of every statement of a TOML text, read with the toml crate's own event
/// parser (the one `DeTable` reads with, so its error offsets fall where these statements do):
/// what a syntax error names. It reads what it can of a text that is not TOML.
struct KeyMap {
    statements: Vec<Statement>,
}

impl KeyMap {
    fn new(text: &str) -> KeyMap {
        let tokens = toml_parser::Source::new(text).lex().into_vec();
        let mut events = Vec::new();
        // the toml crate's own depth limit, so a deeply nested value is refused here as there
        toml_parser::parser::parse_document(
            &tokens,
            &mut RecursionGuard::new(&mut events, 80),
            &mut (),
        );
        let mut stmts: Vec<Statement> = Vec::new();
        // the current [table] or [[array of tables]]
        let mut table: Vec<String> = Vec::new();
        // the header being read, and the statement whose key is being read
        let (mut header, mut keying): (Option<usize>, Option<usize>) = (None, None);
        // the paths of the open arrays and inline tables
        let mut values: Vec<Vec<String>> = Vec::new();
        // key-values awaiting their value: (statement, depth of `values` at its `=`)
        let mut open: Vec<(usize, usize)> = Vec::new();
        // the path of the value being read
        let mut current: Option<Vec<String>> = None;
        for e in &events {
            let (s, t) = (e.span().start(), e.span().end());
            match e.kind() {
                EventKind::StdTableOpen | EventKind::ArrayTableOpen => {
                    stmts.push(Statement {
                        start: s,
                        end: usize::MAX,
                        path: Vec::new(),
                    });
                    header = Some(stmts.len() - 1);
                    keying = header;
                }
                EventKind::StdTableClose | EventKind::ArrayTableClose => {
                    if let Some(h) = header.take() {
                        stmts[h].end = t;
                        table = stmts[h].path.clone();
                    }
                    keying = None;
                }
                EventKind::SimpleKey => {
                    let i = *keying.get_or_insert_with(|| {
                        let path = values.last().cloned().unwrap_or_else(|| table.clone());
                        stmts.push(Statement {
                            start: s,
                            end: usize::MAX,
                            path,
                        });
                        stmts.len() - 1
                    });
                    stmts[i]
                        .path
                        .push(key_text(text.get(s..t).unwrap_or_default()));
                }
                EventKind::KeyValSep => {
                    if let Some(i) = keying.take() {
                        open.push((i, values.len()));
                        current = Some(stmts[i].path.clone());
                    }
                }
                EventKind::ArrayOpen | EventKind::InlineTableOpen => {
                    values.push(current.clone().unwrap_or_else(|| table.clone()));
                }
                EventKind::ArrayClose | EventKind::InlineTableClose => {
                    values.pop();
                    finish(&mut stmts, &mut open, values.len(), t);
                    current = values.last().cloned();
                }
                EventKind::Scalar => finish(&mut stmts, &mut open, values.len(), t),
                EventKind::Newline if values.is_empty() => {
                    // a statement ends with its line, a key without a value too
                    for (i, _) in open.drain(..) {
                        stmts[i].end = stmts[i].end.min(s);
                    }
                    if let Some(i) = keying.take() {
                        stmts[i].end = s;
                    }
                }
                _ => {}
            }
        }
        KeyMap { statements: stmts }
    }

    /// The dotted key of the innermost statement at byte `offset` (or of the last one before it
    /// that never ended); empty at the top level outside any.
    fn key_at(&self, offset: usize) -> String {
        let st = &self.statements;
        st.iter()
            .filter(|s| s.start <= offset && offset <= s.end)
            .max_by_key(|s| s.start)
            .or_else(|| {
                st.iter()
                    .rfind(|s| s.start <= offset && s.end == usize::MAX)
            })
            .map(|s| s.path.join("."))
            .unwrap_or_default()
    }
}

/// The value of the innermost key-value awaiting one at `depth` ends at byte `end`.
fn finish(stmts: &mut [Statement], open: &mut Vec<(usize, usize)>, depth: usize, end: usize) {
    if let Some(&(i, d)) = open.last()
        && d == depth
    {
        stmts[i].end = end;
        open.pop();
    }
}

/// A key as a message shows it: without its quotes, control characters escaped.
fn key_text(raw: &str) -> String {
    let unquoted = ['"', '\'']
        .iter()
        .find_map(|q| raw.strip_prefix(*q).and_then(|r| r.strip_suffix(*q)))
        .unwrap_or(raw);
    unquoted
        .chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}
