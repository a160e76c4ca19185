//! Multirotor layouts of SPEC §1/§3: rotors on a regular polygon in a plane above the fuselage.
//!
//! Rotor k (k = 1..N) sits at hub azimuth φ_k = −(2k−1)·180°/N (0 on +x, positive ccw from above),
//! so rotor 1 is the first rotor clockwise from the flight direction and numbering runs clockwise.
//! Odd rotors turn ccw, even rotors cw.
//!
//! [`Vehicle::rings`] generalises this to one or two concentric rings of hubs (issue 21): each ring
//! is such a polygon with its own count, radius, height and azimuth offset; see its doc for the
//! numbering and the rotation senses.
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

/// Rotation senses of the rotors on a ring of [`Vehicle::rings`], by the rotor's place j = 1..n on
/// its ring (j = 1 the ring's first rotor clockwise from the nose).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RingSenses {
    /// Neighbours turn opposite ways: odd j ccw, even j cw (the regular layouts' rule). Needs an
    /// even count.
    Alternating,
    /// Neighbours turn the same way in pairs, the pairs alternating: j = 1, 2 ccw, 3, 4 cw, 5, 6 ccw,
    /// … Needs a count that is a multiple of 4, so that each ring has as many ccw as cw rotors and
    /// the mirror image of every rotor (place n + 1 − j, in the other pair parity) turns the other
    /// way.
    Paired,
}

impl RingSenses {
    /// Sense of the rotor at place `j` (1-based) on its ring.
    fn of(self, j: usize) -> Rotation {
        let ccw = match self {
            RingSenses::Alternating => j % 2 == 1,
            RingSenses::Paired => j.div_ceil(2) % 2 == 1,
        };
        if ccw { Rotation::Ccw } else { Rotation::Cw }
    }
}

/// One ring of hubs of [`Vehicle::rings`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ring {
    /// Rotors on the ring, even (a multiple of 4 for [`RingSenses::Paired`]), at least 2 [-].
    pub count: usize,
    /// Distance of the hubs from the vehicle centre, in plan view [m].
    pub radius_m: f64,
    /// Offset of the ring's rotor plane along body z from the vehicle's rotor plane, up positive [m].
    pub height_offset_m: f64,
    /// Azimuth δ added to every hub of the ring, within (−π/n, π/n] so that the ring's first rotor
    /// stays the first clockwise from the nose [rad].
    pub azimuth_offset_rad: f64,
}

/// Most rings [`Vehicle::rings`] accepts.
pub const MAX_RINGS: usize = 2;
/// Most rotors of any layout, as for [`Vehicle::regular`].
pub const MAX_ROTORS: usize = 32;

/// A multirotor airframe: hub layout, mass, rotor-plane height and drag.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Vehicle {
    /// Hubs in rotor order, rotor 1 first (SPEC §1 numbering, clockwise from above).
    pub hubs: Vec<Hub>,
    /// Take-off mass [kg].
    pub mass_kg: f64,
    /// Radius R_v of the polygon the hubs sit on; of the outermost ring for [`Vehicle::rings`] [m].
    pub polygon_radius_m: f64,
    /// Height of the rotor plane above the centre of gravity (of the first ring's plane for
    /// [`Vehicle::rings`]; the booms' drag acts there) [m].
    pub rotor_plane_height_m: f64,
    /// Fuselage and boom drag.
    pub drag: DragModel,
}

/// The rotor plane height and the mass of any layout within their ranges.
fn check_airframe(rotor_plane_height_m: f64, mass_kg: f64) -> Result<(), GeometryError> {
    let err = |what, value, range| move || GeometryError::Vehicle { what, value, range };
    check_range(rotor_plane_height_m, -10.0, 10.0, err("rotor plane height [m]", rotor_plane_height_m, "[-10, 10] m"))?;
    check_range(mass_kg, 1e-3, 1e5, err("mass [kg]", mass_kg, "(0, 1e5] kg"))?;
    Ok(())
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
        check_airframe(rotor_plane_height_m, mass_kg)?;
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

    /// One or two concentric rings of hubs (issue 21). Ring i with n rotors at radius r and azimuth
    /// offset δ has its rotor j = 1..n at hub azimuth φ = δ − (2j−1)·180°/n (wrapped to (−180°,
    /// 180°]), at height `rotor_plane_height_m` + the ring's height offset: with δ = 0 each ring
    /// is a regular polygon of SPEC §1 and, like it, mirror symmetric about the x–z plane, place
    /// j mirroring place n + 1 − j. Rotors are numbered ring by ring in the order given, each ring
    /// clockwise from above starting at its first hub clockwise from the nose: the first ring's
    /// rotors are 1..n₁, the second's n₁ + 1..n₁ + n₂. Senses follow `senses` by the place on
    /// the ring, so every ring has as many ccw as cw rotors and, with δ = 0, every rotor's mirror
    /// image turns the other way (what the loads' mirror symmetry needs). A δ other than 0 (any
    /// δ in range but 0 puts the ring off the mirror symmetry: a multiple of 360°/n would only
    /// renumber it, and an odd multiple of 180°/n puts hubs on the x axis, their own mirror image
    /// with one sense) is accepted for asymmetric layouts.
    ///
    /// Hubs closer than a rotor diameter are the caller's to refuse (this type does not know the
    /// rotor radius); hubs closer than 1 mm in plan view are refused here.
    /// [`Vehicle::polygon_radius_m`] is the largest ring radius. `Vehicle::rings(&[Ring { count: n,
    /// radius_m: R_v, height_offset_m: 0, azimuth_offset_rad: 0 }], Alternating, …)` gives exactly
    /// the hubs of `Vehicle::regular` with that R_v.
    pub fn rings(
        rings: &[Ring],
        senses: RingSenses,
        rotor_plane_height_m: f64,
        mass_kg: f64,
        drag: DragModel,
    ) -> Result<Self, GeometryError> {
        if rings.is_empty() || rings.len() > MAX_RINGS {
            return Err(GeometryError::RingCount(rings.len()));
        }
        let total: usize = rings.iter().map(|r| r.count).sum();
        if total > MAX_ROTORS {
            return Err(GeometryError::RotorCount(total));
        }
        check_airframe(rotor_plane_height_m, mass_kg)?;
        let err = |what, value, range| move || GeometryError::Vehicle { what, value, range };
        let mut hubs = Vec::with_capacity(total);
        for (i, ring) in rings.iter().enumerate() {
            let step = match senses {
                RingSenses::Alternating => 2,
                RingSenses::Paired => 4,
            };
            if ring.count < 2 || !ring.count.is_multiple_of(step) {
                return Err(GeometryError::RingRotors { ring: i + 1, count: ring.count, senses });
            }
            check_range(ring.radius_m, 1e-3, 100.0, err("ring radius [m]", ring.radius_m, "(0, 100] m"))?;
            check_range(
                ring.height_offset_m,
                -10.0,
                10.0,
                err("ring height offset [m]", ring.height_offset_m, "[-10, 10] m"),
            )?;
            let n = ring.count as f64;
            let delta = ring.azimuth_offset_rad;
            if !(delta.is_finite() && delta > -PI / n && delta <= PI / n) {
                return Err(GeometryError::Vehicle {
                    what: "ring azimuth offset [rad]",
                    value: delta,
                    range: "(−π/n, π/n], n the ring's rotor count",
                });
            }
            let z = rotor_plane_height_m + ring.height_offset_m;
            for j in 1..=ring.count {
                // As in `regular`: `0.0 - x` is exactly `-x`, so an unshifted ring is bit for bit
                // the regular polygon; wrapped to (−π, π].
                let raw = delta - ((2 * j - 1) as f64) * PI / n;
                let azimuth_rad = if raw <= -PI { raw + 2.0 * PI } else { raw };
                let position_m = Vector3::new(ring.radius_m * azimuth_rad.cos(), ring.radius_m * azimuth_rad.sin(), z);
                if let Some(h) = hubs.iter().find(|h: &&Hub| plan_distance_m(&h.position_m, &position_m) < 1e-3) {
                    return Err(GeometryError::CoincidentHubs { first: h.number, second: hubs.len() + 1 });
                }
                hubs.push(Hub { number: hubs.len() + 1, azimuth_rad, position_m, rotation: senses.of(j) });
            }
        }
        let polygon_radius_m = rings.iter().map(|r| r.radius_m).fold(0.0, f64::max);
        Ok(Vehicle { hubs, mass_kg, polygon_radius_m, rotor_plane_height_m, drag })
    }

    /// The two hubs closest in plan view (rotor numbers, smaller first) and their distance [m];
    /// `None` for a single hub.
    pub fn closest_hubs(&self) -> Option<(usize, usize, f64)> {
        let mut best: Option<(usize, usize, f64)> = None;
        for (i, a) in self.hubs.iter().enumerate() {
            for b in &self.hubs[i + 1..] {
                let d = plan_distance_m(&a.position_m, &b.position_m);
                if best.is_none_or(|(_, _, bd)| d < bd) {
                    best = Some((a.number, b.number, d));
                }
            }
        }
        best
    }

    /// Total boom length of the drag model: the sum of the hubs' plan-view distances from the
    /// vehicle centre, one straight boom per hub (N·R_v, to rounding, for a regular layout) [m].
    pub fn total_boom_length_m(&self) -> f64 {
        self.hubs.iter().map(|h| h.position_m.x.hypot(h.position_m.y)).sum()
    }

    /// Weight m·g [N].
    pub fn weight_n(&self) -> f64 {
        self.mass_kg * GRAVITY_M_S2
    }

    /// Largest |x| of any hub (the reference of the trim mapping of SPEC §4) [m].
    pub fn max_hub_x_m(&self) -> f64 {
        self.hubs.iter().map(|h| h.position_m.x.abs()).fold(0.0, f64::max)
    }

    /// Distance between adjacent hubs of a regular layout, 2·R_v·sin(π/N) (for rings see
    /// [`Vehicle::closest_hubs`]) [m].
    pub fn adjacent_hub_distance_m(&self) -> f64 {
        2.0 * self.polygon_radius_m * (PI / self.hubs.len() as f64).sin()
    }
}

/// Distance of two points projected on the body x–y plane [m].
fn plan_distance_m(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a.x - b.x).hypot(a.y - b.y)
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

    fn ring(count: usize, radius_m: f64, height_offset_m: f64, azimuth_offset_deg: f64) -> Ring {
        Ring { count, radius_m, height_offset_m, azimuth_offset_rad: azimuth_offset_deg.to_radians() }
    }

    fn rings(r: &[Ring], senses: RingSenses) -> Result<Vehicle, GeometryError> {
        Vehicle::rings(r, senses, 0.5, 300.0, DragModel::new(1.0, 0.5, 0.1).unwrap())
    }

    /// One unshifted alternating ring at `regular`'s R_v is `regular` bit for bit (hubs, R_v; exact
    /// equality), N = 4, 6, 8: the ring generator reproduces every existing layout.
    #[test]
    fn one_ring_is_the_regular_layout_exactly() {
        for (n, d) in [(4, 3.3), (6, 3.5), (8, 3.5)] {
            let regular = vehicle(n, d);
            let ring = rings(&[ring(n, regular.polygon_radius_m, 0.0, 0.0)], RingSenses::Alternating).unwrap();
            assert_eq!(ring.hubs, regular.hubs, "N = {n}");
            assert_eq!(ring.polygon_radius_m, regular.polygon_radius_m);
        }
    }

    /// A 4 + 2 layout against hand values (1e-12 m): outer ring R = 3 at ±45°, ±135° (rotors 1–4
    /// clockwise from front right), inner ring R = 1, 0.2 m higher, offset 30°: φ = 30° − 90° = −60°
    /// and 30° − 270° = −240° ≡ 120° (rotors 5, 6); alternating senses restart on each ring.
    #[test]
    fn two_rings_hand_values() {
        let v = rings(&[ring(4, 3.0, 0.0, 0.0), ring(2, 1.0, 0.2, 30.0)], RingSenses::Alternating).unwrap();
        let h = 0.5f64.sqrt() * 3.0;
        let want = [
            (-45.0, h, -h, 0.5, Rotation::Ccw),
            (-135.0, -h, -h, 0.5, Rotation::Cw),
            (135.0, -h, h, 0.5, Rotation::Ccw),
            (45.0, h, h, 0.5, Rotation::Cw),
            (-60.0, 0.5, -(0.75f64.sqrt()), 0.7, Rotation::Ccw),
            (120.0, -0.5, 0.75f64.sqrt(), 0.7, Rotation::Cw),
        ];
        assert_eq!(v.hubs.len(), 6);
        for (k, (hub, (az, x, y, z, rot))) in v.hubs.iter().zip(want).enumerate() {
            assert_eq!(hub.number, k + 1);
            assert!((hub.azimuth_rad.to_degrees() - az).abs() < 1e-9, "rotor {}: {}", k + 1, hub.azimuth_rad);
            let p = hub.position_m;
            assert!((p - Vector3::new(x, y, z)).norm() < 1e-12, "rotor {}: {p:?}", k + 1);
            assert_eq!(hub.rotation, rot, "rotor {}", k + 1);
        }
        assert_eq!(v.polygon_radius_m, 3.0);
        // Boom length 4·3 + 2·1 = 14 m; closest hubs: rotors 5 and 6, opposite on the inner ring,
        // 2 m apart (rotor 5 to rotor 1 is √(1.621² + 1.255²) = 2.050 m).
        assert!((v.total_boom_length_m() - 14.0).abs() < 1e-12);
        let (a, b, d) = v.closest_hubs().unwrap();
        assert_eq!((a, b), (5, 6));
        assert!((d - 2.0).abs() < 1e-12, "{d}");
    }

    /// Paired senses ccw, ccw, cw, cw on a ring of 8; every unshifted ring's place j mirrors place
    /// n + 1 − j about the x–z plane (1e-12 m) with the other sense, for both sense patterns.
    #[test]
    fn paired_senses_and_mirror_images() {
        use Rotation::{Ccw, Cw};
        let v = rings(&[ring(8, 4.0, 0.0, 0.0), ring(4, 2.0, -0.1, 0.0)], RingSenses::Paired).unwrap();
        let senses: Vec<Rotation> = v.hubs.iter().map(|h| h.rotation).collect();
        assert_eq!(senses, [Ccw, Ccw, Cw, Cw, Ccw, Ccw, Cw, Cw, Ccw, Ccw, Cw, Cw]);
        for senses in [RingSenses::Alternating, RingSenses::Paired] {
            let v = rings(&[ring(8, 4.0, 0.0, 0.0), ring(4, 2.0, -0.1, 0.0)], senses).unwrap();
            for (start, n) in [(0, 8), (8, 4)] {
                for j in 0..n {
                    let (a, b) = (&v.hubs[start + j], &v.hubs[start + n - 1 - j]);
                    let mirrored = Vector3::new(a.position_m.x, -a.position_m.y, a.position_m.z);
                    assert!((mirrored - b.position_m).norm() < 1e-12, "{senses:?} rotor {}", a.number);
                    assert_ne!(a.rotation, b.rotation, "{senses:?} rotor {}", a.number);
                }
            }
        }
    }

    /// Refused: no ring, three rings, more than 32 rotors, odd or single counts, a paired ring of
    /// 6, an azimuth offset beyond 180°/n, coincident hubs.
    #[test]
    fn rejects_bad_rings() {
        use RingSenses::{Alternating, Paired};
        let r = ring(4, 3.0, 0.0, 0.0);
        assert_eq!(rings(&[], Alternating), Err(GeometryError::RingCount(0)));
        assert_eq!(rings(&[r, r, r], Alternating), Err(GeometryError::RingCount(3)));
        assert_eq!(
            rings(&[ring(20, 9.0, 0.0, 0.0), ring(14, 4.0, 0.0, 0.0)], Alternating),
            Err(GeometryError::RotorCount(34))
        );
        for (count, senses) in [(3, Alternating), (0, Alternating), (6, Paired), (2, Paired)] {
            let err = rings(&[ring(count, 3.0, 0.0, 0.0)], senses).unwrap_err();
            assert!(matches!(err, GeometryError::RingRotors { ring: 1, .. }), "{count} {senses:?}: {err}");
        }
        assert!(rings(&[ring(4, 3.0, 0.0, 45.0)], Alternating).is_ok());
        assert!(rings(&[ring(4, 3.0, 0.0, 45.1)], Alternating).is_err());
        assert!(rings(&[ring(4, 3.0, 0.0, -45.0)], Alternating).is_err());
        assert!(rings(&[ring(4, 0.0, 0.0, 0.0)], Alternating).is_err());
        assert_eq!(
            rings(&[r, ring(4, 3.0, 1.0, 0.0)], Alternating),
            Err(GeometryError::CoincidentHubs { first: 1, second: 5 })
        );
    }
}
