//! Rotor-model and trim throughput: one forward-flight solve at the default resolution (20 sections
//! × 180 azimuth steps; goal < 5 ms) and a full cold hexa trim (goal < 1 s).

use criterion::{Criterion, criterion_group, criterion_main};
use rotorphase::aero::{Bemt, RotorModel};
use rotorphase::case::vehicle::{Case, CaseKind};
use std::hint::black_box;
use std::path::Path;

fn load(name: &str) -> Case {
    Case::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("cases/{name}.toml"))).unwrap()
}

fn forward_flight_solve(c: &mut Criterion) {
    let case = load("hexa_forward");
    let CaseKind::Vehicle { flight, .. } = case.kind else { unreachable!() };
    let op = flight.operating_point((-12.1f64).to_radians());
    let rotor = case.rotor.with_collective(2.5f64.to_radians());
    let model = Bemt::default();
    c.bench_function("bemt forward flight (20 x 180)", |b| {
        b.iter(|| model.solve(black_box(&rotor), black_box(&op)).unwrap())
    });
}

fn hexa_trim(c: &mut Criterion) {
    let case = load("hexa_forward");
    let model = Bemt::default();
    let mut group = c.benchmark_group("trim");
    group.sample_size(10);
    group.bench_function("hexa cold trim", |b| b.iter(|| case.trim(black_box(&model)).unwrap()));
    group.finish();
}

criterion_group!(benches, forward_flight_solve, hexa_trim);
criterion_main!(benches);
