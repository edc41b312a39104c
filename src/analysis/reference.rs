//! Reference data the analysis joins against: experimental morphology (columns `material,
//! source, x_over_x0, metric, value, unit, value_type, note`; an empty `x_over_x0` means the
//! source does not state it) and the paper's published model results. Any CSV with the same
//! columns works.

use super::Result;
use std::path::Path;

#[derive(Clone, Debug, PartialEq)]
pub struct RefPoint {
    pub material: String,
    pub source: String,
    /// None: the source does not state the moisture content (end of its drying run).
    pub x_over_x0: Option<f64>,
    pub metric: String,
    pub value: f64,
    pub unit: String,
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
        out.push(RefPoint {
            material: get("material")?,
            source: get("source")?,
            x_over_x0,
            metric: get("metric")?,
            value,
            unit: get("unit")?,
        });
    }
    Ok(out)
}
