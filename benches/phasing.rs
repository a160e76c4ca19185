//! Phase superposition throughput on the trimmed hexa of cases/hexa_forward.toml with 20 BPF
//! harmonics: the front-sector objective and the full 5551-point ground map per phase vector (one
//! thread; the objective also in batches of phase vectors sharing one sweep), and building every rotor field of the hexa on the ground plane and the hemisphere.
//! The per-rotor cost of one front-sector objective at 4–18 rotors, on synthetic fields, alone and
//! with its gradient (the L-BFGS step).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use rotorphase::acoustics::{HemisphereResolution, ObserverGrid, Sector};
use rotorphase::aero::Bemt;
use rotorphase::case::shipped;
use rotorphase::phasing::{
    Configuration, FieldCache, FieldOptions, PhaseEvaluator, RotorField, Scratch, SectorMetric, Weighting,
};
use rustfft::num_complex::Complex64;
use std::hint::black_box;

fn phasing(c: &mut Criterion) {
    let case = shipped::case("hexa_forward").unwrap().unwrap();
    let (config, _) = Configuration::from_case(&case, &Bemt { options: case.model }).unwrap();
    let options = FieldOptions::default();
    let ground = ObserverGrid::thesis_ground();
    let hemisphere = ObserverGrid::hemisphere(14.5, HemisphereResolution::DEFAULT).unwrap();
    let fields = config.fields(&ground, options, &FieldCache::default(), &|_, _| {}).unwrap();
    let map = PhaseEvaluator::new(&fields).unwrap();
    let sector = map.restrict(&Sector::FRONT.select(&ground));
    let phases = [0.0f64, -18.0, -57.0, 54.0, -43.0, 58.0].map(f64::to_radians);

    let mut group = c.benchmark_group("phasing");
    group.throughput(Throughput::Elements(1));
    let mut scratch = Scratch::default();
    group.bench_function(format!("hexa_front_sector_objective_{}_obs", sector.observers()), |b| {
        b.iter(|| sector.mean_level_db(black_box(&phases), &mut scratch).unwrap())
    });
    // batches of phase vectors sharing a sweep; throughput per vector
    let mut rng = StdRng::seed_from_u64(8);
    for size in [2usize, 4, 8, 16] {
        let batch: Vec<Vec<f64>> = (0..size)
            .map(|_| (0..6).map(|k| if k == 0 { 0.0 } else { rng.random_range(-1.5..1.5) }).collect())
            .collect();
        group.throughput(Throughput::Elements(size as u64));
        group.bench_function(
            BenchmarkId::new(format!("hexa_front_sector_objective_batch_{}_obs", sector.observers()), size),
            |b| b.iter(|| sector.metric_db_batch(black_box(&batch), SectorMetric::Mean, &mut scratch).unwrap()),
        );
    }
    group.throughput(Throughput::Elements(1));
    group.bench_function("hexa_ground_map_5551_obs", |b| {
        b.iter(|| map.mean_square(black_box(&phases), Weighting::Flat).unwrap())
    });
    group.finish();

    let mut build = c.benchmark_group("rotor_fields");
    build.sample_size(10);
    build.bench_function("hexa_ground_and_hemisphere_all_rotors", |b| {
        b.iter(|| {
            let cache = FieldCache::default();
            let g = config.fields(&ground, options, &cache, &|_, _| {}).unwrap();
            let h = config.fields(&hemisphere, options, &cache, &|_, _| {}).unwrap();
            (g, h)
        })
    });
    build.finish();
}

/// `rotors` two-bladed rotors with 20 BPF harmonics of random phase at `observers`, amplitudes
/// falling as 1/m with the harmonic number m.
fn synthetic_fields(rotors: usize, observers: usize, rng: &mut StdRng) -> Vec<RotorField> {
    let orders: Vec<usize> = (1..=20).map(|m| 2 * m).collect();
    (0..rotors)
        .map(|_| RotorField {
            grid_name: "synthetic".into(),
            blades: 2,
            fundamental_hz: 40.0,
            harmonics: (0..observers)
                .flat_map(|_| (1..=orders.len()).map(|m| m as f64).collect::<Vec<_>>())
                .map(|m| Complex64::from_polar(rng.random_range(0.5..1.0) / m, rng.random_range(-3.2..3.2)))
                .collect(),
            orders: orders.clone(),
            observers,
            truncation_loss: 0.0,
        })
        .collect()
}

/// One sector objective at 4, 6, 8, 12 and 18 rotors on as many observers as the front sector
/// of the 5 m ground grid; throughput in rotors, so criterion prints rotor-evaluations per second.
fn per_rotor(c: &mut Criterion) {
    let observers = Sector::FRONT.select(&ObserverGrid::thesis_ground()).len();
    let mut rng = StdRng::seed_from_u64(21);
    let mut group = c.benchmark_group("phasing_per_rotor");
    for rotors in [4usize, 6, 8, 12, 18] {
        let evaluator = PhaseEvaluator::new(&synthetic_fields(rotors, observers, &mut rng)).unwrap();
        let phases: Vec<f64> = (0..rotors).map(|k| if k == 0 { 0.0 } else { rng.random_range(-1.5..1.5) }).collect();
        let mut scratch = Scratch::default();
        group.throughput(Throughput::Elements(rotors as u64));
        group.bench_function(BenchmarkId::new(format!("sector_objective_{observers}_obs"), rotors), |b| {
            b.iter(|| evaluator.mean_level_db(black_box(&phases), &mut scratch).unwrap())
        });
        group.bench_function(BenchmarkId::new(format!("sector_objective_and_gradient_{observers}_obs"), rotors), |b| {
            b.iter(|| evaluator.metric_db_with_gradient(black_box(&phases), SectorMetric::Mean, &mut scratch).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, phasing, per_rotor);
criterion_main!(benches);
