//! The time-marching state of the full simulation: set-up, the step (convection, shedding,
//! conversion, circulation solve, loads, wake velocities) and the run to periodicity. One concept
//! per child module: `wake` (sheet, roll-up and filament segments), `hybrid` (filaments becoming
//! particles), `line` (lifting lines and loads), `lattice` (the bound rings' influence),
//! `averaging` (phase-locked loads for FW-H) and `model` (the `RotorModel` adapter).

use super::kernel::{CoreProfile, SegmentGeometry, segment_velocity};
use super::particles::{self, Merging, Particle};
use super::tree::Tree;
use super::{
    Convection, RotorResult, SimulationEnd, SimulationOutcome, VortexError, VortexOptions, VortexWarning, WakeModel,
};
use crate::aero::polar::{SectionPolar, kinematic_viscosity_m2_s};
use crate::aero::{AeroError, AeroWarning, BladeLoads, HubLoads, OperatingPoint, RotorModel};
use crate::atmosphere::Air;
use crate::geometry::{Hub, Rotor};
use crate::interp::PeriodicKnots;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use std::collections::VecDeque;
use std::f64::consts::{PI, TAU};

mod averaging;
mod hybrid;
mod lattice;
mod line;
mod model;
mod wake;

pub use model::VortexModel;
pub use wake::{SegmentKind, WakeSegment};

use hybrid::{Conversion, WakeParticle};
use line::{LineGeometry, RotorRecord, line_geometry};
use wake::{Row, Sheet, rollup_weights, rows_mut};

/// A wake velocity beyond this many tip speeds (plus the free stream) is a diverged run.
pub(crate) const RUNAWAY_SPEED: f64 = 100.0;

/// Velocities at the wake nodes then the particles, and the velocity gradients at the particles.
type Sweep = (Vec<Vector3<f64>>, Vec<Matrix3<f64>>);

/// One rotor of the simulated vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorSetup {
    /// The rotor with its rotation sense and collective.
    pub rotor: Rotor,
    /// Hub centre in the body frame [m].
    pub hub_m: Vector3<f64>,
    /// Phase ΔΨ (SPEC §1): blade 1 starts at azimuth χ·ΔΨ [rad].
    pub phase_rad: f64,
}

/// The full simulation: set-up, wake state and monitors. `run` continues from the current state.
#[derive(Debug, Clone)]
pub struct Simulation {
    setups: Vec<RotorSetup>,
    lines: Vec<LineGeometry>,
    /// `[rotor · blades + blade]`.
    sheets: Vec<Sheet>,
    air: Air,
    /// Velocity of the undisturbed air relative to the vehicle, body frame [m/s].
    free_stream_m_s: Vector3<f64>,
    options: VortexOptions,
    omega_rad_s: f64,
    dt_s: f64,
    nu_m2_s: f64,
    steps: usize,
    /// Current bound circulation, `[rotor · blades + blade][section]`.
    gamma: Vec<Vec<f64>>,
    /// The last `load_revolutions` revolutions' records, per step per rotor.
    records: VecDeque<Vec<RotorRecord>>,
    time_s: Vec<f64>,
    thrust_history_n: Vec<Vec<f64>>,
    revolution_thrust_n: Vec<Vec<f64>>,
    /// Revolution means taken with a full-length wake since the last change of controls.
    monitor: Vec<Vec<f64>>,
    /// First step at which every wake had its full length since the last change of controls.
    wake_full_since: Option<usize>,
    /// Step before which no revolution is monitored: after a change of controls the wake still
    /// carries the old controls' vortices, so the monitor waits until half the longest wake is new.
    monitor_from_step: usize,
    circulation_failures: usize,
    worst_circulation_change: f64,
    /// The far wake's vortex particles (`WakeModel::Particles`).
    particles: Vec<WakeParticle>,
    particle_merges: usize,
}

impl Simulation {
    /// An impulsively started vehicle: every rotor at rest relative to the air flowing past at
    /// `free_stream_m_s` (body frame) at t = 0, then turning. All rotors must share one shaft speed.
    pub fn new(
        setups: Vec<RotorSetup>,
        air: Air,
        free_stream_m_s: Vector3<f64>,
        options: VortexOptions,
    ) -> Result<Simulation, VortexError> {
        let first = setups.first().ok_or_else(|| VortexError::Setup("no rotor".into()))?;
        let blades = first.rotor.blade_count;
        options.validate(blades)?;
        let omega = first.rotor.omega_rad_s;
        for (k, s) in setups.iter().enumerate() {
            if s.rotor.blade_count != blades || (s.rotor.omega_rad_s - omega).abs() > 1e-9 * omega {
                return Err(VortexError::Setup(format!(
                    "rotor {}: every rotor needs the same blade count and shaft speed",
                    k + 1
                )));
            }
            if !(s.hub_m.iter().all(|v| v.is_finite()) && s.phase_rad.is_finite()) {
                return Err(VortexError::Setup(format!("rotor {}: hub or phase not finite", k + 1)));
            }
            for (j, o) in setups.iter().enumerate().skip(k + 1) {
                if (s.hub_m - o.hub_m).norm() < s.rotor.radius_m + o.rotor.radius_m
                    && (s.hub_m.z - o.hub_m.z).abs() < 1e-9
                {
                    return Err(VortexError::Setup(format!("rotors {} and {} overlap", k + 1, j + 1)));
                }
            }
        }
        for (what, value) in [
            ("density [kg/m³]", air.density_kg_m3),
            ("speed of sound [m/s]", air.speed_of_sound_m_s),
            ("temperature [K]", air.temperature_k),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(VortexError::Aero(AeroError::OperatingPoint { what, value }));
            }
        }
        let tip = first.rotor.tip_speed_m_s();
        if !(free_stream_m_s.iter().all(|v| v.is_finite()) && free_stream_m_s.norm() <= tip) {
            return Err(VortexError::Setup("free stream not finite or above the tip speed".into()));
        }
        let dt_s = options.step_deg.to_radians() / omega;
        let nu_m2_s = kinematic_viscosity_m2_s(air.temperature_k, air.density_kg_m3);
        let ages = wake_ages_s(&setups, free_stream_m_s, omega, &options);
        let lines: Vec<LineGeometry> =
            setups.iter().zip(&ages).map(|(s, age)| line_geometry(s, &options, nu_m2_s, age / dt_s)).collect();
        let mut sim = Simulation {
            sheets: Vec::new(),
            gamma: vec![vec![0.0; options.sections]; setups.len() * blades],
            setups,
            lines,
            air,
            free_stream_m_s,
            options,
            omega_rad_s: omega,
            dt_s,
            nu_m2_s,
            steps: 0,
            records: VecDeque::new(),
            time_s: Vec::new(),
            thrust_history_n: Vec::new(),
            revolution_thrust_n: Vec::new(),
            monitor: Vec::new(),
            wake_full_since: None,
            monitor_from_step: 0,
            circulation_failures: 0,
            worst_circulation_change: 0.0,
            particles: Vec::new(),
            particle_merges: 0,
        };
        sim.sheets = (0..sim.setups.len() * blades)
            .map(|s| {
                let line = sim.line_nodes(s / blades, s % blades, 0.0);
                let u = vec![free_stream_m_s; line.len()];
                Sheet {
                    rows: VecDeque::from([Row { u, ..Row::on_line(line) }]),
                    rings: VecDeque::new(),
                    far: VecDeque::new(),
                    far_rings: VecDeque::new(),
                }
            })
            .collect();
        Ok(sim)
    }

    /// Copies of `rotor` at `hubs` with per-hub `collective_rad` and `phases_rad`, the air flowing
    /// past at −`op.hub_velocity_m_s` (plus `op.interference_inflow_m_s` down through the discs).
    pub fn for_hubs(
        rotor: &Rotor,
        hubs: &[Hub],
        collective_rad: &[f64],
        phases_rad: &[f64],
        op: &OperatingPoint,
        options: VortexOptions,
    ) -> Result<Simulation, VortexError> {
        if collective_rad.len() != hubs.len() || phases_rad.len() != hubs.len() {
            return Err(VortexError::Setup(format!(
                "{} hubs, {} collectives, {} phases",
                hubs.len(),
                collective_rad.len(),
                phases_rad.len()
            )));
        }
        let setups = hubs
            .iter()
            .zip(collective_rad.iter().zip(phases_rad))
            .map(|(h, (&c, &p))| RotorSetup {
                rotor: rotor.with_rotation(h.rotation).with_collective(c),
                hub_m: h.position_m,
                phase_rad: p,
            })
            .collect();
        Simulation::new(setups, op.air, free_stream(op), options)
    }

    /// Number of rotors simulated.
    pub fn rotors(&self) -> usize {
        self.setups.len()
    }

    /// The settings the simulation was built with.
    pub fn options(&self) -> &VortexOptions {
        &self.options
    }

    /// Time steps taken since the impulsive start.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// New phases and collectives [rad] on the current wake (restart): the wake is kept, the
    /// periodicity monitor starts again.
    pub fn set_controls(&mut self, phases_rad: &[f64], collective_rad: &[f64]) -> Result<(), VortexError> {
        let n = self.setups.len();
        if phases_rad.len() != n || collective_rad.len() != n {
            return Err(VortexError::Setup(format!(
                "{} phases and {} collectives for {n} rotors",
                phases_rad.len(),
                collective_rad.len()
            )));
        }
        if phases_rad.iter().chain(collective_rad).any(|v| !v.is_finite() || v.abs() > 10.0) {
            return Err(VortexError::Setup("phases and collectives must be finite angles".into()));
        }
        for k in 0..n {
            self.setups[k].phase_rad = phases_rad[k];
            self.setups[k].rotor.collective_rad = collective_rad[k];
            let rotor = &self.setups[k].rotor;
            let radius = rotor.radius_m;
            self.lines[k].pitch_rad = self.lines[k].colloc_r.iter().map(|r| rotor.pitch_rad(r / radius)).collect();
        }
        self.monitor.clear();
        self.records.clear();
        self.wake_full_since = None;
        self.monitor_from_step = self.steps + self.lines.iter().map(|l| l.max_rows).max().unwrap_or(0) / 2;
        Ok(())
    }

    fn blades(&self) -> usize {
        self.setups[0].rotor.blade_count
    }

    /// Azimuth of blade `b` of rotor `k` at time `t` (not wrapped) [rad].
    fn azimuth(&self, k: usize, b: usize, t: f64) -> f64 {
        let s = &self.setups[k];
        let chi = s.rotor.rotation.sign();
        chi * (s.phase_rad + self.omega_rad_s * t + TAU * b as f64 / s.rotor.blade_count as f64)
    }

    /// Advance one time step: convect the wake, move the blades, solve the bound circulation,
    /// record the loads, compute the new wake velocities.
    pub fn step(&mut self) -> Result<(), VortexError> {
        let dt = self.dt_s;
        let blades = self.blades();
        // 1. Move every node (Adams–Bashforth 2, Euler for a node's first move: the final scheme,
        // or the predictor of PC2B), shed a row holding the current circulation and roll up the
        // sheet's rows beyond the near wake.
        for row in rows_mut(&mut self.sheets) {
            let u = std::mem::take(&mut row.u);
            let moved = match &row.u_prev {
                Some(p) => row.x.iter().zip(u.iter().zip(p)).map(|(x, (u, p))| x + dt * (1.5 * u - 0.5 * p)).collect(),
                None => row.x.iter().zip(&u).map(|(x, u)| x + dt * u).collect(),
            };
            row.start = Some(std::mem::replace(&mut row.x, moved));
            row.u_prev = Some(u);
        }
        let delta = self.core_growth_with(self.options.particle_core_growth_a1);
        for wp in &mut self.particles {
            let p = &mut wp.particle;
            let moved = match wp.u_prev {
                Some(u_prev) => p.position_m + dt * (1.5 * wp.u - 0.5 * u_prev),
                None => p.position_m + dt * wp.u,
            };
            wp.start = Some(std::mem::replace(&mut p.position_m, moved));
            wp.u_prev = Some(wp.u);
            p.strength_m3_s += dt * wp.stretch_prev.map_or(wp.stretch, |q| 1.5 * wp.stretch - 0.5 * q);
            wp.stretch_prev = Some(wp.stretch);
            p.core_m = (p.core_m * p.core_m + 2.0 * delta[wp.rotor] * self.nu_m2_s * dt).sqrt();
        }
        self.steps += 1;
        let t = self.steps as f64 * dt;
        let mut conversions = Vec::new();
        for s in 0..self.sheets.len() {
            let line = self.line_nodes(s / blades, s % blades, t);
            let geometry = &self.lines[s / blades];
            let (max_rows, near_rows, filament_rows) =
                (geometry.max_rows, geometry.near_rows, geometry.filament_far_rows);
            let gamma = self.gamma[s].clone();
            let sheet = &mut self.sheets[s];
            sheet.rows.push_front(Row::on_line(line));
            sheet.rings.push_front(gamma);
            while sheet.rows.len() > near_rows.min(max_rows) + 1 {
                let (Some(row), Some(ring)) = (sheet.rows.pop_back(), sheet.rings.pop_back()) else { break };
                if near_rows < max_rows {
                    let (gamma, root_w, tip_w) = rollup_weights(&ring);
                    sheet.far.push_front(row.rolled(&root_w, &tip_w));
                    sheet.far_rings.push_front(gamma);
                }
            }
            let far_rows = max_rows.saturating_sub(sheet.rows.len() - 1);
            let keep = far_rows.min(filament_rows);
            while sheet.far.len() > keep {
                let (Some(older), Some(gamma_older)) = (sheet.far.pop_back(), sheet.far_rings.pop_back()) else {
                    break;
                };
                // rows beyond the wake's age limit end it; those beyond the filament age convert
                if keep < far_rows
                    && sheet.far.len() == keep
                    && let (Some(newer), Some(&gamma_newer)) = (sheet.far.back(), sheet.far_rings.back())
                {
                    let age = sheet.rows.len() + keep;
                    conversions.push(Conversion {
                        sheet: s,
                        newer: newer.clone(),
                        gamma_newer,
                        older,
                        gamma_older,
                        age,
                    });
                }
            }
        }
        for c in conversions {
            let born = self.converted(&c, &delta);
            self.particles.extend(born);
        }
        // PC2B corrector (Bhagwat & Leishman 2001): second-order backward difference with the
        // velocity at the predicted wake, r₊ = (4r − r₋ + 2Δt·u(r̃₊))/3; trapezoidal for a node's first
        // move. It damps the wake's neutral modes, which explicit Adams–Bashforth 2 amplifies.
        if self.options.convection == Convection::PredictorCorrector {
            let predicted = self.wake_velocities()?;
            let mut it = predicted.into_iter();
            for row in rows_mut(&mut self.sheets) {
                let u: Vec<Vector3<f64>> = it.by_ref().take(row.x.len()).collect();
                // the new row on the blade has no start: it moves with the blade
                let (Some(start), Some(now)) = (row.start.as_ref(), row.u_prev.as_ref()) else { continue };
                row.x = match &row.x_prev {
                    Some(back) => (0..u.len()).map(|c| (4.0 * start[c] - back[c] + 2.0 * dt * u[c]) / 3.0).collect(),
                    None => (0..u.len()).map(|c| start[c] + 0.5 * dt * (now[c] + u[c])).collect(),
                };
            }
            for (wp, u) in self.particles.iter_mut().zip(it) {
                let (Some(start), Some(now)) = (wp.start, wp.u_prev) else { continue };
                wp.particle.position_m = match wp.x_prev {
                    Some(back) => (4.0 * start - back + 2.0 * dt * u) / 3.0,
                    None => start + 0.5 * dt * (now + u),
                };
            }
        }
        for row in rows_mut(&mut self.sheets) {
            row.x_prev = row.start.take();
        }
        for wp in &mut self.particles {
            wp.x_prev = wp.start.take();
        }
        self.prune_and_merge_particles();

        // 2. Bound circulation: the fixed part of the induced velocity from the tree, the bound
        // rings' part from their exact influence matrix.
        let (geometry, elements) = self.segments();
        let mut tree = Tree::with_particles(geometry, self.particle_list(), self.options.opening_angle);
        tree.set_strengths(&self.strengths(&elements, true));
        let points = self.collocation_points(t);
        let fixed: Vec<Vector3<f64>> = points.par_iter().map(|p| self.free_stream_m_s + tree.velocity(p)).collect();
        let rings = self.bound_ring_influence(&points);
        let previous_gamma = self.gamma.clone();
        let (gamma, air_velocity) = self.solve_circulation(t, &points, &fixed, &rings);
        for (s, g) in gamma.iter().enumerate() {
            self.sheets[s].rings[0].clone_from(g);
        }
        self.gamma = gamma;
        let record = self.loads(t, &points, &air_velocity, &previous_gamma);
        self.record(t, record);

        // 3. Wake velocities at the new state.
        tree.set_strengths(&self.strengths(&elements, false));
        let (velocities, gradients) = self.sweep(&tree, self.options.particle_stretching)?;
        let mut it = velocities.into_iter();
        for row in rows_mut(&mut self.sheets) {
            row.u = it.by_ref().take(row.x.len()).collect();
        }
        for (q, (wp, u)) in self.particles.iter_mut().zip(it).enumerate() {
            wp.u = u;
            if let Some(g) = gradients.get(q) {
                wp.stretch = particles::stretching(&wp.particle.strength_m3_s, g);
            }
        }
        Ok(())
    }

    /// Velocity at every wake node (sheet rows, then far rows, sheet by sheet) from the whole wake
    /// as it stands.
    fn wake_velocities(&self) -> Result<Vec<Vector3<f64>>, VortexError> {
        let (geometry, elements) = self.segments();
        let mut tree = Tree::with_particles(geometry, self.particle_list(), self.options.opening_angle);
        tree.set_strengths(&self.strengths(&elements, false));
        Ok(self.sweep(&tree, false)?.0)
    }

    /// Velocity at every wake node (as `wake_velocities`) and then at every particle, with the
    /// velocity gradient at the particles when `gradients`.
    fn sweep(&self, tree: &Tree, gradients: bool) -> Result<Sweep, VortexError> {
        let flat: Vec<Vector3<f64>> =
            self.sheets.iter().flat_map(|s| s.rows.iter().chain(&s.far).flat_map(|r| r.x.iter().copied())).collect();
        let mut velocities: Vec<Vector3<f64>> =
            flat.par_iter().map(|p| self.free_stream_m_s + tree.velocity(p)).collect();
        let mut gradient = Vec::new();
        if gradients {
            let fields: Vec<(Vector3<f64>, Matrix3<f64>)> = self
                .particles
                .par_iter()
                .map(|wp| tree.velocity_and_gradient(&wp.particle.position_m, 1e-2 * wp.particle.core_m))
                .collect();
            velocities.extend(fields.iter().map(|(u, _)| self.free_stream_m_s + u));
            gradient = fields.into_iter().map(|(_, g)| g).collect();
        } else {
            velocities.extend(
                self.particles
                    .par_iter()
                    .map(|wp| self.free_stream_m_s + tree.velocity(&wp.particle.position_m))
                    .collect::<Vec<_>>(),
            );
        }
        // a wake whose velocities run away stays finite for many steps, with loads to match
        let limit = RUNAWAY_SPEED * (self.omega_rad_s * self.setups[0].rotor.radius_m + self.free_stream_m_s.norm());
        let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite()) && v.norm() <= limit;
        if !velocities.iter().all(finite) || !gradient.iter().all(|g| g.iter().all(|c| c.is_finite())) {
            return Err(VortexError::Diverged { step: self.steps });
        }
        Ok((velocities, gradient))
    }

    fn record(&mut self, t: f64, record: Vec<RotorRecord>) {
        let per_rev = self.options.steps_per_revolution();
        self.time_s.push(t);
        self.thrust_history_n.push(record.iter().map(|r| r.force.z).collect());
        self.records.push_back(record);
        if self.records.len() > per_rev * self.options.load_revolutions {
            self.records.pop_front();
        }
        // every wake has reached its age limit (as filaments, or filaments and particles)
        let full = self.lines.iter().all(|line| self.steps >= line.max_rows) && self.steps >= self.monitor_from_step;
        if full && self.wake_full_since.is_none() {
            self.wake_full_since = Some(self.steps);
        }
        if self.steps.is_multiple_of(per_rev) {
            let n = self.thrust_history_n.len();
            let rows = &self.thrust_history_n[n - per_rev..];
            let mean: Vec<f64> =
                (0..self.rotors()).map(|k| rows.iter().map(|r| r[k]).sum::<f64>() / per_rev as f64).collect();
            self.revolution_thrust_n.push(mean.clone());
            if self.wake_full_since.is_some_and(|s| s + per_rev <= self.steps + 1) {
                self.monitor.push(mean);
            }
        }
    }

    /// Largest relative change of a rotor's revolution-mean thrust between the last two monitored
    /// revolutions (NaN before two exist).
    pub fn periodicity_change(&self) -> f64 {
        let n = self.monitor.len();
        if n < 2 {
            return f64::NAN;
        }
        let (a, b) = (&self.monitor[n - 2], &self.monitor[n - 1]);
        let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
        a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs() / y.abs().max(1e-3 * scale)))
    }

    /// March until periodic or `options.max_revolutions` more revolutions have been simulated;
    /// `progress(revolution, change)` after each revolution.
    pub fn run(&mut self, progress: &dyn Fn(usize, f64)) -> Result<SimulationOutcome, VortexError> {
        self.run_until(&mut |revolution, change| {
            progress(revolution, change);
            true
        })
    }

    /// `run`, with `progress(revolution, change)` deciding after each revolution whether to go on
    /// (false: stop with `SimulationEnd::Stopped`).
    pub fn run_until(
        &mut self,
        progress: &mut dyn FnMut(usize, f64) -> bool,
    ) -> Result<SimulationOutcome, VortexError> {
        let per_rev = self.options.steps_per_revolution();
        let mut done = 0;
        let termination = loop {
            for _ in 0..per_rev {
                self.step()?;
            }
            done += 1;
            let change = self.periodicity_change();
            let go_on = progress(self.steps / per_rev, change);
            // periodic, and every averaged revolution had the full wake
            if change < self.options.periodicity_tolerance && self.monitor.len() >= self.options.load_revolutions {
                break SimulationEnd::Periodic { revolutions: self.steps / per_rev, change };
            }
            if done >= self.options.max_revolutions {
                break SimulationEnd::Budget { revolutions: self.steps / per_rev, change };
            }
            if !go_on {
                break SimulationEnd::Stopped { revolutions: self.steps / per_rev, change };
            }
        };
        self.outcome(termination)
    }

    /// The result of the revolution simulated last.
    pub fn outcome(&self, termination: SimulationEnd) -> Result<SimulationOutcome, VortexError> {
        let per_rev = self.options.steps_per_revolution();
        if self.records.len() < per_rev {
            return Err(VortexError::NoRevolution);
        }
        let mut warnings = Vec::new();
        if let SimulationEnd::Budget { revolutions, change } | SimulationEnd::Stopped { revolutions, change } =
            termination
        {
            warnings.push(VortexWarning::NotPeriodic { revolutions, change });
        }
        if self.circulation_failures > 0 {
            warnings.push(VortexWarning::CirculationNotConverged {
                steps: self.circulation_failures,
                worst_change: self.worst_circulation_change,
            });
        }
        let rotors = (0..self.rotors())
            .map(|k| {
                let (result, rotor_warnings) = self.rotor_result(k)?;
                warnings.extend(rotor_warnings.into_iter().map(|w| VortexWarning::Rotor { rotor: k + 1, warning: w }));
                Ok(result)
            })
            .collect::<Result<Vec<_>, VortexError>>()?;
        Ok(SimulationOutcome {
            rotors,
            time_s: self.time_s.clone(),
            thrust_history_n: self.thrust_history_n.clone(),
            revolution_thrust_n: self.revolution_thrust_n.clone(),
            termination,
            wake_segments: self.wake_segments(),
            wake_particles: self.particles.len(),
            particle_merges: self.particle_merges,
            warnings,
        })
    }
}

/// Velocity of the air relative to the hubs at `op`, body frame: −V, plus the interference inflow
/// down through the discs [m/s].
fn free_stream(op: &OperatingPoint) -> Vector3<f64> {
    -op.hub_velocity_m_s - Vector3::new(0.0, 0.0, op.interference_inflow_m_s)
}

/// Wake age of each rotor [s]: `hover_wake_revolutions` without edgewise flow; otherwise the time
/// the in-plane free stream takes to carry the wake from the hub past the vehicle's rearmost disc
/// and `wake_diameters_behind` diameters further, within [hover, max] revolutions.
fn wake_ages_s(setups: &[RotorSetup], free_stream_m_s: Vector3<f64>, omega: f64, options: &VortexOptions) -> Vec<f64> {
    let period = TAU / omega;
    let hover = options.hover_wake_revolutions * period;
    let in_plane = Vector3::new(free_stream_m_s.x, free_stream_m_s.y, 0.0);
    let speed = in_plane.norm();
    let radius = setups.iter().fold(0.0f64, |m, s| m.max(s.rotor.radius_m));
    if speed < 1e-3 * omega * radius {
        return vec![hover; setups.len()];
    }
    let downstream = in_plane / speed;
    let rear = setups.iter().map(|s| s.hub_m.dot(&downstream)).fold(f64::NEG_INFINITY, f64::max);
    setups
        .iter()
        .map(|s| {
            let distance =
                rear - s.hub_m.dot(&downstream) + 2.0 * radius + 2.0 * radius * options.wake_diameters_behind;
            (distance / speed).clamp(hover, (options.max_wake_revolutions * period).max(hover))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Betz roll-up of a root-heavy twisted-blade distribution: the tip vortex takes the outermost
    /// peak (not the larger root value), its centroid lies outboard of that peak, both weight sets
    /// sum to one.
    #[test]
    fn rollup_takes_the_outermost_peak() {
        let ring = [0.64, 0.59, 0.50, 0.42, 0.38, 0.37, 0.37, 0.43, 0.50, 0.51, 0.48, 0.45, 0.44, 0.41, 0.30, 0.24];
        let (gamma, root, tip) = rollup_weights(&ring);
        assert_eq!(gamma, 0.51);
        assert!((root.iter().sum::<f64>() - 1.0).abs() < 1e-12 && (tip.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(tip[..=9].iter().all(|&w| w == 0.0) && root[10..].iter().all(|&w| w == 0.0));
        let zero = rollup_weights(&[0.0; 4]);
        assert_eq!((zero.1[0], zero.2[4]), (1.0, 1.0));
    }

    /// Once rows have rolled up, the segment count reported equals the segments built, and the far
    /// wake keeps the age limit: sheet rows plus far rows never exceed it.
    #[test]
    fn rolled_up_wake_keeps_its_bookkeeping() {
        let case = crate::case::shipped::case("nasa_single").unwrap().unwrap();
        let setup = RotorSetup { rotor: case.rotor, hub_m: Vector3::zeros(), phase_rad: 0.0 };
        let options = VortexOptions { step_deg: 30.0, sections: 6, hover_wake_revolutions: 1.0, ..Default::default() };
        let mut sim = Simulation::new(vec![setup], case.air, Vector3::zeros(), options).unwrap();
        for _ in 0..24 {
            sim.step().unwrap();
            assert_eq!(sim.wake_segments(), sim.segments().0.len());
            for (s, sheet) in sim.sheets.iter().enumerate() {
                assert!(sheet.rows.len() - 1 + sheet.far.len() <= sim.lines[s / 2].max_rows);
                assert_eq!(sheet.far.len(), sheet.far_rings.len());
            }
        }
        assert!(sim.sheets.iter().all(|s| !s.far.is_empty()));
    }

    /// The loads are the mean of the last `load_revolutions` revolutions: the hub thrust equals the
    /// mean of those revolutions' mean thrusts (to rounding), and a change of controls starts the
    /// average afresh.
    #[test]
    fn loads_average_the_last_revolutions() {
        let case = crate::case::shipped::case("nasa_single").unwrap().unwrap();
        let setup = RotorSetup { rotor: case.rotor, hub_m: Vector3::zeros(), phase_rad: 0.0 };
        let options = VortexOptions {
            step_deg: 30.0,
            sections: 6,
            hover_wake_revolutions: 1.0,
            load_revolutions: 3,
            ..Default::default()
        };
        let mut sim = Simulation::new(vec![setup], case.air, Vector3::zeros(), options).unwrap();
        for _ in 0..5 * options.steps_per_revolution() {
            sim.step().unwrap();
        }
        let outcome = sim.outcome(SimulationEnd::Stopped { revolutions: 5, change: f64::NAN }).unwrap();
        let revs = &outcome.revolution_thrust_n;
        let mean = revs[2..].iter().map(|r| r[0]).sum::<f64>() / 3.0;
        assert!((revs[1][0] - revs[4][0]).abs() > 1e-3 * mean, "revolutions must differ for the test to bite");
        assert!((outcome.rotors[0].loads.hub.thrust_n - mean).abs() < 1e-9 * mean);
        let collective = sim.setups[0].rotor.collective_rad + 0.01;
        sim.set_controls(&[0.0], &[collective]).unwrap();
        assert!(matches!(
            sim.outcome(SimulationEnd::Stopped { revolutions: 5, change: f64::NAN }),
            Err(VortexError::NoRevolution)
        ));
    }

    /// The single CF125 rotor in hover, coarse (30° step, 6 sections), 2 revolutions of wake with
    /// the particle far wake.
    fn coarse_particle_hover() -> Simulation {
        let case = crate::case::shipped::case("nasa_single").unwrap().unwrap();
        let setup = RotorSetup { rotor: case.rotor, hub_m: Vector3::zeros(), phase_rad: 0.0 };
        let options = VortexOptions {
            step_deg: 30.0,
            sections: 6,
            hover_wake_revolutions: 2.0,
            wake: WakeModel::Particles,
            ..Default::default()
        };
        Simulation::new(vec![setup], case.air, Vector3::zeros(), options).unwrap()
    }

    /// The hybrid wake: with a conversion age of one revolution, the rolled-up filaments end there
    /// and particles carry the wake on to its age limit and no further. A far ring leaving the
    /// filaments becomes particles that induce the flow its segments did: the tip vortex's within
    /// 3 % of the largest at points four to eight cores from it (Gaussian against Vatistas cores:
    /// measured 2.0 %), the whole ring's within 0.1 % 6–12 R away.
    #[test]
    fn filaments_become_particles_that_induce_the_same_flow() {
        let mut sim = coarse_particle_hover();
        let per_rev = sim.options.steps_per_revolution();
        for _ in 0..3 * per_rev {
            sim.step().unwrap();
            for sheet in &sim.sheets {
                assert!(sheet.rows.len() - 1 + sheet.far.len() <= per_rev, "filaments beyond the conversion age");
            }
            let oldest = sim.particles.iter().map(|p| p.age_at_birth + (sim.steps - p.born_step)).max();
            assert!(oldest.is_none_or(|age| age <= sim.lines[0].max_rows), "particles beyond the wake age");
        }
        assert!(sim.wake_particles() > 0 && sim.tip_particles().len() < sim.wake_particles());

        // convert the oldest far ring of blade 1 by hand and compare the flows
        let sheet = &sim.sheets[0];
        let n = sheet.far.len();
        let c = Conversion {
            sheet: 0,
            newer: sheet.far[n - 2].clone(),
            gamma_newer: sheet.far_rings[n - 2],
            older: sheet.far[n - 1].clone(),
            gamma_older: sheet.far_rings[n - 1] * 1.3,
            age: sheet.rows.len() + n - 1,
        };
        let delta = sim.core_growth();
        let born = sim.converted(&c, &delta);
        let chi = sim.setups[0].rotor.rotation.sign();
        let core = sim.core_m(0, (c.age as f64 - 0.5) * sim.dt_s, &delta);
        let segment = |a: Vector3<f64>, b: Vector3<f64>| SegmentGeometry {
            start_m: a,
            end_m: b,
            core_m: core,
            profile: CoreProfile::Vatistas2,
        };
        let removed = [
            (segment(c.newer.x[0], c.older.x[0]), -chi * c.gamma_older),
            (segment(c.newer.x[1], c.older.x[1]), chi * c.gamma_older),
            (segment(c.newer.x[0], c.newer.x[1]), chi * (c.gamma_older - c.gamma_newer)),
        ];
        let around = |centre: Vector3<f64>, radius: f64, spread: f64| -> Vec<Vector3<f64>> {
            (0..24)
                .map(|q| {
                    let angle = q as f64 * TAU / 24.0;
                    let r = radius * (1.0 + spread * (q % 2) as f64);
                    centre + Vector3::new(angle.cos(), angle.sin(), (2.0 * angle).sin()) * r
                })
                .collect()
        };
        let worst = |points: &[Vector3<f64>], segments: &[(SegmentGeometry, f64)], tip_only: bool| {
            let (mut worst, mut scale) = (0.0f64, 0.0f64);
            for p in points {
                let filaments: Vector3<f64> = segments.iter().map(|(g, gamma)| segment_velocity(p, g, *gamma)).sum();
                let blobs: Vector3<f64> = born
                    .iter()
                    .filter(|w| w.tip || !tip_only)
                    .map(|w| particles::particle_velocity(p, &w.particle))
                    .sum();
                worst = worst.max((filaments - blobs).norm());
                scale = scale.max(filaments.norm());
            }
            worst / scale
        };
        // the tip vortex's own flow, 4–8 cores from its midpoint
        let near = worst(&around(0.5 * (c.newer.x[1] + c.older.x[1]), 4.0 * core, 1.0), &removed[1..2], true);
        // the whole ring's flow 1–2 m (6–12 R) away: same strength and first moment
        let far = worst(&around(c.newer.x[1], 1.0, 1.0), &removed, false);
        assert!(near < 0.03 && far < 1e-3, "particles vs filaments: near {near}, far {far}");
    }

    /// A wake that runs away while staying finite ends the run as diverged instead of producing
    /// loads: one particle given 10⁶ times the strength of the strongest makes the next step fail.
    #[test]
    fn runaway_wake_is_a_divergence() {
        let mut sim = coarse_particle_hover();
        for _ in 0..2 * sim.options.steps_per_revolution() {
            sim.step().unwrap();
        }
        let strongest = sim.particles.iter().map(|p| p.particle.strength_m3_s.norm()).fold(0.0, f64::max);
        let p = &mut sim.particles[0].particle;
        p.strength_m3_s *= 1e6 * strongest / p.strength_m3_s.norm();
        let step = sim.steps + 1;
        assert_eq!(sim.step(), Err(VortexError::Diverged { step }));
    }
}
