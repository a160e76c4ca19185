//! Trim of a multirotor in steady flight: straight, level or climbing at a flight-path angle γ
//! (3 degrees of freedom: surge, heave, pitch), or a level coordinated turn at bank angle μ and/or
//! sideslip β (5 degrees of freedom: the lateral force and the roll moment added), by
//! Newton–Raphson with a finite-difference Jacobian, over any `RotorModel`.
//!
//! Symmetric flight (no bank, no sideslip): residual y = [F_x, F_z, M_y] in the local horizontal
//! frame at the centre of gravity: rotor hub loads (revolution averages), weight, fuselage and boom
//! drag (along the flight path, opposing the motion). Trim vector x = [x₁, x₂, x₃] maps to
//! the controls by θ₀,k = x₂ − x₁·x_k/max_j|x_j| (x_k the hub's body x) and Θ = −x₃ (SPEC §4).
//! M_y is right-handed about +y (left), i.e. positive nose down.
//!
//! Turns and sideslip ([`FlightCondition::is_symmetric`] false): the flight is level and the
//! vehicle is in a steady state of a body rotating at the turn rate; y = [F_x, F_z, M_y, F_y,
//! M_x], forces in the banked frame (the local horizontal frame rolled by μ about the flight
//! path), moments in body axes, the apparent gravity W/cos μ along the banked vertical. Two more
//! trim variables: a lateral differential collective x₄ (θ₀,k −= x₄·y_k/max_j|y_j|, positive
//! raises the right-hand rotors) and the roll attitude φ_b = x₅ of the body from the banked frame
//! (positive right side down, like μ). Each hub sees its own velocity V + ω × r_hub
//! ([`FlightCondition::hub_operating_points`]). Neglected: gyroscopic moments of the spinning
//! rotors and the body's own ω × (I·ω) (no inertia in a case; of order I·ω²·sin μ, a few N·m for
//! the shipped turns), the rotation's effect on the blade loads other than the hub velocities,
//! and the yaw moment (as in straight flight).
//!
//! Rotors interact through their wakes (`aero::interference`): inside every residual evaluation the
//! extra inflow of each rotor and the rotor solutions are iterated to a fixed point, so the
//! residual is a smooth function of x and the finite-difference Jacobian stays meaningful. With
//! rotors affecting only rotors downstream the iteration ends exactly after as many passes as there
//! are rows of rotors. The wakes leave with the centre of gravity's velocity (one skew for all
//! rotors; the per-hub differences of a turn, ω·r_hub, are at most 1.6 % of V in the shipped turns).
//!
//! # Reference
//! Thesis §3.1.1 (Donnini's trim procedure: mapping matrix, Newton–Raphson with finite-difference
//! Jacobian); Dennis & Schnabel, *Numerical Methods for Unconstrained Optimization and Nonlinear
//! Equations* (1996), §5.4 (finite-difference Newton) and §6.3 (step-length limit); Etkin & Reid,
//! *Dynamics of Flight* 3rd ed. (1996), §4.4 (steady coordinated turn: n = 1/cos μ,
//! ω = g·tan μ/V).

use crate::aero::{AeroError, AeroWarning, BladeLoads, HubLoads, OperatingPoint, RotorModel, WakeInterference};
use crate::atmosphere::Air;
use crate::geometry::vehicle::GRAVITY_M_S2;
use crate::geometry::{Hub, Rotation, Rotor, Vehicle};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Steady flight: along +x of the local horizontal frame (x forward along the path's horizontal
/// projection, y left, z up) when level, climbing (or descending) at the flight-path angle γ, or
/// level and banked or sideslipping.
///
/// Body orientation in the local horizontal frame: R = R_x(μ)·R_z(β)·R_y(−Θ)·R_x(φ_b): banked by μ
/// about the flight path, yawed by β about the banked vertical, pitched by Θ (nose up) about the
/// body y axis, rolled by the trim's roll attitude φ_b about the body x axis (R_a right-handed
/// about axis a). Straight flight (μ = β = φ_b = 0) is the pitch R_y(−Θ) alone, Θ from the
/// horizontal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlightCondition {
    /// Still air at the flight altitude.
    pub air: Air,
    /// True airspeed along the flight path [m/s].
    pub speed_m_s: f64,
    /// Flight-path angle γ above the horizontal, positive climbing, −90° to 90° (0: level; ±90°:
    /// vertical climb or descent) [rad].
    #[serde(default)]
    pub flight_path_angle_rad: f64,
    /// Bank angle μ of a steady coordinated level turn: the roll about the flight path, positive
    /// right side down, turning right; |μ| below 60°, level flight with speed only (default 0:
    /// straight flight) [rad]. Absent from the serialisation when 0, so a straight case hashes as
    /// before turns existed.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub bank_angle_rad: f64,
    /// Sideslip β: the body yawed by β about the banked vertical from the flight path, positive
    /// nose left, so the air comes from the right (the aeronautical sign); |β| up to 30°, level
    /// flight with speed only (default 0) [rad]. Absent from the serialisation when 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub sideslip_rad: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// |Bank angle| a turn must stay below (load factor 2) [deg].
pub const MAX_BANK_ANGLE_DEG: f64 = 60.0;

/// Largest |sideslip|: beyond it the fuselage and boom flat-plate areas, measured head on, no
/// longer stand for the side-on drag [deg].
pub const MAX_SIDESLIP_DEG: f64 = 30.0;

/// Right-handed rotation by `angle_rad` about the body or frame axis `axis` (0 x, 1 y, 2 z).
fn rotation(axis: usize, angle_rad: f64) -> Matrix3<f64> {
    let (s, c) = angle_rad.sin_cos();
    match axis {
        0 => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        1 => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        _ => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

/// Body axes in the local horizontal frame (columns x, y, z) at bank μ, sideslip β, pitch
/// attitude Θ and roll attitude φ_b: R_x(μ)·R_z(β)·R_y(−Θ)·R_x(φ_b) ([`FlightCondition`]).
pub fn body_axes(
    bank_angle_rad: f64,
    sideslip_rad: f64,
    pitch_attitude_rad: f64,
    roll_attitude_rad: f64,
) -> Matrix3<f64> {
    rotation(0, bank_angle_rad)
        * rotation(2, sideslip_rad)
        * rotation(1, -pitch_attitude_rad)
        * rotation(0, roll_attitude_rad)
}

/// Velocity V·(cos γ, 0, sin γ) of straight flight at `speed_m_s` along a path climbing at
/// `flight_path_angle_rad`, in the local horizontal frame [m/s].
pub fn path_velocity_m_s(speed_m_s: f64, flight_path_angle_rad: f64) -> Vector3<f64> {
    let (s, c) = flight_path_angle_rad.sin_cos();
    Vector3::new(speed_m_s * c, 0.0, speed_m_s * s)
}

impl FlightCondition {
    /// Level flight at `speed_m_s`.
    pub fn level(air: Air, speed_m_s: f64) -> FlightCondition {
        FlightCondition { air, speed_m_s, flight_path_angle_rad: 0.0, bank_angle_rad: 0.0, sideslip_rad: 0.0 }
    }

    /// Dynamic pressure ½ρV² [Pa].
    pub fn dynamic_pressure_pa(&self) -> f64 {
        0.5 * self.air.density_kg_m3 * self.speed_m_s * self.speed_m_s
    }

    /// Velocity of the vehicle in the local horizontal frame [m/s].
    pub fn velocity_m_s(&self) -> Vector3<f64> {
        path_velocity_m_s(self.speed_m_s, self.flight_path_angle_rad)
    }

    /// Climb rate V·sin γ, negative descending [m/s].
    pub fn climb_rate_m_s(&self) -> f64 {
        self.velocity_m_s().z
    }

    /// The operating point of every hub at pitch attitude `pitch_attitude_rad` (positive nose up)
    /// in straight flight; in a turn or sideslip, that of the centre of gravity at zero roll
    /// attitude (the hubs' own: [`FlightCondition::hub_operating_points`]).
    pub fn operating_point(&self, pitch_attitude_rad: f64) -> OperatingPoint {
        if self.is_symmetric() {
            OperatingPoint::straight_flight(self.air, self.speed_m_s, self.flight_path_angle_rad, pitch_attitude_rad)
        } else {
            self.centre_operating_point(pitch_attitude_rad, 0.0)
        }
    }

    /// Straight flight, no bank and no sideslip: the vehicle's plane of symmetry holds the flight
    /// path, and the 3-degree-of-freedom trim applies.
    pub fn is_symmetric(&self) -> bool {
        self.bank_angle_rad == 0.0 && self.sideslip_rad == 0.0
    }

    /// Load factor n = 1/cos μ of the coordinated turn (1 in straight flight) [-].
    pub fn load_factor(&self) -> f64 {
        1.0 / self.bank_angle_rad.cos()
    }

    /// Turn rate ω = g·tan μ / V, positive turning right (clockwise seen from above); 0 without a
    /// bank [rad/s].
    pub fn turn_rate_rad_s(&self) -> f64 {
        if self.bank_angle_rad == 0.0 { 0.0 } else { GRAVITY_M_S2 * self.bank_angle_rad.tan() / self.speed_m_s }
    }

    /// Turn radius V²/(g·|tan μ|) (None in straight flight) [m].
    pub fn turn_radius_m(&self) -> Option<f64> {
        (self.bank_angle_rad != 0.0)
            .then(|| self.speed_m_s * self.speed_m_s / (GRAVITY_M_S2 * self.bank_angle_rad.tan().abs()))
    }

    /// Angular velocity of the vehicle in the local horizontal frame, (0, 0, −ω): about the
    /// vertical, clockwise seen from above in a right turn [rad/s].
    pub fn angular_velocity_rad_s(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, -self.turn_rate_rad_s())
    }

    /// The banked frame: the local horizontal frame rolled by μ about the flight path (columns its
    /// axes); the apparent gravity of the coordinated turn is along its −z.
    pub fn banked_axes(&self) -> Matrix3<f64> {
        rotation(0, self.bank_angle_rad)
    }

    /// Body axes in the local horizontal frame at pitch attitude Θ and roll attitude φ_b (columns
    /// x, y, z; the type's rotation order).
    pub fn body_axes(&self, pitch_attitude_rad: f64, roll_attitude_rad: f64) -> Matrix3<f64> {
        body_axes(self.bank_angle_rad, self.sideslip_rad, pitch_attitude_rad, roll_attitude_rad)
    }

    /// The centre of gravity's velocity in body axes at attitude (Θ, φ_b) [m/s].
    fn body_velocity_m_s(&self, pitch_attitude_rad: f64, roll_attitude_rad: f64) -> Vector3<f64> {
        self.body_axes(pitch_attitude_rad, roll_attitude_rad).transpose() * self.velocity_m_s()
    }

    /// The operating point of the centre of gravity at attitude (Θ, φ_b): its velocity in body
    /// axes (what the wakes leave with).
    pub fn centre_operating_point(&self, pitch_attitude_rad: f64, roll_attitude_rad: f64) -> OperatingPoint {
        OperatingPoint {
            air: self.air,
            hub_velocity_m_s: self.body_velocity_m_s(pitch_attitude_rad, roll_attitude_rad),
            interference_inflow_m_s: 0.0,
        }
    }

    /// The operating point of each hub at attitude (Θ, φ_b): the centre of gravity's velocity plus
    /// ω × r_hub of the turn, in body axes (hub frames are parallel to the body's). Straight
    /// flight: [`FlightCondition::operating_point`] at every hub, exactly.
    pub fn hub_operating_points(
        &self,
        hubs: &[Hub],
        pitch_attitude_rad: f64,
        roll_attitude_rad: f64,
    ) -> Vec<OperatingPoint> {
        if self.is_symmetric() && roll_attitude_rad == 0.0 {
            return vec![self.operating_point(pitch_attitude_rad); hubs.len()];
        }
        let axes = self.body_axes(pitch_attitude_rad, roll_attitude_rad);
        let v = axes.transpose() * self.velocity_m_s();
        let omega = axes.transpose() * self.angular_velocity_rad_s();
        hubs.iter()
            .map(|h| OperatingPoint {
                air: self.air,
                hub_velocity_m_s: v + omega.cross(&h.position_m),
                interference_inflow_m_s: 0.0,
            })
            .collect()
    }
}

/// Newton settings. Defaults: tolerances 0.1 N / 0.1 N·m (ten times inside the acceptance bound of
/// 1 N / 1 N·m), 15 iterations, finite-difference steps of 0.02°, steps limited to 5°, collective
/// range 0–20° (thesis table 3.2), loose acceptance at 10× the tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrimOptions {
    /// Converged when |(F_x, F_z)| is below this [N].
    pub tolerance_force_n: f64,
    /// … and |M_y| below this [N·m].
    pub tolerance_moment_nm: f64,
    /// Newton updates allowed (secant updates in [`collective_for_thrust`]) [-].
    pub max_iterations: usize,
    /// Forward-difference step of every trim variable [rad].
    pub difference_step_rad: f64,
    /// Largest change of any trim variable in one Newton step [rad].
    pub max_step_rad: f64,
    /// Smallest and largest admissible collective [rad].
    pub collective_min_rad: f64,
    /// Largest admissible collective [rad].
    pub collective_max_rad: f64,
    /// After `max_iterations`, a residual within this factor of the tolerances is returned with
    /// `converged = false` and a warning; beyond it the trim is an error.
    pub loose_factor: f64,
}

impl Default for TrimOptions {
    fn default() -> Self {
        TrimOptions {
            tolerance_force_n: 0.1,
            tolerance_moment_nm: 0.1,
            max_iterations: 15,
            difference_step_rad: 0.02f64.to_radians(),
            max_step_rad: 5f64.to_radians(),
            collective_min_rad: 0.0,
            collective_max_rad: 20f64.to_radians(),
            loose_factor: 10.0,
        }
    }
}

/// A trim state: controls, attitude and what every rotor carries there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrimState {
    /// Θ, positive nose up [rad].
    pub pitch_attitude_rad: f64,
    /// θ₀ of each rotor over the built-in twist, in rotor order [rad].
    pub collective_rad: Vec<f64>,
    /// Hub loads of each rotor, in rotor order.
    pub rotor_loads: Vec<HubLoads>,
    /// Extra inflow each rotor receives from the wakes upstream of it, positive down through the
    /// disc, in rotor order [m/s].
    pub interference_inflow_m_s: Vec<f64>,
    /// [F_x N, F_z N, M_y N·m]: forces in the local horizontal frame (in a turn, the banked
    /// frame), the moment about the body y axis.
    pub residual: [f64; 3],
    /// Newton updates taken to reach this state.
    pub iterations: usize,
    /// Roll attitude φ_b of the body from the banked frame, positive right side down: the lateral
    /// trim attitude (0 in straight flight, which does not trim it) [rad].
    #[serde(default)]
    pub roll_attitude_rad: f64,
    /// Lateral differential collective x₄: θ₀,k −= x₄·y_k/max_j|y_j|, positive raising the
    /// right-hand rotors (0 in straight flight) [rad].
    #[serde(default)]
    pub lateral_collective_rad: f64,
    /// [F_y N, M_x N·m]: side force in the (banked) frame of `residual`, positive left, and the
    /// moment about the body x axis, positive lifting the left side. Trimmed in a turn or
    /// sideslip; in straight flight evaluated only (zero by the layout's mirror symmetry).
    #[serde(default)]
    pub lateral_residual: [f64; 2],
}

/// Non-fatal findings of a trim; the state is still returned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TrimWarning {
    /// Stopped at the iteration limit with the residual above tolerance but within the loose factor.
    ConvergedLoosely {
        /// [F_x N, F_z N, M_y N·m] at the state returned.
        residual: [f64; 3],
        /// [F_y N, M_x N·m] at the state returned (zero in straight flight).
        #[serde(default)]
        lateral_residual: [f64; 2],
    },
    /// A rotor's aerodynamic solution reported a limit of the model.
    Rotor {
        /// Rotor number, 1-based (SPEC §1).
        rotor: usize,
        /// The finding on that rotor.
        warning: AeroWarning,
    },
}

impl std::fmt::Display for TrimWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrimWarning::ConvergedLoosely { residual, lateral_residual } => {
                write!(
                    f,
                    "trim stopped at the iteration limit with residual [{:.3} N, {:.3} N, {:.3} N·m]",
                    residual[0], residual[1], residual[2]
                )?;
                if *lateral_residual != [0.0; 2] {
                    write!(f, ", lateral [{:.3} N, {:.3} N·m]", lateral_residual[0], lateral_residual[1])?;
                }
                Ok(())
            }
            TrimWarning::Rotor { rotor, warning } => write!(f, "rotor {rotor}: {warning}"),
        }
    }
}

/// A trim that ended inside the acceptance bounds: the state, whether it met the tolerances, and
/// the warnings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrimResult {
    /// The final trim state.
    pub state: TrimState,
    /// True when the residual met the tolerances.
    pub converged: bool,
    /// Loose convergence and every rotor's model warnings at the final state.
    pub warnings: Vec<TrimWarning>,
}

/// Why a trim failed; the variants of the iteration carry the last evaluated state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    /// A rotor solve, or the interference inflow of a rotor's thrust, failed.
    #[error("rotor model failed: {0}")]
    Aero(#[from] AeroError),
    /// The iteration limit was reached outside the tolerances (for a vehicle trim, outside their
    /// loose factor).
    #[error("{}", not_converged(last))]
    NotConverged {
        /// The state of the last iterate.
        last: Box<TrimState>,
    },
    /// A rotor's collective at the trimmed state lies outside the admissible range, or a Newton
    /// iterate went more than 5° beyond it.
    #[error(
        "rotor {rotor} needs collective {collective_deg:.2}°, outside the admissible {min_deg:.1}° to \
         {max_deg:.1}° (vehicle too heavy or flight condition out of reach)"
    )]
    CollectiveOutOfRange {
        /// Rotor number, 1-based (SPEC §1).
        rotor: usize,
        /// Collective the rotor needs [deg].
        collective_deg: f64,
        /// Lower end of the admissible range [deg].
        min_deg: f64,
        /// Upper end of the admissible range [deg].
        max_deg: f64,
        /// The last evaluated state.
        last: Box<TrimState>,
    },
    /// The finite-difference Jacobian (or the secant slope) cannot be inverted.
    #[error("trim Jacobian is singular at iteration {}", last.iterations)]
    SingularJacobian {
        /// The state where it was evaluated.
        last: Box<TrimState>,
    },
    /// The rotor loads and the wake interference between them did not reach their fixed point.
    #[error("wake interference did not settle in {passes} passes (last change {change_m_s:.3e} m/s)")]
    InterferenceNotConverged {
        /// Passes made [-].
        passes: usize,
        /// Largest change of a rotor's interference inflow in the last pass [m/s].
        change_m_s: f64,
    },
    /// A tolerance, step or loose factor is not finite and positive, no iteration is allowed, or
    /// the collective range is empty (then `value` is its width).
    #[error("trim option {what} = {value} is not usable")]
    Options {
        /// Option and unit.
        what: &'static str,
        /// Value given.
        value: f64,
    },
    /// The flight speed is negative or not finite, a flight-path angle, bank or sideslip is out of
    /// range (or a bank or sideslip is asked for in hover or in a climb), or a target thrust is not
    /// finite and positive.
    #[error("flight condition: {what} = {value} is not usable")]
    Flight {
        /// Quantity and unit.
        what: &'static str,
        /// Value given.
        value: f64,
    },
}

/// The message of [`TrimError::NotConverged`]: the residual, and the lateral one when trimmed.
fn not_converged(last: &TrimState) -> String {
    let r = &last.residual;
    let mut text = format!(
        "trim did not converge in {} iterations (residual [{:.2} N, {:.2} N, {:.2} N·m]",
        last.iterations, r[0], r[1], r[2]
    );
    if last.lateral_collective_rad != 0.0 || last.roll_attitude_rad != 0.0 {
        let l = &last.lateral_residual;
        text += &format!(", lateral [{:.2} N, {:.2} N·m]", l[0], l[1]);
    }
    text + ")"
}

/// Collective of each hub for trim vector `x` (SPEC §4 mapping) [rad].
pub fn collectives(vehicle: &Vehicle, x: &Vector3<f64>) -> Vec<f64> {
    let x_max = vehicle.max_hub_x_m();
    vehicle.hubs.iter().map(|h| x[1] - x[0] * h.position_m.x / x_max).collect()
}

/// Collective of each hub for the longitudinal trim vector `x` and the lateral differential
/// `lateral_rad` (x₄): θ₀,k = x₂ − x₁·x_k/max_j|x_j| − x₄·y_k/max_j|y_j| [rad].
pub fn lateral_collectives(vehicle: &Vehicle, x: &Vector3<f64>, lateral_rad: f64) -> Vec<f64> {
    let x_max = vehicle.max_hub_x_m();
    let y_max = vehicle.hubs.iter().map(|h| h.position_m.y.abs()).fold(0.0, f64::max);
    vehicle.hubs.iter().map(|h| x[1] - x[0] * h.position_m.x / x_max - lateral_rad * h.position_m.y / y_max).collect()
}

/// Identity of a rotor solve: collective, rotation, interference inflow and hub velocity, as bits.
type SolveKey = (u64, Rotation, u64, [u64; 3]);

/// Solved rotor states, by [`SolveKey`].
type SolveCache = Vec<(SolveKey, BladeLoads)>;

/// Loads of every hub, each at its own operating point `ops[k]` (they share the air): each
/// distinct (collective, rotation, extra inflow, hub velocity) state is solved once, in parallel,
/// and kept in `cache` for later passes.
fn solve_rotors<M: RotorModel>(
    model: &M,
    rotor: &Rotor,
    hubs: &[Hub],
    collective_rad: &[f64],
    extra_inflow_m_s: &[f64],
    ops: &[OperatingPoint],
    cache: &mut SolveCache,
) -> Result<Vec<BladeLoads>, AeroError> {
    let states: Vec<(SolveKey, OperatingPoint)> = hubs
        .iter()
        .zip(collective_rad.iter().zip(extra_inflow_m_s))
        .zip(ops)
        .map(|((h, (c, dv)), op)| {
            let v = op.hub_velocity_m_s;
            ((c.to_bits(), h.rotation, dv.to_bits(), [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]), *op)
        })
        .collect();
    let mut missing: Vec<(SolveKey, OperatingPoint)> = Vec::new();
    for (key, op) in &states {
        if !cache.iter().any(|(k, _)| k == key) && !missing.iter().any(|(k, _)| k == key) {
            missing.push((*key, *op));
        }
    }
    let solved: Vec<BladeLoads> = missing
        .par_iter()
        .map(|((c, rotation, dv, _), op)| {
            let r = rotor.with_rotation(*rotation).with_collective(f64::from_bits(*c));
            model.solve(&r, &op.with_interference_inflow(f64::from_bits(*dv)))
        })
        .collect::<Result<_, _>>()?;
    cache.extend(missing.into_iter().map(|(k, _)| k).zip(solved));
    // Every key was solved above or before: the lookup cannot miss.
    Ok(states.iter().map(|(key, _)| cache.iter().find(|(k, _)| k == key).map(|(_, l)| l.clone()).unwrap()).collect())
}

/// Largest number of fixed-point passes between rotor loads and wake interference (a row of rotors
/// needs one pass each; 40 covers any layout this code builds).
const INTERFERENCE_PASSES: usize = 40;

/// Change of every rotor's interference inflow below which the fixed point has settled [m/s].
const INTERFERENCE_TOLERANCE_M_S: f64 = 1e-9;

/// Loads of every hub (at its operating point `ops[k]`) with the wake interference between them at
/// its fixed point, the wakes leaving with `wake_op`'s velocity, and the extra inflow of each hub
/// [m/s].
fn solve_interacting<M: RotorModel>(
    model: &M,
    rotor: &Rotor,
    hubs: &[Hub],
    collective_rad: &[f64],
    ops: &[OperatingPoint],
    wake_op: &OperatingPoint,
    interference: &WakeInterference,
) -> Result<(Vec<BladeLoads>, Vec<f64>), TrimError> {
    let positions: Vec<Vector3<f64>> = hubs.iter().map(|h| h.position_m).collect();
    let mut cache = SolveCache::new();
    let mut extra = vec![0.0; hubs.len()];
    let mut change = 0.0;
    for _ in 0..INTERFERENCE_PASSES {
        let loads = solve_rotors(model, rotor, hubs, collective_rad, &extra, ops, &mut cache)?;
        let thrust: Vec<f64> = loads.iter().map(|l| l.hub.thrust_n).collect();
        let next = interference.extra_inflow_m_s(&positions, rotor.radius_m, wake_op, &thrust, &extra)?;
        change = next.iter().zip(&extra).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        if change <= INTERFERENCE_TOLERANCE_M_S {
            return Ok((loads, extra));
        }
        extra = next;
    }
    Err(TrimError::InterferenceNotConverged { passes: INTERFERENCE_PASSES, change_m_s: change })
}

/// Residual [F_x, F_z, M_y] of `vehicle` at attitude Θ with the given per-rotor hub loads.
pub fn residual(
    vehicle: &Vehicle,
    flight: &FlightCondition,
    pitch_attitude_rad: f64,
    rotor_loads: &[HubLoads],
) -> [f64; 3] {
    let (s, c) = pitch_attitude_rad.sin_cos();
    let (mut fx_b, mut fz_b, mut my) = (0.0, 0.0, 0.0);
    for (hub, l) in vehicle.hubs.iter().zip(rotor_loads) {
        let f = Vector3::new(-l.h_force_n, l.y_force_n, l.thrust_n);
        let p = hub.position_m;
        fx_b += f.x;
        fz_b += f.z;
        my += p.z * f.x - p.x * f.z + l.pitch_moment_nm;
    }
    let (fuselage_n, boom_n) = vehicle.drag.drag_n(flight.dynamic_pressure_pa());
    let (sg, cg) = flight.flight_path_angle_rad.sin_cos();
    let drag = fuselage_n + boom_n;
    let fx = fx_b * c - fz_b * s - drag * cg;
    let fz = fx_b * s + fz_b * c - vehicle.weight_n() - drag * sg;
    // Drag opposes the motion, along −(cos γ, sin γ); its points of action lie on the body z axis
    // (fuselage below the centre of gravity, booms in the rotor plane), so its lever about y is
    // that height times cos(Θ − γ).
    let lever = (pitch_attitude_rad - flight.flight_path_angle_rad).cos();
    my += (vehicle.drag.fuselage_cp_below_cg_m * fuselage_n - vehicle.rotor_plane_height_m * boom_n) * lever;
    [fx, fz, my]
}

/// Residual of `vehicle` in any steady flight at attitude (Θ, φ_b) with the given per-rotor hub
/// loads: ([F_x, F_z, M_y], [F_y, M_x]), forces in the banked frame (the local horizontal frame
/// in straight flight), moments about the centre of gravity in body axes.
///
/// Forces: the rotors' (−H, Y, T) in body axes, fuselage and boom drag q·f along −v̂ (the
/// flight velocity in body axes: with sideslip it has a side component; the head-on flat-plate
/// areas are kept), weight, and the centripetal m·(ω × V) of the turn taken to the left-hand side,
/// so that weight and turn add to the apparent gravity W/cos μ along the banked −z. Moments:
/// r_hub × f plus the hubs' roll and pitch moments, and the drag acting on the body z axis
/// (fuselage `fuselage_cp_below_cg_m` below the centre of gravity, booms in the rotor plane). In
/// straight flight the first part is [`residual`] (to rounding).
pub fn manoeuvre_residual(
    vehicle: &Vehicle,
    flight: &FlightCondition,
    pitch_attitude_rad: f64,
    roll_attitude_rad: f64,
    rotor_loads: &[HubLoads],
) -> ([f64; 3], [f64; 2]) {
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    for (hub, l) in vehicle.hubs.iter().zip(rotor_loads) {
        let f = Vector3::new(-l.h_force_n, l.y_force_n, l.thrust_n);
        force += f;
        moment += hub.position_m.cross(&f) + Vector3::new(l.roll_moment_nm, l.pitch_moment_nm, 0.0);
    }
    let axes = flight.body_axes(pitch_attitude_rad, roll_attitude_rad);
    let v = axes.transpose() * flight.velocity_m_s();
    if v.norm() > 0.0 {
        let along = -v / v.norm();
        let (fuselage_n, boom_n) = vehicle.drag.drag_n(flight.dynamic_pressure_pa());
        force += along * (fuselage_n + boom_n);
        let below = Vector3::new(0.0, 0.0, -vehicle.drag.fuselage_cp_below_cg_m);
        let plane = Vector3::new(0.0, 0.0, vehicle.rotor_plane_height_m);
        moment += below.cross(&(along * fuselage_n)) + plane.cross(&(along * boom_n));
    }
    let mass = vehicle.mass_kg;
    let centripetal = flight.angular_velocity_rad_s().cross(&flight.velocity_m_s()) * mass;
    let local = axes * force - Vector3::new(0.0, 0.0, vehicle.weight_n()) - centripetal;
    let f = flight.banked_axes().transpose() * local;
    ([f.x, f.z, moment.y], [f.y, moment.x])
}

fn validate(opts: &TrimOptions, flight: &FlightCondition) -> Result<(), TrimError> {
    let positive = [
        ("tolerance_force_n", opts.tolerance_force_n),
        ("tolerance_moment_nm", opts.tolerance_moment_nm),
        ("difference_step_rad", opts.difference_step_rad),
        ("max_step_rad", opts.max_step_rad),
        ("loose_factor", opts.loose_factor),
    ];
    for (what, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(TrimError::Options { what, value });
        }
    }
    if opts.max_iterations == 0 {
        return Err(TrimError::Options { what: "max_iterations", value: 0.0 });
    }
    if !(opts.collective_min_rad.is_finite()
        && opts.collective_max_rad.is_finite()
        && opts.collective_min_rad < opts.collective_max_rad)
    {
        return Err(TrimError::Options {
            what: "collective range [rad]",
            value: opts.collective_max_rad - opts.collective_min_rad,
        });
    }
    if !(flight.speed_m_s.is_finite() && flight.speed_m_s >= 0.0) {
        return Err(TrimError::Flight { what: "speed [m/s]", value: flight.speed_m_s });
    }
    let gamma = flight.flight_path_angle_rad;
    if !(gamma.is_finite() && gamma.abs() <= std::f64::consts::FRAC_PI_2) {
        return Err(TrimError::Flight { what: "flight-path angle [rad]", value: flight.flight_path_angle_rad });
    }
    for (what, value, max) in [
        ("bank angle [rad]", flight.bank_angle_rad, MAX_BANK_ANGLE_DEG.to_radians()),
        ("sideslip [rad]", flight.sideslip_rad, MAX_SIDESLIP_DEG.to_radians()),
    ] {
        let out = if what.starts_with("bank") { value.abs() >= max } else { value.abs() > max };
        if !value.is_finite() || out {
            return Err(TrimError::Flight { what, value });
        }
    }
    if !flight.is_symmetric() {
        // A turn needs speed (ω = g·tan μ / V), a sideslip a flight path; both are level here.
        if flight.speed_m_s == 0.0 {
            return Err(TrimError::Flight { what: "speed of a turn or sideslip [m/s]", value: 0.0 });
        }
        if gamma != 0.0 {
            return Err(TrimError::Flight { what: "flight-path angle of a turn or sideslip [rad]", value: gamma });
        }
    }
    Ok(())
}

/// Trim `vehicle` with copies of `rotor` at its hubs in steady flight `flight`, the rotors
/// interacting through `interference`, from a cold start (x = 0: zero collective, level attitude):
/// 3 degrees of freedom in straight flight, 5 in a turn or sideslip (the module's doc).
///
/// Errors carry the last state: no convergence, a collective outside the admissible range, a
/// singular Jacobian, a failed rotor solve.
pub fn trim_vehicle<M: RotorModel>(
    model: &M,
    vehicle: &Vehicle,
    rotor: &Rotor,
    flight: &FlightCondition,
    interference: &WakeInterference,
    opts: &TrimOptions,
) -> Result<TrimResult, TrimError> {
    validate(opts, flight)?;
    if flight.is_symmetric() {
        trim_symmetric(model, vehicle, rotor, flight, interference, opts)
    } else {
        trim_lateral(model, vehicle, rotor, flight, interference, opts)
    }
}

/// The 3-degree-of-freedom trim of straight flight: x = [x₁, x₂, x₃].
fn trim_symmetric<M: RotorModel>(
    model: &M,
    vehicle: &Vehicle,
    rotor: &Rotor,
    flight: &FlightCondition,
    interference: &WakeInterference,
    opts: &TrimOptions,
) -> Result<TrimResult, TrimError> {
    let evaluate = |x: &Vector3<f64>| -> Result<(TrimState, Vec<BladeLoads>), TrimError> {
        let collective_rad = collectives(vehicle, x);
        let op = flight.operating_point(-x[2]);
        let ops = vec![op; vehicle.hubs.len()];
        let (loads, interference_inflow_m_s) =
            solve_interacting(model, rotor, &vehicle.hubs, &collective_rad, &ops, &op, interference)?;
        let rotor_loads: Vec<HubLoads> = loads.iter().map(|l| l.hub).collect();
        let residual = residual(vehicle, flight, -x[2], &rotor_loads);
        let (_, lateral_residual) = manoeuvre_residual(vehicle, flight, -x[2], 0.0, &rotor_loads);
        let state = TrimState {
            pitch_attitude_rad: -x[2],
            collective_rad,
            rotor_loads,
            interference_inflow_m_s,
            residual,
            iterations: 0,
            roll_attitude_rad: 0.0,
            lateral_collective_rad: 0.0,
            lateral_residual,
        };
        Ok((state, loads))
    };
    let met = |s: &TrimState, factor: f64| {
        let y = &s.residual;
        y[0].hypot(y[1]) < factor * opts.tolerance_force_n && y[2].abs() < factor * opts.tolerance_moment_nm
    };
    let solve: LinearSolve<3> = |j, b| j.lu().solve(&b);
    newton(vehicle, opts, solve, evaluate, |s| Vector3::from(s.residual), |x| collectives(vehicle, x), met)
}

/// The 5-degree-of-freedom trim of a turn or sideslip: x = [x₁, x₂, x₃, x₄, x₅], residual
/// [F_x, F_z, M_y, F_y, M_x] ([`manoeuvre_residual`]). It also trims straight flight (then x₄ and
/// x₅ settle at zero), which the unit tests use to check it against [`trim_symmetric`].
fn trim_lateral<M: RotorModel>(
    model: &M,
    vehicle: &Vehicle,
    rotor: &Rotor,
    flight: &FlightCondition,
    interference: &WakeInterference,
    opts: &TrimOptions,
) -> Result<TrimResult, TrimError> {
    let longitudinal = |x: &SVector<f64, 5>| Vector3::new(x[0], x[1], x[2]);
    let evaluate = |x: &SVector<f64, 5>| -> Result<(TrimState, Vec<BladeLoads>), TrimError> {
        let collective_rad = lateral_collectives(vehicle, &longitudinal(x), x[3]);
        let (pitch, roll) = (-x[2], x[4]);
        let ops = flight.hub_operating_points(&vehicle.hubs, pitch, roll);
        let wake_op = flight.centre_operating_point(pitch, roll);
        let (loads, interference_inflow_m_s) =
            solve_interacting(model, rotor, &vehicle.hubs, &collective_rad, &ops, &wake_op, interference)?;
        let rotor_loads: Vec<HubLoads> = loads.iter().map(|l| l.hub).collect();
        let (residual, lateral_residual) = manoeuvre_residual(vehicle, flight, pitch, roll, &rotor_loads);
        let state = TrimState {
            pitch_attitude_rad: pitch,
            collective_rad,
            rotor_loads,
            interference_inflow_m_s,
            residual,
            iterations: 0,
            roll_attitude_rad: roll,
            lateral_collective_rad: x[3],
            lateral_residual,
        };
        Ok((state, loads))
    };
    let met = |s: &TrimState, factor: f64| {
        let (y, l) = (&s.residual, &s.lateral_residual);
        let force = Vector3::new(y[0], l[0], y[1]).norm();
        force < factor * opts.tolerance_force_n && y[2].abs().max(l[1].abs()) < factor * opts.tolerance_moment_nm
    };
    let components = |s: &TrimState| {
        let (y, l) = (&s.residual, &s.lateral_residual);
        SVector::<f64, 5>::from([y[0], y[1], y[2], l[0], l[1]])
    };
    let solve: LinearSolve<5> = |j, b| j.lu().solve(&b);
    newton(vehicle, opts, solve, evaluate, components, |x| lateral_collectives(vehicle, &longitudinal(x), x[3]), met)
}

/// The Newton step of a Jacobian and a right-hand side (LU; None when singular).
type LinearSolve<const N: usize> = fn(SMatrix<f64, N, N>, SVector<f64, N>) -> Option<SVector<f64, N>>;

/// Newton–Raphson on `N` trim variables from x = 0: `evaluate` gives the state at x,
/// `components` its residual vector, `proposed` the collectives of an iterate (checked against the
/// admissible range before it is evaluated), `met` whether a state is within the tolerances times
/// a factor.
fn newton<const N: usize>(
    vehicle: &Vehicle,
    opts: &TrimOptions,
    solve: LinearSolve<N>,
    evaluate: impl Fn(&SVector<f64, N>) -> Result<(TrimState, Vec<BladeLoads>), TrimError>,
    components: impl Fn(&TrimState) -> SVector<f64, N>,
    proposed: impl Fn(&SVector<f64, N>) -> Vec<f64>,
    met: impl Fn(&TrimState, f64) -> bool,
) -> Result<TrimResult, TrimError> {
    let mut x = SVector::<f64, N>::zeros();
    let (mut state, mut loads) = evaluate(&x)?;
    let mut iterations = 0;
    let converged = loop {
        state.iterations = iterations;
        if met(&state, 1.0) {
            break true;
        }
        if iterations == opts.max_iterations {
            if met(&state, opts.loose_factor) {
                break false;
            }
            return Err(TrimError::NotConverged { last: Box::new(state) });
        }
        let y = components(&state);
        let mut jacobian = SMatrix::<f64, N, N>::zeros();
        for k in 0..N {
            let mut xp = x;
            xp[k] += opts.difference_step_rad;
            let (sp, _) = evaluate(&xp)?;
            let column = (components(&sp) - y) / opts.difference_step_rad;
            jacobian.set_column(k, &column);
        }
        let Some(step) = solve(jacobian, -y) else {
            return Err(TrimError::SingularJacobian { last: Box::new(state) });
        };
        let largest = step.amax();
        let step = if largest > opts.max_step_rad { step * (opts.max_step_rad / largest) } else { step };
        x += step;
        iterations += 1;
        // An iterate far outside the admissible range means the trim is out of reach; stop before
        // the rotor model is asked for an absurd pitch, keeping the last evaluated state.
        if let Some((k, c)) = proposed(&x).iter().enumerate().find(|(_, c)| {
            **c < opts.collective_min_rad - OUT_OF_REACH_RAD || **c > opts.collective_max_rad + OUT_OF_REACH_RAD
        }) {
            return Err(out_of_range(vehicle.hubs[k].number, *c, opts, state));
        }
        (state, loads) = evaluate(&x)?;
    };
    if let Some((k, c)) = state
        .collective_rad
        .iter()
        .enumerate()
        .find(|(_, c)| **c < opts.collective_min_rad || **c > opts.collective_max_rad)
    {
        return Err(out_of_range(vehicle.hubs[k].number, *c, opts, state.clone()));
    }
    let mut warnings = Vec::new();
    if !converged {
        warnings.push(TrimWarning::ConvergedLoosely {
            residual: state.residual,
            lateral_residual: if N > 3 { state.lateral_residual } else { [0.0; 2] },
        });
    }
    warnings.extend(rotor_warnings(&vehicle.hubs, &loads));
    Ok(TrimResult { state, converged, warnings })
}

/// How far beyond the admissible collective range a Newton iterate may go before the trim is
/// declared out of reach (5°) [rad].
const OUT_OF_REACH_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;

fn out_of_range(rotor: usize, collective_rad: f64, opts: &TrimOptions, last: TrimState) -> TrimError {
    TrimError::CollectiveOutOfRange {
        rotor,
        collective_deg: collective_rad.to_degrees(),
        min_deg: opts.collective_min_rad.to_degrees(),
        max_deg: opts.collective_max_rad.to_degrees(),
        last: Box::new(last),
    }
}

fn rotor_warnings(hubs: &[Hub], loads: &[BladeLoads]) -> Vec<TrimWarning> {
    hubs.iter()
        .zip(loads)
        .flat_map(|(h, l)| l.warnings.iter().map(|w| TrimWarning::Rotor { rotor: h.number, warning: w.clone() }))
        .collect()
}

/// Full blade loads of every rotor of `vehicle` at a trim state (what the acoustic solver takes),
/// each at its hub's operating point with the interference inflow of the state, in rotor order.
pub fn rotor_loads<M: RotorModel>(
    model: &M,
    vehicle: &Vehicle,
    rotor: &Rotor,
    flight: &FlightCondition,
    state: &TrimState,
) -> Result<Vec<BladeLoads>, AeroError> {
    let ops = flight.hub_operating_points(&vehicle.hubs, state.pitch_attitude_rad, state.roll_attitude_rad);
    let mut cache = SolveCache::new();
    solve_rotors(model, rotor, &vehicle.hubs, &state.collective_rad, &state.interference_inflow_m_s, &ops, &mut cache)
}

/// Fixed-pitch rotors at `hubs` (positions relative to the layout origin), all at `op`: their loads
/// without trimming (`iterations` 0). The residual is the net rotor force and moment on the
/// layout, [F_x N, F_z N, M_y N·m] about its origin (what a load cell under the rig balances).
pub fn fixed_pitch<M: RotorModel>(
    model: &M,
    rotor: &Rotor,
    hubs: &[Hub],
    op: &OperatingPoint,
) -> Result<(TrimResult, Vec<BladeLoads>), TrimError> {
    let collective_rad = vec![rotor.collective_rad; hubs.len()];
    let interference_inflow_m_s = vec![op.interference_inflow_m_s; hubs.len()];
    let ops = vec![*op; hubs.len()];
    let loads =
        solve_rotors(model, rotor, hubs, &collective_rad, &interference_inflow_m_s, &ops, &mut SolveCache::new())?;
    let (mut fx, mut fz, mut my) = (0.0, 0.0, 0.0);
    for (hub, l) in hubs.iter().zip(&loads) {
        let p = hub.position_m;
        fx -= l.hub.h_force_n;
        fz += l.hub.thrust_n;
        my += p.z * -l.hub.h_force_n - p.x * l.hub.thrust_n + l.hub.pitch_moment_nm;
    }
    let state = TrimState {
        pitch_attitude_rad: 0.0,
        collective_rad,
        rotor_loads: loads.iter().map(|l| l.hub).collect(),
        interference_inflow_m_s,
        residual: [fx, fz, my],
        iterations: 0,
        roll_attitude_rad: 0.0,
        lateral_collective_rad: 0.0,
        lateral_residual: [0.0; 2],
    };
    let warnings = rotor_warnings(hubs, &loads);
    Ok((TrimResult { state, converged: true, warnings }, loads))
}

/// Collective [rad] at which `rotor` at `op` produces `thrust_n`, by the secant method from the
/// rotor's own collective, within `opts` tolerance on force and collective range.
pub fn collective_for_thrust<M: RotorModel>(
    model: &M,
    rotor: &Rotor,
    op: &OperatingPoint,
    thrust_n: f64,
    opts: &TrimOptions,
) -> Result<(f64, BladeLoads), TrimError> {
    if !(thrust_n.is_finite() && thrust_n > 0.0) {
        return Err(TrimError::Flight { what: "target thrust [N]", value: thrust_n });
    }
    let state = |c: f64, l: &BladeLoads, it: usize| TrimState {
        pitch_attitude_rad: 0.0,
        collective_rad: vec![c],
        rotor_loads: vec![l.hub],
        interference_inflow_m_s: vec![op.interference_inflow_m_s],
        residual: [0.0, l.hub.thrust_n - thrust_n, 0.0],
        iterations: it,
        roll_attitude_rad: 0.0,
        lateral_collective_rad: 0.0,
        lateral_residual: [0.0; 2],
    };
    let mut c0 = rotor.collective_rad;
    let mut l0 = model.solve(&rotor.with_collective(c0), op)?;
    let mut c1 = c0 + opts.difference_step_rad;
    let mut l1 = model.solve(&rotor.with_collective(c1), op)?;
    for it in 1..=opts.max_iterations {
        let (f0, f1) = (l0.hub.thrust_n - thrust_n, l1.hub.thrust_n - thrust_n);
        if f1.abs() < opts.tolerance_force_n {
            if c1 < opts.collective_min_rad || c1 > opts.collective_max_rad {
                return Err(out_of_range(1, c1, opts, state(c1, &l1, it)));
            }
            return Ok((c1, l1));
        }
        if f1 == f0 {
            return Err(TrimError::SingularJacobian { last: Box::new(state(c1, &l1, it)) });
        }
        let step = (-f1 * (c1 - c0) / (f1 - f0)).clamp(-opts.max_step_rad, opts.max_step_rad);
        let next = c1 + step;
        if next < opts.collective_min_rad - OUT_OF_REACH_RAD || next > opts.collective_max_rad + OUT_OF_REACH_RAD {
            return Err(out_of_range(1, next, opts, state(c1, &l1, it)));
        }
        (c0, l0) = (c1, l1);
        c1 = next;
        l1 = model.solve(&rotor.with_collective(c1), op)?;
    }
    Err(TrimError::NotConverged { last: Box::new(state(c1, &l1, opts.max_iterations)) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::DragModel;

    fn quad() -> Vehicle {
        Vehicle::regular(4, 3.3, 0.5, 300.0, DragModel::new(1.0, 0.8, 0.4).unwrap()).unwrap()
    }

    fn flight() -> FlightCondition {
        FlightCondition::level(crate::atmosphere::isa(150.0, 8.0).unwrap(), 28.33)
    }

    /// SPEC §4 mapping: front hubs get x₂ − x₁, rear hubs x₂ + x₁ (quad hubs all at |x| = max).
    #[test]
    fn mapping_lowers_front_collective() {
        let c = collectives(&quad(), &Vector3::new(0.1, 0.2, 0.0));
        let expected = [0.1, 0.3, 0.3, 0.1];
        for (got, want) in c.iter().zip(expected) {
            assert!((got - want).abs() < 1e-12, "{c:?}");
        }
    }

    /// With unloaded rotors the residual is drag and weight alone: F_x = −q·(f_fus + f_boom),
    /// F_z = −m·g, M_y = q·(d·f_fus − h·f_boom)·cos Θ (hand algebra, 1e-9).
    #[test]
    fn residual_of_airframe_alone() {
        let (v, f) = (quad(), flight());
        let theta: f64 = -0.2;
        let y = residual(&v, &f, theta, &[HubLoads::default(); 4]);
        let q = f.dynamic_pressure_pa();
        assert!((y[0] + q * 1.4).abs() < 1e-9);
        assert!((y[1] + 300.0 * crate::geometry::vehicle::GRAVITY_M_S2).abs() < 1e-9);
        assert!((y[2] - q * (0.8 * 1.0 - 0.5 * 0.4) * theta.cos()).abs() < 1e-9);
    }

    /// Climbing at γ with unloaded rotors: drag along −(cos γ, sin γ), F_x = −q·f·cos γ,
    /// F_z = −m·g − q·f·sin γ, and the drag's lever about y scales with cos(Θ − γ) (hand algebra,
    /// 1e-9); γ = 0 is the level residual.
    #[test]
    fn residual_of_airframe_in_a_climb() {
        let v = quad();
        let gamma: f64 = 0.1;
        let f = FlightCondition { flight_path_angle_rad: gamma, ..flight() };
        let theta: f64 = -0.2;
        let y = residual(&v, &f, theta, &[HubLoads::default(); 4]);
        let q = f.dynamic_pressure_pa();
        assert!((y[0] + q * 1.4 * gamma.cos()).abs() < 1e-9);
        assert!((y[1] + 300.0 * crate::geometry::vehicle::GRAVITY_M_S2 + q * 1.4 * gamma.sin()).abs() < 1e-9);
        assert!((y[2] - q * (0.8 * 1.0 - 0.5 * 0.4) * (theta - gamma).cos()).abs() < 1e-9);
        let level = residual(&v, &flight(), theta, &[HubLoads::default(); 4]);
        let flat = residual(&v, &FlightCondition { flight_path_angle_rad: 0.0, ..f }, theta, &[HubLoads::default(); 4]);
        assert_eq!(level, flat);
        assert_eq!(f.climb_rate_m_s(), 28.33 * gamma.sin());
    }

    /// Beyond vertical is refused with the value named.
    #[test]
    fn flight_path_angle_is_checked() {
        let f = FlightCondition { flight_path_angle_rad: 1.6, ..flight() };
        let e = validate(&TrimOptions::default(), &f).unwrap_err();
        assert!(matches!(e, TrimError::Flight { what: "flight-path angle [rad]", .. }), "{e}");
    }

    /// Equal thrusts T along the tilted rotor axis: F_x = −4T·sin Θ − drag, F_z = 4T·cos Θ − W, and
    /// no moment from the thrusts (symmetric hubs); a front-only increase pitches the nose up
    /// (M_y < 0, right-handed about +y).
    #[test]
    fn residual_of_thrust_and_its_moment() {
        let (v, f) = (quad(), flight());
        let theta: f64 = -0.15;
        let t = HubLoads { thrust_n: 800.0, ..HubLoads::default() };
        let y = residual(&v, &f, theta, &[t; 4]);
        let q = f.dynamic_pressure_pa();
        assert!((y[0] - (-3200.0 * theta.sin() - q * 1.4)).abs() < 1e-9);
        assert!((y[1] - (3200.0 * theta.cos() - v.weight_n())).abs() < 1e-9);
        let y0 = residual(&v, &f, theta, &[HubLoads::default(); 4]);
        assert!((y[2] - y0[2]).abs() < 1e-9);
        let front = HubLoads { thrust_n: 900.0, ..HubLoads::default() };
        let y1 = residual(&v, &f, theta, &[front, t, t, front]);
        assert!(y1[2] < y[2]);
    }

    fn loads() -> Vec<HubLoads> {
        (0..4)
            .map(|k| {
                let k = k as f64;
                HubLoads {
                    thrust_n: 700.0 + 30.0 * k,
                    h_force_n: 20.0 - 3.0 * k,
                    y_force_n: 4.0 * k - 5.0,
                    torque_nm: 60.0,
                    power_w: 6000.0,
                    roll_moment_nm: 7.0 - 2.5 * k,
                    pitch_moment_nm: 3.0 * k - 4.0,
                }
            })
            .collect()
    }

    /// Straight flight through the general residual: its [F_x, F_z, M_y] is [`residual`]'s to
    /// 1e-9, climbing or level, and its lateral part is F_y = ΣY, M_x = Σ(y·T − z·Y + L) (body and
    /// local y coincide at zero bank and sideslip; hand algebra, 1e-9).
    #[test]
    fn the_general_residual_reduces_to_the_straight_one() {
        let v = quad();
        let l = loads();
        for gamma in [0.0, 0.1] {
            let f = FlightCondition { flight_path_angle_rad: gamma, ..flight() };
            let theta = -0.15;
            let (y, lateral) = manoeuvre_residual(&v, &f, theta, 0.0, &l);
            let straight = residual(&v, &f, theta, &l);
            for (a, b) in y.iter().zip(straight) {
                assert!((a - b).abs() < 1e-9, "{y:?} vs {straight:?}");
            }
            let fy: f64 = l.iter().map(|l| l.y_force_n).sum();
            let mx: f64 = v
                .hubs
                .iter()
                .zip(&l)
                .map(|(h, l)| h.position_m.y * l.thrust_n - h.position_m.z * l.y_force_n + l.roll_moment_nm)
                .sum();
            assert!((lateral[0] - fy).abs() < 1e-9 && (lateral[1] - mx).abs() < 1e-9, "{lateral:?}");
        }
    }

    /// A level turn with unloaded rotors at Θ = 0: weight and the centripetal m·ω·V add to the
    /// apparent gravity W/cos μ along the banked −z, with no banked side force; the drag is along
    /// −x (hand algebra, 1e-9).
    #[test]
    fn a_turn_has_the_apparent_gravity_along_the_banked_vertical() {
        let v = quad();
        let mu: f64 = 0.5;
        let f = FlightCondition { bank_angle_rad: mu, ..flight() };
        let (y, lateral) = manoeuvre_residual(&v, &f, 0.0, 0.0, &[HubLoads::default(); 4]);
        assert!((y[0] + f.dynamic_pressure_pa() * 1.4).abs() < 1e-9, "{y:?}");
        assert!((y[1] + v.weight_n() / mu.cos()).abs() < 1e-9, "{y:?}");
        assert!(lateral[0].abs() < 1e-9, "{lateral:?}");
        assert!((f.load_factor() - 1.0 / mu.cos()).abs() < 1e-15);
        let omega = GRAVITY_M_S2 * mu.tan() / 28.33;
        assert!((f.turn_rate_rad_s() - omega).abs() < 1e-15);
        assert!((f.turn_radius_m().unwrap() - 28.33 / omega).abs() < 1e-9);
    }

    /// Hub velocities in a level right turn at Θ = φ_b = 0: the body rate is R_x(μ)ᵀ·(0, 0, −ω) =
    /// (0, −ω sin μ, −ω cos μ), so a hub at (x, y, z) moves at (V + ω(y cos μ − z sin μ),
    /// −ω x cos μ, ω x sin μ) (hand algebra, 1e-12): the left (outer) hubs faster, the front hubs
    /// rising through their discs. Straight flight gives the straight operating point at every hub.
    #[test]
    fn hub_velocities_of_a_turn() {
        let v = quad();
        let mu: f64 = 0.4;
        let f = FlightCondition { bank_angle_rad: mu, ..flight() };
        let w = f.turn_rate_rad_s();
        let (s, c) = mu.sin_cos();
        for (h, op) in v.hubs.iter().zip(f.hub_operating_points(&v.hubs, 0.0, 0.0)) {
            let p = h.position_m;
            let want = Vector3::new(28.33 + w * (p.y * c - p.z * s), -w * p.x * c, w * p.x * s);
            assert!((op.hub_velocity_m_s - want).norm() < 1e-12, "hub {}: {:?}", h.number, op.hub_velocity_m_s);
        }
        let straight = flight().hub_operating_points(&v.hubs, -0.1, 0.0);
        assert!(straight.iter().all(|op| *op == flight().operating_point(-0.1)));
    }

    /// A bank of 60° and a turn or sideslip in hover or in a climb are refused with the quantity
    /// named.
    #[test]
    fn turns_are_checked() {
        let check = |f: FlightCondition, what: &str| {
            let e = validate(&TrimOptions::default(), &f).unwrap_err();
            assert!(matches!(e, TrimError::Flight { what: w, .. } if w == what), "{e}");
        };
        check(FlightCondition { bank_angle_rad: -(60f64.to_radians()), ..flight() }, "bank angle [rad]");
        check(FlightCondition { sideslip_rad: 0.6, ..flight() }, "sideslip [rad]");
        check(FlightCondition { bank_angle_rad: 0.2, speed_m_s: 0.0, ..flight() }, "speed of a turn or sideslip [m/s]");
        check(
            FlightCondition { sideslip_rad: 0.1, flight_path_angle_rad: 0.1, ..flight() },
            "flight-path angle of a turn or sideslip [rad]",
        );
    }

    /// The 5-degree-of-freedom trim of straight level flight lands on the 3-degree-of-freedom one:
    /// collectives and attitude within 0.01° (both stop once |F| < 0.1 N and |M| < 0.1 N·m, worth
    /// about 0.002° of attitude), the lateral variables within 0.01° of zero.
    #[test]
    fn the_five_degree_trim_reduces_to_the_straight_one() {
        let c = crate::case::shipped::case("quad_forward").unwrap().unwrap();
        let crate::case::vehicle::CaseKind::Vehicle { vehicle, flight, interference, trim } = &c.kind else {
            unreachable!()
        };
        let model = crate::aero::Bemt { options: c.model };
        let three = trim_symmetric(&model, vehicle, &c.rotor, flight, interference, trim).unwrap().state;
        let five = trim_lateral(&model, vehicle, &c.rotor, flight, interference, trim).unwrap().state;
        let deg = |a: f64, b: f64| (a - b).abs().to_degrees();
        for (a, b) in three.collective_rad.iter().zip(&five.collective_rad) {
            assert!(deg(*a, *b) < 0.01, "{:?} vs {:?}", three.collective_rad, five.collective_rad);
        }
        assert!(deg(three.pitch_attitude_rad, five.pitch_attitude_rad) < 0.01);
        assert!(deg(five.roll_attitude_rad, 0.0) < 0.01 && deg(five.lateral_collective_rad, 0.0) < 0.01);
    }
}
