//! rotorphase: tonal noise of electric multirotors and the rotor phase angles that steer it.
//!
//! The physics modules are pure functions of typed values; files, JSON and the command line stay in
//! `case`, `report` and the binary. See ARCHITECTURE.md for the map.

pub mod acoustics;
pub mod aero;
pub mod atmosphere;
pub mod case;
pub mod geometry;
pub mod interp;
pub mod optim;
pub mod phasing;
pub mod pipeline;
pub mod report;
#[cfg(feature = "service")]
pub mod service;
pub mod simulate;
pub mod trim;
pub mod validate;
