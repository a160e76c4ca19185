//! FW-H throughput: 2 blades × 16 sections × 180 source samples per revolution onto the 5551
//! observers of a 91 × 61 ground grid (5 m spacing, 150 m below), observers moving with the rotor
//! in level flight. Reports source-element·sample·observer evaluations per second, on all cores
//! and on one thread (per core).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use rotorphase::acoustics::{
    BladeSections, CompactRotor, FwhProblem, Medium, Observer, Rotation, RotorMotion, SectionLoads, solve,
};
use std::f64::consts::TAU;

const SECTIONS: usize = 16;
const SAMPLES: usize = 180;

/// A manned-size rotor (R = 1.1 m, Ω = 110 rad/s) in edgewise flight at 28.33 m/s with a 1/rev
/// load variation, tabulated every 5°.
fn problem() -> FwhProblem {
    let radius = 1.1;
    let velocity = Vector3::new(28.33, 0.0, 0.0);
    let r: Vec<f64> = (0..SECTIONS).map(|i| radius * (0.3 + 0.7 * (i as f64 + 0.5) / SECTIONS as f64)).collect();
    let span = vec![0.7 * radius / SECTIONS as f64; SECTIONS];
    let chord = 0.168;
    let area = vec![0.6851 * 0.1 * chord * chord; SECTIONS];
    let azimuth: Vec<f64> = (0..72).map(|i| TAU * i as f64 / 72.0).collect();
    let thrust =
        azimuth.iter().map(|a| r.iter().map(|x| 700.0 * x / radius * (1.0 - 0.3 * a.sin())).collect()).collect();
    let drag = azimuth.iter().map(|_| r.iter().map(|x| 40.0 * x / radius).collect()).collect();
    let rotor = CompactRotor {
        motion: RotorMotion {
            blades: 2,
            omega_rad_s: 110.0,
            rotation: Rotation::Ccw,
            axis: Vector3::new(-(9.3f64.to_radians()).sin(), 0.0, 9.3f64.to_radians().cos()),
            azimuth_zero: Vector3::new(9.3f64.to_radians().cos(), 0.0, 9.3f64.to_radians().sin()),
            blade1_azimuth_rad: 0.0,
            hub_m: Vector3::zeros(),
            velocity_m_s: velocity,
        },
        sections: BladeSections { radius_m: r, span_m: span, area_m2: area },
        loads: SectionLoads::Tabulated { azimuth_rad: azimuth, thrust_per_span_n_m: thrust, drag_per_span_n_m: drag },
    };
    let observers = (0..91)
        .flat_map(|i| (0..61).map(move |j| Vector3::new(-225.0 + 5.0 * i as f64, -150.0 + 5.0 * j as f64, -150.0)))
        .map(|p| Observer { position_m: p, velocity_m_s: velocity })
        .collect();
    FwhProblem {
        medium: Medium { density_kg_m3: 1.17473, speed_of_sound_m_s: 344.417 },
        rotors: vec![rotor],
        observers,
        source_samples_per_revolution: SAMPLES,
        observer_time: None,
    }
}

fn fwh(c: &mut Criterion) {
    let problem = problem();
    let evaluations = (2 * SECTIONS * SAMPLES * problem.observers.len()) as u64;
    let threads = rayon::current_num_threads();
    let mut group = c.benchmark_group("fwh");
    group.sample_size(10);
    group.throughput(Throughput::Elements(evaluations));
    group.bench_function(format!("ground_grid_5551_obs_{threads}_threads"), |b| b.iter(|| solve(&problem).unwrap()));
    let single = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    group.bench_function("ground_grid_5551_obs_1_thread", |b| b.iter(|| single.install(|| solve(&problem).unwrap())));
    group.finish();
}

criterion_group!(benches, fwh);
criterion_main!(benches);
