//! Full simulation vs fast model in forward flight: per-rotor thrust and induced inflow, the inflow
//! of the rear rotors against an isolated rotor, and the ground sector mean of both models.
//!
//! `cargo run --release --example vortex_forward -- hexa_forward 0,-18,-57,54,-43,58 [STEP_DEG] [SECTOR] [SPEED_M_S] [CORE_OVER_C75] [NEAR_WAKE_DEG]`

use rotorphase::acoustics::{ObserverGrid, Sector};
use rotorphase::aero::vortex::{RotorResult, Simulation, VortexOptions};
use rotorphase::aero::{Bemt, OperatingPoint};
use rotorphase::case::{shipped, vehicle::CaseKind};
use rotorphase::geometry::Hub;
use rotorphase::phasing::{Configuration, FieldOptions};
use rotorphase::simulate;
use std::time::Instant;

/// Induced inflow through the disc averaged over the azimuth and the disc area (weights r·dr) [m/s].
fn mean_inflow(r: &RotorResult) -> f64 {
    let l = &r.loads;
    let w: Vec<f64> = l.section_radius_m.iter().zip(&l.section_span_m).map(|(r, s)| r * s).collect();
    let total: f64 = w.iter().sum();
    r.induced_inflow_m_s.iter().map(|row| row.iter().zip(&w).map(|(v, w)| v * w).sum::<f64>() / total).sum::<f64>()
        / r.induced_inflow_m_s.len() as f64
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("hexa_forward", String::as_str);
    let mut case = shipped::case(name).expect("shipped case").expect("valid case");
    if let (Some(speed), CaseKind::Vehicle { flight, .. }) = (args.get(5), &mut case.kind) {
        flight.speed_m_s = speed.parse().expect("speed [m/s]");
    }
    let (fast, trim) = Configuration::from_case(&case, &Bemt { options: case.model }).expect("trim");
    let phases: Vec<f64> = match args.get(2) {
        Some(p) => p.split(',').map(|v| v.trim().parse::<f64>().expect("phase").to_radians()).collect(),
        None => vec![0.0; fast.rotors()],
    };
    let defaults = VortexOptions::default();
    let options = VortexOptions {
        step_deg: args.get(3).map_or(defaults.step_deg, |s| s.parse().expect("step")),
        core_over_chord75: args.get(6).map_or(defaults.core_over_chord75, |s| s.parse().expect("core / c75")),
        near_wake_deg: args.get(7).map_or(defaults.near_wake_deg, |s| s.parse().expect("near wake [deg]")),
        ..defaults
    };
    let sector = Sector::named(args.get(4).map_or("front", String::as_str)).expect("sector");
    let start = Instant::now();
    let mut sim = simulate::simulation(&case, &trim, &phases, options).expect("set-up");
    let outcome = sim
        .run(&|rev, change| {
            eprintln!("revolution {rev}: change {:.2} % ({:.0} s)", 100.0 * change, start.elapsed().as_secs_f64())
        })
        .expect("simulation");
    println!(
        "{name}, step {}°: {:?}, {} wake segments, {:.0} s",
        options.step_deg,
        outcome.termination,
        outcome.wake_segments,
        start.elapsed().as_secs_f64()
    );
    for w in &outcome.warnings {
        println!("warning: {w}");
    }
    println!(
        "rotor  thrust fast [N]  thrust full [N]  induced inflow full [m/s]  interference inflow (fast model) [m/s]"
    );
    for (k, r) in outcome.rotors.iter().enumerate() {
        println!(
            "{:>5} {:>16.1} {:>16.1} {:>26.3} {:>26.3}",
            k + 1,
            fast.loads[k].hub.thrust_n,
            r.loads.hub.thrust_n,
            mean_inflow(r),
            trim.state.interference_inflow_m_s[k]
        );
    }

    // The same rotor alone at the collective and attitude of the rear rotor with the largest inflow.
    let CaseKind::Vehicle { flight, .. } = &case.kind else { panic!("vehicle case") };
    let rear = (0..fast.rotors())
        .max_by(|&a, &b| trim.state.interference_inflow_m_s[a].total_cmp(&trim.state.interference_inflow_m_s[b]))
        .expect("rotors");
    let op: OperatingPoint = flight.operating_point(trim.state.pitch_attitude_rad);
    let hub = Hub { position_m: nalgebra::Vector3::zeros(), ..fast.placement.hubs[rear] };
    let mut alone = Simulation::for_hubs(&case.rotor, &[hub], &[trim.state.collective_rad[rear]], &[0.0], &op, options)
        .expect("set-up");
    let isolated = alone.run(&|_, _| {}).expect("isolated rotor");
    let (v_iso, v_rear) = (mean_inflow(&isolated.rotors[0]), mean_inflow(&outcome.rotors[rear]));
    println!(
        "rotor {} in the vehicle: induced inflow {:.3} m/s, alone {:.3} m/s: {:+.3} m/s ({:+.1} %); thrust {:.1} N vs {:.1} N alone",
        rear + 1,
        v_rear,
        v_iso,
        v_rear - v_iso,
        100.0 * (v_rear / v_iso - 1.0),
        outcome.rotors[rear].loads.hub.thrust_n,
        isolated.rotors[0].loads.hub.thrust_n
    );

    // Blade thrust harmonics (one blade, peak amplitude) of each rotor, fast and full.
    let harmonics = |t: &[f64], n: usize| -> f64 {
        let m = t.len() as f64;
        let (re, im) = t.iter().enumerate().fold((0.0, 0.0), |(re, im), (j, v)| {
            let a = std::f64::consts::TAU * (n * j) as f64 / m;
            (re + v * a.cos(), im + v * a.sin())
        });
        2.0 * re.hypot(im) / m
    };
    println!("blade thrust harmonics 1, 2, 4, 6, 8, 12/rev [N], fast | full");
    for k in 0..fast.rotors() {
        let (a, b) = (fast.loads[k].blade_thrust_n(), outcome.rotors[k].loads.blade_thrust_n());
        let row = |t: &[f64]| [1, 2, 4, 6, 8, 12].map(|n| format!("{:6.2}", harmonics(t, n))).join(" ");
        println!("rotor {}: {} | {}", k + 1, row(&a), row(&b));
    }
    let full = simulate::full_configuration(&fast, &outcome).expect("configuration");
    let ground = ObserverGrid::thesis_ground();
    let options_fields = FieldOptions::for_harmonics(20, fast.blades());
    let c = simulate::compare(&fast, &full, &ground, Some(&sector), &phases, options_fields).expect("fields");
    let diff: Vec<f64> = c.full_db.iter().zip(&c.fast_db).map(|(a, b)| a - b).collect();
    let (lo, hi) = diff.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), d| (l.min(*d), h.max(*d)));
    println!(
        "ground sector {:?}: fast {:.2} dB, full {:.2} dB, difference {:+.2} dB; map difference {lo:+.1} … {hi:+.1} dB ({:.0} s total)",
        sector,
        c.fast_sector_mean_db,
        c.full_sector_mean_db,
        c.full_sector_mean_db - c.fast_sector_mean_db,
        start.elapsed().as_secs_f64()
    );

    // The interaction alone: the same superposition on isolated rotors of the full model.
    let isolated = simulate::isolated_configuration(&case, &fast, &trim, options).expect("isolated rotors");
    let i = simulate::compare(&isolated, &full, &ground, Some(&sector), &phases, options_fields).expect("fields");
    println!("blade thrust harmonics 1, 2, 4, 6, 8, 12/rev [N], isolated free-wake rotor | full");
    for k in 0..fast.rotors() {
        let (a, b) = (isolated.loads[k].blade_thrust_n(), outcome.rotors[k].loads.blade_thrust_n());
        let row = |t: &[f64]| [1, 2, 4, 6, 8, 12].map(|n| format!("{:6.2}", harmonics(t, n))).join(" ");
        println!("rotor {}: {} | {}", k + 1, row(&a), row(&b));
    }
    let diff: Vec<f64> = i.full_db.iter().zip(&i.fast_db).map(|(a, b)| a - b).collect();
    let (lo, hi) = diff.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), d| (l.min(*d), h.max(*d)));
    println!(
        "isolated vortex rotors superposed {:.2} dB, full {:.2} dB: interaction {:+.2} dB; map difference {lo:+.1} … {hi:+.1} dB; rotor thrust alone {} N ({:.0} s total)",
        i.fast_sector_mean_db,
        i.full_sector_mean_db,
        i.full_sector_mean_db - i.fast_sector_mean_db,
        isolated.loads.iter().map(|l| format!("{:.1}", l.hub.thrust_n)).collect::<Vec<_>>().join(", "),
        start.elapsed().as_secs_f64()
    );
}
