//! Multirotor layouts of SPEC §1/§3: rotors on a regular polygon in a plane above the fuselage.
//!
//! Rotor k (k = 1..N) sits at hub azimuth φ_k = −(2k−1)·180°/N (0 on +x, positive ccw from above),
//! so rotor 1 is the first rotor clockwise from the flight direction and numbering runs clockwise.
//! Odd rotors turn ccw, even rotors cw.
//!
//! # Reference
//! Thesis §3.2.2, figure 3.5 and table 3.3 (layouts, numbering, masses, hub distances).

use super::{DragModel, GeometryError, Rotation, check_range};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Standard gravity [m/s²].
pub const GRAVITY_M_S2: f64 = 9.80665;

/// One rotor position on the airframe.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Hub {
    /// Rotor number, 1-based, as in SPEC §1.
    pub number: usize,
    /// Hub azimuth φ around the vehicle centre (0 on +x, ccw from above) [rad].
    pub azimuth_rad: f64,
    /// Hub centre relative to the centre of gravity, body frame (x nose, y left, z up) [m].
    pub position_m: Vector3<f64>,
    /// Rotation sense of the rotor on this hub: odd rotors ccw, even rotors cw.
    pub rotation: Rotation,
}

/// A multirotor airframe: hub layout, mass, rotor-plane height and drag.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Vehicle {
    /// Hubs in rotor order, rotor 1 first (SPEC §1 numbering, clockwise from above).
    pub hubs: Vec<Hub>,
    /// Take-off mass [kg].
    pub mass_kg: f64,
    /// Radius R_v of the polygon the hubs sit on [m].
    pub polygon_radius_m: f64,
    /// Height of the rotor plane above the centre of gravity [m].
    pub rotor_plane_height_m: f64,
    /// Fuselage and boom drag.
    pub drag: DragModel,
}

impl Vehicle {
    /// A regular N-rotor layout with `adjacent_hub_distance_m` between neighbouring hubs, so
    /// R_v = d / (2·sin(π/N)).
    pub fn regular(
        rotor_count: usize,
        adjacent_hub_distance_m: f64,
        rotor_plane_height_m: f64,
        mass_kg: f64,
        drag: DragModel,
    ) -> Result<Self, GeometryError> {
        if rotor_count < 4 || !rotor_count.is_multiple_of(2) || rotor_count > 32 {
            return Err(GeometryError::RotorCount(rotor_count));
        }
        let err = |what, value, range| move || GeometryError::Vehicle { what, value, range };
        check_range(
            adjacent_hub_distance_m,
            1e-3,
            100.0,
            err("hub distance [m]", adjacent_hub_distance_m, "(0, 100] m"),
        )?;
        check_range(
            rotor_plane_height_m,
            -10.0,
            10.0,
            err("rotor plane height [m]", rotor_plane_height_m, "[-10, 10] m"),
        )?;
        check_range(mass_kg, 1e-3, 1e5, err("mass [kg]", mass_kg, "(0, 1e5] kg"))?;
        let n = rotor_count as f64;
        let polygon_radius_m = adjacent_hub_distance_m / (2.0 * (PI / n).sin());
        let hubs = (1..=rotor_count)
            .map(|k| {
                // Wrapped to (−π, π] so rotor 3 of a quad reads 135°, not −225°.
                let raw = -((2 * k - 1) as f64) * PI / n;
                let azimuth_rad = if raw <= -PI { raw + 2.0 * PI } else { raw };
                Hub {
                    number: k,
                    azimuth_rad,
                    position_m: Vector3::new(
                        polygon_radius_m * azimuth_rad.cos(),
                        polygon_radius_m * azimuth_rad.sin(),
                        rotor_plane_height_m,
                    ),
                    rotation: if k % 2 == 1 { Rotation::Ccw } else { Rotation::Cw },
                }
            })
            .collect();
        Ok(Vehicle { hubs, mass_kg, polygon_radius_m, rotor_plane_height_m, drag })
    }

    /// Weight m·g [N].
    pub fn weight_n(&self) -> f64 {
        self.mass_kg * GRAVITY_M_S2
    }

    /// Largest |x| of any hub (the reference of the trim mapping of SPEC §4) [m].
    pub fn max_hub_x_m(&self) -> f64 {
        self.hubs.iter().map(|h| h.position_m.x.abs()).fold(0.0, f64::max)
    }

    /// Distance between adjacent hubs [m].
    pub fn adjacent_hub_distance_m(&self) -> f64 {
        2.0 * self.polygon_radius_m * (PI / self.hubs.len() as f64).sin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vehicle(n: usize, d: f64) -> Vehicle {
        Vehicle::regular(n, d, 0.5, 300.0, DragModel::new(1.0, 0.5, 0.1).unwrap()).unwrap()
    }

    /// Hub azimuths and rotation senses of SPEC §1 (quad −45,−135,135,45; hexa −30,…,30), to 1e-9°.
    #[test]
    fn spec_layouts() {
        let check = |n: usize, d: f64, azimuths: &[f64], radius: f64| {
            let v = vehicle(n, d);
            for (hub, az) in v.hubs.iter().zip(azimuths) {
                let got = hub.azimuth_rad.to_degrees();
                assert!((got - az).abs() < 1e-9, "rotor {} at {got}", hub.number);
                let want = if hub.number % 2 == 1 { Rotation::Ccw } else { Rotation::Cw };
                assert_eq!(hub.rotation, want);
            }
            // R_v of SPEC §3 is quoted to 1 mm.
            assert!((v.polygon_radius_m - radius).abs() < 5e-4, "{}", v.polygon_radius_m);
            assert!((v.adjacent_hub_distance_m() - d).abs() < 1e-12);
        };
        check(4, 3.3, &[-45.0, -135.0, 135.0, 45.0], 2.333);
        check(6, 3.5, &[-30.0, -90.0, -150.0, 150.0, 90.0, 30.0], 3.5);
        check(8, 3.5, &[-22.5, -67.5, -112.5, -157.5, 157.5, 112.5, 67.5, 22.5], 4.573);
    }

    /// Rotor 1 is right of the flight direction (y < 0, x > 0).
    #[test]
    fn rotor_one_is_front_right() {
        let v = vehicle(6, 3.5);
        assert!(v.hubs[0].position_m.x > 0.0 && v.hubs[0].position_m.y < 0.0);
    }

    #[test]
    fn rejects_odd_rotor_counts() {
        let drag = DragModel::new(1.0, 0.5, 0.1).unwrap();
        assert!(Vehicle::regular(5, 3.5, 0.5, 300.0, drag).is_err());
        assert!(Vehicle::regular(2, 3.5, 0.5, 300.0, drag).is_err());
        assert!(Vehicle::regular(4, -1.0, 0.5, 300.0, drag).is_err());
    }
}
