//! Climbs and descents (`[manoeuvre] flight_path_angle_deg`): momentum theory for an isolated
//! rotor in axial flight, the trimmed quad on its shipped 6° climb and descent, and the vortex
//! ring state warned about rather than returned silently. Turns and sideslip (`bank_angle_deg`,
//! `sideslip_deg`): the load factor, the roll balance and its sign, mirror symmetry, straight
//! flight unchanged, the banked acoustics, and the full simulation's refusal.

use crate::aero::case;
use nalgebra::Vector3;
use rotorphase::aero::{AeroWarning, Bemt, BemtOptions, OperatingPoint, RotorModel};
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
    use rotorphase::phasing::{Configuration, Placement};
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
    fields_agree_at_moved_observers(&climb, &level, |p| turn(p, -gamma));
}

/// A shipped case's text with `manoeuvre` appended as its `[manoeuvre]` table, at `speed_m_s`
/// instead of the file's speed when given.
fn variant(name: &str, speed_m_s: Option<f64>, manoeuvre: &str) -> Case {
    let mut text = std::fs::read_to_string(format!("{}/cases/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    if let Some(v) = speed_m_s {
        let line = text.lines().find(|l| l.starts_with("speed_m_s =")).unwrap().to_string();
        text = text.replace(&line, &format!("speed_m_s = {v:?}"));
    }
    Case::parse(&format!("{text}\n[manoeuvre]\n{manoeuvre}\n"), &format!("{name}_variant.toml")).unwrap()
}

fn flight_of(c: &Case) -> rotorphase::trim::FlightCondition {
    let CaseKind::Vehicle { flight, .. } = &c.kind else { panic!("{}: not a vehicle", c.name) };
    *flight
}

/// In a steady coordinated level turn the rotors carry the apparent weight W/cos φ (Etkin & Reid,
/// *Dynamics of Flight*, §4.4: n = 1/cos φ). At 10 m/s the drag is small (attitude about −2°), so
/// the total rotor thrust itself is compared: within 1 % (issue 19's acceptance) at 20° and 40° of
/// bank, quad and hexa; the trim meets its tolerances on all five residuals. The shipped 20° turns
/// at 28.33 m/s are printed beside (figures in docs/validation.md).
#[test]
fn a_level_turn_carries_the_load_factor() {
    let model = Bemt::default();
    for (name, speed) in [("quad_forward", Some(10.0)), ("hexa_forward", Some(10.0)), ("quad_forward", None)] {
        for bank in [20.0f64, 40.0] {
            let c = variant(name, speed, &format!("bank_angle_deg = {bank:?}"));
            let r = c.trim(&model).unwrap();
            let (y, l) = (r.state.residual, r.state.lateral_residual);
            assert!(r.converged, "{name} {bank}°: {y:?} {l:?}");
            let CaseKind::Vehicle { vehicle, .. } = &c.kind else { unreachable!() };
            let thrust: f64 = r.state.rotor_loads.iter().map(|l| l.thrust_n).sum();
            let apparent = vehicle.weight_n() / bank.to_radians().cos();
            let off = thrust / apparent - 1.0;
            eprintln!(
                "{name} at {} m/s, bank {bank}°: thrust {thrust:.1} N, W/cos φ {apparent:.1} N ({:+.3} %), attitude \
                 {:.2}°, roll attitude {:.4}°, lateral collective {:.4}°, iterations {}",
                flight_of(&c).speed_m_s,
                100.0 * off,
                r.state.pitch_attitude_rad.to_degrees(),
                r.state.roll_attitude_rad.to_degrees(),
                r.state.lateral_collective_rad.to_degrees(),
                r.state.iterations
            );
            if speed.is_some() {
                assert!(off.abs() < 0.01, "{name} {bank}°: {thrust} N vs {apparent} N");
            }
        }
    }
    for name in ["quad_turn", "hexa_turn"] {
        let r = case(name).trim(&model).unwrap();
        assert!(r.converged, "{name}");
    }
}

/// A bank and a sideslip of 0 are straight level flight exactly: the same validated case (and so
/// the same solution id: zero angles are left out of its serialisation), the same trim and the
/// same acoustic configuration, bit for bit.
#[test]
fn zero_bank_and_sideslip_are_the_level_flight() {
    use rotorphase::phasing::Configuration;
    let model = Bemt::default();
    let level = case("quad_forward");
    let zero = variant("quad_forward", None, "bank_angle_deg = 0.0\nsideslip_deg = 0.0");
    assert_eq!(zero, level);
    assert_eq!(serde_json::to_string(&zero).unwrap(), serde_json::to_string(&level).unwrap());
    assert_eq!(zero.trim(&model).unwrap(), level.trim(&model).unwrap());
    let (a, _) = Configuration::from_case(&zero, &model).unwrap();
    let (b, _) = Configuration::from_case(&level, &model).unwrap();
    assert_eq!(a, b);
}

/// The roll balance of a right turn at 10 m/s, bank 20°: the lateral residual within the trim's
/// tolerances (0.1 N, 0.1 N·m). Its sign: the outer (left) rotors move faster by ω·Δy, and at
/// equal collective a faster rotor here makes more thrust (the advance ratio's gain beats the
/// extra inflow at this small attitude: checked with the model at the trimmed hub velocities), so
/// the outer rotors need less collective than their mirror partners on the inside (4 < 1, 3 < 2)
/// and the lateral collective is positive (raising the right-hand rotors).
#[test]
fn a_turn_balances_the_roll_moment_with_less_collective_outside() {
    let model = Bemt::default();
    let c = variant("quad_forward", Some(10.0), "bank_angle_deg = 20.0");
    let r = c.trim(&model).unwrap();
    let s = &r.state;
    assert!(s.lateral_residual[0].abs() < 0.1 && s.lateral_residual[1].abs() < 0.1, "{:?}", s.lateral_residual);
    let flight = flight_of(&c);
    let CaseKind::Vehicle { vehicle, .. } = &c.kind else { unreachable!() };
    let ops = flight.hub_operating_points(&vehicle.hubs, s.pitch_attitude_rad, s.roll_attitude_rad);
    for (outer, inner) in [(3, 0), (2, 1)] {
        let h = &vehicle.hubs;
        assert!(h[outer].position_m.y > 0.0 && h[inner].position_m.y < 0.0);
        assert!(ops[outer].hub_velocity_m_s.x > ops[inner].hub_velocity_m_s.x, "outer hub faster");
        let collective = 0.5 * (s.collective_rad[outer] + s.collective_rad[inner]);
        let thrust = |k: usize| {
            let rotor = c.rotor.with_rotation(h[k].rotation).with_collective(collective);
            let op = ops[k].with_interference_inflow(s.interference_inflow_m_s[k]);
            model.solve(&rotor, &op).unwrap().hub.thrust_n
        };
        let (t_out, t_in) = (thrust(outer), thrust(inner));
        eprintln!(
            "rotor {} (outer) {:.4}° vs rotor {} (inner) {:.4}°; at equal collective {t_out:.2} N vs {t_in:.2} N",
            outer + 1,
            s.collective_rad[outer].to_degrees(),
            inner + 1,
            s.collective_rad[inner].to_degrees()
        );
        assert!(t_out > t_in, "a faster rotor makes more thrust here");
        assert!(s.collective_rad[outer] < s.collective_rad[inner]);
    }
    assert!(s.lateral_collective_rad > 0.0);
}

/// A left turn is the mirror image of the right turn: the mirror about the x–z plane takes hub k
/// to hub N + 1 − k, and those have opposite rotation senses (k and N + 1 − k differ in parity),
/// which is what a mirrored rotor is; so the layout with its rotation senses is its own mirror
/// image, and the trim of −φ is that of φ with the rotors renumbered, the lateral variables
/// negated. Quad at 10 m/s, hexa and ring12 (its rings mirror place j to n + 1 − j each) at
/// 28.33 m/s, within 1e-6° (measured 1e-9°: with lateral
/// variables below 0.3° the forward-difference Newton paths of ±φ are mirrored but for rounding).
#[test]
fn a_left_turn_mirrors_a_right_turn() {
    let model = Bemt::default();
    // ring12's two Newton paths stop 1e-6° apart at the default 1 N tolerance, so both are driven
    // to 1 mN / 1 mN·m: the claim is about the trimmed state, not where a path stops.
    let tight = "\n[trim]\ntolerance_force_n = 0.001\ntolerance_moment_nm = 0.001";
    for (name, speed, extra) in
        [("quad_forward", Some(10.0), ""), ("hexa_forward", None, ""), ("ring12_forward", None, tight)]
    {
        let case = variant(name, speed, &format!("bank_angle_deg = 20.0{extra}"));
        let right = case.trim(&model).unwrap().state;
        let left = variant(name, speed, &format!("bank_angle_deg = -20.0{extra}")).trim(&model).unwrap().state;
        let n = right.collective_rad.len();
        // Rotor k's mirror image is the hub at (x, −y): N + 1 − k on a polygon, place n + 1 − j on
        // each ring of ring12 (rotors 1–8, 9–12).
        let CaseKind::Vehicle { vehicle, .. } = &case.kind else { unreachable!() };
        let partner = |k: usize| {
            let p = vehicle.hubs[k].position_m;
            vehicle.hubs.iter().position(|h| (h.position_m - Vector3::new(p.x, -p.y, p.z)).norm() < 1e-9).unwrap()
        };
        let close = |a: f64, b: f64| (a - b).abs().to_degrees() < 1e-6;
        for k in 0..n {
            if extra.is_empty() {
                assert_eq!(partner(k), n - 1 - k, "{name}");
            }
            assert!(close(left.collective_rad[k], right.collective_rad[partner(k)]), "{name} rotor {}", k + 1);
        }
        assert!(close(left.pitch_attitude_rad, right.pitch_attitude_rad));
        assert!(close(left.roll_attitude_rad, -right.roll_attitude_rad));
        assert!(close(left.lateral_collective_rad, -right.lateral_collective_rad));
    }
}

/// Sideslip β at 28.33 m/s: the trim balances the side force with a roll attitude into the wind
/// (β > 0, air from the right: right side down). With the rotor forces normal to the discs and
/// every other force along the flight path, F_y = 0 needs the thrust axis in the path's vertical
/// plane: tan φ_b = tan β · sin|Θ| (the pitch tilt seen from a yawed path). The trim's φ_b is
/// within 2 % of that at 10° and 30° (the rotors' in-plane forces are not exactly along the
/// path). −β mirrors +β within 0.005°: not to rounding as in a turn, since the forward
/// differences of a 1.7° roll attitude differ between the two, and each trim stops at its own
/// point inside the tolerances (0.1 N of side force is 0.002° of roll). A sideslip of 0 is level
/// flight (`zero_bank_and_sideslip_are_the_level_flight`).
#[test]
fn sideslip_is_balanced_by_a_roll_into_the_wind() {
    let model = Bemt::default();
    for beta in [10.0f64, 30.0] {
        let r = variant("quad_forward", None, &format!("sideslip_deg = {beta:?}")).trim(&model).unwrap().state;
        let m = variant("quad_forward", None, &format!("sideslip_deg = {:?}", -beta)).trim(&model).unwrap().state;
        let closed = (beta.to_radians().tan() * r.pitch_attitude_rad.abs().sin()).atan();
        eprintln!(
            "sideslip {beta}°: roll attitude {:.4}°, tan β·sin|Θ| gives {:.4}°, attitude {:.3}°, lateral collective {:.4}°",
            r.roll_attitude_rad.to_degrees(),
            closed.to_degrees(),
            r.pitch_attitude_rad.to_degrees(),
            r.lateral_collective_rad.to_degrees()
        );
        assert!((r.roll_attitude_rad / closed - 1.0).abs() < 0.02, "{beta}°");
        assert!(r.lateral_residual[0].abs() < 0.1 && r.lateral_residual[1].abs() < 0.1);
        assert!(((r.roll_attitude_rad + m.roll_attitude_rad).to_degrees()).abs() < 0.005);
        for k in 0..4 {
            assert!((r.collective_rad[k] - m.collective_rad[3 - k]).abs().to_degrees() < 0.005);
        }
    }
}

/// The acoustics of a turn: the rotors translate at the centre of gravity's velocity along +x and
/// the body is banked about that same axis, so the turn's placement is the unbanked one (same
/// loads, attitude and roll attitude) turned by μ about x: every rotor's harmonics at observers x
/// equal the unbanked placement's at R_x(−μ)·x to 1e-9 of the largest. The right bank lifts the
/// left (outer) hubs: rotor 4 stands 2·|y|·sin μ (1.13 m) above rotor 1, within 1 mm (the roll
/// attitude of −0.002° is the difference).
#[test]
fn a_turn_sounds_like_a_rolled_straight_flight() {
    use nalgebra::Vector3;
    use rotorphase::phasing::{Configuration, Placement, place};
    let c = case("quad_turn");
    let (turn, _) = Configuration::from_case(&c, &Bemt::default()).unwrap();
    let mu = turn.placement.bank_angle_rad;
    assert!((mu.to_degrees() - 20.0).abs() < 1e-12);
    let unbanked =
        Configuration { placement: Placement { bank_angle_rad: 0.0, ..turn.placement.clone() }, ..turn.clone() };
    let axes = turn.placement.body_axes();
    let velocity = turn.placement.velocity_m_s();
    let hub_z = |k: usize| place(&turn.loads[k], &turn.placement.hubs[k], &axes, velocity, 0.0).motion.hub_m.z;
    let lift = 2.0 * turn.placement.hubs[3].position_m.y * mu.sin();
    assert!((hub_z(3) - hub_z(0) - lift).abs() < 1e-3, "left hub raised by the right bank: {} m", hub_z(3) - hub_z(0));
    // R(a) turns +y towards +z by a
    let roll =
        |p: Vector3<f64>, a: f64| Vector3::new(p.x, p.y * a.cos() - p.z * a.sin(), p.y * a.sin() + p.z * a.cos());
    fields_agree_at_moved_observers(&turn, &unbanked, |p| roll(p, -mu));
}

/// The full simulation moves every hub at one velocity: it refuses a turn (and a sideslip) with a
/// typed error that names the reason, counted as bad input, rather than simulating straight
/// flight.
#[test]
fn the_full_simulation_refuses_a_turn() {
    use rotorphase::aero::vortex::VortexOptions;
    use rotorphase::simulate::{SimulateError, simulation};
    let model = Bemt::default();
    for c in [case("quad_turn"), variant("quad_forward", None, "sideslip_deg = 5.0")] {
        let trim = c.trim(&model).unwrap();
        let Err(e) = simulation(&c, &trim, &[0.0; 4], VortexOptions::default()) else { panic!("simulated a turn") };
        assert!(matches!(e, SimulateError::Manoeuvre { .. }) && e.is_bad_input(), "{e}");
        assert!(e.to_string().contains("does not model turns"), "{e}");
    }
    let level = case("quad_forward");
    assert!(simulation(&level, &level.trim(&model).unwrap(), &[0.0; 4], VortexOptions::default()).is_ok());
}

/// Every rotor's harmonics of `here` at four observers (ground and hemisphere points) equal those
/// of `there` at the observers moved by `to_there`, to 1e-9 of the largest.
fn fields_agree_at_moved_observers(
    here: &rotorphase::phasing::Configuration,
    there: &rotorphase::phasing::Configuration,
    to_there: impl Fn(nalgebra::Vector3<f64>) -> nalgebra::Vector3<f64>,
) {
    use nalgebra::Vector3;
    use rotorphase::acoustics::ObserverGrid;
    use rotorphase::phasing::{FieldCache, FieldOptions};
    let points: Vec<Vector3<f64>> =
        [(0.0, 0.0, -150.0), (120.0, 60.0, -150.0), (-90.0, -140.0, -150.0), (14.5, 0.0, 3.0)]
            .iter()
            .map(|&(x, y, z)| Vector3::new(x, y, z))
            .collect();
    let options = FieldOptions { bpf_harmonics: 10, samples_per_revolution: 160 };
    let at_here = ObserverGrid::custom("here", points.clone()).unwrap();
    let at_there = ObserverGrid::custom("there", points.into_iter().map(to_there).collect()).unwrap();
    let cache = FieldCache::default();
    for k in 0..here.rotors() {
        let a = here.field(k, &at_here, options, &cache).unwrap();
        let b = there.field(k, &at_there, options, &cache).unwrap();
        let largest = a.harmonics.iter().map(|h| h.norm()).fold(0.0, f64::max);
        let worst = a.harmonics.iter().zip(&b.harmonics).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * largest, "rotor {}: {worst:e} Pa of {largest:e} Pa", k + 1);
    }
}
