//! The JSON input of `rotorphase fwh`: prescribed blade loads on one rotor, observers, resolution.

use super::FwhInputError;
use crate::acoustics::propagation::{Absorption, Ground};
use crate::acoustics::received::Propagation;
use crate::acoustics::{
    BladeSections, CompactRotor, FwhProblem, Medium, Observer, ObserverTime, Rotation, RotorMotion, SectionLoads,
};
use nalgebra::Vector3;
use serde::Deserialize;
use serde_json::Value;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FwhFile {
    medium: MediumFile,
    rotor: RotorFile,
    observers: Vec<ObserverFile>,
    source_samples_per_revolution: usize,
    observer_time: Option<ObserverTimeFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MediumFile {
    density_kg_m3: f64,
    speed_of_sound_m_s: f64,
    absorption: Option<Absorption>,
    ground: Option<Ground>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RotorFile {
    blades: usize,
    rpm: f64,
    rotation: Rotation,
    axis: [f64; 3],
    azimuth_zero: [f64; 3],
    blade1_azimuth_deg: f64,
    hub_m: [f64; 3],
    velocity_m_s: [f64; 3],
    sections: SectionsFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SectionsFile {
    radius_m: Vec<f64>,
    span_m: Vec<f64>,
    area_m2: Vec<f64>,
    thrust_per_span_n_m: Value,
    drag_per_span_n_m: Value,
    load_azimuth_deg: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObserverFile {
    position_m: [f64; 3],
    moves_with_rotor: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObserverTimeFile {
    start_s: f64,
    duration_s: f64,
    samples: usize,
}

/// A validated `fwh` input: the solver's problem plus what the report echoes back.
#[derive(Debug, Clone, PartialEq)]
pub struct FwhInput {
    /// The validated problem, in SI units and radians.
    pub problem: FwhProblem,
    /// Per observer, in order: whether it translates with the hub (else it is fixed in the medium).
    pub moves_with_rotor: Vec<bool>,
    /// `medium.absorption` and `medium.ground` (absent: free field, lossless air).
    pub propagation: Propagation,
}

/// Parses and validates the JSON text of an `fwh` input.
pub fn parse(text: &str) -> Result<FwhInput, FwhInputError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let file: FwhFile = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { "input".to_string() } else { path };
        FwhInputError::new(field, e.into_inner().to_string())
    })?;
    validate(file)
}

fn positive(field: &str, value: f64) -> Result<f64, FwhInputError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(FwhInputError::new(field, format!("must be positive, got {value}")))
    }
}

fn vector(field: &str, v: [f64; 3]) -> Result<Vector3<f64>, FwhInputError> {
    let v = Vector3::from(v);
    if v.iter().all(|x| x.is_finite()) { Ok(v) } else { Err(FwhInputError::new(field, "components must be finite")) }
}

fn unit(field: &str, v: Vector3<f64>) -> Result<Vector3<f64>, FwhInputError> {
    let norm = v.norm();
    if norm > 1e-12 { Ok(v / norm) } else { Err(FwhInputError::new(field, "must not be the zero vector")) }
}

fn per_section(field: &str, values: &[f64], sections: usize, allow_zero: bool) -> Result<Vec<f64>, FwhInputError> {
    if values.len() != sections {
        return Err(FwhInputError::new(
            field,
            format!("{} values, expected {sections} (one per radius_m)", values.len()),
        ));
    }
    for (i, &v) in values.iter().enumerate() {
        let ok = v.is_finite() && (v > 0.0 || (allow_zero && v == 0.0));
        if !ok {
            let need = if allow_zero { "non-negative" } else { "positive" };
            return Err(FwhInputError::new(format!("{field}[{i}]"), format!("must be {need}, got {v}")));
        }
    }
    Ok(values.to_vec())
}

fn number_row(field: &str, value: &Value, len: usize) -> Result<Vec<f64>, FwhInputError> {
    let items =
        value.as_array().ok_or_else(|| FwhInputError::new(field, format!("expected an array of {len} numbers")))?;
    if items.len() != len {
        return Err(FwhInputError::new(field, format!("{} values, expected {len}", items.len())));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, v)| v.as_f64().ok_or_else(|| FwhInputError::new(format!("{field}[{i}]"), "expected a number")))
        .collect()
}

fn load_table(field: &str, value: &Value, rows: usize, sections: usize) -> Result<Vec<Vec<f64>>, FwhInputError> {
    let items = value.as_array().ok_or_else(|| {
        FwhInputError::new(field, format!("expected {rows} rows (one per load_azimuth_deg) of {sections} numbers"))
    })?;
    if items.len() != rows {
        return Err(FwhInputError::new(
            field,
            format!("{} rows, expected {rows} (one per load_azimuth_deg)", items.len()),
        ));
    }
    items.iter().enumerate().map(|(i, row)| number_row(&format!("{field}[{i}]"), row, sections)).collect()
}

fn validate(file: FwhFile) -> Result<FwhInput, FwhInputError> {
    let medium = Medium {
        density_kg_m3: positive("medium.density_kg_m3", file.medium.density_kg_m3)?,
        speed_of_sound_m_s: positive("medium.speed_of_sound_m_s", file.medium.speed_of_sound_m_s)?,
    };
    if let Some(a) = &file.medium.absorption {
        a.validate().map_err(|e| FwhInputError::new("medium.absorption", e.to_string()))?;
    }
    if let Some(g) = &file.medium.ground {
        g.validate().map_err(|e| FwhInputError::new("medium.ground", e.to_string()))?;
    }
    let propagation = Propagation { absorption: file.medium.absorption, ground: file.medium.ground };
    let r = &file.rotor;
    if r.blades == 0 {
        return Err(FwhInputError::new("rotor.blades", "must be at least 1"));
    }
    let rpm = positive("rotor.rpm", r.rpm)?;
    let axis = unit("rotor.axis", vector("rotor.axis", r.axis)?)?;
    let zero = vector("rotor.azimuth_zero", r.azimuth_zero)?;
    let azimuth_zero = unit("rotor.azimuth_zero", zero - axis * zero.dot(&axis))
        .map_err(|_| FwhInputError::new("rotor.azimuth_zero", "must not be parallel to rotor.axis"))?;
    if !r.blade1_azimuth_deg.is_finite() {
        return Err(FwhInputError::new("rotor.blade1_azimuth_deg", "must be finite"));
    }
    let motion = RotorMotion {
        blades: r.blades,
        omega_rad_s: rpm * std::f64::consts::TAU / 60.0,
        rotation: r.rotation,
        axis,
        azimuth_zero,
        blade1_azimuth_rad: r.blade1_azimuth_deg.to_radians(),
        hub_m: vector("rotor.hub_m", r.hub_m)?,
        velocity_m_s: vector("rotor.velocity_m_s", r.velocity_m_s)?,
    };
    if motion.velocity_m_s.norm() >= medium.speed_of_sound_m_s {
        return Err(FwhInputError::new("rotor.velocity_m_s", "must be below the speed of sound"));
    }

    let s = &r.sections;
    let n = s.radius_m.len();
    if n == 0 {
        return Err(FwhInputError::new("rotor.sections.radius_m", "needs at least one section"));
    }
    let sections = BladeSections {
        radius_m: per_section("rotor.sections.radius_m", &s.radius_m, n, false)?,
        span_m: per_section("rotor.sections.span_m", &s.span_m, n, false)?,
        area_m2: per_section("rotor.sections.area_m2", &s.area_m2, n, true)?,
    };
    let thrust_field = "rotor.sections.thrust_per_span_n_m";
    let drag_field = "rotor.sections.drag_per_span_n_m";
    let loads = match &s.load_azimuth_deg {
        None => SectionLoads::Constant {
            thrust_per_span_n_m: number_row(thrust_field, &s.thrust_per_span_n_m, n)?,
            drag_per_span_n_m: number_row(drag_field, &s.drag_per_span_n_m, n)?,
        },
        Some(azimuth_deg) => {
            let field = "rotor.sections.load_azimuth_deg";
            if azimuth_deg.len() < 3 {
                return Err(FwhInputError::new(field, "needs at least 3 azimuths"));
            }
            if azimuth_deg.windows(2).any(|w| w[1] <= w[0])
                || azimuth_deg[azimuth_deg.len() - 1] - azimuth_deg[0] >= 360.0
            {
                return Err(FwhInputError::new(field, "must increase strictly and span less than 360°"));
            }
            SectionLoads::Tabulated {
                azimuth_rad: azimuth_deg.iter().map(|a| a.to_radians()).collect(),
                thrust_per_span_n_m: load_table(thrust_field, &s.thrust_per_span_n_m, azimuth_deg.len(), n)?,
                drag_per_span_n_m: load_table(drag_field, &s.drag_per_span_n_m, azimuth_deg.len(), n)?,
            }
        }
    };

    if file.observers.is_empty() {
        return Err(FwhInputError::new("observers", "needs at least one observer"));
    }
    let observers = file
        .observers
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let position_m = vector(&format!("observers[{i}].position_m"), o.position_m)?;
            let velocity_m_s = if o.moves_with_rotor { motion.velocity_m_s } else { Vector3::zeros() };
            Ok(Observer { position_m, velocity_m_s })
        })
        .collect::<Result<Vec<_>, FwhInputError>>()?;
    if file.source_samples_per_revolution < 8 {
        return Err(FwhInputError::new("source_samples_per_revolution", "must be at least 8"));
    }
    let observer_time = match &file.observer_time {
        None => None,
        Some(w) => {
            if !w.start_s.is_finite() {
                return Err(FwhInputError::new("observer_time.start_s", "must be finite"));
            }
            if w.samples < 2 {
                return Err(FwhInputError::new("observer_time.samples", "must be at least 2"));
            }
            Some(ObserverTime {
                start_s: w.start_s,
                duration_s: positive("observer_time.duration_s", w.duration_s)?,
                samples: w.samples,
            })
        }
    };
    let moves_with_rotor = file.observers.iter().map(|o| o.moves_with_rotor).collect();
    let rotor = CompactRotor { motion, sections, loads };
    rotor.validate().map_err(|e| FwhInputError::new("rotor", e.to_string()))?;
    Ok(FwhInput {
        problem: FwhProblem {
            medium,
            rotors: vec![rotor],
            observers,
            source_samples_per_revolution: file.source_samples_per_revolution,
            observer_time,
        },
        moves_with_rotor,
        propagation,
    })
}
