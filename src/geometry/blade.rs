//! Blade tables: chord, built-in twist and thickness against r/R, NACA 4-digit sections.

use super::{GeometryError, Naca4, check_range};

/// One row of a blade table.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BladeStation {
    /// Radial position as a fraction of the tip radius [-].
    pub r_over_radius: f64,
    /// Chord as a fraction of the tip radius [-].
    pub chord_over_radius: f64,
    /// Built-in geometric twist (pitch of the chord line above the disc plane) [rad].
    pub twist_rad: f64,
    /// Section thickness ratio t/c [-].
    pub thickness_ratio: f64,
}

/// A validated blade: stations with strictly increasing r/R, one NACA 4-digit camber family, and the
/// pitch offset added to the whole twist (the one calibration constant of the stand-in geometry).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BladeTable {
    stations: Vec<BladeStation>,
    /// Maximum camber / chord of every section (NACA first digit / 100) [-].
    max_camber: f64,
    /// Chord fraction of the maximum camber (NACA second digit / 10) [-].
    camber_position: f64,
    /// Pitch added to the tabulated twist at every station [rad].
    pitch_offset_rad: f64,
}

impl BladeTable {
    /// A blade table; rejects fewer than two stations, r/R not strictly increasing within (0, 1],
    /// c/R outside [1e-4, 1], twist outside [−1, 1] rad, a section [`Naca4::new`] refuses and a
    /// pitch offset outside [−0.35, 0.35] rad.
    pub fn new(
        stations: Vec<BladeStation>,
        max_camber: f64,
        camber_position: f64,
        pitch_offset_rad: f64,
    ) -> Result<Self, GeometryError> {
        if stations.len() < 2 {
            return Err(GeometryError::TooFewStations(stations.len()));
        }
        let mut previous = 0.0;
        for (index, s) in stations.iter().enumerate() {
            if !(s.r_over_radius.is_finite() && s.r_over_radius > previous && s.r_over_radius <= 1.0) {
                return Err(GeometryError::StationOrder { index, r_over_radius: s.r_over_radius });
            }
            previous = s.r_over_radius;
            let err = |what, value, range| move || GeometryError::StationValue { index, what, value, range };
            check_range(s.chord_over_radius, 1e-4, 1.0, err("c/R", s.chord_over_radius, "[1e-4, 1]"))?;
            check_range(s.twist_rad, -1.0, 1.0, err("twist [rad]", s.twist_rad, "[-1, 1] rad"))?;
            Naca4::new(max_camber, camber_position, s.thickness_ratio)?;
        }
        check_range(pitch_offset_rad, -0.35, 0.35, || GeometryError::Section {
            what: "pitch offset [rad]",
            value: pitch_offset_rad,
            range: "[-0.35, 0.35] rad",
        })?;
        Ok(BladeTable { stations, max_camber, camber_position, pitch_offset_rad })
    }

    /// The tabulated stations, r/R strictly increasing.
    pub fn stations(&self) -> &[BladeStation] {
        &self.stations
    }

    /// Pitch added to the whole tabulated twist [rad].
    pub fn pitch_offset_rad(&self) -> f64 {
        self.pitch_offset_rad
    }

    /// The same blade with another pitch offset [rad] (used to calibrate it).
    pub fn with_pitch_offset(&self, pitch_offset_rad: f64) -> Result<Self, GeometryError> {
        BladeTable::new(self.stations.clone(), self.max_camber, self.camber_position, pitch_offset_rad)
    }

    /// Range of r/R the table covers.
    pub fn span_fraction(&self) -> (f64, f64) {
        (self.stations[0].r_over_radius, self.stations[self.stations.len() - 1].r_over_radius)
    }

    /// Linear interpolation of a station quantity at `r_over_radius`, clamped to the table ends.
    fn interp(&self, r_over_radius: f64, f: impl Fn(&BladeStation) -> f64) -> f64 {
        let s = &self.stations;
        let k = s.partition_point(|st| st.r_over_radius <= r_over_radius);
        if k == 0 {
            return f(&s[0]);
        }
        if k == s.len() {
            return f(&s[s.len() - 1]);
        }
        let (a, b) = (&s[k - 1], &s[k]);
        let w = (r_over_radius - a.r_over_radius) / (b.r_over_radius - a.r_over_radius);
        f(a) + w * (f(b) - f(a))
    }

    /// Chord / tip radius at `r_over_radius` [-].
    pub fn chord_over_radius(&self, r_over_radius: f64) -> f64 {
        self.interp(r_over_radius, |s| s.chord_over_radius)
    }

    /// Built-in pitch at `r_over_radius`: tabulated twist plus the pitch offset [rad].
    pub fn pitch_rad(&self, r_over_radius: f64) -> f64 {
        self.interp(r_over_radius, |s| s.twist_rad) + self.pitch_offset_rad
    }

    /// NACA 4-digit section at `r_over_radius` (thickness interpolated).
    pub fn section(&self, r_over_radius: f64) -> Naca4 {
        Naca4 {
            max_camber: self.max_camber,
            camber_position: self.camber_position,
            thickness_ratio: self.interp(r_over_radius, |s| s.thickness_ratio),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn station(r: f64, c: f64, tw_deg: f64, t: f64) -> BladeStation {
        BladeStation { r_over_radius: r, chord_over_radius: c, twist_rad: tw_deg.to_radians(), thickness_ratio: t }
    }

    /// Interpolation is linear between stations and clamps outside; exact to 1e-12.
    #[test]
    fn interpolates_and_offsets() {
        let b = BladeTable::new(
            vec![station(0.3, 0.3, 16.0, 0.12), station(1.0, 0.1, 2.0, 0.08)],
            0.04,
            0.4,
            1f64.to_radians(),
        )
        .unwrap();
        assert!((b.chord_over_radius(0.65) - 0.2).abs() < 1e-12);
        assert!((b.pitch_rad(0.65).to_degrees() - 10.0).abs() < 1e-12);
        assert!((b.pitch_rad(0.1).to_degrees() - 17.0).abs() < 1e-12);
        assert!((b.section(0.65).thickness_ratio - 0.10).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_tables() {
        let good = station(0.3, 0.3, 16.0, 0.12);
        assert!(BladeTable::new(vec![good], 0.04, 0.4, 0.0).is_err());
        let unordered = vec![good, station(0.2, 0.3, 16.0, 0.12)];
        assert!(matches!(
            BladeTable::new(unordered, 0.04, 0.4, 0.0),
            Err(GeometryError::StationOrder { index: 1, .. })
        ));
        let negative_chord = vec![good, station(0.9, -0.1, 6.0, 0.1)];
        assert!(BladeTable::new(negative_chord, 0.04, 0.4, 0.0).is_err());
    }
}
