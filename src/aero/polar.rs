//! Section lift and drag for any angle of attack: thin-airfoil lift with compressibility and a
//! low-Reynolds slope factor, a parabolic drag polar, Viterna post-stall, flat plate beyond 90°.
//!
//! Every coefficient is bounded for every angle, so no blade element ever returns an unbounded load.
//!
//! # Reference
//! - Lift: thin-airfoil theory C_l = 2π(α − α_L0) (Anderson, *Fundamentals of Aerodynamics* §4.8)
//!   with the Prandtl–Glauert factor 1/√(1 − M²) (ibid. §11.4).
//! - Lift-slope factor: measured slopes of NACA 4-digit sections are ≈ 0.1/deg = 0.91·2π at
//!   Re ≈ 3·10⁶ (Abbott & von Doenhoff, *Theory of Wing Sections*, app. IV) and fall at low Reynolds
//!   number (Selig et al., *Summary of Low-Speed Airfoil Data* vol. 1, 1995: ≈ 0.085–0.09/deg at
//!   Re = 10⁵). Here the factor varies log-linearly in Re between those two anchors.
//! - Profile drag: turbulent flat-plate friction C_f = 0.074·Re^−0.2 with the Hoerner thickness form
//!   factor, 2·C_f·(1 + 2 t/c + 60 (t/c)⁴) (Hoerner, *Fluid-Dynamic Drag* ch. 6), plus k·C_l².
//! - Post-stall: Viterna & Corrigan, "Fixed pitch rotor performance of large HAWTs", NASA CP-2230
//!   (1982), with C_D,max = 2.0 (flat plate of large aspect ratio).

use crate::aero::AeroError;

/// Constants of the section polar. Defaults are quoted with their source in the module doc.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolarOptions {
    /// Lift slope / 2π at and above `high_reynolds` (default 0.91) [-].
    pub slope_factor_high_re: f64,
    /// Lift slope / 2π at and below `low_reynolds` (default 0.82) [-].
    pub slope_factor_low_re: f64,
    /// Reynolds number of the high anchor (default 3·10⁶) [-].
    pub high_reynolds: f64,
    /// Reynolds number of the low anchor (default 10⁵) [-].
    pub low_reynolds: f64,
    /// Maximum lift coefficient at the high anchor (default 1.5; NACA 4412, Abbott) [-].
    pub cl_max_high_re: f64,
    /// Maximum lift coefficient at the low anchor (default 1.2; Selig) [-].
    pub cl_max_low_re: f64,
    /// Most negative lift coefficient before negative stall (default −0.8) [-].
    pub cl_min: f64,
    /// Drag rise k in C_d = C_d0 + k·C_l² (default 0.01) [-].
    pub drag_rise: f64,
    /// Drag coefficient of the section broadside to the flow (default 2.0) [-].
    pub cd_max: f64,
    /// Mach number where Prandtl–Glauert is capped (default 0.9) [-].
    pub mach_cap: f64,
}

impl Default for PolarOptions {
    fn default() -> Self {
        PolarOptions {
            slope_factor_high_re: 0.91,
            slope_factor_low_re: 0.82,
            high_reynolds: 3e6,
            low_reynolds: 1e5,
            cl_max_high_re: 1.5,
            cl_max_low_re: 1.2,
            cl_min: -0.8,
            drag_rise: 0.01,
            cd_max: 2.0,
            mach_cap: 0.9,
        }
    }
}

impl PolarOptions {
    /// `AeroError::Options` for the first constant outside its range: slope factors 0.3–1.2, low
    /// anchor 10³–10⁸, high anchor above 1.01 × low up to 10⁹, c_l,max 0.3–3, c_l,min −3 to −0.1,
    /// drag rise 0–0.2, c_d,max 0.5–3, Mach cap 0.3–0.95.
    pub fn validate(&self) -> Result<(), AeroError> {
        let check = |what: &'static str, v: f64, lo: f64, hi: f64, range: &'static str| {
            if v.is_finite() && v >= lo && v <= hi { Ok(()) } else { Err(AeroError::Options { what, value: v, range }) }
        };
        check("slope factor (high Re)", self.slope_factor_high_re, 0.3, 1.2, "[0.3, 1.2]")?;
        check("slope factor (low Re)", self.slope_factor_low_re, 0.3, 1.2, "[0.3, 1.2]")?;
        check("low Reynolds anchor", self.low_reynolds, 1e3, 1e8, "[1e3, 1e8]")?;
        check("high Reynolds anchor", self.high_reynolds, self.low_reynolds * 1.01, 1e9, "(low anchor, 1e9]")?;
        check("cl_max (high Re)", self.cl_max_high_re, 0.3, 3.0, "[0.3, 3]")?;
        check("cl_max (low Re)", self.cl_max_low_re, 0.3, 3.0, "[0.3, 3]")?;
        check("cl_min", self.cl_min, -3.0, -0.1, "[-3, -0.1]")?;
        check("drag rise", self.drag_rise, 0.0, 0.2, "[0, 0.2]")?;
        check("cd_max", self.cd_max, 0.5, 3.0, "[0.5, 3]")?;
        check("Mach cap", self.mach_cap, 0.3, 0.95, "[0.3, 0.95]")
    }

    /// The Reynolds-dependent part of the polar of one section.
    pub fn section(&self, reynolds: f64, thickness_ratio: f64, zero_lift_rad: f64) -> SectionPolar {
        let re = reynolds.max(1.0);
        let w = ((re.log10() - self.low_reynolds.log10()) / (self.high_reynolds.log10() - self.low_reynolds.log10()))
            .clamp(0.0, 1.0);
        let lerp = |lo: f64, hi: f64| lo + w * (hi - lo);
        let cf = 0.074 * re.powf(-0.2);
        let t = thickness_ratio;
        SectionPolar {
            slope_per_rad: std::f64::consts::TAU * lerp(self.slope_factor_low_re, self.slope_factor_high_re),
            zero_lift_rad,
            cl_max: lerp(self.cl_max_low_re, self.cl_max_high_re),
            cl_min: self.cl_min,
            cd0: 2.0 * cf * (1.0 + 2.0 * t + 60.0 * t.powi(4)),
            drag_rise: self.drag_rise,
            cd_max: self.cd_max,
            mach_cap: self.mach_cap,
        }
    }
}

/// The polar of one blade section at its Reynolds number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionPolar {
    /// Incompressible lift slope [1/rad].
    pub slope_per_rad: f64,
    /// Zero-lift angle of attack [rad].
    pub zero_lift_rad: f64,
    /// Maximum lift coefficient, interpolated to this Reynolds number [-].
    pub cl_max: f64,
    /// Most negative lift coefficient before negative stall [-].
    pub cl_min: f64,
    /// Zero-lift profile drag [-].
    pub cd0: f64,
    /// Drag rise k in C_d = C_d0 + k·C_l² [-].
    pub drag_rise: f64,
    /// Drag coefficient broadside to the flow [-].
    pub cd_max: f64,
    /// Mach number where Prandtl–Glauert is capped [-].
    pub mach_cap: f64,
}

/// Lift and drag coefficients of one element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// Lift coefficient, normal to the local flow [-].
    pub cl: f64,
    /// Drag coefficient, along the local flow [-].
    pub cd: f64,
    /// True when the angle lies beyond positive or negative stall.
    pub stalled: bool,
}

impl SectionPolar {
    /// Coefficients at angle of attack `alpha_rad` (from the chord line, any value) and Mach `mach`.
    pub fn coefficients(&self, alpha_rad: f64, mach: f64) -> Coefficients {
        use std::f64::consts::{FRAC_PI_2, PI};
        let m = mach.min(self.mach_cap);
        let slope = self.slope_per_rad / (1.0 - m * m).sqrt();
        // Angle from zero lift, wrapped to (−π, π].
        let mut a = (alpha_rad - self.zero_lift_rad).rem_euclid(2.0 * PI);
        if a > PI {
            a -= 2.0 * PI;
        }
        let stall_pos = self.cl_max / slope;
        let stall_neg = self.cl_min / slope;
        if a <= stall_pos && a >= stall_neg {
            let cl = slope * a;
            return Coefficients { cl, cd: self.cd0 + self.drag_rise * cl * cl, stalled: false };
        }
        if a.abs() > FRAC_PI_2 {
            // Flat plate: normal force only.
            return Coefficients {
                cl: 0.5 * self.cd_max * (2.0 * a).sin(),
                cd: self.cd0 + (self.cd_max - self.cd0) * a.sin().powi(2),
                stalled: true,
            };
        }
        // Viterna–Corrigan, matched to the attached polar at the stall point on this side.
        let (sign, a_s, cl_s) = if a > 0.0 { (1.0, stall_pos, self.cl_max) } else { (-1.0, -stall_neg, -self.cl_min) };
        let cd_s = self.cd0 + self.drag_rise * cl_s * cl_s;
        let (ss, cs) = a_s.sin_cos();
        let a2 = (cl_s - self.cd_max * ss * cs) * ss / (cs * cs);
        let b2 = (cd_s - self.cd_max * ss * ss) / cs;
        let x = a.abs();
        let (sx, cx) = x.sin_cos();
        Coefficients {
            cl: sign * (0.5 * self.cd_max * (2.0 * x).sin() + a2 * cx * cx / sx),
            cd: self.cd_max * sx * sx + b2 * cx,
            stalled: true,
        }
    }
}

/// Kinematic viscosity of air by Sutherland's law [m²/s].
pub fn kinematic_viscosity_m2_s(temperature_k: f64, density_kg_m3: f64) -> f64 {
    1.458e-6 * temperature_k.powf(1.5) / (temperature_k + 110.4) / density_kg_m3
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polar() -> SectionPolar {
        PolarOptions::default().section(1e6, 0.1, (-4f64).to_radians())
    }

    /// Attached range: C_l = a(α − α_L0) exactly, zero at α_L0 (1e-12).
    #[test]
    fn attached_is_linear() {
        let p = polar();
        assert!(p.coefficients(p.zero_lift_rad, 0.0).cl.abs() < 1e-12);
        let c = p.coefficients(0.05, 0.0);
        assert!((c.cl - p.slope_per_rad * (0.05 - p.zero_lift_rad)).abs() < 1e-12);
        assert!(!c.stalled);
    }

    /// Prandtl–Glauert: at M = 0.6 the attached lift grows by 1/0.8 (1e-12).
    #[test]
    fn prandtl_glauert() {
        let p = polar();
        let ratio = p.coefficients(0.02, 0.6).cl / p.coefficients(0.02, 0.0).cl;
        assert!((ratio - 1.25).abs() < 1e-12);
    }

    /// The post-stall model is continuous at both stall points and at ±90° (1e-9), and every
    /// coefficient is bounded by C_D,max over a fine sweep of all angles.
    #[test]
    fn bounded_and_continuous() {
        let p = polar();
        let a_s = p.cl_max / p.slope_per_rad + p.zero_lift_rad;
        let below = p.coefficients(a_s - 1e-12, 0.0);
        let above = p.coefficients(a_s + 1e-12, 0.0);
        assert!((below.cl - above.cl).abs() < 1e-9 && (below.cd - above.cd).abs() < 1e-9);
        let a_n = p.cl_min / p.slope_per_rad + p.zero_lift_rad;
        let below = p.coefficients(a_n - 1e-12, 0.0);
        let above = p.coefficients(a_n + 1e-12, 0.0);
        assert!((below.cl - above.cl).abs() < 1e-9 && (below.cd - above.cd).abs() < 1e-9);
        let ninety = std::f64::consts::FRAC_PI_2 + p.zero_lift_rad;
        let l = p.coefficients(ninety - 1e-12, 0.0);
        let r = p.coefficients(ninety + 1e-12, 0.0);
        assert!((l.cl - r.cl).abs() < 1e-9 && (l.cd - r.cd).abs() < 1e-9);
        for k in 0..=7200 {
            let a = (k as f64 / 20.0 - 180.0).to_radians();
            let c = p.coefficients(a, 0.5);
            assert!(c.cl.abs() <= 2.0 && c.cd > 0.0 && c.cd <= 2.0 + 1e-12, "{a} {c:?}");
        }
    }

    /// Profile drag at Re = 10⁶, t/c = 0.1: 2·0.074·10^−1.2·1.206 = 0.01126 (1e-5).
    #[test]
    fn profile_drag_level() {
        assert!((polar().cd0 - 0.011264).abs() < 1e-5, "{}", polar().cd0);
    }

    /// Sutherland at 288.15 K, 1.225 kg/m³: ν = 1.461·10⁻⁵ m²/s (ISA table), 0.2 %.
    #[test]
    fn viscosity() {
        let nu = kinematic_viscosity_m2_s(288.15, 1.225);
        assert!((nu / 1.4607e-5 - 1.0).abs() < 2e-3, "{nu}");
    }
}
