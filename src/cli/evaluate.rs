//! `rotorphase evaluate CASE --phases a,b,… [--sector S] [--grid G]` or `--phases-file F`: the
//! metrics of phase vectors by phase superposition.

use super::{Failure, common};
use anyhow::Context;
use rotorphase::phasing::{self, FieldCache, FieldOptions, Scratch, Weighting, metrics};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {
    /// Case file (TOML) or shipped case name, e.g. quad_forward
    pub case: String,
    /// Phases ΔΨ_k [deg], one per rotor, comma-separated (rotor 1 is the reference)
    #[arg(long, allow_hyphen_values = true, required_unless_present = "phases_file", conflicts_with = "phases_file")]
    pub phases: Option<String>,
    /// File with one comma-separated phase vector [deg] per line (batch sweep)
    #[arg(long)]
    pub phases_file: Option<PathBuf>,
    /// front, port, starboard or custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M
    #[arg(long, default_value = "front")]
    pub sector: String,
    /// ground[:SPACING_M] (default 5 m) or hemisphere[:STEP_DEG] (default 5°)
    #[arg(long, default_value = "ground")]
    pub grid: String,
    /// BPF harmonics kept
    #[arg(long, default_value_t = 20)]
    pub bpf_harmonics: usize,
    /// JSON on stdout
    #[arg(long)]
    pub json: bool,
}

/// One phase vector's metrics (field names are a contract).
#[derive(Debug, Serialize)]
pub struct EvaluateReport {
    /// Wrapped to [−180°/B, 180°/B).
    pub phases_deg: Vec<f64>,
    pub grid: String,
    pub sector: String,
    pub sector_mean_oaspl_db: f64,
    pub baseline_sector_mean_oaspl_db: f64,
    pub max_oaspl_db: f64,
    pub min_oaspl_db: f64,
    pub mean_oaspl_db: f64,
    pub mean_oaspl_a_db: f64,
    /// Closed grids only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sound_power_w: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline_sound_power_w: Option<f64>,
    pub observers: usize,
    pub sector_observers: usize,
    /// Largest share of any rotor's mean square outside the kept harmonics [-].
    pub truncation_loss: f64,
}

#[derive(Debug, Serialize)]
pub struct BatchReport {
    pub grid: String,
    pub sector: String,
    pub baseline_sector_mean_oaspl_db: f64,
    pub results: Vec<BatchResult>,
}

#[derive(Debug, Serialize)]
pub struct BatchResult {
    pub phases_deg: Vec<f64>,
    pub sector_mean_oaspl_db: f64,
}

pub fn run(args: EvaluateArgs) -> Result<(), Failure> {
    let case = common::load_case(&args.case)?;
    let grid = common::grid(&args.grid)?.build().map_err(common::pipeline_failure)?;
    let sector = common::sector(&args.sector)?;
    let (config, _) = common::configuration(&case)?;
    let options = FieldOptions::for_harmonics(args.bpf_harmonics, config.blades());
    let evaluator = common::evaluator(&config, &grid, options, &FieldCache::default(), args.json)?;
    let indices = sector.select(&grid);
    if indices.is_empty() {
        return Err(Failure::bad_input(format!(
            "--sector {}: no observer of the {} grid lies in it",
            args.sector, args.grid
        )));
    }
    let in_sector = evaluator.restrict(&indices);
    let wrap = |phases: &[f64]| phasing::wrapped_deg(phases, config.blades());
    let mut out = std::io::stdout().lock();

    if let Some(path) = &args.phases_file {
        let text = std::fs::read_to_string(path).map_err(|e| Failure::bad_input(format!("{}: {e}", path.display())))?;
        let mut scratch = Scratch::default();
        let mut results = Vec::new();
        for (line, row) in
            text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        {
            let phases = common::phases(row, config.rotors(), &format!("{}:{}", path.display(), line + 1))?;
            let mean = in_sector.mean_level_db(&phases, &mut scratch).map_err(Failure::bad_input)?;
            results.push(BatchResult { phases_deg: wrap(&phases), sector_mean_oaspl_db: mean });
        }
        let report = BatchReport {
            grid: grid.name.clone(),
            sector: args.sector.clone(),
            baseline_sector_mean_oaspl_db: in_sector.baseline_mean_level_db(),
            results,
        };
        if args.json {
            serde_json::to_writer(&mut out, &report).context("writing JSON")?;
            writeln!(out).context("writing")?;
        } else {
            writeln!(out, "{} sector mean OASPL, baseline {:.2} dB", args.sector, report.baseline_sector_mean_oaspl_db)
                .context("writing")?;
            for r in &report.results {
                let phases: Vec<String> = r.phases_deg.iter().map(|p| format!("{p:7.2}")).collect();
                writeln!(out, "[{}] deg  {:.2} dB", phases.join(", "), r.sector_mean_oaspl_db).context("writing")?;
            }
        }
        return Ok(());
    }

    let phases = common::phases(args.phases.as_deref().unwrap_or_default(), config.rotors(), "--phases")?;
    let mean_square = evaluator.mean_square(&phases, Weighting::Flat).map_err(Failure::bad_input)?;
    let levels: Vec<f64> = mean_square.iter().map(|&m| phasing::level_db(m)).collect();
    let levels_a = evaluator.levels_db(&phases, Weighting::A).map_err(Failure::bad_input)?;
    let all = metrics::LevelSummary::of(&levels).expect("grids are not empty");
    let mut scratch = Scratch::default();
    let power = |ms: &[f64]| metrics::sound_power_w(&grid, ms, config.medium);
    let report = EvaluateReport {
        phases_deg: wrap(&phases),
        grid: grid.name.clone(),
        sector: args.sector.clone(),
        sector_mean_oaspl_db: in_sector.mean_level_db(&phases, &mut scratch).map_err(Failure::bad_input)?,
        baseline_sector_mean_oaspl_db: in_sector.baseline_mean_level_db(),
        max_oaspl_db: all.max_db,
        min_oaspl_db: all.min_db,
        mean_oaspl_db: all.mean_db,
        mean_oaspl_a_db: levels_a.iter().sum::<f64>() / levels_a.len() as f64,
        sound_power_w: power(&mean_square),
        baseline_sound_power_w: power(evaluator.baseline_mean_square()),
        observers: grid.len(),
        sector_observers: indices.len(),
        truncation_loss: evaluator.truncation_loss(),
    };
    if args.json {
        serde_json::to_writer(&mut out, &report).context("writing JSON")?;
        writeln!(out).context("writing")?;
    } else {
        let r = &report;
        let lines = [
            format!(
                "case {} on {} ({} observers), sector {} ({} observers)",
                case.name, r.grid, r.observers, r.sector, r.sector_observers
            ),
            format!("phases [deg]                  {:?}", r.phases_deg),
            format!(
                "sector mean OASPL             {:.2} dB (unsynchronised {:.2} dB, change {:+.2} dB)",
                r.sector_mean_oaspl_db,
                r.baseline_sector_mean_oaspl_db,
                r.sector_mean_oaspl_db - r.baseline_sector_mean_oaspl_db
            ),
            format!(
                "grid max / min / mean OASPL   {:.2} / {:.2} / {:.2} dB",
                r.max_oaspl_db, r.min_oaspl_db, r.mean_oaspl_db
            ),
            format!("grid mean OASPL(A)            {:.2} dB(A)", r.mean_oaspl_a_db),
        ];
        for l in lines {
            writeln!(out, "{l}").context("writing")?;
        }
        if let (Some(p), Some(b)) = (r.sound_power_w, r.baseline_sound_power_w) {
            writeln!(
                out,
                "sound power                   {p:.4} W (unsynchronised {b:.4} W, ΔPWL {:+.2} dB)",
                metrics::delta_pwl_db(p, b)
            )
            .context("writing")?;
        }
    }
    Ok(())
}
