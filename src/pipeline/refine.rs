//! Refinement with the full model in the loop: after the fast search, the full simulation at the
//! best phases, and at the optimum of the same search on the isolated free-wake rotors (the two
//! fast models' optima may lie in different basins of the full model; the better one is the
//! start, so the design is never worse than either); from its loads a corrected fast model (every rotor's simulated loads, interaction
//! included, through the same fields: because FW-H is linear it equals the full model exactly at
//! the simulated phases, and nearby it carries the interaction's loads, shifted rigidly with each
//! rotor's phase); the corrected model minimised within a trust region around the best full point;
//! the full simulation again at the proposal, continued from the previous round's wake; and so on.
//!
//! The trust region keeps the loop honest where the loads depend on the phases: the corrected
//! model is exact only at its own point, so a step is accepted only when the full model confirms
//! it, and the region grows when the prediction held and halves when it did not (Alexandrov,
//! Dennis, Lewis & Torczon 1998, a trust-region framework for managing approximation models,
//! Struct. Optim. 15; zeroth-order consistent here, the loads correction being exact in value at
//! the centre). Once the corrected model sees no gain, the full model itself is polled ±5° along
//! each relative phase (a compass step, Kolda, Lewis & Torczon 2003, SIAM Rev. 45): a poll that
//! improves hands back to the model, and a centre no poll improves is a local optimum of the full
//! model at that step, the certificate the loop can give for the phases it returns.

use super::confirm::{FullPoint, confirmation, corrected_model_of_loads, isolated_rotors, simulate_full};
use super::discrepancy::{self, Comparison, Discrepancy};
use super::*;
use crate::aero::BladeLoads;
use crate::aero::vortex::{self, Simulation, VortexOptions};
use crate::optim::local::nelder_mead;
use crate::optim::{Driver, Objective, StopRules, Termination};
use crate::phasing::{self, SectorObjective};
use crate::simulate;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// Rounds of full simulation (the first at the fast optimum) and the agreement that ends them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RefineSettings {
    /// Most full simulations, the one at the fast optimum included [-].
    pub rounds: usize,
    /// The loop ends once the full model at a new point lies within this of the corrected model's
    /// prediction there and improves on the best by less than [`MIN_IMPROVEMENT_DB`] [dB].
    pub tolerance_db: f64,
}

impl Default for RefineSettings {
    fn default() -> Self {
        RefineSettings { rounds: DEFAULT_ROUNDS, tolerance_db: DEFAULT_TOLERANCE_DB }
    }
}

/// Default of [`RefineSettings::rounds`].
pub const DEFAULT_ROUNDS: usize = 4;
/// Default of [`RefineSettings::tolerance_db`] [dB].
pub const DEFAULT_TOLERANCE_DB: f64 = 0.5;
/// Most rounds a request may ask for.
pub const MAX_ROUNDS: usize = 20;
/// A full-model improvement below this is no improvement (the full model's own repeatability at
/// the defaults is of this order, docs/validation.md) [dB].
pub const MIN_IMPROVEMENT_DB: f64 = 0.1;
/// Largest half-width of the trust region, as a fraction of the phase period 360°/B: half the
/// period reaches every phase. The region starts there: the first proposal is the corrected
/// model's global optimum (the fast optimum may sit in another basin of the full model than its
/// optimum), and every failed prediction halves it.
const MAX_RADIUS: f64 = 0.5;
/// Step of the full-model poll once the corrected model sees no gain: the centre is returned as a
/// local optimum when neither +5° nor −5° on any relative phase improves the full model by
/// [`MIN_IMPROVEMENT_DB`] [deg].
const POLL_DEG: f64 = 5.0;

impl RefineSettings {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), InputError> {
        if !(1..=MAX_ROUNDS).contains(&self.rounds) {
            return Err(InputError::new("refine.rounds", format!("{}: expected 1 to {MAX_ROUNDS}", self.rounds)));
        }
        if !(self.tolerance_db.is_finite() && self.tolerance_db > 0.0 && self.tolerance_db <= 10.0) {
            return Err(InputError::new(
                "refine.tolerance_db",
                format!("{}: expected more than 0 and at most 10 dB", self.tolerance_db),
            ));
        }
        Ok(())
    }
}

/// Who proposed a round's phases.
pub mod proposer {
    /// Round 1: the fast search's optimum.
    pub const FAST_OPTIMUM: &str = "fast_optimum";
    /// Round 2: the same search on the isolated free-wake rotors (the thesis' fast model), whose
    /// optimum may lie in another basin of the full model.
    pub const FREE_WAKE_OPTIMUM: &str = "free_wake_optimum";
    /// A minimum of the loads-corrected model of the best round so far.
    pub const CORRECTED_MODEL: &str = "corrected_model";
    /// A minimum of the loads-corrected model plus the discrepancy fitted to every full simulation
    /// (`pipeline::discrepancy`), once a prediction of the loop has missed by more than the
    /// tolerance and the discrepancy predicts the job's other simulations better.
    pub const DISCREPANCY_MODEL: &str = "discrepancy_model";
    /// A ±5° poll of the full model around the best round so far.
    pub const POLL: &str = "poll";
}

fn default_proposer() -> String {
    proposer::CORRECTED_MODEL.into()
}

/// One full simulation of the refinement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RefinementRound {
    /// 1-based; round 1 simulates the fast optimum [-].
    pub round: usize,
    /// Who proposed the phases: `fast_optimum` (round 1), `free_wake_optimum` (round 2: the search
    /// on the isolated free-wake rotors), `corrected_model`, `discrepancy_model` or `poll` (see
    /// [`proposer`]).
    #[serde(default = "default_proposer")]
    pub proposed_by: String,
    /// The round whose loads-corrected model predicted this one; null for the fast models'
    /// optima [-].
    #[serde(default)]
    pub model_round: Option<usize>,
    /// The phases simulated, rotor 1 = 0, wrapped to [−180°/B, 180°/B) [deg].
    pub phases_deg: Vec<f64>,
    /// What the model that proposed these phases predicted for them before they were simulated:
    /// the fast model (round 1), the isolated free-wake rotors (round 2), else the corrected model
    /// of round `model_round`, plus `discrepancy_db` [dB].
    pub predicted_db: f64,
    /// The discrepancy included in `predicted_db`; null where the corrected model predicted alone
    /// [dB].
    #[serde(default)]
    pub discrepancy_db: Option<f64>,
    /// The full model's sector mean there [dB].
    pub full_db: f64,
    /// The full model's unsynchronised sector mean with the same loads [dB].
    pub full_baseline_db: f64,
    /// Whether these phases became the best of the full model so far (round 2: lower than round 1;
    /// later rounds: lower by more than 0.1 dB).
    pub accepted: bool,
    /// Half-width of the trust region the corrected model's proposal came from; null for the
    /// fast models' optima and for the ±5° polls of the full model [deg].
    pub trust_radius_deg: Option<f64>,
    /// `periodic`, `budget` or `stopped`, as for the confirm.
    pub termination: String,
    /// Revolutions simulated in this round (after a restart: since the restart) [-].
    pub revolutions: usize,
    /// Wall time of the round, the corrected model's fields included; null where the caller kept
    /// no clock [s].
    pub wall_s: Option<f64>,
}

/// The refinement's rounds and the design it returns.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct Refinement {
    /// How the design was found, in words.
    pub model: String,
    /// The settings used.
    pub rounds_allowed: usize,
    /// [`RefineSettings::tolerance_db`] [dB].
    pub tolerance_db: f64,
    /// Every full simulation, in order.
    pub rounds: Vec<RefinementRound>,
    /// Rounds taken from an interrupted run's checkpoints instead of simulated again [-].
    pub replayed_rounds: usize,
    /// Non-fatal findings (a checkpoint the resumed run did not propose again).
    pub warnings: Vec<String>,
    /// `agreement` (the full model held the corrected model's prediction within the tolerance and
    /// did not improve on the best), `local_optimum` (the corrected model saw no gain and no poll
    /// of ±5° on any relative phase improved the full model by 0.1 dB), `rounds` (the budget was
    /// spent first) or `stopped` (a cancel).
    pub stop: String,
    /// Whether the returned phases are a fixed point of the loop: the corrected model built from
    /// their own simulation sees no gain of 0.1 dB anywhere in its trust region, so it predicts its
    /// minimum at them, exactly the full model's value there.
    pub fixed_point: bool,
    /// Whether the loop converged: `agreement`, `local_optimum` or a fixed point.
    pub converged: bool,
    /// The returned phases: the best of the full model, rotor 1 = 0, wrapped [deg].
    pub phases_deg: Vec<f64>,
    /// What the model that proposed the returned phases predicted for them, before they were
    /// simulated (round 1: the fast model; round 2: the isolated free-wake rotors) [dB].
    pub predicted_sector_mean_oaspl_db: f64,
    /// The full model at the returned phases [dB].
    pub full_sector_mean_oaspl_db: f64,
    /// The full model's unsynchronised baseline with the returned round's loads [dB].
    pub full_baseline_sector_mean_oaspl_db: f64,
    /// Baseline minus value, both of the full model [dB].
    pub confirmed_reduction_db: f64,
    /// The full model at the fast optimum (round 1) [dB].
    pub fast_optimum_full_db: f64,
    /// The full model at the isolated free-wake rotors' optimum (round 2); null when the fast
    /// model already was they, or the run stopped first [dB].
    pub free_wake_optimum_full_db: Option<f64>,
    /// The full model at the returned phases minus at the fast optimum (round 1): what the
    /// refinement gained (≤ 0) [dB].
    pub gain_over_fast_optimum_db: f64,
    /// The full model at the returned phases minus the better of the two fast models' optima
    /// (rounds 1 and 2): ≤ 0 by construction [dB].
    pub gain_over_better_start_db: f64,
    /// The final model, the corrected model built at the returned phases: the full simulations it
    /// predicted (its proposals and the ±5° polls) [-].
    pub final_model_checks: usize,
    /// The largest |full − predicted| over those checks; null without any [dB].
    pub final_model_max_error_db: Option<f64>,
    /// The gain the final model still predicts within its trust region (0: none): the returned
    /// value minus its minimum there; null after a stop [dB].
    pub final_model_gain_left_db: Option<f64>,
    /// The returned phases predicted without their own simulation: by the corrected model of the
    /// nearest other round (its loads alone), a leave-one-out check of the model at the design;
    /// null with no other finished round [dB].
    pub cross_prediction_db: Option<f64>,
    /// That round [-].
    pub cross_prediction_round: Option<usize>,
    /// Its distance from the returned phases, the largest relative-phase difference [deg].
    pub cross_prediction_distance_deg: Option<f64>,
    /// The model the loop would propose from the returned phases with: `corrected_model`, or
    /// `discrepancy_model` (the corrected model plus the discrepancy fitted to every full
    /// simulation) once a prediction of the loop missed by more than the tolerance and the
    /// discrepancy predicts the job's other simulations better.
    pub final_model: String,
    /// Why, with the measured figures.
    pub final_model_reason: String,
    /// The first round of the loop whose full model missed its prediction by more than the
    /// tolerance; null when every one held [-].
    pub discrepancy_engaged_round: Option<usize>,
    /// Full simulations the final model's two forms are compared on: every finished round but the
    /// returned one [-].
    pub model_comparison_points: usize,
    /// RMS of full − corrected model of the returned round over them; null without any [dB].
    pub corrected_model_rms_error_db: Option<f64>,
    /// RMS of full − (corrected model + the discrepancy fitted without that simulation) over them,
    /// leave-one-out; null without any [dB].
    pub discrepancy_model_rms_error_db: Option<f64>,
}

/// A finished round as a store keeps it: its record and the simulated loads, from which a resumed
/// run rebuilds the corrected model instead of simulating again (round 1 also keeps the
/// confirmation of the fast optimum and the isolated free-wake rotors' loads).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RoundCheckpoint {
    /// The round's record.
    pub record: RefinementRound,
    /// The simulated phases [rad], compared bit for bit with the resumed run's proposal (JSON keeps
    /// them exactly: serde_json's `float_roundtrip`).
    pub phases_rad: Vec<f64>,
    /// Every rotor's simulated loads.
    pub loads: Vec<BladeLoads>,
    /// Round 1: the confirmation of the fast optimum.
    pub confirmation: Option<Confirmation>,
    /// Round 1: every rotor simulated alone (absent: the fast model was they, or a checkpoint of a
    /// version before the free-wake start, then simulated again).
    #[serde(default)]
    pub isolated_loads: Option<Vec<BladeLoads>>,
}

/// A finished round: its relative phases and the full model there (its corrected model). The
/// trust-region centre is one of them, the best so far; the others serve the leave-one-out
/// prediction.
struct Seen {
    round: usize,
    x: Vec<f64>,
    point: FullPoint,
}

/// What a round simulates and where it came from.
struct Proposal {
    round: usize,
    phases: Vec<f64>,
    predicted: f64,
    radius: Option<f64>,
    proposed_by: &'static str,
    model_round: Option<usize>,
    discrepancy: Option<f64>,
    /// Accepted when the full model lies below this [dB].
    accept_below: f64,
}

/// The full confirm at the fast optimum `best` (value `fast_db`); the same search (`settings`) on
/// the isolated free-wake rotors, simulated with the confirm's options, and the full simulation
/// at its optimum; then trust-region steps on the loads-corrected model of the better (see the
/// module), whose search starts from both searches' points (`history`: the fast search's relative
/// phases) besides its own, until `refine.rounds` simulations. Returns the confirmation of the
/// fast optimum (as the confirm step alone would) and the refinement. A round recorded in
/// `hooks.replay_rounds` at the very phases proposed is taken from there instead of simulated; the
/// next simulated round then starts impulsively (the wake is not kept).
#[allow(clippy::too_many_arguments)]
pub(super) fn refine(
    subject: &Subject,
    solved: &SolvedGrid,
    indices: &[usize],
    best: &[f64],
    fast_db: f64,
    settings: &OptimiseSettings,
    confirm: &ConfirmSettings,
    refine: &RefineSettings,
    history: &[Vec<f64>],
    hooks: &mut Hooks,
) -> Result<(Confirmation, Refinement), PipelineError> {
    let options = confirm.vortex_options();
    let blades = subject.config.blades();
    let period = std::f64::consts::TAU / blades as f64;
    let seed = settings.seed;
    let mut runner = Runner { subject, solved, indices, options, sim: None, replayed: 0, warnings: Vec::new() };
    let start = Proposal {
        round: 1,
        phases: best.to_vec(),
        predicted: fast_db,
        radius: None,
        proposed_by: proposer::FAST_OPTIMUM,
        model_round: None,
        discrepancy: None,
        accept_below: f64::INFINITY,
    };
    let first = runner.round(start, hooks)?;
    let confirmed = first.confirmation.clone().ok_or(PipelineError::Hook("round 1 kept no confirmation".into()))?;
    let mut stopped = first.stopped;
    let mut rounds = vec![first.record];
    // round 1 is the first centre even when stopped (nothing else is simulated then)
    let mut seen = vec![Seen { round: 1, x: best[1..].to_vec(), point: first.point }];
    let mut centre = 0;
    let mut history = history.to_vec();
    let mut free_wake_full = None;
    // the second start: the thesis' fast model searched alike, simulated impulsively so that its
    // full value is the `--rotor-model vortex --confirm` one exactly and the returned design is
    // never worse than either fast model's optimum
    if let (false, true, Some(isolated)) = (stopped, rounds.len() < refine.rounds, first.isolated) {
        let model = corrected_model_of_loads(subject.config, solved, isolated)?;
        match free_wake_search(&model, indices, settings, hooks.cancel)? {
            None => stopped = true,
            Some(Searched { x, value, points }) => {
                let proposal = Proposal {
                    round: 2,
                    phases: SectorObjective::phases(&x),
                    predicted: value,
                    radius: None,
                    proposed_by: proposer::FREE_WAKE_OPTIMUM,
                    model_round: None,
                    discrepancy: None,
                    accept_below: seen[centre].point.sector_mean_db,
                };
                let done = runner.round(proposal, hooks)?;
                stopped = done.stopped;
                if !stopped {
                    free_wake_full = Some(done.record.full_db);
                    if done.record.accepted {
                        centre = seen.len();
                    }
                    seen.push(Seen { round: 2, x, point: done.point });
                }
                rounds.push(done.record);
                history.extend(points);
            }
        }
    }
    let mut radius = MAX_RADIUS * period;
    let mut stop = if stopped { "stopped" } else { "rounds" };
    // the corrected model proposes while it sees a gain in the region; once it sees none (a fixed
    // point: `fixed_at`) or the region has shrunk below the poll step, the full model is polled
    // ±POLL_DEG along each relative phase, and a poll that improves hands back to the model
    let poll = POLL_DEG.to_radians();
    let mut polling: Option<usize> = None;
    let mut fixed_at: Option<usize> = None;
    // the first round of the loop whose prediction missed by more than the tolerance: from then on
    // the discrepancy is fitted every round and added where it predicts the other rounds better
    let mut missed: Option<usize> = None;
    while !stopped && rounds.len() < refine.rounds {
        let round = rounds.len() + 1;
        let c = &seen[centre];
        let in_sector = c.point.corrected.evaluator.restrict(indices);
        let objective = SectorObjective { evaluator: &in_sector };
        let full_at_centre = c.point.sector_mean_db;
        let residuals = match missed {
            Some(_) => Some(residual_model(&objective, &seen, centre, seed.wrapping_add(round as u64))?),
            None => None,
        };
        if let Some(f) = residuals.as_ref().and_then(|m| m.failure.as_ref()) {
            runner.warnings.push(format!("round {round}: no discrepancy fitted ({f}); the corrected model alone"));
        }
        let delta = residuals.as_ref().and_then(ResidualModel::chosen);
        let (x, predicted, radius_used) = match polling {
            None => {
                let (x, predicted) =
                    minimise_in_box(&objective, delta, &c.x, radius, &history, seed.wrapping_add(round as u64))?;
                let no_gain = full_at_centre - predicted < MIN_IMPROVEMENT_DB;
                if no_gain || radius < poll {
                    if no_gain {
                        fixed_at = Some(c.round);
                    }
                    polling = Some(0);
                    continue;
                }
                (x, predicted, Some(radius))
            }
            Some(i) => {
                let mut x = c.x.clone();
                x[i / 2] += if i % 2 == 0 { poll } else { -poll };
                let predicted = objective.evaluate(&x).map_err(|e| PipelineError::Hook(e.to_string()))?
                    + delta.map_or(0.0, |d| d.mean(&x));
                (x, predicted, None)
            }
        };
        let proposal = Proposal {
            round,
            phases: SectorObjective::phases(&x),
            predicted,
            radius: radius_used,
            proposed_by: match (polling, delta) {
                (Some(_), _) => proposer::POLL,
                (None, Some(_)) => proposer::DISCREPANCY_MODEL,
                (None, None) => proposer::CORRECTED_MODEL,
            },
            model_round: Some(c.round),
            discrepancy: delta.map(|d| d.mean(&x)),
            accept_below: full_at_centre - MIN_IMPROVEMENT_DB,
        };
        let done = runner.round(proposal, hooks)?;
        stopped = done.stopped;
        let (full, accepted) = (done.record.full_db, done.record.accepted);
        rounds.push(done.record);
        if stopped {
            stop = "stopped";
            break;
        }
        let step = x.iter().zip(&seen[centre].x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let held = (full - predicted).abs() <= refine.tolerance_db;
        if !held && missed.is_none() {
            missed = Some(round);
        }
        if accepted {
            centre = seen.len();
        }
        seen.push(Seen { round, x, point: done.point });
        match polling {
            Some(_) if accepted => polling = None,
            Some(i) if i + 1 == 2 * seen[centre].x.len() => {
                stop = "local_optimum";
                break;
            }
            Some(i) => polling = Some(i + 1),
            None => {
                let ratio = (full_at_centre - full) / (full_at_centre - predicted);
                if ratio > 0.75 && step > 0.9 * radius {
                    radius = (2.0 * radius).min(MAX_RADIUS * period);
                } else if ratio < 0.25 {
                    radius *= 0.5;
                }
                if held && !accepted {
                    stop = "agreement";
                    break;
                }
            }
        }
    }
    // what the final model (built at the returned phases) still sees: a minimisation of
    // microseconds per evaluation, no simulation
    let c = &seen[centre];
    let in_sector = c.point.corrected.evaluator.restrict(indices);
    let objective = SectorObjective { evaluator: &in_sector };
    let final_model = residual_model(&objective, &seen, centre, seed.wrapping_add(u64::MAX / 2))?;
    let delta = if missed.is_some() { final_model.chosen() } else { None };
    let gain_left = if stopped {
        None
    } else {
        let (_, least) = minimise_in_box(&objective, delta, &c.x, radius, &history, seed.wrapping_add(u64::MAX / 2))?;
        let gain = (c.point.sector_mean_db - least).max(0.0);
        if gain < MIN_IMPROVEMENT_DB {
            fixed_at = Some(c.round);
        }
        Some(gain)
    };
    let fixed_point = fixed_at == Some(c.round);
    let distance =
        |x: &[f64]| x.iter().zip(&c.x).map(|(a, b)| (image_near(*a, *b, period) - b).abs()).fold(0.0, f64::max);
    let nearest =
        seen.iter().filter(|s| s.round != c.round).map(|s| (distance(&s.x), s)).min_by(|a, b| a.0.total_cmp(&b.0));
    let cross = match nearest {
        None => None,
        Some((d, s)) => {
            let in_sector = s.point.corrected.evaluator.restrict(indices);
            let value = SectorObjective { evaluator: &in_sector }
                .evaluate(&c.x)
                .map_err(|e| PipelineError::Hook(e.to_string()))?;
            Some((value, s.round, d.to_degrees()))
        }
    };
    let checks: Vec<f64> = rounds
        .iter()
        .filter(|q| q.model_round == Some(c.round) && q.termination != "stopped")
        .map(|q| (q.full_db - q.predicted_db).abs())
        .collect();
    let returned = &rounds[c.round - 1];
    let (final_name, final_reason) = final_model.explain(missed.map(|r| &rounds[r - 1]), refine.tolerance_db);
    let comparison = final_model.comparison;
    let first_full = rounds[0].full_db;
    let better_start = free_wake_full.map_or(first_full, |f: f64| f.min(first_full));
    let refinement = Refinement {
        model: "the full model at the fast optimum and at the isolated free-wake rotors' optimum; then the \
                loads-corrected fast model of the better (every rotor's simulated loads through the same fields, \
                exact at the simulated phases) minimised in a trust region around the best full simulation, once a \
                prediction misses by more than the tolerance plus the discrepancy fitted to every full simulation \
                where that predicts the others better, then ±5° polls of the full model"
            .into(),
        rounds_allowed: refine.rounds,
        tolerance_db: refine.tolerance_db,
        stop: stop.into(),
        fixed_point,
        converged: matches!(stop, "agreement" | "local_optimum") || fixed_point,
        phases_deg: returned.phases_deg.clone(),
        predicted_sector_mean_oaspl_db: returned.predicted_db,
        full_sector_mean_oaspl_db: returned.full_db,
        full_baseline_sector_mean_oaspl_db: returned.full_baseline_db,
        confirmed_reduction_db: returned.full_baseline_db - returned.full_db,
        fast_optimum_full_db: first_full,
        free_wake_optimum_full_db: free_wake_full,
        gain_over_fast_optimum_db: returned.full_db - first_full,
        gain_over_better_start_db: returned.full_db - better_start,
        final_model_checks: checks.len(),
        final_model_max_error_db: checks.iter().copied().reduce(f64::max),
        final_model_gain_left_db: gain_left,
        cross_prediction_db: cross.map(|c| c.0),
        cross_prediction_round: cross.map(|c| c.1),
        cross_prediction_distance_deg: cross.map(|c| c.2),
        final_model: final_name.into(),
        final_model_reason: final_reason,
        discrepancy_engaged_round: missed,
        model_comparison_points: comparison.map_or(0, |c| c.points),
        corrected_model_rms_error_db: comparison.map(|c| c.corrected_rms_db),
        discrepancy_model_rms_error_db: comparison.map(|c| c.discrepancy_rms_db),
        replayed_rounds: runner.replayed,
        warnings: runner.warnings,
        rounds,
    };
    Ok((confirmed, refinement))
}

/// A search's optimum (relative phases [rad]), its value [dB] and every point it tried.
struct Searched {
    x: Vec<f64>,
    value: f64,
    points: Vec<Vec<f64>>,
}

/// The fast search of the run (`settings`: method, budget, seed, batch) on `model` over the sector
/// `indices`; `None` after a cancel. Not recorded as trials: it is deterministic and takes seconds.
fn free_wake_search(
    model: &SolvedGrid,
    indices: &[usize],
    settings: &OptimiseSettings,
    cancel: Option<&std::sync::atomic::AtomicBool>,
) -> Result<Option<Searched>, PipelineError> {
    let in_sector = model.evaluator.restrict(indices);
    let objective = SectorObjective { evaluator: &in_sector };
    let space = objective.space()?;
    let budget = settings.budget_for(space.dim());
    let mut optimizer = super::optimise::search_optimizer(settings, &in_sector, crate::phasing::SectorMetric::Mean)?;
    let mut driver = Driver::new(space, StopRules::budget(budget));
    driver.cancel = cancel;
    let outcome = driver.run(&objective, optimizer.as_mut(), &mut |_| {})?;
    if outcome.termination == Termination::Cancelled {
        return Ok(None);
    }
    let points = outcome.history.iter().map(|t| t.point.clone()).collect();
    match (outcome.best_point, outcome.best_value) {
        (Some(x), Some(value)) => Ok(Some(Searched { x, value, points })),
        _ => Err(PipelineError::NoResult(outcome.termination)),
    }
}

/// A round done: simulated or replayed.
struct Done {
    record: RefinementRound,
    point: FullPoint,
    confirmation: Option<Confirmation>,
    /// Round 1: the isolated free-wake rotors (none when the fast model is they).
    isolated: Option<Vec<BladeLoads>>,
    stopped: bool,
}

/// The rounds' simulation, continued from round to round, and what replaying found.
struct Runner<'a, 'b> {
    subject: &'a Subject<'b>,
    solved: &'a SolvedGrid,
    indices: &'a [usize],
    options: VortexOptions,
    sim: Option<Simulation>,
    replayed: usize,
    warnings: Vec<String>,
}

impl Runner<'_, '_> {
    /// The round `p`: replayed from `hooks.replay_rounds` when recorded at these very phases, else
    /// simulated (continued from the last simulated round, except the free-wake start) and
    /// checkpointed through `hooks.on_round`.
    fn round(&mut self, p: Proposal, hooks: &mut Hooks) -> Result<Done, PipelineError> {
        let (subject, solved, indices) = (self.subject, self.solved, self.indices);
        let Proposal { round, ref phases, predicted, radius, proposed_by, model_round, discrepancy, accept_below } = p;
        let record = |point: &FullPoint, termination: &str, revolutions: usize, wall_s: Option<f64>| {
            let stopped = termination == "stopped";
            RefinementRound {
                round,
                proposed_by: proposed_by.into(),
                model_round,
                phases_deg: phasing::wrapped_deg(phases, subject.config.blades()),
                predicted_db: predicted,
                discrepancy_db: discrepancy,
                full_db: point.sector_mean_db,
                full_baseline_db: point.baseline_db,
                accepted: round == 1 || (!stopped && point.sector_mean_db < accept_below),
                trust_radius_deg: radius.map(f64::to_degrees),
                termination: termination.into(),
                revolutions,
                wall_s,
            }
        };
        let recorded = hooks.replay_rounds.iter().find(|c| c.record.round == round);
        if let Some(c) = recorded {
            if &c.phases_rad == phases {
                self.replayed += 1;
                // the wake was not kept: the next simulated round starts impulsively
                self.sim = None;
                let corrected = corrected_model_of_loads(subject.config, solved, c.loads.clone())?;
                let isolated = match (&c.isolated_loads, round) {
                    (Some(loads), _) => Some(loads.clone()),
                    (None, 1) => isolated_rotors(subject, self.options)?.map(|c| c.loads),
                    (None, _) => None,
                };
                return Ok(Done {
                    record: c.record.clone(),
                    point: FullPoint::at(corrected, indices, phases)?,
                    confirmation: c.confirmation.clone(),
                    isolated,
                    stopped: false,
                });
            }
            self.warnings.push(format!("recorded round {round} simulated other phases; simulated afresh"));
        }
        let started = hooks.clock.map(|c| c());
        if proposed_by == proposer::FREE_WAKE_OPTIMUM {
            self.sim = None;
        }
        let before = match &mut self.sim {
            Some(sim) => {
                sim.set_controls(phases, &subject.trim.state.collective_rad).map_err(SimulateError::from)?;
                sim.steps()
            }
            None => {
                self.sim = Some(simulate::simulation(subject.case, subject.trim, phases, self.options)?);
                0
            }
        };
        let sim = self.sim.as_mut().expect("set above");
        let outcome = simulate_full(sim, Some(round), hooks)?;
        let revolutions = (sim.steps() - before) / self.options.steps_per_revolution();
        let stopped = matches!(outcome.termination, vortex::SimulationEnd::Stopped { .. });
        let point = FullPoint::of(subject, solved, indices, phases, &outcome)?;
        let (isolated, confirmation) = if round == 1 {
            let isolated = if stopped { None } else { isolated_rotors(subject, self.options)? };
            let c =
                confirmation(solved, indices, phases, predicted, self.options, &outcome, &point, isolated.as_ref())?;
            (isolated.map(|c| c.loads), Some(c))
        } else {
            (None, None)
        };
        let record = record(&point, outcome.termination.parts().0, revolutions, {
            started.zip(hooks.clock.map(|c| c())).map(|(a, b)| b - a)
        });
        if !stopped {
            let checkpoint = RoundCheckpoint {
                record: record.clone(),
                phases_rad: phases.to_vec(),
                loads: outcome.loads(),
                confirmation: confirmation.clone(),
                isolated_loads: isolated.clone(),
            };
            (hooks.on_round)(&checkpoint).map_err(PipelineError::Hook)?;
        }
        Ok(Done { record, point, confirmation, isolated, stopped })
    }
}

/// The residuals full − corrected model of one round at every finished round, the discrepancy
/// fitted to them all and how the two forms predict the other rounds.
struct ResidualModel {
    delta: Option<Discrepancy>,
    comparison: Option<Comparison>,
    /// Why no discrepancy could be fitted (the corrected model then predicts alone).
    failure: Option<String>,
}

/// The residual model of the corrected model `objective` (that of `seen[centre]`), seeded by `seed`.
fn residual_model(
    objective: &SectorObjective,
    seen: &[Seen],
    centre: usize,
    seed: u64,
) -> Result<ResidualModel, PipelineError> {
    let space = objective.space()?;
    let x: Vec<Vec<f64>> = seen.iter().map(|s| s.x.clone()).collect();
    let r = seen
        .iter()
        .map(|s| Ok(s.point.sector_mean_db - objective.evaluate(&s.x)?))
        .collect::<Result<Vec<f64>, crate::optim::ObjectiveError>>()
        .map_err(|e| PipelineError::Hook(e.to_string()))?;
    let fitted = Discrepancy::fit(&space, &x, &r, seed)
        .and_then(|delta| Ok((delta, discrepancy::compare(&space, &x, &r, centre, seed)?)));
    Ok(match fitted {
        Ok((delta, comparison)) => ResidualModel { delta: Some(delta), comparison, failure: None },
        Err(e) => ResidualModel { delta: None, comparison: None, failure: Some(e.to_string()) },
    })
}

impl ResidualModel {
    /// The discrepancy where it predicts the other rounds better than the corrected model alone.
    fn chosen(&self) -> Option<&Discrepancy> {
        self.delta.as_ref().filter(|_| self.comparison.is_some_and(|c| c.prefers_discrepancy()))
    }

    /// The final model's name and why, `missed` the round that engaged the discrepancy.
    fn explain(&self, missed: Option<&RefinementRound>, tolerance_db: f64) -> (&'static str, String) {
        let measured = self.comparison.map_or_else(
            || match &self.failure {
                Some(f) => format!("the discrepancy could not be fitted ({f})"),
                None => "no other full simulation to compare on".to_string(),
            },
            |c| {
                format!(
                    "over the job's {} other full simulations the corrected model alone predicts with an RMS error of \
                     {:.2} dB, plus the discrepancy (leave-one-out) with {:.2} dB",
                    c.points, c.corrected_rms_db, c.discrepancy_rms_db
                )
            },
        );
        match missed {
            None => (
                proposer::CORRECTED_MODEL,
                format!(
                    "every prediction of the loop held within {tolerance_db} dB, so no discrepancy was added; {measured}"
                ),
            ),
            Some(q) => {
                let miss = format!(
                    "round {} missed its prediction by {:.2} dB (> {tolerance_db} dB)",
                    q.round,
                    q.full_db - q.predicted_db
                );
                if self.comparison.is_some_and(|c| c.prefers_discrepancy()) {
                    (proposer::DISCREPANCY_MODEL, format!("{miss}; {measured}, so the discrepancy is added"))
                } else {
                    (proposer::CORRECTED_MODEL, format!("{miss}; {measured}, so the corrected model stays alone"))
                }
            }
        }
    }
}

/// The image of the phase `v` nearest `c` on the circle of `period` [rad].
fn image_near(v: f64, c: f64, period: f64) -> f64 {
    c + (v - c - period * ((v - c) / period).round())
}

/// The least value of `objective` (plus `delta` where given) within the box of half-width
/// `radius` around `centre` (the phases are periodic, so the box needs no wrapping): the centre,
/// the `known` points inside the box and seeded random candidates, then Nelder–Mead from the best
/// few with the box as a clamp. Microseconds per evaluation, so thousands are cheap beside a full
/// simulation.
fn minimise_in_box(
    objective: &SectorObjective,
    delta: Option<&Discrepancy>,
    centre: &[f64],
    radius: f64,
    known: &[Vec<f64>],
    seed: u64,
) -> Result<(Vec<f64>, f64), PipelineError> {
    let d = centre.len();
    let period = std::f64::consts::TAU / objective.evaluator.blades() as f64;
    // a known point's image nearest the centre, if it lies in the box
    let near = |p: &Vec<f64>| -> Option<Vec<f64>> {
        let image: Vec<f64> = p.iter().zip(centre).map(|(v, c)| image_near(*v, *c, period)).collect();
        image.iter().zip(centre).all(|(v, c)| (v - c).abs() <= radius).then_some(image)
    };
    let mut rng = StdRng::seed_from_u64(seed);
    let mut points = vec![centre.to_vec()];
    points.extend(known.iter().filter_map(near));
    points.extend((0..256 * d).map(|_| centre.iter().map(|c| c + radius * rng.random_range(-1.0..=1.0)).collect()));
    let values = objective.evaluate_batch(&points);
    let with_delta = |v: f64, p: &[f64]| delta.map_or(v, |d| v + d.mean(p));
    let mut ranked: Vec<(f64, Vec<f64>)> =
        values.into_iter().zip(points).filter_map(|(v, p)| v.ok().map(|v| (with_delta(v, &p), p))).collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
    let clamp =
        |x: &[f64]| -> Vec<f64> { x.iter().zip(centre).map(|(v, c)| v.clamp(c - radius, c + radius)).collect() };
    let mut best = ranked.first().cloned().ok_or(PipelineError::NoResult(crate::optim::Termination::Exhausted))?;
    for (_, start) in ranked.iter().take(4) {
        let mut f = |x: &[f64]| {
            let x = clamp(x);
            objective.evaluate(&x).map_or(f64::INFINITY, |v| with_delta(v, &x))
        };
        let local = nelder_mead(&mut f, start, &vec![0.1 * radius; d], 200 * d, 1e-6);
        if local.value < best.0 {
            best = (local.value, clamp(&local.x));
        }
    }
    Ok((best.1, best.0))
}
