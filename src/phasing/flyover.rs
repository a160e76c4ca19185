//! A straight level pass over microphones fixed on the ground: the received level's time history at
//! every microphone, LAmax, SEL and the 10 dB-down duration, with constant phases or a phase
//! schedule along the path, and the schedule that minimises the mean SEL over a fixed ground area.
//!
//! In steady flight the field is frozen in the vehicle frame, so a microphone at reception time t
//! hears the co-moving field at its position relative to the vehicle then, X = x_mic − x_v(t); only
//! the frequency it receives differs (f/(1 − M·cos θ), θ from the velocity to the emission ray),
//! which sets the A-weighting, the absorption and the ground's reflection of each harmonic. With the
//! microphones on a lattice of the vehicle's step along the path, every relative position lies on
//! one "strip" grid of (x_mic − x_v, y_mic): its fields are computed once per rotor, and any phase
//! vector is again a sum of phase factors over them.
//!
//! Frames: ground frame x along the track (the flight direction), y to the left, microphones at
//! z = 0, the vehicle centre at z = `height_m`, from x = 0 to x = `length_m`. The local horizontal
//! frame of the fields is the ground frame translated with the vehicle centre.

use super::config::{Configuration, received_field};
use super::field::{FieldOptions, RotorField, place};
use super::propagate::{Paths, Receiver};
use super::{PhaseEvaluator, PhasingError, Weighting};
use crate::acoustics::ObserverGrid;
use crate::acoustics::received::emission_ray;
use crate::acoustics::signal::P_REF_PA;
use crate::optim::local::nelder_mead;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng, rngs::StdRng};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Where the vehicle flies and where the microphones are.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FlyoverGeometry {
    /// Height of the vehicle centre above the microphones [m].
    pub height_m: f64,
    /// Length of the path, from x = 0 to x = `length_m` [m]; a multiple of `spacing_m`.
    pub length_m: f64,
    /// Microphone spacing in x and y, and the vehicle's step along the path [m].
    pub spacing_m: f64,
    /// Microphones from y = −`half_width_m` to +`half_width_m` [m]; a multiple of `spacing_m`.
    pub half_width_m: f64,
}

impl FlyoverGeometry {
    fn steps(&self) -> usize {
        (self.length_m / self.spacing_m).round() as usize
    }

    fn rows(&self) -> usize {
        (self.half_width_m / self.spacing_m).round() as usize
    }

    /// Why the geometry cannot be used, if so (the lattice needs whole multiples of the spacing).
    pub fn problem(&self) -> Option<String> {
        let FlyoverGeometry { height_m, length_m, spacing_m, half_width_m } = *self;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !(positive(height_m) && positive(length_m) && positive(spacing_m) && half_width_m.is_finite()) {
            return Some("height, length and spacing must be positive, the half width finite".into());
        }
        let whole = |v: f64| ((v / spacing_m) - (v / spacing_m).round()).abs() < 1e-9;
        if !whole(length_m) || !whole(half_width_m) || half_width_m < 0.0 {
            return Some(format!(
                "length_m {length_m} and half_width_m {half_width_m} must be non-negative multiples of spacing_m {spacing_m}"
            ));
        }
        let points = (self.steps() + 1) * (2 * self.rows() + 1);
        (points > 200_000).then(|| format!("{points} microphones: at most 200000 (coarsen spacing_m)"))
    }

    /// Microphone positions in the ground frame, x-major: index a·(2J + 1) + (j + J).
    pub fn microphones(&self) -> Vec<(f64, f64)> {
        let (steps, rows, dx) = (self.steps() as i64, self.rows() as i64, self.spacing_m);
        (0..=steps).flat_map(|a| (-rows..=rows).map(move |j| (a as f64 * dx, j as f64 * dx))).collect()
    }

    /// The strip: every relative position x_mic − x_v ∈ [−L, L] and y_mic, as points of the local
    /// frame (z = −height), index (i + S)·(2J + 1) + (j + J).
    fn strip(&self) -> Vec<Vector3<f64>> {
        let (steps, rows, dx) = (self.steps() as i64, self.rows() as i64, self.spacing_m);
        (-steps..=steps)
            .flat_map(|i| (-rows..=rows).map(move |j| Vector3::new(i as f64 * dx, j as f64 * dx, -self.height_m)))
            .collect()
    }
}

/// Phases as a function of the vehicle's position along the path: piecewise constant, segment k
/// from `boundaries_m[k − 1]` (0 for the first) to `boundaries_m[k]` (the path's end for the last).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PhaseSchedule {
    /// Positions along the path where the phases change, increasing, inside (0, L) [m].
    pub boundaries_m: Vec<f64>,
    /// One phase vector per segment [rad], `boundaries_m.len() + 1` of them.
    pub phases_rad: Vec<Vec<f64>>,
}

impl PhaseSchedule {
    /// One phase vector along the whole path.
    pub fn constant(phases_rad: Vec<f64>) -> PhaseSchedule {
        PhaseSchedule { boundaries_m: Vec::new(), phases_rad: vec![phases_rad] }
    }

    /// `segments` equal segments of a path of `length_m`, every one at `phases_rad`.
    pub fn equal(segments: usize, length_m: f64, phases_rad: Vec<f64>) -> PhaseSchedule {
        let segments = segments.max(1);
        PhaseSchedule {
            boundaries_m: (1..segments).map(|k| k as f64 * length_m / segments as f64).collect(),
            phases_rad: vec![phases_rad; segments],
        }
    }

    /// The segment the vehicle is in at `x_m` along the path (before the start: the first).
    pub fn segment_at(&self, x_m: f64) -> usize {
        self.boundaries_m.partition_point(|&b| b <= x_m)
    }

    /// Whether the schedule fits `rotors` rotors and a path of `length_m`.
    pub fn check(&self, rotors: usize, length_m: f64) -> Result<(), PhasingError> {
        let bad = |m: String| Err(PhasingError::Phases(m));
        if self.phases_rad.len() != self.boundaries_m.len() + 1 {
            return bad(format!(
                "{} boundaries need {} phase vectors, got {}",
                self.boundaries_m.len(),
                self.boundaries_m.len() + 1,
                self.phases_rad.len()
            ));
        }
        if self.boundaries_m.iter().any(|b| !(b.is_finite() && *b > 0.0 && *b < length_m))
            || self.boundaries_m.windows(2).any(|w| w[1] <= w[0])
        {
            return bad(format!("boundaries must increase strictly inside (0, {length_m}) m"));
        }
        for (k, p) in self.phases_rad.iter().enumerate() {
            if p.len() != rotors || p.iter().any(|v| !v.is_finite()) {
                return bad(format!("segment {k}: {} phases for {rotors} rotors, all finite", p.len()));
            }
        }
        Ok(())
    }
}

/// Every rotor's received field on the strip of a flyover, ready for any schedule.
#[derive(Debug, Clone)]
pub struct FlyoverField {
    /// Path and microphones.
    pub geometry: FlyoverGeometry,
    /// Flight speed [m/s].
    pub speed_m_s: f64,
    /// Whether the levels are A-weighted (at each harmonic's received frequency).
    pub a_weighted: bool,
    /// Phase superposition over the strip.
    pub evaluator: PhaseEvaluator,
    /// Per strip point: how far the vehicle flew while the sound travelled, V·Δt [m] (the emission
    /// position is the reception position minus this).
    travelled_m: Vec<f64>,
}

/// The level history and metrics at one microphone.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct MicrophoneHistory {
    /// Reception times, the vehicle centre then at x = V·t [s].
    pub time_s: Vec<f64>,
    /// Level at each time [dB(A), or dB without A-weighting].
    pub level_db: Vec<f64>,
}

/// Flyover metrics at one microphone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct FlyoverPoint {
    /// Microphone position along the track [m].
    pub x_m: f64,
    /// Microphone position across the track, positive left [m].
    pub y_m: f64,
    /// Largest level over the pass (no time weighting: the quasi-steady level) [dB(A)].
    pub lamax_db: f64,
    /// Sound exposure level 10·log10(∫ p_A² dt / (p_ref²·1 s)) over the pass [dB(A)].
    pub sel_db: f64,
    /// Time the level stays within 10 dB of its maximum [s].
    pub duration_s: f64,
}

impl FlyoverField {
    /// Builds every rotor's field on the strip of `geometry` (direct and, with a ground, image
    /// paths; `config.propagation` applied at each point's received frequency; A-weighted when
    /// asked). The configuration must fly level: a flyover has the vehicle at its trimmed state.
    pub fn build(
        config: &Configuration,
        geometry: FlyoverGeometry,
        options: FieldOptions,
        a_weighted: bool,
        progress: &dyn Fn(usize, usize),
    ) -> Result<FlyoverField, PhasingError> {
        if let Some(problem) = geometry.problem() {
            return Err(PhasingError::Options(format!("flyover: {problem}")));
        }
        let velocity = config.placement.velocity_m_s();
        if velocity.z.abs() > 1e-9 || velocity.norm() == 0.0 {
            return Err(PhasingError::Options("a flyover needs level forward flight".into()));
        }
        let points = geometry.strip();
        let grid =
            ObserverGrid { name: "flyover_strip".into(), points_m: points.clone(), panels: None, angles_deg: None };
        let fields = fixed_microphone_fields(config, &grid, options, a_weighted, progress)?;
        let c = config.medium.speed_of_sound_m_s;
        let travelled_m = points.iter().map(|&x| (emission_ray(x, velocity, c) - x).x).collect();
        Ok(FlyoverField {
            geometry,
            speed_m_s: velocity.norm(),
            a_weighted,
            evaluator: PhaseEvaluator::new(&fields)?,
            travelled_m,
        })
    }

    /// From an evaluator on the strip built elsewhere (closed-form tests), with the distance the
    /// vehicle flies while the sound travels to each strip point.
    pub fn from_parts(
        geometry: FlyoverGeometry,
        speed_m_s: f64,
        a_weighted: bool,
        evaluator: PhaseEvaluator,
        travelled_m: Vec<f64>,
    ) -> Result<FlyoverField, PhasingError> {
        if let Some(problem) = geometry.problem() {
            return Err(PhasingError::Options(format!("flyover: {problem}")));
        }
        let n = geometry.strip().len();
        if evaluator.observers() != n || travelled_m.len() != n {
            return Err(PhasingError::Mismatch(format!("the strip has {n} points")));
        }
        Ok(FlyoverField { geometry, speed_m_s, a_weighted, evaluator, travelled_m })
    }

    /// The strip points of the geometry, local frame [m] (for building fields elsewhere).
    pub fn strip_points(geometry: &FlyoverGeometry) -> Vec<Vector3<f64>> {
        geometry.strip()
    }

    fn columns(&self) -> usize {
        2 * self.geometry.rows() + 1
    }

    /// Strip index of microphone `mic` heard with the vehicle at step `s`.
    fn strip_index(&self, mic: usize, s: usize) -> usize {
        let (a, j) = (mic / self.columns(), mic % self.columns());
        (a + self.geometry.steps() - s) * self.columns() + j
    }

    /// The segment of `schedule` whose phases microphone `mic` hears at step `s` (emission time).
    fn segment(&self, schedule: &PhaseSchedule, mic: usize, s: usize) -> usize {
        let x_v = s as f64 * self.geometry.spacing_m;
        schedule.segment_at(x_v - self.travelled_m[self.strip_index(mic, s)])
    }

    /// Mean squares over the strip, one vector per segment of `schedule` [Pa², weighted].
    fn strip_mean_squares(&self, schedule: &PhaseSchedule) -> Result<Vec<Vec<f64>>, PhasingError> {
        schedule.check(self.evaluator.rotors(), self.geometry.length_m)?;
        schedule.phases_rad.iter().map(|p| self.evaluator.mean_square(p, Weighting::Flat)).collect()
    }

    /// The level history at microphone `mic` under `schedule`.
    pub fn history(&self, schedule: &PhaseSchedule, mic: usize) -> Result<MicrophoneHistory, PhasingError> {
        let ms = self.strip_mean_squares(schedule)?;
        let dt = self.geometry.spacing_m / self.speed_m_s;
        let steps = self.geometry.steps();
        Ok(MicrophoneHistory {
            time_s: (0..=steps).map(|s| s as f64 * dt).collect(),
            level_db: (0..=steps)
                .map(|s| super::level_db(ms[self.segment(schedule, mic, s)][self.strip_index(mic, s)]))
                .collect(),
        })
    }

    /// LAmax, SEL and the 10 dB-down duration at every microphone under `schedule`.
    pub fn metrics(&self, schedule: &PhaseSchedule) -> Result<Vec<FlyoverPoint>, PhasingError> {
        let ms = self.strip_mean_squares(schedule)?;
        Ok(self.metrics_of(schedule, &ms))
    }

    /// The same metrics unsynchronised: every rotor's mean square added incoherently.
    pub fn unsynchronised_metrics(&self) -> Vec<FlyoverPoint> {
        let schedule = PhaseSchedule::constant(vec![0.0; self.evaluator.rotors()]);
        self.metrics_of(&schedule, &[self.evaluator.baseline_mean_square().to_vec()])
    }

    fn metrics_of(&self, schedule: &PhaseSchedule, ms: &[Vec<f64>]) -> Vec<FlyoverPoint> {
        let dt = self.geometry.spacing_m / self.speed_m_s;
        let steps = self.geometry.steps();
        let mut series = vec![0.0; steps + 1];
        self.geometry
            .microphones()
            .iter()
            .enumerate()
            .map(|(mic, &(x_m, y_m))| {
                for (s, v) in series.iter_mut().enumerate() {
                    *v = ms[self.segment(schedule, mic, s)][self.strip_index(mic, s)];
                }
                let (lamax_db, sel_db, duration_s) = pass_metrics(&series, dt);
                FlyoverPoint { x_m, y_m, lamax_db, sel_db, duration_s }
            })
            .collect()
    }

    /// The microphones inside a disc of `radius_m` about (`x_m`, `y_m`) on the ground.
    pub fn area(&self, x_m: f64, y_m: f64, radius_m: f64) -> Vec<usize> {
        let r2 = radius_m * radius_m * (1.0 + 1e-12);
        let mics = self.geometry.microphones();
        (0..mics.len()).filter(|&i| (mics[i].0 - x_m).powi(2) + (mics[i].1 - y_m).powi(2) <= r2).collect()
    }
}

/// Every rotor's field at microphones fixed in the air (`grid` in the vehicle's local frame,
/// observers moving with it, which in steady flight is the same envelope), received through the
/// configuration's propagation at each point's Doppler-shifted frequencies; `progress(done,
/// total)` per rotor.
pub fn fixed_microphone_fields(
    config: &Configuration,
    grid: &ObserverGrid,
    options: FieldOptions,
    a_weighted: bool,
    progress: &dyn Fn(usize, usize),
) -> Result<Vec<Arc<RotorField>>, PhasingError> {
    let velocity = config.placement.velocity_m_s();
    let axes = config.placement.body_axes();
    (0..config.rotors())
        .map(|k| {
            let rotor = place(&config.loads[k], &config.placement.hubs[k], &axes, velocity, 0.0);
            let free = RotorField::compute(&rotor, grid, velocity, config.medium, options)?;
            let paths = Paths {
                hub_m: rotor.motion.hub_m,
                points_m: &grid.points_m,
                velocity_m_s: velocity,
                medium: config.medium,
                receiver: Receiver::Fixed,
                a_weighted,
            };
            let field = received_field(&rotor, grid, free, &paths, &config.propagation, options)?;
            progress(k + 1, config.rotors());
            Ok(Arc::new(field))
        })
        .collect()
}

/// LAmax [dB], SEL [dB] and the 10 dB-down duration [s] of mean squares sampled every `dt_s`; the
/// duration counts whole steps above the threshold and the fractions of the steps where the level
/// crosses it (linear in dB).
pub fn pass_metrics(mean_square: &[f64], dt_s: f64) -> (f64, f64, f64) {
    let levels: Vec<f64> = mean_square.iter().map(|&v| super::level_db(v)).collect();
    let lmax = levels.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let exposure: f64 = mean_square.iter().sum::<f64>() * dt_s;
    let sel = 10.0 * (exposure / (P_REF_PA * P_REF_PA)).log10();
    let threshold = lmax - 10.0;
    let mut duration = 0.0;
    for w in levels.windows(2) {
        let (a, b) = (w[0] - threshold, w[1] - threshold);
        duration += match (a >= 0.0, b >= 0.0) {
            (true, true) => dt_s,
            (false, false) => 0.0,
            (true, false) => dt_s * a / (a - b),
            (false, true) => dt_s * b / (b - a),
        };
    }
    (lmax, sel, duration)
}

/// What the schedule search found: the best constant phases and the best schedule, with their
/// mean SEL over the area.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct ScheduleOutcome {
    /// The microphones of the area.
    pub area_microphones: usize,
    /// Mean SEL over the area unsynchronised (the rotors' mean squares added) [dB(A)].
    pub unsynchronised_sel_db: f64,
    /// The best constant phases [rad].
    pub constant_phases_rad: Vec<f64>,
    /// Their mean SEL over the area [dB(A)].
    pub constant_sel_db: f64,
    /// The best schedule found from the constant phases, segment by segment.
    pub schedule: PhaseSchedule,
    /// Its mean SEL over the area [dB(A)].
    pub scheduled_sel_db: f64,
    /// Evaluations of the strip made [-].
    pub evaluations: usize,
}

/// Settings of the schedule search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduleSearch {
    /// Equal segments along the path [-].
    pub segments: usize,
    /// Random starts of the constant-phase search [-].
    pub starts: usize,
    /// Nelder–Mead evaluations per start [-].
    pub evaluations_per_start: usize,
    /// Sweeps over the segments [-].
    pub sweeps: usize,
    /// Seed of the random starts.
    pub seed: u64,
}

impl Default for ScheduleSearch {
    fn default() -> Self {
        ScheduleSearch { segments: 6, starts: 16, evaluations_per_start: 300, sweeps: 2, seed: 0 }
    }
}

/// Per area microphone and segment, the strip samples it hears under that segment's phases.
struct AreaSamples {
    /// The area's strip points, and an evaluator restricted to them.
    evaluator: PhaseEvaluator,
    /// `samples[segment][mic]`: indices into the restricted evaluator's observers.
    samples: Vec<Vec<Vec<usize>>>,
    dt_s: f64,
}

impl AreaSamples {
    fn new(field: &FlyoverField, area: &[usize], schedule: &PhaseSchedule) -> AreaSamples {
        let steps = field.geometry.steps();
        let mut used: Vec<usize> =
            area.iter().flat_map(|&m| (0..=steps).map(move |s| (m, s))).map(|(m, s)| field.strip_index(m, s)).collect();
        used.sort_unstable();
        used.dedup();
        let local = |i: usize| used.binary_search(&i).expect("listed");
        let mut samples = vec![vec![Vec::new(); area.len()]; schedule.phases_rad.len()];
        for (p, &mic) in area.iter().enumerate() {
            for s in 0..=steps {
                samples[field.segment(schedule, mic, s)][p].push(local(field.strip_index(mic, s)));
            }
        }
        AreaSamples {
            evaluator: field.evaluator.restrict(&used),
            samples,
            dt_s: field.geometry.spacing_m / field.speed_m_s,
        }
    }

    /// Per microphone, the exposure of `segment` at phases `phases_rad` [Pa²·s].
    fn exposures(&self, segment: usize, phases_rad: &[f64]) -> Vec<f64> {
        let ms = self.evaluator.mean_square(phases_rad, Weighting::Flat).expect("checked phases");
        self.exposures_of(segment, &ms)
    }

    fn exposures_of(&self, segment: usize, ms: &[f64]) -> Vec<f64> {
        self.samples[segment].iter().map(|list| list.iter().map(|&i| ms[i]).sum::<f64>() * self.dt_s).collect()
    }
}

fn mean_sel_db(exposure: &[f64]) -> f64 {
    exposure.iter().map(|&e| 10.0 * (e / (P_REF_PA * P_REF_PA)).log10()).sum::<f64>() / exposure.len() as f64
}

/// Minimises `f` over relative phases (rotor 1 at 0) from `starts` random points and `from`.
fn multistart(
    f: &mut dyn FnMut(&[f64]) -> f64,
    rotors: usize,
    blades: usize,
    from: Option<&[f64]>,
    starts: usize,
    budget: usize,
    rng: &mut StdRng,
) -> (Vec<f64>, f64, usize) {
    let d = rotors - 1;
    let period = std::f64::consts::TAU / blades as f64;
    let mut x0s: Vec<Vec<f64>> = from.map(|x| vec![x[1..].to_vec()]).unwrap_or_default();
    x0s.extend((0..starts).map(|_| (0..d).map(|_| rng.random_range(-period / 2.0..period / 2.0)).collect()));
    let mut best = (vec![0.0; rotors], f64::INFINITY);
    let mut evaluations = 0;
    for x0 in x0s {
        let mut g = |x: &[f64]| f(&std::iter::once(0.0).chain(x.iter().copied()).collect::<Vec<_>>());
        let m = nelder_mead(&mut g, &x0, &vec![period / 8.0; d], budget, 1e-7);
        evaluations += m.evaluations;
        if m.value < best.1 {
            best = (std::iter::once(0.0).chain(m.x.iter().map(|&v| super::wrap_phase(v, blades))).collect(), m.value);
        }
    }
    (best.0, best.1, evaluations)
}

/// The best constant phases for the mean SEL over `area`, then the best schedule of
/// `search.segments` equal segments from them by block-coordinate descent (each segment's phases
/// minimised with the others fixed, `search.sweeps` times), so the schedule is never worse.
pub fn optimise_schedule(
    field: &FlyoverField,
    area: &[usize],
    search: ScheduleSearch,
) -> Result<ScheduleOutcome, PhasingError> {
    if area.is_empty() {
        return Err(PhasingError::Options("the area holds no microphone".into()));
    }
    let rotors = field.evaluator.rotors();
    if rotors < 2 {
        return Err(PhasingError::Options("a schedule needs at least two rotors".into()));
    }
    let mut rng = StdRng::seed_from_u64(search.seed);
    let blades = field.evaluator.blades();
    let mut evaluations = 0;

    let whole = AreaSamples::new(field, area, &PhaseSchedule::constant(vec![0.0; rotors]));
    let unsynchronised_sel_db = mean_sel_db(&whole.exposures_of(0, whole.evaluator.baseline_mean_square()));
    let mut f = |p: &[f64]| mean_sel_db(&whole.exposures(0, p));
    let (constant, constant_sel_db, n) =
        multistart(&mut f, rotors, blades, None, search.starts, search.evaluations_per_start, &mut rng);
    evaluations += n;

    let mut schedule = PhaseSchedule::equal(search.segments, field.geometry.length_m, constant.clone());
    let samples = AreaSamples::new(field, area, &schedule);
    let mut per_segment: Vec<Vec<f64>> =
        (0..schedule.phases_rad.len()).map(|k| samples.exposures(k, &schedule.phases_rad[k])).collect();
    let mut scheduled_sel_db = mean_sel_db(&sum_columns(&per_segment));
    for _ in 0..search.sweeps {
        for k in 0..schedule.phases_rad.len() {
            let others: Vec<f64> = {
                let total = sum_columns(&per_segment);
                total.iter().zip(&per_segment[k]).map(|(t, own)| t - own).collect()
            };
            let mut f = |p: &[f64]| {
                let e: Vec<f64> = others.iter().zip(samples.exposures(k, p)).map(|(o, s)| o + s).collect();
                mean_sel_db(&e)
            };
            let current = schedule.phases_rad[k].clone();
            let (phases, value, n) = multistart(
                &mut f,
                rotors,
                blades,
                Some(&current),
                search.starts / 4,
                search.evaluations_per_start,
                &mut rng,
            );
            evaluations += n;
            if value < scheduled_sel_db {
                per_segment[k] = samples.exposures(k, &phases);
                schedule.phases_rad[k] = phases;
                scheduled_sel_db = mean_sel_db(&sum_columns(&per_segment));
            }
        }
    }
    Ok(ScheduleOutcome {
        area_microphones: area.len(),
        unsynchronised_sel_db,
        constant_phases_rad: constant,
        constant_sel_db,
        schedule,
        scheduled_sel_db,
        evaluations,
    })
}

fn sum_columns(rows: &[Vec<f64>]) -> Vec<f64> {
    let mut total = vec![0.0; rows[0].len()];
    for row in rows {
        total.iter_mut().zip(row).for_each(|(t, v)| *t += v);
    }
    total
}
