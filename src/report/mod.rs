//! Result documents: the JSON shapes of the command-line and HTTP contracts, and SVG charts.

pub mod fwh;
pub mod run;
pub mod sound;
pub mod svg;
pub mod vtk;
