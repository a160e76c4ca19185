//! The full simulation: every rotor of a vehicle at once, unsteady lifting lines with a free
//! vortex wake, all rotors and wakes interacting.
//!
//! Each blade is a lifting line of `sections` bound vortex segments on its quarter-chord line
//! (radial, cosine-spaced towards root and tip). The circulation of a section follows its polar,
//! Γ = ½·|W|·c·c_l(α) (`aero::polar`), with α from the local velocity W: free stream, blade motion
//! and the velocity induced by every bound and wake vortex of the vehicle; this is iterated to a
//! fixed point every step (Prandtl's lifting line, Weissinger-type collocation on the line). The wake
//! is a lattice of vortex rings shed from the lifting line every time step, holding the circulation
//! the blade had when it was shed (Kelvin: trailed vorticity is the spanwise change of Γ, shed
//! vorticity its change in time). Wake nodes move freely with the local velocity (Adams–Bashforth
//! 2). Cores: Vatistas n = 2 on the tip trailer, Kaufmann–Scully elsewhere, initial radius
//! 0.8·c(0.75R), Squire growth with the Bhagwat–Leishman turbulent viscosity. The wake is dropped
//! beyond an age: a few revolutions in hover, in forward flight the time the free stream takes to
//! carry it two rotor diameters behind the vehicle. Loads: Kutta–Joukowski ρ·W × Γ plus the
//! unsteady term ρ·c·∂Γ/∂t along the lift, plus profile drag from the polar.
//!
//! The simulation is impulsively started and marched until the per-revolution mean thrust of every
//! rotor is periodic (`VortexOptions::periodicity_tolerance`) or a revolution budget is spent; the
//! phase-locked mean of the last revolutions (`load_revolutions`) becomes the `BladeLoads` the
//! acoustic solver takes, so the FW-H path is the same as for the fast model. A `Simulation` keeps
//! its wake and can continue with new phases or collectives (restart from a converged wake).
//!
//! Frame: the body frame moving with the vehicle (x nose, y left, z up), all rotor axes along +z;
//! the air streams past at −V (hub velocity of `OperatingPoint`).
//!
//! # Reference
//! Leishman, *Principles of Helicopter Aerodynamics* 2nd ed. (2006), ch. 10 (free-vortex wake
//! methods, vortex cores, Squire growth); Katz & Plotkin, *Low-Speed Aerodynamics* 2nd ed. (2001),
//! ch. 13 (unsteady lattice, ∂Γ/∂t load term); Bhagwat & Leishman, "Stability, consistency and
//! convergence of time-marching free-vortex rotor wake algorithms", J. AHS 46 (2001) 59–71;
//! Vatistas et al. 1991 and Barnes & Hut 1986 (see `kernel`, `tree`); thesis §2.2.3–2.2.4, §3.1.2.

mod kernel;
pub mod particles;
mod sim;
mod tree;

pub use kernel::{CoreProfile, Multipole, SegmentGeometry, segment_velocity};
pub use particles::{Merging, Particle};
pub use sim::{RotorSetup, SegmentKind, Simulation, VortexModel, WakeSegment};
pub use tree::Tree;

use super::{AeroError, AeroWarning, BladeLoads};
use serde::{Deserialize, Serialize};

/// Resolution, wake and solver settings of the full simulation. Defaults are quoted per field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct VortexOptions {
    /// Lifting-line elements per blade (default 16, the thesis' UPM mesh) [-].
    pub sections: usize,
    /// Rotor turn per time step (default 10°; 360/step must be a whole multiple of the blade
    /// count) [deg].
    pub step_deg: f64,
    /// Time march of the wake nodes (default PC2B).
    pub convection: Convection,
    /// Revolution budget of one `run` (default 30) [-].
    pub max_revolutions: usize,
    /// Revolutions whose phase-locked mean becomes the loads handed to FW-H (default 2, the two
    /// revolutions the periodicity test compares): the tone is the periodic part of the loads, and
    /// a hover wake is aperiodic beyond a few revolutions of age. A periodic stop waits until this
    /// many revolutions have had the full wake [-].
    pub load_revolutions: usize,
    /// Converged when every rotor's revolution-mean thrust changes by less than this fraction
    /// between the last two revolutions, once the wake has reached its full length (default 0.01).
    pub periodicity_tolerance: f64,
    /// Age up to which each blade's wake is a sheet of trailed and shed vorticity (default 30°);
    /// older rows are rolled up into a tip and a root vortex of the peak circulation (Leishman
    /// §10.5; a value beyond the wake age keeps the whole sheet) [deg of rotor turn].
    pub near_wake_deg: f64,
    /// Wake age in hover, in revolutions (default 8: the slipstream one radius below the disc is
    /// then clear of the truncation) [-].
    pub hover_wake_revolutions: f64,
    /// Wake length behind the vehicle in edgewise flight, in rotor diameters (default 2) [-].
    pub wake_diameters_behind: f64,
    /// Upper bound of the wake age in edgewise flight, in revolutions (default 12) [-].
    pub max_wake_revolutions: f64,
    /// Initial core radius over the chord at 0.75 R (default 0.8) [-].
    pub core_over_chord75: f64,
    /// Bhagwat–Leishman coefficient a₁ of the filaments' turbulent viscosity δ = 1 + a₁·Γ_v/ν
    /// (default 6.5·10⁻⁵) [-].
    pub core_growth_a1: f64,
    /// What the far wake becomes with age (default filaments throughout).
    pub wake: WakeModel,
    /// With `wake = particles`: age at which the rolled-up tip and root filaments become vortex
    /// particles (default 1 revolution; at least one time step beyond the near wake) [rev].
    pub conversion_revolutions: f64,
    /// With `wake = particles`: particles of opposite sign merge closer than this many mean cores
    /// (default 1, `particles::Merging`) [-].
    pub merge_overlap: f64,
    /// With `wake = particles`: whether particle strengths follow the vortex stretching
    /// dα/dt = (∇u)ᵀ·α (default false: at the defaults' resolution the stretched particle wake
    /// diverges within three revolutions, docs/validation.md; without it the particles keep their
    /// strengths while they move, spread and merge).
    pub particle_stretching: bool,
    /// With `wake = particles`: a₁ of the particles' turbulent viscosity δ = 1 + a₁·Γ_max/ν, with
    /// which they spread their cores (dσ²/dt = 2δν; ν_t ∝ Γ keeps the growth per revolution the
    /// same fraction of the radius at every scale). Default 6.5·10⁻⁵, the filaments' value; a far
    /// wake that breaks down turbulently would take more, but 0.04 (δ ≈ 10³ on the NASA rig, the
    /// top of OLAF's documented range) spreads the slipstream instead of contracting it
    /// (docs/validation.md) [-].
    pub particle_core_growth_a1: f64,
    /// Barnes–Hut opening angle θ (default 0.3: velocities within 1 % of the direct sum, `tree`
    /// tests; 0 sums every segment directly) [-].
    pub opening_angle: f64,
    /// Under-relaxation of the circulation iteration (default 0.5) [-].
    pub relaxation: f64,
    /// Circulation iteration stops when no section changes by more than this fraction of the
    /// largest circulation (default 1e-6) [-].
    pub circulation_tolerance: f64,
    /// Iterations of the circulation solve per step before a warning (default 200) [-].
    pub max_circulation_iterations: usize,
    /// Constants of the section polar that sets each section's circulation.
    pub polar: crate::aero::PolarOptions,
}

impl Default for VortexOptions {
    fn default() -> Self {
        VortexOptions {
            sections: 16,
            step_deg: 10.0,
            convection: Convection::PredictorCorrector,
            max_revolutions: 30,
            load_revolutions: 2,
            periodicity_tolerance: 0.01,
            near_wake_deg: 30.0,
            hover_wake_revolutions: 8.0,
            wake_diameters_behind: 2.0,
            max_wake_revolutions: 12.0,
            core_over_chord75: 0.8,
            core_growth_a1: 6.5e-5,
            wake: WakeModel::Filaments,
            conversion_revolutions: 1.0,
            merge_overlap: 1.0,
            particle_stretching: false,
            particle_core_growth_a1: 6.5e-5,
            opening_angle: 0.3,
            relaxation: 0.5,
            circulation_tolerance: 1e-6,
            max_circulation_iterations: 200,
            polar: crate::aero::PolarOptions::default(),
        }
    }
}

impl VortexOptions {
    /// `VortexError::Options` for the first setting outside its range (the range is in the error;
    /// the step's includes 360°/step being a whole multiple of `blade_count`), then
    /// `VortexError::Aero` for a polar constant outside its range.
    pub fn validate(&self, blade_count: usize) -> Result<(), VortexError> {
        let bad =
            |what: &'static str, value: f64, range: &'static str| Err(VortexError::Options { what, value, range });
        if !(4..=100).contains(&self.sections) {
            return bad("sections", self.sections as f64, "4 to 100");
        }
        let per_rev = 360.0 / self.step_deg;
        if !(self.step_deg.is_finite() && self.step_deg > 0.0 && self.step_deg <= 45.0)
            || (per_rev - per_rev.round()).abs() > 1e-9
            || !(per_rev.round() as usize).is_multiple_of(blade_count)
        {
            return bad("step [deg]", self.step_deg, "(0, 45], 360/step a whole multiple of the blade count");
        }
        if self.max_revolutions == 0 || self.max_revolutions > 1000 {
            return bad("max revolutions", self.max_revolutions as f64, "1 to 1000");
        }
        if !(1..=100).contains(&self.load_revolutions) {
            return bad("load revolutions", self.load_revolutions as f64, "1 to 100");
        }
        let checks = [
            ("periodicity tolerance", self.periodicity_tolerance, 1e-6, 1.0, "[1e-6, 1]"),
            ("near wake [deg]", self.near_wake_deg, 1.0, 36_000.0, "[1, 36000]"),
            ("hover wake revolutions", self.hover_wake_revolutions, 0.25, 50.0, "[0.25, 50]"),
            ("wake diameters behind", self.wake_diameters_behind, 0.0, 50.0, "[0, 50]"),
            ("max wake revolutions", self.max_wake_revolutions, 0.25, 100.0, "[0.25, 100]"),
            ("core / c75", self.core_over_chord75, 1e-3, 10.0, "[1e-3, 10]"),
            ("core growth a1", self.core_growth_a1, 0.0, 1e-2, "[0, 1e-2]"),
            ("conversion revolutions", self.conversion_revolutions, 0.05, 50.0, "[0.05, 50]"),
            ("merge overlap", self.merge_overlap, 0.0, 5.0, "[0, 5]"),
            ("particle core growth a1", self.particle_core_growth_a1, 0.0, 1.0, "[0, 1]"),
            ("opening angle", self.opening_angle, 0.0, 1.0, "[0, 1]"),
            ("relaxation", self.relaxation, 0.01, 1.0, "[0.01, 1]"),
            ("circulation tolerance", self.circulation_tolerance, 1e-12, 0.1, "[1e-12, 0.1]"),
        ];
        for (what, value, lo, hi, range) in checks {
            if !(value.is_finite() && value >= lo && value <= hi) {
                return bad(what, value, range);
            }
        }
        if self.max_circulation_iterations == 0 {
            return bad("max circulation iterations", 0.0, "at least 1");
        }
        self.polar.validate().map_err(VortexError::Aero)
    }

    /// Time steps per revolution.
    pub fn steps_per_revolution(&self) -> usize {
        (360.0 / self.step_deg).round() as usize
    }
}

/// What the far wake is made of.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, strum::EnumString, strum::Display, strum::VariantNames,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum WakeModel {
    /// Rolled-up tip and root filaments of fixed circulation out to the wake's age limit.
    Filaments,
    /// Filaments up to `conversion_revolutions`, vortex particles beyond (stretching, core
    /// spreading with the turbulent viscosity, merging of overlapping opposite-signed vorticity).
    Particles,
}

/// How wake nodes are marched in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Convection {
    /// Adams–Bashforth 2: one velocity sweep per step, weakly unstable for the wake's neutral modes.
    AdamsBashforth2,
    /// PC2B (Bhagwat & Leishman 2001): Adams–Bashforth predictor, second-order backward corrector;
    /// two sweeps per step.
    PredictorCorrector,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum SimulationEnd {
    /// Revolution-mean thrusts periodic within the tolerance.
    Periodic {
        /// Revolutions simulated since the impulsive start [-].
        revolutions: usize,
        /// Largest relative change of a rotor's revolution-mean thrust over the last two
        /// revolutions [-].
        change: f64,
    },
    /// The revolution budget was spent first; `change` is the last relative change (NaN if the
    /// wake never reached its full length).
    Budget {
        /// Revolutions simulated since the impulsive start [-].
        revolutions: usize,
        /// Last relative change of the revolution-mean thrust, or NaN [-].
        change: f64,
    },
    /// Stopped by the caller (`Simulation::run_until`) after `revolutions`.
    Stopped {
        /// Revolutions simulated since the impulsive start [-].
        revolutions: usize,
        /// Last relative change of the revolution-mean thrust, or NaN [-].
        change: f64,
    },
}

impl SimulationEnd {
    /// The reason as serde spells it (`periodic`, `budget`, `stopped`), the revolutions simulated
    /// since the impulsive start and the last relative change of the revolution-mean thrust.
    pub fn parts(&self) -> (&'static str, usize, f64) {
        match *self {
            SimulationEnd::Periodic { revolutions, change } => ("periodic", revolutions, change),
            SimulationEnd::Budget { revolutions, change } => ("budget", revolutions, change),
            SimulationEnd::Stopped { revolutions, change } => ("stopped", revolutions, change),
        }
    }
}

/// Non-fatal findings of a simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum VortexWarning {
    /// Stopped at the revolution budget, or by the caller, before the thrust was periodic.
    NotPeriodic {
        /// Revolutions simulated since the impulsive start [-].
        revolutions: usize,
        /// Last relative change of the revolution-mean thrust, or NaN [-].
        change: f64,
    },
    /// Steps whose circulation iteration hit its limit (the last iterate was used).
    CirculationNotConverged {
        /// Steps that hit the limit [-].
        steps: usize,
        /// Largest change left at the limit, over the largest circulation [-].
        worst_change: f64,
    },
    /// A rotor's averaged loads touched a limit of the section model.
    Rotor {
        /// Rotor number, 1-based.
        rotor: usize,
        /// The finding on that rotor.
        warning: AeroWarning,
    },
}

impl std::fmt::Display for VortexWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            VortexWarning::NotPeriodic { revolutions, change } => write!(
                f,
                "not periodic after {revolutions} revolutions (last change of revolution-mean thrust {:.2} %)",
                100.0 * change
            ),
            VortexWarning::CirculationNotConverged { steps, worst_change } => write!(
                f,
                "circulation iteration hit its limit in {steps} steps (worst remaining change {worst_change:.1e})"
            ),
            VortexWarning::Rotor { rotor, warning } => write!(f, "rotor {rotor}: {warning}"),
        }
    }
}

/// Why a simulation could not be set up or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VortexError {
    /// A [`VortexOptions`] setting is outside its range ([`VortexOptions::validate`]).
    #[error("vortex model option: {what} = {value} is outside {range}")]
    Options {
        /// Setting and unit.
        what: &'static str,
        /// Value given.
        value: f64,
        /// Accepted range, as text.
        range: &'static str,
    },
    /// The rotors cannot be simulated together: none given, different blade counts or shaft
    /// speeds, non-finite hubs, phases or collectives, overlapping discs, a free stream above the
    /// tip speed, control vectors of the wrong length, or loads that cannot be put on the grid.
    #[error("vortex setup: {0}")]
    Setup(String),
    /// A wake velocity became non-finite, or beyond `sim::RUNAWAY_SPEED` tip speeds, during the
    /// step.
    #[error("simulation diverged at step {step} (wake velocity non-finite or beyond 100 tip speeds)")]
    Diverged {
        /// Time step since the impulsive start [-].
        step: usize,
    },
    /// Loads were asked for before one whole revolution had been recorded since the start or the
    /// last change of controls.
    #[error("no complete revolution simulated yet")]
    NoRevolution,
    /// The air is unusable or the section polar's constants are out of range.
    #[error(transparent)]
    Aero(#[from] AeroError),
}

/// One rotor's result: the phase-locked mean of the last `load_revolutions` simulated revolutions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RotorResult {
    /// Loads on the uniform azimuth grid, averaged over the blades (what FW-H takes).
    pub loads: BladeLoads,
    /// Induced velocity through the disc at each blade section, positive down, `[azimuth][section]`
    /// on the grid of `loads` [m/s].
    pub induced_inflow_m_s: Vec<Vec<f64>>,
}

/// Result of a run: per-rotor loads, histories, termination and warnings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationOutcome {
    /// Each rotor's averaged loads, in rotor order.
    pub rotors: Vec<RotorResult>,
    /// Time of every step since the impulsive start [s].
    pub time_s: Vec<f64>,
    /// Thrust of every rotor at every step, `[step][rotor]` [N].
    pub thrust_history_n: Vec<Vec<f64>>,
    /// Revolution-mean thrust of every rotor, `[revolution][rotor]` [N].
    pub revolution_thrust_n: Vec<Vec<f64>>,
    /// Why the run stopped.
    pub termination: SimulationEnd,
    /// Vortex segments in the wake at the end [-].
    pub wake_segments: usize,
    /// Vortex particles in the wake at the end (0 with filaments) [-].
    #[serde(default)]
    pub wake_particles: usize,
    /// Particle merges over the run (0 with filaments) [-].
    #[serde(default)]
    pub particle_merges: usize,
    /// Non-fatal findings of the run.
    pub warnings: Vec<VortexWarning>,
}

impl SimulationOutcome {
    /// The per-rotor loads, in rotor order.
    pub fn loads(&self) -> Vec<BladeLoads> {
        self.rotors.iter().map(|r| r.loads.clone()).collect()
    }

    /// Whether the run stopped on periodic thrust ([`SimulationEnd::Periodic`]).
    pub fn converged(&self) -> bool {
        matches!(self.termination, SimulationEnd::Periodic { .. })
    }
}
