//! The confirm step: the best phases re-evaluated by the full simulation or the direct FW-H.

use super::*;
use crate::acoustics::ObserverGrid;
use crate::aero::vortex::{self, Simulation, SimulationOutcome, VortexOptions};
use crate::phasing::{self, Configuration, FieldCache, Scratch, Weighting};
use crate::simulate::{self, SimulateError};
use serde::{Deserialize, Serialize};
use std::sync::atomic::Ordering;

spelled_enum! {
/// The model of the confirm step.
#[derive(utoipa::ToSchema)]
pub enum ConfirmModel {
    /// The full simulation (`aero::vortex`: all rotors and wakes interacting) at the best phases,
    /// its loads through the same fields and grid as the fast model.
    Full,
    /// The direct time-domain FW-H of the same isolated-rotor loads: checks the superposition of
    /// cached fields only, in seconds.
    Direct,
}
}

impl ConfirmModel {
    /// The model's name (`full` or `direct`).
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// The confirm model and the user-facing options of the full simulation (the other vortex options
/// keep their defaults). Defaults: the full model with `VortexOptions::default()`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConfirmSettings {
    /// Which model re-evaluates the best phases; `direct` uses none of the simulation settings.
    pub model: ConfirmModel,
    /// Revolution budget of the simulation; it stops earlier once the thrust is periodic [-].
    pub revolutions: usize,
    /// Rotor turn per time step; 360/step a whole multiple of the blade count [deg].
    pub step_deg: f64,
    /// Lifting-line elements per blade [-].
    pub sections: usize,
    /// Initial vortex core radius over the chord at 0.75 R [-] (stored settings from before the
    /// option existed keep the default).
    #[serde(default = "default_core_over_chord75")]
    pub core_over_chord75: f64,
}

fn default_core_over_chord75() -> f64 {
    VortexOptions::default().core_over_chord75
}

impl Default for ConfirmSettings {
    fn default() -> Self {
        let v = VortexOptions::default();
        ConfirmSettings {
            model: ConfirmModel::Full,
            revolutions: v.max_revolutions,
            step_deg: v.step_deg,
            sections: v.sections,
            core_over_chord75: v.core_over_chord75,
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
            core_over_chord75: self.core_over_chord75,
            ..VortexOptions::default()
        }
    }
}

/// Where the full confirm is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ConfirmProgress {
    /// Revolutions simulated [-].
    pub revolution: usize,
    /// The revolution budget [-].
    pub revolutions: usize,
    /// Relative change of the revolution-mean thrust over the last revolution (NaN, serialised
    /// null, until the wake has reached its full length) [-].
    #[schema(value_type = Option<f64>)]
    #[serde(deserialize_with = "nan_when_null")]
    pub change: f64,
    /// Refinement round of the simulation (1: at the fast optimum); null without refinement [-].
    pub round: Option<usize>,
}

/// A number written as null when NaN (serde_json's way) read back as NaN.
fn nan_when_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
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
        .map_err(|e| InputError::new("sector", e.to_string()))?;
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
pub(super) fn confirm_full(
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
    let outcome = simulate_full(&mut sim, None, hooks)?;
    let point = FullPoint::of(subject, solved, indices, phases_rad, &outcome)?;
    let stopped = matches!(outcome.termination, vortex::SimulationEnd::Stopped { .. });
    let isolated = if stopped { None } else { isolated_rotors(subject, options)? };
    confirmation(solved, indices, phases_rad, fast_db, options, &outcome, &point, isolated.as_ref())
}

/// The isolated free-wake rotors simulated with `options` (the confirm's), each at its trim state:
/// `None` when the fast model's loads already are they (`Subject::fast_vortex`).
pub(super) fn isolated_rotors(
    subject: &Subject,
    options: VortexOptions,
) -> Result<Option<Configuration>, PipelineError> {
    if subject.fast_vortex == Some(options) {
        return Ok(None);
    }
    Ok(Some(simulate::isolated_configuration(subject.case, subject.config, subject.trim, options)?))
}

/// Runs `sim` (from its impulsive start, or on from a restart) until periodic or its budget;
/// `hooks.cancel` stops it between revolutions, `hooks.on_confirm` hears every revolution with
/// the refinement `round`.
pub(super) fn simulate_full(
    sim: &mut Simulation,
    round: Option<usize>,
    hooks: &mut Hooks,
) -> Result<SimulationOutcome, PipelineError> {
    let revolutions = sim.options().max_revolutions;
    let cancel = hooks.cancel;
    let on_confirm = &mut *hooks.on_confirm;
    Ok(sim
        .run_until(&mut |revolution, change| {
            on_confirm(&ConfirmProgress { revolution, revolutions, change, round });
            !cancel.is_some_and(|c| c.load(Ordering::Relaxed))
        })
        .map_err(SimulateError::from)?)
}

/// The loads-corrected fast model: the fast configuration `config` with every rotor's loads from
/// the full simulation `outcome` (interaction included), its fields on the grid of `solved` with
/// the same field options. FW-H being linear, at the simulated phases it is the full model exactly;
/// at other phases it shifts each rotor's simulated loads rigidly with its phase.
pub fn corrected_model(
    config: &Configuration,
    solved: &SolvedGrid,
    outcome: &SimulationOutcome,
) -> Result<SolvedGrid, PipelineError> {
    corrected_model_of_loads(config, solved, outcome.loads())
}

/// [`corrected_model`] from the loads alone (a refinement round's checkpoint).
pub(super) fn corrected_model_of_loads(
    config: &Configuration,
    solved: &SolvedGrid,
    loads: Vec<crate::aero::BladeLoads>,
) -> Result<SolvedGrid, PipelineError> {
    if loads.len() != config.rotors() {
        return Err(SimulateError::RotorCount { simulated: loads.len(), placed: config.rotors() }.into());
    }
    let full = Configuration { loads, ..config.clone() };
    let fields = full.fields(&solved.grid, solved.options, &FieldCache::default(), &|_, _| {})?;
    SolvedGrid::from_fields(solved.spec, solved.grid.clone(), solved.options, fields)
}

/// The full model at one phase vector: its own fields on the solved grid (the loads-corrected fast
/// model, which equals the full model at these phases because FW-H is linear) and its levels there.
pub(super) struct FullPoint {
    /// The simulated loads' fields on the grid of `solved`, with their evaluator.
    pub(super) corrected: SolvedGrid,
    /// OASPL at every observer at the simulated phases [dB].
    pub(super) map_db: Vec<f64>,
    /// Sector mean at the simulated phases [dB].
    pub(super) sector_mean_db: f64,
    /// Sector mean with the same loads unsynchronised [dB].
    pub(super) baseline_db: f64,
}

impl FullPoint {
    pub(super) fn of(
        subject: &Subject,
        solved: &SolvedGrid,
        indices: &[usize],
        phases_rad: &[f64],
        outcome: &SimulationOutcome,
    ) -> Result<FullPoint, PipelineError> {
        FullPoint::at(corrected_model(subject.config, solved, outcome)?, indices, phases_rad)
    }

    /// The corrected model's levels at the phases it was built from.
    pub(super) fn at(corrected: SolvedGrid, indices: &[usize], phases_rad: &[f64]) -> Result<FullPoint, PipelineError> {
        let map_db = corrected.evaluator.levels_db(phases_rad, Weighting::Flat)?;
        let sector = corrected.evaluator.restrict(indices);
        Ok(FullPoint {
            sector_mean_db: sector.mean_level_db(phases_rad, &mut Scratch::default())?,
            baseline_db: sector.baseline_mean_level_db(),
            map_db,
            corrected,
        })
    }
}

/// The confirmation of the fast value `fast_db` at `phases_rad` by the full simulation `outcome`
/// (its levels `point`), with the isolated free-wake rotors superposed beside it: `isolated`
/// ([`isolated_rotors`]; `None` with a fast model that is they, then `fast_db` is their value), none
/// after a stopped simulation.
#[allow(clippy::too_many_arguments)]
pub(super) fn confirmation(
    solved: &SolvedGrid,
    indices: &[usize],
    phases_rad: &[f64],
    fast_db: f64,
    options: VortexOptions,
    outcome: &SimulationOutcome,
    point: &FullPoint,
    isolated: Option<&Configuration>,
) -> Result<Confirmation, PipelineError> {
    let full_db = point.sector_mean_db;
    let fast_map = solved.evaluator.levels_db(phases_rad, Weighting::Flat)?;
    let difference: Vec<f64> = point.map_db.iter().zip(&fast_map).map(|(a, b)| a - b).collect();
    let in_sector: Vec<f64> = indices.iter().map(|&i| difference[i]).collect();
    let stopped = matches!(outcome.termination, vortex::SimulationEnd::Stopped { .. });
    let isolated = match isolated {
        _ if stopped => None,
        None => Some(fast_db),
        Some(isolated) => {
            Some(simulate::levels(isolated, &solved.grid, indices, phases_rad, solved.options)?.sector_mean_db)
        }
    };
    let (reason, revolutions, change) = outcome.termination.parts();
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
            baseline_sector_mean_oaspl_db: point.baseline_db,
            reduction_db: point.baseline_db - full_db,
        }),
    })
}
