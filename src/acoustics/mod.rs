//! Tonal noise of rotating blades: compact Farassat 1A (thickness + loading), reception times,
//! observer-time resampling and spectra.
//!
//! Knows rotors only as kinematics plus compact section loads; nothing here knows airfoils, trim or
//! how the loads were obtained.

pub mod f1a;
pub mod fwh;
pub mod grid;
pub mod kinematics;
pub mod propagation;
pub mod received;
pub mod signal;
pub mod source;

pub use fwh::{FwhProblem, Medium, Observer, ObserverSignal, ObserverTime, SignalHarmonics, solve};
pub use grid::{HemisphereResolution, ObserverGrid, Panels, Sector};
pub use kinematics::{Rotation, RotorMotion};
pub use signal::Harmonics;
pub use source::{BladeSections, CompactRotor, SectionLoads};

/// Why the acoustic solver refused a problem or could not evaluate it. Indices are 0-based.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AcousticsError {
    /// A [`CompactRotor`] fails its checks ([`CompactRotor::validate`]) or its load table cannot be
    /// splined.
    #[error("invalid rotor: {0}")]
    InvalidRotor(String),
    /// The medium, observers, sample count or observer-time grid of an [`FwhProblem`] are unusable.
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
    /// An element sample approaches the observer at |M_r| ≥ 1 (or M_r is NaN), where compact F1A is
    /// singular.
    #[error(
        "element (rotor {rotor}, blade {blade}, section {section}) moves towards observer {observer} at |M_r| = {mach_r:.3} >= 1: compact F1A is subsonic only"
    )]
    SupersonicSource {
        /// Observer index.
        observer: usize,
        /// Rotor index.
        rotor: usize,
        /// Blade index.
        blade: usize,
        /// Section index.
        section: usize,
        /// Source Mach number towards the observer, y'·r̂/c [-].
        mach_r: f64,
    },
    /// The observer is within 1 µm of an element sample, or of the circle an element sweeps
    /// around an observer moving with the hub (then reported as blade 0).
    #[error("observer {observer} lies on the path of element (rotor {rotor}, blade {blade}, section {section})")]
    ObserverOnSource {
        /// Observer index.
        observer: usize,
        /// Rotor index.
        rotor: usize,
        /// Blade index.
        blade: usize,
        /// Section index.
        section: usize,
    },
}
