//! Invariants of the phase superposition (testing ladder rung 4) on the trimmed quad of
//! cases/quad_forward.toml, ground plane at 10 m spacing (the thesis grid is 5 m; the invariants
//! do not depend on the spacing).

use rand::{RngExt, SeedableRng, rngs::StdRng};
use rotorphase::acoustics::{ObserverGrid, Sector};
use rotorphase::aero::{Bemt, BladeLoads};
use rotorphase::case::vehicle::Case;
use rotorphase::phasing::{
    self, Configuration, FieldCache, FieldOptions, PhaseEvaluator, Placement, Scratch, Weighting, level_db,
};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::OnceLock;

const OPTIONS: FieldOptions = FieldOptions { bpf_harmonics: 10, samples_per_revolution: 160 };

struct Quad {
    case: Case,
    loads: Vec<BladeLoads>,
    placement: Placement,
    grid: ObserverGrid,
    evaluator: PhaseEvaluator,
}

fn quad() -> &'static Quad {
    static QUAD: OnceLock<Quad> = OnceLock::new();
    QUAD.get_or_init(|| {
        let case = Case::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/quad_forward.toml"))).unwrap();
        let model = Bemt { options: case.model };
        let trim = case.trim(&model).unwrap();
        let loads = case.rotor_loads(&model, &trim).unwrap();
        let placement = Placement::for_case(&case, &trim);
        let grid = ObserverGrid::ground(450.0, 300.0, 150.0, 10.0).unwrap();
        let config = Configuration {
            loads: loads.clone(),
            placement: placement.clone(),
            medium: phasing::medium_of(&case),
            propagation: Default::default(),
        };
        let evaluator =
            PhaseEvaluator::new(&config.fields(&grid, OPTIONS, &FieldCache::default(), &|_, _| {}).unwrap()).unwrap();
        Quad { case, loads, placement, grid, evaluator }
    })
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|d| d.to_radians()).collect()
}

fn max_level_difference(a: &[f64], b: &[f64]) -> f64 {
    assert!(a.iter().chain(b).all(|x| x.is_finite()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Adding a constant to every phase shifts time only (1e-3 dB: the packed harmonics are f32).
#[test]
fn a_common_phase_changes_nothing() {
    let e = &quad().evaluator;
    let phases = deg(&[0.0, 90.0, -45.0, -45.0]);
    let shifted: Vec<f64> = phases.iter().map(|p| p + 0.7).collect();
    let a = e.levels_db(&phases, Weighting::Flat).unwrap();
    let b = e.levels_db(&shifted, Weighting::Flat).unwrap();
    assert!(max_level_difference(&a, &b) < 1e-3);
}

/// With two blades a phase is defined modulo 180° (1e-3 dB).
#[test]
fn one_blade_passage_on_one_rotor_changes_nothing() {
    let e = &quad().evaluator;
    let a = e.levels_db(&deg(&[0.0, 90.0, -45.0, -45.0]), Weighting::A).unwrap();
    let b = e.levels_db(&deg(&[0.0, 90.0, 135.0, -45.0]), Weighting::A).unwrap();
    assert!(max_level_difference(&a, &b) < 1e-3);
}

/// Mirroring a phase vector side to side (rotor k ↔ N+1−k, ΔΨ'_j = ΔΨ_{N+1−j} − ΔΨ_N) mirrors the
/// footprint: port and starboard sector means swap, to 0.01 dB.
#[test]
fn mirrored_phases_mirror_the_footprint() {
    let q = quad();
    let port = q.evaluator.restrict(&Sector::PORT.select(&q.grid));
    let starboard = q.evaluator.restrict(&Sector::STARBOARD.select(&q.grid));
    let mut scratch = Scratch::default();
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..5 {
        let phases: Vec<f64> =
            (0..4).map(|k| if k == 0 { 0.0 } else { rng.random_range(-PI / 2.0..PI / 2.0) }).collect();
        let n = phases.len();
        let mirrored: Vec<f64> = (0..n).map(|j| phases[n - 1 - j] - phases[n - 1]).collect();
        let a = port.mean_level_db(&phases, &mut scratch).unwrap();
        let b = starboard.mean_level_db(&mirrored, &mut scratch).unwrap();
        assert!((a - b).abs() < 0.01, "port {a} dB, mirrored starboard {b} dB");
    }
}

/// The same on ring12 (issue 21), whose mirror takes place j to n + 1 − j on each ring (rotor k to
/// the hub at (x, −y)): ΔΨ'_k = ΔΨ_{m(k)} − ΔΨ_{m(1)} swaps the port and starboard sector means,
/// to 0.01 dB, on the 10 m ground grid.
#[test]
fn mirrored_phases_mirror_the_ring_footprint() {
    let case = Case::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/ring12_forward.toml"))).unwrap();
    let model = Bemt { options: case.model };
    let trim = case.trim(&model).unwrap();
    let loads = case.rotor_loads(&model, &trim).unwrap();
    let placement = Placement::for_case(&case, &trim);
    let grid = ObserverGrid::ground(450.0, 300.0, 150.0, 10.0).unwrap();
    let config = Configuration { loads, placement, medium: phasing::medium_of(&case), propagation: Default::default() };
    let fields = config.fields(&grid, OPTIONS, &FieldCache::default(), &|_, _| {}).unwrap();
    let evaluator = PhaseEvaluator::new(&fields).unwrap();
    let rotorphase::case::vehicle::CaseKind::Vehicle { vehicle, .. } = &case.kind else { unreachable!() };
    let partner: Vec<usize> = vehicle
        .hubs
        .iter()
        .map(|a| {
            let p = a.position_m;
            let image = nalgebra::Vector3::new(p.x, -p.y, p.z);
            vehicle.hubs.iter().position(|b| (b.position_m - image).norm() < 1e-9).unwrap()
        })
        .collect();
    assert_eq!(partner, [7, 6, 5, 4, 3, 2, 1, 0, 11, 10, 9, 8]);
    let port = evaluator.restrict(&Sector::PORT.select(&grid));
    let starboard = evaluator.restrict(&Sector::STARBOARD.select(&grid));
    let mut scratch = Scratch::default();
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..3 {
        let phases: Vec<f64> =
            (0..12).map(|k| if k == 0 { 0.0 } else { rng.random_range(-PI / 2.0..PI / 2.0) }).collect();
        let mirrored: Vec<f64> = partner.iter().map(|&m| phases[m] - phases[partner[0]]).collect();
        let a = port.mean_level_db(&phases, &mut scratch).unwrap();
        let b = starboard.mean_level_db(&mirrored, &mut scratch).unwrap();
        assert!((a - b).abs() < 0.01, "port {a} dB, mirrored starboard {b} dB");
    }
}

/// The phasor path equals the direct time-domain FW-H of the assembled, phased configuration at
/// every observer to 0.05 dB (same kept orders).
#[test]
fn phasor_sum_equals_the_direct_time_domain_path() {
    let q = quad();
    let phases = deg(&[0.0, 90.0, -45.0, -45.0]);
    let points: Vec<usize> = (0..q.grid.len()).step_by(37).collect();
    let subset = ObserverGrid::custom("subset", points.iter().map(|&i| q.grid.points_m[i]).collect()).unwrap();
    let config = Configuration {
        loads: q.loads.clone(),
        placement: q.placement.clone(),
        medium: phasing::medium_of(&q.case),
        propagation: Default::default(),
    };
    let direct: Vec<f64> =
        config.direct_mean_square(&subset, &phases, OPTIONS).unwrap().into_iter().map(level_db).collect();
    let phasor = q.evaluator.levels_db(&phases, Weighting::Flat).unwrap();
    let phasor: Vec<f64> = points.iter().map(|&i| phasor[i]).collect();
    let worst = max_level_difference(&direct, &phasor);
    println!("phasor vs direct time domain: worst {worst:.2e} dB over {} observers", points.len());
    assert!(worst < 0.05);
}

/// Averaged over random phase vectors the mean-square pressure tends to the unsynchronised
/// baseline Σ_k |P_k|²: 4000 seeded draws; at every observer the sample mean lies within five
/// standard errors (its own sample spread / √draws) of the baseline.
#[test]
fn random_phases_average_to_the_baseline() {
    let e = &quad().evaluator;
    let mut rng = StdRng::seed_from_u64(11);
    let draws = 4000;
    let (mut sum, mut sum_sq) = (vec![0.0; e.observers()], vec![0.0; e.observers()]);
    for _ in 0..draws {
        let phases: Vec<f64> = (0..4).map(|_| rng.random_range(-PI..PI)).collect();
        for (i, v) in e.mean_square(&phases, Weighting::Flat).unwrap().into_iter().enumerate() {
            sum[i] += v;
            sum_sq[i] += v * v;
        }
    }
    let n = draws as f64;
    let mut worst: f64 = 0.0;
    for (i, &baseline) in e.baseline_mean_square().iter().enumerate() {
        let mean = sum[i] / n;
        let standard_error = ((sum_sq[i] / n - mean * mean).max(0.0) / n).sqrt();
        worst = worst.max((mean - baseline).abs() / standard_error);
    }
    println!("random-phase mean vs baseline: worst {worst:.2} standard errors");
    assert!(worst < 5.0);
}

#[test]
fn phases_must_match_the_rotor_count() {
    assert!(quad().evaluator.levels_db(&[0.0, 1.0], Weighting::Flat).is_err());
    assert!(quad().evaluator.levels_db(&[0.0, 1.0, f64::NAN, 0.0], Weighting::Flat).is_err());
}

#[test]
fn wrapping_phases() {
    assert!((phasing::wrap_phase(100f64.to_radians(), 2) - (-80f64).to_radians()).abs() < 1e-12);
    assert!((phasing::wrap_phase(-90f64.to_radians(), 2) - (-90f64).to_radians()).abs() < 1e-12);
    assert!((phasing::wrap_phase(90f64.to_radians(), 2) - (-90f64).to_radians()).abs() < 1e-12);
}
