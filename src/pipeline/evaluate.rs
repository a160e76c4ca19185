//! The metrics of phase vectors on a solved grid: sector mean, grid-wide figures, maps, spectra.

use super::*;
use crate::phasing::{self, Configuration, PhaseEvaluator, Scratch, Weighting, metrics};
use serde::Serialize;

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
    /// Mean OASPL over the sector's observers at these phases, the optimiser's objective [dB].
    pub sector_mean_oaspl_db: f64,
    /// Grid-wide figures, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid: Option<GridMetrics>,
    /// OASPL at every observer of the grid [dB], when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oaspl_map_db: Option<Vec<f64>>,
    /// The spectrum at each observer asked for, in request order; omitted when none was.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub spectra: Vec<Spectrum>,
}

/// Figures of one phase vector over every observer of the grid.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct GridMetrics {
    /// Greatest OASPL [dB].
    pub max_oaspl_db: f64,
    /// Least OASPL [dB].
    pub min_oaspl_db: f64,
    /// Mean of the observers' OASPL in dB (not of their mean squares) [dB].
    pub mean_oaspl_db: f64,
    /// Mean of the observers' A-weighted OASPL [dB(A)].
    pub mean_oaspl_a_db: f64,
    /// Closed grids only (the hemisphere) [W].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sound_power_w: Option<f64>,
}

/// The kept harmonics at one observer.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct Spectrum {
    /// Index of the observer in the grid, as requested [-].
    pub observer: usize,
    /// The observer's position relative to the vehicle centre, local horizontal frame, x, y, z [m].
    pub position_m: [f64; 3],
    /// Frequency of each kept order, the shaft orders B, 2B, …, M·B times the shaft frequency [Hz].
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
        let observers = solved.grid.len();
        return Err(
            InputError::new("spectra_at", format!("observer {bad} does not exist ({observers} observers)")).into()
        );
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

/// The answer to an evaluation request (field names are a contract of `rotorphase evaluate --json`
/// and of the service's evaluations, which are this one document).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct EvaluationReport {
    /// The solution's content hash ([`super::request::ValidSolution::id`]).
    pub solution_id: String,
    /// The case's name.
    pub case: String,
    /// `ground` or `hemisphere`.
    pub grid: String,
    /// The sector as the request named it.
    pub sector: String,
    /// Observers of the grid [-].
    pub observers: usize,
    /// Observers in the sector [-].
    pub sector_observers: usize,
    /// Unsynchronised: per observer the incoherent sum of the rotors' mean squares [dB].
    pub baseline_sector_mean_oaspl_db: f64,
    /// Unsynchronised sound power, with grid metrics on a closed grid (the hemisphere) [W].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline_sound_power_w: Option<f64>,
    /// Unsynchronised OASPL at every observer of the grid, when maps are asked for: the reference
    /// of a map of reductions [dB].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline_oaspl_map_db: Option<Vec<f64>>,
    /// Largest share of any rotor's mean square outside the kept harmonics [-].
    pub truncation_loss: f64,
    /// One per phase vector, in request order.
    pub results: Vec<Metrics>,
}

/// The report of a validated evaluation request on `solved` (of the solution `solution_id` of the
/// case `case`), `in_sector` the evaluator restricted to the request's sector.
pub fn evaluate_request(
    solution_id: &str,
    case: &str,
    solved: &SolvedGrid,
    config: &Configuration,
    in_sector: &PhaseEvaluator,
    request: &ValidEvaluate,
) -> Result<EvaluationReport, PipelineError> {
    let results = evaluate(solved, config, in_sector, &request.phases_rad, &request.detail)?;
    let baseline_sound_power_w = if request.detail.grid_metrics {
        metrics::sound_power_w(&solved.grid, solved.evaluator.baseline_mean_square(), config.medium)
    } else {
        None
    };
    Ok(EvaluationReport {
        solution_id: solution_id.to_string(),
        case: case.to_string(),
        grid: solved.spec.name().to_string(),
        sector: request.sector_name.clone(),
        observers: solved.grid.len(),
        sector_observers: in_sector.observers(),
        baseline_sector_mean_oaspl_db: in_sector.baseline_mean_level_db(),
        baseline_sound_power_w,
        baseline_oaspl_map_db: request
            .detail
            .map
            .then(|| solved.evaluator.baseline_mean_square().iter().map(|&m| phasing::level_db(m)).collect()),
        truncation_loss: solved.evaluator.truncation_loss(),
        results,
    })
}
