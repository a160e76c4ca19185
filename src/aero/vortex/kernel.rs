//! Biot–Savart law of straight vortex segments with viscous cores, and its far-field multipole
//! form.
//!
//! A segment from a to b of circulation Γ induces at p (r₁ = p − a, r₂ = p − b, r₀ = b − a)
//! u = Γ/(4π) · (r₁ × r₂)/|r₁ × r₂|² · r₀·(r₁/|r₁| − r₂/|r₂|) (Katz & Plotkin eq. 10.115), which is
//! singular on the segment's line. The core desingularises it through the distance h from that line:
//! the factor h²/(r_c² + h²) of the Kaufmann–Scully profile (n = 1) or h²/√(r_c⁴ + h⁴) of the
//! Vatistas n = 2 profile, both tending to the potential vortex far from the core.
//!
//! # Reference
//! Katz & Plotkin, *Low-Speed Aerodynamics* 2nd ed. (2001), §10.4.5; Vatistas, Kozel & Mih, "A
//! simpler model for concentrated vortices", Exp. Fluids 11 (1991) 73–76; Bhagwat & Leishman,
//! "Generalized viscous vortex model for application to free-vortex wake and aeroacoustic
//! calculations", AHS Forum 58 (2002); Leishman, *Principles of Helicopter Aerodynamics* 2nd ed.
//! (2006), §10.7.

use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// Velocity profile of a vortex core.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CoreProfile {
    /// Kaufmann–Scully, Vatistas n = 1: v_θ ∝ r/(r_c² + r²).
    KaufmannScully,
    /// Vatistas n = 2: v_θ ∝ r/√(r_c⁴ + r⁴), the rolled-up tip vortex.
    Vatistas2,
}

/// Geometry of one straight vortex segment and its core.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentGeometry {
    /// Start point a; positive circulation runs from a to b [m].
    pub start_m: Vector3<f64>,
    /// End point b [m].
    pub end_m: Vector3<f64>,
    /// Core radius [m].
    pub core_m: f64,
    /// Velocity profile of the core.
    pub profile: CoreProfile,
}

impl SegmentGeometry {
    /// Midpoint (a + b)/2 [m].
    pub fn midpoint(&self) -> Vector3<f64> {
        0.5 * (self.start_m + self.end_m)
    }
}

/// Velocity induced at `p` by `segment` carrying `gamma` [m²/s] from its start to its end [m/s].
#[inline]
pub fn segment_velocity(p: &Vector3<f64>, segment: &SegmentGeometry, gamma: f64) -> Vector3<f64> {
    let r1 = p - segment.start_m;
    let r2 = p - segment.end_m;
    let r0 = segment.end_m - segment.start_m;
    let n1 = r1.norm();
    let n2 = r2.norm();
    let l2 = r0.norm_squared();
    let tiny = 1e-24;
    if gamma == 0.0 || n1 * n1 < tiny || n2 * n2 < tiny || l2 < tiny {
        return Vector3::zeros();
    }
    let cross = r1.cross(&r2);
    let c2 = cross.norm_squared();
    let dot = r0.dot(&(r1 / n1 - r2 / n2));
    let h2 = c2 / l2;
    let rc2 = segment.core_m * segment.core_m;
    let denominator = match segment.profile {
        CoreProfile::KaufmannScully => l2 * (rc2 + h2),
        CoreProfile::Vatistas2 => l2 * (rc2 * rc2 + h2 * h2).sqrt(),
    };
    if denominator < tiny {
        return Vector3::zeros();
    }
    cross * (gamma * dot / (4.0 * PI * denominator))
}

/// Multipole moments of a set of segments about `centre`: A = Σ Γ·r₀ (vortex-element strength) and
/// M = Σ Γ·r₀ ⊗ (m − centre) (m the segment midpoint). A straight segment has no first moment about
/// its own midpoint, so these give the far field to second order in size/distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Multipole {
    /// Expansion centre [m].
    pub centre_m: Vector3<f64>,
    /// A = Σ Γ·r₀ [m³/s].
    pub strength: Vector3<f64>,
    /// M = Σ Γ·r₀ ⊗ (m − centre) [m⁴/s].
    pub first_moment: Matrix3<f64>,
}

impl Multipole {
    /// No segments yet, about `centre_m` [m].
    pub fn zero(centre_m: Vector3<f64>) -> Self {
        Multipole { centre_m, strength: Vector3::zeros(), first_moment: Matrix3::zeros() }
    }

    /// Adds `segment` carrying `gamma` [m²/s] from its start to its end.
    pub fn add(&mut self, segment: &SegmentGeometry, gamma: f64) {
        let alpha = (segment.end_m - segment.start_m) * gamma;
        self.strength += alpha;
        self.first_moment += alpha * (segment.midpoint() - self.centre_m).transpose();
    }

    /// Far-field velocity at `p`: u = (1/4π)[A × d/|d|³ − W/|d|³ + 3(M·d) × d/|d|⁵], d = p − centre,
    /// W_i = ε_ijk M_jk (Taylor expansion of the vortex-particle kernel about the centre).
    #[inline]
    pub fn velocity(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let d = p - self.centre_m;
        let r2 = d.norm_squared();
        let r = r2.sqrt();
        let inv3 = 1.0 / (r2 * r);
        let m = &self.first_moment;
        let w = Vector3::new(m[(1, 2)] - m[(2, 1)], m[(2, 0)] - m[(0, 2)], m[(0, 1)] - m[(1, 0)]);
        let md = m * d;
        (self.strength.cross(&d) * inv3 - w * inv3 + md.cross(&d) * (3.0 * inv3 / r2)) / (4.0 * PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn segment(a: [f64; 3], b: [f64; 3], core_m: f64, profile: CoreProfile) -> SegmentGeometry {
        SegmentGeometry { start_m: Vector3::from(a), end_m: Vector3::from(b), core_m, profile }
    }

    /// A long segment along z with a negligible core is the infinite line vortex Γ/(2πh) in the
    /// right-handed sense: at (h, 0, 0) the velocity is +y (relative 1e-6 for a 2·10⁴ h long line).
    #[test]
    fn long_segment_is_a_line_vortex() {
        let s = segment([0.0, 0.0, -1e4], [0.0, 0.0, 1e4], 1e-9, CoreProfile::KaufmannScully);
        let u = segment_velocity(&Vector3::new(1.0, 0.0, 0.0), &s, 2.0);
        assert!((u.y - 2.0 / (2.0 * PI)).abs() < 1e-6 && u.x.abs() < 1e-12 && u.z.abs() < 1e-12, "{u}");
    }

    /// Inside the core both profiles follow their closed forms: at h = r_c the Kaufmann–Scully
    /// vortex gives half the potential speed, Vatistas n = 2 gives 1/√2 of it (1e-6).
    #[test]
    fn core_profiles() {
        let p = Vector3::new(0.1, 0.0, 0.0);
        let potential = 1.0 / (2.0 * PI * 0.1);
        let ks = segment([0.0, 0.0, -1e4], [0.0, 0.0, 1e4], 0.1, CoreProfile::KaufmannScully);
        let v2 = segment([0.0, 0.0, -1e4], [0.0, 0.0, 1e4], 0.1, CoreProfile::Vatistas2);
        assert!((segment_velocity(&p, &ks, 1.0).y / potential - 0.5).abs() < 1e-6);
        assert!((segment_velocity(&p, &v2, 1.0).y / potential - 0.5f64.sqrt()).abs() < 1e-6);
        // On the line itself the core gives zero, not NaN.
        assert_eq!(segment_velocity(&Vector3::zeros(), &ks, 1.0), Vector3::zeros());
    }

    /// The multipole of a cluster of segments of size s at distance d agrees with the direct sum to
    /// O((s/d)³): relative error below 1 % at d = 10 s for a random-looking cluster.
    #[test]
    fn multipole_far_field() {
        let segments: Vec<SegmentGeometry> = (0..20)
            .map(|i| {
                let t = i as f64;
                let a = [0.3 * (1.3 * t).sin(), 0.3 * (0.7 * t).cos(), 0.2 * (2.1 * t).sin()];
                let b = [a[0] + 0.1 * t.cos(), a[1] + 0.1 * (0.5 * t).sin(), a[2] + 0.05];
                segment(a, b, 0.01, CoreProfile::KaufmannScully)
            })
            .collect();
        let gammas: Vec<f64> = (0..20).map(|i| 1.0 + 0.3 * (i as f64).sin()).collect();
        let mut m = Multipole::zero(Vector3::new(0.02, -0.01, 0.03));
        segments.iter().zip(&gammas).for_each(|(s, g)| m.add(s, *g));
        let p = Vector3::new(4.0, 2.0, -3.0);
        let direct: Vector3<f64> = segments.iter().zip(&gammas).map(|(s, g)| segment_velocity(&p, s, *g)).sum();
        let err = (m.velocity(&p) - direct).norm() / direct.norm();
        assert!(err < 1e-2, "{err}");
    }
}
