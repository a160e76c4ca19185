//! Farassat's formulation 1A for compact (lifting-line) source elements, and the closed-form
//! reception time at a constant-velocity observer.
//!
//! # Reference
//! F. Farassat, "Derivation of Formulations 1 and 1A of Farassat", NASA/TM-2007-214853.
//! Compact monopole: R. Lopes, "Compact Assumption Applied to the Monopole Term of Farassat's
//! Formulations", AIAA 2016-2721: `4π p_T = ρ₀ V ∂²/∂t² [1/(r|1−M_r|)]` with V = Λ·Δr.
//! Compact dipole (formulation 1): `4π p_L = (1/c) ∂/∂t [f·r̂/(r|1−M_r|)] + [f·r̂/(r²|1−M_r|)]`.
//! Observer-time derivatives are `∂/∂t = 1/(1−M_r) ∂/∂τ` at a fixed observer position; the
//! observer's own motion only selects which position is used.

use nalgebra::Vector3;

/// Kinematic and load state of one compact source element at one source time τ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceSample {
    /// Source time τ [s].
    pub tau_s: f64,
    /// Position y and its derivatives y', y'', y''' [m, m/s, m/s², m/s³].
    pub y: Vector3<f64>,
    pub y1: Vector3<f64>,
    pub y2: Vector3<f64>,
    pub y3: Vector3<f64>,
    /// Force per unit span exerted *on the fluid* and its time derivative [N/m, N/(m·s)].
    pub f: Vector3<f64>,
    pub f1: Vector3<f64>,
}

/// Signal received from one source sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Received {
    /// Reception time t [s].
    pub t_s: f64,
    pub thickness_pa: f64,
    pub loading_pa: f64,
    /// Source Mach number towards the observer, M_r = y'·r̂/c.
    pub mach_r: f64,
    /// Source–observer distance at emission → reception [m].
    pub distance_m: f64,
}

/// Constants of one element: `ρ₀·Λ·Δr/(4π)` and `Δr/(4π·c)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementConstants {
    pub thickness: f64,
    pub loading: f64,
}

impl ElementConstants {
    pub fn new(density_kg_m3: f64, speed_of_sound_m_s: f64, area_m2: f64, span_m: f64) -> Self {
        let four_pi = 4.0 * std::f64::consts::PI;
        ElementConstants {
            thickness: density_kg_m3 * area_m2 * span_m / four_pi,
            loading: span_m / (four_pi * speed_of_sound_m_s),
        }
    }
}

/// Reception delay t − τ of a signal emitted at τ from a point at `r0` = x(τ) − y(τ) relative to an
/// observer moving at constant `observer_velocity` (subsonic), in a medium at rest:
/// `t − τ = (|r|/c)·(M_or + √(M_or² + 1 − M_o²))/(1 − M_o²)`.
#[inline]
pub fn reception_delay(r0: Vector3<f64>, observer_velocity: Vector3<f64>, c: f64) -> f64 {
    let r = r0.norm();
    if r == 0.0 {
        return 0.0;
    }
    let mo2 = observer_velocity.norm_squared() / (c * c);
    let mor = observer_velocity.dot(&r0) / (r * c);
    (r / c) * (mor + (mor * mor + 1.0 - mo2).sqrt()) / (1.0 - mo2)
}

/// Pressure from one compact element sample at the observer that sits at `observer_at_tau` at the
/// emission time and moves at `observer_velocity`.
#[inline]
pub fn compact_f1a(
    s: &SourceSample,
    k: ElementConstants,
    observer_at_tau: Vector3<f64>,
    observer_velocity: Vector3<f64>,
    c: f64,
) -> Received {
    let r0 = observer_at_tau - s.y;
    let delay = reception_delay(r0, observer_velocity, c);
    let rv = r0 + observer_velocity * delay;
    let r = c * delay;
    let inv_r = 1.0 / r;
    let rhat = rv * inv_r;

    // rv' = −y', rv'' = −y'' at fixed observer position.
    let r1 = -rhat.dot(&s.y1);
    let r2 = (s.y1.norm_squared() - rv.dot(&s.y2) - r1 * r1) * inv_r;
    let rhat1 = (-s.y1 - rhat * r1) * inv_r;
    let rhat2 = (rv * (2.0 * r1 * r1 * inv_r) - rv * r2 + s.y1 * (2.0 * r1) - s.y2 * r) * (inv_r * inv_r);

    let inv_c = 1.0 / c;
    let mr = s.y1.dot(&rhat) * inv_c;
    let mr1 = (s.y2.dot(&rhat) + s.y1.dot(&rhat1)) * inv_c;
    let mr2 = (s.y3.dot(&rhat) + 2.0 * s.y2.dot(&rhat1) + s.y1.dot(&rhat2)) * inv_c;

    // R_nm = r^−n (1 − M_r)^−m and their τ-derivatives.
    let r01 = 1.0 / (1.0 - mr);
    let r11 = inv_r * r01;
    let r02 = r01 * r01;
    let r21 = r11 * inv_r;
    let r10d = -inv_r * inv_r * r1;
    let r01d = r02 * mr1;
    let g = -inv_r * r1 + r01 * mr1;
    let r11d = g * r11;
    let r11dd = (-r10d * r1 - inv_r * r2 + r01d * mr1 + r01 * mr2) * r11 + g * r11d;

    let thickness = k.thickness * (r02 * r11dd + r01 * r01d * r11d);
    let d1a = rhat * (r01 * r11);
    let e1a = (rhat * r11d + rhat1 * r11) * r01 + rhat * (c * r21);
    let loading = k.loading * (s.f1.dot(&d1a) + s.f.dot(&e1a));

    Received { t_s: s.tau_s + delay, thickness_pa: thickness, loading_pa: loading, mach_r: mr, distance_m: r }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed-form delay against bisection of t − τ − |x(t) − y(τ)|/c = 0 (1e-12 s).
    #[test]
    fn reception_delay_matches_a_root_finder() {
        let c = 340.0;
        let cases = [
            (Vector3::new(30.0, -4.0, 2.0), Vector3::new(0.0, 0.0, 0.0)),
            (Vector3::new(30.0, -4.0, 2.0), Vector3::new(68.0, 0.0, 10.0)),
            (Vector3::new(-150.0, 20.0, -150.0), Vector3::new(-100.0, 30.0, 50.0)),
            (Vector3::new(0.0, 0.0, 1e-3), Vector3::new(0.0, 0.0, 300.0)),
        ];
        for (r0, v) in cases {
            let residual = |dt: f64| dt - (r0 + v * dt).norm() / c;
            let (mut lo, mut hi) = (0.0, 10.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if residual(mid) > 0.0 { hi = mid } else { lo = mid }
            }
            let exact = reception_delay(r0, v, c);
            assert!((exact - 0.5 * (lo + hi)).abs() < 1e-12, "{r0:?} {v:?}");
        }
    }
}
