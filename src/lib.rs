//! rotorphase: tonal noise of electric multirotors and the rotor phase angles that steer it.
//!
//! The physics modules are pure functions of typed values; files, JSON and the command line stay in
//! `case`, `report` and the binary. See ARCHITECTURE.md for the map.

/// A unit enum whose names are spelled once, in snake_case, for serde (JSON) and strum (parsing,
/// listing, display, and through strum clap's possible values): the attributes and derives given
/// are kept, the spelling derives added.
macro_rules! spelled_enum {
    ($(#[$meta:meta])* $vis:vis enum $name:ident { $($body:tt)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        #[derive(strum::Display, strum::EnumString, strum::IntoStaticStr, strum::VariantNames, strum::VariantArray)]
        #[serde(rename_all = "snake_case")]
        #[strum(serialize_all = "snake_case")]
        $vis enum $name { $($body)* }
    };
}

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
