//! Builders shared by the acoustic tests.

use nalgebra::Vector3;
use rotorphase::acoustics::{
    BladeSections, CompactRotor, FwhProblem, Medium, Observer, ObserverSignal, ObserverTime, Rotation, RotorMotion,
    SectionLoads, solve,
};
use std::f64::consts::{PI, TAU};

pub const RHO: f64 = 1.226;
pub const C: f64 = 340.0;

/// The verification ring of tests/data/README.md: B = 2, 2200 rpm, one compact element per
/// blade at R_e = 0.93472 m, T = 1649.0 N, Q = 129.685 N·m, V_b = 1e-4 m³.
pub struct Ring {
    pub blades: usize,
    pub rpm: f64,
    pub radius_m: f64,
    pub thrust_n: f64,
    pub torque_nm: f64,
    pub volume_m3: f64,
}

pub const RING: Ring =
    Ring { blades: 2, rpm: 2200.0, radius_m: 0.93472, thrust_n: 1649.0, torque_nm: 129.685, volume_m3: 1e-4 };

impl Ring {
    pub fn omega(&self) -> f64 {
        self.rpm * TAU / 60.0
    }

    /// A rotor about `axis` (unit) with one element of span `span_m` per blade.
    pub fn rotor(
        &self,
        axis: Vector3<f64>,
        azimuth_zero: Vector3<f64>,
        hub: Vector3<f64>,
        velocity: Vector3<f64>,
    ) -> CompactRotor {
        let span = 0.05;
        let b = self.blades as f64;
        CompactRotor {
            motion: RotorMotion {
                blades: self.blades,
                omega_rad_s: self.omega(),
                rotation: Rotation::Ccw,
                axis,
                azimuth_zero,
                blade1_azimuth_rad: 0.0,
                hub_m: hub,
                velocity_m_s: velocity,
            },
            sections: BladeSections {
                radius_m: vec![self.radius_m],
                span_m: vec![span],
                area_m2: vec![self.volume_m3 / span],
            },
            loads: SectionLoads::Constant {
                thrust_per_span_n_m: vec![self.thrust_n / b / span],
                drag_per_span_n_m: vec![self.torque_nm / (b * self.radius_m) / span],
            },
        }
    }

    pub fn hovering(&self) -> CompactRotor {
        self.rotor(Vector3::z(), Vector3::x(), Vector3::zeros(), Vector3::zeros())
    }
}

/// Observer at distance `r` and polar angle `theta_deg` from +z, in the x–z plane.
pub fn polar_point(r: f64, theta_deg: f64) -> Vector3<f64> {
    let t = theta_deg * PI / 180.0;
    Vector3::new(r * t.sin(), 0.0, r * t.cos())
}

pub fn fixed(position: Vector3<f64>) -> Observer {
    Observer { position_m: position, velocity_m_s: Vector3::zeros() }
}

pub fn problem(
    rotors: Vec<CompactRotor>,
    observers: Vec<Observer>,
    samples: usize,
    window: Option<ObserverTime>,
) -> FwhProblem {
    FwhProblem {
        medium: Medium { density_kg_m3: RHO, speed_of_sound_m_s: C },
        rotors,
        observers,
        source_samples_per_revolution: samples,
        observer_time: window,
    }
}

pub fn solve_one(problem: &FwhProblem) -> ObserverSignal {
    solve(problem).expect("solver").remove(0)
}

/// rms of shaft order n from a periodic signal's harmonics [Pa] (thickness, loading, total).
pub fn order_rms(signal: &ObserverSignal, n: usize) -> (f64, f64, f64) {
    let h = signal.harmonics.as_ref().expect("periodic signal");
    let rms = |x: &rotorphase::acoustics::Harmonics| x.amplitude_pa(n) / 2f64.sqrt();
    (rms(&h.thickness), rms(&h.loading), rms(&h.total))
}

pub fn relative_error(got: f64, expected: f64) -> f64 {
    (got - expected).abs() / expected.abs()
}
