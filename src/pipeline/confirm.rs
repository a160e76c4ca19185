//! The confirm step: the best phases re-evaluated by the full simulation or the direct FW-H.

use super::*;
use crate::acoustics::ObserverGrid;
use crate::aero::vortex::{self, VortexOptions};
use crate::phasing::{self, Configuration, Weighting};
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
    let stopped = matches!(outcome.termination, vortex::SimulationEnd::Stopped { .. });
    let isolated = if stopped {
        None
    } else if subject.fast_vortex == Some(options) {
        Some(fast_db)
    } else {
        let isolated = simulate::isolated_configuration(subject.case, subject.config, subject.trim, options)?;
        Some(simulate::levels(&isolated, &solved.grid, indices, phases_rad, solved.options)?.sector_mean_db)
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
            baseline_sector_mean_oaspl_db: full_levels.sector_baseline_db,
            reduction_db: full_levels.sector_baseline_db - full_db,
        }),
    })
}
