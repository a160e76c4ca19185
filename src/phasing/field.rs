//! Per-rotor acoustic fields: an isolated rotor's blade loads placed at its hub on the vehicle,
//! propagated by FW-H to every observer of a grid moving with the vehicle, kept as complex
//! shaft-order harmonics P_{k,n}(x) at zero phase.

use super::PhasingError;
use crate::acoustics::{
    self, BladeSections, CompactRotor, FwhProblem, Harmonics, Medium, Observer, ObserverGrid, RotorMotion, SectionLoads,
};
use crate::aero::BladeLoads;
use crate::geometry::Hub;
use nalgebra::{Matrix3, Vector3};
use rustfft::num_complex::Complex64;

/// Where the rotors are and how the vehicle flies, for placing isolated solutions.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// Hubs in rotor order, positions in the body frame relative to the centre of gravity (rigs:
    /// to the rig origin).
    pub hubs: Vec<Hub>,
    /// Θ, positive nose up [rad]; rotor axes are the body z axis.
    pub pitch_attitude_rad: f64,
    /// Flight speed along the flight path [m/s]; 0 in hover.
    pub speed_m_s: f64,
    /// Flight-path angle γ above +x of the local horizontal frame, positive climbing [rad].
    pub flight_path_angle_rad: f64,
    /// Bank angle μ of a level turn about the flight path, positive right side down (0 straight)
    /// [rad].
    pub bank_angle_rad: f64,
    /// Sideslip β, the body yawed nose left from the flight path (0 straight) [rad].
    pub sideslip_rad: f64,
    /// The trim's roll attitude φ_b of the body from the banked frame (0 in straight flight)
    /// [rad].
    pub roll_attitude_rad: f64,
}

/// Resolution of a field computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldOptions {
    /// BPF harmonics kept, m = 1..=M (shaft orders n = m·B); default 20. Phase shifting acts on
    /// the first few (thesis §5); the truncation loss is reported.
    pub bpf_harmonics: usize,
    /// Source samples per revolution; default 360, which resolves order 40 to < 0.5 %.
    pub samples_per_revolution: usize,
}

impl FieldOptions {
    /// `bpf_harmonics` harmonics of a `blades`-bladed rotor, sampled at 360 per revolution or at
    /// least 8 samples per period of the highest kept order.
    pub fn for_harmonics(bpf_harmonics: usize, blades: usize) -> Self {
        FieldOptions { bpf_harmonics, samples_per_revolution: 360.max(8 * bpf_harmonics * blades) }
    }
}

impl Default for FieldOptions {
    fn default() -> Self {
        FieldOptions { bpf_harmonics: 20, samples_per_revolution: 360 }
    }
}

/// One rotor's harmonics at every observer of a grid, at zero phase (blade 1 on azimuth 0 at t = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct RotorField {
    /// Name of the grid the field was computed on; fields combine only on the same grid.
    pub grid_name: String,
    /// Blades of the rotor B [-].
    pub blades: usize,
    /// Shaft frequency Ω/2π [Hz].
    pub fundamental_hz: f64,
    /// Shaft orders kept: B, 2B, …, M·B.
    pub orders: Vec<usize>,
    /// `harmonics[observer · orders.len() + m]` = P_{n_m}(x) [Pa], `p(t) = Σ P_n e^{inΩt}` + c.c.
    pub harmonics: Vec<Complex64>,
    /// Number of observers of the grid.
    pub observers: usize,
    /// Largest fraction of an observer's mean-square pressure outside the kept orders [-].
    pub truncation_loss: f64,
}

/// The compact rotor of `loads` placed at `hub` on a vehicle whose body axes are `axes` (columns
/// x, y, z in the local horizontal frame, [`Placement::body_axes`]) moving at `velocity_m_s`, with
/// phase ΔΨ: blade 1 starts at azimuth χ·ΔΨ (SPEC §1). Frames: local horizontal, origin at the
/// vehicle centre.
pub fn place(
    loads: &BladeLoads,
    hub: &Hub,
    axes: &Matrix3<f64>,
    velocity_m_s: Vector3<f64>,
    phase_rad: f64,
) -> CompactRotor {
    let (body_x, body_y, body_z): (Vector3<f64>, Vector3<f64>, Vector3<f64>) =
        (axes.column(0).into(), axes.column(1).into(), axes.column(2).into());
    let to_local = |v: Vector3<f64>| body_x * v.x + body_y * v.y + body_z * v.z;
    CompactRotor {
        motion: RotorMotion {
            blades: loads.blade_count,
            omega_rad_s: loads.omega_rad_s,
            rotation: hub.rotation,
            axis: body_z,
            azimuth_zero: body_x,
            blade1_azimuth_rad: hub.rotation.sign() * phase_rad,
            hub_m: to_local(hub.position_m),
            velocity_m_s,
        },
        sections: BladeSections {
            radius_m: loads.section_radius_m.clone(),
            span_m: loads.section_span_m.clone(),
            area_m2: loads.section_area_m2.clone(),
        },
        loads: SectionLoads::Tabulated {
            azimuth_rad: loads.azimuth_deg.iter().map(|a| a.to_radians()).collect(),
            thrust_per_span_n_m: loads.thrust_per_span_n_m.clone(),
            drag_per_span_n_m: loads.drag_per_span_n_m.clone(),
        },
    }
}

/// Observers of `grid` moving with the vehicle at `velocity_m_s`.
pub fn observers(grid: &ObserverGrid, velocity_m_s: Vector3<f64>) -> Vec<Observer> {
    grid.points_m.iter().map(|&p| Observer { position_m: p, velocity_m_s }).collect()
}

impl RotorField {
    /// FW-H of one placed rotor at every observer of `grid` (observers moving with the vehicle).
    pub fn compute(
        rotor: &CompactRotor,
        grid: &ObserverGrid,
        velocity_m_s: Vector3<f64>,
        medium: Medium,
        options: FieldOptions,
    ) -> Result<RotorField, PhasingError> {
        let blades = rotor.motion.blades;
        let orders: Vec<usize> = (1..=options.bpf_harmonics).map(|m| m * blades).collect();
        let highest = *orders.last().ok_or(PhasingError::Options("at least one BPF harmonic".into()))?;
        if options.samples_per_revolution < 4 * highest {
            return Err(PhasingError::Options(format!(
                "{} samples per revolution cannot resolve shaft order {highest}: use at least {}",
                options.samples_per_revolution,
                4 * highest
            )));
        }
        let problem = FwhProblem {
            medium,
            rotors: vec![rotor.clone()],
            observers: observers(grid, velocity_m_s),
            source_samples_per_revolution: options.samples_per_revolution,
            observer_time: None,
        };
        let signals = acoustics::solve(&problem)?;
        let mut harmonics = Vec::with_capacity(signals.len() * orders.len());
        let mut truncation_loss = 0.0f64;
        for s in &signals {
            let h = &s.harmonics.as_ref().expect("observers move with the hub: periodic").total;
            let kept = kept_mean_square(h, &orders);
            let total = h.mean_square_pa2();
            if total > 0.0 {
                truncation_loss = truncation_loss.max(1.0 - kept / total);
            }
            harmonics.extend(orders.iter().map(|&n| h.coefficients[n - 1]));
        }
        Ok(RotorField {
            grid_name: grid.name.clone(),
            blades,
            fundamental_hz: rotor.motion.omega_rad_s / std::f64::consts::TAU,
            orders,
            harmonics,
            observers: signals.len(),
            truncation_loss,
        })
    }

    /// P_n of order index `m` at `observer`.
    pub fn at(&self, observer: usize, m: usize) -> Complex64 {
        self.harmonics[observer * self.orders.len() + m]
    }
}

/// Mean square of the shaft `orders` of a periodic signal's harmonics, Σ 2|P_n|² [Pa²].
pub fn kept_mean_square(harmonics: &Harmonics, orders: &[usize]) -> f64 {
    orders.iter().map(|&n| 2.0 * harmonics.coefficients[n - 1].norm_sqr()).sum()
}

impl Placement {
    /// Velocity of the vehicle in the local horizontal frame, V·(cos γ, 0, sin γ) [m/s].
    ///
    /// In a turn the rotors and observers translate at the centre of gravity's velocity along the
    /// tangent of the turn (the phase engine needs a constant velocity): the rotation's ω × r_hub
    /// (at most 1.6 % of V in the shipped turns, ω·R_v/V) and the path's curvature over the
    /// propagation time are left out of the acoustics, while the blade loads have them.
    pub fn velocity_m_s(&self) -> Vector3<f64> {
        crate::trim::path_velocity_m_s(self.speed_m_s, self.flight_path_angle_rad)
    }

    /// Body axes in the local horizontal frame (columns x, y, z): pitched by Θ in straight flight,
    /// banked, yawed by the sideslip and rolled by the trim's roll attitude otherwise
    /// ([`crate::trim::FlightCondition`]'s rotation order).
    pub fn body_axes(&self) -> Matrix3<f64> {
        if self.bank_angle_rad == 0.0 && self.sideslip_rad == 0.0 && self.roll_attitude_rad == 0.0 {
            let (s, c) = self.pitch_attitude_rad.sin_cos();
            return Matrix3::from_columns(&[Vector3::new(c, 0.0, s), Vector3::y(), Vector3::new(-s, 0.0, c)]);
        }
        crate::trim::body_axes(self.bank_angle_rad, self.sideslip_rad, self.pitch_attitude_rad, self.roll_attitude_rad)
    }

    /// The rotors of a case as trimmed: vehicle hubs at the trimmed attitude and flight velocity,
    /// or rig hubs in hover.
    pub fn for_case(case: &crate::case::vehicle::Case, trim: &crate::trim::TrimResult) -> Placement {
        use crate::case::vehicle::CaseKind;
        match &case.kind {
            CaseKind::Vehicle { vehicle, flight, .. } => Placement {
                hubs: vehicle.hubs.clone(),
                pitch_attitude_rad: trim.state.pitch_attitude_rad,
                speed_m_s: flight.speed_m_s,
                flight_path_angle_rad: flight.flight_path_angle_rad,
                bank_angle_rad: flight.bank_angle_rad,
                sideslip_rad: flight.sideslip_rad,
                roll_attitude_rad: trim.state.roll_attitude_rad,
            },
            CaseKind::Rig { hubs, .. } => Placement {
                hubs: hubs.clone(),
                pitch_attitude_rad: 0.0,
                speed_m_s: 0.0,
                flight_path_angle_rad: 0.0,
                bank_angle_rad: 0.0,
                sideslip_rad: 0.0,
                roll_attitude_rad: 0.0,
            },
        }
    }
}

/// The still air of a case, for the acoustic solver.
pub fn medium_of(case: &crate::case::vehicle::Case) -> Medium {
    Medium { density_kg_m3: case.air.density_kg_m3, speed_of_sound_m_s: case.air.speed_of_sound_m_s }
}
