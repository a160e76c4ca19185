//! What an observer receives beyond free field in lossless air: ISO 9613-1 absorption along each
//! path and a flat ground's reflection by its image source ([`propagation`](super::propagation)).
//!
//! The image source's sound at an observer is the real source's at the mirrored observer moving
//! with the mirrored velocity (mirror the whole image problem), so the image is one more solve of
//! the same problem with mirrored observers, through the same F1A path.

use super::fwh::{FwhProblem, Observer, ObserverSignal, solve};
use super::propagation::{Absorption, Ground};
use super::signal::Harmonics;
use super::{AcousticsError, Medium};
use nalgebra::Vector3;
use rustfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Atmospheric absorption and a ground plane, each optional; absent both, free field in lossless
/// air (the thesis' ground plane and every validated figure).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Propagation {
    /// ISO 9613-1 absorption along each path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub absorption: Option<Absorption>,
    /// A flat ground reflecting by its image source.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<Ground>,
}

impl Propagation {
    /// Whether this is free field in lossless air.
    pub fn is_free_field(&self) -> bool {
        self.absorption.is_none() && self.ground.is_none()
    }

    /// Whether the filters depend on frequency (absorption, a porous ground): they act per
    /// harmonic, which needs a periodic signal.
    pub fn is_frequency_dependent(&self) -> bool {
        self.absorption.is_some() || self.ground.is_some_and(|g| g.flow_resistivity_kpa_s_m2.is_some())
    }
}

/// The emission ray r_e from a source moving at `velocity_m_s` to an observer that, at reception,
/// lies at `relative_m` from the source's position then: r_e = X + V·Δt with |r_e| = c·Δt, the
/// positive root of (c² − V²)Δt² − 2(X·V)Δt − |X|² = 0 [m].
pub fn emission_ray(relative_m: Vector3<f64>, velocity_m_s: Vector3<f64>, speed_of_sound_m_s: f64) -> Vector3<f64> {
    let a = speed_of_sound_m_s * speed_of_sound_m_s - velocity_m_s.norm_squared();
    let b = relative_m.dot(&velocity_m_s);
    let dt = (b + (b * b + a * relative_m.norm_squared()).sqrt()) / a;
    relative_m + velocity_m_s * dt
}

/// Received over emitted frequency at an observer fixed in the air: 1/(1 − V·r̂_e/c) [-].
pub fn doppler_factor(ray_m: Vector3<f64>, velocity_m_s: Vector3<f64>, speed_of_sound_m_s: f64) -> f64 {
    1.0 / (1.0 - velocity_m_s.dot(&ray_m) / (ray_m.norm() * speed_of_sound_m_s))
}

/// The image of an observer through the ground: mirrored position and velocity.
pub fn mirrored(ground: &Ground, observer: &Observer) -> Observer {
    let velocity = observer.velocity_m_s;
    Observer {
        position_m: ground.mirror(observer.position_m),
        velocity_m_s: Vector3::new(velocity.x, velocity.y, -velocity.z),
    }
}

/// [`solve`] with `propagation`: the direct signal through absorption plus the image signal through
/// absorption and the ground's spherical-wave reflection coefficient. A hard ground without
/// absorption adds the image's time series (any observer; a non-periodic one needs an explicit
/// observer-time grid, which both solves share); frequency-dependent filters act on the harmonics
/// of periodic observers (observer moving with the rotor), each at the distance of its emission
/// ray from the hub, and are refused for others.
pub fn solve_received(problem: &FwhProblem, propagation: &Propagation) -> Result<Vec<ObserverSignal>, AcousticsError> {
    let direct = solve(problem)?;
    if propagation.is_free_field() {
        return Ok(direct);
    }
    let invalid = |m: String| AcousticsError::InvalidProblem(m);
    if let Some(a) = &propagation.absorption {
        a.validate().map_err(|e| invalid(e.to_string()))?;
    }
    for (i, s) in direct.iter().enumerate() {
        if propagation.is_frequency_dependent() && s.harmonics.is_none() {
            return Err(invalid(format!(
                "observer {i}: absorption and a porous ground act per harmonic and need an observer moving with the rotor"
            )));
        }
    }
    let image = match propagation.ground {
        None => None,
        Some(ground) => {
            ground.validate().map_err(|e| invalid(e.to_string()))?;
            for (i, o) in problem.observers.iter().enumerate() {
                if o.position_m.z < ground.height_m - 1e-9 {
                    return Err(invalid(format!("observer {i} lies below the ground at z = {} m", ground.height_m)));
                }
                if problem.observer_time.is_none() && direct[i].harmonics.is_none() {
                    return Err(invalid(format!(
                        "observer {i} is fixed in the medium: a ground reflection needs an observer_time grid shared by the direct and the reflected signal"
                    )));
                }
            }
            let observers = problem.observers.iter().map(|o| mirrored(&ground, o)).collect();
            Some((ground, solve(&FwhProblem { observers, ..problem.clone() })?))
        }
    };
    let hub = problem.rotors[0].motion.hub_m;
    let Medium { speed_of_sound_m_s: c, .. } = problem.medium;
    Ok(direct
        .into_iter()
        .enumerate()
        .map(|(i, d)| {
            let o = &problem.observers[i];
            let reflected = image.as_ref().map(|(g, signals)| (g, &signals[i], mirrored(g, o)));
            match (&d.harmonics, reflected) {
                (None, None) => d,
                (None, Some((_, r, _))) => add_series(d, r),
                (Some(_), reflected) => {
                    let velocity = problem.rotors[0].motion.velocity_m_s;
                    let direct_ray = emission_ray(o.position_m - hub, velocity, c);
                    let reflected = reflected.map(|(g, r, m)| (g, r, emission_ray(m.position_m - hub, velocity, c)));
                    filter_harmonics(d, direct_ray, reflected, propagation.absorption, c)
                }
            }
        })
        .collect())
}

/// The direct signal plus the reflected one on the same observer-time grid (hard ground).
fn add_series(mut d: ObserverSignal, r: &ObserverSignal) -> ObserverSignal {
    for (a, b) in
        [(&mut d.thickness_pa, &r.thickness_pa), (&mut d.loading_pa, &r.loading_pa), (&mut d.total_pa, &r.total_pa)]
    {
        a.iter_mut().zip(b).for_each(|(a, b)| *a += b);
    }
    d
}

/// Per harmonic n: P_n ← A(f_n, |r_d|)·P_n + Q(f_n)·A(f_n, |r_i|)·P'_n, and the time series changed
/// by the same harmonic differences (its mean and anything above the harmonics kept as they were).
fn filter_harmonics(
    mut d: ObserverSignal,
    direct_ray: Vector3<f64>,
    reflected: Option<(&Ground, &ObserverSignal, Vector3<f64>)>,
    absorption: Option<Absorption>,
    c: f64,
) -> ObserverSignal {
    let loss = |f: f64, r: f64| absorption.map_or(1.0, |a| a.amplitude_factor(f, r));
    let h = d.harmonics.as_mut().expect("periodic");
    let fundamental = h.total.fundamental_hz;
    let factors: Vec<(f64, Complex64)> = (1..=h.total.coefficients.len())
        .map(|n| {
            let f = n as f64 * fundamental;
            let image = reflected.map_or(Complex64::new(0.0, 0.0), |(g, _, ray)| {
                let grazing = (ray.z.abs() / ray.norm()).asin();
                g.spherical_reflection(f, c, ray.norm(), grazing) * loss(f, ray.norm())
            });
            (loss(f, direct_ray.norm()), image)
        })
        .collect();
    let image_harmonics =
        reflected.map(|(_, r, _)| r.harmonics.as_ref().expect("mirrored periodic observer is periodic"));
    let omega = std::f64::consts::TAU * fundamental;
    let apply = |part: &mut Harmonics, image: Option<&Harmonics>, series: &mut [f64], times: &[f64]| {
        let mut delta = Vec::with_capacity(part.coefficients.len());
        for (n, (p, &(a, q))) in part.coefficients.iter_mut().zip(&factors).enumerate() {
            let reflected = image.and_then(|h| h.coefficients.get(n)).copied().unwrap_or_default();
            let new = *p * a + reflected * q;
            delta.push(new - *p);
            *p = new;
        }
        for (value, &t) in series.iter_mut().zip(times) {
            *value += delta
                .iter()
                .enumerate()
                .map(|(n, dp)| 2.0 * (dp * Complex64::from_polar(1.0, (n + 1) as f64 * omega * t)).re)
                .sum::<f64>();
        }
    };
    let times = d.time_s.clone();
    apply(&mut h.thickness, image_harmonics.map(|i| &i.thickness), &mut d.thickness_pa, &times);
    apply(&mut h.loading, image_harmonics.map(|i| &i.loading), &mut d.loading_pa, &times);
    apply(&mut h.total, image_harmonics.map(|i| &i.total), &mut d.total_pa, &times);
    d
}
