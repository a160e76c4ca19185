//! Line and stem charts on x and y axes, with the legend down the right margin.

use super::axes::{Axis, Mapper, axis_range, ticks};
use super::document::{FONT, Rect, Svg, esc, n, text_width};
use super::legend::{legend_entries, legend_key};
use super::series::{Series, dash_attr, marker_shape, series_colour};
use std::fmt::Write as _;

/// Lines (time series, spectra envelopes) with a legend, 1-2-5 ticks and grid lines. Non-finite
/// points (and non-positive ones on a log axis) break the line; an isolated point gets a dot.
pub fn line_chart(title: &str, x: &Axis, y: &Axis, series: &[Series]) -> String {
    cartesian(title, x, y, series, false)
}

/// Vertical stems from the bottom of the y range with a marker on top (tonal spectra: one stem per
/// harmonic). Several series sit side by side, a few pixels apart in x, so none hides another.
pub fn stem_chart(title: &str, x: &Axis, y: &Axis, series: &[Series]) -> String {
    cartesian(title, x, y, series, true)
}

fn cartesian(title: &str, x: &Axis, y: &Axis, series: &[Series], stems: bool) -> String {
    let (w, h) = (800.0, 600.0);
    let mut svg = Svg::new(w, h, title);
    let xs = series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let (x_lo, x_hi) = axis_range(x, xs, false);
    let (y_lo, y_hi) = axis_range(y, ys, stems);

    let entries = legend_entries(series);
    let legend_w = if entries.is_empty() {
        0.0
    } else {
        entries.iter().map(|e| text_width(&e.label, FONT)).fold(0.0, f64::max) + 48.0
    };
    let y_target = 8.0;
    let y_ticks = ticks(y.scale, y_lo, y_hi, y_target);
    let y_label_w = y_ticks.iter().filter(|t| t.labelled).map(|t| t.label.width(FONT)).fold(0.0, f64::max);
    let plot = Rect { x0: 46.0 + y_label_w, x1: w - 24.0 - legend_w, y0: 52.0, y1: h - 62.0 };
    let x_ticks = ticks(x.scale, x_lo, x_hi, ((plot.x1 - plot.x0) / 90.0).max(2.0));
    let mx = Mapper::new(x.scale, x_lo, x_hi, plot.x0, plot.x1);
    let my = Mapper::new(y.scale, y_lo, y_hi, plot.y1, plot.y0);

    svg.raw(r#"<g class="grid" fill="none" stroke-width="1">"#);
    for t in &x_ticks {
        if let Some(px) = mx.px(t.value) {
            let colour = if t.major { "#d9d9d9" } else { "#efefef" };
            svg.raw(&format!(
                r#"<line x1="{px}" y1="{}" x2="{px}" y2="{}" stroke="{colour}"/>"#,
                n(plot.y0),
                n(plot.y1),
                px = n(px)
            ));
        }
    }
    for t in &y_ticks {
        if let Some(py) = my.px(t.value) {
            let colour = if t.major { "#d9d9d9" } else { "#efefef" };
            svg.raw(&format!(
                r#"<line x1="{}" y1="{py}" x2="{}" y2="{py}" stroke="{colour}"/>"#,
                n(plot.x0),
                n(plot.x1),
                py = n(py)
            ));
        }
    }
    svg.raw("</g>");

    // A few pixels past the frame, so data on the edge of the range keeps its line and marker.
    let clip = svg.clip_rect(&plot, 5.0);
    svg.raw(&format!(r#"<g clip-path="url(#{clip})" fill="none" stroke-width="{}">"#, if stems { "1.5" } else { "2" }));
    let n_series = series.len() as f64;
    for (k, s) in series.iter().enumerate() {
        let colour = esc(&series_colour(s, k));
        svg.group_open("series", &s.label);
        let pts: Vec<Option<(f64, f64)>> = s.points.iter().map(|&(a, b)| Some((mx.px(a)?, my.px(b)?))).collect();
        if stems {
            let offset = (k as f64 - (n_series - 1.0) / 2.0) * 4.0;
            let mut d = String::new();
            let mut marks = String::new();
            for &(px, py) in pts.iter().flatten() {
                let px = px + offset;
                let _ = write!(d, "M{} {} V{} ", n(px), n(plot.y1), n(py));
                marks.push_str(&marker_shape(k, px, py, &colour));
            }
            if !d.is_empty() {
                svg.raw(&format!(r#"<path d="{}" stroke="{colour}"{}/>"#, d.trim_end(), dash_attr(s.dashed)));
                svg.raw(&marks);
            }
        } else {
            let mut d = String::new();
            let mut dots = String::new();
            for run in pts.split(|p| p.is_none()).filter(|r| !r.is_empty()) {
                let run: Vec<(f64, f64)> = run.iter().flatten().copied().collect();
                if run.len() == 1 {
                    let _ = write!(
                        dots,
                        r#"<circle cx="{}" cy="{}" r="3" fill="{colour}" stroke="none"/>"#,
                        n(run[0].0),
                        n(run[0].1)
                    );
                }
                for (i, (a, b)) in run.iter().enumerate() {
                    let _ = write!(d, "{}{} {} ", if i == 0 { "M" } else { "L" }, n(*a), n(*b));
                }
            }
            if !d.is_empty() {
                svg.raw(&format!(
                    r#"<path d="{}" stroke="{colour}" stroke-linejoin="round"{}/>"#,
                    d.trim_end(),
                    dash_attr(s.dashed)
                ));
            }
            svg.raw(&dots);
        }
        svg.raw("</g>");
    }
    svg.raw("</g>");

    svg.frame(&plot);
    for t in x_ticks.iter().filter(|t| t.labelled) {
        if let Some(px) = mx.px(t.value) {
            svg.raw(&format!(
                r##"<line x1="{px}" y1="{}" x2="{px}" y2="{}" stroke="#000000"/>"##,
                n(plot.y1),
                n(plot.y1 + 5.0),
                px = n(px)
            ));
            svg.label(px, plot.y1 + 19.0, FONT, "middle", &t.label, r#" class="tick-label""#);
        }
    }
    for t in y_ticks.iter().filter(|t| t.labelled) {
        if let Some(py) = my.px(t.value) {
            svg.raw(&format!(
                r##"<line x1="{}" y1="{py}" x2="{}" y2="{py}" stroke="#000000"/>"##,
                n(plot.x0 - 5.0),
                n(plot.x0),
                py = n(py)
            ));
            svg.label(plot.x0 - 8.0, py + 4.0, FONT, "end", &t.label, r#" class="tick-label""#);
        }
    }
    svg.text((plot.x0 + plot.x1) / 2.0, h - 18.0, 14.0, "middle", &x.label, r#" class="axis-label""#);
    svg.rotated_text(20.0, (plot.y0 + plot.y1) / 2.0, 14.0, &y.label, r#" class="axis-label""#);

    // One row per entry down the right margin; entries past the page bottom are counted instead.
    let lx = plot.x1 + 14.0;
    let rows = ((h - 14.0 - (plot.y0 + 12.0)) / 20.0).floor() as usize + 1;
    let shown = if entries.len() > rows { rows - 1 } else { entries.len() };
    for (row, e) in entries.iter().take(shown).enumerate() {
        let ly = plot.y0 + 12.0 + 20.0 * row as f64;
        svg.raw(&legend_key(e, lx, ly, stems));
        svg.text(lx + 34.0, ly + 4.0, FONT, "start", &e.label, r#" class="legend""#);
    }
    if shown < entries.len() {
        let ly = plot.y0 + 12.0 + 20.0 * shown as f64;
        svg.text(lx, ly + 4.0, FONT, "start", &format!("… and {} more", entries.len() - shown), "");
    }
    svg.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg::testing::{check_document, sine, texts, with_class};
    use crate::report::svg::{Scale, polar_chart};

    #[test]
    fn line_chart_has_one_path_per_series_and_a_legend() {
        let series = [sine("front rotors", 0.0), Series { dashed: true, ..sine("rear rotors", 1.0) }];
        let svg = line_chart("Pressure", &Axis::linear("time [s]"), &Axis::linear("p [Pa]"), &series);
        let doc = check_document(&svg, "Pressure");
        let groups = with_class(&doc, "series");
        assert_eq!(groups.len(), 2);
        for g in &groups {
            assert_eq!(g.descendants().filter(|n| n.has_tag_name("path")).count(), 1);
        }
        assert_eq!(texts(&doc, "legend"), ["front rotors", "rear rotors"]);
        assert_eq!(texts(&doc, "axis-label"), ["time [s]", "p [Pa]"]);
    }

    #[test]
    fn non_finite_points_are_skipped_and_break_the_line() {
        let s = Series::new(
            "gappy",
            vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0), (f64::INFINITY, 1.0), (3.0, 2.0), (4.0, 1.0)],
        );
        let svg = line_chart("Gaps", &Axis::linear("x [m]"), &Axis::log10("y [Pa]"), &[s]);
        let doc = check_document(&svg, "Gaps");
        let path = with_class(&doc, "series")[0].descendants().find(|n| n.has_tag_name("path")).unwrap();
        assert_eq!(path.attribute("d").unwrap().matches('M').count(), 3);
        // The two isolated points get dots.
        assert_eq!(with_class(&doc, "series")[0].descendants().filter(|n| n.has_tag_name("circle")).count(), 2);
    }

    #[test]
    fn degenerate_inputs_give_valid_documents() {
        let cases: Vec<(&str, Vec<Series>)> = vec![
            ("empty", vec![]),
            ("empty series", vec![Series::new("none", vec![])]),
            ("single point", vec![Series::new("one", vec![(2.0, 5.0)])]),
            ("constant", vec![Series::new("flat", vec![(0.0, 7.0), (1.0, 7.0), (2.0, 7.0)])]),
            ("all zero", vec![Series::new("zero", vec![(0.0, 0.0), (0.0, 0.0)])]),
            ("all nan", vec![Series::new("nan", vec![(f64::NAN, f64::NAN), (f64::NEG_INFINITY, 1.0)])]),
            ("huge", vec![Series::new("big", vec![(0.0, 1e300), (1.0, -1e300), (2.0, f64::MAX)])]),
            ("tiny", vec![Series::new("small", vec![(1e-310, 1e-320), (f64::MIN_POSITIVE, 2e-308)])]),
        ];
        for (title, series) in &cases {
            for scale in [Scale::Linear, Scale::Log10] {
                let y = Axis { label: "level [dB]".into(), scale, range: None };
                check_document(&line_chart(title, &Axis::linear("t [s]"), &y, series), title);
                check_document(&stem_chart(title, &Axis::log10("f [Hz]"), &y, series), title);
            }
            check_document(&polar_chart(title, "SPL [dB]", (40.0, 40.0), series), title);
        }
        let bad_range = Axis::log10("f [Hz]").with_range(-1.0, f64::NAN);
        check_document(
            &line_chart("bad range", &bad_range, &Axis::linear("y").with_range(3.0, 3.0), &cases[2].1),
            "bad range",
        );
    }

    #[test]
    fn stem_chart_offsets_series_and_draws_one_path_each() {
        let harmonics =
            |label: &str, a: f64| Series::new(label, (1..=6).map(|k| (k as f64 * 120.0, a / k as f64)).collect());
        let series = [harmonics("isolated", 80.0), harmonics("phased", 70.0)];
        let svg = stem_chart("Tones", &Axis::linear("frequency [Hz]"), &Axis::linear("SPL [dB]"), &series);
        let doc = check_document(&svg, "Tones");
        let groups = with_class(&doc, "series");
        assert_eq!(groups.len(), 2);
        let first_x = |g: &roxmltree::Node| {
            let path = g.descendants().find(|n| n.has_tag_name("path")).unwrap();
            let d = path.attribute("d").unwrap();
            assert_eq!(d.matches('M').count(), 6);
            d[1..].split(' ').next().unwrap().parse::<f64>().unwrap()
        };
        assert!(first_x(&groups[1]) - first_x(&groups[0]) > 2.0);
        assert_eq!(texts(&doc, "legend"), ["isolated", "phased"]);
    }

    #[test]
    fn output_is_deterministic() {
        let series = [sine("a", 0.0), sine("b", 0.5)];
        let x = Axis::linear("t [s]");
        let y = Axis::linear("p [Pa]");
        assert_eq!(line_chart("same", &x, &y, &series), line_chart("same", &x, &y, &series));
    }
}
