//! A chart's data series and how each is drawn: colour, dash and marker shape.

use super::colour::PALETTE;
use super::document::n;

/// One curve (or one set of stems) with its legend label. `color` is any SVG colour; `None` takes
/// the palette colour of the series' position. An empty label leaves the series out of the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text, shortened to 36 characters ending in `…` when longer.
    pub label: String,
    /// `(x, y)` in drawing order; on a polar chart `(azimuth [deg], value)`.
    pub points: Vec<(f64, f64)>,
    /// SVG colour of the line, stems and markers.
    pub color: Option<String>,
    /// Drawn with a dashed stroke instead of a solid one.
    pub dashed: bool,
}

impl Series {
    /// A solid series in the palette colour.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self { label: label.into(), points, color: None, dashed: false }
    }
}

pub(super) fn series_colour(s: &Series, k: usize) -> String {
    s.color.clone().unwrap_or_else(|| PALETTE[k % PALETTE.len()].to_string())
}

pub(super) fn dash_attr(dashed: bool) -> &'static str {
    if dashed { r#" stroke-dasharray="7 4""# } else { "" }
}

/// Circle, square, triangle, diamond in turn, so stems stay apart in black-and-white print.
pub(super) fn marker_shape(k: usize, x: f64, y: f64, colour: &str) -> String {
    let s = 4.0;
    match k % 4 {
        0 => format!(r#"<circle cx="{}" cy="{}" r="{}" fill="{colour}" stroke="none"/>"#, n(x), n(y), n(s)),
        1 => format!(
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{colour}" stroke="none"/>"#,
            n(x - s),
            n(y - s),
            n(2.0 * s),
            n(2.0 * s)
        ),
        2 => format!(
            r#"<path d="M{} {} L{} {} L{} {} Z" fill="{colour}" stroke="none"/>"#,
            n(x),
            n(y - 1.2 * s),
            n(x + 1.1 * s),
            n(y + 0.8 * s),
            n(x - 1.1 * s),
            n(y + 0.8 * s)
        ),
        _ => format!(
            r#"<path d="M{} {} L{} {} L{} {} L{} {} Z" fill="{colour}" stroke="none"/>"#,
            n(x),
            n(y - 1.3 * s),
            n(x + 1.3 * s),
            n(y),
            n(x),
            n(y + 1.3 * s),
            n(x - 1.3 * s),
            n(y)
        ),
    }
}
