//! The NASA dual-rotor rig with the full simulation at options beyond `rotorphase validate nasa
//! --rotor-model full`'s: mean thrust per case beside thesis table 4.4 and the fast model's, the
//! 2/rev swing of the rig's thrust, ΔPWL of the BPF tone through the 1.9 m hemisphere, the
//! revolutions, and the fountain's returning tip vortices, as a Markdown table.
//!
//! `cargo run --release --example vortex_nasa -- [STEP_DEG] [NEAR_WAKE_DEG] [ab2|pc2b] [WAKE_REVOLUTIONS] [SHIFT_M] [LOAD_REVOLUTIONS] [CORE_GROWTH_A1] [filaments|particles] [CONVERSION_REVOLUTIONS] [MERGE_OVERLAP]`
//! (default 20°, then the `VortexOptions` defaults). `SHIFT_M` moves the simulated rig along x
//! (the acoustic placement stays): a physically identical run whose rounding differs, which sizes
//! what the hover wake's instability does to the tone.

use rotorphase::aero::vortex::{Convection, VortexOptions};
use rotorphase::phasing::{FieldCache, FieldOptions};
use rotorphase::validate;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, what: &str, default: f64| args.get(i).map_or(default, |s| s.parse().expect(what));
    let defaults = VortexOptions::default();
    let options = VortexOptions {
        step_deg: arg(1, "step [deg]", 20.0),
        near_wake_deg: arg(2, "near wake [deg]", defaults.near_wake_deg),
        convection: match args.get(3).map(String::as_str) {
            Some("ab2") => Convection::AdamsBashforth2,
            Some("pc2b") | None => Convection::PredictorCorrector,
            Some(other) => panic!("convection {other}: ab2 or pc2b"),
        },
        hover_wake_revolutions: arg(4, "wake revolutions", defaults.hover_wake_revolutions),
        load_revolutions: args.get(6).map_or(defaults.load_revolutions, |s| s.parse().expect("load revolutions")),
        core_growth_a1: arg(7, "a1", defaults.core_growth_a1),
        wake: args.get(8).map_or(defaults.wake, |s| s.parse().expect("wake: filaments or particles")),
        conversion_revolutions: arg(9, "conversion revolutions", defaults.conversion_revolutions),
        merge_overlap: arg(10, "merge overlap", defaults.merge_overlap),
        ..defaults
    };
    let shift_m = arg(5, "shift [m]", 0.0);
    let full =
        validate::nasa_full(FieldOptions::for_harmonics(20, 2), options, shift_m, &FieldCache::default(), &|_, _| {})
            .expect("NASA cases");
    println!(
        "| case | thrust full [N] | fast [N] | experiment [N] | thesis [N] | 2/rev amplitude of the total [N] | ΔPWL full [dB] | experiment [dB] | full − experiment [dB] | thesis [dB] | revolutions | coherence per rotor | tip-vortex nodes above the disc within 3 cm of the mid-plane (highest [m]) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (c, run) in &full {
        let coherence: Vec<String> = run.coherence.iter().map(|g| format!("{g:.3}")).collect();
        println!(
            "| {} | {:.2} | {:.2} | {} | {} | {:.3} | {:+.2} | {:+.1} | {:+.3} | {:+.1} | {}{} | {} | {} ({:.3}) |",
            c.id,
            c.thrust_n,
            run.fast_thrust_n,
            c.experiment_thrust_n,
            c.thesis_thrust_n,
            run.thrust_2rev_n,
            c.delta_pwl_db,
            c.experiment_delta_pwl_db,
            c.delta_pwl_db - c.experiment_delta_pwl_db,
            c.thesis_delta_pwl_db,
            run.revolutions,
            if run.periodic { "" } else { " (budget)" },
            coherence.join(", "),
            run.returned_tip_nodes,
            run.highest_returned_m
        );
    }
}
