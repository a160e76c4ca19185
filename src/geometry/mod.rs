//! What flies: blade tables and their NACA sections, rotors, vehicle layouts, the airframe drag model.
//!
//! Everything here is a plain value in SI units (angles in radians); nothing here knows how a rotor is
//! simulated. Constructors validate, so a value of these types is always physically usable.

pub mod blade;
pub mod drag;
pub mod naca;
pub mod rotor;
pub mod vehicle;

pub use blade::{BladeStation, BladeTable};
pub use drag::DragModel;
pub use naca::Naca4;
pub use rotor::{Rotation, Rotor};
pub use vehicle::{Hub, Vehicle};

/// A geometry value that cannot describe a real rotor or vehicle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error("blade table needs at least 2 stations, got {0}")]
    TooFewStations(usize),
    #[error("blade station {index}: r/R must increase strictly within (0, 1], got {r_over_radius}")]
    StationOrder { index: usize, r_over_radius: f64 },
    #[error("blade station {index}: {what} = {value} is outside {range}")]
    StationValue { index: usize, what: &'static str, value: f64, range: &'static str },
    #[error("NACA section: {what} = {value} is outside {range}")]
    Section { what: &'static str, value: f64, range: &'static str },
    #[error("rotor: {what} = {value} is outside {range}")]
    Rotor { what: &'static str, value: f64, range: &'static str },
    #[error("root cut-out r/R = {root} lies outside the blade table ({first} to {last})")]
    RootCutout { root: f64, first: f64, last: f64 },
    #[error("vehicle: {what} = {value} is outside {range}")]
    Vehicle { what: &'static str, value: f64, range: &'static str },
    #[error("vehicle needs an even rotor count of 4 or more (adjacent rotors counter-rotate), got {0}")]
    RotorCount(usize),
    #[error("drag model: {what} = {value} is outside {range}")]
    Drag { what: &'static str, value: f64, range: &'static str },
}

/// `Ok(value)` if `value` is finite and inside `[lo, hi]`, else the error built by `err`.
pub(crate) fn check_range(
    value: f64,
    lo: f64,
    hi: f64,
    err: impl FnOnce() -> GeometryError,
) -> Result<f64, GeometryError> {
    if value.is_finite() && value >= lo && value <= hi { Ok(value) } else { Err(err()) }
}
