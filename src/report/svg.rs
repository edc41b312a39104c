//! A small, dependency-free SVG line/point chart. Written by hand rather than with plotters so
//! that text needs no font files and the same data always give the same bytes.
//!
//! The legend stands below the plot, in as many columns as fit, and the canvas widens to its
//! longest entry: text widths are estimated per character ([`text_width`]) so that no entry is
//! cut off. Lines take a colour of [`PALETTE`] and, after every eight, the next dash pattern of
//! [`DASHES`]; point series take a colour and a marker of [`MARKERS`]; a line may carry a
//! translucent band (the range its mean pools).

use std::fmt::Write;

pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Draw a line through the points (else points only).
    pub line: bool,
    /// A translucent band behind the line, (x, low, high) at each x: the range the line's mean
    /// pools (over seeds). Empty: no band.
    pub band: Vec<(f64, f64, f64)>,
}

impl Series {
    /// A line through the points.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            name: name.into(),
            points,
            line: true,
            band: Vec::new(),
        }
    }

    /// Points only (measured values: experimental references, runs that are no sweep).
    pub fn points(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            line: false,
            ..Series::line(name, points)
        }
    }
}

pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub series: Vec<Series>,
}

/// Eight colours that stay apart on white and for the common colour-vision deficiencies (the
/// Okabe-Ito set without its yellow, which is too pale on white, and a brown).
pub const PALETTE: [&str; 8] = [
    "#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#000000", "#8c510a",
];
/// Solid, dashed, dotted, dash-dotted (`stroke-dasharray`; "" is solid): the i-th line has colour
/// i mod 8 and dash i / 8, so 32 lines are told apart.
pub const DASHES: [&str; 4] = ["", "8 4", "2 3", "10 3 2 3"];
/// The markers of point series, in turn (with the colour, 24 point series are told apart).
pub const MARKERS: [Marker; 6] = [
    Marker::Circle,
    Marker::Square,
    Marker::TriangleUp,
    Marker::Diamond,
    Marker::TriangleDown,
    Marker::Cross,
];

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Marker {
    /// A small filled dot: the vertices of a line.
    Dot,
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
    Cross,
}

/// How one series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Style {
    pub colour: &'static str,
    /// `stroke-dasharray` of a line ("" solid, and for point series).
    pub dash: &'static str,
    pub marker: Marker,
}

/// The style of each series of a chart: the i-th line (counting lines only) colour i mod 8 and
/// dash pattern i / 8 with dots at its vertices; the j-th point series the colour after the
/// lines' and marker j mod 6.
pub fn styles(series: &[Series]) -> Vec<Style> {
    let lines = series.iter().filter(|s| s.line).count();
    let (mut i, mut j) = (0, 0);
    series
        .iter()
        .map(|s| {
            if s.line {
                i += 1;
                Style {
                    colour: PALETTE[(i - 1) % PALETTE.len()],
                    dash: DASHES[((i - 1) / PALETTE.len()) % DASHES.len()],
                    marker: Marker::Dot,
                }
            } else {
                j += 1;
                Style {
                    colour: PALETTE[(lines + j - 1) % PALETTE.len()],
                    dash: "",
                    marker: MARKERS[(j - 1) % MARKERS.len()],
                }
            }
        })
        .collect()
}

/// The font size of the labels and the legend (px); the title's is [`TITLE_SIZE`].
pub const FONT_SIZE: f64 = 12.0;
const TITLE_SIZE: f64 = 14.0;

/// Width of a character in em, an upper bound of its advance in DejaVu Sans, the widest of the
/// usual sans-serif faces and the one a Linux viewer falls back to (Arial and Helvetica are
/// narrower): by classes, from the font's advance widths rounded up; anything outside ASCII 1 em.
fn char_em(c: char) -> f64 {
    match c {
        '\'' | 'i' | 'j' | 'l' | 'I' | 'J' | ' ' | ',' | '.' | '/' | ':' | ';' | '\\' | '|' => 0.34,
        'f' | '-' | '(' | ')' | '[' | ']' | 't' | '!' | 'r' => 0.42,
        'w' | '#' | '+' | '<' | '=' | '>' | '^' | '~' | 'M' | '%' | 'm' | 'W' | '@' => 1.0,
        'A'..='Z' | '&' => 0.8,
        c if c.is_ascii() => 0.64,
        _ => 1.0,
    }
}

/// The estimated width (px) of `text` at font size `size` (px): at least what it takes in the
/// fonts a `sans-serif` SVG renders with ([`char_em`]).
pub fn text_width(text: &str, size: f64) -> f64 {
    text.chars().map(char_em).sum::<f64>() * size
}

/// Margins of the plot area: left (tick labels, y label), right, top (title), below the plot
/// (tick labels, x label); its size; the smallest canvas width.
const L: f64 = 70.0;
const R: f64 = 20.0;
const T: f64 = 40.0;
const B: f64 = 50.0;
const PLOT_H: f64 = 310.0;
const MIN_W: f64 = 640.0;
/// Legend: the sample (line or marker) before each label, the gap between label and sample and
/// after a column, the height of a row, the space above the legend and below it.
const SAMPLE: f64 = 28.0;
const GAP: f64 = 8.0;
const COLUMN_GAP: f64 = 20.0;
const ROW: f64 = 18.0;
const LEGEND_TOP: f64 = 6.0;
const LEGEND_BOTTOM: f64 = 8.0;

/// Where things go: the canvas, and the legend's columns and rows.
struct Layout {
    w: f64,
    h: f64,
    /// Width of one legend entry with the gap after it, and the number of rows.
    entry_w: f64,
    rows: usize,
}

impl Layout {
    fn of(chart: &Chart) -> Layout {
        let longest = chart
            .series
            .iter()
            .map(|s| text_width(&s.name, FONT_SIZE))
            .fold(0.0, f64::max);
        let entry = SAMPLE + GAP + longest;
        let w = MIN_W
            .max(L + entry + R)
            .max(text_width(&chart.title, TITLE_SIZE) + 2.0 * R)
            .ceil();
        let entry_w = entry + COLUMN_GAP;
        let n = chart.series.len();
        // as many columns as fit beside each other (the last needs no gap after it)
        let cols = (((w - L - R + COLUMN_GAP) / entry_w).floor() as usize).clamp(1, n.max(1));
        let rows = n.div_ceil(cols);
        let legend = if n == 0 {
            0.0
        } else {
            LEGEND_TOP + ROW * rows as f64 + LEGEND_BOTTOM
        };
        Layout {
            w,
            h: T + PLOT_H + B + legend,
            entry_w,
            rows,
        }
    }

    /// Left end of the plot area's right edge.
    fn right(&self) -> f64 {
        self.w - R
    }

    /// The baseline of legend row `row` and the left of column `col`.
    fn entry(&self, k: usize) -> (f64, f64) {
        let (col, row) = (k / self.rows, k % self.rows);
        (
            L + self.entry_w * col as f64,
            T + PLOT_H + B + LEGEND_TOP + ROW * (row as f64 + 0.75),
        )
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// About five round tick values spanning [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-300);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * span && out.len() < 20 {
        out.push(if t.abs() < 1e-12 * span { 0.0 } else { t });
        t += step;
    }
    out
}

fn label(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&v.abs()) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.1e}")
    }
}

/// The data range (x on the axis's scale, so log10 x on a log axis) and its map to the canvas.
struct Frame {
    log_x: bool,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    right: f64,
}

impl Frame {
    fn fx(&self, x: f64) -> f64 {
        if self.log_x { x.log10() } else { x }
    }

    /// Whether a data point can be drawn (finite, and positive x on a log axis).
    fn shows(&self, x: f64, y: f64) -> bool {
        x.is_finite() && y.is_finite() && (!self.log_x || x > 0.0)
    }

    fn px(&self, x: f64) -> f64 {
        L + (self.fx(x) - self.x0) / (self.x1 - self.x0) * (self.right - L)
    }

    fn py(&self, y: f64) -> f64 {
        T + PLOT_H - (y - self.y0) / (self.y1 - self.y0) * PLOT_H
    }

    /// The range of every point and band edge, padded; a unit range when there is nothing.
    fn of(chart: &Chart, right: f64) -> Frame {
        let mut f = Frame {
            log_x: chart.log_x,
            x0: f64::MAX,
            x1: f64::MIN,
            y0: f64::MAX,
            y1: f64::MIN,
            right,
        };
        let band = chart
            .series
            .iter()
            .flat_map(|s| s.band.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]));
        let pts: Vec<(f64, f64)> = chart
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .chain(band)
            .filter(|&(x, y)| f.shows(x, y))
            .map(|(x, y)| (f.fx(x), y))
            .collect();
        for &(x, y) in &pts {
            (f.x0, f.x1, f.y0, f.y1) = (f.x0.min(x), f.x1.max(x), f.y0.min(y), f.y1.max(y));
        }
        if pts.is_empty() {
            (f.x0, f.x1, f.y0, f.y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if f.x1 - f.x0 < 1e-300 {
            f.x0 -= 0.5;
            f.x1 += 0.5;
        }
        if f.y1 - f.y0 < 1e-300 {
            let pad = (f.y0.abs() * 0.1).max(1e-12);
            f.y0 -= pad;
            f.y1 += pad;
        }
        let (padx, pady) = ((f.x1 - f.x0) * 0.05, (f.y1 - f.y0) * 0.08);
        (f.x0, f.x1, f.y0, f.y1) = (f.x0 - padx, f.x1 + padx, f.y0 - pady, f.y1 + pady);
        f
    }
}

/// One marker centred at (x, y).
fn marker(s: &mut String, m: Marker, c: &str, x: f64, y: f64) {
    let _ = match m {
        Marker::Dot => writeln!(s, r#"<circle cx="{x:.2}" cy="{y:.2}" r="2.5" fill="{c}"/>"#),
        Marker::Circle => writeln!(
            s,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="4" fill="none" stroke="{c}" stroke-width="1.5"/>"#
        ),
        Marker::Square => writeln!(
            s,
            r#"<rect x="{:.2}" y="{:.2}" width="7" height="7" fill="{c}"/>"#,
            x - 3.5,
            y - 3.5
        ),
        Marker::TriangleUp | Marker::TriangleDown => {
            let k = if m == Marker::TriangleUp { 1.0 } else { -1.0 };
            let fill = if m == Marker::TriangleUp { "none" } else { c };
            writeln!(
                s,
                r#"<path d="M{x:.2} {:.2}L{:.2} {:.2}L{:.2} {:.2}Z" fill="{fill}" stroke="{c}" stroke-width="1.5"/>"#,
                y - 5.0 * k,
                x + 4.5,
                y + 3.5 * k,
                x - 4.5,
                y + 3.5 * k
            )
        }
        Marker::Diamond => writeln!(
            s,
            r#"<path d="M{x:.2} {:.2}L{:.2} {y:.2}L{x:.2} {:.2}L{:.2} {y:.2}Z" fill="{c}"/>"#,
            y - 5.0,
            x + 4.5,
            y + 5.0,
            x - 4.5
        ),
        Marker::Cross => writeln!(
            s,
            r#"<path d="M{:.2} {:.2}L{:.2} {:.2}M{:.2} {:.2}L{:.2} {:.2}" fill="none" stroke="{c}" stroke-width="1.8"/>"#,
            x - 4.0,
            y - 4.0,
            x + 4.0,
            y + 4.0,
            x - 4.0,
            y + 4.0,
            x + 4.0,
            y - 4.0
        ),
    };
}

/// ` stroke-dasharray="…"` for a dashed line, nothing for a solid one.
fn dash_attr(dash: &str) -> String {
    if dash.is_empty() {
        String::new()
    } else {
        format!(r#" stroke-dasharray="{dash}""#)
    }
}

/// The most vertices a line shows dots at (past that the dots would hide the line).
const MAX_DOTS: usize = 30;

impl Chart {
    pub fn render(&self) -> String {
        let lay = Layout::of(self);
        let f = Frame::of(self, lay.right());
        let styles = styles(&self.series);
        let mut s = String::new();
        let (w, h) = (lay.w, lay.h);
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="{FONT_SIZE}">"#
        );
        let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
        self.axes(&mut s, &f);
        // bands first, so that every line stays on top of every band
        for (ser, st) in self.series.iter().zip(&styles) {
            band(&mut s, ser, st, &f);
        }
        for (ser, st) in self.series.iter().zip(&styles) {
            line(&mut s, ser, st, &f);
        }
        s.push_str("<g class=\"legend\">\n");
        for (k, (ser, st)) in self.series.iter().zip(&styles).enumerate() {
            legend_entry(&mut s, ser, st, lay.entry(k));
        }
        s.push_str("</g>\n</svg>\n");
        s
    }

    /// The title, the plot area's frame, the ticks and their labels, and the axis labels.
    fn axes(&self, s: &mut String, f: &Frame) {
        let mid = (L + f.right) / 2.0;
        let bottom = T + PLOT_H;
        let _ = writeln!(
            s,
            r#"<text x="{mid}" y="22" font-size="{TITLE_SIZE}" text-anchor="middle">{}</text>"#,
            esc(&self.title)
        );
        let _ = writeln!(
            s,
            r#"<rect x="{L}" y="{T}" width="{:.2}" height="{PLOT_H:.2}" fill="none" stroke="black"/>"#,
            f.right - L
        );
        for t in ticks(f.x0, f.x1) {
            let x = L + (t - f.x0) / (f.x1 - f.x0) * (f.right - L);
            let text = label(if self.log_x { 10f64.powf(t) } else { t });
            let _ = writeln!(
                s,
                r#"<line x1="{x:.2}" y1="{bottom:.2}" x2="{x:.2}" y2="{:.2}" stroke="black"/><text x="{x:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
                bottom + 5.0,
                bottom + 18.0,
                esc(&text)
            );
        }
        for t in ticks(f.y0, f.y1) {
            let y = f.py(t);
            let _ = writeln!(
                s,
                r#"<line x1="{:.2}" y1="{y:.2}" x2="{L}" y2="{y:.2}" stroke="black"/><text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"#,
                L - 5.0,
                L - 8.0,
                y + 4.0,
                esc(&label(t))
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{mid:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
            bottom + 38.0,
            esc(&self.x_label)
        );
        let ymid = T + PLOT_H / 2.0;
        let _ = writeln!(
            s,
            r#"<text x="16" y="{ymid:.2}" text-anchor="middle" transform="rotate(-90 16 {ymid:.2})">{}</text>"#,
            esc(&self.y_label)
        );
    }
}

/// A series' band: its upper edge left to right, then its lower edge back.
fn band(s: &mut String, ser: &Series, st: &Style, f: &Frame) {
    let b: Vec<(f64, f64, f64)> = ser
        .band
        .iter()
        .filter(|&&(x, lo, hi)| f.shows(x, lo) && f.shows(x, hi))
        .map(|&(x, lo, hi)| (f.px(x), f.py(lo), f.py(hi)))
        .collect();
    if b.is_empty() {
        return;
    }
    let upper = b.iter().map(|(x, _, hi)| format!("{x:.2},{hi:.2}"));
    let lower = b.iter().rev().map(|(x, lo, _)| format!("{x:.2},{lo:.2}"));
    let pts: Vec<String> = upper.chain(lower).collect();
    let _ = writeln!(
        s,
        r#"<polygon class="band" fill="{}" fill-opacity="0.15" stroke="none" points="{}"/>"#,
        st.colour,
        pts.join(" ")
    );
}

/// A series' line and its markers.
fn line(s: &mut String, ser: &Series, st: &Style, f: &Frame) {
    let c = st.colour;
    let p: Vec<(f64, f64)> = ser
        .points
        .iter()
        .filter(|&&(x, y)| f.shows(x, y))
        .map(|&(x, y)| (f.px(x), f.py(y)))
        .collect();
    if ser.line && p.len() > 1 {
        let d: Vec<String> = p.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
        let _ = writeln!(
            s,
            r#"<polyline fill="none" stroke="{c}" stroke-width="1.8"{} points="{}"/>"#,
            dash_attr(st.dash),
            d.join(" ")
        );
    }
    if !ser.line || p.len() <= MAX_DOTS {
        for &(x, y) in &p {
            marker(s, st.marker, c, x, y);
        }
    }
}

/// One legend entry, its sample (band, line, marker) then its label, at (left, baseline).
fn legend_entry(s: &mut String, ser: &Series, st: &Style, (x, y): (f64, f64)) {
    let c = st.colour;
    let mid = y - 4.0;
    if !ser.band.is_empty() {
        let _ = writeln!(
            s,
            r#"<rect x="{x:.2}" y="{:.2}" width="{SAMPLE}" height="10" fill="{c}" fill-opacity="0.15"/>"#,
            mid - 5.0
        );
    }
    if ser.line {
        let _ = writeln!(
            s,
            r#"<line x1="{x:.2}" y1="{mid:.2}" x2="{:.2}" y2="{mid:.2}" stroke="{c}" stroke-width="1.8"{}/>"#,
            x + SAMPLE,
            dash_attr(st.dash)
        );
    }
    // a line's sample is its stroke; a point series' its marker (a circle as a path: a
    // `<circle>` is a plotted point, the legend adds none)
    if !ser.line {
        let cx = x + SAMPLE / 2.0;
        if st.marker == Marker::Circle {
            let _ = writeln!(
                s,
                r#"<path d="M{:.2} {mid:.2}a4 4 0 1 0 8 0a4 4 0 1 0 -8 0" fill="none" stroke="{c}" stroke-width="1.5"/>"#,
                cx - 4.0
            );
        } else {
            marker(s, st.marker, c, cx, mid);
        }
    }
    let _ = writeln!(
        s,
        r#"<text x="{:.2}" y="{y:.2}">{}</text>"#,
        x + SAMPLE + GAP,
        esc(&ser.name)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(ticks(0.0, 10.0), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = ticks(-1.3, 0.7);
        assert!(t.first().unwrap() >= &-1.3 && t.last().unwrap() <= &0.7 && t.len() >= 4);
    }

    #[test]
    fn a_chart_renders_the_same_bytes_twice_and_escapes_text() {
        let c = Chart {
            title: "MCE <vs> h".into(),
            x_label: "h (um)".into(),
            y_label: "MCE (%)".into(),
            log_x: false,
            series: vec![Series::line(
                "a & b",
                vec![(1.0, 2.0), (2.0, 3.0), (3.0, f64::NAN)],
            )],
        };
        let (a, b) = (c.render(), c.render());
        assert_eq!(a, b);
        assert!(a.contains("MCE &lt;vs&gt; h") && a.contains("a &amp; b"));
        assert_eq!(a.matches("<circle").count(), 2, "the NaN point is dropped");
    }

    /// DejaVu Sans's advance widths of ASCII 32-126, in its 2048 units per em (read from
    /// DejaVuSans.ttf 2.37 with Pillow's `ImageFont.getlength`).
    const DEJAVU_SANS: [u16; 95] = [
        651, 821, 942, 1716, 1303, 1946, 1597, 563, 799, 799, 1024, 1716, 651, 739, 651, 690, 1303,
        1303, 1303, 1303, 1303, 1303, 1303, 1303, 1303, 1303, 690, 690, 1716, 1716, 1716, 1087,
        2048, 1401, 1405, 1430, 1577, 1294, 1178, 1587, 1540, 604, 604, 1343, 1141, 1767, 1532,
        1612, 1235, 1612, 1423, 1300, 1251, 1499, 1401, 2025, 1403, 1251, 1403, 799, 690, 799,
        1716, 1024, 1024, 1255, 1300, 1126, 1300, 1260, 721, 1300, 1298, 569, 569, 1186, 569, 1995,
        1298, 1253, 1300, 1300, 842, 1067, 803, 1298, 1212, 1675, 1212, 1212, 1075, 1303, 690,
        1303, 1716,
    ];

    #[test]
    fn the_width_estimate_is_an_upper_bound_of_dejavu_sans() {
        for (k, &w) in DEJAVU_SANS.iter().enumerate() {
            let c = char::from(32 + k as u8);
            assert!(
                char_em(c) >= f64::from(w) / 2048.0,
                "{c:?}: estimated {} em, DejaVu Sans {:.3} em",
                char_em(c),
                f64::from(w) / 2048.0
            );
        }
        // and not so loose that a legend wastes half its width: within 25 % on a label
        let label = "fluid-tension=allow wc-seed=1 ablation=no-wc-no-wb";
        let dejavu = 326.48; // px at 12 px
        let est = text_width(label, 12.0);
        assert!(est >= dejavu && est < 1.25 * dejavu, "{est}");
    }

    /// (x, y, text) of the legend's labels, and the canvas width and height.
    fn legend_labels(svg: &str) -> (Vec<(f64, f64, String)>, f64, f64) {
        let num = |tag: &str, name: &str| -> f64 {
            let k = tag.find(&format!(" {name}=\"")).expect(name) + name.len() + 3;
            tag[k..k + tag[k..].find('"').unwrap()].parse().unwrap()
        };
        let head = svg.lines().next().unwrap();
        let legend = &svg[svg.find("<g class=\"legend\">").unwrap()..];
        let labels = legend
            .lines()
            .filter(|l| l.starts_with("<text"))
            .map(|l| {
                let text = &l[l.find('>').unwrap() + 1..l.rfind("</text>").unwrap()];
                let text = text
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&amp;", "&");
                (num(l, "x"), num(l, "y"), text)
            })
            .collect();
        (labels, num(head, "width"), num(head, "height"))
    }

    fn chart_of(names: &[String]) -> Chart {
        Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_x: false,
            series: names
                .iter()
                .enumerate()
                .map(|(k, n)| Series::line(n.clone(), vec![(0.0, k as f64), (1.0, 1.0)]))
                .collect(),
        }
    }

    #[test]
    fn every_legend_label_fits_the_canvas_and_its_column() {
        let ablation: Vec<String> = ["full", "no-wb", "no-wc", "no-wc-no-wb"]
            .iter()
            .flat_map(|a| {
                (1..=3).map(move |s| format!("fluid-tension=allow wc-seed={s} ablation={a}"))
            })
            .collect();
        let long = vec![
            "W".repeat(90),
            "a label & <one> that runs on and on: mmmm ==== @@@@ %%%% wwww MMMM".into(),
        ];
        let short: Vec<String> = (0..24).map(|k| format!("s{k}")).collect();
        for names in [ablation, long, short] {
            let svg = chart_of(&names).render();
            let (labels, w, h) = legend_labels(&svg);
            assert_eq!(labels.len(), names.len(), "every series has its entry");
            for (x, y, text) in &labels {
                assert!(
                    x + text_width(text, FONT_SIZE) <= w,
                    "{text:?} at x = {x} ends past the width {w}"
                );
                assert!(*y <= h - 4.0, "{text:?} at y = {y} below the height {h}");
                assert!(*y > T + PLOT_H, "{text:?} at y = {y} is over the plot");
            }
            // entries side by side do not run into each other
            for (a, b) in labels.iter().zip(&labels[1..]) {
                for (p, q) in [(a, b), (b, a)] {
                    if p.1 == q.1 && p.0 < q.0 {
                        assert!(p.0 + text_width(&p.2, FONT_SIZE) < q.0 - SAMPLE);
                    }
                }
            }
        }
        // short labels share rows: 24 of them need fewer than 24 rows
        let svg = chart_of(&(0..24).map(|k| format!("s{k}")).collect::<Vec<_>>()).render();
        let (labels, _, _) = legend_labels(&svg);
        let mut ys: Vec<String> = labels.iter().map(|l| format!("{}", l.1)).collect();
        ys.sort();
        ys.dedup();
        assert!(ys.len() < 12, "{} rows", ys.len());
    }

    /// (stroke, stroke-dasharray) of every polyline of a rendered chart.
    fn line_styles(svg: &str) -> Vec<(String, String)> {
        let attr = |l: &str, name: &str| -> String {
            l.find(&format!(" {name}=\""))
                .map(|k| {
                    let k = k + name.len() + 3;
                    l[k..k + l[k..].find('"').unwrap()].to_string()
                })
                .unwrap_or_default()
        };
        svg.lines()
            .filter(|l| l.starts_with("<polyline"))
            .map(|l| (attr(l, "stroke"), attr(l, "stroke-dasharray")))
            .collect()
    }

    #[test]
    fn n_series_get_n_distinct_styles() {
        for n in [1, 8, 9, 18, 24, 32] {
            let names: Vec<String> = (0..n).map(|k| format!("run {k}")).collect();
            let mut drawn = line_styles(&chart_of(&names).render());
            assert_eq!(drawn.len(), n);
            drawn.sort();
            drawn.dedup();
            assert_eq!(
                drawn.len(),
                n,
                "{n} lines, {} distinct (colour, dash)",
                drawn.len()
            );
        }
        // 24 point series after 6 lines: no two share colour and marker
        let mut series: Vec<Series> = (0..6)
            .map(|k| Series::line(format!("l{k}"), vec![(0.0, 0.0), (1.0, 1.0)]))
            .collect();
        series.extend((0..24).map(|k| Series::points(format!("p{k}"), vec![(0.5, 0.5)])));
        let st = styles(&series);
        let mut points: Vec<(&str, Marker)> =
            st[6..].iter().map(|s| (s.colour, s.marker)).collect();
        assert!(st[6..].iter().all(|s| s.marker != Marker::Dot));
        points.sort_by_key(|p| format!("{p:?}"));
        points.dedup();
        assert_eq!(points.len(), 24);
    }

    #[test]
    fn a_band_is_drawn_behind_the_lines_and_widens_the_range() {
        let mut pooled = Series::line("pooled", vec![(0.0, 1.0), (1.0, 2.0)]);
        pooled.band = vec![(0.0, -10.0, 1.5), (1.0, 1.5, 30.0)];
        let c = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_x: false,
            series: vec![Series::line("plain", vec![(0.0, 0.0), (1.0, 1.0)]), pooled],
        };
        let svg = c.render();
        assert_eq!(svg.matches("<polygon class=\"band\"").count(), 1);
        let band = svg.find("<polygon").unwrap();
        assert!(svg.find("<polyline").unwrap() > band, "lines over the band");
        let pts = &svg[band..];
        let pts = &pts[pts.find("points=\"").unwrap() + 8..];
        let pts: Vec<(f64, f64)> = pts[..pts.find('"').unwrap()]
            .split(' ')
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        assert_eq!(pts.len(), 4, "upper edge there, lower edge back");
        // the band's edges set the range: -10 and 30 lie inside the plot area
        let (top, bottom) = pts
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        assert!(top > T && bottom < T + PLOT_H, "{top} {bottom}");
        // upper edge: 1.5 at x = 0 then 30 at x = 1; lower edge back: 1.5 at x = 1, -10 at x = 0
        assert!(pts[0].0 < pts[1].0 && pts[2].0 > pts[3].0);
        assert!(pts[1].1 < pts[0].1 && pts[3].1 > pts[2].1);
    }
}
