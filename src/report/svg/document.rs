//! The SVG document under construction and its text, number and escaping helpers.

use super::axes::TickLabel;
use std::fmt::Write as _;

pub(super) const FONT: f64 = 12.0;

/// Pixel coordinates are kept within this bound: renderers overflow on huge values, and anything
/// this far out is clipped anyway.
pub(super) const MAX_PIXEL: f64 = 1.0e5;

/// A `<text>` element; `extra` holds further attributes, each with a leading space.
fn text_element(x: f64, y: f64, size: f64, anchor: &str, content: &str, extra: &str) -> String {
    format!(
        r#"<text x="{}" y="{}" font-size="{}" text-anchor="{anchor}"{extra}>{}</text>"#,
        n(x),
        n(y),
        n(size),
        esc(content)
    )
}

/// Text over a white outline of itself, readable on any colour; `extra` goes on the text only,
/// `placing` on both copies. The outline is a copy drawn first rather than `paint-order`, which
/// SVG 1.1 renderers do not know.
pub(super) fn halo_text(x: f64, y: f64, size: f64, anchor: &str, content: &str, extra: &str, placing: &str) -> String {
    let outline = format!(r##" fill="#ffffff" stroke="#ffffff" stroke-width="3" stroke-linejoin="round"{placing}"##);
    text_element(x, y, size, anchor, content, &outline)
        + &text_element(x, y, size, anchor, content, &format!("{extra}{placing}"))
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Rect {
    pub(super) x0: f64,
    pub(super) y0: f64,
    pub(super) x1: f64,
    pub(super) y1: f64,
}

/// Rough advance of sans-serif text, enough to keep labels apart.
pub(super) fn text_width(s: &str, size: f64) -> f64 {
    s.chars().count() as f64 * 0.56 * size
}

/// A pixel coordinate with two decimals at most; non-finite values never reach here.
pub(crate) fn n(v: f64) -> String {
    debug_assert!(v.is_finite());
    let v = if v.is_finite() { v } else { 0.0 };
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// Text for XML content and attribute values; characters XML 1.0 forbids are dropped.
pub(crate) fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 || c == '\u{fffe}' || c == '\u{ffff}' => {}
            c => out.push(c),
        }
    }
    out
}

/// The `x`, `y`, `width` and `height` attributes of a `<rect>` covering `r`.
fn placed(r: &Rect) -> String {
    format!(r#"x="{}" y="{}" width="{}" height="{}""#, n(r.x0), n(r.y0), n(r.x1 - r.x0), n(r.y1 - r.y0))
}

/// Document under construction: header, white page and title on creation.
pub(super) struct Svg {
    out: String,
    /// Prefix for element ids, from the title, so several charts inlined in one page keep apart.
    pub(super) id: String,
}

impl Svg {
    pub(super) fn new(w: f64, h: f64, title: &str) -> Self {
        let hash =
            title.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
        let mut svg = Self { out: String::new(), id: format!("rp{:08x}", hash as u32) };
        let _ = write!(
            svg.out,
            r##"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" fill="#000000">
<title>{t}</title>
<rect width="{w}" height="{h}" fill="#ffffff"/>
<text class="title" x="{cx}" y="30" font-size="17" text-anchor="middle" font-weight="bold">{t}</text>
"##,
            w = n(w),
            h = n(h),
            cx = n(w / 2.0),
            t = esc(title)
        );
        svg
    }

    pub(super) fn raw(&mut self, s: &str) {
        self.out.push_str(s);
        if !s.is_empty() {
            self.out.push('\n');
        }
    }

    pub(super) fn text(&mut self, x: f64, y: f64, size: f64, anchor: &str, content: &str, extra: &str) {
        self.raw(&text_element(x, y, size, anchor, content, extra));
    }

    pub(super) fn label(&mut self, x: f64, y: f64, size: f64, anchor: &str, label: &TickLabel, extra: &str) {
        match label {
            TickLabel::Plain(s) => self.text(x, y, size, anchor, s, extra),
            TickLabel::Pow10(k) => {
                let _ = writeln!(
                    self.out,
                    r#"<text x="{}" y="{}" font-size="{}" text-anchor="{anchor}"{extra}>10<tspan dy="-0.45em" font-size="{}">{}</tspan></text>"#,
                    n(x),
                    n(y),
                    n(size),
                    n(0.75 * size),
                    esc(&k.to_string().replace('-', "\u{2212}"))
                );
            }
        }
    }

    pub(super) fn rotated_text(&mut self, x: f64, y: f64, size: f64, content: &str, extra: &str) {
        let _ = writeln!(
            self.out,
            r#"<text x="{x}" y="{y}" font-size="{}" text-anchor="middle" transform="rotate(-90 {x} {y})"{extra}>{}</text>"#,
            n(size),
            esc(content),
            x = n(x),
            y = n(y)
        );
    }

    pub(super) fn group_open(&mut self, class: &str, label: &str) {
        let _ = writeln!(self.out, r#"<g class="{class}"><title>{}</title>"#, esc(label));
    }

    /// The black outline of the plot area `r`.
    pub(super) fn frame(&mut self, r: &Rect) {
        let _ = writeln!(self.out, r##"<rect {} fill="none" stroke="#000000"/>"##, placed(r));
    }

    /// Defines a clip path for `r` widened by `margin` pixels and returns its id.
    pub(super) fn clip_rect(&mut self, r: &Rect, margin: f64) -> String {
        let r = Rect { x0: r.x0 - margin, y0: r.y0 - margin, x1: r.x1 + margin, y1: r.y1 + margin };
        let id = format!("{}-clip", self.id);
        let _ = writeln!(self.out, r#"<defs><clipPath id="{id}"><rect {}/></clipPath></defs>"#, placed(&r));
        id
    }

    pub(super) fn finish(mut self) -> String {
        self.out.push_str("</svg>\n");
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg::testing::{check_document, texts};
    use crate::report::svg::{Axis, Series, line_chart};

    #[test]
    fn text_is_escaped() {
        let title = "a < b & \"c\" > 'd'";
        let series = [Series::new("<rotor & hub>", vec![(1.0, 1.0), (2.0, 2.0)])];
        let x = Axis::linear("x <m>");
        let svg = line_chart(title, &x, &Axis::linear("y & z"), &series);
        let doc = check_document(&svg, title);
        assert_eq!(texts(&doc, "legend"), ["<rotor & hub>"]);
        assert_eq!(texts(&doc, "axis-label"), ["x <m>", "y & z"]);
        assert_eq!(esc("\u{1}<&"), "&lt;&amp;");
    }
}
