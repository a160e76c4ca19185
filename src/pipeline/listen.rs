//! A listening record as a request: the pressure at one observer, phased and unsynchronised, at
//! audio rate, for the command line's WAV files and the service's download.

use super::*;
use crate::acoustics::ObserverGrid;
use crate::acoustics::signal::tone_spl_db;
use crate::phasing::flyover::fixed_microphone_fields;
use crate::phasing::synthesis::{self, Pass, Phasing};
use crate::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator};
use nalgebra::Vector3;
use request::{InputError, Layout, Limits};
use serde::{Deserialize, Serialize};

/// Length of a record unless given [s].
pub const DEFAULT_SECONDS: f64 = 10.0;
/// Sample rate of every record [Hz].
pub const SAMPLE_RATE_HZ: u32 = 44_100;
/// Farthest observer from the vehicle centre in any coordinate [m].
pub const MAX_OBSERVER_DISTANCE_M: f64 = 100_000.0;
/// Shortest record [s].
pub const MIN_SECONDS: f64 = 0.1;
/// Vehicle travel between the field points of a pass [m]: the slow phase of the highest kept
/// harmonic changes well under π between them.
const PASS_STEP_M: f64 = 0.5;

/// What to listen to.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ListenRequest {
    /// Phases [deg], one per rotor (default: all 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phases_deg: Option<Vec<f64>>,
    /// The observer relative to the vehicle centre, local horizontal frame (x forward, y left, z
    /// up), each coordinate within 100 km [m]; in a pass, where it is when the vehicle is half-way
    /// through the record.
    #[schema(min_items = 3, max_items = 3)]
    pub observer_m: [f64; 3],
    /// Record length [s], at least 0.1 (default 10; the service: at most 30).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seconds: Option<f64>,
    /// A microphone fixed on the ground while the vehicle passes (forward flight), instead of an
    /// observer moving with the vehicle.
    #[serde(default)]
    pub pass: bool,
}

/// A validated [`ListenRequest`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidListen {
    /// Phases [rad].
    pub phases_rad: Vec<f64>,
    /// Observer [m].
    pub observer_m: Vector3<f64>,
    /// Record length [s].
    pub seconds: f64,
    /// Fixed microphone under a pass.
    pub pass: bool,
}

impl ListenRequest {
    /// Defaults and ranges against the case's `layout` and `limits`.
    pub fn validate(&self, layout: Layout, limits: &Limits) -> Result<ValidListen, InputError> {
        let phases_rad = match &self.phases_deg {
            None => vec![0.0; layout.rotors],
            Some(p) if p.len() == layout.rotors && p.iter().all(|v| v.is_finite()) => {
                p.iter().map(|d| d.to_radians()).collect()
            }
            Some(p) => {
                return Err(InputError::new(
                    "phases_deg",
                    format!("{} finite phases needed, {} given", layout.rotors, p.len()),
                ));
            }
        };
        if !self.observer_m.iter().all(|v| v.is_finite() && v.abs() <= MAX_OBSERVER_DISTANCE_M) {
            return Err(InputError::new(
                "observer_m",
                format!("coordinates must be finite and within {MAX_OBSERVER_DISTANCE_M} m"),
            ));
        }
        let seconds = self.seconds.unwrap_or(DEFAULT_SECONDS);
        if !(seconds.is_finite() && (MIN_SECONDS..=limits.max_record_s).contains(&seconds)) {
            return Err(InputError::new(
                "seconds",
                format!("{seconds} s outside {MIN_SECONDS} to {} s", limits.max_record_s),
            ));
        }
        Ok(ValidListen { phases_rad, observer_m: Vector3::from(self.observer_m), seconds, pass: self.pass })
    }
}

/// One kept harmonic at the observer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Tone {
    /// Emitted frequency n·Ω/2π [Hz].
    pub frequency_hz: f64,
    /// Level of the phased harmonic [dB] (in a pass: at the record's mid-point).
    pub spl_db: f64,
}

/// The records and what they hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Listening {
    /// Sample rate [Hz].
    pub sample_rate_hz: u32,
    /// The phased record [Pa].
    pub phased_pa: Vec<f64>,
    /// The unsynchronised record: rotor k's phase drifting at k·0.25 rev/s [Pa].
    pub unsynchronised_pa: Vec<f64>,
    /// The phased harmonics at the observer (in a pass, at the mid-point; received frequencies
    /// differ by the Doppler factor there).
    pub tones: Vec<Tone>,
}

/// The records `valid` asks for: the observer's fields (with the case's propagation), then the
/// kept harmonics summed at 44.1 kHz.
pub fn listen(config: &Configuration, options: FieldOptions, valid: &ValidListen) -> Result<Listening, PipelineError> {
    let rate = SAMPLE_RATE_HZ as f64;
    let velocity = config.placement.velocity_m_s();
    let tones = |e: &PhaseEvaluator, observer: usize| -> Result<Vec<Tone>, PipelineError> {
        Ok(e.spectrum(observer, &valid.phases_rad)?
            .iter()
            .zip(e.orders())
            .map(|(p, &n)| Tone { frequency_hz: n as f64 * e.fundamental_hz(), spl_db: tone_spl_db(2.0 * p.norm()) })
            .collect())
    };
    if !valid.pass {
        let grid =
            ObserverGrid { name: "listener".into(), points_m: vec![valid.observer_m], panels: None, angles_deg: None };
        let fields = config.fields(&grid, options, &FieldCache::default(), &|_, _| {})?;
        let e = PhaseEvaluator::new(&fields)?;
        return Ok(Listening {
            sample_rate_hz: SAMPLE_RATE_HZ,
            phased_pa: synthesis::steady(&e, 0, Phasing::Fixed(&valid.phases_rad), rate, valid.seconds)?,
            unsynchronised_pa: synthesis::steady(&e, 0, Phasing::Unsynchronised, rate, valid.seconds)?,
            tones: tones(&e, 0)?,
        });
    }
    let speed = velocity.norm();
    if speed == 0.0 || velocity.z.abs() > 1e-9 {
        return Err(InputError::new("pass", "a pass needs level forward flight").into());
    }
    let step_s = PASS_STEP_M / speed;
    let positions = (valid.seconds / step_s).ceil() as usize + 1;
    let mid = valid.seconds / 2.0;
    let points: Vec<Vector3<f64>> =
        (0..positions).map(|j| valid.observer_m - velocity * (j as f64 * step_s - mid)).collect();
    let grid = ObserverGrid { name: "pass".into(), points_m: points.clone(), panels: None, angles_deg: None };
    let fields = fixed_microphone_fields(config, &grid, options, false, &|_, _| {})?;
    let e = PhaseEvaluator::new(&fields)?;
    let pass = Pass {
        evaluator: &e,
        positions_m: &points,
        step_s,
        velocity_m_s: velocity,
        speed_of_sound_m_s: config.medium.speed_of_sound_m_s,
    };
    let trim = |mut p: Vec<f64>| {
        p.truncate((valid.seconds * rate).round() as usize);
        p
    };
    Ok(Listening {
        sample_rate_hz: SAMPLE_RATE_HZ,
        phased_pa: trim(synthesis::pass(&pass, Phasing::Fixed(&valid.phases_rad), rate)?),
        unsynchronised_pa: trim(synthesis::pass(&pass, Phasing::Unsynchronised, rate)?),
        tones: tones(&e, (mid / step_s).round() as usize)?,
    })
}
