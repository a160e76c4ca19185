//! Observer grids by kind and resolution, sectors by name, and a configuration's rotor fields on
//! one grid with their evaluator.

use super::*;
use crate::acoustics::{HemisphereResolution, ObserverGrid, Sector};
use crate::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, RotorField};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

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
    pub fn parse(text: &str) -> Result<GridSpec, InputError> {
        let (kind, value) = match text.split_once(':') {
            Some((k, v)) => (
                k,
                Some(
                    v.trim()
                        .parse::<f64>()
                        .map_err(|_| InputError::new("grid", format!("`{text}`: `{v}` is not a number")))?,
                ),
            ),
            None => (text, None),
        };
        match kind {
            "ground" => Ok(GridSpec::Ground { spacing_m: value.unwrap_or(5.0) }),
            "hemisphere" => Ok(GridSpec::Hemisphere { step_deg: value.unwrap_or(5.0) }),
            _ => {
                Err(InputError::new("grid", format!("`{text}`: expected ground[:SPACING_M] or hemisphere[:STEP_DEG]")))
            }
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
    pub fn build(&self) -> Result<ObserverGrid, InputError> {
        match *self {
            GridSpec::Ground { spacing_m } => {
                if !(5.0..=150.0).contains(&spacing_m) {
                    return Err(InputError::new("grid", format!("ground: spacing_m {spacing_m} outside 5 to 150 m")));
                }
                ObserverGrid::ground(450.0, 300.0, 150.0, spacing_m).map_err(|e| InputError::new("grid", e.to_string()))
            }
            GridSpec::Hemisphere { step_deg } => {
                let rings = 90.0 / step_deg;
                if !(5.0..=45.0).contains(&step_deg) || (rings - rings.round()).abs() > 1e-9 {
                    return Err(InputError::new(
                        "grid",
                        format!("hemisphere: step_deg {step_deg} is not a divisor of 90 between 5 and 45"),
                    ));
                }
                let resolution = HemisphereResolution {
                    elevations: rings.round() as usize + 1,
                    azimuths: (360.0 / step_deg).round() as usize,
                };
                ObserverGrid::hemisphere(14.5, resolution).map_err(|e| InputError::new("grid", e.to_string()))
            }
        }
    }
}

/// `front`, `port`, `starboard`, or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M`.
pub fn parse_sector(spec: &str) -> Result<Sector, InputError> {
    if let Some(s) = Sector::named(spec) {
        return Ok(s);
    }
    let bad = || {
        InputError::new(
            "sector",
            format!("`{spec}`: expected front, port, starboard or custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M"),
        )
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

/// A configuration's rotor fields on one grid and their evaluator.
#[derive(Debug, Clone)]
pub struct SolvedGrid {
    /// The grid's kind and resolution.
    pub spec: GridSpec,
    /// The observers `spec` builds.
    pub grid: ObserverGrid,
    /// Kept harmonics and source sampling of the fields; a full confirm's loads use the same.
    pub options: FieldOptions,
    /// Every rotor's field on `grid`, in rotor order.
    pub fields: Vec<Arc<RotorField>>,
    /// The phase superposition of `fields` over the whole grid (restricted for a sector's mean).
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
            return Err(PipelineError::FieldsMismatch { grid: spec.name() });
        }
        let evaluator = PhaseEvaluator::new(&fields)?;
        Ok(SolvedGrid { spec, grid, options, fields, evaluator })
    }

    /// The observer indices of `sector`; an empty sector is refused.
    pub fn sector_indices(&self, sector_name: &str, sector: &Sector) -> Result<Vec<usize>, InputError> {
        let indices = sector.select(&self.grid);
        if indices.is_empty() {
            return Err(InputError::new(
                "sector",
                format!("{sector_name}: no observer of the {} grid lies in it", self.spec.name()),
            ));
        }
        Ok(indices)
    }
}
