//! Vehicle and rig case files (`cases/*.toml`): `CaseFile` mirrors the TOML, `Case` is validated.
//!
//! Units are in every key (`radius_m`, `speed_m_s`, `twist_deg`); angles are degrees in the file and
//! radians in `Case`. An unknown key, a missing key, a wrong type or an unusable value is a
//! `CaseError` that names the file, the key and its line.

use crate::aero::{BemtOptions, BladeLoads, OperatingPoint, PolarOptions, RotorModel, WakeInterference};
use crate::atmosphere::{self, Air};
use crate::geometry::{BladeStation, BladeTable, DragModel, Hub, Ring, RingSenses, Rotation, Rotor, Vehicle};
use crate::phasing::Propagation;
use crate::trim::{self, FlightCondition, TrimError, TrimOptions, TrimResult};
use nalgebra::Vector3;
use serde::Deserialize;
use std::path::Path;

/// Why a case file was not accepted, naming the file and, past reading, the key and its line.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The file could not be read ([`Case::load`]).
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file as named by the caller.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not TOML, or a key is unknown, missing or of the wrong type.
    #[error("{file}:{line}: key `{key}`: {message}")]
    Schema {
        /// The file as named by the caller.
        file: String,
        /// Dotted key path (`rig.rotor[1].hub_y_m`); `(syntax)` for a TOML syntax error.
        key: String,
        /// 1-based line of the key, else of its nearest enclosing table.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The file parses but a value is unusable or the values do not fit together.
    #[error("{file}:{line}: key `{key}`: {message}")]
    Invalid {
        /// The file as named by the caller.
        file: String,
        /// Dotted key path of the value blamed.
        key: String,
        /// 1-based line of the key, else of its nearest enclosing table.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// A validation failure of a parsed file: which key and why (the file and line are added by
/// `Case::parse`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("key `{key}`: {message}")]
pub struct InvalidKey {
    /// Dotted key path of the value blamed.
    pub key: String,
    /// What is wrong with it.
    pub message: String,
}

fn invalid(key: &str, message: impl std::fmt::Display) -> InvalidKey {
    InvalidKey { key: key.to_string(), message: message.to_string() }
}

// ---- raw file -------------------------------------------------------------------------------

/// A case file as written, one field per TOML table; either `[vehicle]` (with `[flight]`) or
/// `[rig]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    /// `[case]`: name and description.
    pub case: CaseSection,
    /// `[atmosphere]`: ISA altitude and temperature offset.
    pub atmosphere: AtmosphereSection,
    /// `[blade]`: the blade table and its NACA family.
    pub blade: BladeSection,
    /// `[rotor]`: size, blades, root cut-out, speed.
    pub rotor: RotorSection,
    /// `[flight]`: straight flight; vehicle cases only.
    pub flight: Option<FlightSection>,
    /// `[manoeuvre]`: climb, descent, turn or sideslip instead of straight level flight; vehicle
    /// cases only.
    pub manoeuvre: Option<ManoeuvreSection>,
    /// `[vehicle]`: layout, mass, drag and wake interference.
    pub vehicle: Option<VehicleSection>,
    /// `[rig]`: fixed-pitch rotors in hover at given hubs.
    pub rig: Option<RigSection>,
    /// `[trim]`: overrides of the trim settings; read for vehicle cases only.
    pub trim: Option<TrimSection>,
    /// `[model]`: overrides of the blade-element resolution.
    pub model: Option<ModelSection>,
}

/// `[case]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSection {
    /// Identifier of the case, echoed in reports.
    pub name: String,
    /// One line saying what the case is.
    pub description: String,
}

/// `[atmosphere]`: ISA with a temperature offset (SPEC §2).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AtmosphereSection {
    /// Altitude above mean sea level, −500 to 11000 [m].
    pub altitude_m: f64,
    /// Temperature offset ΔT from ISA [K].
    pub temperature_offset_k: f64,
    /// `[atmosphere.absorption]`: ISO 9613-1 absorption on every path to the ground grids
    /// (absent: lossless air).
    pub absorption: Option<crate::acoustics::propagation::Absorption>,
    /// `[atmosphere.ground]`: a flat ground at `height_m` in the vehicle's local horizontal frame
    /// (e.g. −151.2 for microphones 1.2 m up under the 150 m ground plane), hard or porous
    /// (absent: free field).
    pub ground: Option<crate::acoustics::propagation::Ground>,
}

/// `[blade]`: stations against r/R, one NACA 4-digit camber family.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeSection {
    /// Maximum camber over chord of every section (NACA first digit / 100) [-].
    pub naca_max_camber: f64,
    /// Chord fraction of the maximum camber (NACA second digit / 10) [-].
    pub naca_camber_position: f64,
    /// Pitch added to the whole twist, the stand-in geometry's calibration constant [deg].
    pub pitch_offset_deg: f64,
    /// Station radii over the tip radius, strictly increasing, the last 1 [-].
    pub r_over_radius: Vec<f64>,
    /// Chord over the tip radius at each station [-].
    pub chord_over_radius: Vec<f64>,
    /// Built-in twist at each station [deg].
    pub twist_deg: Vec<f64>,
    /// Thickness ratio t/c at each station [-].
    pub thickness_over_chord: Vec<f64>,
}

/// `[rotor]`: the rotor every hub carries.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorSection {
    /// Tip radius [m].
    pub radius_m: f64,
    /// Blades per rotor [-].
    pub blade_count: usize,
    /// Inner end of the lifting blade over the tip radius [-].
    pub root_cutout_over_radius: f64,
    /// Exactly one of `tip_speed_m_s` and `speed_rpm`.
    pub tip_speed_m_s: Option<f64>,
    /// Shaft speed, the alternative to `tip_speed_m_s` [rpm].
    pub speed_rpm: Option<f64>,
}

/// `[flight]`: steady straight flight, along +x when level.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlightSection {
    /// True airspeed along the flight path, 0 to half the tip speed [m/s].
    pub speed_m_s: f64,
}

/// `[manoeuvre]`: how the steady flight departs from level.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManoeuvreSection {
    /// Flight-path angle γ above the horizontal, −90° to 90°: positive climbing, negative
    /// descending, ±90° vertical (default 0, level) [deg].
    pub flight_path_angle_deg: Option<f64>,
    /// Bank angle μ of a steady coordinated level turn, about the flight path, above −60° and
    /// below 60°: positive right side down, turning right (default 0, straight). Needs a speed,
    /// level flight and a turn radius V²/(g·tan μ) of at least twice the hub circle's [deg].
    pub bank_angle_deg: Option<f64>,
    /// Sideslip β, the body yawed from the flight path, −30° to 30°: positive nose left, the air
    /// from the right (default 0). Needs a speed and level flight [deg].
    pub sideslip_deg: Option<f64>,
}

/// `[vehicle]`: a multirotor layout, a regular polygon of SPEC §1/§3 (`rotor_count` and
/// `adjacent_hub_distance_m`) or `[vehicle.layout]` rings, and its airframe.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSection {
    /// Number of rotors of the regular layout, even, 4 to 32; not with `[vehicle.layout]` [-].
    pub rotor_count: Option<usize>,
    /// Take-off mass [kg].
    pub mass_kg: f64,
    /// Distance between neighbouring hubs of the regular layout, more than one rotor diameter;
    /// not with `[vehicle.layout]` [m].
    pub adjacent_hub_distance_m: Option<f64>,
    /// Height of the rotor plane above the centre of gravity (of the first ring's for
    /// `[vehicle.layout]`) [m].
    pub rotor_plane_height_m: f64,
    /// Fuselage flat-plate area per rotor; the fuselage's is this × the rotor count [m²].
    pub fuselage_area_per_rotor_m2: f64,
    /// Depth of the fuselage centre of pressure below the centre of gravity [m].
    pub fuselage_cp_below_cg_m: f64,
    /// Boom flat-plate area per metre of boom; total boom length = the sum of the hubs' distances
    /// from the centre, one boom per hub (rotor count × polygon radius for the regular layout)
    /// [m²/m].
    pub boom_area_per_length_m: f64,
    /// κ of `aero::interference` [-].
    pub wake_far_downwash_factor: f64,
    /// `[vehicle.layout]`: rings of hubs instead of the regular polygon.
    pub layout: Option<LayoutSection>,
}

/// What `[vehicle.layout]` describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LayoutKind {
    /// One or two concentric rings of hubs (`geometry::Vehicle::rings`).
    Rings,
}

/// `[vehicle.layout]`: one or two concentric rings of hubs, numbered ring by ring in file order,
/// each clockwise from above from its first hub clockwise from the nose.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutSection {
    /// `"rings"`.
    pub kind: LayoutKind,
    /// Rotation senses on every ring, `alternating` (default: neighbours opposite, the ring's
    /// first rotor ccw) or `paired` (ccw, ccw, cw, cw, …; counts a multiple of 4).
    pub rotation: Option<RingSenses>,
    /// `[[vehicle.layout.ring]]`: one or two rings, the first holding rotors 1..n₁.
    pub ring: Vec<RingSection>,
}

/// `[[vehicle.layout.ring]]`: one ring of hubs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RingSection {
    /// Rotors on the ring, even and at least 2 (a multiple of 4 when paired) [-].
    pub count: usize,
    /// Distance of the hubs from the vehicle centre [m].
    pub radius_m: f64,
    /// The ring's rotor plane above `vehicle.rotor_plane_height_m`, within ±10 m (default 0) [m].
    pub height_offset_m: Option<f64>,
    /// Azimuth added to the ring's hubs, above −180°/count and at most 180°/count (default 0:
    /// the mirror-symmetric polygon of SPEC §1) [deg].
    pub azimuth_offset_deg: Option<f64>,
}

/// `[rig]`: fixed-pitch rotors in hover in one plane.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSection {
    /// Collective of every rotor over the built-in twist, within ±30° [deg].
    pub collective_deg: f64,
    /// `[[rig.rotor]]`, in rotor order: the first is rotor 1, the phase reference.
    pub rotor: Vec<RigRotorSection>,
}

/// `[[rig.rotor]]`: one hub of a rig, in the rig frame (x front, y left, rotor plane z = 0).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigRotorSection {
    /// Hub x from the rig origin [m].
    pub hub_x_m: f64,
    /// Hub y from the rig origin [m].
    pub hub_y_m: f64,
    /// Rotation sense seen from above, `ccw` or `cw`.
    pub rotation: Rotation,
    /// Phase ΔΨ of this rotor (SPEC §1) [deg].
    pub phase_deg: f64,
}

/// `[trim]`: every key optional, defaulting to [`TrimOptions::default`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrimSection {
    /// Force tolerance, positive [N].
    pub tolerance_force_n: Option<f64>,
    /// Moment tolerance, positive [N·m].
    pub tolerance_moment_nm: Option<f64>,
    /// Newton iterations allowed, 1 to 100 [-].
    pub max_iterations: Option<usize>,
    /// Lowest admissible collective, −20° to 40° (default 0°, thesis table 3.2) [deg].
    pub collective_min_deg: Option<f64>,
    /// Highest admissible collective, −20° to 40° and above the lowest (default 20°, thesis
    /// table 3.2) [deg].
    pub collective_max_deg: Option<f64>,
}

/// Fewest radial sections per blade `model.sections` may ask for [-].
pub const MIN_SECTIONS: usize = 4;
/// Most radial sections per blade `model.sections` may ask for [-]: a 0.25 %-of-span mesh, 20 times
/// the default 20 (the thesis meshed 16). Every rotor-model evaluation solves sections × azimuth
/// steps blade elements per rotor and keeps two load tables of that size, so this and
/// [`MAX_AZIMUTH_STEPS`] together bound one rotor to 1.44 M elements (two 11.5 MB f64 tables).
pub const MAX_SECTIONS: usize = 400;
/// Fewest azimuth steps per revolution `model.azimuth_steps` may ask for [-].
pub const MIN_AZIMUTH_STEPS: usize = 8;
/// Most azimuth steps per revolution `model.azimuth_steps` may ask for [-]: 3600 is a 0.1° step,
/// 20 times finer than the default 180 (the thesis' 2°) and far past what the blade-passage
/// harmonics need; cost per rotor grows linearly with it (see [`MAX_SECTIONS`]). The rotor model
/// itself accepts up to 7200, but a case file can arrive over HTTP, so it is held to half that.
pub const MAX_AZIMUTH_STEPS: usize = 3600;
/// Most `[[rig.rotor]]` entries a rig case may have [-]: the vehicle limit (`vehicle.rotor_count`
/// up to 32). Every rotor is solved and radiates on its own, so cost grows at least linearly with
/// the count, and the overlap check pairs every two rotors.
pub const MAX_RIG_ROTORS: usize = 32;

/// `[model]`: every key optional, defaulting to [`BemtOptions::default`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// Radial sections of the blade-element model, 4 to 400 [-].
    pub sections: Option<usize>,
    /// Azimuth steps per revolution, at least 8 and a multiple of the blade count [-].
    pub azimuth_steps: Option<usize>,
}

// ---- validated case -------------------------------------------------------------------------

/// A validated case: SI units, defaults resolved, geometry checked. Its serialisation is canonical
/// (no comments, key order or unit spellings of the file): solution ids hash it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Case {
    /// Identifier of the case, from `[case]`.
    pub name: String,
    /// What the case is, from `[case]`.
    pub description: String,
    /// ISA air at the case's altitude and temperature offset.
    pub air: Air,
    /// Absorption and ground from `[atmosphere]`; free field when absent (and then left out of the
    /// canonical form, so solution ids of free-field cases are unchanged).
    #[serde(skip_serializing_if = "Propagation::is_free_field")]
    pub propagation: Propagation,
    /// The rotor every hub carries (its rotation and collective are set per hub).
    pub rotor: Rotor,
    /// Options of the blade-element model, `[model]` applied.
    pub model: BemtOptions,
    /// Vehicle or rig, with what each needs.
    pub kind: CaseKind,
}

/// What a case describes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseKind {
    /// A multirotor in steady flight (level, climbing or descending, turning or sideslipping), to
    /// be trimmed, its rotors interacting through their wakes.
    Vehicle {
        /// Layout, mass and drag.
        vehicle: Vehicle,
        /// Air and flight speed.
        flight: FlightCondition,
        /// Wake interference between the rotors.
        interference: WakeInterference,
        /// Trim settings, `[trim]` applied.
        trim: TrimOptions,
    },
    /// Fixed-pitch rotors in hover at the given hubs, with their phases ΔΨ [rad] (SPEC §1).
    Rig {
        /// Hubs in rotor order, positions in the rig frame (origin of the file, rotor plane z = 0).
        hubs: Vec<Hub>,
        /// Phase ΔΨ of each rotor, in rotor order [rad].
        phases_rad: Vec<f64>,
    },
}

fn finite(key: &str, v: f64) -> Result<f64, InvalidKey> {
    if v.is_finite() { Ok(v) } else { Err(invalid(key, format!("{v} is not a finite number"))) }
}

impl TryFrom<CaseFile> for Case {
    type Error = InvalidKey;

    fn try_from(file: CaseFile) -> Result<Self, InvalidKey> {
        let a = &file.atmosphere;
        let air = atmosphere::isa(
            finite("atmosphere.altitude_m", a.altitude_m)?,
            finite("atmosphere.temperature_offset_k", a.temperature_offset_k)?,
        )
        .map_err(|e| invalid("atmosphere.altitude_m", e))?;
        if let Some(absorption) = &a.absorption {
            absorption.validate().map_err(|e| invalid("atmosphere.absorption", e))?;
        }
        if let Some(ground) = &a.ground {
            ground.validate().map_err(|e| invalid("atmosphere.ground", e))?;
        }
        let propagation = Propagation { absorption: a.absorption, ground: a.ground };

        let b = &file.blade;
        let n = b.r_over_radius.len();
        for (key, len) in [
            ("blade.chord_over_radius", b.chord_over_radius.len()),
            ("blade.twist_deg", b.twist_deg.len()),
            ("blade.thickness_over_chord", b.thickness_over_chord.len()),
        ] {
            if len != n {
                return Err(invalid(key, format!("has {len} entries, blade.r_over_radius has {n}")));
            }
        }
        let stations = (0..n)
            .map(|i| BladeStation {
                r_over_radius: b.r_over_radius[i],
                chord_over_radius: b.chord_over_radius[i],
                twist_rad: b.twist_deg[i].to_radians(),
                thickness_ratio: b.thickness_over_chord[i],
            })
            .collect();
        let blade = BladeTable::new(
            stations,
            b.naca_max_camber,
            b.naca_camber_position,
            finite("blade.pitch_offset_deg", b.pitch_offset_deg)?.to_radians(),
        )
        .map_err(|e| invalid("blade", e))?;

        let r = &file.rotor;
        let radius = finite("rotor.radius_m", r.radius_m)?;
        let omega = match (r.tip_speed_m_s, r.speed_rpm) {
            (Some(v), None) => finite("rotor.tip_speed_m_s", v)? / radius,
            (None, Some(rpm)) => finite("rotor.speed_rpm", rpm)? * std::f64::consts::TAU / 60.0,
            _ => {
                return Err(invalid("rotor.tip_speed_m_s", "give exactly one of `tip_speed_m_s` and `speed_rpm`"));
            }
        };
        let rotor = Rotor::new(blade, radius, r.blade_count, omega, Rotation::Ccw, r.root_cutout_over_radius)
            .map_err(|e| invalid("rotor", e))?;

        let mut model = BemtOptions { polar: PolarOptions::default(), ..BemtOptions::default() };
        if let Some(m) = &file.model {
            model.sections = m.sections.unwrap_or(model.sections);
            model.azimuth_steps = m.azimuth_steps.unwrap_or(model.azimuth_steps);
            if !(MIN_SECTIONS..=MAX_SECTIONS).contains(&model.sections) {
                return Err(invalid(
                    "model.sections",
                    format!("{}: must be {MIN_SECTIONS} to {MAX_SECTIONS}", model.sections),
                ));
            }
        }
        let (steps, blades) = (model.azimuth_steps, rotor.blade_count);
        if !(MIN_AZIMUTH_STEPS..=MAX_AZIMUTH_STEPS).contains(&steps) || !steps.is_multiple_of(blades) {
            let given = file.model.as_ref().is_some_and(|m| m.azimuth_steps.is_some());
            // without `model.azimuth_steps` the default is what the blade count must divide
            return Err(if given {
                invalid(
                    "model.azimuth_steps",
                    format!(
                        "{steps}: must be {MIN_AZIMUTH_STEPS} to {MAX_AZIMUTH_STEPS}, a multiple of the {blades} blades"
                    ),
                )
            } else {
                invalid(
                    "rotor.blade_count",
                    format!(
                        "{blades} blades do not divide the default {steps} azimuth steps: give model.azimuth_steps"
                    ),
                )
            });
        }

        let kind = match (&file.vehicle, &file.rig) {
            (Some(v), None) => {
                let flight =
                    file.flight.as_ref().ok_or_else(|| invalid("flight", "a vehicle case needs a [flight] table"))?;
                let speed = finite("flight.speed_m_s", flight.speed_m_s)?;
                if !(0.0..=0.5 * rotor.tip_speed_m_s()).contains(&speed) {
                    return Err(invalid("flight.speed_m_s", format!("{speed} is outside 0 to half the tip speed")));
                }
                let vehicle = match &v.layout {
                    None => regular_vehicle(v, radius)?,
                    Some(layout) => ring_vehicle(v, layout, radius)?,
                };
                let interference =
                    WakeInterference::new(finite("vehicle.wake_far_downwash_factor", v.wake_far_downwash_factor)?)
                        .map_err(|e| invalid("vehicle.wake_far_downwash_factor", e))?;
                let mut trim = TrimOptions::default();
                if let Some(t) = &file.trim {
                    trim.tolerance_force_n = t.tolerance_force_n.unwrap_or(trim.tolerance_force_n);
                    trim.tolerance_moment_nm = t.tolerance_moment_nm.unwrap_or(trim.tolerance_moment_nm);
                    trim.max_iterations = t.max_iterations.unwrap_or(trim.max_iterations);
                    for (key, val) in [
                        ("trim.tolerance_force_n", trim.tolerance_force_n),
                        ("trim.tolerance_moment_nm", trim.tolerance_moment_nm),
                    ] {
                        if !(val.is_finite() && val > 0.0) {
                            return Err(invalid(key, format!("{val} must be positive")));
                        }
                    }
                    if !(1..=100).contains(&trim.max_iterations) {
                        return Err(invalid("trim.max_iterations", "must be 1 to 100"));
                    }
                    for (key, value, bound) in [
                        ("trim.collective_min_deg", t.collective_min_deg, &mut trim.collective_min_rad),
                        ("trim.collective_max_deg", t.collective_max_deg, &mut trim.collective_max_rad),
                    ] {
                        if let Some(deg) = value {
                            let deg = finite(key, deg)?;
                            if !(-20.0..=40.0).contains(&deg) {
                                return Err(invalid(key, format!("{deg}° is outside −20° to 40°")));
                            }
                            *bound = deg.to_radians();
                        }
                    }
                    if trim.collective_min_rad >= trim.collective_max_rad {
                        return Err(invalid(
                            "trim.collective_max_deg",
                            format!(
                                "{:.2}° must be above the lowest collective {:.2}°",
                                trim.collective_max_rad.to_degrees(),
                                trim.collective_min_rad.to_degrees()
                            ),
                        ));
                    }
                }
                let gamma_deg = match file.manoeuvre.as_ref().and_then(|m| m.flight_path_angle_deg) {
                    Some(g) => finite("manoeuvre.flight_path_angle_deg", g)?,
                    None => 0.0,
                };
                if gamma_deg.abs() > 90.0 {
                    return Err(invalid(
                        "manoeuvre.flight_path_angle_deg",
                        format!("{gamma_deg}° is outside −90° (vertical descent) to 90° (vertical climb)"),
                    ));
                }
                let manoeuvre = |key: &str, get: fn(&ManoeuvreSection) -> Option<f64>| -> Result<f64, InvalidKey> {
                    match file.manoeuvre.as_ref().and_then(get) {
                        Some(v) => finite(key, v),
                        None => Ok(0.0),
                    }
                };
                let bank_deg = manoeuvre("manoeuvre.bank_angle_deg", |m| m.bank_angle_deg)?;
                let sideslip_deg = manoeuvre("manoeuvre.sideslip_deg", |m| m.sideslip_deg)?;
                if bank_deg.abs() >= trim::MAX_BANK_ANGLE_DEG {
                    return Err(invalid(
                        "manoeuvre.bank_angle_deg",
                        format!("{bank_deg}°: a turn's bank must be within ±60° (load factor below 2)"),
                    ));
                }
                if sideslip_deg.abs() > trim::MAX_SIDESLIP_DEG {
                    return Err(invalid(
                        "manoeuvre.sideslip_deg",
                        format!("{sideslip_deg}° is outside −30° to 30° (the drag areas are head-on ones)"),
                    ));
                }
                for (key, value, what) in [
                    ("manoeuvre.bank_angle_deg", bank_deg, "turn"),
                    ("manoeuvre.sideslip_deg", sideslip_deg, "sideslip"),
                ] {
                    if value == 0.0 {
                        continue;
                    }
                    if speed == 0.0 {
                        return Err(invalid(key, format!("a {what} needs speed: flight.speed_m_s is 0 (hover)")));
                    }
                    if gamma_deg != 0.0 {
                        return Err(invalid(
                            key,
                            format!("a {what} is level flight here: remove it or manoeuvre.flight_path_angle_deg"),
                        ));
                    }
                }
                let turn_radius_m =
                    speed * speed / (crate::geometry::vehicle::GRAVITY_M_S2 * bank_deg.to_radians().tan().abs());
                // Beyond this no hub moves slower than half the speed, and the acoustics'
                // straight translation (ω·R_v/V ≤ 0.5) stays an approximation, not a fiction.
                if bank_deg != 0.0 && turn_radius_m < 2.0 * vehicle.polygon_radius_m {
                    return Err(invalid(
                        "manoeuvre.bank_angle_deg",
                        format!(
                            "{bank_deg}° at {speed} m/s turns on a radius of {turn_radius_m:.2} m, less than twice the \
                             hub circle's {:.2} m: bank less or fly faster",
                            vehicle.polygon_radius_m
                        ),
                    ));
                }
                let flight = FlightCondition {
                    air,
                    speed_m_s: speed,
                    flight_path_angle_rad: gamma_deg.to_radians(),
                    bank_angle_rad: bank_deg.to_radians(),
                    sideslip_rad: sideslip_deg.to_radians(),
                };
                CaseKind::Vehicle { vehicle, flight, interference, trim }
            }
            (None, Some(rig)) => {
                if file.flight.is_some() {
                    return Err(invalid("flight", "a rig case is in hover; remove [flight]"));
                }
                if file.manoeuvre.is_some() {
                    return Err(invalid("manoeuvre", "a rig case is in hover; remove [manoeuvre]"));
                }
                if rig.rotor.is_empty() {
                    return Err(invalid("rig.rotor", "needs at least one [[rig.rotor]]"));
                }
                if rig.rotor.len() > MAX_RIG_ROTORS {
                    return Err(invalid(
                        "rig.rotor",
                        format!("{} rotors: at most {MAX_RIG_ROTORS} [[rig.rotor]] tables", rig.rotor.len()),
                    ));
                }
                let mut hubs: Vec<Hub> = Vec::new();
                let mut phases_rad = Vec::new();
                for (k, rr) in rig.rotor.iter().enumerate() {
                    let key = |f: &str| format!("rig.rotor[{k}].{f}");
                    let p =
                        Vector3::new(finite(&key("hub_x_m"), rr.hub_x_m)?, finite(&key("hub_y_m"), rr.hub_y_m)?, 0.0);
                    for h in &hubs {
                        if (h.position_m - p).norm() < 2.0 * radius {
                            return Err(invalid(
                                &key("hub_y_m"),
                                format!("overlaps rotor {} (radius {radius} m)", h.number),
                            ));
                        }
                    }
                    hubs.push(Hub { number: k + 1, azimuth_rad: p.y.atan2(p.x), position_m: p, rotation: rr.rotation });
                    phases_rad.push(finite(&key("phase_deg"), rr.phase_deg)?.to_radians());
                }
                let collective = finite("rig.collective_deg", rig.collective_deg)?;
                if collective.abs() > 30.0 {
                    return Err(invalid("rig.collective_deg", "must be within ±30°"));
                }
                let rotor_fixed = rotor.with_collective(collective.to_radians());
                return Ok(Case {
                    name: file.case.name.clone(),
                    description: file.case.description.clone(),
                    air,
                    propagation,
                    rotor: rotor_fixed,
                    model,
                    kind: CaseKind::Rig { hubs, phases_rad },
                });
            }
            _ => {
                return Err(invalid("vehicle", "give exactly one of a [vehicle] and a [rig] table"));
            }
        };
        Ok(Case { name: file.case.name, description: file.case.description, air, propagation, rotor, model, kind })
    }
}

/// The regular polygon of `[vehicle]`'s `rotor_count` and `adjacent_hub_distance_m`.
fn regular_vehicle(v: &VehicleSection, radius: f64) -> Result<Vehicle, InvalidKey> {
    let n_rot =
        v.rotor_count.ok_or_else(|| invalid("vehicle.rotor_count", "missing: give it or a [vehicle.layout]"))?;
    let dist = v
        .adjacent_hub_distance_m
        .ok_or_else(|| invalid("vehicle.adjacent_hub_distance_m", "missing: give it or a [vehicle.layout]"))?;
    if !(4..=32).contains(&n_rot) || !n_rot.is_multiple_of(2) {
        return Err(invalid("vehicle.rotor_count", format!("{n_rot}: needs an even count from 4 to 32")));
    }
    if !(dist.is_finite() && dist > 2.0 * radius) {
        return Err(invalid(
            "vehicle.adjacent_hub_distance_m",
            format!("{dist} m: rotors of radius {radius} m would overlap"),
        ));
    }
    let polygon = dist / (2.0 * (std::f64::consts::PI / n_rot as f64).sin());
    let drag = DragModel::scaled(
        n_rot,
        polygon,
        v.fuselage_area_per_rotor_m2,
        v.boom_area_per_length_m,
        v.fuselage_cp_below_cg_m,
    )
    .map_err(|e| invalid("vehicle.fuselage_area_per_rotor_m2", e))?;
    Vehicle::regular(n_rot, dist, v.rotor_plane_height_m, v.mass_kg, drag).map_err(|e| invalid("vehicle", e))
}

/// The rings of `[vehicle.layout]`: every value checked against its key, then no two discs may
/// overlap in plan view (hub distance above 2R, the rule of `vehicle.adjacent_hub_distance_m`, so a
/// single ring is accepted exactly when the same regular polygon is).
fn ring_vehicle(v: &VehicleSection, layout: &LayoutSection, radius: f64) -> Result<Vehicle, InvalidKey> {
    for (key, given) in [
        ("vehicle.rotor_count", v.rotor_count.is_some()),
        ("vehicle.adjacent_hub_distance_m", v.adjacent_hub_distance_m.is_some()),
    ] {
        if given {
            return Err(invalid(key, "the layout is [vehicle.layout]'s: remove this key"));
        }
    }
    let senses = layout.rotation.unwrap_or(RingSenses::Alternating);
    if layout.ring.is_empty() || layout.ring.len() > crate::geometry::vehicle::MAX_RINGS {
        return Err(invalid(
            "vehicle.layout.ring",
            format!("{} rings: give one or two [[vehicle.layout.ring]] tables", layout.ring.len()),
        ));
    }
    let total: usize = layout.ring.iter().map(|r| r.count).sum();
    let max = crate::geometry::vehicle::MAX_ROTORS;
    let mut rings = Vec::new();
    for (i, r) in layout.ring.iter().enumerate() {
        let key = |f: &str| format!("vehicle.layout.ring[{i}].{f}");
        let ok = match senses {
            RingSenses::Alternating => r.count >= 2 && r.count.is_multiple_of(2),
            RingSenses::Paired => r.count >= 4 && r.count.is_multiple_of(4),
        };
        if !ok {
            let need = match senses {
                RingSenses::Alternating => "an even count of at least 2 (alternating senses)",
                RingSenses::Paired => "a multiple of 4 (paired senses)",
            };
            return Err(invalid(&key("count"), format!("{}: needs {need}", r.count)));
        }
        if total > max {
            return Err(invalid(&key("count"), format!("the rings hold {total} rotors, at most {max}")));
        }
        let ring_radius = finite(&key("radius_m"), r.radius_m)?;
        if !(ring_radius > 0.0 && ring_radius <= 100.0) {
            return Err(invalid(&key("radius_m"), format!("{ring_radius} m is outside (0, 100] m")));
        }
        let height = finite(&key("height_offset_m"), r.height_offset_m.unwrap_or(0.0))?;
        if height.abs() > 10.0 {
            return Err(invalid(&key("height_offset_m"), format!("{height} m is outside ±10 m")));
        }
        let offset_deg = finite(&key("azimuth_offset_deg"), r.azimuth_offset_deg.unwrap_or(0.0))?;
        let half = 180.0 / r.count as f64;
        if !(offset_deg > -half && offset_deg <= half) {
            return Err(invalid(
                &key("azimuth_offset_deg"),
                format!("{offset_deg}° is outside (−{half}°, {half}°]: beyond it the offset only renumbers the ring"),
            ));
        }
        rings.push(Ring {
            count: r.count,
            radius_m: ring_radius,
            height_offset_m: height,
            azimuth_offset_rad: offset_deg.to_radians(),
        });
    }
    // One boom per hub, from the centre (`Vehicle::total_boom_length_m`).
    let boom_length_m: f64 = rings.iter().map(|r| r.count as f64 * r.radius_m).sum();
    let drag = DragModel::with_boom_length(
        total,
        boom_length_m,
        v.fuselage_area_per_rotor_m2,
        v.boom_area_per_length_m,
        v.fuselage_cp_below_cg_m,
    )
    .map_err(|e| invalid("vehicle.fuselage_area_per_rotor_m2", e))?;
    let vehicle = Vehicle::rings(&rings, senses, v.rotor_plane_height_m, v.mass_kg, drag).map_err(|e| match e {
        crate::geometry::GeometryError::CoincidentHubs { .. } => invalid("vehicle.layout.ring[1].radius_m", e),
        _ => invalid("vehicle", e),
    })?;
    // Overlapping discs: a pair within one ring is that ring's radius' fault (checked first), a
    // pair across the rings the second ring's.
    let ring_of = |k: usize| usize::from(k > rings[0].count);
    let (mut within, mut across) = (None, None);
    for (i, a) in vehicle.hubs.iter().enumerate() {
        for b in &vehicle.hubs[i + 1..] {
            let d = (a.position_m.x - b.position_m.x).hypot(a.position_m.y - b.position_m.y);
            let (ra, rb) = (ring_of(a.number), ring_of(b.number));
            let slot = if ra == rb { &mut within } else { &mut across };
            if d <= 2.0 * radius && slot.is_none() {
                *slot = Some((ra.max(rb), a.number, b.number, d));
            }
        }
    }
    let overlap = within.or(across);
    if let Some((i, a, b, d)) = overlap {
        return Err(invalid(
            &format!("vehicle.layout.ring[{i}].radius_m"),
            format!("rotors {a} and {b} are {d:.3} m apart: discs of radius {radius} m would overlap"),
        ));
    }
    Ok(vehicle)
}

/// 1-based line of byte offset `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Line of `key` (a dotted path like `rotor.radius_m` or `rig.rotor[1].hub_y_m`) in a TOML text
/// laid out as tables of `key = value` lines; the line of the nearest enclosing table, or 1.
fn key_line(text: &str, key: &str) -> usize {
    let parts: Vec<String> = key.split('.').map(str::to_string).collect();
    let mut best = 1;
    let mut table = String::new();
    let mut counts: std::collections::HashMap<String, usize> = Default::default();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.split("]]").next()) {
            let c = counts.entry(name.trim().to_string()).or_insert(0);
            table = format!("{}[{}]", name.trim(), *c);
            *c += 1;
        } else if let Some(name) = line.strip_prefix('[').and_then(|l| l.split(']').next()) {
            table = name.trim().to_string();
        } else if let Some((k, _)) = line.split_once('=') {
            if format!("{table}.{}", k.trim()) == key {
                return n + 1;
            }
            continue;
        } else {
            continue;
        }
        let prefix = parts[..parts.len().saturating_sub(1)].join(".");
        if key == table || prefix == table || (prefix.starts_with(&table) && !table.is_empty()) {
            best = n + 1;
        }
    }
    best
}

impl Case {
    /// Parse and validate the TOML `text`; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Case, CaseError> {
        let schema = |key: String, line: usize, message: String| CaseError::Schema {
            file: file.to_string(),
            key,
            line,
            message,
        };
        let de = toml::de::Deserializer::parse(text).map_err(|e| {
            let line = e.span().map_or(1, |s| line_of(text, s.start));
            schema("(syntax)".into(), line, e.message().to_string())
        })?;
        let raw: CaseFile = serde_path_to_error::deserialize(de).map_err(|e| {
            let key = e.path().to_string();
            let inner = e.into_inner();
            let line = inner.span().map_or_else(|| key_line(text, &key), |s| line_of(text, s.start));
            schema(key, line, inner.message().to_string())
        })?;
        Case::try_from(raw).map_err(|e| CaseError::Invalid {
            file: file.to_string(),
            line: key_line(text, &e.key),
            key: e.key,
            message: e.message,
        })
    }

    /// Read and validate the case file at `path`.
    pub fn load(path: &Path) -> Result<Case, CaseError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| CaseError::Io { file: file.clone(), source })?;
        Case::parse(&text, &file)
    }

    /// Trim a vehicle case, or evaluate a fixed-pitch rig case without trimming.
    pub fn trim<M: RotorModel>(&self, model: &M) -> Result<TrimResult, TrimError> {
        match &self.kind {
            CaseKind::Vehicle { vehicle, flight, interference, trim } => {
                trim::trim_vehicle(model, vehicle, &self.rotor, flight, interference, trim)
            }
            CaseKind::Rig { hubs, .. } => {
                let op = OperatingPoint::hover(self.air);
                trim::fixed_pitch(model, &self.rotor, hubs, &op).map(|(r, _)| r)
            }
        }
    }

    /// Full blade loads of every rotor at a trim result of this case, in rotor order.
    pub fn rotor_loads<M: RotorModel>(&self, model: &M, result: &TrimResult) -> Result<Vec<BladeLoads>, TrimError> {
        match &self.kind {
            CaseKind::Vehicle { vehicle, flight, .. } => {
                Ok(trim::rotor_loads(model, vehicle, &self.rotor, flight, &result.state)?)
            }
            CaseKind::Rig { hubs, .. } => {
                let op = OperatingPoint::hover(self.air);
                trim::fixed_pitch(model, &self.rotor, hubs, &op).map(|(_, l)| l)
            }
        }
    }

    /// Rotation sense of each rotor, in rotor order.
    pub fn rotations(&self) -> Vec<Rotation> {
        match &self.kind {
            CaseKind::Vehicle { vehicle, .. } => vehicle.hubs.iter().map(|h| h.rotation).collect(),
            CaseKind::Rig { hubs, .. } => hubs.iter().map(|h| h.rotation).collect(),
        }
    }
}
