//! Pressure records for listening: the kept harmonics of every rotor summed at audio rate, at an
//! observer moving with the vehicle (hover or a co-moving point) or at a microphone on the ground
//! while the vehicle passes.
//!
//! Unsynchronised rotors are rendered as free-running speed controllers: rotor k's phase drifts at
//! k·[`DRIFT_HZ`] revolutions per second, so over whole beat periods the record's mean square is
//! the incoherent sum Σ_k the project calls unsynchronised, and one hears its beating.

use super::{PhaseEvaluator, PhasingError};
use nalgebra::Vector3;
use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;

/// Phase drift between consecutive unsynchronised rotors [rev/s].
pub const DRIFT_HZ: f64 = 0.25;

/// How the rotors' phases behave over a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phasing<'a> {
    /// Held at these phases ΔΨ_k [rad].
    Fixed(&'a [f64]),
    /// Drifting, rotor k at k·[`DRIFT_HZ`] revolutions per second from 0.
    Unsynchronised,
}

impl Phasing<'_> {
    fn phase_rad(&self, k: usize, t_s: f64) -> f64 {
        match self {
            Phasing::Fixed(p) => p[k],
            Phasing::Unsynchronised => TAU * DRIFT_HZ * k as f64 * t_s,
        }
    }

    fn check(&self, rotors: usize) -> Result<(), PhasingError> {
        match self {
            Phasing::Fixed(p) if p.len() != rotors || p.iter().any(|v| !v.is_finite()) => {
                Err(PhasingError::Phases(format!("{} phases for {rotors} rotors, all finite", p.len())))
            }
            _ => Ok(()),
        }
    }
}

fn sample_count(sample_rate_hz: f64, seconds: f64) -> Result<usize, PhasingError> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0 && seconds.is_finite() && seconds > 0.0) {
        return Err(PhasingError::Options("sample rate and duration must be positive".into()));
    }
    let n = (sample_rate_hz * seconds).round() as usize;
    if n > 50_000_000 {
        return Err(PhasingError::Options(format!("{n} samples: at most 50000000")));
    }
    Ok(n)
}

/// p(t) = Σ_k Σ_n 2·Re(P_{k,n}·e^{in(Ωt + ΔΨ_k(t))}) at `observer`, t = i/rate for `seconds` [Pa].
pub fn steady(
    evaluator: &PhaseEvaluator,
    observer: usize,
    phasing: Phasing,
    sample_rate_hz: f64,
    seconds: f64,
) -> Result<Vec<f64>, PhasingError> {
    phasing.check(evaluator.rotors())?;
    if observer >= evaluator.observers() {
        return Err(PhasingError::Options(format!("observer {observer} of {}", evaluator.observers())));
    }
    let samples = sample_count(sample_rate_hz, seconds)?;
    let omega = TAU * evaluator.fundamental_hz();
    let orders = evaluator.orders();
    let harmonics: Vec<Vec<Complex64>> = (0..evaluator.rotors())
        .map(|k| (0..orders.len()).map(|m| evaluator.rotor_harmonic(observer, m, k, 0.0)).collect())
        .collect();
    Ok((0..samples)
        .map(|i| {
            let t = i as f64 / sample_rate_hz;
            harmonics
                .iter()
                .enumerate()
                .map(|(k, h)| {
                    let angle = omega * t + phasing.phase_rad(k, t);
                    h.iter()
                        .zip(orders)
                        .map(|(p, &n)| 2.0 * (p * Complex64::from_polar(1.0, n as f64 * angle)).re)
                        .sum::<f64>()
                })
                .sum()
        })
        .collect())
}

/// A microphone fixed on the ground under a straight pass: the field at the relative positions the
/// microphone takes, `positions_m[j]` = x_mic − x_v(t_j) with t_j = j·`step_s` (an evaluator over
/// exactly those points, observers fixed in the air), and the flight velocity.
#[derive(Debug, Clone, Copy)]
pub struct Pass<'a> {
    /// Fields at the relative positions, one observer per position.
    pub evaluator: &'a PhaseEvaluator,
    /// Relative positions of the microphone from the vehicle centre at t_j, local frame [m].
    pub positions_m: &'a [Vector3<f64>],
    /// Time between positions [s].
    pub step_s: f64,
    /// Flight velocity [m/s].
    pub velocity_m_s: Vector3<f64>,
    /// Speed of sound [m/s].
    pub speed_of_sound_m_s: f64,
}

/// The microphone's pressure over the pass, t = i/rate from t₀ = 0 to the last position [Pa].
///
/// In steady flight the field is frozen in the vehicle frame, so p(t) = Σ_{k,n} 2·Re(P_{k,n}(X(t))
/// e^{in(Ωt + ΔΨ_k(t))}) exactly; between positions the magnitude |P| and the slowly varying phase
/// ψ = arg P + nΩ|r_e|/c are interpolated linearly and the propagation phase −nΩ|r_e(X(t))|/c is
/// evaluated at every sample, so the Doppler shift is resolved at audio rate.
pub fn pass(pass: &Pass, phasing: Phasing, sample_rate_hz: f64) -> Result<Vec<f64>, PhasingError> {
    let e = pass.evaluator;
    phasing.check(e.rotors())?;
    let points = pass.positions_m.len();
    if points < 2 || e.observers() != points || pass.step_s.is_nan() || pass.step_s <= 0.0 {
        return Err(PhasingError::Mismatch(format!("{points} positions for {} observers", e.observers())));
    }
    let c = pass.speed_of_sound_m_s;
    let omega = TAU * e.fundamental_hz();
    let orders = e.orders();
    let delay = |x: Vector3<f64>| crate::acoustics::received::emission_ray(x, pass.velocity_m_s, c).norm() / c;
    let delays: Vec<f64> = pass.positions_m.iter().map(|&x| delay(x)).collect();
    // per rotor and order: magnitude and unwrapped slow phase at each position
    let mut tracks: Vec<(usize, usize, Vec<f64>, Vec<f64>)> = Vec::new();
    for k in 0..e.rotors() {
        for (m, &n) in orders.iter().enumerate() {
            let mut magnitude = Vec::with_capacity(points);
            let mut phase: Vec<f64> = Vec::with_capacity(points);
            for (j, &d) in delays.iter().enumerate() {
                let p = e.rotor_harmonic(j, m, k, 0.0);
                magnitude.push(p.norm());
                let mut psi = p.arg() + n as f64 * omega * d;
                if let Some(&last) = phase.last() {
                    psi -= TAU * ((psi - last) / TAU).round();
                }
                phase.push(psi);
            }
            tracks.push((k, n, magnitude, phase));
        }
    }
    let duration = (points - 1) as f64 * pass.step_s;
    let samples = sample_count(sample_rate_hz, duration)?;
    Ok((0..samples)
        .map(|i| {
            let t = i as f64 / sample_rate_hz;
            let u = (t / pass.step_s).min((points - 1) as f64 - 1e-12);
            let (j, w) = (u.floor() as usize, u - u.floor());
            let x = pass.positions_m[j] * (1.0 - w) + pass.positions_m[j + 1] * w;
            let retarded = t - delay(x);
            tracks
                .iter()
                .map(|(k, n, magnitude, phase)| {
                    let a = magnitude[j] * (1.0 - w) + magnitude[j + 1] * w;
                    let psi = phase[j] * (1.0 - w) + phase[j + 1] * w;
                    let n = *n as f64;
                    2.0 * a * (n * (omega * retarded + phasing.phase_rad(*k, t)) + psi).cos()
                })
                .sum::<f64>()
        })
        .collect())
}
