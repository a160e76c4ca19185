//! Periodic cubic spline of a tabulated azimuth load: knots set up, one fit and an evaluation at
//! every knot, for 360, 3600 and 7200 points per revolution (1°, 0.1° and 0.05° steps).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rotorphase::interp::PeriodicKnots;
use std::f64::consts::TAU;
use std::hint::black_box;

fn periodic_spline(c: &mut Criterion) {
    let mut group = c.benchmark_group("periodic spline new+fit+eval");
    for n in [360usize, 3600, 7200] {
        let x: Vec<f64> = (0..n).map(|j| TAU * j as f64 / n as f64).collect();
        let y: Vec<f64> = x.iter().map(|&p| (3.0 * p).sin() + 0.2 * (7.0 * p + 0.5).cos()).collect();
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                let spline = PeriodicKnots::new(black_box(&x), TAU).unwrap().fit(black_box(&y)).unwrap();
                x.iter().map(|&p| spline.eval(p).0).sum::<f64>()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, periodic_spline);
criterion_main!(benches);
