//! Phase-locked averaging: the last revolutions' records on the uniform azimuth grid, blades and
//! revolutions averaged, as the `BladeLoads` the acoustic solver takes.

use super::*;

impl Simulation {
    /// Rotor `k`'s last `load_revolutions` revolutions on the uniform azimuth grid, blades and
    /// revolutions averaged (fewer revolutions when fewer have been simulated since the start or
    /// the last change of controls).
    pub(super) fn rotor_result(&self, k: usize) -> Result<(RotorResult, Vec<AeroWarning>), VortexError> {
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
            annulus_inflow_m_s: Vec::new(),
            warnings: warnings.clone(),
        };
        Ok((RotorResult { loads, induced_inflow_m_s: grid(&sums[2])? }, warnings))
    }
}
