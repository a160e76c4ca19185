//! A rigid rotor: blade, size, speed, rotation sense, root cut-out and collective pitch.

use super::{BladeTable, GeometryError, check_range};

/// Rotation sense (SPEC §1): χ = +1 counter-clockwise seen from above — right-handed about the
/// rotor axis (thrust direction) for any axis — and −1 clockwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rotation {
    /// Counter-clockwise seen from above, χ = +1.
    Ccw,
    /// Clockwise seen from above, χ = −1.
    Cw,
}

impl Rotation {
    /// χ: +1 for ccw, −1 for cw.
    pub fn sign(self) -> f64 {
        match self {
            Rotation::Ccw => 1.0,
            Rotation::Cw => -1.0,
        }
    }

    /// The other sense (χ → −χ).
    pub fn opposite(self) -> Rotation {
        match self {
            Rotation::Ccw => Rotation::Cw,
            Rotation::Cw => Rotation::Ccw,
        }
    }
}

/// A rigid, non-flapping rotor with identical, equally spaced blades.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rotor {
    /// Blade geometry, shared by every blade.
    pub blade: BladeTable,
    /// Tip radius [m].
    pub radius_m: f64,
    /// Number of blades [-].
    pub blade_count: usize,
    /// Shaft speed, always positive; the sense is `rotation` [rad/s].
    pub omega_rad_s: f64,
    /// Rotation sense seen from above (SPEC §1).
    pub rotation: Rotation,
    /// Inner end of the lifting blade as a fraction of the tip radius [-].
    pub root_cutout: f64,
    /// Collective pitch added on top of the built-in twist (and its offset) [rad].
    pub collective_rad: f64,
}

impl Rotor {
    /// A rotor at zero collective; rejects a radius outside [0.001, 50] m, a blade count outside 1
    /// to 12, a shaft speed outside (0, 1e5] rad/s, a root cut-out outside the blade table and a
    /// table that does not reach the tip.
    pub fn new(
        blade: BladeTable,
        radius_m: f64,
        blade_count: usize,
        omega_rad_s: f64,
        rotation: Rotation,
        root_cutout: f64,
    ) -> Result<Self, GeometryError> {
        let err = |what, value, range| move || GeometryError::Rotor { what, value, range };
        check_range(radius_m, 1e-3, 50.0, err("radius [m]", radius_m, "[0.001, 50] m"))?;
        check_range(blade_count as f64, 1.0, 12.0, err("blade count", blade_count as f64, "1 to 12"))?;
        check_range(omega_rad_s, 1e-3, 1e5, err("shaft speed [rad/s]", omega_rad_s, "(0, 1e5] rad/s"))?;
        let (first, last) = blade.span_fraction();
        if !(root_cutout.is_finite() && root_cutout >= first && root_cutout < last) {
            return Err(GeometryError::RootCutout { root: root_cutout, first, last });
        }
        if last < 1.0 {
            return Err(GeometryError::Rotor {
                what: "last blade station r/R",
                value: last,
                range: "1 (the table must reach the tip)",
            });
        }
        Ok(Rotor { blade, radius_m, blade_count, omega_rad_s, rotation, root_cutout, collective_rad: 0.0 })
    }

    /// The same rotor at collective `collective_rad` [rad].
    pub fn with_collective(&self, collective_rad: f64) -> Rotor {
        Rotor { collective_rad, ..self.clone() }
    }

    /// The same rotor turning the other way (its mirror image about the x–z plane).
    pub fn with_rotation(&self, rotation: Rotation) -> Rotor {
        Rotor { rotation, ..self.clone() }
    }

    /// Tip speed Ω·R [m/s].
    pub fn tip_speed_m_s(&self) -> f64 {
        self.omega_rad_s * self.radius_m
    }

    /// Disc area π·R² [m²].
    pub fn disc_area_m2(&self) -> f64 {
        std::f64::consts::PI * self.radius_m * self.radius_m
    }

    /// Total pitch of the chord line at `r_over_radius`: twist + offset + collective [rad].
    pub fn pitch_rad(&self, r_over_radius: f64) -> f64 {
        self.blade.pitch_rad(r_over_radius) + self.collective_rad
    }

    /// Shaft speed [rpm].
    pub fn rpm(&self) -> f64 {
        self.omega_rad_s * 60.0 / std::f64::consts::TAU
    }
}
