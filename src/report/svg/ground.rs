//! Ground maps: a field on a ground grid as coloured cells, with contours, sectors and markers on top.

use super::axes::{linear_ticks, min_max, padded, tick_text};
use super::colour::{BLUE_WHITE_RED, VIRIDIS, colormap};
use super::contour::{iso_lines, label_spot, level_spacing};
use super::document::{FONT, MAX_PIXEL, Rect, Svg, halo_text, n, text_width};
use std::fmt::Write as _;

/// A gridded ground field. `values[i * y_m.len() + j]` is the value at `(x_m[i], y_m[j])`; the grid
/// coordinates are cell centres and must be monotonic. Missing values (a short `values`) and
/// non-finite ones leave their cell blank.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Cell-centre x coordinates, along the flight direction (drawn up) [m].
    pub x_m: Vec<f64>,
    /// Cell-centre y coordinates, positive to port (drawn to the left) [m].
    pub y_m: Vec<f64>,
    /// The field, x-major, in the unit of `label`.
    pub values: Vec<f64>,
    /// Colour-bar label with its unit, e.g. `"OASPL [dB]"`.
    pub label: String,
    /// Blue–white–red map symmetric about 0 (for differences) instead of the level map.
    pub diverging: bool,
}

impl Heatmap {
    /// The map of `values` given at the points `(x, y)` [m] of a rectangular grid listed x-major,
    /// in the same order: the axes are the distinct coordinates in first-seen order.
    pub fn on_grid(
        points_m: impl Iterator<Item = (f64, f64)>,
        values: Vec<f64>,
        label: &str,
        diverging: bool,
    ) -> Heatmap {
        let (mut x_m, mut y_m) = (Vec::new(), Vec::new());
        for (x, y) in points_m {
            if !x_m.contains(&x) {
                x_m.push(x);
            }
            if !y_m.contains(&y) {
                y_m.push(y);
            }
        }
        Heatmap { x_m, y_m, values, label: label.into(), diverging }
    }
}

/// What is drawn on top of a contour map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overlay {
    /// Sector outlines, dashed, each label at 0.8 of its radius.
    pub sectors: Vec<SectorOutline>,
    /// Labelled points, drawn above everything else.
    pub markers: Vec<Marker>,
    /// Values of the iso-lines, in the unit of the map's values; non-finite ones are skipped.
    pub contour_levels: Vec<f64>,
}

/// A circular sector centred on the origin; azimuth 0 is +x, positive towards +y.
#[derive(Debug, Clone, PartialEq)]
pub struct SectorOutline {
    /// Azimuth of the sector's centre line [deg].
    pub centre_deg: f64,
    /// Half the sector's opening [deg] (its magnitude, capped at 180).
    pub half_width_deg: f64,
    /// Radius of the arc [m].
    pub radius_m: f64,
    /// Text on the centre line at 0.8 of the radius; empty for none.
    pub label: String,
}

impl SectorOutline {
    /// The outline of `sector`, labelled `label`.
    pub fn of(sector: &crate::acoustics::Sector, label: &str) -> SectorOutline {
        SectorOutline {
            centre_deg: sector.centre_deg,
            half_width_deg: sector.half_width_deg,
            radius_m: sector.radius_m,
            label: label.to_string(),
        }
    }
}

/// A labelled point on the ground, e.g. a rotor hub or the loudest observer.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Position along the flight direction [m]; a marker with a non-finite coordinate is skipped.
    pub x_m: f64,
    /// Position to port [m].
    pub y_m: f64,
    /// Text right of the point (left of it where it would leave the map); empty for none.
    pub label: String,
}

/// Ground map of `map` with no overlay; see [`contour_map`].
pub fn heatmap(title: &str, map: &Heatmap) -> String {
    contour_map(title, map, &Overlay::default())
}

/// The ground seen from above: x (flight direction) drawn up, y (port) to the left, equal scale in
/// metres. Cells are coloured with a viridis-like map (blue–white–red symmetric about 0 when
/// `diverging`) beside a labelled colour bar; iso-lines at `overlay.contour_levels` come from
/// marching squares on the grid and carry their level where the line is long enough; sector
/// outlines and labelled markers go on top, and an arrow shows the flight direction.
pub fn contour_map(title: &str, map: &Heatmap, overlay: &Overlay) -> String {
    let (nx, ny) = (map.x_m.len(), map.y_m.len());
    let value = |i: usize, j: usize| map.values.get(i * ny + j).copied().unwrap_or(f64::NAN);
    let x_edges = cell_edges(&map.x_m);
    let y_edges = cell_edges(&map.y_m);

    let mut xs: Vec<f64> = x_edges.iter().copied().filter(|v| v.is_finite()).collect();
    let mut ys: Vec<f64> = y_edges.iter().copied().filter(|v| v.is_finite()).collect();
    for m in overlay.markers.iter().filter(|m| m.x_m.is_finite() && m.y_m.is_finite()) {
        xs.push(m.x_m);
        ys.push(m.y_m);
    }
    let (x_lo, x_hi) = padded(min_max(xs.into_iter()).unwrap_or((-1.0, 1.0)), false);
    let (y_lo, y_hi) = padded(min_max(ys.into_iter()).unwrap_or((-1.0, 1.0)), false);

    // Equal metres per pixel on both axes, the map centred in its box; a map much wider than tall
    // gets a shorter page rather than bands of white, down to what the colour bar needs.
    let w = 800.0;
    let full = Rect { x0: 90.0, y0: 50.0, x1: w - 190.0, y1: 570.0 };
    let scale = ((full.x1 - full.x0) / (y_hi - y_lo)).min((full.y1 - full.y0) / (x_hi - x_lo));
    let (mw, mh) = ((y_hi - y_lo) * scale, (x_hi - x_lo) * scale);
    let bx = Rect { y1: full.y0 + mh.max(300.0), ..full };
    let h = bx.y1 + 70.0;
    let mut svg = Svg::new(w, h, title);
    let plot = Rect {
        x0: (bx.x0 + bx.x1 - mw) / 2.0,
        x1: (bx.x0 + bx.x1 + mw) / 2.0,
        y0: (bx.y0 + bx.y1 - mh) / 2.0,
        y1: (bx.y0 + bx.y1 + mh) / 2.0,
    };
    let sx = |y: f64| (plot.x1 - (y - y_lo) * scale).clamp(-MAX_PIXEL, MAX_PIXEL);
    let sy = |x: f64| (plot.y1 - (x - x_lo) * scale).clamp(-MAX_PIXEL, MAX_PIXEL);

    let finite_values = (0..nx).flat_map(|i| (0..ny).map(move |j| (i, j))).map(|(i, j)| value(i, j));
    let (c_lo, c_hi) = if map.diverging {
        let m = finite_values.filter(|v| v.is_finite()).fold(0.0_f64, |m, v| m.max(v.abs()));
        let m = if m > 0.0 { m } else { 1.0 };
        (-m, m)
    } else {
        padded(min_max(finite_values).unwrap_or((0.0, 1.0)), false)
    };
    let colour_of = |v: f64| colormap((v - c_lo) / (c_hi - c_lo), map.diverging);

    let clip = svg.clip_rect(&plot, 0.0);
    svg.raw(&format!(r#"<g clip-path="url(#{clip})">"#));
    svg.raw(r#"<g class="cells" shape-rendering="crispEdges">"#);
    for i in 0..nx {
        for j in 0..ny {
            let v = value(i, j);
            let (xa, xb, ya, yb) = (x_edges[i], x_edges[i + 1], y_edges[j], y_edges[j + 1]);
            if !(v.is_finite() && xa.is_finite() && xb.is_finite() && ya.is_finite() && yb.is_finite()) {
                continue;
            }
            let (px0, px1) = (sx(ya).min(sx(yb)), sx(ya).max(sx(yb)));
            let (py0, py1) = (sy(xa).min(sy(xb)), sy(xa).max(sy(xb)));
            svg.raw(&format!(
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>"#,
                n(px0),
                n(py0),
                // A pixel of overlap keeps pixel snapping from opening seams between neighbours.
                n(px1 - px0 + 1.0),
                n(py1 - py0 + 1.0),
                colour_of(v)
            ));
        }
    }
    svg.raw("</g>");

    // Centre and width of placed texts, starting with markers and their labels, which go on top.
    let mut label_boxes: Vec<(f64, f64, f64)> = Vec::new();
    for m in overlay.markers.iter().filter(|m| m.x_m.is_finite() && m.y_m.is_finite()) {
        let (px, py) = (sx(m.y_m), sy(m.x_m));
        let tw = text_width(&m.label, FONT);
        label_boxes.push((px, py, 12.0));
        label_boxes.push((px + 7.0 + tw / 2.0, py - 10.0, tw));
    }
    let mut labels = String::new();
    let level_step = level_spacing(&overlay.contour_levels);
    svg.raw(r##"<g class="contours" fill="none" stroke="#1a1a1a" stroke-width="1">"##);
    for &level in overlay.contour_levels.iter().filter(|l| l.is_finite()) {
        let lines = iso_lines(&map.x_m, &map.y_m, &map.values, level);
        let text = tick_text(level, level_step);
        let text_w = text_width(&text, 11.0);
        let mut d = String::new();
        for line in &lines {
            let px: Vec<(f64, f64)> = line.iter().map(|&(x, y)| (sx(y), sy(x))).collect();
            for (k, (a, b)) in px.iter().enumerate() {
                let _ = write!(d, "{}{} {} ", if k == 0 { "M" } else { "L" }, n(*a), n(*b));
            }
            // The first spot along the line that is inside the map and clear of other labels.
            let free = |&(x, y, _): &(f64, f64, f64)| {
                x > plot.x0 + text_w / 2.0
                    && x < plot.x1 - text_w / 2.0
                    && y > plot.y0 + 8.0
                    && y < plot.y1 - 8.0
                    && label_boxes
                        .iter()
                        .all(|&(lx, ly, lw)| (lx - x).abs() > (lw + text_w) / 2.0 || (ly - y).abs() > 14.0)
            };
            let spot =
                [0.5, 0.3, 0.7, 0.15, 0.85].into_iter().filter_map(|f| label_spot(&px, text_w + 24.0, f)).find(free);
            if let Some((x, y, angle)) = spot {
                label_boxes.push((x, y, text_w));
                let placing =
                    format!(r#" dominant-baseline="central" transform="rotate({} {} {})""#, n(angle), n(x), n(y));
                labels.push_str(&halo_text(x, y, 11.0, "middle", &text, r#" class="contour-label""#, &placing));
            }
        }
        if !d.is_empty() {
            svg.raw(&format!(r#"<path class="contour" d="{}"/>"#, d.trim_end()));
        }
    }
    svg.raw("</g>");
    svg.raw(&labels);

    svg.raw(r##"<g class="sectors" fill="none" stroke="#000000" stroke-width="1.5" stroke-dasharray="6 3">"##);
    let mut sector_labels = Vec::new();
    for s in &overlay.sectors {
        if !(s.centre_deg.is_finite() && s.half_width_deg.is_finite() && s.radius_m.is_finite()) {
            continue;
        }
        let ground = |az_deg: f64, r: f64| {
            let a = az_deg.to_radians();
            (sx(r * a.sin()), sy(r * a.cos()))
        };
        let half = s.half_width_deg.abs().min(180.0);
        let steps = ((2.0 * half / 2.0).ceil() as usize).max(1);
        let mut d = String::new();
        let (ox, oy) = ground(0.0, 0.0);
        let _ = write!(d, "M{} {} ", n(ox), n(oy));
        for k in 0..=steps {
            let az = s.centre_deg - half + 2.0 * half * (k as f64) / (steps as f64);
            let (px, py) = ground(az, s.radius_m);
            let _ = write!(d, "L{} {} ", n(px), n(py));
        }
        d.push('Z');
        svg.raw(&format!(r#"<path class="sector" d="{d}"/>"#));
        if !s.label.is_empty() {
            let (lx, ly) = ground(s.centre_deg, 0.8 * s.radius_m);
            let tw = text_width(&s.label, FONT);
            sector_labels.push((
                lx.clamp(plot.x0 + tw / 2.0 + 2.0, plot.x1 - tw / 2.0 - 2.0),
                ly.clamp(plot.y0 + 14.0, plot.y1 - 6.0),
                s.label.clone(),
            ));
        }
    }
    svg.raw("</g>");
    for (x, y, label) in &sector_labels {
        svg.raw(&halo_text(*x, *y, FONT, "middle", label, r#" class="sector-label""#, ""));
    }
    svg.raw("</g>");

    for m in overlay.markers.iter().filter(|m| m.x_m.is_finite() && m.y_m.is_finite()) {
        let (px, py) = (sx(m.y_m), sy(m.x_m));
        svg.raw(&format!(
            r##"<circle class="marker" cx="{}" cy="{}" r="4" fill="#ffffff" stroke="#000000" stroke-width="1.5"/>"##,
            n(px),
            n(py)
        ));
        if !m.label.is_empty() {
            // Labels go right of the marker unless that would leave the map.
            let tw = text_width(&m.label, FONT);
            let (lx, anchor) = if px + 7.0 + tw < plot.x1 { (px + 7.0, "start") } else { (px - 7.0, "end") };
            svg.raw(&halo_text(lx, py - 6.0, FONT, anchor, &m.label, r#" class="marker-label""#, ""));
        }
    }

    svg.frame(&plot);
    for t in linear_ticks(x_lo, x_hi, (mh / 60.0).max(2.0)) {
        let y = sy(t.value);
        svg.raw(&format!(
            r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#000000"/>"##,
            n(plot.x0 - 5.0),
            n(plot.x0),
            y = n(y)
        ));
        svg.text(plot.x0 - 8.0, y + 4.0, FONT, "end", &t.label.text(), r#" class="tick-label""#);
    }
    for t in linear_ticks(y_lo, y_hi, (mw / 80.0).max(2.0)) {
        let x = sx(t.value);
        svg.raw(&format!(
            r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#000000"/>"##,
            n(plot.y1),
            n(plot.y1 + 5.0),
            x = n(x)
        ));
        svg.text(x, plot.y1 + 19.0, FONT, "middle", &t.label.text(), r#" class="tick-label""#);
    }
    svg.text(
        (plot.x0 + plot.x1) / 2.0,
        plot.y1 + 42.0,
        14.0,
        "middle",
        "y [m] (positive to port, left)",
        r#" class="axis-label""#,
    );
    svg.rotated_text(
        plot.x0 - 58.0,
        (plot.y0 + plot.y1) / 2.0,
        14.0,
        "x [m] (flight direction, up)",
        r#" class="axis-label""#,
    );

    // Colour bar beside the map, its bottom left free for the flight-direction arrow.
    let bar = Rect { x0: plot.x1 + 28.0, x1: plot.x1 + 46.0, y0: bx.y0, y1: bx.y1 - 110.0 };
    let stops = if map.diverging { &BLUE_WHITE_RED } else { &VIRIDIS };
    let gradient = format!("{}-colour-bar", svg.id);
    svg.raw(&format!(r#"<defs><linearGradient id="{gradient}" x1="0" y1="1" x2="0" y2="0">"#));
    for (k, c) in stops.iter().enumerate() {
        svg.raw(&format!(
            r##"<stop offset="{}" stop-color="#{:02x}{:02x}{:02x}"/>"##,
            n(k as f64 / (stops.len() - 1) as f64),
            c[0],
            c[1],
            c[2]
        ));
    }
    svg.raw("</linearGradient></defs>");
    svg.raw(&format!(
        r##"<rect class="colour-bar" x="{}" y="{}" width="{}" height="{}" fill="url(#{})" stroke="#000000"/>"##,
        n(bar.x0),
        n(bar.y0),
        n(bar.x1 - bar.x0),
        n(bar.y1 - bar.y0),
        gradient
    ));
    let mut widest: f64 = 0.0;
    for t in linear_ticks(c_lo, c_hi, ((bar.y1 - bar.y0) / 40.0).max(4.0)) {
        let y = bar.y1 - (t.value - c_lo) / (c_hi - c_lo) * (bar.y1 - bar.y0);
        svg.raw(&format!(
            r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#000000"/>"##,
            n(bar.x1),
            n(bar.x1 + 4.0),
            y = n(y)
        ));
        let text = t.label.text();
        widest = widest.max(text_width(&text, FONT));
        svg.text(bar.x1 + 7.0, y + 4.0, FONT, "start", &text, r#" class="tick-label""#);
    }
    svg.rotated_text(bar.x1 + 20.0 + widest, (bar.y0 + bar.y1) / 2.0, 14.0, &map.label, r#" class="colour-bar-label""#);

    let ax = (bar.x0 + bar.x1) / 2.0;
    let (tip, base) = (bx.y1 - 78.0, bx.y1 - 30.0);
    svg.raw(&format!(
        r##"<g class="flight-arrow" stroke="#000000" stroke-width="2" fill="#000000"><line x1="{ax}" y1="{b}" x2="{ax}" y2="{t2}"/><path d="M{ax} {t} L{l} {t3} L{r} {t3} Z"/></g>"##,
        ax = n(ax),
        b = n(base),
        t = n(tip),
        t2 = n(tip + 8.0),
        t3 = n(tip + 12.0),
        l = n(ax - 6.0),
        r = n(ax + 6.0)
    ));
    svg.text(ax, base + 16.0, FONT, "middle", "flight", "");
    svg.finish()
}

/// Cell boundaries around grid centres: midpoints inside, half a spacing beyond the ends.
pub(crate) fn cell_edges(c: &[f64]) -> Vec<f64> {
    match c.len() {
        0 => Vec::new(),
        1 => vec![c[0] - 0.5, c[0] + 0.5],
        len => {
            let mut e = Vec::with_capacity(len + 1);
            e.push(c[0] - 0.5 * (c[1] - c[0]));
            e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(c[len - 1] + 0.5 * (c[len - 1] - c[len - 2]));
            e
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg::testing::{check_document, paraboloid, texts, with_class};

    #[test]
    fn contour_map_draws_levels_overlay_and_colour_bar() {
        let map = paraboloid(41, 0.25);
        let overlay = Overlay {
            sectors: vec![SectorOutline {
                centre_deg: 90.0,
                half_width_deg: 30.0,
                radius_m: 4.0,
                label: "port & aft".into(),
            }],
            markers: vec![Marker { x_m: 0.0, y_m: 0.0, label: "min <r>".into() }],
            contour_levels: vec![4.0, 9.0, f64::NAN],
        };
        let svg = contour_map("Ground map", &map, &overlay);
        let doc = check_document(&svg, "Ground map");
        assert_eq!(with_class(&doc, "contour").len(), 2);
        assert_eq!(texts(&doc, "contour-label"), ["4", "9"]);
        assert_eq!(texts(&doc, "sector-label"), ["port & aft"]);
        assert_eq!(texts(&doc, "marker-label"), ["min <r>"]);
        assert_eq!(texts(&doc, "colour-bar-label"), ["r² [m²]"]);
        assert_eq!(with_class(&doc, "colour-bar").len(), 1);
        assert_eq!(with_class(&doc, "cells")[0].children().filter(|n| n.is_element()).count(), 41 * 41);
    }

    #[test]
    fn contour_map_maps_port_left_and_flight_up() {
        let map = Heatmap {
            x_m: vec![0.0, 10.0],
            y_m: vec![0.0, 10.0],
            values: vec![1.0, 2.0, 3.0, f64::NAN],
            label: "ΔL [dB]".into(),
            diverging: true,
        };
        let svg = heatmap("Difference", &map);
        let doc = check_document(&svg, "Difference");
        let cells: Vec<(f64, f64)> = with_class(&doc, "cells")[0]
            .children()
            .filter(|n| n.is_element())
            .map(|n| (n.attribute("x").unwrap().parse().unwrap(), n.attribute("y").unwrap().parse().unwrap()))
            .collect();
        // Cells in order (x=0,y=0), (x=0,y=10), (x=10,y=0); the NaN cell is blank.
        assert_eq!(cells.len(), 3);
        assert!(cells[1].0 < cells[0].0, "larger y is further left");
        assert!(cells[2].1 < cells[0].1, "larger x is higher up");
        assert_eq!(colormap(0.5, true), "#f7f7f7");
    }

    #[test]
    fn contour_map_of_empty_or_constant_fields() {
        let empty = Heatmap { x_m: vec![], y_m: vec![], values: vec![], label: "L [dB]".into(), diverging: false };
        check_document(&heatmap("empty", &empty), "empty");
        let flat = Heatmap {
            x_m: vec![1.0],
            y_m: vec![2.0, 3.0],
            values: vec![5.0, 5.0],
            label: "L [dB]".into(),
            diverging: false,
        };
        let overlay = Overlay { contour_levels: vec![5.0], ..Overlay::default() };
        check_document(&contour_map("flat", &flat, &overlay), "flat");
        let mut holes = paraboloid(9, 1.0);
        holes.x_m[3] = f64::NAN;
        holes.y_m[0] = f64::INFINITY;
        let overlay = Overlay { contour_levels: vec![4.0, 9.0], ..Overlay::default() };
        check_document(&contour_map("holes", &holes, &overlay), "holes");
    }
}
