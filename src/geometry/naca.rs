//! NACA 4-digit sections: the mean camber line (for the zero-lift angle) and the section area (for
//! thickness noise).
//!
//! # Reference
//! Abbott & von Doenhoff, *Theory of Wing Sections* (1959), §6.4 (4-digit camber line and thickness
//! polynomial); Anderson, *Fundamentals of Aerodynamics*, §4.8 (thin-airfoil zero-lift angle).

use super::{GeometryError, check_range};
use std::f64::consts::PI;

/// Area of a NACA 4-digit section divided by t·c (t thickness ratio, c chord): twice the integral of
/// the standard thickness polynomial (trailing-edge coefficient −0.1015) over the unit chord [-].
pub const AREA_FACTOR: f64 = 0.6851;

/// A NACA 4-digit section `m p tt`: maximum camber `m` at chord fraction `p`, thickness ratio `tt`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Naca4 {
    /// Maximum camber as a fraction of the chord (the first digit / 100) [-].
    pub max_camber: f64,
    /// Chord fraction of the maximum camber (the second digit / 10) [-].
    pub camber_position: f64,
    /// Maximum thickness as a fraction of the chord [-].
    pub thickness_ratio: f64,
}

impl Naca4 {
    /// A section; rejects a maximum camber outside [0, 0.095], a camber position outside
    /// [0.05, 0.95] (checked for a cambered section only) and a thickness ratio outside
    /// [0.01, 0.4].
    pub fn new(max_camber: f64, camber_position: f64, thickness_ratio: f64) -> Result<Self, GeometryError> {
        let err = |what, value, range| move || GeometryError::Section { what, value, range };
        check_range(max_camber, 0.0, 0.095, err("max camber", max_camber, "[0, 0.095]"))?;
        if max_camber > 0.0 {
            check_range(camber_position, 0.05, 0.95, err("camber position", camber_position, "[0.05, 0.95]"))?;
        }
        check_range(thickness_ratio, 0.01, 0.4, err("thickness ratio", thickness_ratio, "[0.01, 0.4]"))?;
        Ok(Naca4 { max_camber, camber_position, thickness_ratio })
    }

    /// Camber-line ordinate y/c at chord fraction `x` ∈ [0, 1].
    pub fn camber(&self, x: f64) -> f64 {
        let (m, p) = (self.max_camber, self.camber_position);
        if m == 0.0 {
            0.0
        } else if x < p {
            m / (p * p) * (2.0 * p * x - x * x)
        } else {
            m / ((1.0 - p) * (1.0 - p)) * (1.0 - 2.0 * p + 2.0 * p * x - x * x)
        }
    }

    /// Camber-line slope dy/dx at chord fraction `x`.
    pub fn camber_slope(&self, x: f64) -> f64 {
        let (m, p) = (self.max_camber, self.camber_position);
        if m == 0.0 {
            0.0
        } else if x < p {
            2.0 * m / (p * p) * (p - x)
        } else {
            2.0 * m / ((1.0 - p) * (1.0 - p)) * (p - x)
        }
    }

    /// Half-thickness y_t/c of the standard NACA thickness distribution at chord fraction `x`.
    pub fn half_thickness(&self, x: f64) -> f64 {
        5.0 * self.thickness_ratio
            * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3) - 0.1015 * x.powi(4))
    }

    /// Thin-airfoil zero-lift angle [rad] (negative for positive camber):
    /// α_L0 = −(1/π)∫₀^π (dy/dx)(cos θ − 1) dθ with x = (1 − cos θ)/2.
    ///
    /// Evaluated in closed form per camber-line segment; exact for the piecewise-parabolic line.
    pub fn zero_lift_angle_rad(&self) -> f64 {
        let (m, p) = (self.max_camber, self.camber_position);
        if m == 0.0 {
            return 0.0;
        }
        // dy/dx = k·(p − x) = k·(p − 1/2 + cos θ/2) on each segment; integrate (cos θ − 1)·that.
        let seg = |k: f64, a: f64, b: f64| {
            let c0 = p - 0.5;
            // ∫ (cos θ − 1)(c0 + cos θ / 2) dθ = c0 sin θ + θ/4 + sin 2θ/8 − c0 θ − sin θ / 2
            let prim = |t: f64| c0 * t.sin() + t / 4.0 + (2.0 * t).sin() / 8.0 - c0 * t - t.sin() / 2.0;
            k * (prim(b) - prim(a))
        };
        let theta_p = (1.0 - 2.0 * p).acos();
        let front = seg(2.0 * m / (p * p), 0.0, theta_p);
        let back = seg(2.0 * m / ((1.0 - p) * (1.0 - p)), theta_p, PI);
        -(front + back) / PI
    }

    /// Cross-section area of this section at chord `chord_m` [m²]: 0.6851·t·c².
    pub fn area_m2(&self, chord_m: f64) -> f64 {
        AREA_FACTOR * self.thickness_ratio * chord_m * chord_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NACA 2412 thin-airfoil zero-lift angle −2.077° (Anderson, Example 4.6); tolerance 0.005°.
    #[test]
    fn zero_lift_angle_naca2412() {
        let s = Naca4::new(0.02, 0.4, 0.12).unwrap();
        assert!((s.zero_lift_angle_rad().to_degrees() + 2.077).abs() < 0.005);
    }

    /// Closed form vs a 20000-point midpoint rule of the defining integral, NACA 4412; 1e-6 rad.
    #[test]
    fn zero_lift_angle_matches_quadrature() {
        let s = Naca4::new(0.04, 0.4, 0.12).unwrap();
        let n = 20_000;
        let h = PI / n as f64;
        let q: f64 = (0..n)
            .map(|i| {
                let t = (i as f64 + 0.5) * h;
                s.camber_slope((1.0 - t.cos()) / 2.0) * (t.cos() - 1.0) * h
            })
            .sum::<f64>()
            / -PI;
        assert!((s.zero_lift_angle_rad() - q).abs() < 1e-6);
        assert_eq!(Naca4::new(0.0, 0.0, 0.12).unwrap().zero_lift_angle_rad(), 0.0);
    }

    /// 0.6851 is twice the integral of the thickness polynomial per unit t; midpoint rule, 2e-4.
    #[test]
    fn area_factor_is_the_thickness_integral() {
        let s = Naca4::new(0.04, 0.4, 0.1).unwrap();
        let n = 200_000;
        let area: f64 = (0..n).map(|i| 2.0 * s.half_thickness((i as f64 + 0.5) / n as f64) / n as f64).sum();
        assert!((area / 0.1 - AREA_FACTOR).abs() < 2e-4, "{}", area / 0.1);
        assert!((s.area_m2(0.2) - 0.6851 * 0.1 * 0.04).abs() < 1e-15);
    }

    /// The camber line is continuous at p and peaks there at m.
    #[test]
    fn camber_line_peak() {
        let s = Naca4::new(0.04, 0.4, 0.12).unwrap();
        assert!((s.camber(0.4) - 0.04).abs() < 1e-15);
        assert!((s.camber(0.4 - 1e-9) - s.camber(0.4 + 1e-9)).abs() < 1e-9);
        assert!(s.camber(0.0).abs() < 1e-15 && s.camber(1.0).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_sections() {
        assert!(Naca4::new(0.2, 0.4, 0.12).is_err());
        assert!(Naca4::new(0.04, 0.4, 0.0).is_err());
        assert!(Naca4::new(0.04, f64::NAN, 0.12).is_err());
    }
}
