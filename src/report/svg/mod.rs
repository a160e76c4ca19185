//! Dependency-free SVG charts: line, stem, polar and ground contour maps for reports.
//!
//! Each chart function returns a self-contained SVG 1.1 document as a `String`; writing it anywhere
//! is the caller's business. Text uses the generic `sans-serif` family so any renderer can draw it,
//! every piece of user text is XML-escaped, non-finite values are skipped (never written), and the
//! output is a pure function of the inputs.

mod axes;
mod cartesian;
mod colour;
mod contour;
mod document;
mod ground;
mod legend;
mod polar;
mod series;
#[cfg(test)]
mod testing;

pub use axes::{Axis, Scale};
// shared with report::sound's spectrogram picture
pub use cartesian::{line_chart, stem_chart};
pub(crate) use colour::colormap;
pub(crate) use document::{esc, n};
pub(crate) use ground::cell_edges;
pub use ground::{Heatmap, Marker, Overlay, SectorOutline, contour_map, heatmap};
pub use polar::polar_chart;
pub use series::Series;
