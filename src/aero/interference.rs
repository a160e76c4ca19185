//! Rotor–rotor wake interference: the extra inflow a rotor receives from the wakes of the rotors
//! upstream of it (rear rotors of a multirotor in edgewise flight).
//!
//! Model (all discs parallel, one hub frame: x nose, y left, z up along the disc normal n).
//! Rotor j's wake is a skewed cylinder of radius R leaving hub j along
//! d_j = unit(−V − (v̄_j + Δv_j)·n): the free stream relative to the hub plus the rotor's mean
//! induced velocity v̄_j (Glauert momentum theory; this is the wake skew tan χ = μ/λ) and the inflow
//! Δv_j it ingests itself. For rotor k at hub offset Δ = p_k − p_j:
//! s = Δ·d_j (distance downstream along the wake), e = Δ − s·d_j (miss vector across the wake),
//! h = e·m̂ with m̂ = unit(n − (n·d_j)·d_j) (miss distance in the plane of wake and disc normal,
//! "vertical"), ℓ = |e − h·m̂| (lateral miss). Rotor k receives a uniform extra normal inflow
//!
//!   Δv_k = κ · Σ_j f(s)·A(ℓ)·G(h) · v̄_j
//!
//! - f(s) = max(s, 0)/√(s² + R²): wake development downstream, the growth term of the
//!   vortex-cylinder axial development v(s)/v̄ = 1 + s/√(s² + R²); zero beside or ahead of the
//!   generating disc, → 1 far downstream;
//! - A(ℓ) = (2/π)·(acos q − q·√(1 − q²)), q = ℓ/2R ≤ 1: lens area of two discs of radius R whose
//!   centres are ℓ apart, over πR² (lateral overlap of the two discs seen along the wake);
//! - G(h) = b²/(b² + h²), b = πR/4: downwash of the rolled-up trailing vortex pair of an elliptically
//!   loaded disc (vortex semi-span πR/4) at height h above the pair's centre, relative to its value
//!   at the centre (Biot–Savart of two line vortices);
//! - κ: far-wake downwash factor. Momentum theory gives 2v̄ in a fully developed wake (the
//!   wing–tail analogy: tail downwash twice the wing's induced angle); the rolled-up pair gives
//!   8/π²·2 ≈ 1.6 at its centre. κ = 0 is the isolated-rotor model.
//!
//! In hover and axial flight the wake is along −n: rotors side by side in one plane are beside the
//! wake (s = 0) and outside its tube (ℓ ≥ 2R), so they receive nothing. Δv enters the rotor model as
//! part of the onset flow through the disc (`OperatingPoint::interference_inflow_m_s`).
//!
//! # Reference
//! Leishman, *Principles of Helicopter Aerodynamics* 2nd ed. (2006): ch. 2 (momentum theory in
//! hover and forward flight, far-wake velocity 2v̄, wake skew), ch. 10 (vortex-cylinder wake
//! development), ch. 13 (interactional aerodynamics, tandem rotors, wing–tail analogy); Glauert,
//! ARC R&M 1111 (1926) (forward-flight momentum); McCormick, *Aerodynamics, Aeronautics, and Flight
//! Mechanics* 2nd ed. (1995), ch. 4 (roll-up of an elliptic wake to vortices πb/4 apart, downwash
//! at the tail).

use super::inflow::solve_decreasing;
use super::{AeroError, OperatingPoint};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The wake interference model and its one constant.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WakeInterference {
    /// κ: downwash a fully overlapped rotor receives far downstream, over the generating rotor's
    /// mean induced velocity (0 = isolated rotors; 2 = fully developed momentum wake) [-].
    pub far_wake_factor: f64,
}

impl Default for WakeInterference {
    /// Isolated rotors (κ = 0).
    fn default() -> Self {
        WakeInterference { far_wake_factor: 0.0 }
    }
}

impl WakeInterference {
    /// The model with far-wake factor `far_wake_factor` (κ, 0 to 4).
    pub fn new(far_wake_factor: f64) -> Result<Self, AeroError> {
        if !(far_wake_factor.is_finite() && (0.0..=4.0).contains(&far_wake_factor)) {
            return Err(AeroError::Options { what: "far-wake factor", value: far_wake_factor, range: "0 to 4" });
        }
        Ok(WakeInterference { far_wake_factor })
    }

    /// True when no rotor can influence another (κ = 0).
    pub fn is_isolated(&self) -> bool {
        self.far_wake_factor == 0.0
    }

    /// Extra normal inflow of every rotor (positive down through the disc) [m/s], given each
    /// rotor's hub position `hubs_m` (hub frame, all discs parallel) [m], its thrust `thrust_n` [N]
    /// and the extra inflow it currently ingests `extra_inflow_m_s`, at `op` (shared by all hubs).
    ///
    /// Errors only if a rotor's momentum balance has no root (a non-finite input).
    pub fn extra_inflow_m_s(
        &self,
        hubs_m: &[Vector3<f64>],
        radius_m: f64,
        op: &OperatingPoint,
        thrust_n: &[f64],
        extra_inflow_m_s: &[f64],
    ) -> Result<Vec<f64>, AeroError> {
        let n = hubs_m.len();
        if self.is_isolated() {
            return Ok(vec![0.0; n]);
        }
        let area = PI * radius_m * radius_m;
        let wakes: Vec<(f64, Vector3<f64>)> = (0..n)
            .map(|j| {
                let v = mean_induced_velocity_m_s(
                    thrust_n[j],
                    op.air.density_kg_m3,
                    area,
                    &op.hub_velocity_m_s,
                    extra_inflow_m_s[j],
                )?;
                Ok((v, wake_direction(&op.hub_velocity_m_s, v + extra_inflow_m_s[j])))
            })
            .collect::<Result<_, AeroError>>()?;
        let inflow = (0..n)
            .map(|k| {
                let sum: f64 = (0..n)
                    .filter(|&j| j != k)
                    .map(|j| {
                        let (v, d) = wakes[j];
                        overlap_factor(&(hubs_m[k] - hubs_m[j]), &d, radius_m) * v
                    })
                    .sum();
                self.far_wake_factor * sum
            })
            .collect();
        Ok(inflow)
    }
}

/// Unit direction along which a rotor's wake leaves the disc: the free stream relative to the hub
/// (−`hub_velocity_m_s`) plus `downwash_m_s` along −z (hub frame).
pub fn wake_direction(hub_velocity_m_s: &Vector3<f64>, downwash_m_s: f64) -> Vector3<f64> {
    let w = -hub_velocity_m_s - Vector3::new(0.0, 0.0, downwash_m_s);
    let norm = w.norm();
    if norm > 0.0 { w / norm } else { -Vector3::z() }
}

/// Geometric factor f(s)·A(ℓ)·G(h) ∈ [0, 1] of a rotor at `offset_m` from the generating hub in the
/// wake along the unit `wake_direction`, both rotors of radius `radius_m` with discs normal to z.
pub fn overlap_factor(offset_m: &Vector3<f64>, wake_direction: &Vector3<f64>, radius_m: f64) -> f64 {
    let d = *wake_direction;
    let s = offset_m.dot(&d);
    if s <= 0.0 {
        return 0.0;
    }
    let e = offset_m - s * d;
    let normal = Vector3::z();
    let m = normal - normal.dot(&d) * d;
    // A wake along the disc normal (hover, axial flight) has no "vertical" direction across it: the
    // whole miss vector is lateral.
    let (h, lateral) = if m.norm() > 1e-12 {
        let m = m / m.norm();
        let h = e.dot(&m);
        (h, (e - h * m).norm())
    } else {
        (0.0, e.norm())
    };
    let development = s / (s * s + radius_m * radius_m).sqrt();
    let b = PI * radius_m / 4.0;
    let vertical = b * b / (b * b + h * h);
    development * lens_fraction(lateral / (2.0 * radius_m)) * vertical
}

/// Overlap area of two equal circles whose centres are 2q radii apart, over one circle's area.
fn lens_fraction(q: f64) -> f64 {
    if q >= 1.0 {
        return 0.0;
    }
    2.0 / PI * (q.acos() - q * (1.0 - q * q).sqrt())
}

/// Glauert mean induced velocity of a rotor of disc area `disc_area_m2` carrying `thrust_n` at hub
/// velocity `hub_velocity_m_s` with extra inflow `extra_inflow_m_s` [m/s]:
/// v̄ = T / (2ρA·√(V∥² + (V_z + Δv + v̄)²)), positive down; 0 for a non-positive thrust.
pub fn mean_induced_velocity_m_s(
    thrust_n: f64,
    density_kg_m3: f64,
    disc_area_m2: f64,
    hub_velocity_m_s: &Vector3<f64>,
    extra_inflow_m_s: f64,
) -> Result<f64, AeroError> {
    if thrust_n.is_nan() || thrust_n <= 0.0 {
        return Ok(0.0);
    }
    let v = hub_velocity_m_s;
    let v_par2 = v.x * v.x + v.y * v.y;
    let axial = v.z + extra_inflow_m_s;
    let target = thrust_n / (2.0 * density_kg_m3 * disc_area_m2);
    let hover = target.sqrt();
    // h is positive at v̄ = 0 and falls without bound, so the search from the hover value brackets
    // a root (the normal working state's) whatever the onset flow.
    let h = |x: f64| target - x * (v_par2 + (axial + x).powi(2)).sqrt();
    solve_decreasing(h, hover, 0.1 * hover, 1e-12 * hover.max(1.0), 1e3 * hover.max(1.0), 400)
        .ok_or(AeroError::OperatingPoint { what: "rotor thrust without a momentum inflow [N]", value: thrust_n })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lens fraction: 1 at coincidence, 0 at touching discs, 0.391 at q = 0.5 (hand value
    /// (2/π)(π/3 − √3/4), 1e-12).
    #[test]
    fn lens_values() {
        assert!((lens_fraction(0.0) - 1.0).abs() < 1e-12);
        assert_eq!(lens_fraction(1.0), 0.0);
        let want = 2.0 / PI * (PI / 3.0 - 3f64.sqrt() / 4.0);
        assert!((lens_fraction(0.5) - want).abs() < 1e-12);
    }

    /// Momentum: hover v̄ = √(T/2ρA); edgewise at V ≫ v̄, v̄ → T/(2ρAV) (1e-9 relative, and 1 %).
    #[test]
    fn glauert_limits() {
        let (t, rho, a) = (735.75, 1.17473, PI * 1.21);
        let hover = mean_induced_velocity_m_s(t, rho, a, &Vector3::zeros(), 0.0).unwrap();
        assert!((hover / (t / (2.0 * rho * a)).sqrt() - 1.0).abs() < 1e-9);
        let fast = mean_induced_velocity_m_s(t, rho, a, &Vector3::new(100.0, 0.0, 0.0), 0.0).unwrap();
        assert!((fast / (t / (2.0 * rho * a * 100.0)) - 1.0).abs() < 0.01);
        assert_eq!(mean_induced_velocity_m_s(-1.0, rho, a, &Vector3::zeros(), 0.0), Ok(0.0));
    }
}
