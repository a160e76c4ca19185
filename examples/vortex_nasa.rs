//! The NASA dual-rotor rig with the full simulation: mean thrust per case beside thesis table 4.4,
//! the 2/rev oscillation of the pair's thrust, and ΔPWL of the BPF tone through the 1.9 m
//! hemisphere (as `rotorphase validate nasa`, with the simulated loads).
//!
//! `cargo run --release --example vortex_nasa -- [STEP_DEG] [NEAR_WAKE_DEG] [ab2|pc2b] [WAKE_REVOLUTIONS] [SHIFT_M] [LOAD_REVOLUTIONS] [CORE_GROWTH_A1]`
//! (default 20°, then the `VortexOptions` defaults). `SHIFT_M` moves the simulated rig along x
//! (the acoustic placement stays): a physically identical run whose rounding differs, which sizes
//! what the hover wake's instability does to the tone.

use rotorphase::aero::Bemt;
use rotorphase::aero::vortex::{Convection, SimulationEnd, VortexOptions};
use rotorphase::case::vehicle::{Case, CaseKind};
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions};
use rotorphase::simulate;
use rotorphase::validate::{self, ValidateError};
use std::cell::RefCell;

/// What the table shows beside `validate::nasa_with`'s numbers, per case in table order.
struct Extra {
    fast_thrust_n: f64,
    two_per_rev_n: f64,
    revolutions: String,
    /// Tip-vortex nodes of both rotors within 3 cm of the mid-plane and above the rotor plane at
    /// the end (the fountain's returning vortices), and the highest of them [m].
    returned: usize,
    highest_m: f64,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let step_deg = args.get(1).map_or(20.0, |s| s.parse().expect("step"));
    let defaults = VortexOptions::default();
    let options = VortexOptions {
        step_deg,
        near_wake_deg: args.get(2).map_or(defaults.near_wake_deg, |s| s.parse().expect("near wake [deg]")),
        convection: match args.get(3).map(String::as_str) {
            Some("ab2") => Convection::AdamsBashforth2,
            Some("pc2b") | None => Convection::PredictorCorrector,
            Some(other) => panic!("convection {other}: ab2 or pc2b"),
        },
        hover_wake_revolutions: args
            .get(4)
            .map_or(defaults.hover_wake_revolutions, |s| s.parse().expect("revolutions")),
        load_revolutions: args.get(6).map_or(defaults.load_revolutions, |s| s.parse().expect("load revolutions")),
        core_growth_a1: args.get(7).map_or(defaults.core_growth_a1, |s| s.parse().expect("a1")),
        ..defaults
    };
    let shift_m: f64 = args.get(5).map_or(0.0, |s| s.parse().expect("shift [m]"));
    let extras = RefCell::new(Vec::new());
    let full = |case: &Case| -> Result<Configuration, ValidateError> {
        let (fast, trim) = Configuration::from_case(case, &Bemt { options: case.model })?;
        let CaseKind::Rig { phases_rad, .. } = &case.kind else { panic!("rig case") };
        let mut moved = case.clone();
        if let CaseKind::Rig { hubs, .. } = &mut moved.kind {
            hubs.iter_mut().for_each(|h| h.position_m.x += shift_m);
        }
        let mut sim = simulate::simulation(&moved, &trim, phases_rad, options).expect("set-up");
        let outcome = sim.run(&|_, _| {}).expect("simulation");
        // 2/rev harmonic of the pair's total thrust over the last revolution (peak amplitude).
        let n = options.steps_per_revolution();
        let last = &outcome.thrust_history_n[outcome.thrust_history_n.len() - n..];
        let total: Vec<f64> = last.iter().map(|r| r.iter().sum()).collect();
        let (mut re, mut im) = (0.0, 0.0);
        for (j, t) in total.iter().enumerate() {
            let a = 2.0 * std::f64::consts::TAU * j as f64 / n as f64;
            re += t * a.cos();
            im += t * a.sin();
        }
        let revolutions = match outcome.termination {
            SimulationEnd::Periodic { revolutions, .. } => format!("{revolutions}"),
            SimulationEnd::Budget { revolutions, .. } => format!("{revolutions} (budget)"),
            SimulationEnd::Stopped { revolutions, .. } => format!("{revolutions} (stopped)"),
        };
        let near_plane_above: Vec<f64> =
            sim.tip_vortices().iter().flatten().filter(|p| p.y.abs() < 0.03 && p.z > 0.0).map(|p| p.z).collect();
        extras.borrow_mut().push(Extra {
            fast_thrust_n: fast.loads.iter().map(|l| l.hub.thrust_n).sum(),
            two_per_rev_n: 2.0 * re.hypot(im) / n as f64,
            revolutions,
            returned: near_plane_above.len(),
            highest_m: near_plane_above.iter().fold(0.0f64, |m, z| m.max(*z)),
        });
        Ok(simulate::full_configuration(&fast, &outcome).expect("configuration"))
    };
    let cases = validate::nasa_with(FieldOptions::for_harmonics(20, 2), &FieldCache::default(), &full, &|_, _| {})
        .expect("NASA cases");
    println!(
        "| case | thrust full [N] | fast [N] | experiment [N] | thesis [N] | 2/rev amplitude of the total [N] | ΔPWL full [dB] | experiment [dB] | full − experiment [dB] | thesis [dB] | revolutions | tip-vortex nodes above the disc within 3 cm of the mid-plane (highest [m]) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (c, e) in cases.iter().zip(extras.borrow().iter()) {
        println!(
            "| {} | {:.2} | {:.2} | {} | {} | {:.3} | {:+.2} | {:+.1} | {:+.3} | {:+.1} | {} | {} ({:.3}) |",
            c.id,
            c.thrust_n,
            e.fast_thrust_n,
            c.experiment_thrust_n,
            c.thesis_thrust_n,
            e.two_per_rev_n,
            c.delta_pwl_db,
            c.experiment_delta_pwl_db,
            c.delta_pwl_db - c.experiment_delta_pwl_db,
            c.thesis_delta_pwl_db,
            e.revolutions,
            e.returned,
            e.highest_m
        );
    }
}
