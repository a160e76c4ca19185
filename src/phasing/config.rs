//! A configuration ready for phasing: every rotor's isolated solution, where it sits, the air;
//! its rotor fields on grids, built once and cached.

use super::PhasingError;
use super::field::{FieldOptions, Placement, RotorField, kept_mean_square, medium_of, place};
use crate::acoustics::{Medium, ObserverGrid};
use crate::aero::{BladeLoads, RotorModel};
use crate::case::vehicle::Case;
use crate::trim::{TrimError, TrimResult};
use std::collections::HashMap;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::sync::{Arc, Mutex};

/// Isolated-rotor solutions placed on a vehicle (or rig), in rotor order.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// Each rotor's solution at its trim state, in rotor order.
    pub loads: Vec<BladeLoads>,
    /// Hubs, attitude and flight speed the solutions are placed with.
    pub placement: Placement,
    /// Air the sound travels through.
    pub medium: Medium,
}

impl Configuration {
    /// Trims `case` with `model` (rigs: fixed pitch) and solves every rotor at the trim state.
    pub fn from_case<M: RotorModel>(case: &Case, model: &M) -> Result<(Configuration, TrimResult), TrimError> {
        let trim = case.trim(model)?;
        let loads = case.rotor_loads(model, &trim)?;
        let placement = Placement::for_case(case, &trim);
        Ok((Configuration { loads, placement, medium: medium_of(case) }, trim))
    }

    /// Number of rotors.
    pub fn rotors(&self) -> usize {
        self.loads.len()
    }

    /// Blades per rotor (of the first rotor; 0 without rotors).
    pub fn blades(&self) -> usize {
        self.loads.first().map_or(0, |l| l.blade_count)
    }

    /// Rotor k's field on `grid`, from `cache` when it was built before.
    pub fn field(
        &self,
        k: usize,
        grid: &ObserverGrid,
        options: FieldOptions,
        cache: &FieldCache,
    ) -> Result<Arc<RotorField>, PhasingError> {
        let key = self.field_key(k, grid, options);
        if let Some(hit) = cache.get(key) {
            return Ok(hit);
        }
        let velocity = self.placement.velocity_m_s();
        let rotor = place(&self.loads[k], &self.placement.hubs[k], &self.placement.body_axes(), velocity, 0.0);
        let field = Arc::new(RotorField::compute(&rotor, grid, velocity, self.medium, options)?);
        cache.insert(key, field.clone());
        Ok(field)
    }

    /// Every rotor's field on `grid`; `progress(done, total)` after each.
    pub fn fields(
        &self,
        grid: &ObserverGrid,
        options: FieldOptions,
        cache: &FieldCache,
        progress: &dyn Fn(usize, usize),
    ) -> Result<Vec<Arc<RotorField>>, PhasingError> {
        (0..self.rotors())
            .map(|k| {
                let f = self.field(k, grid, options, cache);
                progress(k + 1, self.rotors());
                f
            })
            .collect()
    }

    /// Identity of rotor k's field: its solution, placement, air, grid points and resolution.
    fn field_key(&self, k: usize, grid: &ObserverGrid, options: FieldOptions) -> u64 {
        let mut h = DefaultHasher::new();
        let bits = |h: &mut DefaultHasher, v: f64| v.to_bits().hash(h);
        let l = &self.loads[k];
        (l.blade_count, l.rotation, l.azimuth_deg.len(), l.section_radius_m.len()).hash(&mut h);
        for v in [l.omega_rad_s, l.radius_m]
            .iter()
            .chain(&l.section_radius_m)
            .chain(&l.section_span_m)
            .chain(&l.section_area_m2)
            .chain(&l.azimuth_deg)
            .chain(l.thrust_per_span_n_m.iter().flatten())
            .chain(l.drag_per_span_n_m.iter().flatten())
        {
            bits(&mut h, *v);
        }
        let hub = &self.placement.hubs[k];
        (hub.number, hub.rotation).hash(&mut h);
        for v in [
            hub.position_m.x,
            hub.position_m.y,
            hub.position_m.z,
            self.placement.pitch_attitude_rad,
            self.placement.speed_m_s,
            self.placement.flight_path_angle_rad,
            self.placement.bank_angle_rad,
            self.placement.sideslip_rad,
            self.placement.roll_attitude_rad,
            self.medium.density_kg_m3,
            self.medium.speed_of_sound_m_s,
        ] {
            bits(&mut h, v);
        }
        grid.name.hash(&mut h);
        for p in &grid.points_m {
            p.iter().for_each(|&v| bits(&mut h, v));
        }
        (options.bpf_harmonics, options.samples_per_revolution).hash(&mut h);
        h.finish()
    }
}

/// Rotor fields already built, shared between evaluations and threads.
#[derive(Debug, Default)]
pub struct FieldCache {
    fields: Mutex<HashMap<u64, Arc<RotorField>>>,
}

impl FieldCache {
    fn get(&self, key: u64) -> Option<Arc<RotorField>> {
        self.fields.lock().expect("cache lock").get(&key).cloned()
    }

    fn insert(&self, key: u64, field: Arc<RotorField>) {
        self.fields.lock().expect("cache lock").insert(key, field);
    }

    /// Number of fields held.
    pub fn len(&self) -> usize {
        self.fields.lock().expect("cache lock").len()
    }

    /// Whether no field is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Configuration {
    /// Cross-check path: the time-domain FW-H of the assembled configuration with its blades
    /// phased by ΔΨ [rad], reduced to the mean square of the same kept orders as the fields
    /// [Pa² per observer]. Costs a full FW-H run; the evaluator gives the same by phase factors.
    pub fn direct_mean_square(
        &self,
        grid: &ObserverGrid,
        phases_rad: &[f64],
        options: FieldOptions,
    ) -> Result<Vec<f64>, PhasingError> {
        if phases_rad.len() != self.rotors() {
            return Err(PhasingError::Phases(format!("{} phases for {} rotors", phases_rad.len(), self.rotors())));
        }
        let p = &self.placement;
        let velocity = p.velocity_m_s();
        let axes = p.body_axes();
        let rotors = self
            .loads
            .iter()
            .zip(&p.hubs)
            .zip(phases_rad)
            .map(|((l, hub), &phase)| place(l, hub, &axes, velocity, phase))
            .collect();
        let problem = crate::acoustics::FwhProblem {
            medium: self.medium,
            rotors,
            observers: super::field::observers(grid, velocity),
            source_samples_per_revolution: options.samples_per_revolution,
            observer_time: None,
        };
        let orders: Vec<usize> = (1..=options.bpf_harmonics).map(|m| m * self.blades()).collect();
        Ok(crate::acoustics::solve(&problem)?
            .iter()
            .map(|s| {
                kept_mean_square(&s.harmonics.as_ref().expect("observers move with the hubs: periodic").total, &orders)
            })
            .collect())
    }
}
