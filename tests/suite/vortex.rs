//! The full simulation (issue 7): physics sanity of `aero::vortex` through the public API.
//!
//! To stay within seconds these runs use a 20° time step and a Barnes–Hut opening angle of 0.5
//! (`coarse`), not the defaults (10°, 0.3); each test names its tolerance and reference.

use super::aero::case;
use nalgebra::Vector3;
use rotorphase::aero::vortex::{RotorResult, Simulation, SimulationEnd, SimulationOutcome, VortexModel, VortexOptions};
use rotorphase::aero::{Bemt, OperatingPoint, RotorModel};
use rotorphase::case::vehicle::CaseKind;
use rotorphase::geometry::Hub;
use std::sync::OnceLock;

fn coarse() -> VortexOptions {
    VortexOptions { step_deg: 20.0, opening_angle: 0.5, ..VortexOptions::default() }
}

fn origin_hub(rotation: rotorphase::geometry::Rotation) -> Hub {
    Hub { number: 1, azimuth_rad: 0.0, position_m: Vector3::zeros(), rotation }
}

/// One CF125 stand-in rotor in hover (nasa_single), run from an impulsive start to periodicity.
fn hover() -> &'static (Simulation, SimulationOutcome) {
    static HOVER: OnceLock<(Simulation, SimulationOutcome)> = OnceLock::new();
    HOVER.get_or_init(|| {
        let c = case("nasa_single");
        let op = OperatingPoint::hover(c.air);
        let hub = origin_hub(c.rotor.rotation);
        let mut sim = Simulation::for_hubs(&c.rotor, &[hub], &[c.rotor.collective_rad], &[0.0], &op, coarse()).unwrap();
        let outcome = sim.run(&|_, _| {}).unwrap();
        (sim, outcome)
    })
}

/// Isolated hovering rotor: thrust within 10 % of the blade-element model at the same pitch
/// (issue 7 acceptance; BEMT with Prandtl tip loss, the calibrated 4.90 N). Measured 4.89 N (−0.2 %).
#[test]
fn hover_thrust_within_ten_percent_of_bemt() {
    let c = case("nasa_single");
    let bemt = Bemt { options: c.model }.solve(&c.rotor, &OperatingPoint::hover(c.air)).unwrap().hub.thrust_n;
    let vortex = hover().1.rotors[0].loads.hub.thrust_n;
    assert!((vortex / bemt - 1.0).abs() < 0.10, "vortex {vortex:.3} N, BEMT {bemt:.3} N");
}

/// The periodicity monitor stops the run on its criterion: the last two revolution-mean thrusts
/// (both with the full-length wake) within 1 % (issue 7 acceptance), and it says so.
#[test]
fn hover_run_stops_on_periodicity() {
    let out = &hover().1;
    let SimulationEnd::Periodic { revolutions, change } = out.termination else {
        panic!("{:?}", out.termination);
    };
    let n = out.revolution_thrust_n.len();
    assert_eq!(n, revolutions);
    let (a, b) = (out.revolution_thrust_n[n - 2][0], out.revolution_thrust_n[n - 1][0]);
    assert!(((a - b) / b).abs() < 0.01 && change < 0.01, "{a} {b} {change}");
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
}

/// Slipstream contraction (issue 7 acceptance): the tip-vortex radius one radius below the disc
/// lies in 0.75–0.85 R. The hover wake is aperiodic beyond about two revolutions of age (as
/// measured wakes are), so the radius is the time mean over four more revolutions of where each
/// blade's tip vortex first crosses z = −R (one crossing scatters by ±0.05–0.09 R). Measured
/// 0.785 R here (20° step, θ = 0.5), 0.769 R at θ = 0.3, 0.772 R at the defaults (10°, θ = 0.3) and
/// 0.755 R at 5° (`examples/vortex_hover`); at 0.25 R below the disc it is steady at 0.79–0.80 R.
#[test]
fn hover_slipstream_contracts() {
    let mut sim = hover().0.clone();
    let radius = case("nasa_single").rotor.radius_m;
    let mut radii = Vec::new();
    for _ in 0..4 * coarse().steps_per_revolution() {
        sim.step().unwrap();
        for path in sim.tip_vortices() {
            let w = path.windows(2).find(|w| w[0].z >= -radius && w[1].z < -radius).expect("the wake passes 1 R");
            let p = w[0] + (w[1] - w[0]) * ((w[0].z + radius) / (w[0].z - w[1].z));
            radii.push(p.xy().norm() / radius);
        }
    }
    let mean = radii.iter().sum::<f64>() / radii.len() as f64;
    assert!((0.75..=0.85).contains(&mean), "tip vortex at {mean:.3} R one radius below the disc");
}

/// The loads table and the hub loads describe the same forces: blade count × the revolution mean
/// of one blade's integrated thrust equals the hub thrust (phase 0 needs no interpolation; 1e-9).
#[test]
fn loads_table_integrates_to_hub_thrust() {
    let loads = &hover().1.rotors[0].loads;
    let per_blade = loads.blade_thrust_n();
    let from_table = loads.blade_count as f64 * per_blade.iter().sum::<f64>() / per_blade.len() as f64;
    assert!((from_table / loads.hub.thrust_n - 1.0).abs() < 1e-9, "{from_table} vs {}", loads.hub.thrust_n);
    assert_eq!(loads.azimuth_deg.len(), 18);
    assert_eq!(loads.section_radius_m.len(), 16);
}

/// Restart: the converged wake continued at 1° more collective settles again in fewer revolutions
/// than the impulsive start needed, at a thrust within 10 % of BEMT at that pitch, and the
/// rotor-model adapter (cold start) agrees with the restarted run to 3 % (the periodicity band).
#[test]
fn restart_from_converged_wake() {
    let (sim, cold) = hover();
    let c = case("nasa_single");
    let pitch = c.rotor.collective_rad + 1f64.to_radians();
    let mut warm = sim.clone();
    let before = warm.steps();
    warm.set_controls(&[0.0], &[pitch]).unwrap();
    let out = warm.run(&|_, _| {}).unwrap();
    assert!(out.converged(), "{:?}", out.termination);
    let per_rev = coarse().steps_per_revolution();
    let warm_revs = (warm.steps() - before) / per_rev;
    assert!(warm_revs < cold.revolution_thrust_n.len(), "{warm_revs} revolutions after restart");
    let rotor = c.rotor.with_collective(pitch);
    let op = OperatingPoint::hover(c.air);
    let bemt = Bemt { options: c.model }.solve(&rotor, &op).unwrap().hub.thrust_n;
    let t = out.rotors[0].loads.hub.thrust_n;
    assert!((t / bemt - 1.0).abs() < 0.10, "restarted {t:.3} N, BEMT {bemt:.3} N");
    let adapter = VortexModel { options: coarse() }.solve(&rotor, &op).unwrap().hub.thrust_n;
    assert!((adapter / t - 1.0).abs() < 0.03, "adapter {adapter:.3} N, restarted {t:.3} N");
}

/// Disc-mean induced inflow between r/R = 0.5 and the tip at the blade azimuth nearest `psi_deg`,
/// averaged over ±`half_width_deg` [m/s].
fn outer_inflow(r: &RotorResult, psi_deg: f64, half_width_deg: f64) -> f64 {
    let l = &r.loads;
    let outer: Vec<usize> =
        (0..l.section_radius_m.len()).filter(|&i| l.section_radius_m[i] >= 0.5 * l.radius_m).collect();
    let rows: Vec<usize> = (0..l.azimuth_deg.len())
        .filter(|&j| {
            let d = (l.azimuth_deg[j] - psi_deg + 540.0).rem_euclid(360.0) - 180.0;
            d.abs() <= half_width_deg + 1e-9
        })
        .collect();
    let sum: f64 = rows.iter().flat_map(|&j| outer.iter().map(move |&i| r.induced_inflow_m_s[j][i])).sum();
    sum / (rows.len() * outer.len()) as f64
}

/// Forward flight (manned rotor alone, 28.33 m/s, the quad's trimmed attitude −9.8° and its rear
/// collective 2.47°; the trim table of docs/validation.md): the induced inflow over the outer half of the disc is
/// larger at the rear (ψ = 180° ± 40°) than at the front (0° ± 40°), the classical longitudinal
/// gradient (Leishman §3.5.2 and ch. 10: k_x > 0 in every skewed-wake model). Measured 1.21 m/s
/// front, 5.45 m/s rear.
#[test]
fn forward_flight_longitudinal_inflow_gradient() {
    let c = case("quad_forward");
    let CaseKind::Vehicle { flight, .. } = c.kind else { unreachable!() };
    let op = flight.operating_point((-9.80f64).to_radians());
    let hub = origin_hub(c.rotor.rotation);
    let mut sim = Simulation::for_hubs(&c.rotor, &[hub], &[2.47f64.to_radians()], &[0.0], &op, coarse()).unwrap();
    let out = sim.run(&|_, _| {}).unwrap();
    let r = &out.rotors[0];
    let (front, rear) = (outer_inflow(r, 0.0, 40.0), outer_inflow(r, 180.0, 40.0));
    assert!(rear > front, "front {front:.3} m/s, rear {rear:.3} m/s");
    assert!(out.converged(), "{:?}", out.termination);
}

/// `rotorphase simulate` through the binary: a 3-revolution budget on one rig rotor stops at the
/// budget and says so (termination and warning as data), and every output is written and
/// well-formed (VTK header and counts, CSV header, JSON fields); with `--isolated` the rotor
/// alone reproduces the rig; the model options given are used and recorded; a step that does not
/// divide the revolution and a zero core are rejected with exit code 2.
#[test]
fn simulate_command_writes_every_output() {
    use std::process::Command;
    let bin = env!("CARGO_BIN_EXE_rotorphase");
    let dir = std::env::temp_dir().join(format!("rotorphase-simulate-{}", std::process::id()));
    let out = Command::new(bin)
        .args(["simulate", "nasa_single", "--step-deg", "30", "--revolutions", "3", "--isolated", "--json"])
        .args(["--sections", "8", "--near-wake-deg", "60", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["termination"], "budget");
    assert_eq!(summary["revolutions"], 3);
    assert!(summary["warnings"][0].as_str().unwrap().starts_with("not periodic after 3 revolutions"));
    assert!(summary["rotors"][0]["thrust_full_n"].as_f64().unwrap() > 0.0);
    let vtk = std::fs::read_to_string(dir.join("wake.vtk")).unwrap();
    let lines: Vec<&str> = vtk.lines().collect();
    assert_eq!(lines[0], "# vtk DataFile Version 3.0");
    let segments: usize = summary["wake_segments"].as_u64().unwrap() as usize;
    assert_eq!(lines[4], format!("POINTS {} double", 2 * segments));
    assert!(vtk.contains(&format!("CELL_DATA {segments}")));
    let history = std::fs::read_to_string(dir.join("thrust_history.csv")).unwrap();
    assert_eq!(history.lines().next(), Some("time_s,revolution,thrust_rotor1_n"));
    assert_eq!(history.lines().count(), 1 + 3 * 12);
    let loads: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("loads.json")).unwrap()).unwrap();
    assert_eq!(loads[0]["azimuth_deg"].as_array().unwrap().len(), 12);
    assert_eq!(loads[0]["section_radius_m"].as_array().unwrap().len(), 8);
    assert_eq!((summary["sections"].as_u64(), summary["near_wake_deg"].as_f64()), (Some(8), Some(60.0)));
    assert_eq!(summary["core_over_c75"].as_f64(), Some(0.8));
    assert!(std::fs::read_to_string(dir.join("thrust_history.svg")).unwrap().contains("<svg xmlns"));
    // One rotor alone is the whole rig: the isolated run repeats the full one (another origin).
    // Their revolution-mean thrust agrees to the circulation tolerance (1e-6; bound 1e-5). Per
    // azimuth they part by up to 0.2 %: rounding seeds the hover wake's instability between the two
    // blades' vortices, which breaks their 180° symmetry one way or the other within three
    // revolutions (0.06 dB at the worst microphone), so the levels are only checked for the
    // interaction column being full − isolated.
    let arcs = std::fs::read_to_string(dir.join("arcs_levels.csv")).unwrap();
    assert!(
        arcs.starts_with("x_m,y_m,z_m,full_oaspl_db,fast_oaspl_db,difference_db,isolated_oaspl_db,interaction_db\n")
    );
    let warnings = summary["warnings"].as_array().unwrap();
    assert!(warnings.iter().any(|w| w.as_str().unwrap().starts_with("rotor 1 alone: loads not periodic after 3")));
    let thrust = |key: &str| summary["rotors"][0][key].as_f64().unwrap();
    assert!((thrust("thrust_isolated_n") / thrust("thrust_full_n") - 1.0).abs() < 1e-5);
    for line in arcs.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert!((v[3] - v[6] - v[7]).abs() < 2e-4, "{line}");
    }
    std::fs::remove_dir_all(&dir).unwrap();

    for bad in [["--step-deg", "7"], ["--core-over-c75", "0"]] {
        let bad =
            Command::new(bin).args(["simulate", "nasa_single"]).args(bad).arg("--out").arg(&dir).output().unwrap();
        assert_eq!(bad.status.code(), Some(2), "{}", String::from_utf8_lossy(&bad.stderr));
        assert!(!dir.exists(), "a refused run writes nothing");
    }
}
