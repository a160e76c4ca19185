//! Checks and sample data shared by the chart tests.

use super::{Heatmap, Series};

/// Parses `svg` as XML and checks what every chart must satisfy.
pub(super) fn check_document<'a>(svg: &'a str, title: &str) -> roxmltree::Document<'a> {
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not XML: {e}\n{svg}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.tag_name().namespace(), Some("http://www.w3.org/2000/svg"));
    assert!(root.attribute("viewBox").is_some());
    for bad in ["NaN", "inf"] {
        assert!(!svg.contains(bad), "{bad} in output");
    }
    let title_text = doc.descendants().find(|n| n.attribute("class") == Some("title")).and_then(|n| n.text());
    assert_eq!(title_text, Some(title));
    doc
}

pub(super) fn with_class<'a>(doc: &'a roxmltree::Document<'a>, class: &str) -> Vec<roxmltree::Node<'a, 'a>> {
    doc.descendants().filter(|n| n.attribute("class") == Some(class)).collect()
}

pub(super) fn texts(doc: &roxmltree::Document, class: &str) -> Vec<String> {
    with_class(doc, class)
        .iter()
        .map(|n| n.descendants().filter(|d| d.is_text()).filter_map(|d| d.text()).collect())
        .collect()
}

pub(super) fn sine(label: &str, phase: f64) -> Series {
    Series::new(label, (0..50).map(|k| (k as f64 * 0.01, (k as f64 * 0.3 + phase).sin())).collect())
}

pub(super) fn paraboloid(n: usize, h: f64) -> Heatmap {
    let c: Vec<f64> = (0..n).map(|k| (k as f64 - (n - 1) as f64 / 2.0) * h).collect();
    let values = c.iter().flat_map(|x| c.iter().map(move |y| x * x + y * y)).collect();
    Heatmap { x_m: c.clone(), y_m: c, values, label: "r² [m²]".into(), diverging: false }
}
