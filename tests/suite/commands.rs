//! The phasing subcommands through the real binary: contract fields, batch sweeps, bad input.

use serde_json::Value;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rotorphase");

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(BIN).args(args).output().unwrap();
    (out.status.code().unwrap(), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

/// `evaluate --json` is the service's evaluation document: the solution id, the grid and sector
/// with their observer counts, the baseline, and per phase vector the sector mean and the grid
/// metrics asked for.
#[test]
fn evaluate_keeps_the_contract_fields() {
    let (code, stdout, stderr) = run(&[
        "evaluate",
        "quad_forward",
        "--phases",
        "0,90,-45,-45",
        "--sector",
        "front",
        "--grid",
        "hemisphere",
        "--bpf-harmonics",
        "5",
        "--grid-metrics",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "solution_id",
        "case",
        "grid",
        "sector",
        "observers",
        "sector_observers",
        "baseline_sector_mean_oaspl_db",
        "baseline_sound_power_w",
        "truncation_loss",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let r = &v["results"][0];
    for key in ["phases_deg", "sector_mean_oaspl_db"] {
        assert!(r.get(key).is_some(), "missing results[0].{key}");
    }
    for key in ["max_oaspl_db", "min_oaspl_db", "mean_oaspl_db", "mean_oaspl_a_db", "sound_power_w"] {
        assert!(r["grid"].get(key).is_some(), "missing results[0].grid.{key}");
    }
    // Wrapped to [−90°, 90°) for two blades: 90° reads −90°.
    assert_eq!(r["phases_deg"], serde_json::json!([0.0, -90.0, -45.0, -45.0]));
    assert!(r["grid"]["max_oaspl_db"].as_f64().unwrap() >= r["grid"]["mean_oaspl_db"].as_f64().unwrap());
}

#[test]
fn evaluate_batch_sweep_from_a_file() {
    let dir = std::env::temp_dir().join(format!("rotorphase-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("phases.txt");
    std::fs::write(&file, "0,0,0,0\n# a comment\n0,90,-45,-45\n0,-90,-45,-45\n").unwrap();
    let (code, stdout, stderr) = run(&[
        "evaluate",
        "quad_forward",
        "--phases-file",
        file.to_str().unwrap(),
        "--grid",
        "hemisphere",
        "--bpf-harmonics",
        "5",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 3);
    // 90° and −90° are the same phase for two blades.
    let (a, b) =
        (results[1]["sector_mean_oaspl_db"].as_f64().unwrap(), results[2]["sector_mean_oaspl_db"].as_f64().unwrap());
    assert!((a - b).abs() < 1e-3);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn evaluate_rejects_bad_phases_and_sectors() {
    for (args, needle) in [
        (vec!["evaluate", "quad_forward", "--phases", "0,90"], "--phases"),
        (vec!["evaluate", "quad_forward", "--phases", "0,a,0,0"], "--phases"),
        (vec!["evaluate", "quad_forward", "--phases", "0,0,0,0", "--sector", "aft"], "--sector"),
        (vec!["evaluate", "quad_forward", "--phases", "0,0,0,0", "--grid", "moon"], "--grid"),
        (vec!["evaluate", "no_such_case", "--phases", "0"], "no_such_case"),
        (vec!["evaluate", "quad_forward", "--phases", "0,0,0,0", "--bpf-harmonics", "41"], "--bpf-harmonics"),
        (vec!["optimise", "quad_forward", "--phase-error-deg", "180.5"], "--phase-error-deg"),
        (vec!["optimise", "quad_forward", "--phase-error-deg", "-1"], "--phase-error-deg"),
        (vec!["optimise", "quad_forward", "--batch", "65"], "--batch"),
        (vec!["optimise", "quad_forward", "--method", "simplex"], "--method"),
        (vec!["optimise", "quad_forward", "--confirm", "--confirm-step-deg", "25"], "--confirm"),
    ] {
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stdout.is_empty());
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}

/// `run` writes the summary, the footprint and every picture; each SVG is well-formed XML.
#[test]
fn run_writes_summary_footprint_and_pictures() {
    let dir = std::env::temp_dir().join(format!("rotorphase-run-{}", std::process::id()));
    let (code, _, stderr) =
        run(&["run", "nasa_co_90", "--phases", "0,90", "--bpf-harmonics", "3", "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in ["reference", "phased", "ground", "phases_deg"] {
        assert!(summary["summary"].get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(summary["summary"]["ground"].as_array().unwrap().len(), 3);
    let csv = std::fs::read_to_string(dir.join("ground_footprint.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 91 * 61);
    let pictures: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    assert_eq!(pictures.len(), 3 + 5 + 4, "{pictures:?}");
    for p in pictures {
        let text = std::fs::read_to_string(&p).unwrap();
        roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(!text.contains("NaN"), "{}", p.display());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `optimise --json` keeps the issue-5 contract: the history holds every evaluation, the best is the
/// least of them, the reduction is baseline minus best, robustness appears with σ.
#[test]
fn optimise_keeps_the_contract_fields() {
    let (code, stdout, stderr) = run(&[
        "optimise",
        "quad_forward",
        "--grid",
        "hemisphere",
        "--bpf-harmonics",
        "5",
        "--method",
        "random",
        "--budget",
        "12",
        "--seed",
        "3",
        "--phase-error-deg",
        "2",
        "--samples",
        "50",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let history = v["history"].as_array().unwrap();
    assert_eq!((history.len(), v["evaluations"].as_u64()), (12, Some(12)));
    assert_eq!(v["termination"], "budget");
    assert_eq!(v["warnings"], serde_json::json!([]));
    let best = v["sector_mean_oaspl_db"].as_f64().unwrap();
    let least = history.iter().map(|h| h["value_db"].as_f64().unwrap()).fold(f64::INFINITY, f64::min);
    assert_eq!(best, least);
    let reduction = v["baseline_sector_mean_oaspl_db"].as_f64().unwrap() - best;
    assert!((v["reduction_db"].as_f64().unwrap() - reduction).abs() < 1e-12);
    assert_eq!(v["best_phases_deg"].as_array().unwrap().len(), 4);
    assert_eq!(v["best_phases_deg"][0], 0.0);
    assert_eq!(history[0]["evaluation"], 1);
    assert_eq!(history[0]["phases_deg"].as_array().unwrap().len(), 4);
    for key in ["optimum_mean_db", "optimum_p90_db", "baseline_mean_db", "baseline_p90_db"] {
        assert!(v["robustness"][key].is_f64(), "missing robustness.{key}");
    }
}

/// `--constraint` (repeatable) and `--pareto` through the binary: the result's `constraints`,
/// `feasible` and `pareto` fields, the sound power read on the hemisphere the command line adds,
/// and the front's SVG.
#[test]
fn optimise_with_constraints_and_a_trade_off() {
    let dir = std::env::temp_dir().join(format!("rotorphase-pareto-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("front.svg");
    let args = [
        "optimise",
        "quad_forward",
        "--grid",
        "ground:20",
        "--budget",
        "24",
        "--constraint",
        "max-in:port:70",
        "--constraint",
        "power:0",
        "--pareto",
        "port",
        "--pareto-svg",
        svg.to_str().unwrap(),
        "--json",
    ];
    let (code, stdout, stderr) = run(&args);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let constraints = v["constraints"].as_array().unwrap();
    assert_eq!(constraints.len(), 2);
    for (c, kind) in constraints.iter().zip(["max-in", "power"]) {
        assert_eq!(c["kind"], kind);
        for key in ["limit_db", "value_db", "baseline_db"] {
            assert!(c[key].is_f64(), "{c}");
        }
        assert_eq!(c["satisfied"], c["value_db"].as_f64().unwrap() <= c["limit_db"].as_f64().unwrap());
    }
    assert_eq!(constraints[0]["limit_db"], 70.0);
    assert_eq!(constraints[1]["observers"], 19 * 72, "the 5° hemisphere");
    assert_eq!(v["feasible"], constraints.iter().all(|c| c["satisfied"] == true));
    let front = v["pareto"].as_array().unwrap();
    assert!(!front.is_empty());
    for pair in front.windows(2) {
        let (a, b) = (&pair[0]["objectives_db"], &pair[1]["objectives_db"]);
        assert!(a[0].as_f64() < b[0].as_f64() && a[1].as_f64() > b[1].as_f64(), "non-dominated, in order: {a} {b}");
    }
    assert_eq!(v["pareto_summary"]["sector"], "port");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg") && text.contains("non-dominated") && text.contains("port sector [dB]"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn optimise_rejects_bad_requests() {
    let hemisphere = ["--grid", "hemisphere", "--bpf-harmonics", "5"];
    for (args, needle) in [
        (vec!["optimise", "quad_forward", "--budget", "0"], "budget"),
        (vec!["optimise", "quad_forward", "--phase-error-deg", "NaN"], "--phase-error-deg"),
        (vec!["optimise", "quad_forward", "--method", "annealing"], "--method"),
        (vec!["optimise", "nasa_single"], "one rotor"),
        (vec!["optimise", "quad_forward", "--sector", "custom:7:1:0.001"], "no observer"),
        (vec!["optimise", "hexa_forward", "--method", "exhaustive"], "too large"),
        (vec!["optimise", "quad_forward", "--robust-sigma-deg", "0"], "--robust-sigma-deg"),
        (vec!["optimise", "quad_forward", "--robust-sigma-deg", "5", "--robust-samples", "0"], "--robust-samples"),
        (vec!["optimise", "quad_forward", "--robust-sigma-deg", "5", "--confirm", "--refine"], "--refine"),
        (vec!["optimise", "quad_forward", "--constraint", "max-outside:x"], "--constraint: `max-outside:x`"),
        (vec!["optimise", "quad_forward", "--constraint", "max-in:north:60"], "--constraint"),
        (vec!["optimise", "quad_forward", "--pareto", "port", "--method", "de"], "--pareto"),
        (vec!["optimise", "quad_forward", "--constraint", "power:0", "--confirm", "--refine"], "--refine"),
    ] {
        let args: Vec<&str> = args.into_iter().chain(hemisphere).collect();
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stdout.is_empty());
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}

/// A full simulation that diverges (a 45° step with a vortex core of 0.001 chords diverges within
/// the first steps) is a failed computation with its reason, exit 1, never rejected input (exit 2):
/// for `simulate`, and for the confirm of `optimise`, which still prints the search's report.
#[test]
fn a_diverging_simulation_fails_with_its_reason() {
    let dir = std::env::temp_dir().join(format!("rotorphase-diverge-{}", std::process::id()));
    let (code, _, stderr) = run(&[
        "simulate",
        "quad_forward",
        "--step-deg",
        "45",
        "--core-over-c75",
        "0.001",
        "--revolutions",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("diverged"), "{stderr}");
    let (code, stdout, stderr) = run(&[
        "optimise",
        "quad_forward",
        "--grid",
        "ground:50",
        "--budget",
        "5",
        "--confirm",
        "--confirm-step-deg",
        "45",
        "--confirm-core-over-c75",
        "0.001",
        "--json",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("diverged") && stderr.contains("kept"), "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["evaluations"], 5, "the search's report is printed");
    assert!(report.get("confirmation").is_none(), "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `validate nasa --rotor-model full` simulates every rig and adds to the fast table's fields the
/// 2/rev thrust swing, the revolutions and each rotor's coherence (a coarse 30° step keeps it to
/// seconds). Case a is the single rotor normalised by twice itself: −3.0103 dB (1e-9). Thrusts
/// within 10 % of the experiment (thesis table 4.4) even at this step. Options that only the full
/// simulation reads are refused with the fast model (exit 2), and a step the blades cannot share
/// is bad input.
#[test]
fn validate_nasa_with_the_full_simulation() {
    let (code, stdout, stderr) = run(&["validate", "nasa", "--rotor-model", "full", "--step-deg", "30", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!((report["step_deg"].as_f64(), report["load_revolutions"].as_u64()), (Some(30.0), Some(2)));
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 6);
    let a = cases[0]["delta_pwl_db"].as_f64().unwrap();
    assert!((a - 10.0 * 0.5f64.log10()).abs() < 1e-9, "{a}");
    for c in cases {
        let (thrust, measured) = (c["thrust_n"].as_f64().unwrap(), c["experiment_thrust_n"].as_f64().unwrap());
        assert!((thrust / measured - 1.0).abs() < 0.10, "{c}");
        assert!(c["thrust_2rev_n"].as_f64().unwrap() >= 0.0 && c["revolutions"].as_u64().unwrap() >= 2, "{c}");
        let coherence = c["coherence"].as_array().unwrap();
        assert!(coherence.iter().all(|g| (0.0..=1.0 + 1e-12).contains(&g.as_f64().unwrap())), "{c}");
        assert!(c.get("polar_0_deg").is_some() && c.get("returned_tip_nodes").is_some(), "{c}");
    }
    assert_eq!(cases[1]["coherence"].as_array().unwrap().len(), 2);

    let (code, _, stderr) = run(&["validate", "nasa", "--step-deg", "10"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--rotor-model full"), "{stderr}");
    let (code, _, stderr) = run(&["validate", "nasa", "--rotor-model", "full", "--step-deg", "7"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("step"), "{stderr}");
}
