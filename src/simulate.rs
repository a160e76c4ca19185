//! The full simulation of a case: `aero::vortex` on the trimmed vehicle (or the fixed-pitch rig)
//! at a phase vector, and its loads placed for the acoustic solver exactly as the fast model's are.
//!
//! This is the confirm step of the pipeline: the same `Placement`, grid and FW-H path as the fast
//! isolated-rotor configuration, only the loads differ (all rotors and wakes interacting). Against
//! the fast model the difference of two maps holds the rotor model (free wake against blade
//! elements) and the interaction; against `isolated_configuration` (the same free-wake model, one
//! rotor at a time, superposed) it is the interaction alone.

use crate::acoustics::{ObserverGrid, Sector};
use crate::aero::vortex::{Simulation, SimulationOutcome, VortexError, VortexModel, VortexOptions};
use crate::aero::{AeroError, OperatingPoint};
use crate::case::vehicle::{Case, CaseKind};
use crate::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, PhasingError, Scratch, Weighting};
use crate::trim::{TrimError, TrimResult};

/// Why a full simulation or its comparison failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// The simulation refused its options, or failed (diverged, no complete revolution).
    #[error(transparent)]
    Vortex(#[from] VortexError),
    /// Placing the simulated loads or evaluating their fields failed.
    #[error(transparent)]
    Phasing(#[from] PhasingError),
    /// A phase vector whose length is not the rotor count.
    #[error("{phases} phases for {rotors} rotors")]
    PhaseCount {
        /// Phases given.
        phases: usize,
        /// Rotors of the case.
        rotors: usize,
    },
    /// The sector holds no observer of the grid.
    #[error("the sector holds no observer of the grid")]
    EmptySector,
    /// An outcome whose rotors are not the configuration's.
    #[error("{simulated} simulated rotors for {placed} placed ones")]
    RotorCount {
        /// Rotors in the outcome.
        simulated: usize,
        /// Rotors in the configuration.
        placed: usize,
    },
    /// Simulating the rotors one at a time failed.
    #[error("isolated rotors: {0}")]
    Isolated(#[source] TrimError),
    /// A turn or sideslip: the free-wake simulation moves every hub at one velocity, so it cannot
    /// hold the per-hub velocities of a turn nor the banked attitude; refused rather than run as
    /// straight flight.
    #[error(
        "the full simulation does not model turns or sideslip yet (bank {bank_deg:.1}°, sideslip \
         {sideslip_deg:.1}°): use the fast model"
    )]
    Manoeuvre {
        /// Bank angle of the case [deg].
        bank_deg: f64,
        /// Sideslip of the case [deg].
        sideslip_deg: f64,
    },
}

impl SimulateError {
    /// Whether the request is to blame (options out of range, a wrong phase count, an empty
    /// sector) rather than the computation (a simulation that diverged is never bad input).
    pub fn is_bad_input(&self) -> bool {
        match self {
            SimulateError::Vortex(VortexError::Options { .. })
            | SimulateError::Isolated(TrimError::Aero(AeroError::Options { .. }))
            | SimulateError::PhaseCount { .. }
            | SimulateError::EmptySector
            | SimulateError::Manoeuvre { .. } => true,
            SimulateError::Vortex(_)
            | SimulateError::Phasing(_)
            | SimulateError::RotorCount { .. }
            | SimulateError::Isolated(_) => false,
        }
    }
}

/// The simulation of `case` at its trim state `trim` (collectives, attitude; rigs: fixed pitch)
/// with rotor phases `phases_rad`, impulsively started, not yet run. Straight flight only: a turn
/// or sideslip is [`SimulateError::Manoeuvre`].
pub fn simulation(
    case: &Case,
    trim: &TrimResult,
    phases_rad: &[f64],
    options: VortexOptions,
) -> Result<Simulation, SimulateError> {
    let (hubs, op) = match &case.kind {
        CaseKind::Vehicle { flight, .. } if !flight.is_symmetric() => {
            return Err(SimulateError::Manoeuvre {
                bank_deg: flight.bank_angle_rad.to_degrees(),
                sideslip_deg: flight.sideslip_rad.to_degrees(),
            });
        }
        CaseKind::Vehicle { vehicle, flight, .. } => {
            (vehicle.hubs.clone(), flight.operating_point(trim.state.pitch_attitude_rad))
        }
        CaseKind::Rig { hubs, .. } => (hubs.clone(), OperatingPoint::hover(case.air)),
    };
    if phases_rad.len() != hubs.len() {
        return Err(SimulateError::PhaseCount { phases: phases_rad.len(), rotors: hubs.len() });
    }
    Ok(Simulation::for_hubs(&case.rotor, &hubs, &trim.state.collective_rad, phases_rad, &op, options)?)
}

/// The fast configuration with its loads replaced by the simulated ones (same placement, air).
pub fn full_configuration(fast: &Configuration, outcome: &SimulationOutcome) -> Result<Configuration, SimulateError> {
    if outcome.rotors.len() != fast.rotors() {
        return Err(SimulateError::RotorCount { simulated: outcome.rotors.len(), placed: fast.rotors() });
    }
    Ok(Configuration { loads: outcome.loads(), ..fast.clone() })
}

/// The fast configuration with each rotor's loads from the full simulation of that rotor alone (its
/// own free wake, at the trim state's collective and interference inflow, `VortexModel`): phase
/// superposition of isolated rotors on the full simulation's own aerodynamics, as the thesis
/// superposed isolated-rotor UPM solutions. Its difference from `full_configuration` is the
/// interaction of rotors and wakes alone; its difference from `fast` is the rotor model.
pub fn isolated_configuration(
    case: &Case,
    fast: &Configuration,
    trim: &TrimResult,
    options: VortexOptions,
) -> Result<Configuration, SimulateError> {
    let loads = case.rotor_loads(&VortexModel { options }, trim).map_err(SimulateError::Isolated)?;
    Ok(Configuration { loads, ..fast.clone() })
}

/// Levels of the fast and the full model at the same phases on one grid.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// OASPL at every observer, fast model [dB].
    pub fast_db: Vec<f64>,
    /// OASPL at every observer, full simulation [dB].
    pub full_db: Vec<f64>,
    /// Mean OASPL over the sector's observers, fast model (NaN without a sector) [dB].
    pub fast_sector_mean_db: f64,
    /// Mean OASPL over the sector's observers, full simulation (NaN without a sector) [dB].
    pub full_sector_mean_db: f64,
}

/// One configuration's levels on a grid at one phase vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Levels {
    /// OASPL at every observer of the grid [dB].
    pub map_db: Vec<f64>,
    /// Mean OASPL over the sector's observers (NaN for none) [dB].
    pub sector_mean_db: f64,
    /// The same mean unsynchronised: per observer the incoherent sum of the rotors' mean squares
    /// (NaN for none) [dB].
    pub sector_baseline_db: f64,
}

/// The levels of `config` at `phases_rad` on `grid`, sector means over the observers `indices`.
pub fn levels(
    config: &Configuration,
    grid: &ObserverGrid,
    indices: &[usize],
    phases_rad: &[f64],
    options: FieldOptions,
) -> Result<Levels, SimulateError> {
    let fields = config.fields(grid, options, &FieldCache::default(), &|_, _| {})?;
    let evaluator = PhaseEvaluator::new(&fields)?;
    let map_db = evaluator.levels_db(phases_rad, Weighting::Flat)?;
    if indices.is_empty() {
        return Ok(Levels { map_db, sector_mean_db: f64::NAN, sector_baseline_db: f64::NAN });
    }
    let sector = evaluator.restrict(indices);
    Ok(Levels {
        map_db,
        sector_mean_db: sector.mean_level_db(phases_rad, &mut Scratch::default())?,
        sector_baseline_db: sector.baseline_mean_level_db(),
    })
}

/// Phase-shifted levels of `fast` and `full` on `grid` at `phases_rad`; sector means over `sector`.
pub fn compare(
    fast: &Configuration,
    full: &Configuration,
    grid: &ObserverGrid,
    sector: Option<&Sector>,
    phases_rad: &[f64],
    options: FieldOptions,
) -> Result<Comparison, SimulateError> {
    let indices = match sector {
        None => Vec::new(),
        Some(s) => {
            let indices = s.select(grid);
            if indices.is_empty() {
                return Err(SimulateError::EmptySector);
            }
            indices
        }
    };
    let (fast, full) =
        (levels(fast, grid, &indices, phases_rad, options)?, levels(full, grid, &indices, phases_rad, options)?);
    Ok(Comparison {
        fast_db: fast.map_db,
        full_db: full.map_db,
        fast_sector_mean_db: fast.sector_mean_db,
        full_sector_mean_db: full.sector_mean_db,
    })
}
