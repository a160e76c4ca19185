//! Phase superposition: each rotor's field computed once per grid (`RotorField`), any phase vector
//! then a sum of phase factors (`PhaseEvaluator`); metrics over grids and sectors.
//!
//! Uses SPEC §1: with rotor k advanced by ΔΨ_k in its own sense, p_k(x, t) = p_k⁰(x, t + ΔΨ_k/Ω),
//! so harmonic n picks up e^{i·n·ΔΨ_k}. Knows rotors only as placed `BladeLoads`.

pub mod config;
pub mod evaluator;
pub mod field;
pub mod metrics;
pub mod objective;

pub use config::{Configuration, FieldCache};
pub use evaluator::{PhaseEvaluator, Scratch, TimeSeries, Weighting, level_db};
pub use field::{FieldOptions, Placement, RotorField, medium_of, place, rotor_fields};
pub use objective::{AllPhasesObjective, SectorObjective};

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PhasingError {
    #[error("field options: {0}")]
    Options(String),
    #[error("fields do not combine: {0}")]
    Mismatch(String),
    #[error("phase vector: {0}")]
    Phases(String),
    #[error(transparent)]
    Acoustics(#[from] crate::acoustics::AcousticsError),
}

/// Wraps a phase to [−180°/B, 180°/B) [rad] (SPEC §1: phases are defined modulo 360°/B).
pub fn wrap_phase(phase_rad: f64, blades: usize) -> f64 {
    let period = std::f64::consts::TAU / blades as f64;
    (phase_rad + period / 2.0).rem_euclid(period) - period / 2.0
}
