//! Trim acceptance against thesis table 5.1 and the trim's own guarantees.

use crate::aero::case;
use nalgebra::Vector3;
use rotorphase::aero::interference::{mean_induced_velocity_m_s, overlap_factor};
use rotorphase::aero::{Bemt, OperatingPoint, WakeInterference};
use rotorphase::case::vehicle::{Case, CaseKind};
use rotorphase::geometry::Rotation;
use rotorphase::trim::{TrimError, TrimResult, trim_vehicle};

fn trimmed(name: &str) -> (Case, TrimResult) {
    let c = case(name);
    let r = c.trim(&Bemt::default()).unwrap();
    (c, r)
}

/// Converged from a cold start to |F| < 1 N and |M| < 1 N·m within 10 Newton iterations (issue 3)
/// for the three polygon vehicles and the two ring layouts (issue 21), with the converged flag set.
#[test]
fn newton_converges_cold() {
    for name in ["quad_forward", "hexa_forward", "octa_forward", "ring12_forward", "ring18_forward"] {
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

/// Thesis table 5.1 per rotor: collectives θ₀ over the twist [deg] and mean thrusts [N].
const THESIS: [(&str, &[f64], &[f64]); 2] = [
    ("quad_forward", &[1.0, 2.5, 2.5, 1.0], &[742.4, 777.6, 774.0, 743.3]),
    ("hexa_forward", &[2.1, 2.5, 2.9, 2.9, 2.5, 2.1], &[751.1, 772.5, 760.8, 761.6, 772.7, 750.9]),
];

/// Collectives within ±0.5° of thesis table 5.1 for every rotor of quad and hexa (issue 3).
#[test]
fn collectives_match_thesis() {
    for (name, thesis, _) in THESIS {
        let (_, r) = trimmed(name);
        for (k, (c, t)) in r.state.collective_rad.iter().zip(thesis).enumerate() {
            let got = c.to_degrees();
            assert!((got - t).abs() <= 0.5, "{name} rotor {}: {got}° vs {t}°", k + 1);
        }
    }
}

/// Thrust of every rotor within ±5 % of thesis table 5.1 for quad and hexa (issue 3), and rear
/// rotors carry more than front ones, as in the thesis.
#[test]
fn thrusts_match_thesis() {
    for (name, _, thesis) in THESIS {
        let (c, r) = trimmed(name);
        for (k, (l, t)) in r.state.rotor_loads.iter().zip(thesis).enumerate() {
            assert!((l.thrust_n / t - 1.0).abs() <= 0.05, "{name} rotor {}: {} N vs {t} N", k + 1, l.thrust_n);
        }
        let CaseKind::Vehicle { vehicle, .. } = &c.kind else { unreachable!() };
        let front = vehicle.hubs.iter().position(|h| h.position_m.x > 0.0).unwrap();
        let rear = vehicle.hubs.iter().position(|h| h.position_m.x < 0.0).unwrap();
        assert!(r.state.rotor_loads[rear].thrust_n > r.state.rotor_loads[front].thrust_n);
    }
}

/// The mirror partner of every hub about the x–z plane (the hub at (x, −y, z), 1e-9 m), which must
/// turn the other way.
fn mirror_partners(c: &Case) -> Vec<usize> {
    let CaseKind::Vehicle { vehicle, .. } = &c.kind else { unreachable!() };
    vehicle
        .hubs
        .iter()
        .map(|a| {
            let image = Vector3::new(a.position_m.x, -a.position_m.y, a.position_m.z);
            let b = vehicle.hubs.iter().position(|b| (b.position_m - image).norm() < 1e-9);
            let b = b.unwrap_or_else(|| panic!("{}: rotor {} has no mirror image", c.name, a.number));
            assert_ne!(a.rotation, vehicle.hubs[b].rotation, "{}: rotor {}", c.name, a.number);
            b
        })
        .collect()
}

/// Mirror pairs are counter-rotating mirror images in quad, hexa and octa (k and N+1−k) and in the
/// ring layouts (place j and n+1−j on each ring): equal thrust and interference inflow (1e-9
/// relative) and opposite roll moments.
#[test]
fn mirror_pairs_are_symmetric() {
    for name in ["quad_forward", "hexa_forward", "octa_forward", "ring12_forward", "ring18_forward"] {
        let (c, r) = trimmed(name);
        let (l, dv) = (&r.state.rotor_loads, &r.state.interference_inflow_m_s);
        let partners = mirror_partners(&c);
        if !name.starts_with("ring") {
            assert!(partners.iter().enumerate().all(|(a, &b)| a + b == l.len() - 1), "{name}: {partners:?}");
        }
        for (a, &b) in partners.iter().enumerate() {
            assert!((l[a].thrust_n / l[b].thrust_n - 1.0).abs() < 1e-9, "{name} {a}");
            assert!((l[a].roll_moment_nm + l[b].roll_moment_nm).abs() < 1e-9 * l[a].thrust_n, "{name} {a}");
            assert!((dv[a] - dv[b]).abs() <= 1e-9 * dv[a].abs().max(1.0), "{name} {a}: {dv:?}");
        }
    }
}

/// The ring layouts' trim (issue 21; no thesis reference, so the physics the polygons show): the
/// rotors share the weight, mean thrust m·g/N/cos Θ within 5 % (the rotors' H-forces and the
/// drag carry the rest), every collective inside the admissible 0–20°, and in each ring the
/// rearmost rotors, in the front rotors' wakes, need more collective than the foremost.
#[test]
fn ring_layouts_trim_like_the_polygons() {
    for (name, rings) in [("ring12_forward", [8, 4]), ("ring18_forward", [12, 6])] {
        let (c, r) = trimmed(name);
        let CaseKind::Vehicle { vehicle, .. } = &c.kind else { unreachable!() };
        let n = vehicle.hubs.len() as f64;
        let mean = r.state.rotor_loads.iter().map(|l| l.thrust_n).sum::<f64>() / n;
        let share = vehicle.weight_n() / n / r.state.pitch_attitude_rad.cos();
        assert!((mean / share - 1.0).abs() < 0.05, "{name}: mean thrust {mean} N vs {share} N");
        let coll: Vec<f64> = r.state.collective_rad.iter().map(|c| c.to_degrees()).collect();
        assert!(coll.iter().all(|c| (0.0..=20.0).contains(c)), "{name}: {coll:?}");
        let mut start = 0;
        for count in rings {
            let ring = start..start + count;
            let x = |k: usize| vehicle.hubs[k].position_m.x;
            let front = ring.clone().max_by(|&a, &b| x(a).total_cmp(&x(b))).unwrap();
            let rear = ring.clone().min_by(|&a, &b| x(a).total_cmp(&x(b))).unwrap();
            assert!(coll[rear] > coll[front], "{name}: rear rotor {} vs front {}", rear + 1, front + 1);
            start += count;
        }
        println!(
            "{name}: Θ {:.2}°, collectives {:.2}° to {:.2}°, thrust {:.1} to {:.1} N, power {:.1} kW",
            r.state.pitch_attitude_rad.to_degrees(),
            coll.iter().cloned().fold(f64::MAX, f64::min),
            coll.iter().cloned().fold(f64::MIN, f64::max),
            r.state.rotor_loads.iter().map(|l| l.thrust_n).fold(f64::MAX, f64::min),
            r.state.rotor_loads.iter().map(|l| l.thrust_n).fold(f64::MIN, f64::max),
            r.state.rotor_loads.iter().map(|l| l.power_w).sum::<f64>() / 1e3,
        );
    }
}

/// Wake interference at the trim state: front rotors fly in clean air (Δv = 0 exactly); the rear
/// rotors receive extra inflow, the hexa's rear rotors (3, 4, behind two rotors) more than its
/// middle ones; the full blade loads at the trim state carry the same inflow (hub thrusts equal to
/// the state's, 1e-12 relative), and the rear ccw rotor still peaks on the advancing side
/// (azimuth 250°–310°, SPEC §4).
#[test]
fn trim_state_carries_the_interference() {
    let (qc, q) = trimmed("quad_forward");
    let dv = &q.state.interference_inflow_m_s;
    assert!(dv[0] == 0.0 && dv[3] == 0.0 && dv[1] > 0.5 && dv[2] > 0.5, "quad {dv:?}");
    let (hc, h) = trimmed("hexa_forward");
    let dv = &h.state.interference_inflow_m_s;
    assert!(dv[0] == 0.0 && dv[5] == 0.0, "hexa {dv:?}");
    assert!(dv[2] > dv[1] && dv[1] > 0.0, "hexa {dv:?}");
    let op = rotorphase::trim::FlightCondition::level(hc.air, 28.33).operating_point(h.state.pitch_attitude_rad);
    let own = mean_induced_velocity_m_s(
        h.state.rotor_loads[2].thrust_n,
        hc.air.density_kg_m3,
        hc.rotor.disc_area_m2(),
        &op.hub_velocity_m_s,
        dv[2],
    )
    .unwrap();
    println!(
        "hexa interference inflow {dv:?} m/s (rotor 3: {:.1} % of its own mean induced velocity {own:.3} m/s, \
         {:.1} % of its total normal inflow {:.3} m/s); quad {:?} m/s",
        100.0 * dv[2] / own,
        100.0 * dv[2] / (op.hub_velocity_m_s.z + own + dv[2]),
        op.hub_velocity_m_s.z + own + dv[2],
        q.state.interference_inflow_m_s
    );
    for (c, r) in [(qc, q), (hc, h)] {
        let loads = c.rotor_loads(&Bemt::default(), &r).unwrap();
        for (l, s) in loads.iter().zip(&r.state.rotor_loads) {
            assert!((l.hub.thrust_n / s.thrust_n - 1.0).abs() < 1e-12);
        }
        let CaseKind::Vehicle { vehicle, .. } = &c.kind else { unreachable!() };
        let rear_ccw = vehicle.hubs.iter().position(|h| h.rotation == Rotation::Ccw && h.position_m.x < 0.0);
        let l = &loads[rear_ccw.unwrap()];
        let (j, _) = l
            .thrust_per_span_n_m
            .iter()
            .enumerate()
            .map(|(j, row)| (j, row.iter().cloned().fold(f64::MIN, f64::max)))
            .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        let az = l.azimuth_deg[j];
        assert!((250.0..=310.0).contains(&az), "{}: rear ccw rotor peaks at {az}°", c.name);
        println!("{}: rear ccw rotor peak normal load at {az}°", c.name);
    }
}

/// The interference model's geometry against hand values (1e-12): a rotor 3R straight down a wake
/// gets the development 3/√10; a vertical miss of R multiplies by b²/(b² + R²), b = πR/4; discs
/// touching side by side (2R lateral) and rotors ahead of the disc (s < 0) get nothing.
#[test]
fn interference_geometry() {
    let r = 1.1;
    let d = Vector3::new(-1.0, 0.0, 0.0);
    let behind = overlap_factor(&Vector3::new(-3.0 * r, 0.0, 0.0), &d, r);
    assert!((behind - 3.0 / 10f64.sqrt()).abs() < 1e-12, "{behind}");
    let b = std::f64::consts::PI * r / 4.0;
    let above = overlap_factor(&Vector3::new(-3.0 * r, 0.0, r), &d, r);
    assert!((above - behind * b * b / (b * b + r * r)).abs() < 1e-12, "{above}");
    assert_eq!(overlap_factor(&Vector3::new(-3.0 * r, 2.0 * r, 0.0), &d, r), 0.0);
    assert_eq!(overlap_factor(&Vector3::new(3.0 * r, 0.0, 0.0), &d, r), 0.0);
}

/// The interference model on layouts (κ = 2, its physical upper bound): an isolated rotor, the
/// NASA rig pairs in hover (side by side, wakes going down) and a quad in hover receive exactly
/// nothing; in forward flight a rotor directly behind another receives a positive inflow below
/// κ·v̄ of the one ahead, which receives nothing; mirror-image rotors receive equal inflow (exact).
#[test]
fn interference_model_cases() {
    let model = WakeInterference::new(2.0).unwrap();
    let air = case("quad_forward").air;
    let forward = OperatingPoint::level_flight(air, 28.33, (-10f64).to_radians());
    let hover = OperatingPoint::hover(air);
    let one = model.extra_inflow_m_s(&[Vector3::zeros()], 1.1, &forward, &[735.75], &[0.0]).unwrap();
    assert_eq!(one, vec![0.0]);
    for name in ["nasa_counter_0", "nasa_co_90"] {
        let c = case(name);
        let CaseKind::Rig { hubs, .. } = &c.kind else { unreachable!() };
        let p: Vec<_> = hubs.iter().map(|h| h.position_m).collect();
        let dv = model
            .extra_inflow_m_s(&p, c.rotor.radius_m, &OperatingPoint::hover(c.air), &[4.9, 4.9], &[0.0; 2])
            .unwrap();
        assert_eq!(dv, vec![0.0, 0.0], "{name}");
    }
    let c = case("quad_forward");
    let CaseKind::Vehicle { vehicle, .. } = &c.kind else { unreachable!() };
    let p: Vec<_> = vehicle.hubs.iter().map(|h| h.position_m).collect();
    assert_eq!(model.extra_inflow_m_s(&p, 1.1, &hover, &[735.75; 4], &[0.0; 4]).unwrap(), vec![0.0; 4]);
    let tandem = [Vector3::new(1.65, 0.0, 0.0), Vector3::new(-1.65, 0.0, 0.0)];
    let dv = model.extra_inflow_m_s(&tandem, 1.1, &forward, &[735.75; 2], &[0.0; 2]).unwrap();
    let v_front = mean_induced_velocity_m_s(
        735.75,
        air.density_kg_m3,
        1.1 * 1.1 * std::f64::consts::PI,
        &forward.hub_velocity_m_s,
        0.0,
    )
    .unwrap();
    assert!(dv[0] == 0.0 && dv[1] > 0.0 && dv[1] < 2.0 * v_front, "{dv:?}, v̄ {v_front}");
    let dv = model.extra_inflow_m_s(&p, 1.1, &forward, &[735.75; 4], &[0.0; 4]).unwrap();
    assert!(dv[0] == 0.0 && dv[3] == 0.0 && dv[1] > 0.0 && dv[1] == dv[2], "{dv:?}");
    let none = WakeInterference::default().extra_inflow_m_s(&p, 1.1, &forward, &[735.75; 4], &[0.0; 4]).unwrap();
    assert_eq!(none, vec![0.0; 4]);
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
    let CaseKind::Vehicle { vehicle, flight, interference, trim } = &c.kind else { unreachable!() };
    let strict = rotorphase::trim::TrimOptions { max_iterations: 1, loose_factor: 1.0 + 1e-9, ..*trim };
    let err = trim_vehicle(&Bemt::default(), vehicle, &c.rotor, flight, interference, &strict).unwrap_err();
    assert!(matches!(err, TrimError::NotConverged { ref last } if last.iterations == 1));
    let loose = rotorphase::trim::TrimOptions { max_iterations: 1, loose_factor: 1e6, ..*trim };
    let r = trim_vehicle(&Bemt::default(), vehicle, &c.rotor, flight, interference, &loose).unwrap();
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
