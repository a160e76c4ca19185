//! The optimisation result document of `rotorphase optimise --json` and of a job's result.

use super::*;
use crate::optim::{Method, Termination};
use serde::{Deserialize, Serialize};

/// The optimisation result (field names are a contract of `rotorphase optimise --json` and of the
/// service's job result).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct OptimiseReport {
    /// The case's name.
    pub case: String,
    /// The objective's grid, `ground` or `hemisphere`.
    pub grid: String,
    /// The sector as the request named it.
    pub sector: String,
    /// Observers of the grid in the sector, over which the objective averages [-].
    pub sector_observers: usize,
    /// The optimiser, as the request spells it (`gp`, `gp_scalar`, …).
    #[schema(value_type = String)]
    pub method: Method,
    /// The single-rotor solutions the fast model (the optimiser's objective) superposes.
    pub rotor_model: FastRotorModel,
    /// Seed of every random choice: the optimiser's proposals and the robustness samples [-].
    pub seed: u64,
    /// Most objective evaluations, resolved (the method's default when the request named none) [-].
    pub budget: usize,
    /// One per rotor, rotor 1 = 0, wrapped to [−180°/B, 180°/B).
    pub best_phases_deg: Vec<f64>,
    /// What the search minimised (`mean`, `mean-a`, `bpf`, `max`).
    pub objective: crate::phasing::SectorMetric,
    /// The objective at the best phases, nominal (no phase error) [dB, dB(A) for `mean-a`].
    pub objective_db: f64,
    /// The objective of the unsynchronised rotors (incoherent sums) [dB, dB(A) for `mean-a`].
    pub baseline_objective_db: f64,
    /// Mean OASPL over the sector's observers at the best phases (the optimiser's value with the
    /// `mean` objective and no robust search) [dB].
    pub sector_mean_oaspl_db: f64,
    /// Unsynchronised: per observer the incoherent sum of the rotors' mean squares.
    pub baseline_sector_mean_oaspl_db: f64,
    /// Baseline minus optimum [dB].
    pub reduction_db: f64,
    /// Objective evaluations in the history, failed and replayed ones included [-].
    pub evaluations: usize,
    /// Why the search stopped: `budget` (spent), `cancelled` or `exhausted` (the optimiser had
    /// nothing left to propose, as when an exhaustive grid is complete).
    #[schema(value_type = String)]
    pub termination: Termination,
    /// Every objective evaluation, in order.
    pub history: Vec<HistoryEntry>,
    /// Non-fatal findings of the optimiser and of a resumed run.
    pub warnings: Vec<String>,
    /// The sector mean under phase-controller error; present when the request gave
    /// `phase_error_deg`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robustness: Option<Robustness>,
    /// The robust search: present when the request gave `robust_sigma_deg`. The history's values
    /// are then the robust objective; `sector_mean_oaspl_db` stays the nominal level at the best
    /// phases.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robust: Option<RobustReport>,
    /// The best phases re-evaluated by the confirm model; absent without a confirm step, after a
    /// cancelled search and in the report a failed full confirm kept.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub confirmation: Option<Confirmation>,
    /// The full model in the loop after the confirm: every round, the returned phases and the
    /// full model's value there; present when the request asked for `refine`. When present, its
    /// `phases_deg` are the design the run returns and `best_phases_deg` the fast optimum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refinement: Option<Refinement>,
    /// Each constraint at the best phases, every observer it reads evaluated directly; present
    /// when the request gave `constraints`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<ConstraintReport>,
    /// Whether the best phases satisfy every constraint; present with `constraints`. When false
    /// no evaluated point was feasible and `best_phases_deg` violates the limits least.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feasible: Option<bool>,
    /// The non-dominated evaluated points of the trade-off with the `pareto` sector, the first
    /// objective rising; present when the request gave `pareto`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pareto: Option<Vec<ParetoPoint>>,
    /// The trade-off's second sector, reference point and hypervolume; present with `pareto`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pareto_summary: Option<ParetoReport>,
}

impl OptimiseReport {
    /// Whether a stop cut the full confirm or a refinement round short (the search itself
    /// finished).
    pub fn confirmation_stopped(&self) -> bool {
        self.confirmation.as_ref().is_some_and(Confirmation::stopped)
            || self.refinement.as_ref().is_some_and(|r| r.stop == "stopped")
    }
}

/// One objective evaluation of the search.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct HistoryEntry {
    /// 1-based position in the history [-].
    pub evaluation: usize,
    /// The phases evaluated, one per rotor, rotor 1 = 0, wrapped to [−180°/B, 180°/B) [deg].
    pub phases_deg: Vec<f64>,
    /// null when the evaluation failed.
    pub value_db: Option<f64>,
    /// Whether every constraint held; present with constraints and a successful evaluation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feasible: Option<bool>,
    /// The trade-off's second objective; present with `pareto` and a successful evaluation [dB].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto_db: Option<f64>,
}

/// Sector mean OASPL under controller error, seeded Monte Carlo (seed = the run's seed).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct Robustness {
    /// Standard deviation σ of each rotor's phase-controller error, as requested [deg].
    pub phase_error_deg: f64,
    /// Monte Carlo samples of each of the two spreads [-].
    pub samples: usize,
    /// Every rotor's phase off by an independent N(0, σ²) error from the optimum.
    pub optimum_mean_db: f64,
    /// 90th percentile of the sector mean over the same perturbed samples [dB].
    pub optimum_p90_db: f64,
    /// Every rotor's phase independent and uniform: the unsynchronised controller. Its mean of dB
    /// values lies below `baseline_sector_mean_oaspl_db`, the dB of the mean squares (Jensen).
    pub baseline_mean_db: f64,
    /// 90th percentile of the sector mean over the same uniform samples [dB].
    pub baseline_p90_db: f64,
}

/// The best phases re-evaluated by another model, beside the fast value.
#[derive(Debug, Clone, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Confirmation {
    /// The confirming model, `full` or `direct`.
    pub model: ConfirmModel,
    /// What the model is, in words.
    pub model_description: String,
    /// Observers in the sector, over which both means are taken [-].
    pub sector_observers: usize,
    /// Phase superposition of the cached fields (f32 harmonics), the optimiser's objective [dB].
    pub fast_sector_mean_oaspl_db: f64,
    /// The confirming model [dB].
    pub confirmed_sector_mean_oaspl_db: f64,
    /// Confirmed minus fast [dB].
    pub difference_db: f64,
    /// The full model's simulation and difference map; absent for `direct`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub full: Option<FullConfirmation>,
}

/// The full simulation behind a confirmation.
#[derive(Debug, Clone, Serialize, Deserialize, utoipa::ToSchema)]
pub struct FullConfirmation {
    /// Lifting-line elements per blade [-].
    pub sections: usize,
    /// Rotor turn per time step [deg].
    pub step_deg: f64,
    /// The revolution budget [-].
    pub max_revolutions: usize,
    /// `periodic` (converged), `budget` (the revolutions were spent first) or `stopped` (a cancel
    /// stopped it between revolutions: the loads are those of the last revolutions simulated).
    pub termination: String,
    /// Revolutions simulated [-].
    pub revolutions: usize,
    /// Last relative change of the revolution-mean thrust (null until the wake was full) [-].
    pub last_change: Option<f64>,
    /// Non-fatal findings of the simulation.
    pub warnings: Vec<String>,
    /// Per observer of the grid (the optimisation's grid, in its order): full minus fast OASPL at
    /// the best phases [dB].
    pub difference_map_db: Vec<f64>,
    /// Least of the difference map over the sector's observers [dB].
    pub sector_difference_min_db: f64,
    /// Greatest of the difference map over the sector's observers [dB].
    pub sector_difference_max_db: f64,
    /// Mean of the difference map over the sector's observers [dB].
    pub sector_difference_mean_db: f64,
    /// Sector mean OASPL of every rotor simulated alone (its own free wake, the trim state's
    /// collective and interference inflow) and superposed at the best phases, null when a cancel
    /// stopped the confirm [dB]. Full minus this is the interaction of rotors and wakes alone, the
    /// comparison the thesis made; full minus fast adds the rotor model. With the `vortex` rotor
    /// model the fast model is this superposition, and this is its value.
    pub isolated_sector_mean_oaspl_db: Option<f64>,
    /// Full minus isolated sector mean: the interaction alone [dB].
    pub interaction_db: Option<f64>,
    /// The full model's unsynchronised sector mean: per observer the incoherent sum of the
    /// simulated rotors' mean squares (the thesis' estimate of the unsynchronised vehicle from the
    /// same simulation) [dB].
    pub baseline_sector_mean_oaspl_db: f64,
    /// Its baseline minus its value at the best phases: the reduction the full model confirms [dB].
    pub reduction_db: f64,
}

impl Confirmation {
    /// Whether a cancel stopped the full simulation before periodicity or its budget.
    pub fn stopped(&self) -> bool {
        self.full.as_ref().is_some_and(|f| f.termination == "stopped")
    }
}

/// What the robust search minimised and reached.
#[derive(Debug, Clone, Copy, Serialize, utoipa::ToSchema)]
pub struct RobustReport {
    /// Standard deviation of each rotor's phase-controller error the search assumed [deg].
    pub sigma_deg: f64,
    /// Error draws averaged per evaluation, common to every point [-].
    pub samples: usize,
    /// The robust objective at the returned phases: the objective averaged over the draws, an
    /// estimate of the expected level (the robustness block's independent Monte Carlo is the
    /// unbiased check) [dB].
    pub expected_db: f64,
    /// The robust objective at the search's best point, before the polish [dB].
    pub searched_db: f64,
    /// Evaluations of the closing polish (Nelder–Mead from the search's best point, not in the
    /// history; 0 after a cancelled search) [-].
    pub polish_evaluations: usize,
}
