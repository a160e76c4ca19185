//! Polar charts of values over azimuth, seen from above.

use super::axes::{finite_pair, linear_ticks, padded};
use super::document::{FONT, Svg, esc, halo_text, n};
use super::legend::{horizontal_legend, legend_entries};
use super::series::{Series, dash_attr, series_colour};
use std::fmt::Write as _;

/// Polar plot of `(azimuth_deg, value)` points: azimuth 0 at the top (flight direction), positive
/// counter-clockwise (90° = port, on the left, seen from above); radius linear from `r_range.0` at
/// the centre to `r_range.1` on the outer ring, values outside clamped onto those. Each series is
/// a closed curve through its finite points in the given order.
pub fn polar_chart(title: &str, radial_label: &str, r_range: (f64, f64), series: &[Series]) -> String {
    let (w, h) = (720.0, 720.0);
    let mut svg = Svg::new(w, h, title);
    let entries = legend_entries(series);
    let legend_bottom = horizontal_legend(&mut svg, &entries, 48.0, w, 4);
    let top = legend_bottom + 40.0;
    let bottom = h - 80.0;
    let r_px = ((bottom - top) / 2.0).min(240.0);
    let (cx, cy) = (w / 2.0, (top + bottom) / 2.0);
    let (r_lo, r_hi) = padded(finite_pair(r_range).unwrap_or((0.0, 1.0)), false);
    let to_px = |v: f64| ((v.clamp(r_lo, r_hi) - r_lo) / (r_hi - r_lo)) * r_px;
    let at = |az_deg: f64, r: f64| {
        let a = az_deg.to_radians();
        (cx - r * a.sin(), cy - r * a.cos())
    };

    svg.raw(r##"<g class="grid" fill="none" stroke="#cccccc" stroke-width="1">"##);
    let rings = linear_ticks(r_lo, r_hi, 5.0);
    for t in &rings {
        let r = to_px(t.value);
        if r > 0.5 && r < r_px - 0.5 {
            svg.raw(&format!(r#"<circle cx="{}" cy="{}" r="{}"/>"#, n(cx), n(cy), n(r)));
        }
    }
    for k in 0..12 {
        let (x1, y1) = at(f64::from(k) * 30.0, r_px);
        svg.raw(&format!(r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#, n(cx), n(cy), n(x1), n(y1)));
    }
    svg.raw("</g>");
    svg.raw(&format!(
        r##"<circle class="outer-ring" cx="{}" cy="{}" r="{}" fill="none" stroke="#000000" stroke-width="1.2"/>"##,
        n(cx),
        n(cy),
        n(r_px)
    ));
    for k in 0..12 {
        let az = f64::from(k) * 30.0;
        let (lx, ly) = at(az, r_px + 14.0);
        let dx = -az.to_radians().sin();
        let anchor = if dx < -0.1 {
            "end"
        } else if dx > 0.1 {
            "start"
        } else {
            "middle"
        };
        let dy = 4.0 - 6.0 * az.to_radians().cos();
        let text = match k {
            0 => "0° flight".to_string(),
            3 => "90° port".to_string(),
            9 => "270° starboard".to_string(),
            _ => format!("{}°", k * 30),
        };
        svg.text(lx, ly + dy, FONT, anchor, &text, "");
    }

    svg.raw(r#"<g class="series-layer" fill="none" stroke-width="2">"#);
    for (k, s) in series.iter().enumerate() {
        let colour = series_colour(s, k);
        svg.group_open("series", &s.label);
        let pts: Vec<(f64, f64)> =
            s.points.iter().filter(|(a, v)| a.is_finite() && v.is_finite()).map(|&(a, v)| at(a, to_px(v))).collect();
        match pts.len() {
            0 => {}
            1 => svg.raw(&format!(
                r#"<circle cx="{}" cy="{}" r="3" fill="{}" stroke="none"/>"#,
                n(pts[0].0),
                n(pts[0].1),
                esc(&colour)
            )),
            _ => {
                let mut d = String::new();
                for (i, (x, y)) in pts.iter().enumerate() {
                    let _ = write!(d, "{}{} {} ", if i == 0 { "M" } else { "L" }, n(*x), n(*y));
                }
                d.push('Z');
                svg.raw(&format!(r#"<path d="{}" stroke="{}"{}/>"#, d, esc(&colour), dash_attr(s.dashed)));
            }
        }
        svg.raw("</g>");
    }
    svg.raw("</g>");

    // Ring values go along the 15° line right of the flight spoke, where curves cross least often.
    for t in &rings {
        let r = to_px(t.value);
        if r > 0.5 {
            let (x, y) = at(-15.0, r);
            svg.raw(&halo_text(x + 3.0, y + 4.0, 11.0, "start", &t.label.text(), r#" class="ring-label""#, ""));
        }
    }
    svg.text(cx, h - 18.0, 14.0, "middle", &format!("radius: {radial_label}"), r#" class="axis-label""#);
    svg.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg::testing::{check_document, texts, with_class};

    #[test]
    fn polar_chart_puts_port_on_the_left() {
        let s = Series::new("port lobe", vec![(0.0, 50.0), (90.0, 80.0), (180.0, 50.0), (270.0, 50.0)]);
        let svg = polar_chart("Directivity", "SPL [dB]", (40.0, 80.0), &[s]);
        let doc = check_document(&svg, "Directivity");
        let d = with_class(&doc, "series")[0]
            .descendants()
            .find(|n| n.has_tag_name("path"))
            .unwrap()
            .attribute("d")
            .unwrap();
        let xs: Vec<f64> =
            d.split(['M', 'L', 'Z']).filter_map(|p| p.split_whitespace().next()).map(|x| x.parse().unwrap()).collect();
        assert_eq!(xs.len(), 4);
        let ring = with_class(&doc, "outer-ring")[0];
        let (cx, r): (f64, f64) =
            (ring.attribute("cx").unwrap().parse().unwrap(), ring.attribute("r").unwrap().parse().unwrap());
        // 90° on the outer ring left of the centre; 270° a quarter of the way out, to the right.
        assert!((xs[1] - (cx - r)).abs() < 0.5, "{xs:?}");
        assert!((xs[3] - (cx + r / 4.0)).abs() < 0.5, "{xs:?}");
        assert!(d.ends_with('Z'));
        assert!(texts(&doc, "ring-label").contains(&"60".to_string()));
    }
}
