//! Trim acceptance against thesis table 5.1 and the trim's own guarantees.

use crate::aero::case;
use rotorphase::aero::Bemt;
use rotorphase::case::vehicle::{Case, CaseKind};
use rotorphase::trim::{TrimError, TrimResult, trim_vehicle};

fn trimmed(name: &str) -> (Case, TrimResult) {
    let c = case(name);
    let r = c.trim(&Bemt::default()).unwrap();
    (c, r)
}

/// Converged from a cold start to |F| < 1 N and |M| < 1 N·m within 10 Newton iterations (issue 3)
/// for all three vehicles, with the converged flag set.
#[test]
fn newton_converges_cold() {
    for name in ["quad_forward", "hexa_forward", "octa_forward"] {
        let (_, r) = trimmed(name);
        let y = r.state.residual;
        assert!(r.converged, "{name}");
        assert!(y[0].hypot(y[1]) < 1.0 && y[2].abs() < 1.0, "{name}: {y:?}");
        assert!(r.state.iterations <= 10, "{name}: {} iterations", r.state.iterations);
    }
}

/// Attitudes of thesis table 5.1: quad −9.3° ± 1°, hexa −12.1° ± 1°.
#[test]
fn attitudes_match_thesis() {
    for (name, theta) in [("quad_forward", -9.3), ("hexa_forward", -12.1)] {
        let (_, r) = trimmed(name);
        let got = r.state.pitch_attitude_rad.to_degrees();
        assert!((got - theta).abs() <= 1.0, "{name}: Θ {got}°");
    }
}

/// Hexa collectives within ±0.5° of thesis table 5.1, [2.1, 2.5, 2.9, 2.9, 2.5, 2.1].
#[test]
fn hexa_collectives_match_thesis() {
    let (_, r) = trimmed("hexa_forward");
    let thesis = [2.1, 2.5, 2.9, 2.9, 2.5, 2.1];
    for (k, (c, t)) in r.state.collective_rad.iter().zip(thesis).enumerate() {
        let got = c.to_degrees();
        assert!((got - t).abs() <= 0.5, "rotor {}: {got}° vs {t}°", k + 1);
    }
}

/// The total rotor thrust (set by weight and drag) within ±5 % of the sum of thesis table 5.1, and
/// rear rotors carry more than front ones, as in the thesis.
#[test]
fn total_thrust_matches_thesis() {
    let cases = [
        ("quad_forward", vec![742.4, 777.6, 774.0, 743.3]),
        ("hexa_forward", vec![751.1, 772.5, 760.8, 761.6, 772.7, 750.9]),
    ];
    for (name, thesis) in cases {
        let (c, r) = trimmed(name);
        let total: f64 = r.state.rotor_loads.iter().map(|l| l.thrust_n).sum();
        let want: f64 = thesis.iter().sum();
        assert!((total / want - 1.0).abs() <= 0.05, "{name}: {total} N vs {want} N");
        let CaseKind::Vehicle { vehicle, .. } = &c.kind else { unreachable!() };
        let front = vehicle.hubs.iter().position(|h| h.position_m.x > 0.0).unwrap();
        let rear = vehicle.hubs.iter().position(|h| h.position_m.x < 0.0).unwrap();
        assert!(r.state.rotor_loads[rear].thrust_n > r.state.rotor_loads[front].thrust_n);
    }
}

/// Mirror pairs (k, N+1−k) are counter-rotating mirror images: equal thrust (1e-9 relative) and
/// opposite roll moments.
#[test]
fn mirror_pairs_are_symmetric() {
    let (_, r) = trimmed("quad_forward");
    let l = &r.state.rotor_loads;
    for (a, b) in [(0, 3), (1, 2)] {
        assert!((l[a].thrust_n / l[b].thrust_n - 1.0).abs() < 1e-9);
        assert!((l[a].roll_moment_nm + l[b].roll_moment_nm).abs() < 1e-9 * l[a].thrust_n);
    }
}

/// In hover (speed 0) the trim is level, all collectives equal and each rotor carries W/N
/// (0.1 N, the trim tolerance); the hover collective is the manned-rotor hover value (0.01°).
#[test]
fn hover_trim_is_level_and_even() {
    let mut c = case("quad_forward");
    let CaseKind::Vehicle { flight, .. } = &mut c.kind else { unreachable!() };
    flight.speed_m_s = 0.0;
    let r = c.trim(&Bemt::default()).unwrap();
    assert!(r.state.pitch_attitude_rad.abs() < 1e-4);
    for l in &r.state.rotor_loads {
        assert!((l.thrust_n - 300.0 * 9.80665 / 4.0).abs() < 0.1, "{}", l.thrust_n);
    }
    let c0 = r.state.collective_rad[0];
    assert!(r.state.collective_rad.iter().all(|c| (c - c0).abs().to_degrees() < 0.01));
}

/// A vehicle too heavy to lift (the rotors stall below 20° or need more) is a typed error carrying
/// the last state, which shows the missing lift; never a panic, never a result.
#[test]
fn too_heavy_is_an_error_with_state() {
    for mass_kg in [1500.0, 30_000.0] {
        let mut c = case("quad_forward");
        let CaseKind::Vehicle { vehicle, .. } = &mut c.kind else { unreachable!() };
        vehicle.mass_kg = mass_kg;
        let last = match c.trim(&Bemt::default()) {
            Err(TrimError::CollectiveOutOfRange { last, collective_deg, .. }) => {
                assert!(collective_deg > 20.0, "{mass_kg} kg: {collective_deg}°");
                last
            }
            Err(TrimError::NotConverged { last }) => last,
            other => panic!("{mass_kg} kg: expected a trim error, got {other:?}"),
        };
        assert_eq!(last.collective_rad.len(), 4);
        // Lift short by at least a third of the weight.
        assert!(last.residual[1] < -mass_kg * 9.80665 / 3.0, "{:?}", last.residual);
    }
}

/// Stopping after one iteration with a tiny loose factor is an error with the last state; with a
/// generous loose factor it is a result flagged not converged, with a warning.
#[test]
fn iteration_limit_is_never_silent() {
    let c = case("hexa_forward");
    let CaseKind::Vehicle { vehicle, flight, trim } = &c.kind else { unreachable!() };
    let strict = rotorphase::trim::TrimOptions { max_iterations: 1, loose_factor: 1.0 + 1e-9, ..*trim };
    let err = trim_vehicle(&Bemt::default(), vehicle, &c.rotor, flight, &strict).unwrap_err();
    assert!(matches!(err, TrimError::NotConverged { ref last } if last.iterations == 1));
    let loose = rotorphase::trim::TrimOptions { max_iterations: 1, loose_factor: 1e6, ..*trim };
    let r = trim_vehicle(&Bemt::default(), vehicle, &c.rotor, flight, &loose).unwrap();
    assert!(!r.converged);
    assert!(r.warnings.iter().any(|w| matches!(w, rotorphase::trim::TrimWarning::ConvergedLoosely { .. })));
}

/// Fixed-pitch rig: loads without trimming, iterations 0; counter-rotating pair thrust = 2 × single
/// (isolated rotors, 1e-9 relative).
#[test]
fn rig_reports_loads_without_trim() {
    let (_, single) = trimmed("nasa_single");
    let (_, pair) = trimmed("nasa_counter_90");
    assert_eq!(pair.state.iterations, 0);
    let t1 = single.state.rotor_loads[0].thrust_n;
    let sum: f64 = pair.state.rotor_loads.iter().map(|l| l.thrust_n).sum();
    assert!((sum / (2.0 * t1) - 1.0).abs() < 1e-9);
}

/// A hover thrust beyond the rotor's reach (it stalls first) is an error with the last state.
#[test]
fn unreachable_hover_thrust_is_an_error() {
    let c = case("quad_forward");
    let op = rotorphase::aero::OperatingPoint::hover(c.air);
    let err = rotorphase::trim::collective_for_thrust(
        &Bemt::default(),
        &c.rotor,
        &op,
        20_000.0,
        &rotorphase::trim::TrimOptions::default(),
    )
    .unwrap_err();
    match err {
        TrimError::CollectiveOutOfRange { last, .. } | TrimError::NotConverged { last } => {
            assert!(last.residual[1] < -10_000.0, "{:?}", last.residual)
        }
        other => panic!("{other:?}"),
    }
}
