//! Observer grids around a vehicle and sectors on them. Points are relative to the vehicle's
//! centre in the local horizontal frame (x forward, y left, z up); the grids move with the vehicle.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Quadrilateral panels between grid nodes, for surface integrals: the value on a panel is the
/// mean of its four corner nodes (SPEC §5: panel-centre values interpolated from nodes).
#[derive(Debug, Clone, PartialEq)]
pub struct Panels {
    /// Indices into the grid's points of each panel's four corners, in order around it.
    pub corners: Vec<[usize; 4]>,
    /// Area of each panel (the hemisphere's exact zone area r²·Δφ·|Δ sin el|) [m²].
    pub area_m2: Vec<f64>,
}

/// A named set of observer points, optionally with the panels of the closed surface they span.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverGrid {
    /// Label of the grid in outputs and cache keys (e.g. `ground`, `hemisphere_14.5m`).
    pub name: String,
    /// Observer positions relative to the vehicle centre, local horizontal frame [m].
    pub points_m: Vec<Vector3<f64>>,
    /// Present for surfaces that enclose the sources' radiation (hemispheres): sound power.
    pub panels: Option<Panels>,
    /// For lat-long grids: the elevation [deg] and azimuth [deg] of every point.
    pub angles_deg: Option<Vec<(f64, f64)>>,
}

/// Why a grid could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GridError {
    /// A radius, extent or spacing is not finite and positive, or there are too few rings or
    /// meridians (the message names them).
    #[error("grid resolution must be positive: {0}")]
    Resolution(String),
    /// A custom grid has no point, or a point with a non-finite coordinate.
    #[error("a custom grid needs at least one finite point")]
    EmptyCustom,
}

/// Resolution of a lat-long hemisphere: `elevations` rings from 0° to −90° inclusive (equal steps)
/// and `azimuths` equally spaced meridians from 0°.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HemisphereResolution {
    /// Rings from 0° down to −90°, both included (at least 2) [-].
    pub elevations: usize,
    /// Meridians, the first at azimuth 0° (at least 3) [-].
    pub azimuths: usize,
}

impl HemisphereResolution {
    /// 5° in elevation (19 rings) and 5° in azimuth (72 meridians): resolves the BPF lobes of the
    /// thesis polars; the corner-average quadrature of a cos² pattern is then within 0.5 %.
    pub const DEFAULT: HemisphereResolution = HemisphereResolution { elevations: 19, azimuths: 72 };
}

impl ObserverGrid {
    /// Hemisphere below the centre, from the rotor plane (elevation 0°) to the nadir (−90°).
    /// Thesis §3.3: radius 14.5 m for the manned vehicles. Nodes on the nadir ring coincide.
    pub fn hemisphere(radius_m: f64, resolution: HemisphereResolution) -> Result<Self, GridError> {
        let HemisphereResolution { elevations, azimuths } = resolution;
        if !(radius_m.is_finite() && radius_m > 0.0) || elevations < 2 || azimuths < 3 {
            return Err(GridError::Resolution(format!(
                "radius {radius_m} m, {elevations} elevations (≥ 2), {azimuths} azimuths (≥ 3)"
            )));
        }
        let elevation = |i: usize| -90.0 * i as f64 / (elevations - 1) as f64;
        let azimuth = |j: usize| 360.0 * j as f64 / azimuths as f64;
        let mut points = Vec::with_capacity(elevations * azimuths);
        let mut angles = Vec::with_capacity(elevations * azimuths);
        for i in 0..elevations {
            for j in 0..azimuths {
                let (el, az) = (elevation(i), azimuth(j));
                points.push(spherical(radius_m, el, az));
                angles.push((el, az));
            }
        }
        let d_az = 2.0 * PI / azimuths as f64;
        let mut corners = Vec::new();
        let mut area = Vec::new();
        for i in 0..elevations - 1 {
            let band = (elevation(i).to_radians().sin() - elevation(i + 1).to_radians().sin()).abs();
            for j in 0..azimuths {
                let next = (j + 1) % azimuths;
                corners.push([
                    i * azimuths + j,
                    i * azimuths + next,
                    (i + 1) * azimuths + next,
                    (i + 1) * azimuths + j,
                ]);
                area.push(radius_m * radius_m * d_az * band);
            }
        }
        Ok(ObserverGrid {
            name: format!("hemisphere_{radius_m}m"),
            points_m: points,
            panels: Some(Panels { corners, area_m2: area }),
            angles_deg: Some(angles),
        })
    }

    /// Rings at the given elevations [deg] and `azimuths` meridians, radius `radius_m` (no panels).
    pub fn arcs(radius_m: f64, elevations_deg: &[f64], azimuths: usize) -> Result<Self, GridError> {
        if !(radius_m.is_finite() && radius_m > 0.0) || elevations_deg.is_empty() || azimuths == 0 {
            return Err(GridError::Resolution(format!(
                "radius {radius_m} m, {} rings, {azimuths} azimuths",
                elevations_deg.len()
            )));
        }
        let mut points = Vec::new();
        let mut angles = Vec::new();
        for &el in elevations_deg {
            for j in 0..azimuths {
                let az = 360.0 * j as f64 / azimuths as f64;
                points.push(spherical(radius_m, el, az));
                angles.push((el, az));
            }
        }
        Ok(ObserverGrid { name: format!("arcs_{radius_m}m"), points_m: points, panels: None, angles_deg: Some(angles) })
    }

    /// The NASA dual-rotor rig microphones (thesis §4.1): 1.9 m from the rig centre, elevations 0,
    /// −11.25, −22.5, −33.75, −45°, 32 azimuths every 11.25°.
    pub fn nasa_arcs() -> Self {
        let mut grid = Self::arcs(1.9, &[0.0, -11.25, -22.5, -33.75, -45.0], 32).expect("fixed layout");
        grid.name = "nasa_arcs".into();
        grid
    }

    /// Ground plane `depth_m` below the centre, `length_m` (x) × `width_m` (y) centred under it,
    /// spacing `spacing_m`; thesis §3.3: 450 m × 300 m at 150 m, here 5 m by default (91 × 61).
    pub fn ground(length_m: f64, width_m: f64, depth_m: f64, spacing_m: f64) -> Result<Self, GridError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(length_m) && ok(width_m) && ok(depth_m) && ok(spacing_m)) {
            return Err(GridError::Resolution(format!(
                "{length_m} × {width_m} m at {depth_m} m, spacing {spacing_m} m"
            )));
        }
        let nx = (length_m / spacing_m).round() as usize + 1;
        let ny = (width_m / spacing_m).round() as usize + 1;
        let points = (0..nx)
            .flat_map(|i| {
                (0..ny).map(move |j| {
                    Vector3::new(
                        -length_m / 2.0 + i as f64 * spacing_m,
                        -width_m / 2.0 + j as f64 * spacing_m,
                        -depth_m,
                    )
                })
            })
            .collect();
        Ok(ObserverGrid { name: "ground".into(), points_m: points, panels: None, angles_deg: None })
    }

    /// The thesis ground plane: 450 m × 300 m, 150 m below, 5 m spacing.
    pub fn thesis_ground() -> Self {
        Self::ground(450.0, 300.0, 150.0, 5.0).expect("fixed layout")
    }

    /// Any list of points.
    pub fn custom(name: &str, points_m: Vec<Vector3<f64>>) -> Result<Self, GridError> {
        if points_m.is_empty() || points_m.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
            return Err(GridError::EmptyCustom);
        }
        Ok(ObserverGrid { name: name.into(), points_m, panels: None, angles_deg: None })
    }

    /// Number of observer points.
    pub fn len(&self) -> usize {
        self.points_m.len()
    }

    /// Whether the grid has no point.
    pub fn is_empty(&self) -> bool {
        self.points_m.is_empty()
    }

    /// Panel-integrated Σ A_i·mean(values at the panel's corners); `None` without panels.
    pub fn integrate(&self, values: &[f64]) -> Option<f64> {
        self.integrate_panels(values, |_| true)
    }

    /// The weights w_i of [`ObserverGrid::integrate`], Σ A_i·mean(corners) = Σ_i w_i·v_i [m²];
    /// `None` without panels.
    pub fn integration_weights(&self) -> Option<Vec<f64>> {
        let panels = self.panels.as_ref()?;
        let mut w = vec![0.0; self.points_m.len()];
        for (c, a) in panels.corners.iter().zip(&panels.area_m2) {
            for &k in c {
                w[k] += 0.25 * a;
            }
        }
        Some(w)
    }

    /// Like [`ObserverGrid::integrate`] over the panels whose corners all lie at elevations of at
    /// least `lowest_elevation_deg` (a band from the rotor plane down); `None` without panels.
    pub fn integrate_down_to(&self, values: &[f64], lowest_elevation_deg: f64) -> Option<f64> {
        let angles = self.angles_deg.as_ref()?;
        self.integrate_panels(values, |c| c.iter().all(|&k| angles[k].0 >= lowest_elevation_deg - 1e-9))
    }

    fn integrate_panels(&self, values: &[f64], keep: impl Fn(&[usize; 4]) -> bool) -> Option<f64> {
        let panels = self.panels.as_ref()?;
        Some(
            panels
                .corners
                .iter()
                .zip(&panels.area_m2)
                .filter(|(c, _)| keep(c))
                .map(|(c, a)| a * 0.25 * c.iter().map(|&k| values[k]).sum::<f64>())
                .sum(),
        )
    }
}

/// Point at `radius_m`, elevation `el_deg` (negative below the rotor plane) and azimuth `az_deg`
/// (0 on +x, positive towards +y).
fn spherical(radius_m: f64, el_deg: f64, az_deg: f64) -> Vector3<f64> {
    let (el, az) = (el_deg.to_radians(), az_deg.to_radians());
    Vector3::new(radius_m * el.cos() * az.cos(), radius_m * el.cos() * az.sin(), radius_m * el.sin())
}

/// A circular sector on the ground, centred on the vehicle's ground projection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sector {
    /// Azimuth of the sector's centre line [deg] (0 ahead, positive to port).
    pub centre_deg: f64,
    /// Half of the opening angle [deg].
    pub half_width_deg: f64,
    /// Ground radius [m].
    pub radius_m: f64,
}

impl Sector {
    /// SPEC §5 (thesis §3.3): radius 200 m, 40° wide.
    pub const FRONT: Sector = Sector { centre_deg: 0.0, half_width_deg: 20.0, radius_m: 200.0 };
    /// SPEC §5: port, 70° to 110°, radius 200 m.
    pub const PORT: Sector = Sector { centre_deg: 90.0, half_width_deg: 20.0, radius_m: 200.0 };
    /// SPEC §5: starboard, −110° to −70°, radius 200 m.
    pub const STARBOARD: Sector = Sector { centre_deg: -90.0, half_width_deg: 20.0, radius_m: 200.0 };

    /// The named sectors `front`, `port`, `starboard`.
    pub fn named(name: &str) -> Option<Sector> {
        match name {
            "front" => Some(Self::FRONT),
            "port" => Some(Self::PORT),
            "starboard" => Some(Self::STARBOARD),
            _ => None,
        }
    }

    /// Whether the ground projection of `point` lies in the sector (boundaries included).
    pub fn contains(&self, point: &Vector3<f64>) -> bool {
        let range = point.x.hypot(point.y);
        if range > self.radius_m {
            return false;
        }
        if range == 0.0 {
            return true;
        }
        let azimuth = point.y.atan2(point.x).to_degrees();
        let offset = (azimuth - self.centre_deg + 180.0).rem_euclid(360.0) - 180.0;
        offset.abs() <= self.half_width_deg + 1e-9
    }

    /// Indices of the grid points inside the sector.
    pub fn select(&self, grid: &ObserverGrid) -> Vec<usize> {
        grid.points_m.iter().enumerate().filter(|(_, p)| self.contains(p)).map(|(i, _)| i).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_ground_grid_is_91_by_61() {
        let g = ObserverGrid::thesis_ground();
        assert_eq!(g.len(), 91 * 61);
        assert_eq!(g.points_m[0], Vector3::new(-225.0, -150.0, -150.0));
        assert_eq!(g.points_m[g.len() - 1], Vector3::new(225.0, 150.0, -150.0));
    }

    /// Panels tile the hemisphere exactly: Σ A = 2πr² to rounding.
    #[test]
    fn hemisphere_panels_cover_the_hemisphere() {
        let g = ObserverGrid::hemisphere(14.5, HemisphereResolution::DEFAULT).unwrap();
        let ones = vec![1.0; g.len()];
        let area = g.integrate(&ones).unwrap();
        assert!((area / (2.0 * PI * 14.5 * 14.5) - 1.0).abs() < 1e-12);
        assert!(g.points_m.iter().all(|p| (p.norm() - 14.5).abs() < 1e-12 && p.z <= 1e-12));
    }

    /// ∫ cos²θ dA over the lower hemisphere = 2πr²/3: the corner-average quadrature converges to
    /// it at second order (error ratio ≈ 4 when the step halves), within 0.5 % at the default.
    #[test]
    fn hemisphere_quadrature_of_a_dipole_pattern() {
        let error = |elevations: usize, azimuths: usize| {
            let g = ObserverGrid::hemisphere(1.0, HemisphereResolution { elevations, azimuths }).unwrap();
            let values: Vec<f64> = g.points_m.iter().map(|p| p.z * p.z).collect();
            g.integrate(&values).unwrap() / (2.0 * PI / 3.0) - 1.0
        };
        let (coarse, fine) = (error(19, 72), error(37, 144));
        assert!(coarse.abs() < 5e-3, "{coarse}");
        assert!((coarse / fine - 4.0).abs() < 0.1, "{coarse} {fine}");
    }

    #[test]
    fn nasa_arcs_layout() {
        let g = ObserverGrid::nasa_arcs();
        assert_eq!(g.len(), 5 * 32);
        let (el, az) = g.angles_deg.as_ref().unwrap()[32 + 3];
        assert_eq!((el, az), (-11.25, 33.75));
    }

    #[test]
    fn sectors_select_their_wedge() {
        let front = Sector::FRONT;
        assert!(front.contains(&Vector3::new(150.0, 0.0, -150.0)));
        assert!(front.contains(&Vector3::new(150.0, 150.0 * 20f64.to_radians().tan() - 1e-6, -150.0)));
        assert!(!front.contains(&Vector3::new(150.0, 60.0, -150.0)));
        assert!(!front.contains(&Vector3::new(201.0, 0.0, -150.0)));
        assert!(Sector::PORT.contains(&Vector3::new(0.0, 100.0, -150.0)));
        assert!(Sector::STARBOARD.contains(&Vector3::new(0.0, -100.0, -150.0)));
        let ground = ObserverGrid::thesis_ground();
        // Port and starboard select mirror-image point sets.
        assert_eq!(Sector::PORT.select(&ground).len(), Sector::STARBOARD.select(&ground).len());
        let n = front.select(&ground).len();
        assert!((n as f64 - PI * 200.0 * 200.0 / 9.0 / 25.0).abs() < 30.0, "{n} points");
    }
}
