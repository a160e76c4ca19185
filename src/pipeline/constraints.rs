//! Constraints of an optimisation and the second objective of a trade-off: what the request
//! spells (`max-outside:DELTA_DB`, `power:DELTA_DB`, `max-in:SECTOR:LEVEL_DB`; `pareto: SECTOR`),
//! how each becomes a [`PhaseConstraint`] on the solved fields, and what the report says of them.

use super::request::ValidSolution;
use super::*;
use crate::acoustics::Sector;
use crate::phasing::{PhaseConstraint, PhaseEvaluator, Weighting, level_db};
use serde::{Deserialize, Serialize};

/// A limit the returned phases must respect, as a job stores it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Constraint {
    /// The loudest observer of the grid outside the sector at most the unsynchronised loudest one
    /// plus `delta_db`: the noise pushed out of the sector may not make a new hot spot.
    MaxOutside {
        /// Allowance over the unsynchronised maximum outside the sector [dB].
        delta_db: f64,
    },
    /// The sound power through the solution's hemisphere at most the unsynchronised power plus
    /// `delta_db`.
    Power {
        /// Allowance over the unsynchronised sound power level [dB].
        delta_db: f64,
    },
    /// The loudest observer of a second sector at most `level_db`.
    MaxIn {
        /// The second sector, spelled as the `sector` field.
        sector: String,
        /// The limit [dB].
        level_db: f64,
    },
}

/// Largest allowance or limit magnitude accepted [dB].
const MAX_CONSTRAINT_DB: f64 = 200.0;

impl Constraint {
    /// `max-outside:DELTA_DB`, `power:DELTA_DB` or `max-in:SECTOR:LEVEL_DB` (SECTOR as the
    /// `sector` field spells it, a custom one with its colons).
    pub fn parse(text: &str) -> Result<Constraint, InputError> {
        let bad = |why: String| InputError::new("constraints", format!("`{text}`: {why}"));
        let number = |v: &str| -> Result<f64, InputError> {
            let x: f64 = v.trim().parse().map_err(|_| bad(format!("`{v}` is not a number")))?;
            if x.is_finite() && x.abs() <= MAX_CONSTRAINT_DB {
                Ok(x)
            } else {
                Err(bad(format!("{x} dB: expected −{MAX_CONSTRAINT_DB} to {MAX_CONSTRAINT_DB}")))
            }
        };
        let (kind, rest) = text
            .split_once(':')
            .ok_or_else(|| bad("expected max-outside:DELTA_DB, power:DELTA_DB or max-in:SECTOR:LEVEL_DB".into()))?;
        match kind {
            "max-outside" => Ok(Constraint::MaxOutside { delta_db: number(rest)? }),
            "power" => Ok(Constraint::Power { delta_db: number(rest)? }),
            "max-in" => {
                let (sector, level) =
                    rest.rsplit_once(':').ok_or_else(|| bad("expected max-in:SECTOR:LEVEL_DB".into()))?;
                parse_sector(sector).map_err(|e| bad(e.reason))?;
                Ok(Constraint::MaxIn { sector: sector.to_string(), level_db: number(level)? })
            }
            other => Err(bad(format!("unknown kind `{other}`: expected max-outside, power or max-in"))),
        }
    }

    /// The spelling [`Constraint::parse`] reads.
    pub fn spelled(&self) -> String {
        match self {
            Constraint::MaxOutside { delta_db } => format!("max-outside:{delta_db}"),
            Constraint::Power { delta_db } => format!("power:{delta_db}"),
            Constraint::MaxIn { sector, level_db } => format!("max-in:{sector}:{level_db}"),
        }
    }

    /// The kind's name as spelled.
    pub fn kind(&self) -> &'static str {
        match self {
            Constraint::MaxOutside { .. } => "max-outside",
            Constraint::Power { .. } => "power",
            Constraint::MaxIn { .. } => "max-in",
        }
    }

    /// Refuses a constraint the solution cannot evaluate (power without a hemisphere grid).
    pub fn check(&self, solution: &ValidSolution) -> Result<(), InputError> {
        if matches!(self, Constraint::Power { .. }) && !solution.grids.iter().any(|g| g.name() == "hemisphere") {
            return Err(InputError::new(
                "constraints",
                format!("`{}`: the sound power needs the solution's hemisphere grid (add it to grids)", self.spelled()),
            ));
        }
        Ok(())
    }
}

/// How a constraint stands at the returned phases, by direct evaluation of every observer it reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ConstraintReport {
    /// `max-outside`, `power` or `max-in`.
    pub kind: String,
    /// The constraint as spelled in the request.
    pub constraint: String,
    /// The limit: the loudest observer's level [dB] or the sound power level [dB re 1 pW].
    pub limit_db: f64,
    /// The quantity at the returned phases, same unit.
    pub value_db: f64,
    /// The quantity with unsynchronised rotors, same unit.
    pub baseline_db: f64,
    /// `value_db` ≤ `limit_db`.
    pub satisfied: bool,
    /// Observers the quantity reads.
    pub observers: usize,
    /// Of those, the ones that can reach the limit at some phases (the ones the search models).
    pub modelled_observers: usize,
}

/// A constraint set up on the solved fields: the search's [`PhaseConstraint`] and the exact
/// quantity for the report.
pub(super) struct Bound {
    pub(super) constraint: Constraint,
    pub(super) search: PhaseConstraint,
    /// Every observer read (unpruned).
    evaluator: PhaseEvaluator,
    /// Σ w·p² weights [W/Pa²] of a power; `None`: the loudest observer.
    weights: Option<Vec<f64>>,
    limit_db: f64,
    baseline_db: f64,
}

/// Sound power level of a power [dB re 1 pW].
fn power_level_db(power_w: f64) -> f64 {
    10.0 * (power_w.max(1e-300) / 1e-12).log10()
}

impl Bound {
    /// `constraint` on `grids` (the search's `search_grid` with the sector's `indices`).
    pub(super) fn new(
        constraint: &Constraint,
        grids: &[SolvedGrid],
        search_grid: &SolvedGrid,
        indices: &[usize],
        medium: crate::acoustics::Medium,
    ) -> Result<Bound, PipelineError> {
        let loudest = |e: PhaseEvaluator, limit: &dyn Fn(f64) -> f64| {
            let baseline_db = e.baseline_mean_square().iter().map(|&v| level_db(v)).fold(f64::NEG_INFINITY, f64::max);
            let limit_db = limit(baseline_db);
            Bound {
                constraint: constraint.clone(),
                search: PhaseConstraint::max_level(&e, limit_db),
                evaluator: e,
                weights: None,
                limit_db,
                baseline_db,
            }
        };
        Ok(match constraint {
            Constraint::MaxOutside { delta_db } => {
                let mut inside = vec![false; search_grid.grid.len()];
                indices.iter().for_each(|&i| inside[i] = true);
                let outside: Vec<usize> = (0..inside.len()).filter(|&i| !inside[i]).collect();
                if outside.is_empty() {
                    return Err(InputError::new(
                        "constraints",
                        "max-outside: every observer of the grid is in the sector",
                    )
                    .into());
                }
                loudest(search_grid.evaluator.restrict(&outside), &|b| b + delta_db)
            }
            Constraint::MaxIn { sector, level_db } => {
                let s: Sector = parse_sector(sector)?;
                let other =
                    search_grid.sector_indices(sector, &s).map_err(|e| InputError::new("constraints", e.reason))?;
                loudest(search_grid.evaluator.restrict(&other), &|_| *level_db)
            }
            Constraint::Power { delta_db } => {
                let hemisphere = grids
                    .iter()
                    .find(|g| g.spec.name() == "hemisphere")
                    .ok_or_else(|| InputError::new("constraints", "power: the solution has no hemisphere grid"))?;
                let rho_c = medium.density_kg_m3 * medium.speed_of_sound_m_s;
                let weights: Vec<f64> = hemisphere
                    .grid
                    .integration_weights()
                    .ok_or_else(|| InputError::new("constraints", "power: the hemisphere grid has no panels"))?
                    .into_iter()
                    .map(|a| a / rho_c)
                    .collect();
                let e = hemisphere.evaluator.clone();
                let baseline_w: f64 = weights.iter().zip(e.baseline_mean_square()).map(|(w, v)| w * v).sum();
                let baseline_db = power_level_db(baseline_w);
                let limit_db = baseline_db + delta_db;
                let limit_w = baseline_w * 10f64.powf(delta_db / 10.0);
                Bound {
                    constraint: constraint.clone(),
                    search: PhaseConstraint::weighted_sum(&e, weights.clone(), limit_w),
                    evaluator: e,
                    weights: Some(weights),
                    limit_db,
                    baseline_db,
                }
            }
        })
    }

    /// The constraint at `phases` [rad], every observer evaluated.
    pub(super) fn report(&self, phases: &[f64]) -> Result<ConstraintReport, PipelineError> {
        let ms = self.evaluator.mean_square(phases, Weighting::Flat)?;
        let value_db = match &self.weights {
            None => ms.iter().map(|&v| level_db(v)).fold(f64::NEG_INFINITY, f64::max),
            Some(w) => power_level_db(w.iter().zip(&ms).map(|(w, v)| w * v).sum()),
        };
        Ok(ConstraintReport {
            kind: self.constraint.kind().to_string(),
            constraint: self.constraint.spelled(),
            limit_db: self.limit_db,
            value_db,
            baseline_db: self.baseline_db,
            satisfied: value_db <= self.limit_db,
            observers: self.evaluator.observers(),
            modelled_observers: self.search.observers(),
        })
    }
}

/// One non-dominated point of a trade-off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ParetoPoint {
    /// Every rotor's phase, rotor 1 at 0 [deg].
    pub phases_deg: Vec<f64>,
    /// The objective on the sector, then on the `pareto` sector [dB].
    pub objectives_db: [f64; 2],
}

/// The trade-off between the sector and a second one: what the `pareto` points are measured on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ParetoReport {
    /// The second sector as requested.
    pub sector: String,
    /// Its observers.
    pub sector_observers: usize,
    /// Non-dominated points (feasible ones, with constraints) among the evaluations.
    pub points: usize,
    /// The unsynchronised value of each objective: the reference point of `hypervolume_db2` [dB].
    pub reference_db: [f64; 2],
    /// Area the points dominate below the reference [dB²].
    pub hypervolume_db2: f64,
}

/// The evaluator of the trade-off's second sector on the search grid.
pub(super) fn second_sector(solved: &SolvedGrid, sector_name: &str) -> Result<PhaseEvaluator, PipelineError> {
    let s = parse_sector(sector_name).map_err(|e| InputError::new("pareto", e.reason))?;
    let indices = solved.sector_indices(sector_name, &s).map_err(|e| InputError::new("pareto", e.reason))?;
    Ok(solved.evaluator.restrict(&indices))
}
