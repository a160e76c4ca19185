//! Phase superposition throughput on the trimmed hexa of cases/hexa_forward.toml with 20 BPF
//! harmonics: the front-sector objective and the full 5551-point ground map per phase vector (one
//! thread), and building every rotor field of the hexa on the ground plane and the hemisphere.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rotorphase::acoustics::{HemisphereResolution, ObserverGrid, Sector};
use rotorphase::aero::Bemt;
use rotorphase::case::shipped;
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, Scratch, Weighting};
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

criterion_group!(benches, phasing);
criterion_main!(benches);
