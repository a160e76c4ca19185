//! Case files: the sixteen shipped cases, and clear errors for bad input (file, key, line).

use crate::aero::case;
use rotorphase::case::vehicle::{Case, CaseError, CaseKind, MAX_AZIMUTH_STEPS, MAX_RIG_ROTORS, MAX_SECTIONS};
use std::process::Command;

const ALL: [&str; 16] = [
    "nasa_single",
    "nasa_counter_0",
    "nasa_counter_90",
    "nasa_co_0",
    "nasa_co_45",
    "nasa_co_90",
    "quad_forward",
    "hexa_forward",
    "octa_forward",
    "quad_slow",
    "quad_climb",
    "quad_descent",
    "quad_turn",
    "hexa_turn",
    "ring12_forward",
    "ring18_forward",
];

fn text(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("cases/{name}.toml"));
    std::fs::read_to_string(path).unwrap()
}

/// All sixteen cases load; they share one blade (table and calibration offset), so the rig
/// calibration is the one the vehicles fly with.
#[test]
fn shipped_cases_load_with_one_blade() {
    let reference = case("nasa_single").rotor.blade;
    for name in ALL {
        let c = case(name);
        assert_eq!(c.name, name);
        assert_eq!(c.rotor.blade, reference, "{name}");
        match (&c.kind, name.starts_with("nasa")) {
            (CaseKind::Rig { hubs, .. }, true) => assert!(!hubs.is_empty()),
            (CaseKind::Vehicle { .. }, false) => {}
            _ => panic!("{name}: wrong kind"),
        }
    }
}

/// Rig phases and rotation senses of SPEC §7 (cases b–f).
#[test]
fn rig_layouts_follow_spec() {
    for (name, rot2, phase) in [
        ("nasa_counter_0", "cw", 0.0),
        ("nasa_counter_90", "cw", 90.0),
        ("nasa_co_0", "ccw", 0.0),
        ("nasa_co_45", "ccw", 45.0),
        ("nasa_co_90", "ccw", 90.0),
    ] {
        let CaseKind::Rig { hubs, phases_rad } = case(name).kind else { panic!() };
        assert!((hubs[0].position_m.y - 0.2).abs() < 1e-12 && (hubs[1].position_m.y + 0.2).abs() < 1e-12);
        assert_eq!(format!("{:?}", hubs[1].rotation).to_lowercase(), rot2);
        assert!((phases_rad[1].to_degrees() - phase).abs() < 1e-12);
    }
}

fn parse_err(src: &str) -> (String, String, usize) {
    match Case::parse(src, "bad.toml") {
        Err(CaseError::Schema { file, key, line, message }) | Err(CaseError::Invalid { file, key, line, message }) => {
            assert_eq!(file, "bad.toml");
            (key, message, line)
        }
        other => panic!("expected a schema error, got {other:?}"),
    }
}

fn line_of(src: &str, needle: &str) -> usize {
    src.lines().position(|l| l.contains(needle)).unwrap() + 1
}

/// Bad input: one check per kind, each naming the file, the key and the line.
#[test]
fn unknown_key() {
    let src = text("quad_forward").replace("radius_m = 1.1", "radius_m = 1.1\nradius_in = 43.3");
    let (key, message, line) = parse_err(&src);
    assert!(message.contains("radius_in"), "{message}");
    assert!(key.contains("rotor"), "{key}");
    assert_eq!(line, line_of(&src, "radius_in"));
}

#[test]
fn missing_key() {
    let src = text("quad_forward").replace("mass_kg = 300.0\n", "");
    let (key, message, line) = parse_err(&src);
    assert!(message.contains("mass_kg"), "{message}");
    assert!(key.contains("vehicle"), "{key}");
    assert_eq!(line, line_of(&src, "[vehicle]"));
}

#[test]
fn wrong_type() {
    let src = text("hexa_forward").replace("speed_m_s = 28.33", "speed_m_s = \"fast\"");
    let (key, _, line) = parse_err(&src);
    assert_eq!(key, "flight.speed_m_s");
    assert_eq!(line, line_of(&src, "\"fast\""));
}

#[test]
fn unusable_value() {
    let src = text("hexa_forward").replace("adjacent_hub_distance_m = 3.5", "adjacent_hub_distance_m = 1.5");
    let (key, message, line) = parse_err(&src);
    assert_eq!(key, "vehicle.adjacent_hub_distance_m");
    assert!(message.contains("overlap"), "{message}");
    assert_eq!(line, line_of(&src, "adjacent_hub_distance_m = 1.5"));
}

/// A wake far-downwash factor outside 0–4 (negative: an upwash from every wake) is rejected.
/// A flight-path angle beyond vertical, and a manoeuvre on a hovering rig, are refused at their
/// keys and lines.
#[test]
fn flight_path_angle_beyond_vertical() {
    let src = text("quad_climb").replace("flight_path_angle_deg = 6.0", "flight_path_angle_deg = 95.0");
    let (key, message, line) = parse_err(&src);
    assert_eq!(key, "manoeuvre.flight_path_angle_deg");
    assert!(message.contains("95") && message.contains("90°"), "{message}");
    assert_eq!(line, line_of(&src, "flight_path_angle_deg ="));
    let rig = format!("{}\n[manoeuvre]\nflight_path_angle_deg = 5.0\n", text("nasa_single"));
    let (key, message, _) = parse_err(&rig);
    assert_eq!(key, "manoeuvre", "{message}");
}

/// A bank of 60° or more (load factor 2), a turn or sideslip in hover or in a climb, a turn
/// tighter than twice the hub circle, and a sideslip beyond 30° are refused at their keys and
/// lines, naming the limit.
#[test]
fn turns_out_of_range_or_without_speed() {
    let with = |src: &str, table: &str| {
        format!(
            "{src}
[manoeuvre]
{table}
"
        )
    };
    let quad = text("quad_forward");
    let src = with(&quad, "bank_angle_deg = -60.0");
    let (key, message, line) = parse_err(&src);
    assert_eq!(key, "manoeuvre.bank_angle_deg");
    assert!(message.contains("-60") && message.contains("60°"), "{message}");
    assert_eq!(line, line_of(&src, "bank_angle_deg ="));
    let hover = with(&quad.replace("speed_m_s = 28.33", "speed_m_s = 0.0"), "bank_angle_deg = 10.0");
    let (key, message, _) = parse_err(&hover);
    assert_eq!(key, "manoeuvre.bank_angle_deg");
    assert!(message.contains("needs speed") && message.contains("flight.speed_m_s"), "{message}");
    let climb = text("quad_climb").replace(
        "flight_path_angle_deg = 6.0",
        "flight_path_angle_deg = 6.0
bank_angle_deg = 10.0",
    );
    let (key, message, _) = parse_err(&climb);
    assert_eq!(key, "manoeuvre.bank_angle_deg");
    assert!(message.contains("level flight"), "{message}");
    let (key, message, _) = parse_err(&with(&quad, "sideslip_deg = 31.0"));
    assert_eq!(key, "manoeuvre.sideslip_deg");
    assert!(message.contains("30°"), "{message}");
    let (key, message, _) =
        parse_err(&with(&quad.replace("speed_m_s = 28.33", "speed_m_s = 0.0"), "sideslip_deg = 5.0"));
    assert_eq!(key, "manoeuvre.sideslip_deg");
    assert!(message.contains("needs speed"), "{message}");
    assert!(Case::parse(&with(&quad, "bank_angle_deg = 59.9"), "steep.toml").is_ok());
    // At 2 m/s a 45° bank turns on 0.41 m, inside the quad's 2.33 m hub circle.
    let slow = with(&quad.replace("speed_m_s = 28.33", "speed_m_s = 2.0"), "bank_angle_deg = 45.0");
    let (key, message, _) = parse_err(&slow);
    assert_eq!(key, "manoeuvre.bank_angle_deg");
    assert!(message.contains("radius of 0.41 m") && message.contains("2.33 m"), "{message}");
}

#[test]
fn unusable_interference_factor() {
    let src = text("quad_forward").replace("wake_far_downwash_factor = 1.05", "wake_far_downwash_factor = -1.0");
    let (key, message, line) = parse_err(&src);
    assert_eq!(key, "vehicle.wake_far_downwash_factor");
    assert!(message.contains("0 to 4"), "{message}");
    assert_eq!(line, line_of(&src, "wake_far_downwash_factor = -1.0"));
}

#[test]
fn mismatched_table_lengths() {
    let src = text("nasa_single").replace("twist_deg = [16.00, ", "twist_deg = [");
    let (key, message, line) = parse_err(&src);
    assert_eq!(key, "blade.twist_deg");
    assert!(message.contains("14 entries"), "{message}");
    assert_eq!(line, line_of(&src, "twist_deg = ["));
}

/// Resolutions above the case-file limits are refused with the key and the limit named; the
/// limits themselves are accepted.
#[test]
fn resolution_over_the_limit() {
    let with_model = |body: &str| format!("{}\n[model]\n{body}\n", text("nasa_single"));
    let src = with_model(&format!("azimuth_steps = {}", MAX_AZIMUTH_STEPS + 2));
    let (key, message, line) = parse_err(&src);
    assert_eq!(key, "model.azimuth_steps");
    assert!(message.contains(&MAX_AZIMUTH_STEPS.to_string()), "{message}");
    assert_eq!(line, line_of(&src, "azimuth_steps ="));

    let src = with_model(&format!("sections = {}\nazimuth_steps = 360", MAX_SECTIONS + 1));
    let (key, message, line) = parse_err(&src);
    assert_eq!(key, "model.sections");
    assert!(message.contains(&MAX_SECTIONS.to_string()), "{message}");
    assert_eq!(line, line_of(&src, "sections ="));

    let at_limit = with_model(&format!("sections = {MAX_SECTIONS}\nazimuth_steps = {MAX_AZIMUTH_STEPS}"));
    let model = Case::parse(&at_limit, "fine.toml").unwrap().model;
    assert_eq!((model.sections, model.azimuth_steps), (MAX_SECTIONS, MAX_AZIMUTH_STEPS));
}

/// A blade count the default azimuth steps cannot share out evenly is refused at `blade_count`
/// when the case gives no `model.azimuth_steps`, and accepted with steps it divides.
#[test]
fn blade_count_must_divide_the_azimuth_steps() {
    let src = text("nasa_single").replace("blade_count = 2", "blade_count = 7");
    let (key, message, line) = parse_err(&src);
    assert_eq!(key, "rotor.blade_count");
    assert!(message.contains("model.azimuth_steps"), "{message}");
    assert_eq!(line, line_of(&src, "blade_count = 7"));

    let with_steps = format!("{src}\n[model]\nazimuth_steps = 182\n");
    assert_eq!(Case::parse(&with_steps, "seven.toml").unwrap().model.azimuth_steps, 182);
}

/// A rig of more rotors than the limit is refused at its `[rig]` table.
#[test]
fn too_many_rig_rotors() {
    let mut src = text("nasa_single");
    for k in 1..=MAX_RIG_ROTORS {
        src += &format!(
            "\n[[rig.rotor]]\nhub_x_m = {}\nhub_y_m = 0.2\nrotation = \"ccw\"\nphase_deg = 0.0\n",
            0.4 * k as f64
        );
    }
    let (key, message, line) = parse_err(&src);
    assert_eq!(key, "rig.rotor");
    assert!(message.contains(&MAX_RIG_ROTORS.to_string()), "{message}");
    assert_eq!(line, line_of(&src, "[rig]"));
}

#[test]
fn syntax_error() {
    let src = text("nasa_single").replace("altitude_m = 0.0", "altitude_m = = 0.0");
    let (_, _, line) = parse_err(&src);
    assert_eq!(line, line_of(&src, "altitude_m = = 0.0"));
}

#[test]
fn missing_file_is_io_error() {
    let err = Case::load(std::path::Path::new("cases/does_not_exist.toml")).unwrap_err();
    assert!(matches!(err, CaseError::Io { .. }));
    assert!(err.to_string().contains("does_not_exist.toml"));
}

/// `rotorphase trim CASE --json` prints exactly the keys of issue 3 (a vehicle adds `manoeuvre`,
/// issue 19); bad input exits with 2.
#[test]
fn cli_trim_json_contract() {
    let exe = env!("CARGO_BIN_EXE_rotorphase");
    let dir = env!("CARGO_MANIFEST_DIR");
    let out = Command::new(exe).args(["trim", &format!("{dir}/cases/nasa_co_45.toml"), "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "collective_deg",
            "converged",
            "iterations",
            "pitch_attitude_deg",
            "power_w",
            "residual",
            "thrust_n",
            "torque_nm",
            "warnings"
        ]
    );
    assert_eq!(v["iterations"], 0);
    assert_eq!(v["thrust_n"].as_array().unwrap().len(), 2);

    // A vehicle adds `manoeuvre`: the turn's figures (n = 1/cos 20°, ω = g·tan 20°/V, V²/(g·tan 20°)).
    let out = Command::new(exe).args(["trim", &format!("{dir}/cases/quad_turn.toml"), "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let m = &v["manoeuvre"];
    let mut keys: Vec<&str> = m.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "bank_angle_deg",
            "flight_path_angle_deg",
            "lateral_collective_deg",
            "lateral_residual",
            "lateral_trimmed",
            "load_factor",
            "roll_attitude_deg",
            "sideslip_deg",
            "turn_radius_m",
            "turn_rate_deg_s"
        ]
    );
    let tan = 20f64.to_radians().tan();
    assert!((m["load_factor"].as_f64().unwrap() - 1.0 / 20f64.to_radians().cos()).abs() < 1e-12);
    assert!((m["turn_rate_deg_s"].as_f64().unwrap() - (9.80665 * tan / 28.33).to_degrees()).abs() < 1e-9);
    assert!((m["turn_radius_m"].as_f64().unwrap() - 28.33 * 28.33 / (9.80665 * tan)).abs() < 1e-9);
    assert_eq!(m["lateral_trimmed"], true);

    let bad = std::env::temp_dir().join("rotorphase_bad_case.toml");
    std::fs::write(&bad, text("nasa_single").replace("blade_count", "blades")).unwrap();
    let out = Command::new(exe).args(["trim", bad.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("rotorphase_bad_case.toml") && err.contains("blades"), "{err}");
}

/// The shipped ring layouts against hand values (1e-9 m, 1e-9°): ring12 is the octa's ring
/// (R 4.573 m, rotors 1–8 at −22.5°, −67.5°, …, 22.5°) and the quad's inside it (R 2.333 m, rotors
/// 9–12 at −45°, −135°, 135°, 45°); ring18 a ring of 12 (R 6.761 m, −15°, −45°, …) and the hexa's
/// (R 3.5 m, rotors 13–18 at −30°, −90°, …). Senses alternate on each ring from ccw; every hub in
/// the rotor plane 0.10 m above the CG; boom area 0.0456 m²/m × Σ n·R (45.916 m, 102.132 m; 1e-12
/// relative); the regular cases keep N·R_v.
#[test]
fn ring_layouts_follow_their_files() {
    for (name, rings) in [("ring12_forward", [(8, 4.573), (4, 2.333)]), ("ring18_forward", [(12, 6.761), (6, 3.5)])] {
        let CaseKind::Vehicle { vehicle, .. } = case(name).kind else { panic!() };
        let mut hubs = vehicle.hubs.iter();
        let mut number = 0;
        for (n, r) in rings {
            for j in 1..=n {
                let hub = hubs.next().unwrap();
                number += 1;
                let mut az = -((2 * j - 1) as f64) * 180.0 / n as f64;
                if az <= -180.0 {
                    az += 360.0;
                }
                let (s, c) = az.to_radians().sin_cos();
                assert_eq!(hub.number, number);
                assert!((hub.azimuth_rad.to_degrees() - az).abs() < 1e-9, "{name} rotor {number}");
                let want = nalgebra::Vector3::new(r * c, r * s, 0.10);
                assert!((hub.position_m - want).norm() < 1e-9, "{name} rotor {number}: {:?}", hub.position_m);
                let ccw = j % 2 == 1;
                assert_eq!(format!("{:?}", hub.rotation), if ccw { "Ccw" } else { "Cw" }, "{name} rotor {number}");
            }
        }
        assert!(hubs.next().is_none());
        let boom: f64 = rings.iter().map(|(n, r)| *n as f64 * r).sum();
        assert!((vehicle.drag.boom_area_m2 / (0.0456 * boom) - 1.0).abs() < 1e-12, "{name}");
        assert!((vehicle.total_boom_length_m() / boom - 1.0).abs() < 1e-12, "{name}");
        assert_eq!(vehicle.polygon_radius_m, rings[0].1);
    }
    let CaseKind::Vehicle { vehicle, .. } = case("hexa_forward").kind else { panic!() };
    assert!((vehicle.drag.boom_area_m2 - 0.0456 * 6.0 * 3.5).abs() < 1e-12);
}

/// Bad `[vehicle.layout]`s are refused at the key to blame and its line: an odd count, a paired
/// ring of 6, a ring too tight for its discs (its radius), rings too close to each other (the
/// second ring's radius), an offset beyond 180°/n, a height offset beyond 10 m, a negative radius,
/// a third ring, a regular-layout key beside the layout, an unknown key, a kind other than rings.
#[test]
fn bad_ring_layouts() {
    let check = |name: &str, from: &str, to: &str, key: &str, says: &str| {
        let base = text(name);
        assert!(base.contains(from), "{from}");
        let src = base.replacen(from, to, 1);
        let (k, message, line) = parse_err(&src);
        assert_eq!(k, key, "{to}: {message}");
        assert!(message.contains(says), "{to}: {message}");
        let needle = to.lines().last().unwrap();
        assert_eq!(line, line_of(&src, needle), "{to}: {message}");
    };
    check("ring12_forward", "count = 4\n", "count = 3\n", "vehicle.layout.ring[1].count", "even");
    // Paired senses with the inner ring of 6: blamed at that ring's count.
    let src = text("ring18_forward").replace("rotation = \"alternating\"", "rotation = \"paired\"");
    let (k, message, line) = parse_err(&src);
    assert_eq!(k, "vehicle.layout.ring[1].count", "{message}");
    assert!(message.contains("multiple of 4"), "{message}");
    assert_eq!(line, line_of(&src, "count = 6"));
    check("ring12_forward", "radius_m = 4.573", "radius_m = 2.8", "vehicle.layout.ring[0].radius_m", "overlap");
    check("ring12_forward", "radius_m = 2.333", "radius_m = 3.2", "vehicle.layout.ring[1].radius_m", "overlap");
    check(
        "ring12_forward",
        "count = 4\n",
        "count = 4\nazimuth_offset_deg = 50.0\n",
        "vehicle.layout.ring[1].azimuth_offset_deg",
        "45",
    );
    check(
        "ring12_forward",
        "count = 4\n",
        "count = 4\nheight_offset_m = 12.0\n",
        "vehicle.layout.ring[1].height_offset_m",
        "10 m",
    );
    check("ring12_forward", "radius_m = 2.333", "radius_m = -2.333", "vehicle.layout.ring[1].radius_m", "(0, 100]");
    check("ring12_forward", "mass_kg = 900.0", "mass_kg = 900.0\nrotor_count = 12", "vehicle.rotor_count", "remove");
    check("ring12_forward", "kind = \"rings\"", "kind = \"grid\"", "vehicle.layout.kind", "rings");
    // An unknown key in the layout table.
    let base = text("ring12_forward");
    let src = base.replace("kind = \"rings\"", "kind = \"rings\"\nrotor_count = 12");
    let (k, message, line) = parse_err(&src);
    assert!(k.starts_with("vehicle.layout") && message.contains("rotor_count"), "{k}: {message}");
    assert_eq!(line, line_of(&src, "rotor_count = 12"));
    // A third ring: blamed at the layout table.
    let src = format!("{base}\n[[vehicle.layout.ring]]\ncount = 4\nradius_m = 9.0\n");
    let (k, message, line) = parse_err(&src);
    assert_eq!(k, "vehicle.layout.ring", "{message}");
    assert!(message.contains("3 rings"), "{message}");
    assert_eq!(line, line_of(&src, "[vehicle.layout]"));
    // Without a layout the regular keys are needed, named.
    let src = text("quad_forward").replace("rotor_count = 4\n", "");
    let (k, message, _) = parse_err(&src);
    assert_eq!(k, "vehicle.rotor_count", "{message}");
}
