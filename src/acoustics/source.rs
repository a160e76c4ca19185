//! Compact blade sections and their loads, sampled over one revolution into F1A source samples.

use super::AcousticsError;
use super::f1a::{ElementConstants, SampleColumns, SourceSample};
use super::kinematics::RotorMotion;
use crate::interp::PeriodicKnots;
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// Compact (lifting-line) sections of one blade; every blade of a rotor has the same sections.
#[derive(Debug, Clone, PartialEq)]
pub struct BladeSections {
    /// Radius of each section's quarter-chord point [m].
    pub radius_m: Vec<f64>,
    /// Radial extent of each section [m].
    pub span_m: Vec<f64>,
    /// Cross-section area of each section [m²] (drives thickness noise).
    pub area_m2: Vec<f64>,
}

/// Forces per unit span on the blade: thrust along +axis, drag in the disc plane opposing rotation.
#[derive(Debug, Clone, PartialEq)]
pub enum SectionLoads {
    /// Loads that do not change around the azimuth [N/m], one value per section.
    Constant {
        /// Thrust per unit span of each section, along +axis [N/m].
        thrust_per_span_n_m: Vec<f64>,
        /// In-plane drag per unit span of each section, opposing rotation [N/m].
        drag_per_span_n_m: Vec<f64>,
    },
    /// Loads tabulated against the blade azimuth ψ (measured as in [`RotorMotion`]), periodic,
    /// interpolated by a periodic cubic spline whose derivative gives the load rate.
    Tabulated {
        /// Strictly increasing, spanning less than 2π [rad].
        azimuth_rad: Vec<f64>,
        /// Thrust per unit span along +axis, `[azimuth][section]` [N/m].
        thrust_per_span_n_m: Vec<Vec<f64>>,
        /// In-plane drag per unit span opposing rotation, `[azimuth][section]` [N/m].
        drag_per_span_n_m: Vec<Vec<f64>>,
    },
}

/// A rotor as the acoustic solver sees it: motion, compact sections, loads.
#[derive(Debug, Clone, PartialEq)]
pub struct CompactRotor {
    /// Hub translation, rotation and blade phase, in the medium frame.
    pub motion: RotorMotion,
    /// Compact sections shared by every blade.
    pub sections: BladeSections,
    /// Section loads, the same function of azimuth for every blade.
    pub loads: SectionLoads,
}

/// All samples of one element over one revolution.
#[derive(Debug, Clone)]
pub struct ElementTable {
    /// Rotor index in the problem, 0-based.
    pub rotor: usize,
    /// Blade index, 0-based.
    pub blade: usize,
    /// Section index, 0-based.
    pub section: usize,
    /// The element's F1A constants (medium, area, span).
    pub constants: ElementConstants,
    /// Samples at the uniform source times τ_j = j·T/N, j = 0..N, column-wise for the vectorised
    /// kernel.
    pub columns: SampleColumns,
    /// Displacement of the element over one revolution (hub velocity × period) [m].
    pub shift_per_revolution_m: Vector3<f64>,
    /// Revolution period T [s].
    pub period_s: f64,
}

impl ElementTable {
    /// Sample `j` of the unbounded sequence τ_j = j·T/N, built from the one-revolution table.
    #[inline]
    pub fn sample(&self, j: i64) -> SourceSample {
        let n = self.columns.len() as i64;
        let turns = j.div_euclid(n);
        let mut s = self.columns.get(j.rem_euclid(n) as usize);
        if turns != 0 {
            s.tau_s += turns as f64 * self.period_s;
            s.y += self.shift_per_revolution_m * turns as f64;
        }
        s
    }
}

impl CompactRotor {
    /// Checks shapes and values: every number finite, radii, spans and Ω positive, areas
    /// non-negative, load tables rectangular, axis and azimuth zero unit and orthogonal.
    pub fn validate(&self) -> Result<(), AcousticsError> {
        let bad = |what: &str| Err(AcousticsError::InvalidRotor(what.to_string()));
        let m = &self.motion;
        if m.blades == 0 {
            return bad("blades must be at least 1");
        }
        if !(m.omega_rad_s.is_finite() && m.omega_rad_s > 0.0) {
            return bad("rotational speed must be positive");
        }
        if (m.axis.norm() - 1.0).abs() > 1e-9 || (m.azimuth_zero.norm() - 1.0).abs() > 1e-9 {
            return bad("axis and azimuth zero must be unit vectors");
        }
        if m.axis.dot(&m.azimuth_zero).abs() > 1e-9 {
            return bad("azimuth zero must be orthogonal to the axis");
        }
        let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        if !finite(&m.hub_m) || !finite(&m.velocity_m_s) || !m.blade1_azimuth_rad.is_finite() {
            return bad("hub position, velocity and blade azimuth must be finite");
        }
        let s = &self.sections;
        let n = s.radius_m.len();
        if n == 0 {
            return bad("at least one section is needed");
        }
        if s.span_m.len() != n || s.area_m2.len() != n {
            return bad("radius, span and area need one value per section");
        }
        if s.radius_m.iter().chain(&s.span_m).any(|&x| !(x.is_finite() && x > 0.0)) {
            return bad("section radii and spans must be positive");
        }
        if s.area_m2.iter().any(|&x| !(x.is_finite() && x >= 0.0)) {
            return bad("section areas must be non-negative");
        }
        let row_ok = |row: &Vec<f64>| row.len() == n && row.iter().all(|x| x.is_finite());
        match &self.loads {
            SectionLoads::Constant { thrust_per_span_n_m, drag_per_span_n_m } => {
                if !row_ok(thrust_per_span_n_m) || !row_ok(drag_per_span_n_m) {
                    return bad("loads need one finite value per section");
                }
            }
            SectionLoads::Tabulated { azimuth_rad, thrust_per_span_n_m, drag_per_span_n_m } => {
                let k = azimuth_rad.len();
                if thrust_per_span_n_m.len() != k || drag_per_span_n_m.len() != k {
                    return bad("load tables need one row per tabulated azimuth");
                }
                if !thrust_per_span_n_m.iter().chain(drag_per_span_n_m).all(row_ok) {
                    return bad("each load-table row needs one finite value per section");
                }
                PeriodicKnots::new(azimuth_rad, TAU)
                    .map_err(|e| AcousticsError::InvalidRotor(format!("load azimuths: {e}")))?;
            }
        }
        Ok(())
    }

    /// The rotor's elements sampled at `samples_per_revolution` uniform source times.
    pub fn element_tables(
        &self,
        rotor_index: usize,
        samples_per_revolution: usize,
        density_kg_m3: f64,
        speed_of_sound_m_s: f64,
    ) -> Result<Vec<ElementTable>, AcousticsError> {
        self.validate()?;
        let m = &self.motion;
        let chi = m.rotation.sign();
        let period = m.period_s();
        let dt = period / samples_per_revolution as f64;
        let sections = self.sections.radius_m.len();
        let loads = LoadEvaluator::new(&self.loads)?;
        let mut tables = Vec::with_capacity(m.blades * sections);
        for blade in 0..m.blades {
            for section in 0..sections {
                let radius = self.sections.radius_m[section];
                let samples = (0..samples_per_revolution)
                    .map(|j| {
                        let tau = j as f64 * dt;
                        let p = m.point(blade, radius, tau);
                        let psi = m.blade_azimuth(blade, tau);
                        let (u, w) = m.disc_axes(psi);
                        let (thrust, thrust_rate_psi, drag, drag_rate_psi) = loads.at(section, psi);
                        let psi_rate = chi * m.omega_rad_s;
                        // On the fluid: −thrust along the axis, +drag along the blade's motion χ·w.
                        let f = -m.axis * thrust + w * (chi * drag);
                        let f1 = -m.axis * (thrust_rate_psi * psi_rate) + w * (chi * drag_rate_psi * psi_rate)
                            - u * (drag * m.omega_rad_s);
                        SourceSample {
                            tau_s: tau,
                            y: p.position,
                            y1: p.velocity,
                            y2: p.acceleration,
                            y3: p.jerk,
                            f,
                            f1,
                        }
                    })
                    .collect::<Vec<_>>();
                tables.push(ElementTable {
                    columns: SampleColumns::new(&samples),
                    rotor: rotor_index,
                    blade,
                    section,
                    constants: ElementConstants::new(
                        density_kg_m3,
                        speed_of_sound_m_s,
                        self.sections.area_m2[section],
                        self.sections.span_m[section],
                    ),
                    shift_per_revolution_m: m.velocity_m_s * period,
                    period_s: period,
                });
            }
        }
        Ok(tables)
    }
}

/// Section loads and their azimuth derivatives at any azimuth.
enum LoadEvaluator<'a> {
    Constant(&'a [f64], &'a [f64]),
    Splines(Vec<(crate::interp::PeriodicSpline, crate::interp::PeriodicSpline)>),
}

impl<'a> LoadEvaluator<'a> {
    fn new(loads: &'a SectionLoads) -> Result<Self, AcousticsError> {
        match loads {
            SectionLoads::Constant { thrust_per_span_n_m, drag_per_span_n_m } => {
                Ok(LoadEvaluator::Constant(thrust_per_span_n_m, drag_per_span_n_m))
            }
            SectionLoads::Tabulated { azimuth_rad, thrust_per_span_n_m, drag_per_span_n_m } => {
                let knots = PeriodicKnots::new(azimuth_rad, TAU)
                    .map_err(|e| AcousticsError::InvalidRotor(format!("load azimuths: {e}")))?;
                let sections = thrust_per_span_n_m[0].len();
                let column = |table: &[Vec<f64>], s: usize| table.iter().map(|row| row[s]).collect::<Vec<_>>();
                let fit = |table: &[Vec<f64>], s: usize| {
                    knots.fit(&column(table, s)).map_err(|e| AcousticsError::InvalidRotor(e.to_string()))
                };
                let splines = (0..sections)
                    .map(|s| Ok((fit(thrust_per_span_n_m, s)?, fit(drag_per_span_n_m, s)?)))
                    .collect::<Result<_, AcousticsError>>()?;
                Ok(LoadEvaluator::Splines(splines))
            }
        }
    }

    /// (thrust, d thrust/dψ, drag, d drag/dψ) of `section` at azimuth `psi`.
    fn at(&self, section: usize, psi: f64) -> (f64, f64, f64, f64) {
        match self {
            LoadEvaluator::Constant(thrust, drag) => (thrust[section], 0.0, drag[section], 0.0),
            LoadEvaluator::Splines(splines) => {
                let (t, dt) = splines[section].0.eval(psi);
                let (d, dd) = splines[section].1.eval(psi);
                (t, dt, d, dd)
            }
        }
    }
}
