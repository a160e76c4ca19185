//! The lifting lines: blade geometry and sections, the circulation solve at the collocation
//! points and the sectional and hub loads of every step.

use super::*;

/// Per-rotor constants of the lifting lines.
#[derive(Debug, Clone)]
pub(super) struct LineGeometry {
    /// Radii of the bound-vortex end points, root to tip [m].
    pub(super) node_r: Vec<f64>,
    /// Radii of the collocation points [m].
    pub(super) colloc_r: Vec<f64>,
    pub(super) span_m: Vec<f64>,
    pub(super) chord_m: Vec<f64>,
    pub(super) area_m2: Vec<f64>,
    /// Pitch of each section: twist, offset and collective [rad].
    pub(super) pitch_rad: Vec<f64>,
    pub(super) polar: Vec<SectionPolar>,
    /// Initial core radius [m].
    pub(super) core0_m: f64,
    /// Panel rows kept in the wake (its age limit over the time step).
    pub(super) max_rows: usize,
    /// Panel rows of the near-wake sheet; older rows are rolled up (`FarWake`).
    pub(super) near_rows: usize,
    /// Rolled-up rows kept as filaments; older ones become particles (`usize::MAX` with
    /// `WakeModel::Filaments`).
    pub(super) filament_far_rows: usize,
}

pub(super) fn line_geometry(
    setup: &RotorSetup,
    options: &VortexOptions,
    nu_m2_s: f64,
    max_age_steps: f64,
) -> LineGeometry {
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
    let near_rows = ((options.near_wake_deg / options.step_deg).ceil() as usize).max(1);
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
        near_rows,
        filament_far_rows: match options.wake {
            WakeModel::Filaments => usize::MAX,
            WakeModel::Particles => {
                let rows = (options.conversion_revolutions * options.steps_per_revolution() as f64).round() as usize;
                rows.saturating_sub(near_rows).max(2)
            }
        },
        node_r,
        colloc_r,
        span_m,
        chord_m,
        polar,
    }
}

/// Rotor index, radial unit vector, unit direction of blade motion, blade velocity of a section.
pub(super) type SectionFrame = (usize, Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// Loads of one blade at one step.
#[derive(Debug, Clone)]
pub(super) struct BladeRecord {
    /// Azimuth position in [0, 2π) [rad].
    pub(super) psi: f64,
    pub(super) thrust: Vec<f64>,
    pub(super) drag: Vec<f64>,
    pub(super) inflow: Vec<f64>,
}

#[derive(Debug, Clone)]
pub(super) struct RotorRecord {
    pub(super) blades: Vec<BladeRecord>,
    /// Force of the air on all blades, body frame [N].
    pub(super) force: Vector3<f64>,
    /// Its moment about the hub [N·m].
    pub(super) moment: Vector3<f64>,
    pub(super) stalled: usize,
    pub(super) reversed: usize,
    pub(super) max_mach: f64,
}

impl Simulation {
    pub(super) fn line_nodes(&self, k: usize, b: usize, t: f64) -> Vec<Vector3<f64>> {
        let (s, c) = self.azimuth(k, b, t).sin_cos();
        let hub = self.setups[k].hub_m;
        self.lines[k].node_r.iter().map(|r| hub + Vector3::new(r * c, r * s, 0.0)).collect()
    }

    /// Collocation points of every section, `[(rotor · blades + blade) · sections + section]`.
    pub(super) fn collocation_points(&self, t: f64) -> Vec<Vector3<f64>> {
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

    /// Blade frame at section point `x` of rotor `k`: (radial, motion direction, blade velocity).
    pub(super) fn blade_frame(&self, k: usize, psi: f64, r: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let chi = self.setups[k].rotor.rotation.sign();
        let (s, c) = psi.sin_cos();
        let radial = Vector3::new(c, s, 0.0);
        let motion = Vector3::new(-s, c, 0.0) * chi;
        (radial, motion, motion * (self.omega_rad_s * r))
    }

    /// Fixed-point iteration of Γ = ½|W|c·c_l(α) with under-relaxation; returns Γ and the air
    /// velocity (free stream + induced) at every collocation point.
    pub(super) fn solve_circulation(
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
    pub(super) fn loads(
        &self,
        t: f64,
        points: &[Vector3<f64>],
        air: &[Vector3<f64>],
        previous: &[Vec<f64>],
    ) -> Vec<RotorRecord> {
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
}
