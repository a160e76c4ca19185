//! `rotorphase validate nasa [--rotor-model fast|full] [--step-deg D] [--load-revolutions K]
//! [--rig-shift-m X] [--core-over-c75 C] [--wake-revolutions W] [--wake filaments|particles]
//! [--conversion-revolutions A] [--json] [--out DIR]`: the NASA dual-rotor reproduction, with the
//! fast model or every rig simulated in full.

use super::{Failure, common};
use anyhow::Context;
use rotorphase::aero::vortex::{VortexOptions, WakeModel};
use rotorphase::phasing::{FieldCache, FieldOptions};
use rotorphase::validate::{self, FullRun, NasaCase};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// Which validation: `nasa`
    #[arg(value_parser = ["nasa"])]
    pub which: String,
    /// JSON on stdout
    #[arg(long)]
    pub json: bool,
    /// Directory for the report (cases.json and the BPF polar plots)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The rotors' loads: bemt (default; isolated blade-element rotors; `fast` is the same), vortex
    /// (every rotor simulated alone with its free wake at the default options, superposed) or full
    /// (each rig simulated with its free wakes interacting; minutes)
    #[arg(long, value_parser = ["fast", "bemt", "vortex", "full"], default_value = "bemt")]
    pub rotor_model: String,
    /// Rotor turn per time step of the full simulation [deg] (default 10); 360/step a multiple of
    /// the blade count
    #[arg(long)]
    pub step_deg: Option<f64>,
    /// Revolutions whose phase-locked mean becomes the full simulation's loads (default 2)
    #[arg(long)]
    pub load_revolutions: Option<usize>,
    /// Moves the simulated rig along x [m] (default 0; the acoustic placement stays): a physically
    /// identical run whose rounding differs
    #[arg(long, allow_hyphen_values = true)]
    pub rig_shift_m: Option<f64>,
    /// Initial vortex core radius over the chord at 0.75 R of the full simulation (default 0.8)
    #[arg(long)]
    pub core_over_c75: Option<f64>,
    /// Hover wake age of the full simulation in revolutions (default 8)
    #[arg(long)]
    pub wake_revolutions: Option<f64>,
    /// The full simulation's far wake: filaments or particles (default: the simulation's default)
    #[arg(long, value_parser = common::enum_parser::<WakeModel>())]
    pub wake: Option<WakeModel>,
    /// Age at which the full simulation's filaments become particles, with --wake particles [rev]
    /// (default 1)
    #[arg(long)]
    pub conversion_revolutions: Option<f64>,
    /// a₁ of the particles' turbulent core growth, with --wake particles (default 6.5e-5)
    #[arg(long)]
    pub particle_core_growth_a1: Option<f64>,
    /// Lifting-line elements per blade of the full simulation (default 16)
    #[arg(long)]
    pub sections: Option<usize>,
}

/// The fast model's table.
#[derive(Debug, Serialize)]
pub struct NasaReport<'a> {
    pub cases: &'a [NasaCase],
}

/// One case of the full-simulation table: the fast table's fields and what the run adds.
#[derive(Debug, Serialize)]
pub struct FullCase<'a> {
    #[serde(flatten)]
    pub case: &'a NasaCase,
    #[serde(flatten)]
    pub run: &'a FullRun,
}

/// The full simulation's table, with the options it ran at.
#[derive(Debug, Serialize)]
pub struct FullReport<'a> {
    pub step_deg: f64,
    pub load_revolutions: usize,
    pub rig_shift_m: f64,
    /// Every setting of the full simulation.
    pub vortex_options: VortexOptions,
    pub cases: Vec<FullCase<'a>>,
}

/// The full simulation's options the flags spell, checked against the rigs' two blades.
fn vortex_options(args: &ValidateArgs) -> Result<(VortexOptions, f64), Failure> {
    let defaults = VortexOptions::default();
    let options = VortexOptions {
        step_deg: args.step_deg.unwrap_or(defaults.step_deg),
        load_revolutions: args.load_revolutions.unwrap_or(defaults.load_revolutions),
        core_over_chord75: args.core_over_c75.unwrap_or(defaults.core_over_chord75),
        hover_wake_revolutions: args.wake_revolutions.unwrap_or(defaults.hover_wake_revolutions),
        wake: args.wake.unwrap_or(defaults.wake),
        conversion_revolutions: args.conversion_revolutions.unwrap_or(defaults.conversion_revolutions),
        particle_core_growth_a1: args.particle_core_growth_a1.unwrap_or(defaults.particle_core_growth_a1),
        sections: args.sections.unwrap_or(defaults.sections),
        ..defaults
    };
    options.validate(2).map_err(Failure::bad_input)?;
    let shift = args.rig_shift_m.unwrap_or(0.0);
    if !shift.is_finite() || shift.abs() > 100.0 {
        return Err(Failure::bad_input(format!("--rig-shift-m {shift}: must be within ±100 m")));
    }
    Ok((options, shift))
}

pub fn run(args: ValidateArgs) -> Result<(), Failure> {
    let options = FieldOptions { bpf_harmonics: 5, samples_per_revolution: 180 };
    if args.rotor_model == "full" {
        return run_full(&args, options);
    }
    let full_only = [
        args.step_deg.is_some(),
        args.load_revolutions.is_some(),
        args.rig_shift_m.is_some(),
        args.core_over_c75.is_some(),
        args.wake_revolutions.is_some(),
        args.wake.is_some(),
        args.conversion_revolutions.is_some(),
        args.particle_core_growth_a1.is_some(),
        args.sections.is_some(),
    ];
    if full_only.contains(&true) {
        return Err(Failure::bad_input(
            "--step-deg, --load-revolutions, --rig-shift-m, --core-over-c75, --wake-revolutions, --wake, \
             --conversion-revolutions, --particle-core-growth-a1 and --sections go with --rotor-model full",
        ));
    }
    let bar = common::progress(args.json, "NASA rig cases");
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let cases = if args.rotor_model == "vortex" {
        validate::nasa_isolated_vortex(options, VortexOptions::default(), &FieldCache::default(), &progress)
    } else {
        validate::nasa(options, &FieldCache::default(), &progress)
    }
    .map_err(|e| Failure::other(anyhow::Error::new(e)))?;
    bar.finish_and_clear();
    if let Some(dir) = &args.out {
        super::plots::nasa(dir, &cases)?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &NasaReport { cases: &cases }).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return Ok(());
    }
    writeln!(
        out,
        "NASA dual-rotor rig, BPF sound power through the lower hemisphere at 1.9 m (thesis tables 4.4, 4.5), \
         rotor model {}",
        if args.rotor_model == "vortex" { "vortex (isolated free wakes)" } else { "bemt" }
    )
    .context("writing")?;
    writeln!(out, "case  configuration      ΔΨ [deg]  ΔPWL [dB]  band 0…−45° [dB]  experiment [dB]  thesis [dB]  thrust [N]  exp. [N]  thesis [N]").context("writing")?;
    for c in &cases {
        writeln!(
            out,
            "{:4}  {:17}  {:>8}  {:>9.2}  {:>16.2}  {:>15.1}  {:>11.1}  {:>10.2}  {:>8.1}  {:>10.1}",
            c.id,
            c.configuration,
            c.phase_deg.map_or("—".to_string(), |p| format!("{p:.0}")),
            c.delta_pwl_db,
            c.band_delta_pwl_db,
            c.experiment_delta_pwl_db,
            c.thesis_delta_pwl_db,
            c.thrust_n,
            c.experiment_thrust_n,
            c.thesis_thrust_n
        )
        .context("writing")?;
    }
    Ok(())
}

fn run_full(args: &ValidateArgs, options: FieldOptions) -> Result<(), Failure> {
    let (vortex, shift) = vortex_options(args)?;
    if args.out.is_some() {
        return Err(Failure::bad_input("--out goes with the fast model's table"));
    }
    let bar = common::progress(args.json, "NASA rigs, full simulation");
    let rows = validate::nasa_full(options, vortex, shift, &FieldCache::default(), &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .map_err(|e| Failure::other(anyhow::Error::new(e)))?;
    bar.finish_and_clear();
    let mut out = std::io::stdout().lock();
    if args.json {
        let report = FullReport {
            step_deg: vortex.step_deg,
            load_revolutions: vortex.load_revolutions,
            rig_shift_m: shift,
            vortex_options: vortex,
            cases: rows.iter().map(|(case, run)| FullCase { case, run }).collect(),
        };
        serde_json::to_writer(&mut out, &report).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return Ok(());
    }
    writeln!(
        out,
        "NASA dual-rotor rig, full simulation ({}° step, loads of the last {} revolutions, rig moved {} m, \
         core {} c75, hover wake {} revolutions, far wake {}{}): BPF sound power through the lower \
         hemisphere at 1.9 m (thesis tables 4.4, 4.5)",
        vortex.step_deg,
        vortex.load_revolutions,
        shift,
        vortex.core_over_chord75,
        vortex.hover_wake_revolutions,
        vortex.wake,
        if vortex.wake == WakeModel::Particles {
            format!(" from {} revolutions", vortex.conversion_revolutions)
        } else {
            String::new()
        }
    )
    .context("writing")?;
    writeln!(out, "case  ΔPWL [dB]  experiment [dB]  full − exp. [dB]  thrust [N]  fast [N]  exp. [N]  2/rev [N]  revolutions  coherence (per rotor)  returned tip nodes (highest [m])").context("writing")?;
    for (c, r) in &rows {
        let coherence: Vec<String> = r.coherence.iter().map(|g| format!("{g:.3}")).collect();
        writeln!(
            out,
            "{:4}  {:>9.2}  {:>15.1}  {:>16.3}  {:>10.2}  {:>8.2}  {:>8.1}  {:>9.3}  {:>11}  {:>21}  {} ({:.3})",
            c.id,
            c.delta_pwl_db,
            c.experiment_delta_pwl_db,
            c.delta_pwl_db - c.experiment_delta_pwl_db,
            c.thrust_n,
            r.fast_thrust_n,
            c.experiment_thrust_n,
            r.thrust_2rev_n,
            format!("{}{}", r.revolutions, if r.periodic { "" } else { " (budget)" }),
            coherence.join(" "),
            r.returned_tip_nodes,
            r.highest_returned_m
        )
        .context("writing")?;
    }
    Ok(())
}
