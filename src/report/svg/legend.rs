//! Legends: entries for the labelled series, their keys, and rows of them across a page.

use super::document::{FONT, Svg, esc, n, text_width};
use super::series::{Series, dash_attr, marker_shape, series_colour};

/// Legend labels longer than this are cut with an ellipsis so the plot keeps its width.
const MAX_LEGEND_CHARS: usize = 36;

pub(super) struct LegendEntry {
    pub(super) label: String,
    colour: String,
    dashed: bool,
    index: usize,
}

pub(super) fn legend_entries(series: &[Series]) -> Vec<LegendEntry> {
    series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .map(|(k, s)| {
            let label = if s.label.chars().count() > MAX_LEGEND_CHARS {
                s.label.chars().take(MAX_LEGEND_CHARS - 1).chain(std::iter::once('…')).collect()
            } else {
                s.label.clone()
            };
            LegendEntry { label, colour: series_colour(s, k), dashed: s.dashed, index: k }
        })
        .collect()
}

pub(super) fn legend_key(e: &LegendEntry, x: f64, y: f64, stems: bool) -> String {
    let colour = esc(&e.colour);
    let line = format!(
        r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="{colour}" stroke-width="2"{}/>"#,
        n(x),
        n(x + 26.0),
        dash_attr(e.dashed),
        y = n(y)
    );
    if stems { line + &marker_shape(e.index, x + 13.0, y, &colour) } else { line }
}

/// Legend entries in rows across the page from `top`, at most `max_rows` of them (the rest are
/// counted in a note); returns the y below the last row.
pub(super) fn horizontal_legend(svg: &mut Svg, entries: &[LegendEntry], top: f64, width: f64, max_rows: usize) -> f64 {
    if entries.is_empty() {
        return top;
    }
    let (mut x, mut y, mut row) = (40.0, top + 10.0, 1);
    for (k, e) in entries.iter().enumerate() {
        let item_w = 34.0 + text_width(&e.label, FONT) + 18.0;
        if x > 40.0 && x + item_w > width - 40.0 {
            x = 40.0;
            y += 20.0;
            row += 1;
        }
        if row == max_rows && k + 1 < entries.len() && x + item_w + 120.0 > width - 40.0 {
            svg.text(x, y + 4.0, FONT, "start", &format!("… and {} more", entries.len() - k), "");
            break;
        }
        svg.raw(&legend_key(e, x, y, false));
        svg.text(x + 34.0, y + 4.0, FONT, "start", &e.label, r#" class="legend""#);
        x += item_w;
    }
    y + 10.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg::testing::{check_document, sine, texts, with_class};
    use crate::report::svg::{Axis, line_chart, polar_chart};

    #[test]
    fn long_legends_are_cut_and_counted() {
        let many: Vec<Series> = (0..40).map(|k| sine(&format!("observer {k}"), k as f64)).collect();
        let x = Axis::linear("t [s]");
        let doc_line = line_chart("many", &x, &Axis::linear("p [Pa]"), &many);
        let doc = check_document(&doc_line, "many");
        assert_eq!(with_class(&doc, "series").len(), 40);
        assert!(texts(&doc, "legend").len() < 40);
        assert!(doc_line.contains("more</text>"));
        let polar = polar_chart("many", "SPL [dB]", (0.0, 1.0), &many);
        assert!(polar.contains("more</text>"));
        let long = [sine(&"x".repeat(100), 0.0)];
        let svg = line_chart("long", &x, &x, &long);
        assert_eq!(texts(&check_document(&svg, "long"), "legend")[0].chars().count(), MAX_LEGEND_CHARS);
    }
}
