//! Climbs and descents (`[manoeuvre] flight_path_angle_deg`): momentum theory for an isolated
//! rotor in axial flight, the trimmed quad on its shipped 6° climb and descent, and the vortex
//! ring state warned about rather than returned silently.

use crate::aero::case;
use rotorphase::aero::{AeroWarning, Bemt, BemtOptions, OperatingPoint};
use rotorphase::case::vehicle::{Case, CaseKind};
use rotorphase::trim::{TrimOptions, TrimWarning, collective_for_thrust};
use std::f64::consts::FRAC_PI_2;

/// Thrust of one rotor of the 300 kg quad in hover, W/4 [N].
const QUAD_ROTOR_THRUST_N: f64 = 300.0 * 9.80665 / 4.0;

/// Vertical climb at V_c with the thrust held at W/4: the blade-element model's mean induced
/// velocity v̄ follows momentum theory's v_i = −V_c/2 + √((V_c/2)² + v_h²) within 5 % (issue 19),
/// v_h being the model's own hover value, for climbs up to twice v_h. The ideal disc has no tip
/// loss, so the check runs without Prandtl's factor; with it (the default) the factor shrinks as
/// the wake's helix steepens in a climb and v̄ grows above the ideal: the printed figures are the
/// ones in docs/validation.md. The hover v_h beside the ideal √(T/(2ρA)) is printed too (the 30 %
/// root cut-out puts the blade-element mean above the ideal).
#[test]
fn vertical_climb_follows_momentum_theory() {
    let c = case("quad_forward");
    let opts = TrimOptions::default();
    let mean_inflow = |model: &Bemt, climb_m_s: f64| {
        let op = OperatingPoint::straight_flight(c.air, climb_m_s, FRAC_PI_2, 0.0);
        let (_, loads) = collective_for_thrust(model, &c.rotor, &op, QUAD_ROTOR_THRUST_N, &opts).unwrap();
        assert!((loads.hub.thrust_n - QUAD_ROTOR_THRUST_N).abs() < 1.0);
        loads.mean_annulus_inflow_m_s().expect("the blade-element model reports its inflow")
    };
    let ideal_disc = Bemt { options: BemtOptions { tip_loss: false, ..BemtOptions::default() } };
    let default = Bemt::default();
    let ideal = (QUAD_ROTOR_THRUST_N / (2.0 * c.air.density_kg_m3 * c.rotor.disc_area_m2())).sqrt();
    for (label, model) in [("no tip loss", &ideal_disc), ("default, Prandtl tip loss", &default)] {
        let v_h = mean_inflow(model, 0.0);
        eprintln!("{label}: hover mean inflow {v_h:.3} m/s (ideal sqrt(T/2 rho A) {ideal:.3} m/s)");
        for climb in [1.0f64, 2.5, 5.0, 10.0, 20.0] {
            let momentum = -climb / 2.0 + ((climb / 2.0).powi(2) + v_h * v_h).sqrt();
            let got = mean_inflow(model, climb);
            let off = got / momentum - 1.0;
            eprintln!("  climb {climb:5.1} m/s: v {got:.3} m/s, momentum {momentum:.3} m/s, {:+.1} %", 100.0 * off);
            if std::ptr::eq(model, &ideal_disc) {
                assert!(off.abs() < 0.05, "climb {climb} m/s: {got} vs {momentum}");
            }
        }
    }
}

/// Axial descent slower than twice the hover induced velocity is where momentum theory fails
/// (the vortex ring and turbulent wake states): the isolated rotor's solve there and a vehicle
/// trim there carry the warning; a faster descent (the windmill brake state) and the shipped 6°
/// descent at μ = 0.23 do not. (Inside that range the inflow can even jump branch: at this thrust
/// the collective goes from 2.2° at 4 m/s to −1.7° at 4.5 m/s, which is why it is a warning.)
#[test]
fn vortex_ring_state_is_warned_about() {
    let c = case("quad_forward");
    let model = Bemt::default();
    // the collective the momentum inflow asks for in the ring state may be anything
    let opts = TrimOptions { collective_min_rad: -0.3, ..TrimOptions::default() };
    let v_h = (QUAD_ROTOR_THRUST_N / (2.0 * c.air.density_kg_m3 * c.rotor.disc_area_m2())).sqrt();
    let warned = |descent_m_s: f64| {
        let op = OperatingPoint::straight_flight(c.air, descent_m_s, -FRAC_PI_2, 0.0);
        let (_, loads) = collective_for_thrust(&model, &c.rotor, &op, QUAD_ROTOR_THRUST_N, &opts).unwrap();
        loads.warnings.iter().any(|w| matches!(w, AeroWarning::VortexRingState { .. }))
    };
    assert!(!warned(0.0), "hover");
    for ratio in [0.25, 1.0, 1.5] {
        assert!(warned(ratio * v_h), "descent {ratio} v_h, v_h = {v_h:.2} m/s");
    }
    assert!(!warned(2.5 * v_h), "windmill brake state");

    let vertical = Case::parse(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/quad_descent.toml"))
            .unwrap()
            .replace("speed_m_s = 28.33", "speed_m_s = 2.0")
            .replace("flight_path_angle_deg = -6.0", "flight_path_angle_deg = -90.0"),
        "vertical_descent.toml",
    )
    .unwrap();
    let r = vertical.trim(&model).unwrap();
    let rotors_warned: Vec<usize> = r
        .warnings
        .iter()
        .filter_map(|w| match w {
            TrimWarning::Rotor { rotor, warning: AeroWarning::VortexRingState { .. } } => Some(*rotor),
            _ => None,
        })
        .collect();
    assert_eq!(rotors_warned, [1, 2, 3, 4], "every rotor of a 2 m/s vertical descent: {:?}", r.warnings);
    let glide = case("quad_descent").trim(&model).unwrap();
    assert!(!glide.warnings.iter().any(|w| w.to_string().contains("vortex ring")), "{:?}", glide.warnings);
}

/// The shipped 6° climb and descent trim from a cold start to |F| < 1 N, |M| < 1 N·m; the power
/// difference from level flight is about the rate of change of potential energy, W·V·sin γ (the
/// energy method of Leishman, Principles of Helicopter Aerodynamics, 2nd ed., §5.4.2: within 10 %
/// when the attitude change leaves the profile and induced power nearly unchanged).
#[test]
fn climb_and_descent_trim_and_cost_their_potential_energy() {
    let model = Bemt::default();
    let power = |c: &Case, r: &rotorphase::trim::TrimResult| -> f64 {
        assert!(matches!(c.kind, CaseKind::Vehicle { .. }));
        r.state.rotor_loads.iter().map(|l| l.power_w).sum()
    };
    let level_case = case("quad_forward");
    let level = level_case.trim(&model).unwrap();
    let p_level = power(&level_case, &level);
    for name in ["quad_climb", "quad_descent"] {
        let c = case(name);
        let r = c.trim(&model).unwrap();
        let y = r.state.residual;
        assert!(r.converged && y[0].hypot(y[1]) < 1.0 && y[2].abs() < 1.0, "{name}: {y:?}");
        let CaseKind::Vehicle { vehicle, flight, .. } = &c.kind else { unreachable!() };
        let potential = vehicle.weight_n() * flight.climb_rate_m_s();
        let delta = power(&c, &r) - p_level;
        eprintln!(
            "{name}: attitude {:.2}° (level {:.2}°), power {:.2} kW (level {:.2} kW), change {:.2} kW, W·V·sin γ {:.2} kW",
            r.state.pitch_attitude_rad.to_degrees(),
            level.state.pitch_attitude_rad.to_degrees(),
            power(&c, &r) / 1e3,
            p_level / 1e3,
            delta / 1e3,
            potential / 1e3
        );
        assert!((delta / potential - 1.0).abs() < 0.10, "{name}: ΔP {delta} W vs W·V·sin γ {potential} W");
    }
}

/// The acoustics of a climb: rotors and observers move at V·(cos γ, 0, sin γ) through still air,
/// so the climb at attitude Θ is the level flight at attitude Θ − γ seen in axes turned by γ about
/// y. Every rotor's harmonics at observers x equal the level placement's at R(−γ)·x to 1e-9 of
/// the largest (the same FW-H sums in other axes).
#[test]
fn a_climb_sounds_like_a_turned_level_flight() {
    use nalgebra::Vector3;
    use rotorphase::acoustics::ObserverGrid;
    use rotorphase::phasing::{Configuration, FieldCache, FieldOptions, Placement};
    let c = case("quad_climb");
    let (climb, _) = Configuration::from_case(&c, &Bemt::default()).unwrap();
    let gamma = climb.placement.flight_path_angle_rad;
    assert!((gamma.to_degrees() - 6.0).abs() < 1e-12);
    let level = Configuration {
        placement: Placement {
            pitch_attitude_rad: climb.placement.pitch_attitude_rad - gamma,
            flight_path_angle_rad: 0.0,
            ..climb.placement.clone()
        },
        ..climb.clone()
    };
    // R(a) turns +x towards +z by a
    let turn =
        |p: Vector3<f64>, a: f64| Vector3::new(p.x * a.cos() - p.z * a.sin(), p.y, p.x * a.sin() + p.z * a.cos());
    let points: Vec<Vector3<f64>> =
        [(0.0, 0.0, -150.0), (120.0, 60.0, -150.0), (-90.0, -140.0, -150.0), (14.5, 0.0, 3.0)]
            .iter()
            .map(|&(x, y, z)| Vector3::new(x, y, z))
            .collect();
    let grid = |name: &str, pts: Vec<Vector3<f64>>| ObserverGrid {
        name: name.into(),
        points_m: pts,
        panels: None,
        angles_deg: None,
    };
    let options = FieldOptions { bpf_harmonics: 10, samples_per_revolution: 160 };
    let here = grid("climb", points.clone());
    let there = grid("level", points.iter().map(|&p| turn(p, -gamma)).collect());
    let cache = FieldCache::default();
    for k in 0..climb.rotors() {
        let a = climb.field(k, &here, options, &cache).unwrap();
        let b = level.field(k, &there, options, &cache).unwrap();
        let largest = a.harmonics.iter().map(|h| h.norm()).fold(0.0, f64::max);
        let worst = a.harmonics.iter().zip(&b.harmonics).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * largest, "rotor {}: {worst:e} Pa of {largest:e} Pa", k + 1);
    }
}
