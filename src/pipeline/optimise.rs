//! The phase optimisation over a sector: settings, what the caller hears and controls, and the
//! run with its confirm step.

use super::constraints::{Bound, second_sector};
use super::*;
use crate::aero::vortex::VortexOptions;
use crate::case::vehicle::Case;
use crate::optim::local::nelder_mead;
use crate::optim::{Driver, Event, Method, Objective, StopRules, Termination, pareto, robust};
use crate::phasing::{
    self, AllPhasesObjective, Configuration, MetricObjective, RobustObjective, SectorMetric, SectorObjective,
    SectorProblem,
};
use crate::trim::TrimResult;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};

/// How to optimise: method, budget, seed and the optional robustness and confirm steps. Its serde
/// form is the one a service stores with a job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimiseSettings {
    /// The optimiser.
    pub method: Method,
    /// Most objective evaluations; `None`: gp/gp_harmonics/rbf 15·(N−1), random/de 1000·(N−1),
    /// exhaustive the grid, multistart 100 000, lbfgs 20 000.
    pub budget: Option<usize>,
    /// Seed of every random choice: the optimiser's proposals and the robustness samples [-].
    pub seed: u64,
    /// Points proposed per surrogate or random iteration (≥ 1).
    pub batch: usize,
    /// Standard deviation of each rotor's phase-controller error [deg]: adds the robustness block.
    pub phase_error_deg: Option<f64>,
    /// Monte Carlo samples of the robustness block.
    pub samples: usize,
    /// Re-evaluate the best phases with another model after the search (`None`: no confirm step).
    #[serde(rename = "confirm_settings", default, skip_serializing_if = "Option::is_none")]
    pub confirm: Option<ConfirmSettings>,
    /// Refine the fast optimum with the full model in the loop (needs the full confirm; `None`:
    /// the confirm alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refine: Option<RefineSettings>,
    /// What the search minimises over the sector (default the mean OASPL; absent in settings
    /// stored before the choice existed).
    #[serde(default, skip_serializing_if = "is_mean")]
    pub objective: SectorMetric,
    /// Minimise the expected objective under phase-controller error instead of the nominal one
    /// (`None`: nominal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<RobustSettings>,
    /// Limits the returned phases must respect (absent in settings stored before they existed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<Constraint>,
    /// The second sector of a trade-off (`None`: one objective).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto: Option<String>,
}

fn is_mean(metric: &SectorMetric) -> bool {
    *metric == SectorMetric::Mean
}

/// Most evaluations of the robust search's closing polish (Nelder–Mead on its objective) [-].
const POLISH_EVALUATIONS: usize = 200;
/// The polish stops once its simplex's values span less than this [dB].
const POLISH_TOLERANCE_DB: f64 = 1e-4;

/// The robust objective: the search's objective averaged over fixed draws of every rotor's phase
/// error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustSettings {
    /// Standard deviation of each rotor's phase-controller error [deg].
    pub sigma_deg: f64,
    /// Error draws averaged per evaluation (common to every point) [-].
    pub samples: usize,
}

impl RobustSettings {
    /// Seed of the draws: the run's seed on a stream of its own, so the robustness block's
    /// Monte Carlo samples (which use the seed itself) are independent of the draws optimised over.
    pub fn seed(run_seed: u64) -> u64 {
        run_seed ^ 0x9e37_79b9_7f4a_7c15
    }
}

/// The optimiser of `settings` on the sector `in_sector` (whose shape `gp_harmonics` models).
pub(super) fn search_optimizer(
    settings: &OptimiseSettings,
    in_sector: &phasing::PhaseEvaluator,
    metric: SectorMetric,
) -> Result<Box<dyn crate::optim::Optimizer + Send>, PipelineError> {
    let space = SectorObjective { evaluator: in_sector }.space()?;
    Ok(match settings.method {
        Method::GpHarmonics => Box::new(phasing::HarmonicSearch::new(in_sector, metric, settings.seed, Some(WARP_DB))?),
        m => m.optimizer(&space, settings.seed, settings.batch, Some(WARP_DB))?,
    })
}

impl OptimiseSettings {
    /// The budget used for `d` variables.
    pub fn budget_for(&self, d: usize) -> usize {
        self.budget.unwrap_or(match self.method {
            Method::Gp if self.pareto.is_some() => 40 * d,
            Method::Gp | Method::GpScalar | Method::Rbf | Method::GpHarmonics => 15 * d,
            Method::Random | Method::De => 1000 * d,
            Method::Exhaustive => 90usize.saturating_pow(d as u32),
            Method::Multistart => 100_000,
            Method::Lbfgs => 20_000,
        })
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
    /// Refinement rounds finished by an earlier, interrupted run of the same request: taken
    /// instead of simulated where the run proposes the same phases.
    pub replay_rounds: &'a [RoundCheckpoint],
    /// After every refinement round simulated to its end; an error stops the run.
    pub on_round: &'a mut dyn FnMut(&RoundCheckpoint) -> Result<(), String>,
    /// Seconds on the caller's clock, for the wall time of refinement rounds (`None`: not
    /// reported; the pipeline itself keeps no clock).
    pub clock: Option<&'a dyn Fn() -> f64>,
}

/// What the full confirm simulates: the case and its trim state, besides the fast configuration
/// built from them (`solve`).
#[derive(Debug, Clone, Copy)]
pub struct Subject<'a> {
    /// The name in the report.
    pub name: &'a str,
    /// The validated case.
    pub case: &'a Case,
    /// Its trim state (collectives, attitude; rigs: fixed pitch), at which the full confirm flies.
    pub trim: &'a TrimResult,
    /// The fast configuration whose fields the search superposes; the full confirm replaces its
    /// loads by the simulated ones.
    pub config: &'a Configuration,
    /// `Some(options)` when `config`'s loads are the isolated free-wake rotors simulated with
    /// these options (`FastRotorModel::Vortex`); a full confirm with the same options then does
    /// not simulate them again. `None`: blade elements.
    pub fast_vortex: Option<VortexOptions>,
}

impl Subject<'_> {
    /// The single-rotor solutions of `config`: `vortex` when `fast_vortex` is set, else `bemt`.
    pub fn rotor_model(&self) -> FastRotorModel {
        if self.fast_vortex.is_some() { FastRotorModel::Vortex } else { FastRotorModel::Bemt }
    }
}

/// Minimises the mean OASPL over `sector` on `solved`; trials are reported through `hooks` before
/// the optimiser hears them, and a replay of recorded trials resumes an interrupted run exactly.
///
/// The confirm step (`settings.confirm`) follows a search that was not cancelled. A cancel during
/// the full confirm stops the simulation between revolutions: the report keeps the search's result
/// and a confirmation whose `full.termination` is `stopped`. A full simulation that fails (e.g.
/// diverges) is a failed computation, [`PipelineError::Confirm`], which keeps the search's report.
pub fn optimise(
    subject: &Subject,
    grids: &[SolvedGrid],
    request: &ValidOptimise,
    hooks: &mut Hooks,
) -> Result<OptimiseReport, PipelineError> {
    let (case_name, config) = (subject.name, subject.config);
    let (sector_name, settings) = (request.sector_name.as_str(), &request.settings);
    if config.rotors() < 2 {
        return Err(InputError::new("case", format!("{case_name}: one rotor, no relative phase to optimise")).into());
    }
    let Some(solved) = grids.iter().find(|g| g.spec.name() == request.grid.name()) else {
        let names: Vec<&str> = grids.iter().map(|g| g.spec.name()).collect();
        return Err(InputError::new(
            "grid",
            format!("the request is on {}, the fields on {}", request.grid.name(), names.join(", ")),
        )
        .into());
    };
    let indices = solved.sector_indices(sector_name, &request.sector)?;
    let in_sector = solved.evaluator.restrict(&indices);
    let metric = settings.objective;
    let nominal = MetricObjective { evaluator: &in_sector, metric };
    let robust = settings.robust.map(|r| {
        let seed = RobustSettings::seed(settings.seed);
        (r, RobustObjective::new(&in_sector, metric, r.sigma_deg.to_radians(), r.samples, seed))
    });
    let medium = phasing::medium_of(subject.case);
    let bounds: Vec<Bound> = settings
        .constraints
        .iter()
        .map(|c| Bound::new(c, grids, solved, &indices, medium))
        .collect::<Result<_, _>>()?;
    let second_sector = settings.pareto.as_deref().map(|p| second_sector(solved, p)).transpose()?;
    let problem = SectorProblem {
        objective: nominal,
        constraints: bounds.iter().map(|b| &b.search).collect(),
        second: second_sector.as_ref().map(|evaluator| MetricObjective { evaluator, metric }),
    };
    let objective: &dyn Objective = match &robust {
        Some((_, r)) => r,
        None if bounds.is_empty() && second_sector.is_none() => &nominal,
        None => &problem,
    };
    let space = SectorObjective { evaluator: &in_sector }.space()?;
    let budget = settings.budget_for(space.dim());
    let mut optimizer = search_optimizer(settings, &in_sector, metric)?;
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
    let polish_space = space.clone();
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
    let baseline_objective_db = in_sector.baseline_metric_db(metric);
    let (mut best_full, searched) = match (&outcome.best_point, outcome.best_value) {
        (Some(p), Some(v)) => (SectorObjective::phases(p), v),
        _ => return Err(PipelineError::NoResult(outcome.termination)),
    };
    // The robust search ends with a local polish of its objective from the best point: the
    // expectation is flat near an optimum, finer than a surrogate's budget resolves.
    let robust_report = match &robust {
        None => None,
        Some((r, objective)) => {
            let (expected_db, polish_evaluations) = if outcome.termination == Termination::Cancelled {
                (searched, 0)
            } else {
                let step = vec![r.sigma_deg.to_radians(); polish_space.dim()];
                let mut f = |x: &[f64]| {
                    let mut x = x.to_vec();
                    polish_space.wrap(&mut x);
                    objective.evaluate(&x).unwrap_or(f64::NAN)
                };
                let polished = nelder_mead(&mut f, &best_full[1..], &step, POLISH_EVALUATIONS, POLISH_TOLERANCE_DB);
                if polished.value < searched {
                    let mut x = polished.x;
                    polish_space.wrap(&mut x);
                    best_full = SectorObjective::phases(&x);
                    (polished.value, polished.evaluations)
                } else {
                    (searched, polished.evaluations)
                }
            };
            Some(RobustReport {
                sigma_deg: r.sigma_deg,
                samples: r.samples,
                expected_db,
                searched_db: searched,
                polish_evaluations,
            })
        }
    };
    // the searched value is the sector mean only in a nominal search of the mean; the report's
    // sector mean is always the nominal level at the returned phases
    let value = if robust_report.is_none() && metric == SectorMetric::Mean {
        searched
    } else {
        in_sector.mean_level_db(&best_full, &mut phasing::Scratch::default())?
    };
    let objective_db = in_sector.metric_db(&best_full, metric, &mut phasing::Scratch::default())?;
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
    let constraints: Vec<ConstraintReport> = bounds.iter().map(|b| b.report(&best_full)).collect::<Result<_, _>>()?;
    let feasible = (!constraints.is_empty()).then(|| constraints.iter().all(|c| c.satisfied));
    let (pareto, pareto_summary) = match (&settings.pareto, &second_sector) {
        (Some(name), Some(second)) => {
            let (points, summary) = pareto_set(&outcome.history, blades, metric, name, &in_sector, second);
            (Some(points), Some(summary))
        }
        _ => (None, None),
    };
    let mut warnings = outcome.warnings.clone();
    warnings.extend(resume_warnings);
    if feasible == Some(false) {
        warnings.push(if outcome.best_feasible {
            "the best point the search found feasible violates a constraint on direct evaluation".into()
        } else {
            format!(
                "no evaluated point satisfies every constraint: the phases returned violate them least (by {:.2} dB)",
                outcome
                    .history
                    .iter()
                    .filter(|r| r.value.is_ok())
                    .map(|r| r.violation_db())
                    .fold(f64::INFINITY, f64::min)
            )
        });
    }
    let mut confirm_failure = None;
    let mut refinement = None;
    let confirmation = match settings.confirm {
        _ if outcome.termination == Termination::Cancelled => None,
        None => None,
        Some(c) if c.model == ConfirmModel::Direct => {
            Some(confirm_direct(config, solved, &indices, &best_full, value)?)
        }
        // minutes of search must not be lost to a simulation that diverged: the error keeps the
        // report
        Some(c) => {
            let confirmed = match settings.refine {
                None => confirm_full(subject, solved, &indices, &best_full, value, &c, hooks).map(|c| (c, None)),
                Some(r) => {
                    let history: Vec<Vec<f64>> = outcome.history.iter().map(|t| t.point.clone()).collect();
                    refine(subject, solved, &indices, &best_full, value, settings, &c, &r, &history, hooks)
                        .map(|(c, r)| (c, Some(r)))
                }
            };
            match confirmed {
                Ok((c, r)) => {
                    refinement = r;
                    Some(c)
                }
                Err(e) if e.is_bad_input() => return Err(e),
                Err(e) => {
                    confirm_failure = Some(e);
                    None
                }
            }
        }
    };
    let report = OptimiseReport {
        case: case_name.to_string(),
        grid: solved.spec.name().to_string(),
        sector: sector_name.to_string(),
        sector_observers: indices.len(),
        method: settings.method,
        rotor_model: subject.rotor_model(),
        seed: settings.seed,
        budget,
        best_phases_deg: wrap(&best_full),
        objective: metric,
        objective_db,
        baseline_objective_db,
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
                feasible: (!r.constraint_db.is_empty()).then(|| r.feasible()),
                pareto_db: r.objectives.first().copied(),
            })
            .collect(),
        warnings,
        robustness,
        robust: robust_report,
        confirmation,
        refinement,
        constraints,
        feasible,
        pareto,
        pareto_summary,
    };
    match confirm_failure {
        None => Ok(report),
        Some(e) => Err(PipelineError::Confirm { report: Box::new(report), cause: Box::new(e) }),
    }
}

/// The non-dominated feasible evaluations of a trade-off, the first objective rising, and their
/// summary: the reference point is the unsynchronised value of each objective.
fn pareto_set(
    history: &[crate::optim::Record],
    blades: usize,
    metric: SectorMetric,
    sector_name: &str,
    first: &phasing::PhaseEvaluator,
    second: &phasing::PhaseEvaluator,
) -> (Vec<ParetoPoint>, ParetoReport) {
    let evaluated: Vec<(&crate::optim::Record, (f64, f64))> = history
        .iter()
        .filter(|r| r.feasible())
        .filter_map(|r| match (&r.value, r.objectives.first()) {
            (Ok(a), Some(b)) => Some((r, (*a, *b))),
            _ => None,
        })
        .collect();
    let pairs: Vec<(f64, f64)> = evaluated.iter().map(|(_, p)| *p).collect();
    let kept = pareto::non_dominated(&pairs);
    let points: Vec<ParetoPoint> = kept
        .iter()
        .map(|&i| ParetoPoint {
            phases_deg: phasing::wrapped_deg(&SectorObjective::phases(&evaluated[i].0.point), blades),
            objectives_db: [pairs[i].0, pairs[i].1],
        })
        .collect();
    let reference = (first.baseline_metric_db(metric), second.baseline_metric_db(metric));
    let front: Vec<(f64, f64)> = kept.iter().map(|&i| pairs[i]).collect();
    let summary = ParetoReport {
        sector: sector_name.to_string(),
        sector_observers: second.observers(),
        points: points.len(),
        reference_db: [reference.0, reference.1],
        hypervolume_db2: pareto::hypervolume(&front, reference),
    };
    (points, summary)
}
