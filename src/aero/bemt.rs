//! Blade-element momentum theory for an isolated rigid rotor in any steady flight condition.
//!
//! Each blade element sees U_T = Ω·r + χ·(−V_x·sin ψ + V_y·cos ψ) in the disc plane and
//! U_P = V_z + Δv + v(r, ψ) through it (`inflow`; Δv is the uniform inflow from other rotors' wakes,
//! `interference`, and counts as onset flow in the momentum balance too); the section polar
//! (`polar`) gives lift and drag normal and parallel to the local flow, resolved here into thrust
//! and in-plane drag. The radial flow
//! component is ignored (independence principle for yawed flow). Blades are rigid and do not flap.
//!
//! # Reference
//! Leishman, *Principles of Helicopter Aerodynamics* 2nd ed. (2006), §3.5 (BEMT), §5.2 (blade
//! element in forward flight); Johnson, *Rotorcraft Aeromechanics* (2013), §4.1.

use super::inflow::{momentum_thrust_per_span, pitt_peters_kx, prandtl_loss, solve_decreasing};
use super::polar::{PolarOptions, SectionPolar, kinematic_viscosity_m2_s};
use super::{AeroError, AeroWarning, BladeLoads, HubLoads, OperatingPoint, RotorModel};
use crate::geometry::Rotor;
use std::f64::consts::TAU;

/// Resolution and sub-models of the BEMT solve.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BemtOptions {
    /// Radial sections, equal span from the root cut-out to the tip (default 20; the thesis mesh
    /// had 16) [-].
    pub sections: usize,
    /// Azimuth steps per revolution, a multiple of the blade count (default 180, i.e. the thesis'
    /// 2° time step) [-].
    pub azimuth_steps: usize,
    /// Apply the Prandtl tip and root loss (default true).
    pub tip_loss: bool,
    /// First-harmonic inflow model in edgewise flight (default Pitt–Peters).
    pub skew: SkewModel,
    /// Constants of the section polar.
    pub polar: PolarOptions,
}

impl Default for BemtOptions {
    fn default() -> Self {
        BemtOptions {
            sections: 20,
            azimuth_steps: 180,
            tip_loss: true,
            skew: SkewModel::PittPeters,
            polar: PolarOptions::default(),
        }
    }
}

/// First-harmonic (skewed-wake) inflow model.
///
/// # Reference
/// Pitt & Peters, Vertica 5 (1981) 21–34 (k_x = 15π/32·tan(χ/2), k_y = 0); Drees, J. Helicopter
/// Assoc. GB 3 (1949) 79–104 (k_x = 4/3·(1 − cos χ − 1.8μ²)/sin χ, k_y = −2μ); both as given by
/// Leishman, *Principles of Helicopter Aerodynamics* §10.1.3, table 10.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SkewModel {
    /// Uniform in azimuth (momentum mean per annulus only).
    None,
    /// Pitt–Peters: longitudinal gradient k_x = 15π/32·tan(χ/2), no lateral one.
    PittPeters,
    /// Drees: k_x = 4/3·(1 − cos χ − 1.8μ²)/sin χ, lateral k_y = −2μ.
    Drees,
}

impl SkewModel {
    /// (k_x, k_y) at advance ratio `mu` and total inflow ratio `lambda` (both over Ω·R).
    pub fn gradients(self, mu: f64, lambda: f64) -> (f64, f64) {
        match self {
            SkewModel::None => (0.0, 0.0),
            SkewModel::PittPeters => (pitt_peters_kx(mu, lambda), 0.0),
            SkewModel::Drees => {
                let chi = mu.abs().atan2(lambda.max(0.0)).min(std::f64::consts::FRAC_PI_2);
                let kx = if chi.sin() < 1e-9 {
                    0.0
                } else {
                    (4.0 / 3.0 * (1.0 - chi.cos() - 1.8 * mu * mu) / chi.sin()).max(0.0)
                };
                (kx, -2.0 * mu.abs())
            }
        }
    }
}

/// The BEMT rotor model with its options.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bemt {
    /// Resolution and sub-models of every solve.
    pub options: BemtOptions,
}

impl RotorModel for Bemt {
    fn solve(&self, rotor: &Rotor, op: &OperatingPoint) -> Result<BladeLoads, AeroError> {
        solve(rotor, op, &self.options)
    }
}

/// Per-section constants of a solve.
struct Section {
    r_m: f64,
    r_bar: f64,
    span_m: f64,
    chord_m: f64,
    pitch_rad: f64,
    polar: SectionPolar,
}

/// Everything an element evaluation needs besides the section and the inflow.
struct Flow {
    rho: f64,
    speed_of_sound: f64,
    omega: f64,
    /// χ·(−V_x·sin ψ_j + V_y·cos ψ_j) per azimuth step [m/s].
    in_plane: Vec<f64>,
    /// cos(ψ_j − β): shape of the longitudinal skew harmonic per azimuth step [-].
    skew_cos: Vec<f64>,
    /// χ·sin(ψ_j − β): shape of the lateral skew harmonic per azimuth step [-].
    skew_sin: Vec<f64>,
    /// Axial onset speed through the disc: climb V_z plus the interference inflow [m/s].
    v_z: f64,
}

/// One element's loads per unit span [N/m] and flags.
struct Element {
    thrust: f64,
    drag: f64,
    stalled: bool,
    reversed: bool,
    mach: f64,
}

fn element(s: &Section, flow: &Flow, j: usize, u_p: f64) -> Element {
    let u_t = flow.omega * s.r_m + flow.in_plane[j];
    let u2 = u_t * u_t + u_p * u_p;
    let u = u2.sqrt();
    let phi = u_p.atan2(u_t);
    let mach = u / flow.speed_of_sound;
    let c = s.polar.coefficients(s.pitch_rad - phi, mach);
    // L ⊥ and D ∥ to the local flow; cos φ = U_T/U, sin φ = U_P/U.
    let k = 0.5 * flow.rho * u * s.chord_m;
    Element {
        thrust: k * (c.cl * u_t - c.cd * u_p),
        drag: k * (c.cl * u_p + c.cd * u_t),
        stalled: c.stalled,
        reversed: u_t < 0.0,
        mach,
    }
}

/// Solve `rotor` at `op`: inflow, sectional loads over one revolution and hub loads.
pub fn solve(rotor: &Rotor, op: &OperatingPoint, opts: &BemtOptions) -> Result<BladeLoads, AeroError> {
    validate(rotor, op, opts)?;
    let air = op.air;
    let omega = rotor.omega_rad_s;
    let radius = rotor.radius_m;
    let tip_speed = omega * radius;
    let chi = rotor.rotation.sign();
    let nb = rotor.blade_count;
    let n_az = opts.azimuth_steps;
    let nu = kinematic_viscosity_m2_s(air.temperature_k, air.density_kg_m3);
    // One camber family along the blade, and thin-airfoil α_L0 ignores thickness: one value.
    let alpha0 = rotor.blade.section(1.0).zero_lift_angle_rad();

    let root = rotor.root_cutout;
    let dr_bar = (1.0 - root) / opts.sections as f64;
    let sections: Vec<Section> = (0..opts.sections)
        .map(|i| {
            let r_bar = root + (i as f64 + 0.5) * dr_bar;
            let chord_m = rotor.blade.chord_over_radius(r_bar) * radius;
            let naca = rotor.blade.section(r_bar);
            let reynolds = omega * r_bar * radius * chord_m / nu;
            Section {
                r_m: r_bar * radius,
                r_bar,
                span_m: dr_bar * radius,
                chord_m,
                pitch_rad: rotor.pitch_rad(r_bar),
                polar: opts.polar.section(reynolds, naca.thickness_ratio, alpha0),
            }
        })
        .collect();

    let v = op.hub_velocity_m_s;
    let v_par = (v.x * v.x + v.y * v.y).sqrt();
    let beta = v.y.atan2(v.x);
    let psi: Vec<f64> = (0..n_az).map(|j| TAU * j as f64 / n_az as f64).collect();
    let flow = Flow {
        rho: air.density_kg_m3,
        speed_of_sound: air.speed_of_sound_m_s,
        omega,
        in_plane: psi.iter().map(|p| chi * (-v.x * p.sin() + v.y * p.cos())).collect(),
        skew_cos: psi.iter().map(|p| (p - beta).cos()).collect(),
        skew_sin: psi.iter().map(|p| chi * (p - beta).sin()).collect(),
        v_z: v.z + op.interference_inflow_m_s,
    };

    // Skew part of the induced velocity at (section s, step j): the element sees
    // v₀ − r/R·(h_x·cos(ψ−β) + h_y·χ·sin(ψ−β)).
    let skew_at = |s: &Section, j: usize, h: (f64, f64)| s.r_bar * (h.0 * flow.skew_cos[j] + h.1 * flow.skew_sin[j]);
    // Annulus thrust of all blades from the elements, averaged over the azimuth [N/m].
    let annulus_thrust = |s: &Section, v0: f64, harmonic: (f64, f64)| {
        let sum: f64 = (0..n_az)
            .map(|j| {
                let u_p = flow.v_z + v0 - skew_at(s, j, harmonic);
                element(s, &flow, j, u_p).thrust
            })
            .sum();
        nb as f64 * sum / n_az as f64
    };
    let loss = |s: &Section, v0: f64| {
        if !opts.tip_loss {
            return 1.0;
        }
        let u_p = flow.v_z + v0;
        let sin_phi = u_p / (u_p * u_p + (omega * s.r_m).powi(2)).sqrt();
        prandtl_loss(nb, s.r_bar, root, sin_phi)
    };

    // Mean inflow per annulus, iterated with the skew harmonic amplitudes k·v̄ until they settle.
    let mu = v_par / tip_speed;
    let mut induced = vec![0.05 * tip_speed; sections.len()];
    let mut harmonic = (0.0, 0.0);
    let max_passes = 30;
    let mut passes = 0;
    loop {
        for (i, s) in sections.iter().enumerate() {
            let h = |v0: f64| {
                annulus_thrust(s, v0, harmonic)
                    - momentum_thrust_per_span(flow.rho, s.r_m, loss(s, v0), v0, v_par, flow.v_z)
            };
            let step = 0.1 * induced[i].abs() + 1e-3 * tip_speed;
            induced[i] = solve_decreasing(h, induced[i], step, 1e-9 * tip_speed, 4.0 * tip_speed, 200)
                .ok_or(AeroError::InflowNotConverged { section: i, r_over_radius: s.r_bar })?;
        }
        passes += 1;
        if opts.skew == SkewModel::None || mu == 0.0 {
            break;
        }
        let weight: f64 = sections.iter().map(|s| s.r_bar).sum();
        let mean: f64 = sections.iter().zip(&induced).map(|(s, v0)| s.r_bar * v0).sum::<f64>() / weight;
        let (kx, ky) = opts.skew.gradients(mu, (flow.v_z + mean) / tip_speed);
        // In the usual helicopter azimuth ψ_s (from downstream, in the rotation sense)
        // v = v̄(1 + k_x r cos ψ_s + k_y r sin ψ_s); here cos ψ_s = −cos(ψ−β), sin ψ_s = −χ sin(ψ−β).
        let next = (kx * mean, ky * mean);
        let change = (next.0 - harmonic.0).abs().max((next.1 - harmonic.1).abs());
        harmonic = next;
        if change < 1e-9 * tip_speed {
            break;
        }
        if passes >= max_passes {
            return Err(AeroError::SkewNotConverged { iterations: passes });
        }
    }

    // Sectional loads around the azimuth and their hub resultants.
    let total = n_az * sections.len();
    let mut thrust_table = vec![vec![0.0; sections.len()]; n_az];
    let mut drag_table = vec![vec![0.0; sections.len()]; n_az];
    let mut hub = HubLoads::default();
    let (mut stalled, mut reversed, mut max_mach) = (0usize, 0usize, 0.0f64);
    let (mut stall_min, mut stall_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for j in 0..n_az {
        let (sp, cp) = psi[j].sin_cos();
        for (i, s) in sections.iter().enumerate() {
            let u_p = flow.v_z + induced[i] - skew_at(s, j, harmonic);
            let e = element(s, &flow, j, u_p);
            thrust_table[j][i] = e.thrust;
            drag_table[j][i] = e.drag;
            let (dt, dd) = (e.thrust * s.span_m, e.drag * s.span_m);
            hub.thrust_n += dt;
            hub.torque_nm += dd * s.r_m;
            // Drag acts along −(direction of motion) = −χ(−sin ψ, cos ψ).
            hub.h_force_n -= chi * dd * sp;
            hub.y_force_n -= chi * dd * cp;
            hub.roll_moment_nm += dt * s.r_m * sp;
            hub.pitch_moment_nm -= dt * s.r_m * cp;
            if e.stalled {
                stalled += 1;
                stall_min = stall_min.min(s.r_bar);
                stall_max = stall_max.max(s.r_bar);
            }
            reversed += e.reversed as usize;
            max_mach = max_mach.max(e.mach);
        }
    }
    // Blades identical and the grid invariant under a 360°/N_b shift: the blade sum's mean is N_b
    // times one blade's azimuth mean.
    let scale = nb as f64 / n_az as f64;
    hub.thrust_n *= scale;
    hub.torque_nm *= scale;
    hub.h_force_n *= scale;
    hub.y_force_n *= scale;
    hub.roll_moment_nm *= scale;
    hub.pitch_moment_nm *= scale;
    hub.power_w = hub.torque_nm * omega;

    let mut warnings = Vec::new();
    if stalled > 0 {
        warnings.push(AeroWarning::Stall {
            elements: stalled,
            total,
            min_r_over_radius: stall_min,
            max_r_over_radius: stall_max,
        });
    }
    if reversed > 0 {
        warnings.push(AeroWarning::ReverseFlow { elements: reversed, total });
    }
    if max_mach > 0.8 {
        warnings.push(AeroWarning::HighMach { max_mach });
    }
    let v_hover = (hub.thrust_n.abs() / (2.0 * flow.rho * rotor.disc_area_m2())).sqrt();
    if flow.v_z < 0.0 && -flow.v_z < 2.0 * v_hover && mu < 0.1 {
        warnings.push(AeroWarning::VortexRingState { descent_m_s: -flow.v_z, induced_velocity_m_s: v_hover });
    }

    Ok(BladeLoads {
        blade_count: nb,
        rotation: rotor.rotation,
        omega_rad_s: omega,
        radius_m: radius,
        section_radius_m: sections.iter().map(|s| s.r_m).collect(),
        section_span_m: sections.iter().map(|s| s.span_m).collect(),
        section_chord_m: sections.iter().map(|s| s.chord_m).collect(),
        section_area_m2: sections.iter().map(|s| rotor.blade.section(s.r_bar).area_m2(s.chord_m)).collect(),
        azimuth_deg: psi.iter().map(|p| p.to_degrees()).collect(),
        thrust_per_span_n_m: thrust_table,
        drag_per_span_n_m: drag_table,
        hub,
        annulus_inflow_m_s: induced,
        warnings,
    })
}

fn validate(rotor: &Rotor, op: &OperatingPoint, opts: &BemtOptions) -> Result<(), AeroError> {
    if !(4..=400).contains(&opts.sections) {
        return Err(AeroError::Options { what: "sections", value: opts.sections as f64, range: "4 to 400" });
    }
    if opts.azimuth_steps < 8 || opts.azimuth_steps > 7200 || !opts.azimuth_steps.is_multiple_of(rotor.blade_count) {
        return Err(AeroError::Options {
            what: "azimuth steps",
            value: opts.azimuth_steps as f64,
            range: "8 to 7200, a multiple of the blade count",
        });
    }
    opts.polar.validate()?;
    let air = op.air;
    for (what, value) in [
        ("density [kg/m³]", air.density_kg_m3),
        ("speed of sound [m/s]", air.speed_of_sound_m_s),
        ("temperature [K]", air.temperature_k),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(AeroError::OperatingPoint { what, value });
        }
    }
    let tip = rotor.tip_speed_m_s();
    for (what, value) in [
        ("hub velocity x [m/s]", op.hub_velocity_m_s.x),
        ("hub velocity y [m/s]", op.hub_velocity_m_s.y),
        ("hub velocity z [m/s]", op.hub_velocity_m_s.z),
        ("interference inflow [m/s]", op.interference_inflow_m_s),
    ] {
        // Beyond the tip speed the rotor is no longer a lifting rotor this model describes.
        if !(value.is_finite() && value.abs() <= tip) {
            return Err(AeroError::OperatingPoint { what, value });
        }
    }
    if !rotor.collective_rad.is_finite() || rotor.collective_rad.abs() > 1.0 {
        return Err(AeroError::OperatingPoint { what: "collective [rad]", value: rotor.collective_rad });
    }
    Ok(())
}
