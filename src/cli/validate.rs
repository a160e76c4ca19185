//! `rotorphase validate nasa [--json] [--out DIR]`: the NASA dual-rotor reproduction.

use super::{Failure, common};
use anyhow::Context;
use rotorphase::phasing::{FieldCache, FieldOptions};
use rotorphase::validate::{self, NasaCase};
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
}

#[derive(Debug, Serialize)]
pub struct NasaReport<'a> {
    pub cases: &'a [NasaCase],
}

pub fn run(args: ValidateArgs) -> Result<(), Failure> {
    let bar = common::progress(args.json, "NASA rig cases");
    let options = FieldOptions { bpf_harmonics: 5, samples_per_revolution: 180 };
    let cases = validate::nasa(options, &FieldCache::default(), &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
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
        "NASA dual-rotor rig, BPF sound power through the lower hemisphere at 1.9 m (thesis tables 4.4, 4.5)"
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
