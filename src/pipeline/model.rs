//! The fast model: trim and the isolated solution of every rotor, and the choice of single-rotor
//! solutions it superposes.

use super::*;
use crate::aero::Bemt;
use crate::aero::vortex::VortexOptions;
use crate::case::vehicle::Case;
use crate::phasing::Configuration;
use crate::simulate::{self};
use crate::trim::TrimResult;

/// Trim (rigs: fixed pitch) and the isolated solution of every rotor, with the fast rotor model.
pub fn solve(case: &Case) -> Result<(Configuration, TrimResult), PipelineError> {
    Ok(Configuration::from_case(case, &Bemt { options: case.model })?)
}

spelled_enum! {
/// The single-rotor solutions the fast model superposes.
#[derive(Default, utoipa::ToSchema)]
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
}

impl FastRotorModel {
    /// The model's name (`bemt` or `vortex`).
    pub fn name(self) -> &'static str {
        self.into()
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

/// The fast configuration a solution superposes and its trim state: [`solve`], then the rotor
/// model's loads (`vortex`: every rotor simulated alone with `VortexOptions::default()`, so a
/// solution does not depend on the options of any confirm that uses it).
pub fn fast_configuration(
    case: &Case,
    rotor_model: FastRotorModel,
) -> Result<(Configuration, TrimResult), PipelineError> {
    let (bemt, trim) = solve(case)?;
    let config = rotor_model.configuration(case, &bemt, &trim, VortexOptions::default())?;
    Ok((config, trim))
}
