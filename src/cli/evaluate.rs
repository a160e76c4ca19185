//! `rotorphase evaluate CASE --phases a,b,… [--sector S] [--grid G]` or `--phases-file F`: the
//! metrics of phase vectors by phase superposition, as the service's evaluations compute them (one
//! request type, one report document).

use super::{Failure, common};
use anyhow::Context;
use rotorphase::phasing::{FieldCache, FieldOptions, metrics};
use rotorphase::pipeline::request::{EvaluateRequest, Layout, Limits};
use rotorphase::pipeline::{self, EvaluationReport};
use std::io::Write;
use std::path::PathBuf;

/// The flags map one-to-one onto `EvaluateRequest` and `SolutionOptions`; the defaults are the
/// request's (`rotorphase::pipeline::request`).
#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {
    /// Case file (TOML) or shipped case name, e.g. quad_forward
    pub case: String,
    /// Phases ΔΨ_k [deg], one per rotor, comma-separated (rotor 1 is the reference)
    #[arg(long, allow_hyphen_values = true, required_unless_present = "phases_file", conflicts_with = "phases_file")]
    pub phases: Option<String>,
    /// File with one comma-separated phase vector [deg] per line (batch sweep; `#` comments)
    #[arg(long)]
    pub phases_file: Option<PathBuf>,
    /// front (default), port, starboard or custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M
    #[arg(long)]
    pub sector: Option<String>,
    /// The solution: grid, harmonics, rotor model
    #[command(flatten)]
    pub solution: common::SolutionArgs,
    /// Also max, min, mean OASPL over the grid, mean dB(A), sound power (hemisphere)
    #[arg(long)]
    pub grid_metrics: bool,
    /// Also the OASPL at every observer
    #[arg(long)]
    pub map: bool,
    /// Also the spectra at these observer indices (comma-separated)
    #[arg(long, value_delimiter = ',')]
    pub spectra_at: Vec<u32>,
    /// JSON on stdout: the document of the service's `POST /v1/solutions/{id}/evaluations`
    #[arg(long)]
    pub json: bool,
}

/// The phase vectors [deg] of `--phases` or of the lines of `--phases-file`.
fn phase_vectors(args: &EvaluateArgs) -> Result<Vec<Vec<f64>>, Failure> {
    let parse = |text: &str, what: &str| -> Result<Vec<f64>, Failure> {
        text.split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| Failure::bad_input(format!("{what}: `{text}` is not a comma-separated list of numbers [deg]")))
    };
    match &args.phases_file {
        None => Ok(vec![parse(args.phases.as_deref().unwrap_or_default(), "--phases")?]),
        Some(path) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| Failure::bad_input(format!("{}: {e}", path.display())))?;
            text.lines()
                .enumerate()
                .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
                .map(|(line, row)| parse(row, &format!("{}:{}", path.display(), line + 1)))
                .collect()
        }
    }
}

pub fn run(args: EvaluateArgs) -> Result<(), Failure> {
    let case = common::load_case(&args.case)?;
    let solution = args.solution.options()?.validate().map_err(common::input_failure)?;
    let request = EvaluateRequest {
        grid: None,
        sector: args.sector.clone(),
        phases_deg: phase_vectors(&args)?,
        grid_metrics: args.grid_metrics,
        map: args.map,
        spectra_at: args.spectra_at.clone(),
    };
    let valid =
        request.validate(Layout::of_case(&case), &solution, &Limits::UNBOUNDED).map_err(common::input_failure)?;
    let (config, _) = pipeline::fast_configuration(&case, solution.rotor_model).map_err(common::pipeline_failure)?;
    let options = FieldOptions::for_harmonics(solution.bpf_harmonics, config.blades());
    let solved = common::solved_grid(&config, valid.grid, options, &FieldCache::default(), args.json)?;
    let indices = solved.sector_indices(&valid.sector_name, &valid.sector).map_err(common::input_failure)?;
    let in_sector = solved.evaluator.restrict(&indices);
    let id = solution.id(&case);
    let report = pipeline::evaluate_request(&id, &case.name, &solved, &config, &in_sector, &valid)
        .map_err(common::pipeline_failure)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &report).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return Ok(());
    }
    for line in table(&report) {
        writeln!(out, "{line}").context("writing")?;
    }
    Ok(())
}

/// The report as a table with units.
fn table(r: &EvaluationReport) -> Vec<String> {
    let mut lines = vec![
        format!(
            "case {} on {} ({} observers), sector {} ({} observers), solution {}",
            r.case, r.grid, r.observers, r.sector, r.sector_observers, r.solution_id
        ),
        format!("unsynchronised sector mean OASPL {:.2} dB", r.baseline_sector_mean_oaspl_db),
    ];
    for m in &r.results {
        let phases: Vec<String> = m.phases_deg.iter().map(|p| format!("{p:7.2}")).collect();
        lines.push(format!(
            "[{}] deg  sector mean {:.2} dB (change {:+.2} dB)",
            phases.join(", "),
            m.sector_mean_oaspl_db,
            m.sector_mean_oaspl_db - r.baseline_sector_mean_oaspl_db
        ));
        if let Some(g) = &m.grid {
            lines.push(format!(
                "    grid max / min / mean OASPL {:.2} / {:.2} / {:.2} dB, mean OASPL(A) {:.2} dB(A)",
                g.max_oaspl_db, g.min_oaspl_db, g.mean_oaspl_db, g.mean_oaspl_a_db
            ));
            if let (Some(p), Some(b)) = (g.sound_power_w, r.baseline_sound_power_w) {
                lines.push(format!(
                    "    sound power {p:.4} W (unsynchronised {b:.4} W, ΔPWL {:+.2} dB)",
                    metrics::delta_pwl_db(p, b)
                ));
            }
        }
        for s in &m.spectra {
            let levels: Vec<String> =
                s.frequency_hz.iter().zip(&s.spl_db).map(|(f, l)| format!("{f:.1} Hz {l:.1} dB")).collect();
            lines.push(format!("    observer {} spectrum: {}", s.observer, levels.join(", ")));
        }
    }
    lines
}
