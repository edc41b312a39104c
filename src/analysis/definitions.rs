//! What an experimental metric measured, and the model's value of it by each candidate
//! definition and outline (docs/model.md 3.1.1). A microscopist's "roundness" may be ImageJ's
//! Round (4 A / (pi Major^2)) or its Circ. (4 pi A / P^2); a "Feret diameter" the largest caliper
//! or the equivalent diameter sqrt(4A/pi); and the cell may have been seen in a section or as a
//! silhouette. A reference CSV names its definition and outline per row, or says `unknown`,
//! and the comparison then reports every candidate side by side, never silently one.

use std::fmt;

/// The two kinds of outline shapes.parquet records, three of each (normal to x, y, z): the
/// model's value of a kind is the mean over its three axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OutlineKind {
    /// The silhouette (projection along an axis).
    Projection,
    /// The cut through the wall's centroid (a microscope section).
    Section,
}

impl OutlineKind {
    pub const ALL: [OutlineKind; 2] = [OutlineKind::Projection, OutlineKind::Section];

    /// The name in reference CSVs and tables.
    pub fn name(self) -> &'static str {
        match self {
            OutlineKind::Projection => "projection",
            OutlineKind::Section => "section",
        }
    }

    /// The kind of a shapes.parquet `outline` (`projection_x`, ..., `section_z`).
    pub fn of_outline(outline: &str) -> Option<OutlineKind> {
        if outline.starts_with("projection_") {
            Some(OutlineKind::Projection)
        } else if outline.starts_with("section_") {
            Some(OutlineKind::Section)
        } else {
            None
        }
    }
}

impl fmt::Display for OutlineKind {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One outline's descriptors, in the reference data's units (µm, µm², ratios), as
/// shapes.parquet records them (its columns without `_m`/`_m2`; the ratios to the fresh state).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Descriptors {
    pub area: f64,
    pub perimeter: f64,
    pub equivalent_diameter: f64,
    pub feret: f64,
    pub min_feret: f64,
    pub aspect_ratio: f64,
    pub circularity: f64,
    pub roundness: f64,
    pub compactness: f64,
    pub area_ratio: f64,
    pub perimeter_ratio: f64,
    pub equivalent_diameter_ratio: f64,
    pub feret_ratio: f64,
    pub circularity_ratio: f64,
    pub roundness_ratio: f64,
}

/// One way of computing a reference metric from an outline's descriptors.
#[derive(Clone, Copy)]
pub struct Definition {
    /// The name a reference CSV's `definition` column uses.
    pub name: &'static str,
    /// What it is, for the tables.
    pub formula: &'static str,
    pub value: fn(&Descriptors) -> f64,
}

impl fmt::Debug for Definition {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.name)
    }
}

impl PartialEq for Definition {
    fn eq(&self, other: &Definition) -> bool {
        self.name == other.name
    }
}

macro_rules! def {
    ($name:literal, $formula:literal, $d:ident => $e:expr) => {
        Definition {
            name: $name,
            formula: $formula,
            value: |$d: &Descriptors| $e,
        }
    };
}

const AREA: &[Definition] = &[def!("area", "A", d => d.area)];
const PERIMETER: &[Definition] = &[def!("perimeter", "P", d => d.perimeter)];
const DIAMETER: &[Definition] = &[
    def!("feret_max", "Feret, the largest caliper", d => d.feret),
    def!("equivalent", "sqrt(4A/pi)", d => d.equivalent_diameter),
];
const ROUNDNESS: &[Definition] = &[
    def!("imagej_round", "Round = 4A/(pi Major^2)", d => d.roundness),
    def!("circularity", "Circ. = 4 pi A/P^2", d => d.circularity),
];
const ELONGATION: &[Definition] = &[
    def!("aspect_ratio", "AR = Major/Minor of the fitted ellipse", d => d.aspect_ratio),
    def!("feret_aspect", "Feret/MinFeret", d => d.feret / d.min_feret),
];
const COMPACTNESS: &[Definition] = &[def!("compactness", "sqrt(4A/pi)/Major", d => d.compactness)];
const AREA_RATIO: &[Definition] = &[def!("area", "A/A0", d => d.area_ratio)];
const PERIMETER_RATIO: &[Definition] = &[def!("perimeter", "P/P0", d => d.perimeter_ratio)];
const DIAMETER_RATIO: &[Definition] = &[
    def!("feret_max", "Feret/Feret0", d => d.feret_ratio),
    def!("equivalent", "sqrt(A/A0)", d => d.equivalent_diameter_ratio),
];
const ROUNDNESS_RATIO: &[Definition] = &[
    def!("imagej_round", "Round/Round0", d => d.roundness_ratio),
    def!("circularity", "Circ./Circ.0", d => d.circularity_ratio),
];

/// Every metric a reference CSV may name, with its candidate definitions (the first is the
/// one the charts of the state tables lead with). The ratios are to the cell's fresh state.
pub const METRICS: &[(&str, &[Definition])] = &[
    ("area", AREA),
    ("perimeter", PERIMETER),
    ("feret_diameter", DIAMETER),
    ("roundness", ROUNDNESS),
    ("elongation", ELONGATION),
    ("compactness", COMPACTNESS),
    ("A/A0", AREA_RATIO),
    ("P/P0", PERIMETER_RATIO),
    ("D/D0", DIAMETER_RATIO),
    ("R/R0", ROUNDNESS_RATIO),
];

/// The ratio metrics the reports tabulate against X/X0.
pub const RATIOS: [&str; 4] = ["A/A0", "D/D0", "P/P0", "R/R0"];

/// The candidate definitions of `metric` (None: not a metric the model can compute).
pub fn candidates(metric: &str) -> Option<&'static [Definition]> {
    METRICS.iter().find(|(m, _)| *m == metric).map(|(_, d)| *d)
}

/// One model quantity: a metric by one definition on one kind of outline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measure {
    pub metric: &'static str,
    pub definition: Definition,
    pub outline: OutlineKind,
}

impl Measure {
    /// "R/R0 (imagej_round, section)".
    pub fn name(&self) -> String {
        format!(
            "{} ({}, {})",
            self.metric, self.definition.name, self.outline
        )
    }

    /// A file-name stem: "r_r0_imagej_round_section".
    pub fn slug(&self) -> String {
        let metric: String = self
            .metric
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect();
        format!("{metric}_{}_{}", self.definition.name, self.outline)
    }
}

/// Every measure the model computes: each metric by each definition on each kind of outline.
pub fn all_measures() -> Vec<Measure> {
    let mut out = Vec::new();
    for (metric, defs) in METRICS {
        for d in *defs {
            for o in OutlineKind::ALL {
                out.push(Measure {
                    metric,
                    definition: *d,
                    outline: o,
                });
            }
        }
    }
    out
}

/// The values of every measure for one cell state, given its projection and section means.
pub fn measures(projection: &Descriptors, section: &Descriptors) -> Vec<(Measure, f64)> {
    all_measures()
        .into_iter()
        .map(|m| {
            let d = match m.outline {
                OutlineKind::Projection => projection,
                OutlineKind::Section => section,
            };
            (m, (m.definition.value)(d))
        })
        .collect()
}

/// One relation between the fresh means of a source, under a pair of definitions: the value the
/// other means imply against the value the source states.
#[derive(Clone, Debug, PartialEq)]
pub struct Consistency {
    pub metric: &'static str,
    /// The definition this row tries, and the relation it implies.
    pub assumption: &'static str,
    pub implied: f64,
    pub stated: f64,
}

impl Consistency {
    /// implied / stated - 1.
    pub fn mismatch(&self) -> f64 {
        self.implied / self.stated - 1.0
    }
}

/// The relations ImageJ's definitions impose on one source's fresh means (`get`: the stated
/// value of a metric, µm and µm²). The ellipse relations (Major = sqrt(4 A AR / pi), Round =
/// 1/AR, compactness = 1/sqrt(AR)) hold exactly for an elliptic outline and only roughly for a
/// mean over cells (a mean of ratios is not the ratio of means), so a few per cent apart is
/// agreement and ten is not.
pub fn fresh_consistency(get: impl Fn(&str) -> Option<f64>) -> Vec<Consistency> {
    use std::f64::consts::PI;
    let mut out = Vec::new();
    let mut push = |metric, assumption, implied: Option<f64>, stated: Option<f64>| {
        if let (Some(implied), Some(stated)) = (implied, stated) {
            out.push(Consistency {
                metric,
                assumption,
                implied,
                stated,
            });
        }
    };
    let (a, p) = (get("area"), get("perimeter"));
    let (e, r, c) = (get("elongation"), get("roundness"), get("compactness"));
    let equivalent = a.map(|a| (4.0 * a / PI).sqrt());
    let major = a.zip(e).map(|(a, e)| (4.0 * a * e / PI).sqrt());
    push(
        "feret_diameter",
        "equivalent: sqrt(4A/pi)",
        equivalent,
        get("feret_diameter"),
    );
    push(
        "feret_diameter",
        "feret_max: the ellipse's Major = sqrt(4 A AR/pi), elongation = AR",
        major,
        get("feret_diameter"),
    );
    push(
        "roundness",
        "circularity: 4 pi A/P^2 of the mean A and P",
        a.zip(p).map(|(a, p)| 4.0 * PI * a / (p * p)),
        r,
    );
    push(
        "roundness",
        "imagej_round: 1/AR of an ellipse, elongation = AR",
        e.map(|e| 1.0 / e),
        r,
    );
    push(
        "roundness",
        "imagej_round: compactness^2 (compactness = sqrt(4A/pi)/Major)",
        c.map(|c| c * c),
        r,
    );
    push(
        "compactness",
        "sqrt(4A/pi)/Major = 1/sqrt(AR) of an ellipse, elongation = AR",
        e.map(|e| 1.0 / e.sqrt()),
        c,
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_metric_has_distinct_definition_names_and_slugs() {
        let ms = all_measures();
        let mut slugs: Vec<String> = ms.iter().map(Measure::slug).collect();
        slugs.sort();
        slugs.dedup();
        assert_eq!(slugs.len(), ms.len());
        assert_eq!(
            Measure {
                metric: "R/R0",
                definition: ROUNDNESS_RATIO[0],
                outline: OutlineKind::Section
            }
            .slug(),
            "r_r0_imagej_round_section"
        );
    }

    #[test]
    fn an_ellipse_of_axes_a_b_is_consistent_under_imagej_and_not_under_circularity() {
        // an ellipse of semi-axes 2 and 1: A = 2 pi, AR = 2, Round = 1/2, compactness = 1/sqrt 2,
        // its perimeter by Ramanujan's formula; a stated "roundness" of Round
        let (sa, sb) = (2.0_f64, 1.0_f64);
        let pi = std::f64::consts::PI;
        let area = pi * sa * sb;
        let h = ((sa - sb) / (sa + sb)).powi(2);
        let perimeter = pi * (sa + sb) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
        let stated = |m: &str| match m {
            "area" => Some(area),
            "perimeter" => Some(perimeter),
            "elongation" => Some(2.0),
            "roundness" => Some(0.5),
            "compactness" => Some(0.5f64.sqrt()),
            "feret_diameter" => Some(2.0 * sa),
            _ => None,
        };
        let rows = fresh_consistency(stated);
        let find = |a: &str| rows.iter().find(|r| r.assumption.starts_with(a)).unwrap();
        assert!(find("feret_max").mismatch().abs() < 1e-12);
        assert!(find("imagej_round: 1/AR").mismatch().abs() < 1e-12);
        assert!(find("imagej_round: compactness").mismatch().abs() < 1e-12);
        assert!(find("sqrt(4A/pi)/Major").mismatch().abs() < 1e-12);
        // the ellipse's Circ. is not its Round, nor is its equivalent diameter its Feret
        assert!(find("circularity").mismatch() > 0.4);
        assert!(find("equivalent").mismatch() < -0.25);
    }
}
