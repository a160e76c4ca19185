//! The time-marching state of the full simulation and its adapters.

use super::kernel::{CoreProfile, SegmentGeometry, segment_velocity};
use super::tree::Tree;
use super::{Convection, RotorResult, SimulationEnd, SimulationOutcome, VortexError, VortexOptions, VortexWarning};
use crate::aero::polar::{SectionPolar, kinematic_viscosity_m2_s};
use crate::aero::{AeroError, AeroWarning, BladeLoads, HubLoads, OperatingPoint, RotorModel};
use crate::atmosphere::Air;
use crate::geometry::{Hub, Rotor};
use crate::interp::PeriodicKnots;
use nalgebra::Vector3;
use rayon::prelude::*;
use std::collections::VecDeque;
use std::f64::consts::{PI, TAU};

/// Lamb–Oseen constant α of the Squire core growth r_c² = r₀² + 4αδνζ (Leishman §10.7.4).
const LAMB_ALPHA: f64 = 1.25643;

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

/// Per-rotor constants of the lifting lines.
#[derive(Debug, Clone)]
struct LineGeometry {
    /// Radii of the bound-vortex end points, root to tip [m].
    node_r: Vec<f64>,
    /// Radii of the collocation points [m].
    colloc_r: Vec<f64>,
    span_m: Vec<f64>,
    chord_m: Vec<f64>,
    area_m2: Vec<f64>,
    /// Pitch of each section: twist, offset and collective [rad].
    pitch_rad: Vec<f64>,
    polar: Vec<SectionPolar>,
    /// Initial core radius [m].
    core0_m: f64,
    /// Panel rows kept in the wake (its age limit over the time step).
    max_rows: usize,
    /// Panel rows of the near-wake sheet; older rows are rolled up (`FarWake`).
    near_rows: usize,
}

/// One row of wake nodes (root to tip) with the history the time march needs.
#[derive(Debug, Clone, Default)]
struct Row {
    /// Positions now [m].
    x: Vec<Vector3<f64>>,
    /// Velocities at `x` from the last sweep (empty before the first) [m/s].
    u: Vec<Vector3<f64>>,
    /// Velocities one step earlier (None: the row was on the blade).
    u_prev: Option<Vec<Vector3<f64>>>,
    /// Positions one step earlier (None: the row was on the blade).
    x_prev: Option<Vec<Vector3<f64>>>,
    /// Positions at the start of the current step, while the corrector is pending.
    start: Option<Vec<Vector3<f64>>>,
}

impl Row {
    fn on_line(x: Vec<Vector3<f64>>) -> Row {
        Row { x, ..Row::default() }
    }

    /// The row rolled up into its root and tip points, history included.
    fn rolled(&self, root: &[f64], tip: &[f64]) -> Row {
        let roll = |v: &Vec<Vector3<f64>>| if v.is_empty() { Vec::new() } else { rolled(v, root, tip).to_vec() };
        Row {
            x: roll(&self.x),
            u: roll(&self.u),
            u_prev: self.u_prev.as_ref().map(roll),
            x_prev: self.x_prev.as_ref().map(roll),
            start: self.start.as_ref().map(roll),
        }
    }
}

/// Every node row of every wake, sheet rows then far rows, sheet by sheet (the order of `sweep`).
fn rows_mut(sheets: &mut [Sheet]) -> impl Iterator<Item = &mut Row> {
    sheets.iter_mut().flat_map(|s| s.rows.iter_mut().chain(s.far.iter_mut()))
}

/// One blade's wake. The near wake is a sheet: node rows (row 0 on the lifting line, older rows
/// behind) and ring circulations per panel row (row 0 is the current bound circulation, ring `j`
/// between node rows `j` and `j + 1`). Behind it the far wake is rolled up: per row a root and a
/// tip node (the centroids of the inboard and outboard trailed vorticity when the row left the
/// sheet) and one ring holding the peak circulation of the sheet row it replaced, so a tip vortex
/// of Γ_max and a root vortex of −Γ_max trail, with the change of Γ_max in time shed between them
/// (Kelvin holds row by row). Far ring `i` runs from far row `i − 1` (for `i = 0` from the roll-up
/// of the sheet's last row) to far row `i`.
#[derive(Debug, Clone)]
struct Sheet {
    rows: VecDeque<Row>,
    rings: VecDeque<Vec<f64>>,
    far: VecDeque<Row>,
    far_rings: VecDeque<f64>,
}

/// Roll-up of a sheet row: the outermost peak of the ring circulation and, per node of the row,
/// its weight in the root and in the tip centroid (trailed strength of the sense of that side of
/// the peak; the end nodes when none is trailed).
fn rollup_weights(ring: &[f64]) -> (f64, Vec<f64>, Vec<f64>) {
    let ns = ring.len();
    // Betz: the tip vortex gathers the vorticity outboard of the outermost maximum (a twisted
    // blade may carry more circulation at the root, which stays in the root vortex).
    let mut peak = ns - 1;
    while peak > 0 && ring[peak - 1].abs() >= ring[peak].abs() {
        peak -= 1;
    }
    let gamma = ring[peak];
    let sign = if gamma < 0.0 { -1.0 } else { 1.0 };
    let at = |j: isize| if j < 0 || j as usize >= ns { 0.0 } else { ring[j as usize] };
    let mut root = vec![0.0; ns + 1];
    let mut tip = vec![0.0; ns + 1];
    for c in 0..=ns {
        let trailed = sign * (at(c as isize - 1) - at(c as isize));
        if c <= peak {
            root[c] = (-trailed).max(0.0);
        } else {
            tip[c] = trailed.max(0.0);
        }
    }
    for (w, end) in [(&mut root, 0), (&mut tip, ns)] {
        let total: f64 = w.iter().sum();
        if total > 0.0 {
            w.iter_mut().for_each(|v| *v /= total);
        } else {
            w[end] = 1.0;
        }
    }
    (gamma, root, tip)
}

/// The root and tip points of `row` under roll-up weights.
fn rolled(row: &[Vector3<f64>], root: &[f64], tip: &[f64]) -> [Vector3<f64>; 2] {
    let centroid = |w: &[f64]| row.iter().zip(w).map(|(x, w)| x * *w).sum::<Vector3<f64>>();
    [centroid(root), centroid(tip)]
}

/// Which wake element a segment is, to compute its strength from the ring circulations.
#[derive(Debug, Clone, Copy)]
enum Element {
    /// Spanwise segment at node row `row` between columns `col` and `col + 1`.
    Span { sheet: usize, row: usize, col: usize },
    /// Trailing segment at column `col` between node rows `row` and `row + 1`.
    Trail { sheet: usize, row: usize, col: usize },
    /// Far wake: root-to-tip segment at the roll-up of the sheet's last row.
    FarOpen { sheet: usize },
    /// Far wake: root-to-tip segment at row `row`.
    FarSpan { sheet: usize, row: usize },
    /// Far wake: root (`tip` false) or tip vortex of ring `row`.
    FarTrail { sheet: usize, row: usize, tip: bool },
}

/// Loads of one blade at one step.
#[derive(Debug, Clone)]
struct BladeRecord {
    /// Azimuth position in [0, 2π) [rad].
    psi: f64,
    thrust: Vec<f64>,
    drag: Vec<f64>,
    inflow: Vec<f64>,
}

#[derive(Debug, Clone)]
struct RotorRecord {
    blades: Vec<BladeRecord>,
    /// Force of the air on all blades, body frame [N].
    force: Vector3<f64>,
    /// Its moment about the hub [N·m].
    moment: Vector3<f64>,
    stalled: usize,
    reversed: usize,
    max_mach: f64,
}

/// Rotor index, radial unit vector, unit direction of blade motion, blade velocity of a section.
type SectionFrame = (usize, Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// What a wake segment is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    /// On the lifting line.
    Bound,
    /// Trailed from the line (spanwise change of Γ).
    Trailed,
    /// Shed from the line (change of Γ in time).
    Shed,
}

/// One vortex segment as it stands, for output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WakeSegment {
    /// Start point, body frame [m].
    pub start_m: Vector3<f64>,
    /// End point, body frame [m].
    pub end_m: Vector3<f64>,
    /// Circulation from start to end [m²/s].
    pub circulation_m2_s: f64,
    /// Viscous core radius at the segment's age [m].
    pub core_m: f64,
    /// 0-based rotor index.
    pub rotor: usize,
    /// Bound, trailed or shed.
    pub kind: SegmentKind,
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
    circulation_failures: usize,
    worst_circulation_change: f64,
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
            circulation_failures: 0,
            worst_circulation_change: 0.0,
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

    /// Vortex segments in the wake and on the blades now.
    pub fn wake_segments(&self) -> usize {
        let ns = self.options.sections;
        let far = |n: usize| if n == 0 { 0 } else { ns + 1 + 2 * n + (n - 1) };
        self.sheets.iter().map(|s| (s.rows.len() - 1) * (2 * ns + 1) + far(s.far.len())).sum()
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

    fn line_nodes(&self, k: usize, b: usize, t: f64) -> Vec<Vector3<f64>> {
        let (s, c) = self.azimuth(k, b, t).sin_cos();
        let hub = self.setups[k].hub_m;
        self.lines[k].node_r.iter().map(|r| hub + Vector3::new(r * c, r * s, 0.0)).collect()
    }

    /// Core radius of a wake element of age `age_s` on rotor `k` [m] (Squire growth).
    fn core_m(&self, k: usize, age_s: f64, delta: &[f64]) -> f64 {
        let r0 = self.lines[k].core0_m;
        (r0 * r0 + 4.0 * LAMB_ALPHA * delta[k] * self.nu_m2_s * age_s).sqrt()
    }

    /// Turbulent-viscosity factor δ = 1 + a₁·Γ_max/ν of every rotor's cores (Bhagwat–Leishman).
    fn core_growth(&self) -> Vec<f64> {
        let blades = self.blades();
        (0..self.rotors())
            .map(|k| {
                let g = (0..blades).flat_map(|b| self.gamma[k * blades + b].iter()).fold(0.0f64, |m, v| m.max(v.abs()));
                1.0 + self.options.core_growth_a1 * g / self.nu_m2_s
            })
            .collect()
    }

    /// Every segment of the current wake (geometry and identity), sheet by sheet.
    fn segments(&self) -> (Vec<SegmentGeometry>, Vec<Element>) {
        let ns = self.options.sections;
        let blades = self.blades();
        let delta = self.core_growth();
        let mut geometry = Vec::with_capacity(self.wake_segments());
        let mut elements = Vec::with_capacity(self.wake_segments());
        for (s, sheet) in self.sheets.iter().enumerate() {
            let k = s / blades;
            let rows = sheet.rows.len();
            // the spanwise segments of node row `row`
            let spans = |row: usize, geometry: &mut Vec<SegmentGeometry>, elements: &mut Vec<Element>| {
                let (here, core_m) = (&sheet.rows[row].x, self.core_m(k, row as f64 * self.dt_s, &delta));
                for col in 0..ns {
                    let profile = CoreProfile::KaufmannScully;
                    geometry.push(SegmentGeometry { start_m: here[col], end_m: here[col + 1], core_m, profile });
                    elements.push(Element::Span { sheet: s, row, col });
                }
            };
            for row in 0..rows - 1 {
                spans(row, &mut geometry, &mut elements);
                let core_trail = self.core_m(k, (row as f64 + 0.5) * self.dt_s, &delta);
                let (here, next) = (&sheet.rows[row].x, &sheet.rows[row + 1].x);
                for col in 0..=ns {
                    let profile = if col == ns { CoreProfile::Vatistas2 } else { CoreProfile::KaufmannScully };
                    geometry.push(SegmentGeometry {
                        start_m: here[col],
                        end_m: next[col],
                        core_m: core_trail,
                        profile,
                    });
                    elements.push(Element::Trail { sheet: s, row, col });
                }
            }
            if sheet.far.is_empty() {
                continue;
            }
            // The sheet closes on its last row; the far wake opens on that row rolled up.
            let last = rows - 1;
            spans(last, &mut geometry, &mut elements);
            let core_last = self.core_m(k, last as f64 * self.dt_s, &delta);
            let edge = &sheet.rows[last].x;
            let (_, root_w, tip_w) = rollup_weights(&sheet.rings[last - 1]);
            let junction = rolled(edge, &root_w, &tip_w);
            let far: Vec<&[Vector3<f64>]> = sheet.far.iter().map(|r| r.x.as_slice()).collect();
            geometry.push(SegmentGeometry {
                start_m: junction[0],
                end_m: junction[1],
                core_m: core_last,
                profile: CoreProfile::KaufmannScully,
            });
            elements.push(Element::FarOpen { sheet: s });
            for (i, pair) in far.iter().enumerate() {
                let newer = if i == 0 { &junction[..] } else { far[i - 1] };
                let core_trail = self.core_m(k, (last + i) as f64 * self.dt_s + 0.5 * self.dt_s, &delta);
                for (side, tip) in [(0, false), (1, true)] {
                    geometry.push(SegmentGeometry {
                        start_m: newer[side],
                        end_m: pair[side],
                        core_m: core_trail,
                        profile: CoreProfile::Vatistas2,
                    });
                    elements.push(Element::FarTrail { sheet: s, row: i, tip });
                }
                if i + 1 < far.len() {
                    geometry.push(SegmentGeometry {
                        start_m: pair[0],
                        end_m: pair[1],
                        core_m: self.core_m(k, (last + i + 1) as f64 * self.dt_s, &delta),
                        profile: CoreProfile::KaufmannScully,
                    });
                    elements.push(Element::FarSpan { sheet: s, row: i });
                }
            }
        }
        (geometry, elements)
    }

    /// Strength of every element from the ring circulations; the bound rings (row 0) count as zero
    /// when `without_bound`.
    fn strengths(&self, elements: &[Element], without_bound: bool) -> Vec<f64> {
        let blades = self.blades();
        let ring = |sheet: usize, row: usize, col: usize| -> f64 {
            if without_bound && row == 0 {
                return 0.0;
            }
            self.sheets[sheet].rings.get(row).map_or(0.0, |r| r[col])
        };
        let far = |sheet: usize, row: usize| self.sheets[sheet].far_rings[row];
        let ns = self.options.sections;
        elements
            .iter()
            .map(|e| match *e {
                Element::Span { sheet, row, col } => {
                    let chi = self.setups[sheet / blades].rotor.rotation.sign();
                    let newer = if row == 0 { 0.0 } else { ring(sheet, row - 1, col) };
                    chi * (ring(sheet, row, col) - newer)
                }
                Element::Trail { sheet, row, col } => {
                    let chi = self.setups[sheet / blades].rotor.rotation.sign();
                    let inner = if col == 0 { 0.0 } else { ring(sheet, row, col - 1) };
                    let outer = if col == ns { 0.0 } else { ring(sheet, row, col) };
                    chi * (inner - outer)
                }
                Element::FarOpen { sheet } => self.setups[sheet / blades].rotor.rotation.sign() * far(sheet, 0),
                Element::FarSpan { sheet, row } => {
                    self.setups[sheet / blades].rotor.rotation.sign() * (far(sheet, row + 1) - far(sheet, row))
                }
                Element::FarTrail { sheet, row, tip } => {
                    let chi = self.setups[sheet / blades].rotor.rotation.sign();
                    if tip { chi * far(sheet, row) } else { -chi * far(sheet, row) }
                }
            })
            .collect()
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
        self.steps += 1;
        let t = self.steps as f64 * dt;
        for s in 0..self.sheets.len() {
            let line = self.line_nodes(s / blades, s % blades, t);
            let (max_rows, near_rows) = (self.lines[s / blades].max_rows, self.lines[s / blades].near_rows);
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
            sheet.far.truncate(far_rows);
            sheet.far_rings.truncate(far_rows);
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
        }
        for row in rows_mut(&mut self.sheets) {
            row.x_prev = row.start.take();
        }

        // 2. Bound circulation: the fixed part of the induced velocity from the tree, the bound
        // rings' part from their exact influence matrix.
        let (geometry, elements) = self.segments();
        let mut tree = Tree::build(geometry, self.options.opening_angle);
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
        let velocities = self.sweep(&tree)?;
        let mut it = velocities.into_iter();
        for row in rows_mut(&mut self.sheets) {
            row.u = it.by_ref().take(row.x.len()).collect();
        }
        Ok(())
    }

    /// Velocity at every wake node (sheet rows, then far rows, sheet by sheet) from the whole wake
    /// as it stands.
    fn wake_velocities(&self) -> Result<Vec<Vector3<f64>>, VortexError> {
        let (geometry, elements) = self.segments();
        let mut tree = Tree::build(geometry, self.options.opening_angle);
        tree.set_strengths(&self.strengths(&elements, false));
        self.sweep(&tree)
    }

    fn sweep(&self, tree: &Tree) -> Result<Vec<Vector3<f64>>, VortexError> {
        let flat: Vec<Vector3<f64>> =
            self.sheets.iter().flat_map(|s| s.rows.iter().chain(&s.far).flat_map(|r| r.x.iter().copied())).collect();
        let velocities: Vec<Vector3<f64>> = flat.par_iter().map(|p| self.free_stream_m_s + tree.velocity(p)).collect();
        if velocities.iter().any(|v| !v.iter().all(|c| c.is_finite())) {
            return Err(VortexError::Diverged { step: self.steps });
        }
        Ok(velocities)
    }

    /// Collocation points of every section, `[(rotor · blades + blade) · sections + section]`.
    fn collocation_points(&self, t: f64) -> Vec<Vector3<f64>> {
        let blades = self.blades();
        (0..self.sheets.len())
            .flat_map(|s| {
                let (k, b) = (s / blades, s % blades);
                let (sn, cs) = self.azimuth(k, b, t).sin_cos();
                let hub = self.setups[k].hub_m;
                self.lines[k].colloc_r.iter().map(move |r| hub + Vector3::new(r * cs, r * sn, 0.0)).collect::<Vec<_>>()
            })
            .collect()
    }

    /// Velocity at every collocation point per unit circulation of every bound ring,
    /// `[point][ring]` with rings indexed like the points.
    fn bound_ring_influence(&self, points: &[Vector3<f64>]) -> Vec<Vec<Vector3<f64>>> {
        let ns = self.options.sections;
        let blades = self.blades();
        let delta = vec![1.0; self.rotors()];
        let mut rings: Vec<[SegmentGeometry; 4]> = Vec::with_capacity(points.len());
        for (s, sheet) in self.sheets.iter().enumerate() {
            let k = s / blades;
            let (front, back) = (&sheet.rows[0].x, &sheet.rows[1].x);
            let bound = self.core_m(k, 0.0, &delta);
            let trail = self.core_m(k, 0.5 * self.dt_s, &delta);
            let shed = self.core_m(k, self.dt_s, &delta);
            for j in 0..ns {
                let seg = |a: Vector3<f64>, b: Vector3<f64>, core_m: f64, profile| SegmentGeometry {
                    start_m: a,
                    end_m: b,
                    core_m,
                    profile,
                };
                let outer = if j + 1 == ns { CoreProfile::Vatistas2 } else { CoreProfile::KaufmannScully };
                rings.push([
                    seg(front[j], front[j + 1], bound, CoreProfile::KaufmannScully),
                    seg(front[j + 1], back[j + 1], trail, outer),
                    seg(back[j + 1], back[j], shed, CoreProfile::KaufmannScully),
                    seg(back[j], front[j], trail, CoreProfile::KaufmannScully),
                ]);
            }
        }
        let chi: Vec<f64> = (0..rings.len()).map(|q| self.setups[q / (ns * blades)].rotor.rotation.sign()).collect();
        points
            .par_iter()
            .map(|p| rings.iter().zip(&chi).map(|(r, &c)| r.iter().map(|s| segment_velocity(p, s, c)).sum()).collect())
            .collect()
    }

    /// Blade frame at section point `x` of rotor `k`: (radial, motion direction, blade velocity).
    fn blade_frame(&self, k: usize, psi: f64, r: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let chi = self.setups[k].rotor.rotation.sign();
        let (s, c) = psi.sin_cos();
        let radial = Vector3::new(c, s, 0.0);
        let motion = Vector3::new(-s, c, 0.0) * chi;
        (radial, motion, motion * (self.omega_rad_s * r))
    }

    /// Fixed-point iteration of Γ = ½|W|c·c_l(α) with under-relaxation; returns Γ and the air
    /// velocity (free stream + induced) at every collocation point.
    fn solve_circulation(
        &mut self,
        t: f64,
        points: &[Vector3<f64>],
        fixed: &[Vector3<f64>],
        rings: &[Vec<Vector3<f64>>],
    ) -> (Vec<Vec<f64>>, Vec<Vector3<f64>>) {
        let ns = self.options.sections;
        let blades = self.blades();
        let mut gamma: Vec<f64> = self.gamma.iter().flatten().copied().collect();
        let frames: Vec<SectionFrame> = (0..points.len())
            .map(|i| {
                let (s, sec) = (i / ns, i % ns);
                let k = s / blades;
                let psi = self.azimuth(k, s % blades, t);
                let (radial, motion, v) = self.blade_frame(k, psi, self.lines[k].colloc_r[sec]);
                (k, radial, motion, v)
            })
            .collect();
        let air = |gamma: &[f64]| -> Vec<Vector3<f64>> {
            fixed
                .iter()
                .zip(rings)
                .map(|(f, row)| f + row.iter().zip(gamma).map(|(u, g)| u * *g).sum::<Vector3<f64>>())
                .collect()
        };
        let mut change = f64::INFINITY;
        let mut velocity = air(&gamma);
        for _ in 0..self.options.max_circulation_iterations {
            let target: Vec<f64> = (0..points.len())
                .map(|i| {
                    let (k, _, motion, v) = frames[i];
                    let w = velocity[i] - v;
                    let (u_t, u_p) = (-w.dot(&motion), -w.z);
                    let speed = u_t.hypot(u_p);
                    let line = &self.lines[k];
                    let sec = i % ns;
                    let c = line.polar[sec]
                        .coefficients(line.pitch_rad[sec] - u_p.atan2(u_t), speed / self.air.speed_of_sound_m_s);
                    0.5 * speed * line.chord_m[sec] * c.cl
                })
                .collect();
            let scale = target.iter().fold(1e-12f64, |m, g| m.max(g.abs()));
            change = target.iter().zip(&gamma).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale;
            let w = self.options.relaxation;
            gamma.iter_mut().zip(&target).for_each(|(g, t)| *g += w * (t - *g));
            velocity = air(&gamma);
            if change < self.options.circulation_tolerance {
                break;
            }
        }
        if change >= self.options.circulation_tolerance {
            self.circulation_failures += 1;
            self.worst_circulation_change = self.worst_circulation_change.max(change);
        }
        (gamma.chunks(ns).map(<[f64]>::to_vec).collect(), velocity)
    }

    /// Sectional and hub loads of every rotor at time `t`.
    #[allow(clippy::needless_range_loop)] // `sec` indexes six per-section arrays in step
    fn loads(&self, t: f64, points: &[Vector3<f64>], air: &[Vector3<f64>], previous: &[Vec<f64>]) -> Vec<RotorRecord> {
        let ns = self.options.sections;
        let blades = self.blades();
        let rho = self.air.density_kg_m3;
        (0..self.rotors())
            .map(|k| {
                let chi = self.setups[k].rotor.rotation.sign();
                let line = &self.lines[k];
                let hub = self.setups[k].hub_m;
                let mut rec = RotorRecord {
                    blades: Vec::with_capacity(blades),
                    force: Vector3::zeros(),
                    moment: Vector3::zeros(),
                    stalled: 0,
                    reversed: 0,
                    max_mach: 0.0,
                };
                for b in 0..blades {
                    let s = k * blades + b;
                    let psi = self.azimuth(k, b, t);
                    let mut blade = BladeRecord {
                        psi: psi.rem_euclid(TAU),
                        thrust: vec![0.0; ns],
                        drag: vec![0.0; ns],
                        inflow: vec![0.0; ns],
                    };
                    for sec in 0..ns {
                        let i = s * ns + sec;
                        let (radial, motion, v) = self.blade_frame(k, psi, line.colloc_r[sec]);
                        let w = air[i] - v;
                        let w_perp = w - radial * w.dot(&radial);
                        let speed = w_perp.norm();
                        let (u_t, u_p) = (-w.dot(&motion), -w.z);
                        let mach = speed / self.air.speed_of_sound_m_s;
                        let c = line.polar[sec].coefficients(line.pitch_rad[sec] - u_p.atan2(u_t), mach);
                        let g = self.gamma[s][sec];
                        let lift_dir = if speed > 0.0 { w.cross(&(radial * chi)) / speed } else { Vector3::z() };
                        let dgamma_dt = (g - previous[s][sec]) / self.dt_s;
                        let force = w.cross(&(radial * chi)) * (rho * g)
                            + lift_dir * (rho * line.chord_m[sec] * dgamma_dt)
                            + w_perp * (0.5 * rho * speed * line.chord_m[sec] * c.cd);
                        blade.thrust[sec] = force.z;
                        blade.drag[sec] = -force.dot(&motion);
                        blade.inflow[sec] = -(air[i] - self.free_stream_m_s).z;
                        let f = force * line.span_m[sec];
                        rec.force += f;
                        rec.moment += (points[i] - hub).cross(&f);
                        rec.stalled += usize::from(c.stalled);
                        rec.reversed += usize::from(u_t < 0.0);
                        rec.max_mach = rec.max_mach.max(mach);
                    }
                    rec.blades.push(blade);
                }
                rec
            })
            .collect()
    }

    fn record(&mut self, t: f64, record: Vec<RotorRecord>) {
        let per_rev = self.options.steps_per_revolution();
        self.time_s.push(t);
        self.thrust_history_n.push(record.iter().map(|r| r.force.z).collect());
        self.records.push_back(record);
        if self.records.len() > per_rev * self.options.load_revolutions {
            self.records.pop_front();
        }
        let full = self
            .sheets
            .iter()
            .enumerate()
            .all(|(s, sh)| sh.rows.len() - 1 + sh.far.len() >= self.lines[s / self.blades()].max_rows);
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
            warnings,
        })
    }

    /// Rotor `k`'s last `load_revolutions` revolutions on the uniform azimuth grid, blades and
    /// revolutions averaged (fewer revolutions when fewer have been simulated since the start or
    /// the last change of controls).
    fn rotor_result(&self, k: usize) -> Result<(RotorResult, Vec<AeroWarning>), VortexError> {
        let n = self.options.steps_per_revolution();
        let ns = self.options.sections;
        let blades = self.blades();
        let h = TAU / n as f64;
        let setup = &self.setups[k];
        let chi = setup.rotor.rotation.sign();
        let offset = (chi * setup.phase_rad).rem_euclid(h);
        let offset = if h - offset < 1e-9 { 0.0 } else { offset };
        let mut sums = [vec![vec![0.0; ns]; n], vec![vec![0.0; ns]; n], vec![vec![0.0; ns]; n]];
        let mut counts = vec![0usize; n];
        let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
        let (mut stalled, mut reversed, mut max_mach) = (0, 0, 0.0f64);
        for step in &self.records {
            let rec = &step[k];
            force += rec.force;
            moment += rec.moment;
            stalled += rec.stalled;
            reversed += rec.reversed;
            max_mach = max_mach.max(rec.max_mach);
            for blade in &rec.blades {
                let m = ((blade.psi - offset) / h).round() as usize % n;
                counts[m] += 1;
                for (table, values) in sums.iter_mut().zip([&blade.thrust, &blade.drag, &blade.inflow]) {
                    table[m].iter_mut().zip(values).for_each(|(sum, v)| *sum += v);
                }
            }
        }
        if counts.contains(&0) {
            return Err(VortexError::Setup("azimuth grid not covered by the averaged revolutions".into()));
        }
        for table in &mut sums {
            for (row, &c) in table.iter_mut().zip(&counts) {
                row.iter_mut().for_each(|v| *v /= c as f64);
            }
        }
        let grid = |table: &Vec<Vec<f64>>| -> Result<Vec<Vec<f64>>, VortexError> {
            if offset == 0.0 {
                return Ok(table.clone());
            }
            let knots: Vec<f64> = (0..n).map(|m| offset + m as f64 * h).collect();
            let spline = PeriodicKnots::new(&knots, TAU).map_err(|e| VortexError::Setup(e.to_string()))?;
            let mut out = vec![vec![0.0; ns]; n];
            for sec in 0..ns {
                let column: Vec<f64> = table.iter().map(|row| row[sec]).collect();
                let fit = spline.fit(&column).map_err(|e| VortexError::Setup(e.to_string()))?;
                for (j, row) in out.iter_mut().enumerate() {
                    row[sec] = fit.eval(j as f64 * h).0;
                }
            }
            Ok(out)
        };
        let steps = self.records.len() as f64;
        let (force, moment) = (force / steps, moment / steps);
        let torque = -chi * moment.z;
        let hub = HubLoads {
            thrust_n: force.z,
            h_force_n: -force.x,
            y_force_n: force.y,
            torque_nm: torque,
            power_w: torque * self.omega_rad_s,
            roll_moment_nm: moment.x,
            pitch_moment_nm: moment.y,
        };
        let line = &self.lines[k];
        let rotor = &setup.rotor;
        let total = self.records.len() * ns * blades;
        let mut warnings = Vec::new();
        if stalled > 0 {
            warnings.push(AeroWarning::Stall {
                elements: stalled,
                total,
                min_r_over_radius: line.colloc_r[0] / rotor.radius_m,
                max_r_over_radius: line.colloc_r[ns - 1] / rotor.radius_m,
            });
        }
        if reversed > 0 {
            warnings.push(AeroWarning::ReverseFlow { elements: reversed, total });
        }
        if max_mach > 0.8 {
            warnings.push(AeroWarning::HighMach { max_mach });
        }
        let loads = BladeLoads {
            blade_count: blades,
            rotation: rotor.rotation,
            omega_rad_s: self.omega_rad_s,
            radius_m: rotor.radius_m,
            section_radius_m: line.colloc_r.clone(),
            section_span_m: line.span_m.clone(),
            section_chord_m: line.chord_m.clone(),
            section_area_m2: line.area_m2.clone(),
            azimuth_deg: (0..n).map(|j| j as f64 * 360.0 / n as f64).collect(),
            thrust_per_span_n_m: grid(&sums[0])?,
            drag_per_span_n_m: grid(&sums[1])?,
            hub,
            warnings: warnings.clone(),
        };
        Ok((RotorResult { loads, induced_inflow_m_s: grid(&sums[2])? }, warnings))
    }

    /// The tip-vortex path of every blade, `[rotor · blades + blade]`, from the blade tip to the
    /// oldest wake row: the sheet's outermost trailer, then the rolled-up tip vortex [m].
    pub fn tip_vortices(&self) -> Vec<Vec<Vector3<f64>>> {
        let ns = self.options.sections;
        self.sheets
            .iter()
            .map(|s| s.rows.iter().map(|row| row.x[ns]).chain(s.far.iter().map(|row| row.x[1])).collect())
            .collect()
    }

    /// Every bound and wake segment with its circulation, for output.
    pub fn segment_list(&self) -> Vec<WakeSegment> {
        let (geometry, elements) = self.segments();
        let strengths = self.strengths(&elements, false);
        let blades = self.blades();
        geometry
            .iter()
            .zip(&elements)
            .zip(strengths)
            .map(|((g, e), circulation_m2_s)| {
                let (sheet, kind) = match *e {
                    Element::Span { sheet, row, .. } => {
                        (sheet, if row == 0 { SegmentKind::Bound } else { SegmentKind::Shed })
                    }
                    Element::Trail { sheet, .. } | Element::FarTrail { sheet, .. } => (sheet, SegmentKind::Trailed),
                    Element::FarOpen { sheet } | Element::FarSpan { sheet, .. } => (sheet, SegmentKind::Shed),
                };
                WakeSegment {
                    start_m: g.start_m,
                    end_m: g.end_m,
                    circulation_m2_s,
                    core_m: g.core_m,
                    rotor: sheet / blades,
                    kind,
                }
            })
            .collect()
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

fn line_geometry(setup: &RotorSetup, options: &VortexOptions, nu_m2_s: f64, max_age_steps: f64) -> LineGeometry {
    let rotor = &setup.rotor;
    let radius = rotor.radius_m;
    let root = rotor.root_cutout;
    let ns = options.sections;
    // Cosine spacing: fine panels at root and tip, where Γ changes fastest.
    let at = |x: f64| radius * (root + (1.0 - root) * 0.5 * (1.0 - (PI * x / ns as f64).cos()));
    let node_r: Vec<f64> = (0..=ns).map(|j| at(j as f64)).collect();
    let colloc_r: Vec<f64> = (0..ns).map(|i| at(i as f64 + 0.5)).collect();
    let span_m: Vec<f64> = node_r.windows(2).map(|w| w[1] - w[0]).collect();
    let chord_m: Vec<f64> = colloc_r.iter().map(|r| rotor.blade.chord_over_radius(r / radius) * radius).collect();
    let alpha0 = rotor.blade.section(1.0).zero_lift_angle_rad();
    let polar = colloc_r
        .iter()
        .zip(&chord_m)
        .map(|(r, c)| {
            let reynolds = rotor.omega_rad_s * r * c / nu_m2_s;
            options.polar.section(reynolds, rotor.blade.section(r / radius).thickness_ratio, alpha0)
        })
        .collect();
    LineGeometry {
        area_m2: colloc_r.iter().zip(&chord_m).map(|(r, c)| rotor.blade.section(r / radius).area_m2(*c)).collect(),
        pitch_rad: colloc_r.iter().map(|r| rotor.pitch_rad(r / radius)).collect(),
        core0_m: options.core_over_chord75 * rotor.blade.chord_over_radius(0.75) * radius,
        max_rows: (max_age_steps.ceil() as usize).max(2),
        near_rows: ((options.near_wake_deg / options.step_deg).ceil() as usize).max(1),
        node_r,
        colloc_r,
        span_m,
        chord_m,
        polar,
    }
}

/// The full simulation as a `RotorModel`: one isolated rotor at the hub, impulsively started and
/// run to periodicity (or its budget, then with a warning). Slow; for trims that want it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VortexModel {
    /// Settings of every simulation it runs.
    pub options: VortexOptions,
}

impl RotorModel for VortexModel {
    fn solve(&self, rotor: &Rotor, op: &OperatingPoint) -> Result<BladeLoads, AeroError> {
        let setup = RotorSetup { rotor: rotor.clone(), hub_m: Vector3::zeros(), phase_rad: 0.0 };
        let to_aero = |e: VortexError| match e {
            VortexError::Aero(a) => a,
            VortexError::Options { what, value, range } => AeroError::Options { what, value, range },
            other => AeroError::Simulation(other.to_string()),
        };
        let mut sim = Simulation::new(vec![setup], op.air, free_stream(op), self.options).map_err(to_aero)?;
        let outcome = sim.run(&|_, _| {}).map_err(to_aero)?;
        let mut loads = outcome.rotors[0].loads.clone();
        if let SimulationEnd::Budget { revolutions, change } | SimulationEnd::Stopped { revolutions, change } =
            outcome.termination
        {
            loads.warnings.push(AeroWarning::NotPeriodic { revolutions, change });
        }
        Ok(loads)
    }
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
}
