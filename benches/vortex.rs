//! Full-simulation cost: the wake sweep (velocity at every wake node from every segment) by the
//! Barnes–Hut tree against the direct sum as the wake grows (the N log N trend), the same for a
//! particle wake with velocity gradients, and one time step of a hovering rotor with its
//! full-length wake at the default settings and with the particle far wake.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rayon::prelude::*;
use rotorphase::aero::OperatingPoint;
use rotorphase::aero::vortex::{CoreProfile, Particle, SegmentGeometry, Simulation, Tree, VortexOptions, WakeModel};
use rotorphase::case::vehicle::Case;
use rotorphase::geometry::Hub;
use std::hint::black_box;
use std::path::Path;

/// A rotor-like wake of `n` segments: 17 helical filaments contracting and descending, 2 blades.
fn helical_wake(n: usize) -> Vec<SegmentGeometry> {
    let per_filament = n / 34;
    (0..34)
        .flat_map(|f| {
            let r0 = 0.3 + 0.7 * (f % 17) as f64 / 16.0;
            let phase = std::f64::consts::PI * (f / 17) as f64;
            let point = move |k: usize| {
                let t = k as f64 * 10f64.to_radians();
                let r = r0 * (0.78 + 0.22 * (-t / 3.0).exp());
                Vector3::new(r * (t + phase).cos(), r * (t + phase).sin(), -0.02 * t)
            };
            (0..per_filament).map(move |k| SegmentGeometry {
                start_m: point(k),
                end_m: point(k + 1),
                core_m: 0.02,
                profile: CoreProfile::KaufmannScully,
            })
        })
        .collect()
}

fn wake_sweep(c: &mut Criterion) {
    let mut group = c.benchmark_group("wake sweep");
    group.sample_size(10);
    for n in [16_320, 65_280, 261_120] {
        let segments = helical_wake(n);
        let targets: Vec<Vector3<f64>> = segments.iter().map(|s| s.start_m).collect();
        let strengths = vec![0.1; segments.len()];
        let mut tree = Tree::build(segments.clone(), 0.3);
        tree.set_strengths(&strengths);
        group.bench_with_input(BenchmarkId::new("tree theta 0.3", n), &n, |b, _| {
            b.iter(|| {
                let mut t = Tree::build(black_box(segments.clone()), 0.3);
                t.set_strengths(&strengths);
                targets.par_iter().map(|p| t.velocity(p)).collect::<Vec<_>>()
            })
        });
        if n <= 16_320 {
            group.bench_with_input(BenchmarkId::new("direct", n), &n, |b, _| {
                b.iter(|| targets.par_iter().map(|p| tree.velocity_direct(p)).collect::<Vec<_>>())
            });
        }
    }
    group.finish();
}

/// The particles a hybrid wake makes of `helical_wake(n)`'s segments: one per segment at its
/// midpoint with strength Γ·r₀ (the segments are shorter than a core, as the conversion keeps them).
fn particle_wake(n: usize) -> Vec<Particle> {
    helical_wake(n)
        .iter()
        .map(|s| Particle {
            position_m: s.midpoint(),
            strength_m3_s: (s.end_m - s.start_m) * 0.1,
            core_m: s.core_m * 0.63,
        })
        .collect()
}

fn particle_sweep(c: &mut Criterion) {
    let mut group = c.benchmark_group("particle sweep");
    group.sample_size(10);
    for n in [16_320, 65_280, 261_120] {
        let particles = particle_wake(n);
        let targets: Vec<Vector3<f64>> = particles.iter().map(|p| p.position_m).collect();
        group.bench_with_input(BenchmarkId::new("velocity and gradient, tree theta 0.3", n), &n, |b, _| {
            b.iter(|| {
                let t = Tree::with_particles(Vec::new(), black_box(particles.clone()), 0.3);
                targets.par_iter().map(|p| t.velocity_and_gradient(p, 1e-4)).collect::<Vec<_>>()
            })
        });
    }
    group.finish();
}

fn hover_step(c: &mut Criterion) {
    let case = Case::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/nasa_single.toml")).unwrap();
    let op = OperatingPoint::hover(case.air);
    let hub = Hub { number: 1, azimuth_rad: 0.0, position_m: Vector3::zeros(), rotation: case.rotor.rotation };
    let mut group = c.benchmark_group("full simulation");
    group.sample_size(10);
    for wake in [WakeModel::Filaments, WakeModel::Particles] {
        let options = VortexOptions { wake, ..VortexOptions::default() };
        let mut sim =
            Simulation::for_hubs(&case.rotor, &[hub], &[case.rotor.collective_rad], &[0.0], &op, options).unwrap();
        for _ in 0..options.hover_wake_revolutions as usize * options.steps_per_revolution() {
            sim.step().unwrap();
        }
        let name = format!("hover step, {} segments, {} particles", sim.wake_segments(), sim.wake_particles());
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut s = sim.clone();
                s.step().unwrap();
                s
            })
        });
    }
    group.finish();
}

criterion_group!(benches, wake_sweep, particle_sweep, hover_step);
criterion_main!(benches);
