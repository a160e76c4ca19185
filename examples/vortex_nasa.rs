//! The NASA dual-rotor rig with the full simulation: mean thrust per case beside thesis table 4.4,
//! the 2/rev oscillation of the pair's thrust, and ΔPWL of the BPF tone through the 1.9 m
//! hemisphere (as `rotorphase validate nasa`, with the simulated loads).
//!
//! `cargo run --release --example vortex_nasa -- [STEP_DEG]` (default 20°).

use rotorphase::acoustics::{HemisphereResolution, ObserverGrid};
use rotorphase::aero::Bemt;
use rotorphase::aero::vortex::VortexOptions;
use rotorphase::case::{shipped, vehicle::CaseKind};
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, Weighting, metrics};
use rotorphase::simulate;

/// (id, case, experiment ΔPWL, thesis ΔPWL, experiment thrust, thesis thrust): SPEC §7 tables 4.4, 4.5.
const TABLE: [(&str, &str, f64, f64, f64, f64); 6] = [
    ("a", "nasa_single", -3.0, -3.0, 4.9, 5.3),
    ("b", "nasa_counter_0", 0.4, 0.2, 9.3, 10.6),
    ("c", "nasa_counter_90", -0.3, 0.1, 9.8, 10.5),
    ("d", "nasa_co_0", 2.5, 2.5, 10.0, 10.6),
    ("e", "nasa_co_45", -0.2, 0.0, 10.0, 10.5),
    ("f", "nasa_co_90", -5.8, -5.6, 10.0, 10.5),
];

fn main() {
    let step_deg = std::env::args().nth(1).map_or(20.0, |s| s.parse().expect("step"));
    let options = VortexOptions { step_deg, ..VortexOptions::default() };
    let hemisphere = ObserverGrid::hemisphere(1.9, HemisphereResolution::DEFAULT).expect("fixed layout");
    let field_options = FieldOptions::for_harmonics(20, 2);
    let cache = FieldCache::default();
    let mut single_power = None;
    println!(
        "| case | thrust full [N] | fast [N] | experiment [N] | thesis [N] | 2/rev amplitude of the total [N] | ΔPWL full [dB] | experiment [dB] | thesis [dB] | revolutions |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (id, name, exp_pwl, thesis_pwl, exp_t, thesis_t) in TABLE {
        let case = shipped::case(name).expect("shipped").expect("valid");
        let (fast, trim) = Configuration::from_case(&case, &Bemt { options: case.model }).expect("loads");
        let CaseKind::Rig { phases_rad, .. } = &case.kind else { panic!("rig case") };
        let mut sim = simulate::simulation(&case, &trim, phases_rad, options).expect("set-up");
        let outcome = sim.run(&|_, _| {}).expect("simulation");
        let full = simulate::full_configuration(&fast, &outcome).expect("configuration");
        let fields = full.fields(&hemisphere, field_options, &cache, &|_, _| {}).expect("fields");
        let ms = PhaseEvaluator::new(&fields)
            .expect("evaluator")
            .mean_square(phases_rad, Weighting::BpfBand)
            .expect("phases");
        let power = hemisphere.integrate(&metrics::intensity_w_m2(&ms, full.medium)).expect("panels");
        let single = *single_power.get_or_insert(power);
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
        let two_per_rev = 2.0 * re.hypot(im) / n as f64;
        let revs = match outcome.termination {
            rotorphase::aero::vortex::Termination::Periodic { revolutions, .. } => format!("{revolutions}"),
            rotorphase::aero::vortex::Termination::Budget { revolutions, .. } => format!("{revolutions} (budget)"),
        };
        println!(
            "| {id} | {:.2} | {:.2} | {exp_t} | {thesis_t} | {two_per_rev:.3} | {:+.2} | {exp_pwl:+.1} | {thesis_pwl:+.1} | {revs} |",
            outcome.rotors.iter().map(|r| r.loads.hub.thrust_n).sum::<f64>(),
            fast.loads.iter().map(|l| l.hub.thrust_n).sum::<f64>(),
            metrics::delta_pwl_db(power, 2.0 * single),
        );
    }
}
