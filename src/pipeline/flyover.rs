//! A flyover and a listening record as requests: the raw request (serde, defaults as constants),
//! its validation, and the one computation the command line and the service share.

use super::*;
use crate::acoustics::received::Propagation;
use crate::phasing::flyover::{
    FlyoverField, FlyoverGeometry, FlyoverPoint, PhaseSchedule, ScheduleSearch, optimise_schedule,
};
use crate::phasing::{Configuration, FieldOptions, wrapped_deg};
use request::{InputError, Layout, Limits};
use serde::{Deserialize, Serialize};

/// Path length of a flyover unless given [m].
pub const DEFAULT_LENGTH_M: f64 = 600.0;
/// Microphone spacing (and the vehicle's step) of a flyover unless given [m].
pub const DEFAULT_SPACING_M: f64 = 10.0;
/// Microphones either side of the track unless given [m].
pub const DEFAULT_HALF_WIDTH_M: f64 = 150.0;
/// Height of the vehicle above the microphones unless given: the thesis' ground plane [m].
pub const DEFAULT_HEIGHT_M: f64 = 150.0;
/// Highest pass above the microphones [m].
pub const MAX_HEIGHT_M: f64 = 10_000.0;
/// Segments of an optimised schedule unless given [-].
pub const DEFAULT_SEGMENTS: usize = 6;
/// Most segments of a schedule [-].
pub const MAX_SEGMENTS: usize = 32;

/// A schedule as a request spells it: boundaries along the path and one phase vector per segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ScheduleSpec {
    /// Positions along the path where the phases change, increasing inside (0, length) [m].
    pub boundaries_m: Vec<f64>,
    /// One phase vector [deg] per segment, `boundaries_m` + 1 of them.
    pub phases_deg: Vec<Vec<f64>>,
}

/// A fixed ground area (a school, a hospital): a disc on the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AreaSpec {
    /// Centre along the track, the path starting at 0 [m].
    pub x_m: f64,
    /// Centre across the track, positive left [m].
    pub y_m: f64,
    /// Radius [m].
    pub radius_m: f64,
}

/// A straight level pass of the vehicle at its trimmed state over microphones on the ground.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FlyoverRequest {
    /// Constant phases [deg], one per rotor (default: all 0); not with `schedule`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phases_deg: Option<Vec<f64>>,
    /// Phases as a function of the position along the path; not with `phases_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<ScheduleSpec>,
    /// Path length from x = 0 [m], a multiple of `spacing_m` (default 600).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// Microphone spacing and the vehicle's step [m], 1 to 50 (default 10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing_m: Option<f64>,
    /// Microphones from −half_width to +half_width across the track [m] (default 150).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_width_m: Option<f64>,
    /// Height of the vehicle centre above the microphones [m], 1 to 10 000 (default 150, the
    /// thesis' plane). A case's ground stays at its `height_m` in the vehicle frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    /// A ground area whose mean SEL the report gives, and that `optimise_segments` minimises.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<AreaSpec>,
    /// Optimise a schedule of this many equal segments for the area's mean SEL (needs `area`),
    /// beside the best constant phases; the report's points are then the schedule's.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "request::integer")]
    #[schema(minimum = 1, maximum = 32)]
    pub optimise_segments: Option<u32>,
    /// Seed of the schedule search's random starts (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "request::integer")]
    pub seed: Option<u64>,
}

/// A validated [`FlyoverRequest`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidFlyover {
    /// Path and microphones.
    pub geometry: FlyoverGeometry,
    /// The schedule to evaluate (constant phases are one segment).
    pub schedule: PhaseSchedule,
    /// The area, if any.
    pub area: Option<AreaSpec>,
    /// The schedule search, if asked for.
    pub search: Option<ScheduleSearch>,
}

impl FlyoverRequest {
    /// Defaults, counts and ranges against the case's `layout` and `limits`.
    pub fn validate(&self, layout: Layout, limits: &Limits) -> Result<ValidFlyover, InputError> {
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(v) } else { Err(InputError::new(field, format!("{v} must be positive"))) }
        };
        let spacing_m = positive("spacing_m", self.spacing_m.unwrap_or(DEFAULT_SPACING_M))?;
        if !(1.0..=50.0).contains(&spacing_m) {
            return Err(InputError::new("spacing_m", format!("{spacing_m} m outside 1 to 50 m")));
        }
        let height_m = positive("height_m", self.height_m.unwrap_or(DEFAULT_HEIGHT_M))?;
        if !(1.0..=MAX_HEIGHT_M).contains(&height_m) {
            return Err(InputError::new("height_m", format!("{height_m} m outside 1 to {MAX_HEIGHT_M} m")));
        }
        let geometry = FlyoverGeometry {
            height_m,
            length_m: positive("length_m", self.length_m.unwrap_or(DEFAULT_LENGTH_M))?,
            spacing_m,
            half_width_m: self.half_width_m.unwrap_or(DEFAULT_HALF_WIDTH_M),
        };
        if let Some(problem) = geometry.problem() {
            return Err(InputError::new("spacing_m", problem));
        }
        let strip = (2.0 * geometry.length_m / spacing_m + 1.0) * (2.0 * geometry.half_width_m / spacing_m + 1.0);
        if strip > limits.max_flyover_points as f64 {
            return Err(InputError::new(
                "spacing_m",
                format!(
                    "{strip} relative positions to compute: at most {} (coarsen spacing_m)",
                    limits.max_flyover_points
                ),
            ));
        }
        let phases = |field: &str, p: &[f64]| {
            if p.len() != layout.rotors || p.iter().any(|v| !v.is_finite()) {
                return Err(InputError::new(
                    field,
                    format!("{} finite phases needed, {} given", layout.rotors, p.len()),
                ));
            }
            Ok(p.iter().map(|d| d.to_radians()).collect::<Vec<f64>>())
        };
        let schedule = match (&self.phases_deg, &self.schedule) {
            (Some(_), Some(_)) => return Err(InputError::new("schedule", "give phases_deg or a schedule, not both")),
            (Some(p), None) => PhaseSchedule::constant(phases("phases_deg", p)?),
            (None, None) => PhaseSchedule::constant(vec![0.0; layout.rotors]),
            (None, Some(s)) => {
                let phases_rad = s
                    .phases_deg
                    .iter()
                    .enumerate()
                    .map(|(k, p)| phases(&format!("schedule.phases_deg[{k}]"), p))
                    .collect::<Result<Vec<_>, _>>()?;
                let schedule = PhaseSchedule { boundaries_m: s.boundaries_m.clone(), phases_rad };
                if schedule.phases_rad.len() > MAX_SEGMENTS {
                    return Err(InputError::new("schedule", format!("at most {MAX_SEGMENTS} segments")));
                }
                if let Err(e) = schedule.check(layout.rotors, geometry.length_m) {
                    return Err(InputError::new("schedule", e.to_string()));
                }
                schedule
            }
        };
        if let Some(a) = &self.area
            && !(a.x_m.is_finite() && a.y_m.is_finite() && a.radius_m.is_finite() && a.radius_m > 0.0)
        {
            return Err(InputError::new("area", "centre finite, radius positive"));
        }
        let search = match self.optimise_segments {
            None => None,
            Some(n) => {
                let n = n as usize;
                if self.area.is_none() {
                    return Err(InputError::new("optimise_segments", "needs an area whose mean SEL to minimise"));
                }
                if !(1..=MAX_SEGMENTS).contains(&n) {
                    return Err(InputError::new("optimise_segments", format!("{n} outside 1 to {MAX_SEGMENTS}")));
                }
                if layout.rotors < 2 {
                    return Err(InputError::new("optimise_segments", "a schedule needs at least two rotors"));
                }
                if self.phases_deg.is_some() || self.schedule.is_some() {
                    return Err(InputError::new("optimise_segments", "the search chooses the phases: give none"));
                }
                Some(ScheduleSearch {
                    segments: n,
                    seed: self.seed.unwrap_or(request::DEFAULT_SEED),
                    ..ScheduleSearch::default()
                })
            }
        };
        Ok(ValidFlyover { geometry, schedule, area: self.area, search })
    }
}

/// A schedule as reported: boundaries and phases in degrees (wrapped, SPEC §1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ScheduleReport {
    /// Positions along the path where the phases change [m].
    pub boundaries_m: Vec<f64>,
    /// One phase vector per segment [deg].
    pub phases_deg: Vec<Vec<f64>>,
}

impl ScheduleReport {
    fn of(schedule: &PhaseSchedule, blades: usize) -> ScheduleReport {
        ScheduleReport {
            boundaries_m: schedule.boundaries_m.clone(),
            phases_deg: schedule.phases_rad.iter().map(|p| wrapped_deg(p, blades)).collect(),
        }
    }
}

/// The area's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct AreaReport {
    /// The area asked for.
    pub area: AreaSpec,
    /// Microphones inside it [-].
    pub microphones: usize,
    /// Mean SEL over them with the report's phases [dB(A)].
    pub mean_sel_db: f64,
    /// Mean SEL over them unsynchronised [dB(A)].
    pub unsynchronised_mean_sel_db: f64,
    /// Largest LAmax among them [dB(A)].
    pub max_lamax_db: f64,
}

/// What the schedule search found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ScheduleOptimisation {
    /// Equal segments of the schedule [-].
    pub segments: usize,
    /// Seed of the random starts.
    pub seed: u64,
    /// The best constant phases found [deg].
    pub constant_phases_deg: Vec<f64>,
    /// Their mean SEL over the area [dB(A)].
    pub constant_mean_sel_db: f64,
    /// The best schedule's mean SEL over the area (never above the constant phases') [dB(A)].
    pub scheduled_mean_sel_db: f64,
    /// Unsynchronised mean SEL over the area [dB(A)].
    pub unsynchronised_mean_sel_db: f64,
    /// Scheduled minus constant [dB].
    pub schedule_gain_db: f64,
    /// Strip evaluations the search made [-].
    pub evaluations: usize,
    /// The constant phases' points, beside the schedule's (`points`).
    pub constant_points: Vec<FlyoverPoint>,
}

/// The answer to a [`FlyoverRequest`].
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct FlyoverReport {
    /// Solution the fields were computed from.
    pub solution_id: String,
    /// Case name.
    pub case: String,
    /// Flight speed along the track [m/s].
    pub speed_m_s: f64,
    /// Height of the vehicle centre above the microphones [m].
    pub height_m: f64,
    /// Path length from x = 0 [m].
    pub length_m: f64,
    /// Microphone spacing and the vehicle's step [m].
    pub spacing_m: f64,
    /// Microphones from −half_width to +half_width across the track [m].
    pub half_width_m: f64,
    /// Absorption and ground applied (empty: free field, lossless air).
    pub propagation: Propagation,
    /// Kept BPF harmonics [-].
    pub bpf_harmonics: usize,
    /// Levels are A-weighted at each harmonic's received (Doppler-shifted) frequency; no time
    /// weighting (the quasi-steady level).
    pub weighting: String,
    /// The schedule the points are for (constant phases: one segment).
    pub schedule: ScheduleReport,
    /// Every microphone's LAmax, SEL and 10 dB-down duration, x-major.
    pub points: Vec<FlyoverPoint>,
    /// The same unsynchronised (the rotors' mean squares added).
    pub unsynchronised_points: Vec<FlyoverPoint>,
    /// The area's figures, when one was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub area: Option<AreaReport>,
    /// The schedule search, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimisation: Option<ScheduleOptimisation>,
    /// Largest truncation loss of the kept harmonics at any strip point [-].
    pub truncation_loss: f64,
}

/// The flyover of `config` as `valid` asks: the strip fields, then the schedule (searched when
/// asked) and every microphone's metrics; `progress(done, total)` per rotor field.
pub fn flyover(
    solution_id: &str,
    case_name: &str,
    config: &Configuration,
    options: FieldOptions,
    valid: &ValidFlyover,
    progress: &dyn Fn(usize, usize),
) -> Result<FlyoverReport, PipelineError> {
    let field = FlyoverField::build(config, valid.geometry, options, true, progress)?;
    let blades = config.blades();
    let area_mics = valid.area.map(|a| field.area(a.x_m, a.y_m, a.radius_m));
    if area_mics.as_ref().is_some_and(|m| m.is_empty()) {
        return Err(InputError::new("area", "no microphone lies in it").into());
    }
    let (schedule, optimisation) = match (valid.search, &area_mics) {
        (Some(search), Some(mics)) => {
            let found = optimise_schedule(&field, mics, search)?;
            let constant_points = field.metrics(&PhaseSchedule::constant(found.constant_phases_rad.clone()))?;
            let report = ScheduleOptimisation {
                segments: search.segments,
                seed: search.seed,
                constant_phases_deg: wrapped_deg(&found.constant_phases_rad, blades),
                constant_mean_sel_db: found.constant_sel_db,
                scheduled_mean_sel_db: found.scheduled_sel_db,
                unsynchronised_mean_sel_db: found.unsynchronised_sel_db,
                schedule_gain_db: found.scheduled_sel_db - found.constant_sel_db,
                evaluations: found.evaluations,
                constant_points,
            };
            (found.schedule, Some(report))
        }
        _ => (valid.schedule.clone(), None),
    };
    let points = field.metrics(&schedule)?;
    let unsynchronised_points = field.unsynchronised_metrics();
    let area = match (valid.area, &area_mics) {
        (Some(area), Some(mics)) => {
            let mean = |p: &[FlyoverPoint]| mics.iter().map(|&i| p[i].sel_db).sum::<f64>() / mics.len() as f64;
            Some(AreaReport {
                area,
                microphones: mics.len(),
                mean_sel_db: mean(&points),
                unsynchronised_mean_sel_db: mean(&unsynchronised_points),
                max_lamax_db: mics.iter().map(|&i| points[i].lamax_db).fold(f64::NEG_INFINITY, f64::max),
            })
        }
        _ => None,
    };
    let g = valid.geometry;
    Ok(FlyoverReport {
        solution_id: solution_id.into(),
        case: case_name.into(),
        speed_m_s: field.speed_m_s,
        height_m: g.height_m,
        length_m: g.length_m,
        spacing_m: g.spacing_m,
        half_width_m: g.half_width_m,
        propagation: config.propagation,
        bpf_harmonics: options.bpf_harmonics,
        weighting: "A at the received frequency".into(),
        schedule: ScheduleReport::of(&schedule, blades),
        points,
        unsynchronised_points,
        area,
        optimisation,
        truncation_loss: field.evaluator.truncation_loss(),
    })
}
