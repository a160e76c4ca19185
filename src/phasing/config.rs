//! A configuration ready for phasing: every rotor's isolated solution, where it sits, the air;
//! its rotor fields on grids, built once and cached.

use super::PhasingError;
use super::field::{FieldOptions, Placement, RotorField, kept_mean_square, medium_of, place};
use super::propagate::{Paths, Propagation, Receiver, ground_problem, received};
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
    /// Absorption and ground between the rotors and the observers of every grid without panels
    /// (a hemisphere for sound power stays free field: the power is the source's).
    pub propagation: Propagation,
}

impl Configuration {
    /// Trims `case` with `model` (rigs: fixed pitch) and solves every rotor at the trim state.
    pub fn from_case<M: RotorModel>(case: &Case, model: &M) -> Result<(Configuration, TrimResult), TrimError> {
        let trim = case.trim(model)?;
        let loads = case.rotor_loads(model, &trim)?;
        let placement = Placement::for_case(case, &trim);
        Ok((Configuration { loads, placement, medium: medium_of(case), propagation: case.propagation }, trim))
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
        let free = RotorField::compute(&rotor, grid, velocity, self.medium, options)?;
        let field = if self.propagation.is_free_field() || grid.panels.is_some() {
            free
        } else {
            let paths = Paths {
                hub_m: rotor.motion.hub_m,
                points_m: &grid.points_m,
                velocity_m_s: velocity,
                medium: self.medium,
                receiver: Receiver::WithVehicle,
                a_weighted: false,
            };
            received_field(&rotor, grid, free, &paths, &self.propagation, options)?
        };
        let field = Arc::new(field);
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
        if !self.propagation.is_free_field() {
            serde_json::to_string(&self.propagation).expect("plain data serialises").hash(&mut h);
        }
        h.finish()
    }
}

/// `free`, the rotor's free field on `grid`, as received through `propagation`: the image field on
/// the mirrored points is one more FW-H solve (none when every point lies on the ground, where the
/// image path is the direct one).
pub fn received_field(
    rotor: &crate::acoustics::CompactRotor,
    grid: &ObserverGrid,
    free: RotorField,
    paths: &Paths,
    propagation: &Propagation,
    options: FieldOptions,
) -> Result<RotorField, PhasingError> {
    let image = match propagation.ground {
        None => None,
        Some(ground) => {
            if let Some(problem) = ground_problem(&ground, &grid.points_m, paths.velocity_m_s) {
                return Err(PhasingError::Options(problem));
            }
            let mirrored: Vec<_> = grid.points_m.iter().map(|&p| ground.mirror(p)).collect();
            if mirrored == grid.points_m {
                Some(free.clone())
            } else {
                let image_grid = ObserverGrid {
                    name: format!("{}_image", grid.name),
                    points_m: mirrored,
                    panels: None,
                    angles_deg: None,
                };
                Some(RotorField::compute(rotor, &image_grid, paths.velocity_m_s, paths.medium, options)?)
            }
        }
    };
    Ok(received(&free, image.as_ref(), paths, propagation))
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
