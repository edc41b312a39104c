//! Reference data the analysis joins against: experimental morphology (columns `material,
//! source, x_over_x0, metric, definition, outline, value, unit, value_type, note`; an empty
//! `x_over_x0` means the source does not state it; `definition` and `outline` say what the
//! source measured, `unknown` or absent when it does not say, docs/outputs.md) and the paper's
//! published model results. Any CSV with the same columns works.

use super::Result;
use super::definitions::{self, Definition, OutlineKind};
use std::path::Path;

#[derive(Clone, Debug, PartialEq)]
pub struct RefPoint {
    pub material: String,
    pub source: String,
    /// None: the source does not state the moisture content (end of its drying run).
    pub x_over_x0: Option<f64>,
    pub metric: String,
    /// How the source computed the metric; None: it does not say (every candidate is compared).
    pub definition: Option<Definition>,
    /// Whether the source measured sections or projections; None: it does not say.
    pub outline: Option<OutlineKind>,
    pub value: f64,
    pub unit: String,
}

impl RefPoint {
    /// The candidate definitions this point is compared under: its own, or all its metric has.
    pub fn definitions(&self) -> Vec<Definition> {
        match self.definition {
            Some(d) => vec![d],
            None => definitions::candidates(&self.metric)
                .unwrap_or(&[])
                .to_vec(),
        }
    }

    /// The outlines this point is compared on: its own, or both.
    pub fn outlines(&self) -> Vec<OutlineKind> {
        match self.outline {
            Some(o) => vec![o],
            None => OutlineKind::ALL.to_vec(),
        }
    }
}

/// Splits one CSV line (double quotes group, "" is a quote).
pub fn split_csv_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Rows of a CSV file as maps from header to field.
pub fn read_csv(path: &Path) -> Result<Vec<std::collections::BTreeMap<String, String>>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = split_csv_line(
        lines
            .next()
            .ok_or_else(|| format!("{}: empty", path.display()))?,
    );
    Ok(lines
        .map(|l| header.iter().cloned().zip(split_csv_line(l)).collect())
        .collect())
}

/// The experimental points of a CSV with the documented columns.
pub fn experimental(path: &Path) -> Result<Vec<RefPoint>> {
    let rows = read_csv(path)?;
    let mut out = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let get = |k: &str| {
            r.get(k)
                .cloned()
                .ok_or_else(|| format!("{}: row {}: no column `{k}`", path.display(), i + 2))
        };
        let value: f64 = get("value")?
            .trim()
            .parse()
            .map_err(|_| format!("{}: row {}: `value` is not a number", path.display(), i + 2))?;
        let x = get("x_over_x0")?;
        let x_over_x0 = if x.trim().is_empty() {
            None
        } else {
            Some(x.trim().parse().map_err(|_| {
                format!(
                    "{}: row {}: `x_over_x0` is not a number",
                    path.display(),
                    i + 2
                )
            })?)
        };
        let at = |col: &str| format!("{}: row {}: `{col}`", path.display(), i + 2);
        let metric = get("metric")?;
        let Some(defs) = definitions::candidates(&metric) else {
            return Err(format!(
                "{} is `{metric}`, not a metric the model computes ({})",
                at("metric"),
                definitions::METRICS
                    .iter()
                    .map(|(m, _)| *m)
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        };
        // a file without the column does not say: unknown
        let said = |col: &str| r.get(col).map(|v| v.trim().to_string()).unwrap_or_default();
        let definition = match said("definition").as_str() {
            "" | "unknown" => None,
            name => Some(*defs.iter().find(|d| d.name == name).ok_or_else(|| {
                format!(
                    "{} is `{name}`; `{metric}` is one of: {}, unknown",
                    at("definition"),
                    defs.iter().map(|d| d.name).collect::<Vec<_>>().join(", ")
                )
            })?),
        };
        let outline = match said("outline").as_str() {
            "" | "unknown" => None,
            name => Some(
                *OutlineKind::ALL
                    .iter()
                    .find(|o| o.name() == name)
                    .ok_or_else(|| {
                        format!(
                            "{} is `{name}`, not projection, section or unknown",
                            at("outline")
                        )
                    })?,
            ),
        };
        out.push(RefPoint {
            material: get("material")?,
            source: get("source")?,
            x_over_x0,
            metric,
            definition,
            outline,
            value,
            unit: get("unit")?,
        });
    }
    Ok(out)
}

/// A qualitative finding of a source (data/qualitative/*.csv: material, source, metric,
/// direction, note), shown beside the numbers it bears on.
#[derive(Clone, Debug, PartialEq)]
pub struct Trend {
    pub material: String,
    pub source: String,
    pub metric: String,
    pub direction: String,
    pub note: String,
}

/// The trends of a qualitative CSV (columns material, source, metric, direction, note).
pub fn trends(path: &Path) -> Result<Vec<Trend>> {
    let rows = read_csv(path)?;
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            let get = |k: &str| {
                r.get(k)
                    .map(|v| v.trim().to_string())
                    .ok_or_else(|| format!("{}: row {}: no column `{k}`", path.display(), i + 2))
            };
            Ok(Trend {
                material: get("material")?,
                source: get("source")?,
                metric: get("metric")?,
                direction: get("direction")?,
                note: get("note")?,
            })
        })
        .collect()
}
