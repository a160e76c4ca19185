//! How a rotor is simulated: the `RotorModel` contract, its operating point and its output.
//!
//! `BladeLoads` is the whole contract with the acoustic solver: blade geometry per section and the
//! sectional loads around the azimuth, in SI units. Acoustics needs nothing else from here.

pub mod bemt;
pub mod inflow;
pub mod interference;
pub mod polar;
pub mod vortex;

use crate::atmosphere::Air;
use crate::geometry::{Rotation, Rotor};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub use bemt::{Bemt, BemtOptions, SkewModel};
pub use interference::WakeInterference;
pub use polar::PolarOptions;

/// An aerodynamic model of one rotor in steady flight; other rotors reach it only through
/// `OperatingPoint::interference_inflow_m_s`.
pub trait RotorModel: Sync {
    /// Loads of `rotor` at `op`, periodic over one revolution.
    fn solve(&self, rotor: &Rotor, op: &OperatingPoint) -> Result<BladeLoads, AeroError>;
}

/// Steady flight condition of one rotor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OperatingPoint {
    /// Still air the rotor flies in.
    pub air: Air,
    /// Velocity of the hub relative to the undisturbed air, in the hub frame (x nose, y left, z up
    /// along the rotor axis) [m/s]. Positive z is climb along the axis.
    pub hub_velocity_m_s: Vector3<f64>,
    /// Extra inflow through the disc from the wakes of other rotors, uniform, positive down along
    /// −z (default 0: an isolated rotor) [m/s]. It is part of the onset flow: the rotor model treats
    /// it like a climb speed (`interference`).
    #[serde(default)]
    pub interference_inflow_m_s: f64,
}

impl OperatingPoint {
    /// Hover: hub at rest in still air, no interference inflow.
    pub fn hover(air: Air) -> Self {
        OperatingPoint { air, hub_velocity_m_s: Vector3::zeros(), interference_inflow_m_s: 0.0 }
    }

    /// Level flight at `speed_m_s` along +x of the local horizontal frame with the body (and rotor
    /// axis) pitched by `pitch_attitude_rad` (positive nose up).
    pub fn level_flight(air: Air, speed_m_s: f64, pitch_attitude_rad: f64) -> Self {
        OperatingPoint::straight_flight(air, speed_m_s, 0.0, pitch_attitude_rad)
    }

    /// Straight flight at `speed_m_s` along the flight path, climbing at `flight_path_angle_rad`
    /// γ above the horizontal +x (negative: descent), with the body pitched by
    /// `pitch_attitude_rad` Θ: the hub moves at V·(cos(γ − Θ), 0, sin(γ − Θ)) in the hub frame.
    pub fn straight_flight(air: Air, speed_m_s: f64, flight_path_angle_rad: f64, pitch_attitude_rad: f64) -> Self {
        let (s, c) = (flight_path_angle_rad - pitch_attitude_rad).sin_cos();
        OperatingPoint {
            air,
            hub_velocity_m_s: Vector3::new(speed_m_s * c, 0.0, speed_m_s * s),
            interference_inflow_m_s: 0.0,
        }
    }

    /// This operating point with `inflow_m_s` of extra inflow through the disc (positive down).
    pub fn with_interference_inflow(self, inflow_m_s: f64) -> Self {
        OperatingPoint { interference_inflow_m_s: inflow_m_s, ..self }
    }
}

/// Hub loads averaged over one revolution, all blades together, in the (non-rotating) hub frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HubLoads {
    /// Force along the rotor axis (+z) [N].
    pub thrust_n: f64,
    /// In-plane force along −x, i.e. rearward (the rotor's drag in forward flight) [N].
    pub h_force_n: f64,
    /// In-plane force along +y (left) [N].
    pub y_force_n: f64,
    /// Aerodynamic torque the shaft must supply, positive for a power-absorbing rotor [N·m]; it acts
    /// on the airframe as −χ·torque about +z.
    pub torque_nm: f64,
    /// Shaft power torque·Ω [W].
    pub power_w: f64,
    /// Moment about the hub +x axis, right-handed (positive lifts the left side) [N·m].
    pub roll_moment_nm: f64,
    /// Moment about the hub +y axis, right-handed (positive pitches the nose down) [N·m].
    pub pitch_moment_nm: f64,
}

/// Non-fatal findings of a solve; the loads are still valid, within the model's limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum AeroWarning {
    /// Blade elements beyond the stall angle (their loads come from the post-stall model).
    Stall {
        /// Stalled elements, counted over every section at every azimuth step (and blade, in the
        /// free-wake model) [-].
        elements: usize,
        /// Elements evaluated, counted the same way [-].
        total: usize,
        /// Inner end of the stalled span, r/R (the free-wake model reports its whole line) [-].
        min_r_over_radius: f64,
        /// Outer end of the stalled span, r/R (the free-wake model reports its whole line) [-].
        max_r_over_radius: f64,
    },
    /// Blade elements in reversed flow (the free stream hits the trailing edge).
    ReverseFlow {
        /// Elements in reversed flow, counted like the stalled ones [-].
        elements: usize,
        /// Elements evaluated [-].
        total: usize,
    },
    /// Section Mach number above the range of the Prandtl–Glauert correction (0.8).
    HighMach {
        /// Largest section Mach number met [-].
        max_mach: f64,
    },
    /// Axial descent slower than twice the induced velocity: momentum theory does not hold there.
    VortexRingState {
        /// Axial descent speed through the disc, positive down [m/s].
        descent_m_s: f64,
        /// Hover induced velocity √(T/(2ρA)) at the computed thrust [m/s].
        induced_velocity_m_s: f64,
    },
    /// A time-marching model stopped at its revolution budget before its loads were periodic.
    NotPeriodic {
        /// Revolutions simulated [-].
        revolutions: usize,
        /// Last relative change of the revolution-mean thrust (NaN if never measured; JSON null) [-].
        #[serde(deserialize_with = "nan_if_null")]
        change: f64,
    },
}

/// JSON writes a NaN as null: read a null back as NaN (a stored checkpoint's warnings).
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl std::fmt::Display for AeroWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AeroWarning::Stall { elements, total, min_r_over_radius, max_r_over_radius } => write!(
                f,
                "{elements} of {total} blade elements stalled (r/R {min_r_over_radius:.2} to \
                 {max_r_over_radius:.2}); their loads come from the post-stall model"
            ),
            AeroWarning::ReverseFlow { elements, total } => {
                write!(f, "{elements} of {total} blade elements in reversed flow")
            }
            AeroWarning::HighMach { max_mach } => {
                write!(f, "section Mach number reaches {max_mach:.2}, above the Prandtl-Glauert range (0.8)")
            }
            AeroWarning::VortexRingState { descent_m_s, induced_velocity_m_s } => write!(
                f,
                "descent {descent_m_s:.2} m/s within twice the induced velocity \
                 {induced_velocity_m_s:.2} m/s: momentum inflow is not valid (vortex ring state)"
            ),
            AeroWarning::NotPeriodic { revolutions, change } => {
                write!(f, "loads not periodic after {revolutions} revolutions (last change {:.2} %)", 100.0 * change)
            }
        }
    }
}

/// Why a rotor model could not produce loads.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AeroError {
    /// The air is not finite and positive, a hub velocity or interference inflow is not finite or
    /// exceeds the tip speed, the collective is beyond ±1 rad, or a thrust has no momentum inflow.
    #[error("operating point: {what} = {value} is not usable")]
    OperatingPoint {
        /// Quantity and unit.
        what: &'static str,
        /// Value given.
        value: f64,
    },
    /// A model option (resolution, polar constant, far-wake factor) is outside its range.
    #[error("model option: {what} = {value} is outside {range}")]
    Options {
        /// Option and unit.
        what: &'static str,
        /// Value given.
        value: f64,
        /// Accepted range, as text.
        range: &'static str,
    },
    /// The momentum balance of one annulus had no root within the search range.
    #[error("inflow did not converge at section {section} (r/R = {r_over_radius:.3})")]
    InflowNotConverged {
        /// Section index, 0-based from the root.
        section: usize,
        /// Its radial position, r/R [-].
        r_over_radius: f64,
    },
    /// The mean inflow and the skew harmonics did not settle within the pass limit.
    #[error("wake skew iteration did not converge in {iterations} passes")]
    SkewNotConverged {
        /// Passes made [-].
        iterations: usize,
    },
    /// The free-wake simulation behind [`vortex::VortexModel`] failed (its message).
    #[error("full simulation: {0}")]
    Simulation(String),
}

/// Sectional blade loads over one revolution plus the revolution-averaged hub loads.
///
/// What is stored: all blades are identical and equally spaced, so the loads are one function of the
/// azimuth *position* ψ of a blade; any blade standing at `azimuth_deg[j]` carries
/// `thrust_per_span_n_m[j][i]` and `drag_per_span_n_m[j][i]` on section `i`.
///
/// Azimuth: SPEC §1 sense for both rotation senses — 0 on the hub +x axis (the nose), positive
/// counter-clockwise seen from above, `azimuth_deg[j] = j·360/n`. A ccw blade passes the grid in
/// increasing j with time, a cw blade in decreasing j: blade b (0-based) of a rotor with blade 1
/// at ψ₁(t) stands at ψ₁(t) + χ·b·360°/N_b, with ψ₁(t) = ψ₁(0) + χ·Ω·t.
///
/// Loads are the force of the air on the blade per unit span: thrust along the rotor axis (+z),
/// in-plane drag opposing the blade's motion (positive for a power-absorbing section).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BladeLoads {
    /// Number of blades, identical and equally spaced [-].
    pub blade_count: usize,
    /// Rotation sense seen from above; sets how a blade passes the azimuth grid.
    pub rotation: Rotation,
    /// Shaft speed, positive [rad/s].
    pub omega_rad_s: f64,
    /// Tip radius [m].
    pub radius_m: f64,
    /// Radius of each section's centre [m].
    pub section_radius_m: Vec<f64>,
    /// Spanwise width of each section [m].
    pub section_span_m: Vec<f64>,
    /// Chord of each section [m].
    pub section_chord_m: Vec<f64>,
    /// Cross-section area of each section, 0.6851·(t/c)·c² [m²].
    pub section_area_m2: Vec<f64>,
    /// Azimuth grid, uniform over 360° [deg] (see the type's doc for its sense).
    pub azimuth_deg: Vec<f64>,
    /// Thrust per unit span, `[azimuth][section]` [N/m].
    pub thrust_per_span_n_m: Vec<Vec<f64>>,
    /// In-plane drag per unit span opposing the rotation, `[azimuth][section]` [N/m].
    pub drag_per_span_n_m: Vec<Vec<f64>>,
    /// Revolution-averaged hub loads of all blades together.
    pub hub: HubLoads,
    /// Mean induced velocity through each section's annulus, positive down: the blade-element
    /// model's momentum inflow v₀(r), without the skew harmonic (empty for a model that has no
    /// such inflow, the free wake) [m/s].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub annulus_inflow_m_s: Vec<f64>,
    /// Limits of the model the solve touched; the loads are valid within them.
    pub warnings: Vec<AeroWarning>,
}

impl BladeLoads {
    /// The loads of the mirror-image rotor about the hub x–z plane (opposite rotation, flight
    /// condition mirrored): a load at ψ moves to −ψ, side force and roll moment change sign.
    pub fn mirrored(&self) -> BladeLoads {
        let n = self.azimuth_deg.len();
        let flip = |table: &Vec<Vec<f64>>| (0..n).map(|j| table[(n - j) % n].clone()).collect();
        BladeLoads {
            rotation: self.rotation.opposite(),
            thrust_per_span_n_m: flip(&self.thrust_per_span_n_m),
            drag_per_span_n_m: flip(&self.drag_per_span_n_m),
            hub: HubLoads { y_force_n: -self.hub.y_force_n, roll_moment_nm: -self.hub.roll_moment_nm, ..self.hub },
            ..self.clone()
        }
    }

    /// Area mean of the annulus inflow over the swept annulus, Σ v₀ r Δr / Σ r Δr (None without
    /// an annulus inflow) [m/s].
    pub fn mean_annulus_inflow_m_s(&self) -> Option<f64> {
        if self.annulus_inflow_m_s.len() != self.section_radius_m.len() || self.annulus_inflow_m_s.is_empty() {
            return None;
        }
        let weights = self.section_radius_m.iter().zip(&self.section_span_m).map(|(r, dr)| r * dr);
        let (num, den) = weights.zip(&self.annulus_inflow_m_s).fold((0.0, 0.0), |(n, d), (w, v)| (n + w * v, d + w));
        Some(num / den)
    }

    /// Blade thrust (one blade, integrated over the span) at each azimuth step [N].
    pub fn blade_thrust_n(&self) -> Vec<f64> {
        self.thrust_per_span_n_m
            .iter()
            .map(|row| row.iter().zip(&self.section_span_m).map(|(t, s)| t * s).sum())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::OperatingPoint;

    /// The hub frame's velocity for a flight-path angle γ and attitude Θ is V·(cos(γ − Θ), 0,
    /// sin(γ − Θ)): level flight as before, a vertical climb axial along +z, a vertical descent
    /// along −z (hand algebra, 1e-12).
    #[test]
    fn straight_flight_velocity_in_the_hub_frame() {
        let air = crate::atmosphere::isa(0.0, 0.0).unwrap();
        let level = OperatingPoint::level_flight(air, 20.0, -0.1);
        let (s, c) = (-0.1f64).sin_cos();
        assert!((level.hub_velocity_m_s - nalgebra::Vector3::new(20.0 * c, 0.0, -20.0 * s)).norm() < 1e-12);
        let climb = OperatingPoint::straight_flight(air, 5.0, std::f64::consts::FRAC_PI_2, 0.0);
        assert!((climb.hub_velocity_m_s - nalgebra::Vector3::new(0.0, 0.0, 5.0)).norm() < 1e-12);
        let descent = OperatingPoint::straight_flight(air, 5.0, -std::f64::consts::FRAC_PI_2, 0.0);
        assert!((descent.hub_velocity_m_s - nalgebra::Vector3::new(0.0, 0.0, -5.0)).norm() < 1e-12);
        let glide = OperatingPoint::straight_flight(air, 30.0, -0.1, -0.1);
        assert!((glide.hub_velocity_m_s - nalgebra::Vector3::new(30.0, 0.0, 0.0)).norm() < 1e-12);
    }
}
