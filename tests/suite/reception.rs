//! Absorption and ground reflection against their definitions: the level of every harmonic falls by
//! α(f)·r exactly; a microphone on a hard ground hears +6.02 dB; above it the interference dips fall
//! where the image path is half a wavelength longer; the Doppler factor against the kinematics of
//! reception; and the refusals.

use crate::util::{C, RING, polar_point, problem};
use nalgebra::Vector3;
use rotorphase::acoustics::propagation::{Absorption, Ground, ImpedanceModel};
use rotorphase::acoustics::received::{Propagation, doppler_factor, emission_ray, solve_received};
use rotorphase::acoustics::{Observer, ObserverGrid};
use rotorphase::aero::Bemt;
use rotorphase::case::shipped;
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions, PhasingError};

const AIR: Absorption = Absorption { temperature_c: 20.0, relative_humidity_pct: 70.0, pressure_kpa: 101.325 };

fn hard(height_m: f64) -> Ground {
    Ground { height_m, flow_resistivity_kpa_s_m2: None, model: ImpedanceModel::DelanyBazley }
}

/// A hovering ring rotor (tests/data/README.md) heard by observers that stay put.
fn ring_at(points: &[Vector3<f64>]) -> rotorphase::acoustics::FwhProblem {
    let observers = points.iter().map(|&p| Observer { position_m: p, velocity_m_s: Vector3::zeros() }).collect();
    problem(vec![RING.hovering()], observers, 256, None)
}

fn order_db(h: &rotorphase::acoustics::Harmonics, n: usize) -> f64 {
    rotorphase::acoustics::signal::tone_spl_db(h.amplitude_pa(n))
}

#[test]
fn absorption_lowers_every_harmonic_by_alpha_times_distance() {
    // the ring rotor, 150 m away 30° below the disc: every shaft order to 40 falls by α(f_n)·r
    // relative to free field (exact by construction of the filter; 1e-9 dB is rounding)
    let point = polar_point(150.0, 120.0);
    let p = ring_at(&[point]);
    let free = solve_received(&p, &Propagation::default()).unwrap().remove(0);
    let lossy = solve_received(&p, &Propagation { absorption: Some(AIR), ground: None }).unwrap().remove(0);
    let (f, l) = (free.harmonics.unwrap().total, lossy.harmonics.unwrap().total);
    let r = point.norm();
    for n in (2..=40).step_by(2) {
        let frequency = n as f64 * f.fundamental_hz;
        let expected = AIR.coefficient_db_per_m(frequency) * r;
        let drop = order_db(&f, n) - order_db(&l, n);
        assert!((drop - expected).abs() < 1e-9, "order {n} ({frequency:.1} Hz): {drop} dB, α·r = {expected} dB");
    }
    // the time series carries the same filter: analysed again it gives the filtered harmonics
    // (1e-9 of the largest: rounding)
    let period = 1.0 / f.fundamental_hz;
    let again = rotorphase::acoustics::Harmonics::from_one_period(&lossy.total_pa, lossy.time_s[0], period);
    let largest = l.coefficients.iter().map(|c| c.norm()).fold(0.0, f64::max);
    for (n, (a, b)) in again.coefficients.iter().zip(&l.coefficients).enumerate() {
        assert!((a - b).norm() < 1e-9 * largest, "order {}: series {a} vs harmonics {b}", n + 1);
    }
}

#[test]
fn a_vehicle_field_falls_by_alpha_times_distance() {
    // the same through the phase engine: NASA single rotor, one observer 150 m out and 150 m down
    let case = shipped::case("nasa_single").unwrap().unwrap();
    let (free, _) = Configuration::from_case(&case, &Bemt::default()).unwrap();
    let lossy = Configuration { propagation: Propagation { absorption: Some(AIR), ground: None }, ..free.clone() };
    let point = Vector3::new(150.0, 0.0, -150.0);
    let grid = ObserverGrid::custom("one", vec![point]).unwrap();
    let options = FieldOptions::default();
    let a = free.field(0, &grid, options, &FieldCache::default()).unwrap();
    let b = lossy.field(0, &grid, options, &FieldCache::default()).unwrap();
    let r = (point - free.placement.hubs[0].position_m).norm();
    for m in 0..a.orders.len() {
        let frequency = a.orders[m] as f64 * a.fundamental_hz;
        let drop = 20.0 * (a.at(0, m).norm() / b.at(0, m).norm()).log10();
        let expected = AIR.coefficient_db_per_m(frequency) * r;
        assert!((drop - expected).abs() < 1e-9, "BPF×{}: {drop} dB vs α·r {expected} dB", m + 1);
    }
}

#[test]
fn a_microphone_on_hard_ground_hears_six_decibels_more() {
    // image path = direct path: pressure doubled, 20·log10 2 = 6.0206 dB on every harmonic
    // (criterion 0.05 dB)
    let point = Vector3::new(120.0, 40.0, -150.0);
    let p = ring_at(&[point]);
    let free = solve_received(&p, &Propagation::default()).unwrap().remove(0).harmonics.unwrap().total;
    let ground = Propagation { absorption: None, ground: Some(hard(-150.0)) };
    let both = solve_received(&p, &ground).unwrap().remove(0).harmonics.unwrap().total;
    let mut worst = 0.0f64;
    for n in (2..=40).step_by(2) {
        let gain = order_db(&both, n) - order_db(&free, n);
        worst = worst.max((gain - 20.0 * 2f64.log10()).abs());
        assert!((gain - 6.0206).abs() < 0.05, "order {n}: {gain} dB");
    }
    println!("on the ground: every harmonic within {worst:.1e} dB of 20·log10 2");
}

#[test]
fn interference_dips_fall_where_the_image_path_is_half_a_wavelength_longer() {
    // a microphone 1.2 m above a hard ground 150 m below the hovering ring rotor, at the horizontal
    // distance d where the image path is longer by half the BPF's wavelength: the BPF cancels (a
    // dip, here more than 15 dB below free field), the second harmonic (Δr = λ) adds in phase
    // (free field + 20·log10(1 + r₁/r₂) within 0.3 dB: the two rays leave the rotor at slightly
    // different angles) and the third (Δr = 3λ/2) dips again.
    let (depth, h) = (150.0_f64, 1.2_f64);
    let bpf = RING.blades as f64 * RING.rpm / 60.0;
    let excess = |d: f64| (d * d + (depth + h).powi(2)).sqrt() - (d * d + (depth - h).powi(2)).sqrt();
    let target = C / (2.0 * bpf);
    let (mut lo, mut hi) = (0.0, 150.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) > target { lo = mid } else { hi = mid }
    }
    let d = 0.5 * (lo + hi);
    let point = Vector3::new(d, 0.0, -depth + h);
    let p = ring_at(&[point]);
    let free = solve_received(&p, &Propagation::default()).unwrap().remove(0).harmonics.unwrap().total;
    let ground = Propagation { absorption: None, ground: Some(hard(-depth)) };
    let both = solve_received(&p, &ground).unwrap().remove(0).harmonics.unwrap().total;
    let r1 = point.norm();
    let r2 = Vector3::new(d, 0.0, -depth - h).norm();
    let b = RING.blades;
    let change = |m: usize| order_db(&both, m * b) - order_db(&free, m * b);
    println!("d = {d:.2} m: BPF {:+.2} dB, 2 BPF {:+.2} dB, 3 BPF {:+.2} dB", change(1), change(2), change(3));
    assert!(change(1) < -15.0, "BPF at Δr = λ/2 (d = {d:.2} m): {:.2} dB", change(1));
    let peak = 20.0 * (1.0 + r1 / r2).log10();
    assert!((change(2) - peak).abs() < 0.3, "2 BPF at Δr = λ: {:.2} dB vs {peak:.2} dB", change(2));
    assert!(change(3) < -15.0, "3 BPF at Δr = 3λ/2: {:.2} dB", change(3));
}

#[test]
fn doppler_factor_and_emission_ray_match_the_reception_times() {
    // a source at V along x; an observer fixed in the air. Reception time t(τ) = τ + |o − x_s(τ)|/c:
    // the received frequency over the emitted is 1/t'(τ) (central difference, h = 1 µs) — criterion
    // 1e-6 relative — and the emission ray from the relative position at reception equals
    // o − x_s(τ) to 1e-9 m.
    let velocity = Vector3::new(28.33, 0.0, 0.0);
    let source = |tau: f64| velocity * tau;
    let reception = |o: Vector3<f64>, tau: f64| tau + (o - source(tau)).norm() / C;
    for o in [Vector3::new(-300.0, 20.0, -150.0), Vector3::new(0.0, 0.0, -150.0), Vector3::new(250.0, -80.0, -150.0)] {
        let tau = 2.0;
        let t = reception(o, tau);
        let relative = o - source(t);
        let ray = emission_ray(relative, velocity, C);
        assert!((ray - (o - source(tau))).norm() < 1e-9, "ray {ray:?}");
        let h = 1e-6;
        let slope = (reception(o, tau + h) - reception(o, tau - h)) / (2.0 * h);
        let factor = doppler_factor(ray, velocity, C);
        println!("{o:?}: Doppler factor {factor:.9}, 1/t' {:.9}", 1.0 / slope);
        assert!((factor * slope - 1.0).abs() < 1e-6, "{o:?}: factor {factor}, 1/t' {}", 1.0 / slope);
    }
}

#[test]
fn refusals_name_what_is_wrong() {
    // absorption on an observer fixed in the medium (its signal is not periodic): refused
    let still = problem(
        vec![RING.rotor(Vector3::z(), Vector3::x(), Vector3::zeros(), Vector3::new(10.0, 0.0, 0.0))],
        vec![Observer { position_m: Vector3::new(0.0, 0.0, -100.0), velocity_m_s: Vector3::zeros() }],
        64,
        None,
    );
    let absorbing = Propagation { absorption: Some(AIR), ground: None };
    let e = solve_received(&still, &absorbing).unwrap_err();
    assert!(e.to_string().contains("moving with the rotor"), "{e}");
    // an observer below the ground
    let p = ring_at(&[Vector3::new(0.0, 50.0, -160.0)]);
    let e = solve_received(&p, &Propagation { absorption: None, ground: Some(hard(-150.0)) }).unwrap_err();
    assert!(e.to_string().contains("below the ground"), "{e}");
    // a climbing vehicle with a ground: its image does not move with the observers
    let case = shipped::case("quad_climb").unwrap().unwrap();
    let (climb, _) = Configuration::from_case(&case, &Bemt::default()).unwrap();
    let grounded = Configuration { propagation: Propagation { absorption: None, ground: Some(hard(-151.2)) }, ..climb };
    let grid = ObserverGrid::custom("one", vec![Vector3::new(0.0, 0.0, -150.0)]).unwrap();
    let e = grounded.field(0, &grid, FieldOptions::default(), &FieldCache::default()).unwrap_err();
    assert!(matches!(&e, PhasingError::Options(m) if m.contains("level flight")), "{e}");
}

#[test]
fn case_files_take_absorption_and_ground_and_keep_free_field_ids() {
    // [atmosphere.absorption] and [atmosphere.ground] reach the configuration; without them the
    // canonical case (which solution ids hash) is what it was
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/quad_forward.toml")).unwrap();
    let plain = rotorphase::case::vehicle::Case::parse(&text, "quad_forward").unwrap();
    let with = text.replace(
        "[blade]",
        "[atmosphere.absorption]\ntemperature_c = 20.0\nrelative_humidity_pct = 70.0\npressure_kpa = 101.325\n\n\
         [atmosphere.ground]\nheight_m = -151.2\nflow_resistivity_kpa_s_m2 = 200.0\nmodel = \"miki\"\n\n[blade]",
    );
    let case = rotorphase::case::vehicle::Case::parse(&with, "quad_forward").unwrap();
    assert_eq!(case.propagation.absorption, Some(AIR));
    let ground = case.propagation.ground.unwrap();
    assert_eq!(
        (ground.height_m, ground.flow_resistivity_kpa_s_m2, ground.model),
        (-151.2, Some(200.0), ImpedanceModel::Miki)
    );
    let canonical = serde_json::to_string(&plain).unwrap();
    assert!(!canonical.contains("propagation"), "free field leaves the canonical case unchanged");
    assert!(serde_json::to_string(&case).unwrap().contains("propagation"));
    let bad = text.replace("[blade]", "[atmosphere.absorption]\ntemperature_c = 20.0\nrelative_humidity_pct = 170.0\npressure_kpa = 101.325\n\n[blade]");
    let e = rotorphase::case::vehicle::Case::parse(&bad, "quad_forward").unwrap_err();
    assert!(e.to_string().contains("atmosphere.absorption"), "{e}");
}
