//! From free field to what a microphone in real air above real ground receives: per rotor, observer
//! and harmonic a complex factor on the direct path and one on the path reflected by a flat ground.
//!
//! The reflected path is the image source, and the image source's sound at an observer equals the
//! real source's at the mirrored observer moving with the mirrored velocity (mirror the whole image
//! problem). In level flight the mirrored observers move with the vehicle like the real ones, so
//! the image field is one more FW-H field on the mirrored grid, periodic and phase-shifted by the
//! same e^{inΔΨ_k}: superposition of phases still holds. Climbs and descents are refused with a
//! ground (their mirrored observers would not move with the hubs).

use super::field::RotorField;
use crate::acoustics::Medium;
use crate::acoustics::propagation::{Absorption, Ground};
pub use crate::acoustics::received::Propagation;
use crate::acoustics::received::{doppler_factor, emission_ray};
use crate::acoustics::signal::a_weighting_db;
use nalgebra::Vector3;

/// How the observer moves, which sets the frequency it receives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Receiver {
    /// Moving with the vehicle: every harmonic arrives at its emitted frequency.
    WithVehicle,
    /// Fixed in the air (a microphone on the ground under a flyover): harmonic f arrives at
    /// f/(1 − M·cos θ), θ between the flight velocity and the emission ray; the field's envelope
    /// at the point is the co-moving field's there, frozen in the vehicle frame.
    Fixed,
}

/// Where the sound of one rotor goes: its hub, the observers, the flight.
#[derive(Debug, Clone, Copy)]
pub struct Paths<'a> {
    /// Hub position in the local horizontal frame (origin at the vehicle centre) [m].
    pub hub_m: Vector3<f64>,
    /// Observer positions, local horizontal frame [m].
    pub points_m: &'a [Vector3<f64>],
    /// Flight velocity in the local horizontal frame [m/s].
    pub velocity_m_s: Vector3<f64>,
    /// Air the sound travels through.
    pub medium: Medium,
    /// How the observers move.
    pub receiver: Receiver,
    /// Whether each harmonic is also A-weighted at its received frequency (the flyover's levels).
    pub a_weighted: bool,
}

/// The received harmonics of one rotor: the direct field through absorption, plus the image field
/// (computed on the mirrored points, `image`) through absorption and the spherical-wave reflection
/// coefficient of the ground, each at the frequency its observer receives. Every factor is a
/// complex number per observer and harmonic, so the result phases like a free field.
pub fn received(
    direct: &RotorField,
    image: Option<&RotorField>,
    paths: &Paths,
    propagation: &Propagation,
) -> RotorField {
    let c = paths.medium.speed_of_sound_m_s;
    let orders = direct.orders.len();
    let mut harmonics = Vec::with_capacity(direct.harmonics.len());
    let path = |point: Vector3<f64>| {
        let ray = emission_ray(point - paths.hub_m, paths.velocity_m_s, c);
        let doppler = match paths.receiver {
            Receiver::WithVehicle => 1.0,
            Receiver::Fixed => doppler_factor(ray, paths.velocity_m_s, c),
        };
        (ray, doppler)
    };
    for (i, &point) in paths.points_m.iter().enumerate() {
        let (ray, doppler) = path(point);
        let reflected = match (image, propagation.ground) {
            (Some(image), Some(ground)) => Some((image, ground, path(ground.mirror(point)))),
            _ => None,
        };
        for (m, &n) in direct.orders.iter().enumerate() {
            let emitted_hz = n as f64 * direct.fundamental_hz;
            let along = |ray: Vector3<f64>, doppler: f64| {
                let f = emitted_hz * doppler;
                let loss = propagation.absorption.map_or(1.0, |a: Absorption| a.amplitude_factor(f, ray.norm()));
                let weight = if paths.a_weighted { 10f64.powf(a_weighting_db(f) / 20.0) } else { 1.0 };
                loss * weight
            };
            let mut p = direct.harmonics[i * orders + m] * along(ray, doppler);
            if let Some((image, ground, (ray, doppler))) = reflected {
                let grazing = (ray.z.abs() / ray.norm()).asin();
                let q = ground.spherical_reflection(emitted_hz * doppler, c, ray.norm(), grazing);
                p += image.harmonics[i * orders + m] * q * along(ray, doppler);
            }
            harmonics.push(p);
        }
    }
    RotorField { harmonics, ..direct.clone() }
}

/// Why a ground cannot be used with these observers or this flight, if so.
pub fn ground_problem(ground: &Ground, points_m: &[Vector3<f64>], velocity_m_s: Vector3<f64>) -> Option<String> {
    if velocity_m_s.z.abs() > 1e-9 * velocity_m_s.norm().max(1.0) {
        return Some(
            "a ground reflection needs level flight: the image of a climbing or descending source does not move with the observers"
                .into(),
        );
    }
    let lowest = points_m.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    (lowest < ground.height_m - 1e-9).then(|| {
        format!("an observer lies {:.3} m below the ground at z = {} m", ground.height_m - lowest, ground.height_m)
    })
}
