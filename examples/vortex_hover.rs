//! Isolated hovering rotor (nasa_single): thrust against the blade-element model and the
//! slipstream contraction, the tip-vortex radius where the tip vortex passes given depths below
//! the disc (filaments: where each blade's tip-vortex path crosses the depth; particles: the
//! |α|-weighted mean radius of the tip particles within ±0.05 R of it).
//!
//! `cargo run --release --example vortex_hover -- [STEP_DEG] [NEAR_WAKE_DEG] [WAKE_REVOLUTIONS] [REVOLUTIONS] [THETA] [MEAN_REVOLUTIONS] [filaments|particles] [STRETCHING 0|1] [PARTICLE_CORE_GROWTH_A1]`

use nalgebra::Vector3;
use rotorphase::aero::vortex::{Simulation, VortexOptions};
use rotorphase::aero::{Bemt, OperatingPoint, RotorModel};
use rotorphase::case::shipped;
use rotorphase::geometry::Hub;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: f64| args.get(i).map_or(default, |s| s.parse().expect("number"));
    let defaults = VortexOptions::default();
    let options = VortexOptions {
        step_deg: arg(1, defaults.step_deg),
        near_wake_deg: arg(2, defaults.near_wake_deg),
        hover_wake_revolutions: arg(3, defaults.hover_wake_revolutions),
        max_revolutions: arg(4, defaults.max_revolutions as f64) as usize,
        opening_angle: arg(5, defaults.opening_angle),
        wake: args.get(7).map_or(defaults.wake, |s| s.parse().expect("wake: filaments or particles")),
        particle_stretching: arg(8, 0.0) != 0.0,
        particle_core_growth_a1: arg(9, defaults.particle_core_growth_a1),
        ..defaults
    };
    let case = shipped::case("nasa_single").expect("shipped case").expect("valid case");
    let op = OperatingPoint::hover(case.air);
    let hub = Hub { number: 1, azimuth_rad: 0.0, position_m: Vector3::zeros(), rotation: case.rotor.rotation };
    let start = Instant::now();
    let mut sim =
        Simulation::for_hubs(&case.rotor, &[hub], &[case.rotor.collective_rad], &[0.0], &op, options).expect("set-up");
    let outcome = sim.run(&|rev, change| eprintln!("revolution {rev}: change {:.2} %", 100.0 * change)).expect("run");
    let bemt = Bemt { options: case.model }.solve(&case.rotor, &op).expect("bemt").hub.thrust_n;
    println!(
        "step {}°, near wake {}°, {} wake: {:?}, {} segments, {} particles, {:.1} s; thrust {:.3} N (BEMT {:.3} N, {:+.1} %)",
        options.step_deg,
        options.near_wake_deg,
        options.wake,
        outcome.termination,
        outcome.wake_segments,
        outcome.wake_particles,
        start.elapsed().as_secs_f64(),
        outcome.rotors[0].loads.hub.thrust_n,
        bemt,
        100.0 * (outcome.rotors[0].loads.hub.thrust_n / bemt - 1.0)
    );
    let radius = case.rotor.radius_m;
    // Time mean over more revolutions: where each blade's tip vortex first crosses each depth.
    let mean_revolutions = arg(6, 1.0) as usize;
    let depths = [0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5];
    let mut crossings = vec![Vec::new(); depths.len()];
    let mut particle_radii = vec![Vec::new(); depths.len()];
    for _ in 0..mean_revolutions * options.steps_per_revolution() {
        sim.step().expect("step");
        let tip: Vec<(Vector3<f64>, f64)> =
            sim.tip_particles().iter().map(|p| (p.position_m, p.strength_m3_s.norm())).collect();
        for (d, depth) in depths.iter().enumerate() {
            let slab: Vec<&(Vector3<f64>, f64)> =
                tip.iter().filter(|(x, _)| (x.z + depth * radius).abs() < 0.05 * radius).collect();
            let weight: f64 = slab.iter().map(|(_, w)| w).sum();
            if weight > 0.0 {
                particle_radii[d].push(slab.iter().map(|(x, w)| x.xy().norm() * w).sum::<f64>() / (weight * radius));
            }
        }
        for path in sim.tip_vortices() {
            for (d, depth) in depths.iter().enumerate() {
                let z = -depth * radius;
                if let Some(w) = path.windows(2).find(|w| w[0].z >= z && w[1].z < z) {
                    let p = w[0] + (w[1] - w[0]) * ((w[0].z - z) / (w[0].z - w[1].z));
                    crossings[d].push(p.xy().norm() / radius);
                }
            }
        }
    }
    println!(
        "depth below disc [R]  tip-vortex radius [R]: mean, standard deviation, min, max over {mean_revolutions} revolutions"
    );
    let stats = |r: &[f64]| {
        let n = r.len() as f64;
        let mean = r.iter().sum::<f64>() / n;
        let sd = (r.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
        let (lo, hi) = r.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        format!("{mean:.3} {sd:.3} {lo:.3} {hi:.3}")
    };
    for ((depth, r), p) in depths.iter().zip(&crossings).zip(&particle_radii) {
        println!(
            "{depth:>20.2}  filaments {} ({} crossings); particles {} ({} steps)",
            stats(r),
            r.len(),
            stats(p),
            p.len()
        );
    }
}
