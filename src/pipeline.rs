//! The steps from a validated case to evaluations and an optimisation, shared by the CLI and the
//! service so that both compute the same numbers by construction: trim and isolated-rotor
//! solutions, rotor fields on a grid, the metrics of phase vectors, the optimisation (resumable
//! from recorded trials) and its confirm step. Pure like the physics below it: no I/O, no clock.

use crate::acoustics::{HemisphereResolution, ObserverGrid, Sector};
use crate::aero::Bemt;
use crate::aero::vortex::{self, VortexError, VortexOptions};
use crate::case::vehicle::Case;
use crate::optim::{Driver, Event, Method, Objective, ObjectiveError, OptimError, StopRules, Termination, robust};
use crate::phasing::{
    self, AllPhasesObjective, Configuration, FieldCache, FieldOptions, PhaseEvaluator, PhasingError, RotorField,
    Scratch, SectorObjective, Weighting, metrics,
};
use crate::simulate::{self, SimulateError};
use crate::trim::{TrimError, TrimResult};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Version of the models behind a solution; part of every solution's content hash, so a change of
/// the physics never serves a stale cached solution.
pub const MODEL_VERSION: &str = concat!("rotorphase-", env!("CARGO_PKG_VERSION"), "/bemt-isolated/f1a-compact");

/// Output warping of the surrogates for a level in dB: 10/ln 10 models the power ratio.
const WARP_DB: f64 = 10.0 / std::f64::consts::LN_10;

#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The request cannot be honoured as asked (bad grid, empty sector, wrong phase count, …).
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Trim(#[from] TrimError),
    #[error(transparent)]
    Phasing(#[from] PhasingError),
    #[error(transparent)]
    Optim(#[from] OptimError),
    /// A hook of the caller (recording trials) failed; the run stopped.
    #[error("recording trials: {0}")]
    Hook(String),
    /// The run stopped (`termination`) before any evaluation succeeded.
    #[error("no evaluation succeeded before the run stopped ({0:?})")]
    NoResult(Termination),
    /// The full simulation of the confirm step failed.
    #[error("confirm: {0}")]
    Simulate(#[from] SimulateError),
}

impl PipelineError {
    /// Whether the input is to blame (4xx, exit code 2) rather than the computation.
    pub fn is_bad_input(&self) -> bool {
        match self {
            PipelineError::Invalid(_) | PipelineError::Phasing(_) => true,
            PipelineError::Trim(e) => !matches!(e, TrimError::Aero(_)),
            PipelineError::Optim(e) => !matches!(e, OptimError::Surrogate(_)),
            PipelineError::Simulate(e) => matches!(e, SimulateError::Vortex(VortexError::Options { .. })),
            PipelineError::Hook(_) | PipelineError::NoResult(_) => false,
        }
    }
}

/// An observer grid moving with the vehicle, by kind and resolution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GridSpec {
    /// The thesis ground plane, 450 m × 300 m, 150 m below; `spacing_m` 5 gives 91 × 61 points.
    Ground {
        /// Point spacing [m], 5 to 150 (default 5).
        #[serde(default = "default_spacing_m")]
        spacing_m: f64,
    },
    /// The 14.5 m hemisphere below the vehicle; `step_deg` 5 gives 19 rings × 72 meridians.
    Hemisphere {
        /// Ring and meridian spacing [deg], a divisor of 90 between 5 and 45 (default 5).
        #[serde(default = "default_step_deg")]
        step_deg: f64,
    },
}

fn default_spacing_m() -> f64 {
    5.0
}

fn default_step_deg() -> f64 {
    5.0
}

impl GridSpec {
    /// The thesis ground plane at 5 m, the default grid.
    pub const GROUND: GridSpec = GridSpec::Ground { spacing_m: 5.0 };

    /// `ground`, `ground:SPACING_M`, `hemisphere` or `hemisphere:STEP_DEG` (the command line's form).
    pub fn parse(text: &str) -> Result<GridSpec, PipelineError> {
        let (kind, value) = match text.split_once(':') {
            Some((k, v)) => (
                k,
                Some(
                    v.trim()
                        .parse::<f64>()
                        .map_err(|_| PipelineError::Invalid(format!("grid `{text}`: `{v}` is not a number")))?,
                ),
            ),
            None => (text, None),
        };
        match kind {
            "ground" => Ok(GridSpec::Ground { spacing_m: value.unwrap_or(5.0) }),
            "hemisphere" => Ok(GridSpec::Hemisphere { step_deg: value.unwrap_or(5.0) }),
            _ => Err(PipelineError::Invalid(format!(
                "grid `{text}`: expected ground[:SPACING_M] or hemisphere[:STEP_DEG]"
            ))),
        }
    }

    /// `ground` or `hemisphere`: a solution holds at most one grid of each kind.
    pub fn name(&self) -> &'static str {
        match self {
            GridSpec::Ground { .. } => "ground",
            GridSpec::Hemisphere { .. } => "hemisphere",
        }
    }

    /// The grid, or why the resolution is refused (the limits bound the cost of a field build).
    pub fn build(&self) -> Result<ObserverGrid, PipelineError> {
        match *self {
            GridSpec::Ground { spacing_m } => {
                if !(5.0..=150.0).contains(&spacing_m) {
                    return Err(PipelineError::Invalid(format!(
                        "ground grid: spacing_m {spacing_m} outside 5 to 150 m"
                    )));
                }
                ObserverGrid::ground(450.0, 300.0, 150.0, spacing_m).map_err(|e| PipelineError::Invalid(e.to_string()))
            }
            GridSpec::Hemisphere { step_deg } => {
                let rings = 90.0 / step_deg;
                if !(5.0..=45.0).contains(&step_deg) || (rings - rings.round()).abs() > 1e-9 {
                    return Err(PipelineError::Invalid(format!(
                        "hemisphere grid: step_deg {step_deg} is not a divisor of 90 between 5 and 45"
                    )));
                }
                let resolution = HemisphereResolution {
                    elevations: rings.round() as usize + 1,
                    azimuths: (360.0 / step_deg).round() as usize,
                };
                ObserverGrid::hemisphere(14.5, resolution).map_err(|e| PipelineError::Invalid(e.to_string()))
            }
        }
    }
}

/// `front`, `port`, `starboard`, or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M`.
pub fn parse_sector(spec: &str) -> Result<Sector, PipelineError> {
    if let Some(s) = Sector::named(spec) {
        return Ok(s);
    }
    let bad = || {
        PipelineError::Invalid(format!(
            "sector `{spec}`: expected front, port, starboard or custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M"
        ))
    };
    let parts: Vec<&str> = spec.strip_prefix("custom:").ok_or_else(bad)?.split(':').collect();
    let numbers: Vec<f64> =
        parts.iter().map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    match numbers[..] {
        [centre_deg, half_width_deg, radius_m]
            if centre_deg.is_finite()
                && half_width_deg > 0.0
                && half_width_deg <= 180.0
                && radius_m > 0.0
                && radius_m.is_finite() =>
        {
            Ok(Sector { centre_deg, half_width_deg, radius_m })
        }
        _ => Err(bad()),
    }
}

/// Trim (rigs: fixed pitch) and the isolated solution of every rotor, with the fast rotor model.
pub fn solve(case: &Case) -> Result<(Configuration, TrimResult), PipelineError> {
    Ok(Configuration::from_case(case, &Bemt { options: case.model })?)
}

/// The single-rotor solutions the fast model superposes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum FastRotorModel {
    /// Blade elements with Pitt–Peters inflow and the interference inflow model (`aero::bemt`):
    /// milliseconds per rotor.
    #[default]
    Bemt,
    /// Every rotor simulated alone with its own free wake (`aero::vortex` with the confirm's
    /// options) at the trim state's collective and interference inflow: the thesis' fast model
    /// (isolated-rotor UPM solutions superposed). Seconds to a minute per rotor; the full confirm
    /// then differs from it by the interaction of rotors and wakes alone.
    Vortex,
}

impl FastRotorModel {
    pub fn name(self) -> &'static str {
        match self {
            FastRotorModel::Bemt => "bemt",
            FastRotorModel::Vortex => "vortex",
        }
    }

    /// `bemt` or `vortex`.
    pub fn parse(text: &str) -> Option<FastRotorModel> {
        match text {
            "bemt" => Some(FastRotorModel::Bemt),
            "vortex" => Some(FastRotorModel::Vortex),
            _ => None,
        }
    }

    /// The options of the isolated free-wake rotors when the fast model simulates them with
    /// `options` (`Subject::fast_vortex`); `None` for blade elements.
    pub fn vortex_options(self, options: VortexOptions) -> Option<VortexOptions> {
        (self == FastRotorModel::Vortex).then_some(options)
    }

    /// The fast configuration on this model: `bemt` is `config` itself (from `solve`), `vortex`
    /// replaces its loads by those of every rotor simulated alone with `options` (the trim state
    /// stays the blade-element trim's).
    pub fn configuration(
        self,
        case: &Case,
        config: &Configuration,
        trim: &TrimResult,
        options: VortexOptions,
    ) -> Result<Configuration, PipelineError> {
        match self {
            FastRotorModel::Bemt => Ok(config.clone()),
            FastRotorModel::Vortex => Ok(simulate::isolated_configuration(case, config, trim, options)?),
        }
    }
}

/// A configuration's rotor fields on one grid and their evaluator.
#[derive(Debug, Clone)]
pub struct SolvedGrid {
    pub spec: GridSpec,
    pub grid: ObserverGrid,
    pub options: FieldOptions,
    pub fields: Vec<Arc<RotorField>>,
    pub evaluator: PhaseEvaluator,
}

impl SolvedGrid {
    /// Builds (or takes from `cache`) every rotor's field on the grid of `spec`;
    /// `progress(done, total)` after each rotor.
    pub fn build(
        config: &Configuration,
        spec: GridSpec,
        options: FieldOptions,
        cache: &FieldCache,
        progress: &dyn Fn(usize, usize),
    ) -> Result<SolvedGrid, PipelineError> {
        let grid = spec.build()?;
        let fields = config.fields(&grid, options, cache, progress)?;
        SolvedGrid::from_fields(spec, grid, options, fields)
    }

    /// From fields computed before (a cache on disk) on the grid of `spec`.
    pub fn from_fields(
        spec: GridSpec,
        grid: ObserverGrid,
        options: FieldOptions,
        fields: Vec<Arc<RotorField>>,
    ) -> Result<SolvedGrid, PipelineError> {
        if fields.iter().any(|f| f.observers != grid.len()) {
            return Err(PipelineError::Invalid(format!("fields do not match the {} grid", spec.name())));
        }
        let evaluator = PhaseEvaluator::new(&fields)?;
        Ok(SolvedGrid { spec, grid, options, fields, evaluator })
    }

    /// The observer indices of `sector`; an empty sector is refused.
    pub fn sector_indices(&self, sector_name: &str, sector: &Sector) -> Result<Vec<usize>, PipelineError> {
        let indices = sector.select(&self.grid);
        if indices.is_empty() {
            return Err(PipelineError::Invalid(format!(
                "sector {sector_name}: no observer of the {} grid lies in it",
                self.spec.name()
            )));
        }
        Ok(indices)
    }
}

/// What to compute for each phase vector beyond the sector mean.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EvaluationDetail {
    /// Max, min and mean OASPL over the whole grid, mean dB(A), sound power on closed grids.
    pub grid_metrics: bool,
    /// OASPL at every observer of the grid.
    pub map: bool,
    /// Observer indices at which to report the spectrum.
    pub spectra_at: Vec<usize>,
}

/// The metrics of one phase vector (field names are a contract).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct Metrics {
    /// Wrapped to [−180°/B, 180°/B).
    pub phases_deg: Vec<f64>,
    pub sector_mean_oaspl_db: f64,
    /// Grid-wide figures, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid: Option<GridMetrics>,
    /// OASPL at every observer of the grid [dB], when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oaspl_map_db: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub spectra: Vec<Spectrum>,
}

#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct GridMetrics {
    pub max_oaspl_db: f64,
    pub min_oaspl_db: f64,
    pub mean_oaspl_db: f64,
    pub mean_oaspl_a_db: f64,
    /// Closed grids only (the hemisphere) [W].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sound_power_w: Option<f64>,
}

/// The kept harmonics at one observer.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct Spectrum {
    pub observer: usize,
    pub position_m: [f64; 3],
    pub frequency_hz: Vec<f64>,
    /// 20·log10(|2P_n|/√2 / 20 µPa) per kept order [dB].
    pub spl_db: Vec<f64>,
}

/// The metrics of every phase vector [rad] on `solved`, in order, restricted evaluator given.
pub fn evaluate(
    solved: &SolvedGrid,
    config: &Configuration,
    in_sector: &PhaseEvaluator,
    phases_rad: &[Vec<f64>],
    detail: &EvaluationDetail,
) -> Result<Vec<Metrics>, PipelineError> {
    let evaluator = &solved.evaluator;
    if let Some(&bad) = detail.spectra_at.iter().find(|&&i| i >= solved.grid.len()) {
        return Err(PipelineError::Invalid(format!(
            "spectra_at: observer {bad} does not exist ({} observers)",
            solved.grid.len()
        )));
    }
    let mut scratch = Scratch::default();
    phases_rad
        .iter()
        .map(|phases| {
            let sector_mean = in_sector.mean_level_db(phases, &mut scratch)?;
            let (grid, map) = if detail.grid_metrics || detail.map {
                let mean_square = evaluator.mean_square(phases, Weighting::Flat)?;
                let levels: Vec<f64> = mean_square.iter().map(|&m| phasing::level_db(m)).collect();
                let grid = if detail.grid_metrics {
                    let all = metrics::LevelSummary::of(&levels).expect("grids are not empty");
                    let levels_a = evaluator.levels_db(phases, Weighting::A)?;
                    Some(GridMetrics {
                        max_oaspl_db: all.max_db,
                        min_oaspl_db: all.min_db,
                        mean_oaspl_db: all.mean_db,
                        mean_oaspl_a_db: levels_a.iter().sum::<f64>() / levels_a.len() as f64,
                        sound_power_w: metrics::sound_power_w(&solved.grid, &mean_square, config.medium),
                    })
                } else {
                    None
                };
                (grid, detail.map.then_some(levels))
            } else {
                (None, None)
            };
            let spectra = detail
                .spectra_at
                .iter()
                .map(|&i| {
                    let p = solved.grid.points_m[i];
                    Ok(Spectrum {
                        observer: i,
                        position_m: [p.x, p.y, p.z],
                        frequency_hz: evaluator
                            .orders()
                            .iter()
                            .map(|&n| n as f64 * evaluator.fundamental_hz())
                            .collect(),
                        spl_db: evaluator
                            .spectrum(i, phases)?
                            .iter()
                            .map(|h| phasing::level_db(2.0 * h.norm_sqr()))
                            .collect(),
                    })
                })
                .collect::<Result<_, PipelineError>>()?;
            Ok(Metrics {
                phases_deg: phasing::wrapped_deg(phases, evaluator.blades()),
                sector_mean_oaspl_db: sector_mean,
                grid,
                oaspl_map_db: map,
                spectra,
            })
        })
        .collect()
}

/// How to optimise: method, budget, seed and the optional robustness and confirm steps.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimiseSettings {
    pub method: Method,
    /// Most objective evaluations; `None`: gp/rbf 15·(N−1), random/de 1000·(N−1), exhaustive the
    /// grid, multistart 100 000.
    pub budget: Option<usize>,
    pub seed: u64,
    /// Points proposed per surrogate or random iteration (≥ 1).
    pub batch: usize,
    /// Standard deviation of each rotor's phase-controller error [deg]: adds the robustness block.
    pub phase_error_deg: Option<f64>,
    /// Monte Carlo samples of the robustness block.
    pub samples: usize,
    /// Re-evaluate the best phases with another model after the search (`None`: no confirm step).
    pub confirm: Option<ConfirmSettings>,
}

impl OptimiseSettings {
    /// The budget used for `d` variables.
    pub fn budget_for(&self, d: usize) -> usize {
        self.budget.unwrap_or(match self.method {
            Method::Gp | Method::GpScalar | Method::Rbf => 15 * d,
            Method::Random | Method::De => 1000 * d,
            Method::Exhaustive => 90usize.saturating_pow(d as u32),
            Method::Multistart => 100_000,
        })
    }

    fn check(&self) -> Result<(), PipelineError> {
        if let Some(s) = self.phase_error_deg.filter(|s| !(s.is_finite() && *s >= 0.0)) {
            return Err(PipelineError::Invalid(format!("phase_error_deg {s}: expected a finite value ≥ 0")));
        }
        if self.phase_error_deg.is_some() && self.samples == 0 {
            return Err(PipelineError::Invalid("samples: at least 1 for the robustness block".into()));
        }
        Ok(())
    }

    /// Every check of the settings that needs only the configuration (the service runs it before
    /// it accepts a job, so a bad option is refused at once, not after the search).
    pub fn validate(&self, config: &Configuration) -> Result<(), PipelineError> {
        self.check()?;
        match &self.confirm {
            Some(c) => c.validate(config.blades()),
            None => Ok(()),
        }
    }
}

/// The model of the confirm step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ConfirmModel {
    /// The full simulation (`aero::vortex`: all rotors and wakes interacting) at the best phases,
    /// its loads through the same fields and grid as the fast model.
    Full,
    /// The direct time-domain FW-H of the same isolated-rotor loads: checks the superposition of
    /// cached fields only, in seconds.
    Direct,
}

impl ConfirmModel {
    pub fn name(self) -> &'static str {
        match self {
            ConfirmModel::Full => "full",
            ConfirmModel::Direct => "direct",
        }
    }

    /// `full` or `direct`.
    pub fn parse(text: &str) -> Option<ConfirmModel> {
        match text {
            "full" => Some(ConfirmModel::Full),
            "direct" => Some(ConfirmModel::Direct),
            _ => None,
        }
    }
}

/// The confirm model and the user-facing options of the full simulation (the other vortex options
/// keep their defaults). Defaults: the full model with `VortexOptions::default()`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConfirmSettings {
    pub model: ConfirmModel,
    /// Revolution budget of the simulation; it stops earlier once the thrust is periodic [-].
    pub revolutions: usize,
    /// Rotor turn per time step; 360/step a whole multiple of the blade count [deg].
    pub step_deg: f64,
    /// Lifting-line elements per blade [-].
    pub sections: usize,
}

impl Default for ConfirmSettings {
    fn default() -> Self {
        let v = VortexOptions::default();
        ConfirmSettings {
            model: ConfirmModel::Full,
            revolutions: v.max_revolutions,
            step_deg: v.step_deg,
            sections: v.sections,
        }
    }
}

impl ConfirmSettings {
    /// The options of the full simulation.
    pub fn vortex_options(&self) -> VortexOptions {
        VortexOptions {
            sections: self.sections,
            step_deg: self.step_deg,
            max_revolutions: self.revolutions,
            ..VortexOptions::default()
        }
    }

    /// The vortex options' own limits, checked for the direct model too: an option given with the
    /// wrong model is still a mistake worth refusing.
    pub fn validate(&self, blades: usize) -> Result<(), PipelineError> {
        self.vortex_options().validate(blades).map_err(|e| PipelineError::Invalid(format!("confirm: {e}")))
    }
}

/// One recorded objective evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// 1-based position in the history.
    pub evaluation: usize,
    /// 1-based ask-tell round that proposed it.
    pub iteration: usize,
    /// The relative phases ΔΨ_2..ΔΨ_N [rad], as the optimiser proposed them.
    pub point: Vec<f64>,
    /// Sector mean OASPL [dB], or why the evaluation failed.
    pub value: Result<f64, String>,
}

/// What the caller hears and controls during a run.
pub struct Hooks<'a> {
    /// Trials recorded by an earlier, interrupted run of the same request: the optimiser is
    /// replayed through them (same seed, same proposals) and they are not evaluated again.
    pub replay: &'a [Trial],
    /// Raised by another thread to stop after the current batch.
    pub cancel: Option<&'a AtomicBool>,
    /// New trials, before the optimiser hears their values; an error stops the run.
    pub on_trials: &'a mut dyn FnMut(&[Trial]) -> Result<(), String>,
    /// After every iteration.
    pub on_progress: &'a mut dyn FnMut(&Event),
    /// After every revolution of the full confirm; `cancel` stops it between revolutions.
    pub on_confirm: &'a mut dyn FnMut(&ConfirmProgress),
}

/// Where the full confirm is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct ConfirmProgress {
    /// Revolutions simulated [-].
    pub revolution: usize,
    /// The revolution budget [-].
    pub revolutions: usize,
    /// Relative change of the revolution-mean thrust over the last revolution (NaN, serialised
    /// null, until the wake has reached its full length) [-].
    #[schema(value_type = Option<f64>)]
    pub change: f64,
}

/// What the full confirm simulates: the case and its trim state, besides the fast configuration
/// built from them (`solve`).
#[derive(Debug, Clone, Copy)]
pub struct Subject<'a> {
    /// The name in the report.
    pub name: &'a str,
    pub case: &'a Case,
    pub trim: &'a TrimResult,
    pub config: &'a Configuration,
    /// `Some(options)` when `config`'s loads are the isolated free-wake rotors simulated with
    /// these options (`FastRotorModel::Vortex`); a full confirm with the same options then does
    /// not simulate them again. `None`: blade elements.
    pub fast_vortex: Option<VortexOptions>,
}

impl Subject<'_> {
    pub fn rotor_model(&self) -> FastRotorModel {
        if self.fast_vortex.is_some() { FastRotorModel::Vortex } else { FastRotorModel::Bemt }
    }
}

/// The optimisation result (field names are a contract of `rotorphase optimise --json` and of the
/// service's job result).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct OptimiseReport {
    pub case: String,
    pub grid: String,
    pub sector: String,
    pub sector_observers: usize,
    #[schema(value_type = String)]
    pub method: Method,
    /// The single-rotor solutions the fast model (the optimiser's objective) superposes.
    pub rotor_model: FastRotorModel,
    pub seed: u64,
    pub budget: usize,
    /// One per rotor, rotor 1 = 0, wrapped to [−180°/B, 180°/B).
    pub best_phases_deg: Vec<f64>,
    pub sector_mean_oaspl_db: f64,
    /// Unsynchronised: per observer the incoherent sum of the rotors' mean squares.
    pub baseline_sector_mean_oaspl_db: f64,
    /// Baseline minus optimum [dB].
    pub reduction_db: f64,
    pub evaluations: usize,
    #[schema(value_type = String)]
    pub termination: Termination,
    pub history: Vec<HistoryEntry>,
    /// Non-fatal findings of the optimiser and of a resumed run.
    pub warnings: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robustness: Option<Robustness>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub confirmation: Option<Confirmation>,
}

impl OptimiseReport {
    /// Whether a stop cut the full confirm short (the search itself finished).
    pub fn confirmation_stopped(&self) -> bool {
        self.confirmation.as_ref().is_some_and(Confirmation::stopped)
    }
}

#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct HistoryEntry {
    pub evaluation: usize,
    pub phases_deg: Vec<f64>,
    /// null when the evaluation failed.
    pub value_db: Option<f64>,
}

/// Sector mean OASPL under controller error, seeded Monte Carlo (seed = the run's seed).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct Robustness {
    pub phase_error_deg: f64,
    pub samples: usize,
    /// Every rotor's phase off by an independent N(0, σ²) error from the optimum.
    pub optimum_mean_db: f64,
    pub optimum_p90_db: f64,
    /// Every rotor's phase independent and uniform: the unsynchronised controller. Its mean of dB
    /// values lies below `baseline_sector_mean_oaspl_db`, the dB of the mean squares (Jensen).
    pub baseline_mean_db: f64,
    pub baseline_p90_db: f64,
}

/// The best phases re-evaluated by another model, beside the fast value.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct Confirmation {
    pub model: ConfirmModel,
    /// What the model is, in words.
    pub model_description: String,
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
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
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
    /// Least, greatest and mean of the difference map over the sector's observers [dB].
    pub sector_difference_min_db: f64,
    pub sector_difference_max_db: f64,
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

/// The direct time-domain FW-H of the assembled configuration, all rotors phased together, at the
/// sector's observers: the same isolated-rotor loads, so it checks only the field superposition.
pub fn confirm_direct(
    config: &Configuration,
    solved: &SolvedGrid,
    indices: &[usize],
    phases_rad: &[f64],
    fast_db: f64,
) -> Result<Confirmation, PipelineError> {
    let points = indices.iter().map(|&i| solved.grid.points_m[i]).collect();
    let sector_grid = ObserverGrid::custom(&format!("{}_sector", solved.grid.name), points)
        .map_err(|e| PipelineError::Invalid(e.to_string()))?;
    let mean_square = config.direct_mean_square(&sector_grid, phases_rad, solved.options)?;
    let confirmed = mean_square.iter().map(|&m| phasing::level_db(m)).sum::<f64>() / mean_square.len() as f64;
    Ok(Confirmation {
        model: ConfirmModel::Direct,
        model_description: "direct time-domain FW-H (F1A) of the assembled, phased configuration; isolated-rotor loads"
            .into(),
        sector_observers: indices.len(),
        fast_sector_mean_oaspl_db: fast_db,
        confirmed_sector_mean_oaspl_db: confirmed,
        difference_db: confirmed - fast_db,
        full: None,
    })
}

/// The full simulation of `subject` at `phases_rad` (all rotors, rotor 1 = 0; a rig in hover at
/// its fixed pitch, as `simulate::simulation` sets it up), its loads on the same grid with the same
/// field options as `solved`, compared with the fast model there (the fields of `solved`; `fast_db`
/// the optimiser's value over the sector `indices`). `hooks.cancel` stops the simulation between
/// revolutions; `hooks.on_confirm` hears every revolution. `settings` are validated by `optimise`.
fn confirm_full(
    subject: &Subject,
    solved: &SolvedGrid,
    indices: &[usize],
    phases_rad: &[f64],
    fast_db: f64,
    settings: &ConfirmSettings,
    hooks: &mut Hooks,
) -> Result<Confirmation, PipelineError> {
    let options = settings.vortex_options();
    let mut sim = simulate::simulation(subject.case, subject.trim, phases_rad, options)?;
    let cancel = hooks.cancel;
    let on_confirm = &mut *hooks.on_confirm;
    let outcome = sim
        .run_until(&mut |revolution, change| {
            on_confirm(&ConfirmProgress { revolution, revolutions: options.max_revolutions, change });
            !cancel.is_some_and(|c| c.load(Ordering::Relaxed))
        })
        .map_err(SimulateError::from)?;
    let full = simulate::full_configuration(subject.config, &outcome)?;
    let fast_map = solved.evaluator.levels_db(phases_rad, Weighting::Flat)?;
    let full_levels = simulate::levels(&full, &solved.grid, indices, phases_rad, solved.options)?;
    let (full_map, full_db) = (&full_levels.map_db, full_levels.sector_mean_db);
    let difference: Vec<f64> = full_map.iter().zip(&fast_map).map(|(a, b)| a - b).collect();
    let in_sector: Vec<f64> = indices.iter().map(|&i| difference[i]).collect();
    let stopped = matches!(outcome.termination, vortex::Termination::Stopped { .. });
    let isolated = if stopped {
        None
    } else if subject.fast_vortex == Some(options) {
        Some(fast_db)
    } else {
        let isolated = simulate::isolated_configuration(subject.case, subject.config, subject.trim, options)?;
        Some(simulate::levels(&isolated, &solved.grid, indices, phases_rad, solved.options)?.sector_mean_db)
    };
    let (reason, revolutions, change) = match outcome.termination {
        vortex::Termination::Periodic { revolutions, change } => ("periodic", revolutions, change),
        vortex::Termination::Budget { revolutions, change } => ("budget", revolutions, change),
        vortex::Termination::Stopped { revolutions, change } => ("stopped", revolutions, change),
    };
    Ok(Confirmation {
        model: ConfirmModel::Full,
        model_description: "full simulation (free-wake vortex lattice, all rotors and wakes interacting) at the best \
                            phases; its loads through the fast model's fields"
            .into(),
        sector_observers: in_sector.len(),
        fast_sector_mean_oaspl_db: fast_db,
        confirmed_sector_mean_oaspl_db: full_db,
        difference_db: full_db - fast_db,
        full: Some(FullConfirmation {
            sections: options.sections,
            step_deg: options.step_deg,
            max_revolutions: options.max_revolutions,
            termination: reason.into(),
            revolutions,
            last_change: change.is_finite().then_some(change),
            warnings: outcome.warnings.iter().map(ToString::to_string).collect(),
            sector_difference_min_db: in_sector.iter().copied().fold(f64::INFINITY, f64::min),
            sector_difference_max_db: in_sector.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            sector_difference_mean_db: in_sector.iter().sum::<f64>() / in_sector.len() as f64,
            difference_map_db: difference,
            isolated_sector_mean_oaspl_db: isolated,
            interaction_db: isolated.map(|i| full_db - i),
            baseline_sector_mean_oaspl_db: full_levels.sector_baseline_db,
            reduction_db: full_levels.sector_baseline_db - full_db,
        }),
    })
}

/// The sector objective with a record of every evaluation and a replay of an earlier run.
struct Recording<'a, 'h> {
    inner: SectorObjective<'a>,
    replay: &'h [Trial],
    cancel: Option<&'h AtomicBool>,
    /// Raised to stop the driver: by `cancel`, or when recording failed.
    stop: &'h AtomicBool,
    state: RefCell<RecordingState<'h>>,
}

struct RecordingState<'h> {
    /// Evaluations so far (replayed and new).
    done: usize,
    /// Ask-tell rounds so far.
    iteration: usize,
    /// Still following the recorded trials.
    replaying: bool,
    on_trials: &'h mut dyn FnMut(&[Trial]) -> Result<(), String>,
    failure: Option<String>,
    warnings: Vec<String>,
}

/// A value with its components (empty when not asked for), or why the point failed.
type Evaluated = Result<(f64, Vec<f64>), ObjectiveError>;

impl Recording<'_, '_> {
    /// Values (and, with `components`, the components) of a batch: recorded trials replayed while
    /// the optimiser follows them, fresh points evaluated once and reported before they are
    /// returned. Replayed points' components, which are not recorded, come from the objective.
    fn record(&self, points: &[Vec<f64>], components: bool) -> Vec<Evaluated> {
        let mut state = self.state.borrow_mut();
        state.iteration += 1;
        let start = state.done;
        let mut values: Vec<Option<Evaluated>> = vec![None; points.len()];
        if state.replaying {
            for (i, p) in points.iter().enumerate() {
                match self.replay.get(start + i) {
                    Some(t) if t.point == *p => {
                        values[i] = Some(t.value.clone().map(|v| (v, Vec::new())).map_err(ObjectiveError))
                    }
                    Some(_) => {
                        state.replaying = false;
                        state.warnings.push(format!(
                            "resume: the optimiser proposed another point than recorded trial {}; evaluated afresh from there",
                            start + i + 1
                        ));
                        break;
                    }
                    None => {
                        state.replaying = false;
                        break;
                    }
                }
            }
        }
        let (replayed, fresh): (Vec<usize>, Vec<usize>) = (0..points.len()).partition(|&i| values[i].is_some());
        if components && !replayed.is_empty() {
            let batch: Vec<Vec<f64>> = replayed.iter().map(|&i| points[i].clone()).collect();
            for (&i, c) in replayed.iter().zip(self.inner.evaluate_batch_components(&batch)) {
                if let (Some(Ok((_, slot))), Ok((_, c))) = (values[i].as_mut(), c) {
                    *slot = c;
                }
            }
        }
        if !fresh.is_empty() {
            let batch: Vec<Vec<f64>> = fresh.iter().map(|&i| points[i].clone()).collect();
            let computed: Vec<Evaluated> = if components {
                self.inner.evaluate_batch_components(&batch)
            } else {
                self.inner.evaluate_batch(&batch).into_iter().map(|r| r.map(|v| (v, Vec::new()))).collect()
            };
            let trials: Vec<Trial> = fresh
                .iter()
                .zip(&computed)
                .map(|(&i, v)| Trial {
                    evaluation: start + i + 1,
                    iteration: state.iteration,
                    point: points[i].clone(),
                    value: v.as_ref().map(|(v, _)| *v).map_err(|e| e.0.clone()),
                })
                .collect();
            if let Err(e) = (state.on_trials)(&trials) {
                state.failure.get_or_insert(e);
                self.stop.store(true, Ordering::Relaxed);
            }
            for (&i, v) in fresh.iter().zip(computed) {
                values[i] = Some(v);
            }
        }
        state.done += points.len();
        // a cancel raised before the resume takes effect once the recorded trials are replayed
        let replayed = !state.replaying || state.done >= self.replay.len();
        if replayed && self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            self.stop.store(true, Ordering::Relaxed);
        }
        values.into_iter().map(|v| v.expect("every point has a value")).collect()
    }
}

impl Objective for Recording<'_, '_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
        self.evaluate_batch(&[x.to_vec()]).pop().expect("one point, one value")
    }

    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Result<f64, ObjectiveError>> {
        self.record(points, false).into_iter().map(|r| r.map(|(v, _)| v)).collect()
    }

    fn has_components(&self) -> bool {
        self.inner.has_components()
    }

    fn evaluate_batch_components(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.record(points, true)
    }
}

/// Minimises the mean OASPL over `sector` on `solved`; trials are reported through `hooks` before
/// the optimiser hears them, and a replay of recorded trials resumes an interrupted run exactly.
///
/// The confirm step (`settings.confirm`) follows a search that was not cancelled. A cancel during
/// the full confirm stops the simulation between revolutions: the report keeps the search's result
/// and a confirmation whose `full.termination` is `stopped`. A full simulation that fails (e.g.
/// diverges) leaves the report without a confirmation, with a warning.
pub fn optimise(
    subject: &Subject,
    solved: &SolvedGrid,
    sector_name: &str,
    settings: &OptimiseSettings,
    hooks: &mut Hooks,
) -> Result<OptimiseReport, PipelineError> {
    let (case_name, config) = (subject.name, subject.config);
    settings.validate(config)?;
    if config.rotors() < 2 {
        return Err(PipelineError::Invalid(format!("{case_name}: one rotor, no relative phase to optimise")));
    }
    let sector = parse_sector(sector_name)?;
    let indices = solved.sector_indices(sector_name, &sector)?;
    let in_sector = solved.evaluator.restrict(&indices);
    let objective = SectorObjective { evaluator: &in_sector };
    let space = objective.space()?;
    let budget = settings.budget_for(space.dim());
    let mut optimizer = settings.method.optimizer(&space, settings.seed, settings.batch, Some(WARP_DB))?;
    let stop = AtomicBool::new(hooks.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) && hooks.replay.is_empty());
    let recording = Recording {
        inner: objective,
        replay: hooks.replay,
        cancel: hooks.cancel,
        stop: &stop,
        state: RefCell::new(RecordingState {
            done: 0,
            iteration: 0,
            replaying: !hooks.replay.is_empty(),
            on_trials: &mut *hooks.on_trials,
            failure: None,
            warnings: Vec::new(),
        }),
    };
    let mut driver = Driver::new(space, StopRules::budget(budget));
    driver.cancel = Some(&stop);
    let outcome = driver.run(&recording, optimizer.as_mut(), &mut *hooks.on_progress)?;
    // the state's borrow of `hooks.on_trials` ends here: the confirm below takes `hooks` again
    let RecordingState { failure, warnings: resume_warnings, .. } = recording.state.into_inner();
    if let Some(e) = failure {
        return Err(PipelineError::Hook(e));
    }
    let blades = config.blades();
    let wrap = |phases: &[f64]| phasing::wrapped_deg(phases, blades);
    let baseline = in_sector.baseline_mean_level_db();
    let (best_full, value) = match (&outcome.best_point, outcome.best_value) {
        (Some(p), Some(v)) => (SectorObjective::phases(p), v),
        _ => return Err(PipelineError::NoResult(outcome.termination)),
    };
    let robustness = match settings.phase_error_deg {
        None => None,
        Some(sigma_deg) => {
            let all = AllPhasesObjective { evaluator: &in_sector };
            let all_space = all.space()?;
            let at_optimum = robust::perturbed(
                &all,
                &all_space,
                &best_full,
                sigma_deg.to_radians(),
                settings.samples,
                settings.seed,
            )?;
            let unsynchronised = robust::uniform(&all, &all_space, settings.samples, settings.seed)?;
            Some(Robustness {
                phase_error_deg: sigma_deg,
                samples: settings.samples,
                optimum_mean_db: at_optimum.mean,
                optimum_p90_db: at_optimum.p90,
                baseline_mean_db: unsynchronised.mean,
                baseline_p90_db: unsynchronised.p90,
            })
        }
    };
    let mut warnings = outcome.warnings.clone();
    warnings.extend(resume_warnings);
    let confirmation = match settings.confirm {
        _ if outcome.termination == Termination::Cancelled => None,
        None => None,
        Some(c) if c.model == ConfirmModel::Direct => {
            Some(confirm_direct(config, solved, &indices, &best_full, value)?)
        }
        // minutes of search must not be lost to a simulation that diverged: the report stands
        // without a confirmation and says why
        Some(c) => match confirm_full(subject, solved, &indices, &best_full, value, &c, hooks) {
            Ok(c) => Some(c),
            Err(e) if e.is_bad_input() => return Err(e),
            Err(e) => {
                warnings.push(format!("{e}; the search's result stands without a confirmation"));
                None
            }
        },
    };
    Ok(OptimiseReport {
        case: case_name.to_string(),
        grid: solved.spec.name().to_string(),
        sector: sector_name.to_string(),
        sector_observers: indices.len(),
        method: settings.method,
        rotor_model: subject.rotor_model(),
        seed: settings.seed,
        budget,
        best_phases_deg: wrap(&best_full),
        sector_mean_oaspl_db: value,
        baseline_sector_mean_oaspl_db: baseline,
        reduction_db: baseline - value,
        evaluations: outcome.history.len(),
        termination: outcome.termination,
        history: outcome
            .history
            .iter()
            .map(|r| HistoryEntry {
                evaluation: r.evaluation,
                phases_deg: wrap(&SectorObjective::phases(&r.point)),
                value_db: r.value.as_ref().ok().copied(),
            })
            .collect(),
        warnings,
        robustness,
        confirmation,
    })
}
