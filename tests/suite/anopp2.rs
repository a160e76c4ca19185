//! Peer comparison with NASA ANOPP2 compact-F1A time histories (tests/data/anopp2, from
//! AcousticAnalogies.jl's verification suite). Acceptance as in that suite: on 128 points over one
//! blade-passing period from the first ANOPP2 time, max |Δp| ≤ 1 % of the ANOPP2 peak-to-peak,
//! thickness and loading separately (4.5 % for the windmilling 200 rpm, θ = −45° loading).

use crate::util::{C, problem};
use nalgebra::Vector3;
use rotorphase::acoustics::{
    BladeSections, CompactRotor, Observer, ObserverTime, Rotation, RotorMotion, SectionLoads, solve,
};
use rotorphase::interp::lagrange4;
use serde_json::Value;
use std::f64::consts::TAU;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/anopp2");

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn read_csv(name: &str) -> Vec<[f64; 3]> {
    std::fs::read_to_string(format!("{DATA}/{name}"))
        .unwrap()
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// Cubic interpolation of a tabulated series at `t` (4 nodes around it).
fn interpolate(rows: &[[f64; 3]], column: usize, t: f64) -> f64 {
    let i = rows.partition_point(|r| r[0] <= t).clamp(2, rows.len() - 2) - 1;
    let nodes = [rows[i - 1], rows[i], rows[i + 1], rows[i + 2]];
    let w = lagrange4([nodes[0][0], nodes[1][0], nodes[2][0], nodes[3][0]], t);
    (0..4).map(|k| w[k] * nodes[k][column]).sum()
}

fn ks_max(x: &[f64], hardness: f64) -> f64 {
    let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    max + x.iter().map(|v| (hardness * (v - max)).exp()).sum::<f64>().ln() / hardness
}

struct Outcome {
    case: String,
    thickness_error: f64,
    loading_error: f64,
}

fn compare(samples_per_revolution: usize) -> Vec<Outcome> {
    let case: Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{DATA}/anopp2_case.json")).unwrap()).unwrap();
    let s = &case["sections"];
    let sections = BladeSections {
        radius_m: numbers(&s["radius_m"]),
        span_m: numbers(&s["span_m"]),
        area_m2: numbers(&s["area_m2"]),
    };
    let mut outcomes = Vec::new();
    for c in case["cases"].as_array().unwrap() {
        let omega = c["omega_rad_s"].as_f64().unwrap();
        let rotor = CompactRotor {
            motion: RotorMotion {
                blades: 2,
                omega_rad_s: omega,
                rotation: Rotation::Ccw,
                axis: Vector3::z(),
                azimuth_zero: Vector3::x(),
                blade1_azimuth_rad: TAU / 4.0,
                hub_m: Vector3::zeros(),
                velocity_m_s: Vector3::new(0.0, 0.0, 5.0),
            },
            sections: sections.clone(),
            loads: SectionLoads::Constant {
                thrust_per_span_n_m: numbers(&c["thrust_per_span_n_m"]),
                drag_per_span_n_m: numbers(&c["drag_per_span_n_m"]),
            },
        };
        for (theta_deg, suffix) in [(0.0_f64, ""), (-45.0, "_theta-45")] {
            let id = c["id"].as_str().unwrap();
            let name = format!("anopp2_{id}{suffix}.csv");
            let reference = read_csv(&name);
            let bpf_period = TAU / omega / 2.0;
            let theta = theta_deg.to_radians();
            let observer = Observer {
                position_m: Vector3::new(theta.cos(), 0.0, theta.sin()) * 30.48,
                velocity_m_s: Vector3::zeros(),
            };
            let run = |window| {
                solve(&problem(vec![rotor.clone()], vec![observer], samples_per_revolution, window)).unwrap().remove(0)
            };
            // The peer's window: 128 points over one blade-passing period, both ends included,
            // from its first observer time, a Kreisselmeier–Steinhauser maximum (hardness 30 over
            // its 4-period observer range) of the arrival times of the elements' τ = 0 signals.
            let arrivals: Vec<f64> = [1.0, -1.0]
                .iter()
                .flat_map(|side| {
                    sections
                        .radius_m
                        .iter()
                        .map(move |r| (observer.position_m - Vector3::new(0.0, side * r, 0.0)).norm() / C)
                })
                .collect();
            let start_s = ks_max(&arrivals, 30.0 / (4.0 * bpf_period));
            let ours = run(Some(ObserverTime { start_s, duration_s: bpf_period * 128.0 / 127.0, samples: 128 }));
            assert!(ours.harmonics.is_none(), "a fixed observer and a moving hub give no periodic signal");
            assert!(
                ours.thickness_pa.iter().chain(&ours.loading_pa).all(|p| p.is_finite()),
                "{name}: non-finite pressure"
            );
            let error = |column: usize, mine: &[f64]| {
                let theirs: Vec<f64> = ours.time_s.iter().map(|&t| interpolate(&reference, column, t)).collect();
                let (lo, hi) =
                    theirs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
                mine.iter().zip(&theirs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / (hi - lo)
            };
            outcomes.push(Outcome {
                case: name,
                thickness_error: error(1, &ours.thickness_pa),
                loading_error: error(2, &ours.loading_pa),
            });
        }
    }
    outcomes
}

#[test]
fn all_22_cases_within_peer_tolerance() {
    let outcomes = compare(256);
    assert_eq!(outcomes.len(), 22);
    let mut failures = Vec::new();
    for o in &outcomes {
        let loading_tolerance = if o.case == "anopp2_omega01_theta-45.csv" { 0.045 } else { 0.01 };
        println!("{:32} thickness {:.5}  loading {:.5}", o.case, o.thickness_error, o.loading_error);
        if !(o.thickness_error <= 0.01 && o.loading_error <= loading_tolerance) {
            failures.push(&o.case);
        }
    }
    let worst = |f: &dyn Fn(&Outcome) -> f64, windmill: bool| {
        outcomes.iter().filter(|o| (o.case == "anopp2_omega01_theta-45.csv") == windmill).map(f).fold(0.0, f64::max)
    };
    println!(
        "ANOPP2 worst max|Δp|/p2p: thickness {:.4}, loading {:.4} (200 rpm θ = −45°: thickness {:.4}, loading {:.4})",
        worst(&|o| o.thickness_error, false),
        worst(&|o| o.loading_error, false),
        worst(&|o| o.thickness_error, true),
        worst(&|o| o.loading_error, true),
    );
    assert!(failures.is_empty(), "outside the peer tolerance: {failures:?}");
}
