//! Materials as data: a material is a TOML file of parameter values, each with its unit and its
//! source (data/materials/README.md). The built-in ones are the files of data/materials/,
//! embedded at compile time so the binary works from any folder; a manifest may also name a
//! user's file (resolve.rs reads it). A material sets parameters over the defaults, and a
//! manifest's own values override it.
//!
//! ```toml
//! name = "apple"
//! description = "The seed's apple cell (Table 1 of the seed paper)"
//! [params]                            # any key of `harness params`
//! cell-radius = { value = "75 um", unit = "m", source = "seed Table 1, [42]" }
//! n-wall = { value = 2067, unit = "-", source = "seed Table 1, set", note = "free text" }
//! ```

use super::raw::{RawValue, Walker};
use super::resolve::{Ctx, canonical, param_info};
use super::{At, Diag};
use std::path::Path;
use toml::de::DeTable;

/// The built-in materials, (name, the text of data/materials/<name>.toml).
pub const BUILT_IN: &[(&str, &str)] = &[("apple", include_str!("../../data/materials/apple.toml"))];

/// A checked material file.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialFile {
    pub name: String,
    pub description: String,
    /// Each parameter it sets, (key, value as `Params::get` writes it), in file order.
    pub params: Vec<(String, String)>,
}

/// One `[params]` entry as written.
struct Entry {
    key: At<String>,
    value: Option<At<RawValue>>,
    unit: Option<At<String>>,
}

/// Reads material text (`file` names it in messages): every problem at once, each at its line
/// and column in the material file.
pub fn read(file: &Path, text: &str) -> Result<MaterialFile, Vec<Diag>> {
    let mut w = Walker::new(file, text);
    let Some(doc) = w.document() else {
        return Err(w.diags);
    };
    let (mut name, mut description, mut entries) = (None, String::new(), Vec::new());
    for (k, v) in doc.get_ref() {
        match k.get_ref().as_ref() {
            "name" => name = w.string(v, "name"),
            "description" => {
                description = w.string(v, "description").map(|s| s.v).unwrap_or_default()
            }
            "params" => {
                if let Some(t) = w.table(v, "params") {
                    entries = entries_of(&mut w, t);
                }
            }
            _ => w.unknown(k, "", &["name", "description", "params"]),
        }
    }
    if name.is_none() && !doc.get_ref().contains_key("name") {
        w.err(
            0..0,
            "name",
            "missing: every material file names its material",
        );
    }
    // layer two: every key a parameter, every unit its unit, every value one it takes
    let mut c = Ctx {
        file,
        diags: w.diags,
    };
    let (mut seen, mut params): (Vec<&str>, Vec<(String, String)>) = (Vec::new(), Vec::new());
    for e in &entries {
        let dotted = format!("params.{}", e.key.v);
        let Some(info) = param_info(&e.key.v) else {
            c.err(&e.key, &dotted, "unknown parameter (see `harness params`)");
            continue;
        };
        if seen.contains(&info.key) {
            c.err(&e.key, &dotted, format!("`{}` is set twice", info.key));
            continue;
        }
        seen.push(info.key);
        if let Some(u) = e.unit.as_ref().filter(|u| u.v != info.unit) {
            c.err(
                u,
                &format!("{dotted}.unit"),
                format!(
                    "this parameter's unit is `{}`, not `{}` (see `harness params`)",
                    info.unit, u.v
                ),
            );
        }
        if let Some(v) = &e.value
            && let Some(t) = canonical(&mut c, info, v, &format!("{dotted}.value"))
        {
            params.push((info.key.to_string(), t));
        }
    }
    if !c.diags.is_empty() {
        return Err(c.diags);
    }
    Ok(MaterialFile {
        name: name.map(|n| n.v).unwrap_or_default(),
        description,
        params,
    })
}

/// `[params]`: each entry an inline table of value, unit, source and (optional) note, in file
/// order.
fn entries_of(w: &mut Walker, t: &DeTable) -> Vec<Entry> {
    let mut out = Vec::new();
    for (k, v) in t {
        let key = format!("params.{}", k.get_ref());
        let Some(fields) = w.table(v, &key) else {
            continue;
        };
        let mut e = Entry {
            key: w.at(k.get_ref().to_string(), k.span()),
            value: None,
            unit: None,
        };
        for (fk, fv) in fields {
            let here = format!("{key}.{}", fk.get_ref());
            match fk.get_ref().as_ref() {
                "value" => e.value = w.scalar(fv, &here),
                "unit" => e.unit = w.string(fv, &here),
                // provenance for the reader: text, not used
                "source" | "note" => {
                    w.string(fv, &here);
                }
                _ => w.unknown(fk, &key, &["value", "unit", "source", "note"]),
            }
        }
        for field in ["value", "unit", "source"] {
            if !fields.contains_key(field) {
                w.err(
                    k.span(),
                    &key,
                    format!(
                        "missing `{field}`: every parameter of a material has a value, its unit \
                         and its source"
                    ),
                );
            }
        }
        out.push(e);
    }
    // the map is sorted by key: back to the file's order, so "set twice" is said of the second
    out.sort_by_key(|e| (e.key.line, e.key.col));
    out
}
