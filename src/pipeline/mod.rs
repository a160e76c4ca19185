//! The steps from a validated case to evaluations and an optimisation, shared by the CLI and the
//! service so that both compute the same numbers by construction: trim and isolated-rotor
//! solutions, rotor fields on a grid, the metrics of phase vectors, the optimisation (resumable
//! from recorded trials) and its confirm step. Pure like the physics below it: no I/O, no clock.

use crate::optim::{OptimError, Termination};
use crate::phasing::PhasingError;
use crate::simulate::SimulateError;
use crate::trim::TrimError;

mod confirm;
mod constraints;
mod discrepancy;
mod evaluate;
pub mod flyover;
mod grid;
pub mod listen;
mod model;
mod optimise;
mod refine;
mod replay;
mod report;
pub mod request;

pub use request::InputError;

use confirm::confirm_full;
use refine::refine;
use replay::{Recording, RecordingState};
use request::{ValidEvaluate, ValidOptimise};

pub use confirm::{ConfirmModel, ConfirmProgress, ConfirmSettings, confirm_direct, corrected_model};
pub use constraints::{Constraint, ConstraintReport, ParetoPoint, ParetoReport};
pub use evaluate::{EvaluationDetail, EvaluationReport, GridMetrics, Metrics, Spectrum, evaluate, evaluate_request};
pub use grid::{GridSpec, SolvedGrid, parse_sector};
pub use model::{FastRotorModel, fast_configuration, solve};
pub use optimise::{Hooks, OptimiseSettings, RobustSettings, Subject, Trial, optimise};
pub use refine::{RefineSettings, Refinement, RefinementRound, RoundCheckpoint};
pub use report::{Confirmation, FullConfirmation, HistoryEntry, OptimiseReport, RobustReport, Robustness};

/// Version of the models behind a solution; part of every solution's content hash, so a change of
/// the physics never serves a stale cached solution. The trailing revision counts changes of the
/// hash itself: revision 2 hashes the canonical JSON of the validated case (the first hashed its
/// `Debug` text), so every solution id changed once with it and cached solutions are rebuilt.
pub const MODEL_VERSION: &str = concat!("rotorphase-", env!("CARGO_PKG_VERSION"), "/bemt-isolated/f1a-compact/2");

/// Output warping of the surrogates for a level in dB: 10/ln 10 models the power ratio.
const WARP_DB: f64 = 10.0 / std::f64::consts::LN_10;

/// Why a pipeline step failed: the request ([`PipelineError::Input`] and the lower layers' refusals
/// of what the user gave, see [`PipelineError::is_bad_input`]) or the computation.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The request cannot be honoured as asked (bad grid, empty sector, wrong phase count, …).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The trim failed.
    #[error(transparent)]
    Trim(#[from] TrimError),
    /// Placing the rotors, building their fields or evaluating phases failed.
    #[error(transparent)]
    Phasing(#[from] PhasingError),
    /// The optimiser refused its settings or its surrogate failed.
    #[error(transparent)]
    Optim(#[from] OptimError),
    /// A hook of the caller (recording trials) failed; the run stopped.
    #[error("recording trials: {0}")]
    Hook(String),
    /// The run stopped (`termination`) before any evaluation succeeded.
    #[error("no evaluation succeeded before the run stopped ({0:?})")]
    NoResult(Termination),
    /// The full simulation (of the confirm, or of the isolated rotors) failed.
    #[error(transparent)]
    Simulate(#[from] SimulateError),
    /// The full confirm failed (its simulation diverged, say) after the search finished: the
    /// search's report, without a confirmation, is kept here so that nothing is lost.
    #[error("full confirm: {cause}; the search's result is kept without a confirmation")]
    Confirm {
        /// The search's report.
        report: Box<OptimiseReport>,
        /// Why the confirm failed (in the message, not a source: a job stores the message alone).
        cause: Box<PipelineError>,
    },
    /// Fields handed in (from a cache) were computed on another grid.
    #[error("the fields do not match the {grid} grid")]
    FieldsMismatch {
        /// The grid's kind.
        grid: &'static str,
    },
}

impl PipelineError {
    /// The search's report a failed confirm kept ([`PipelineError::Confirm`]).
    pub fn kept_report(&self) -> Option<&OptimiseReport> {
        match self {
            PipelineError::Confirm { report, .. } => Some(report),
            _ => None,
        }
    }

    /// Whether the input is to blame (4xx, exit code 2) rather than the computation (500, exit
    /// code 1): a diverged simulation or a failed surrogate is never the user's fault.
    pub fn is_bad_input(&self) -> bool {
        match self {
            PipelineError::Input(_) | PipelineError::Phasing(_) => true,
            PipelineError::Trim(e) => !matches!(e, TrimError::Aero(_)),
            PipelineError::Optim(e) => !matches!(e, OptimError::Surrogate(_)),
            PipelineError::Simulate(e) => e.is_bad_input(),
            PipelineError::Hook(_)
            | PipelineError::NoResult(_)
            | PipelineError::Confirm { .. }
            | PipelineError::FieldsMismatch { .. } => false,
        }
    }
}
