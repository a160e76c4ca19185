//! Rigid-body kinematics of rotating blades on a hub translating at constant velocity, in the
//! medium (air-at-rest) frame, with the analytic time derivatives F1A needs.

use nalgebra::Vector3;
use std::f64::consts::TAU;

pub use crate::geometry::Rotation;

/// Motion of a rotor: B equal blades turning at constant Ω on a hub moving at constant velocity.
///
/// Azimuth ψ is measured in the disc plane from `azimuth_zero`, right-handed about `axis`, so a ccw
/// blade's azimuth grows with time and a cw blade's falls. Blade k (k = 0..B) sits at
/// `ψ₁ + χ·2πk/B`, i.e. the blades follow blade 1 spaced in the sense of rotation.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorMotion {
    /// Number of blades B [-].
    pub blades: usize,
    /// Shaft speed Ω [rad/s], positive.
    pub omega_rad_s: f64,
    /// Rotation sense about `axis`: ccw is right-handed about it, cw left-handed.
    pub rotation: Rotation,
    /// Unit thrust direction.
    pub axis: Vector3<f64>,
    /// Unit in-plane direction of azimuth 0, orthogonal to `axis`.
    pub azimuth_zero: Vector3<f64>,
    /// Azimuth of blade 1 at t = 0 [rad].
    pub blade1_azimuth_rad: f64,
    /// Hub position at t = 0 [m].
    pub hub_m: Vector3<f64>,
    /// Hub velocity [m/s].
    pub velocity_m_s: Vector3<f64>,
}

/// Position and its first three time derivatives of a point on a blade.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMotion {
    /// Position in the medium frame [m].
    pub position: Vector3<f64>,
    /// Velocity [m/s].
    pub velocity: Vector3<f64>,
    /// Acceleration [m/s²].
    pub acceleration: Vector3<f64>,
    /// Time derivative of the acceleration [m/s³].
    pub jerk: Vector3<f64>,
}

impl RotorMotion {
    /// Revolution period [s].
    pub fn period_s(&self) -> f64 {
        TAU / self.omega_rad_s
    }

    /// In-plane unit vector 90° from `azimuth_zero` in the right-handed sense about `axis`.
    pub fn azimuth_ninety(&self) -> Vector3<f64> {
        self.axis.cross(&self.azimuth_zero)
    }

    /// Azimuth of blade `blade` (0-based) at time `t_s` [rad], unwrapped.
    pub fn blade_azimuth(&self, blade: usize, t_s: f64) -> f64 {
        let chi = self.rotation.sign();
        self.blade1_azimuth_rad + chi * (TAU * blade as f64 / self.blades as f64 + self.omega_rad_s * t_s)
    }

    /// Radial unit vector u(ψ) and its azimuthal companion w(ψ) = du/dψ.
    pub fn disc_axes(&self, azimuth_rad: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (s, c) = azimuth_rad.sin_cos();
        let e90 = self.azimuth_ninety();
        (self.azimuth_zero * c + e90 * s, e90 * c - self.azimuth_zero * s)
    }

    /// Motion of the point at `radius_m` on the blade axis of `blade` at time `t_s`.
    pub fn point(&self, blade: usize, radius_m: f64, t_s: f64) -> PointMotion {
        let chi = self.rotation.sign();
        let w0 = self.omega_rad_s;
        let (u, w) = self.disc_axes(self.blade_azimuth(blade, t_s));
        PointMotion {
            position: self.hub_m + self.velocity_m_s * t_s + u * radius_m,
            velocity: self.velocity_m_s + w * (radius_m * chi * w0),
            acceleration: u * (-radius_m * w0 * w0),
            jerk: w * (-radius_m * chi * w0 * w0 * w0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion(rotation: Rotation) -> RotorMotion {
        RotorMotion {
            blades: 3,
            omega_rad_s: 110.0,
            rotation,
            axis: Vector3::new(0.0, 0.6, 0.8),
            azimuth_zero: Vector3::new(1.0, 0.0, 0.0),
            blade1_azimuth_rad: 0.3,
            hub_m: Vector3::new(1.0, 2.0, 3.0),
            velocity_m_s: Vector3::new(28.0, 0.0, -1.0),
        }
    }

    /// Analytic derivatives against central differences of the next lower one (relative 1e-6).
    #[test]
    fn derivatives_match_finite_differences() {
        for rotation in [Rotation::Ccw, Rotation::Cw] {
            let m = motion(rotation);
            let (t, h) = (0.0123, 1e-6);
            let p = m.point(2, 0.9, t);
            let (a, b) = (m.point(2, 0.9, t - h), m.point(2, 0.9, t + h));
            let close = |fd: Vector3<f64>, exact: Vector3<f64>| (fd - exact).norm() <= 1e-6 * exact.norm();
            assert!(close((b.position - a.position) / (2.0 * h), p.velocity));
            assert!(close((b.velocity - a.velocity) / (2.0 * h), p.acceleration));
            assert!(close((b.acceleration - a.acceleration) / (2.0 * h), p.jerk));
        }
    }

    #[test]
    fn rotation_sense_follows_the_axis() {
        let m = motion(Rotation::Ccw);
        let p = m.point(0, 1.0, 0.0);
        let lever = p.position - m.hub_m;
        let spin = lever.cross(&(p.velocity - m.velocity_m_s));
        assert!(spin.dot(&m.axis) > 0.0, "ccw spins right-handed about the axis");
        let m = motion(Rotation::Cw);
        let p = m.point(0, 1.0, 0.0);
        let spin = (p.position - m.hub_m).cross(&(p.velocity - m.velocity_m_s));
        assert!(spin.dot(&m.axis) < 0.0);
    }

    #[test]
    fn blades_are_spaced_in_the_sense_of_rotation() {
        let m = motion(Rotation::Cw);
        let step = m.blade_azimuth(1, 0.0) - m.blade_azimuth(0, 0.0);
        assert!((step + TAU / 3.0).abs() < 1e-12);
    }
}
