//! The `rotorphase fwh` contract through the real binary: output fields, and bad input rejected
//! with a one-line error naming the field, exit code 2, nothing on stdout.

use serde_json::{Value, json};
use std::io::Write;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_rotorphase");
const CASES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/fwh");

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

fn fwh_stdin(input: &str) -> Run {
    let mut child = Command::new(BIN)
        .args(["fwh", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    Run {
        code: out.status.code().unwrap(),
        stdout: String::from_utf8(out.stdout).unwrap(),
        stderr: String::from_utf8(out.stderr).unwrap(),
    }
}

fn example() -> Value {
    json!({
      "medium": {"density_kg_m3": 1.226, "speed_of_sound_m_s": 340.0},
      "rotor": {
        "blades": 2, "rpm": 2200.0, "rotation": "ccw",
        "axis": [0, 0, 1], "azimuth_zero": [1, 0, 0], "blade1_azimuth_deg": 90.0,
        "hub_m": [0, 0, 0], "velocity_m_s": [0, 0, 5.0],
        "sections": {"radius_m": [0.9], "span_m": [0.05], "area_m2": [1e-4],
                     "thrust_per_span_n_m": [300.0], "drag_per_span_n_m": [25.0]}
      },
      "observers": [{"position_m": [30.48, 0, 0], "moves_with_rotor": false}],
      "source_samples_per_revolution": 256,
      "observer_time": {"start_s": 0.0899, "duration_s": 0.02727, "samples": 512}
    })
}

#[test]
fn issue_example_runs_and_keeps_the_contract_fields() {
    let run = fwh_stdin(&example().to_string());
    assert_eq!(run.code, 0, "{}", run.stderr);
    let out: Value = serde_json::from_str(&run.stdout).unwrap();
    let o = &out["observers"][0];
    for key in [
        "position_m",
        "moves_with_rotor",
        "time_s",
        "thickness_pa",
        "loading_pa",
        "total_pa",
        "oaspl_db",
        "oaspl_a_db",
        "harmonics",
    ] {
        assert!(o.get(key).is_some(), "missing {key}");
    }
    assert_eq!(o["time_s"].as_array().unwrap().len(), 512);
    assert!(o["harmonics"].as_array().unwrap().is_empty(), "fixed observer, moving hub: not periodic");
    assert!(o["oaspl_db"].as_f64().unwrap() > 40.0);
}

#[test]
fn shipped_cases_run() {
    for (name, periodic) in [("anopp2_2200rpm.json", false), ("hover_ring.json", true)] {
        let out = Command::new(BIN).args(["fwh", &format!("{CASES}/{name}")]).output().unwrap();
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        let h = v["observers"][0]["harmonics"].as_array().unwrap();
        assert_eq!(!h.is_empty(), periodic, "{name}");
        if periodic {
            // Order 2 is the BPF of the two-blade ring: 2 × 2200/60 Hz.
            assert_eq!(h[1]["order"], 2);
            assert!((h[1]["frequency_hz"].as_f64().unwrap() - 2.0 * 2200.0 / 60.0).abs() < 1e-9);
            let a = h[1]["amplitude_pa"].as_f64().unwrap();
            let spl = h[1]["spl_db"].as_f64().unwrap();
            assert!((spl - 20.0 * (a / 2f64.sqrt() / 2e-5).log10()).abs() < 1e-9);
        }
    }
}

/// Each bad input, the field the error must name.
#[test]
fn bad_input_names_the_field_and_exits_2() {
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut v = example();
        f(&mut v);
        v.to_string()
    };
    let cases: Vec<(String, &str)> = vec![
        (
            edit(&|v| {
                v["rotor"].as_object_mut().unwrap().remove("rpm");
            }),
            "rotor",
        ),
        (edit(&|v| v["rotor"]["spin"] = json!(1)), "spin"),
        (edit(&|v| v["rotor"]["rpm"] = json!(-5.0)), "rotor.rpm"),
        (edit(&|v| v["medium"]["density_kg_m3"] = json!(0.0)), "medium.density_kg_m3"),
        (edit(&|v| v["rotor"]["sections"]["span_m"] = json!([0.05, 0.05])), "rotor.sections.span_m"),
        (edit(&|v| v["rotor"]["sections"]["radius_m"] = json!([])), "rotor.sections.radius_m"),
        (
            edit(&|v| v["rotor"]["sections"]["thrust_per_span_n_m"] = json!(["x"])),
            "rotor.sections.thrust_per_span_n_m[0]",
        ),
        (edit(&|v| v["rotor"]["rotation"] = json!("sideways")), "rotor.rotation"),
        (edit(&|v| v["rotor"]["axis"] = json!([0, 0, 0])), "rotor.axis"),
        (edit(&|v| v["observers"] = json!([])), "observers"),
        (
            edit(&|v| {
                v["rotor"]["velocity_m_s"] = json!([0.0, 0.0, 0.0]);
                v["observers"][0]["position_m"] = json!([0.9 * 0.3f64.cos(), 0.9 * 0.3f64.sin(), 0.0]);
            }),
            "observers[0]",
        ),
        (edit(&|v| v["observer_time"]["samples"] = json!(1)), "observer_time.samples"),
        (example().to_string().replace("300.0", "NaN"), "thrust_per_span_n_m"),
        (example().to_string().replace("2200.0", "1e999"), "rotor.rpm"),
        (
            edit(&|v| {
                v["rotor"]["sections"]["load_azimuth_deg"] = json!([0.0, 120.0, 240.0]);
                v["rotor"]["sections"]["thrust_per_span_n_m"] = json!([[300.0], [300.0]]);
                v["rotor"]["sections"]["drag_per_span_n_m"] = json!([[25.0], [25.0], [25.0]]);
            }),
            "rotor.sections.thrust_per_span_n_m",
        ),
    ];
    for (input, field) in cases {
        let run = fwh_stdin(&input);
        assert_eq!(run.code, 2, "{field}: {}", run.stderr);
        assert!(run.stdout.is_empty(), "{field}: stdout {}", run.stdout);
        assert_eq!(run.stderr.trim_end().lines().count(), 1, "one line: {}", run.stderr);
        assert!(run.stderr.contains(field), "{field} not named in: {}", run.stderr);
        assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    }
}

#[test]
fn tabulated_loads_are_accepted() {
    let mut v = example();
    v["rotor"]["sections"]["load_azimuth_deg"] = json!([0.0, 90.0, 180.0, 270.0]);
    v["rotor"]["sections"]["thrust_per_span_n_m"] = json!([[300.0], [320.0], [300.0], [280.0]]);
    v["rotor"]["sections"]["drag_per_span_n_m"] = json!([[25.0], [25.0], [25.0], [25.0]]);
    v["observers"][0]["moves_with_rotor"] = json!(true);
    v.as_object_mut().unwrap().remove("observer_time");
    let run = fwh_stdin(&v.to_string());
    assert_eq!(run.code, 0, "{}", run.stderr);
    let out: Value = serde_json::from_str(&run.stdout).unwrap();
    assert!(!out["observers"][0]["harmonics"].as_array().unwrap().is_empty(), "co-moving observer: periodic");
}

#[test]
fn missing_file_is_bad_input() {
    let out = Command::new(BIN).args(["fwh", "/nonexistent/input.json"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/input.json"));
}
