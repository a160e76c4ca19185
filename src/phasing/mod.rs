//! Phase superposition: each rotor's field computed once per grid (`RotorField`), any phase vector
//! then a sum of phase factors (`PhaseEvaluator`); metrics over grids and sectors.
//!
//! Uses SPEC §1: with rotor k advanced by ΔΨ_k in its own sense, p_k(x, t) = p_k⁰(x, t + ΔΨ_k/Ω),
//! so harmonic n picks up e^{i·n·ΔΨ_k}. Knows rotors only as placed `BladeLoads`.

pub mod config;
pub mod evaluator;
pub mod field;
pub mod flyover;
pub mod harmonic_search;
pub mod metrics;
pub mod objective;
pub mod propagate;
pub mod synthesis;

pub use config::{Configuration, FieldCache};
pub use evaluator::{PhaseEvaluator, SOFT_MAX_TEMPERATURE_DB, Scratch, SectorMetric, TimeSeries, Weighting, level_db};
pub use field::{FieldOptions, Placement, RotorField, kept_mean_square, medium_of, place};
pub use harmonic_search::HarmonicSearch;
pub use objective::{
    AllPhasesObjective, MetricObjective, PhaseConstraint, RobustObjective, SectorObjective, SectorProblem,
};
pub use propagate::{Propagation, Receiver};

/// Why fields could not be computed, combined or evaluated.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PhasingError {
    /// No BPF harmonic is asked for, or too few source samples per revolution for the highest kept
    /// order (at least four per period).
    #[error("field options: {0}")]
    Options(String),
    /// No fields, or fields that differ in grid, observer count, kept orders or shaft speed.
    #[error("fields do not combine: {0}")]
    Mismatch(String),
    /// A phase vector has the wrong length or a non-finite phase.
    #[error("phase vector: {0}")]
    Phases(String),
    /// The FW-H solve of a field failed.
    #[error(transparent)]
    Acoustics(#[from] crate::acoustics::AcousticsError),
}

/// Wraps a phase to [−180°/B, 180°/B) [rad] (SPEC §1: phases are defined modulo 360°/B).
pub fn wrap_phase(phase_rad: f64, blades: usize) -> f64 {
    let period = std::f64::consts::TAU / blades as f64;
    (phase_rad + period / 2.0).rem_euclid(period) - period / 2.0
}

/// Phases [rad] as reported: wrapped (see [`wrap_phase`]), in degrees rounded to 1e-9° so that
/// round numbers given in degrees print as given.
pub fn wrapped_deg(phases_rad: &[f64], blades: usize) -> Vec<f64> {
    phases_rad.iter().map(|&p| (wrap_phase(p, blades).to_degrees() * 1e9).round() / 1e9).collect()
}
