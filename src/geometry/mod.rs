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
pub use vehicle::{Hub, Ring, RingSenses, Vehicle};

/// A geometry value that cannot describe a real rotor or vehicle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A blade table with fewer than two stations (the count given).
    #[error("blade table needs at least 2 stations, got {0}")]
    TooFewStations(usize),
    /// A station's r/R is not finite, not above the previous station's, or above 1.
    #[error("blade station {index}: r/R must increase strictly within (0, 1], got {r_over_radius}")]
    StationOrder {
        /// Station index, 0-based.
        index: usize,
        /// Its radial position as a fraction of the tip radius [-].
        r_over_radius: f64,
    },
    /// A station's chord or twist is outside its range.
    #[error("blade station {index}: {what} = {value} is outside {range}")]
    StationValue {
        /// Station index, 0-based.
        index: usize,
        /// Quantity and unit.
        what: &'static str,
        /// Value given.
        value: f64,
        /// Accepted range, as text.
        range: &'static str,
    },
    /// A NACA camber, camber position or thickness ratio, or a blade's pitch offset, is outside its
    /// range.
    #[error("NACA section: {what} = {value} is outside {range}")]
    Section {
        /// Quantity and unit.
        what: &'static str,
        /// Value given.
        value: f64,
        /// Accepted range, as text.
        range: &'static str,
    },
    /// A rotor's radius, blade count or shaft speed is outside its range, or its blade table stops
    /// short of the tip.
    #[error("rotor: {what} = {value} is outside {range}")]
    Rotor {
        /// Quantity and unit.
        what: &'static str,
        /// Value given.
        value: f64,
        /// Accepted range, as text.
        range: &'static str,
    },
    /// The root cut-out is not finite or lies outside `[first, last)` of the blade table.
    #[error("root cut-out r/R = {root} lies outside the blade table ({first} to {last})")]
    RootCutout {
        /// Root cut-out asked for, as a fraction of the tip radius [-].
        root: f64,
        /// r/R of the first blade station [-].
        first: f64,
        /// r/R of the last blade station [-].
        last: f64,
    },
    /// A vehicle's hub distance, rotor-plane height or mass is outside its range.
    #[error("vehicle: {what} = {value} is outside {range}")]
    Vehicle {
        /// Quantity and unit.
        what: &'static str,
        /// Value given.
        value: f64,
        /// Accepted range, as text.
        range: &'static str,
    },
    /// The rotor count (given) is odd, below 4 or above 32 (of a ring layout: above 32).
    #[error("vehicle needs an even rotor count of 4 to 32 (adjacent rotors counter-rotate), got {0}")]
    RotorCount(usize),
    /// A ring layout with no ring or more than [`vehicle::MAX_RINGS`] (the number given).
    #[error("a ring layout needs 1 to 2 rings, got {0}")]
    RingCount(usize),
    /// A ring's rotor count does not suit its rotation senses: at least 2 and even for alternating
    /// senses, a multiple of 4 for paired ones.
    #[error(
        "ring {ring}: {count} rotors do not suit {senses:?} senses (alternating: even, at least 2; paired: a multiple of 4)"
    )]
    RingRotors {
        /// Ring, 1-based.
        ring: usize,
        /// Rotors asked for on it.
        count: usize,
        /// The senses asked for.
        senses: vehicle::RingSenses,
    },
    /// Two hubs less than 1 mm apart in plan view (rotor numbers).
    #[error("rotors {first} and {second} sit on the same hub")]
    CoincidentHubs {
        /// The earlier rotor.
        first: usize,
        /// The later rotor.
        second: usize,
    },
    /// A drag model's flat-plate area or centre-of-pressure depth is outside its range.
    #[error("drag model: {what} = {value} is outside {range}")]
    Drag {
        /// Quantity and unit.
        what: &'static str,
        /// Value given.
        value: f64,
        /// Accepted range, as text.
        range: &'static str,
    },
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
