//! Tonal noise of rotating blades: compact Farassat 1A (thickness + loading), reception times,
//! observer-time resampling and spectra.
//!
//! Knows rotors only as kinematics plus compact section loads; nothing here knows airfoils, trim or
//! how the loads were obtained.

pub mod f1a;
pub mod fwh;
pub mod grid;
pub mod kinematics;
pub mod signal;
pub mod source;

pub use fwh::{FwhProblem, Medium, Observer, ObserverSignal, ObserverTime, SignalHarmonics, solve};
pub use grid::{HemisphereResolution, ObserverGrid, Panels, Sector};
pub use kinematics::{Rotation, RotorMotion};
pub use signal::Harmonics;
pub use source::{BladeSections, CompactRotor, SectionLoads};

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AcousticsError {
    #[error("invalid rotor: {0}")]
    InvalidRotor(String),
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
    #[error(
        "element (rotor {rotor}, blade {blade}, section {section}) moves towards observer {observer} at |M_r| = {mach_r:.3} >= 1: compact F1A is subsonic only"
    )]
    SupersonicSource { observer: usize, rotor: usize, blade: usize, section: usize, mach_r: f64 },
    #[error("observer {observer} lies on the path of element (rotor {rotor}, blade {blade}, section {section})")]
    ObserverOnSource { observer: usize, rotor: usize, blade: usize, section: usize },
}
