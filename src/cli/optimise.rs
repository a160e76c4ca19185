//! `rotorphase optimise CASE --sector S [--method M] [--budget N] [--seed K] [--phase-error-deg σ]`:
//! the phase vector minimising the sector mean OASPL, by the optimisers of `rotorphase::optim`.

use super::{Failure, common};
use anyhow::Context;
use rotorphase::optim::{Driver, Method, OptimError, Outcome, StopRules, Termination, robust};
use rotorphase::phasing::{self, AllPhasesObjective, FieldCache, FieldOptions, SectorObjective};
use serde::Serialize;
use std::io::Write;

/// Output warping of the surrogates for a level in dB: 10/ln 10 models the power ratio.
const WARP_DB: f64 = 10.0 / std::f64::consts::LN_10;

#[derive(Debug, clap::Args)]
pub struct OptimiseArgs {
    /// Case file (TOML) or shipped case name, e.g. quad_forward
    pub case: String,
    /// front, port, starboard or custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M
    #[arg(long, default_value = "front")]
    pub sector: String,
    /// ground or hemisphere
    #[arg(long, default_value = "ground")]
    pub grid: String,
    /// gp (a process per observer), gp_scalar (one on the sector mean), rbf, random, de, exhaustive
    /// (2° grid) or multistart (compass search)
    #[arg(long, default_value = "gp")]
    pub method: String,
    /// Most objective evaluations [default: gp, gp_scalar, rbf 15·(N−1), random/de 1000·(N−1), exhaustive the
    /// whole grid, multistart 100 000]
    #[arg(long)]
    pub budget: Option<usize>,
    /// Seed of every random choice; the same seed gives the same history
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Points proposed per surrogate iteration (kriging believer for gp)
    #[arg(long, default_value_t = 1)]
    pub batch: usize,
    /// Standard deviation of each rotor's phase-controller error [deg]: adds the robustness block
    #[arg(long)]
    pub phase_error_deg: Option<f64>,
    /// Monte Carlo samples of the robustness block
    #[arg(long, default_value_t = 2000)]
    pub samples: usize,
    /// BPF harmonics kept
    #[arg(long, default_value_t = 20)]
    pub bpf_harmonics: usize,
    /// JSON on stdout
    #[arg(long)]
    pub json: bool,
}

/// The optimisation result (field names are a contract).
#[derive(Debug, Serialize)]
pub struct OptimiseReport {
    pub case: String,
    pub sector: String,
    pub method: Method,
    pub seed: u64,
    /// One per rotor, rotor 1 = 0, wrapped to [−180°/B, 180°/B).
    pub best_phases_deg: Vec<f64>,
    pub sector_mean_oaspl_db: f64,
    /// Unsynchronised: per observer the incoherent sum of the rotors' mean squares.
    pub baseline_sector_mean_oaspl_db: f64,
    /// Baseline minus optimum [dB].
    pub reduction_db: f64,
    pub evaluations: usize,
    pub termination: Termination,
    pub history: Vec<HistoryEntry>,
    /// The optimiser's non-fatal findings.
    pub warnings: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robustness: Option<Robustness>,
}

#[derive(Debug, Serialize)]
pub struct HistoryEntry {
    pub evaluation: usize,
    pub phases_deg: Vec<f64>,
    /// null when the evaluation failed.
    pub value_db: Option<f64>,
}

/// Sector mean OASPL under controller error, seeded Monte Carlo (seed = `--seed`).
#[derive(Debug, Serialize)]
pub struct Robustness {
    pub phase_error_deg: f64,
    pub samples: usize,
    /// Every rotor's phase off by an independent N(0, σ²) error from the optimum.
    pub optimum_mean_db: f64,
    pub optimum_p90_db: f64,
    /// Every rotor's phase independent and uniform: the unsynchronised controller. Its mean of dB
    /// values lies below `baseline_sector_mean_oaspl_db`, the dB of the mean squares (Jensen).
    pub baseline_mean_db: f64,
    pub baseline_p90_db: f64,
}

fn optim_failure(e: OptimError) -> Failure {
    match e {
        OptimError::Surrogate(_) => Failure::other(anyhow::Error::new(e)),
        other => Failure::bad_input(other),
    }
}

pub fn run(args: OptimiseArgs) -> Result<(), Failure> {
    let method = Method::parse(&args.method).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        Failure::bad_input(format!("--method {}: expected one of {}", args.method, names.join(", ")))
    })?;
    if let Some(s) = args.phase_error_deg.filter(|s| !(s.is_finite() && *s >= 0.0)) {
        return Err(Failure::bad_input(format!("--phase-error-deg {s}: expected a finite value ≥ 0")));
    }
    let case = common::load_case(&args.case)?;
    let grid = common::grid(&args.grid)?;
    let sector = common::sector(&args.sector)?;
    let (config, _) = common::configuration(&case)?;
    if config.rotors() < 2 {
        return Err(Failure::bad_input(format!("{}: one rotor, no relative phase to optimise", case.name)));
    }
    let indices = sector.select(&grid);
    if indices.is_empty() {
        return Err(Failure::bad_input(format!(
            "--sector {}: no observer of the {} grid lies in it",
            args.sector, args.grid
        )));
    }
    let options = FieldOptions::for_harmonics(args.bpf_harmonics, config.blades());
    let evaluator = common::evaluator(&config, &grid, options, &FieldCache::default(), args.json)?;
    let in_sector = evaluator.restrict(&indices);
    let objective = SectorObjective { evaluator: &in_sector };
    let space = objective.space().map_err(optim_failure)?;
    let d = space.dim();
    let budget = args.budget.unwrap_or(match method {
        Method::Gp | Method::GpScalar | Method::Rbf => 15 * d,
        Method::Random | Method::De => 1000 * d,
        Method::Exhaustive => 90usize.saturating_pow(d as u32),
        Method::Multistart => 100_000,
    });
    let mut optimizer = method.optimizer(&space, args.seed, args.batch, Some(WARP_DB)).map_err(optim_failure)?;
    let bar =
        common::progress(args.json, &format!("{} on {} ({} observers)", method.name(), args.sector, indices.len()));
    bar.set_length(budget as u64);
    let outcome: Outcome = Driver::new(space, StopRules::budget(budget))
        .run(&objective, optimizer.as_mut(), &mut |event| {
            bar.set_position(event.evaluations as u64);
            if let Some(b) = event.best {
                bar.set_message(format!("{} on {}: best {b:.2} dB", method.name(), args.sector));
            }
        })
        .map_err(optim_failure)?;
    bar.finish_and_clear();
    let best = outcome.best_point.as_ref().ok_or_else(|| Failure::other(anyhow::anyhow!("no evaluation succeeded")))?;
    let blades = config.blades();
    let wrap = |phases: &[f64]| phasing::wrapped_deg(phases, blades);
    let best_full = SectorObjective::phases(best);
    let value = outcome.best_value.expect("with a best point");
    let baseline = in_sector.baseline_mean_level_db();

    let robustness = match args.phase_error_deg {
        None => None,
        Some(sigma_deg) => {
            let all = AllPhasesObjective { evaluator: &in_sector };
            let all_space = all.space().map_err(optim_failure)?;
            let at_optimum =
                robust::perturbed(&all, &all_space, &best_full, sigma_deg.to_radians(), args.samples, args.seed)
                    .map_err(optim_failure)?;
            let unsynchronised = robust::uniform(&all, &all_space, args.samples, args.seed).map_err(optim_failure)?;
            Some(Robustness {
                phase_error_deg: sigma_deg,
                samples: args.samples,
                optimum_mean_db: at_optimum.mean,
                optimum_p90_db: at_optimum.p90,
                baseline_mean_db: unsynchronised.mean,
                baseline_p90_db: unsynchronised.p90,
            })
        }
    };
    let report = OptimiseReport {
        case: case.name.clone(),
        sector: args.sector.clone(),
        method,
        seed: args.seed,
        best_phases_deg: wrap(&best_full),
        sector_mean_oaspl_db: value,
        baseline_sector_mean_oaspl_db: baseline,
        reduction_db: baseline - value,
        evaluations: outcome.history.len(),
        termination: outcome.termination,
        history: outcome
            .history
            .iter()
            .map(|r| HistoryEntry {
                evaluation: r.evaluation,
                phases_deg: wrap(&SectorObjective::phases(&r.point)),
                value_db: r.value.as_ref().ok().copied(),
            })
            .collect(),
        warnings: outcome.warnings.clone(),
        robustness,
    };
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &report).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return Ok(());
    }
    let r = &report;
    let mut lines = vec![
        format!(
            "case {}, sector {} ({} observers), method {}, seed {}",
            r.case,
            r.sector,
            indices.len(),
            args.method,
            r.seed
        ),
        format!("{:<8} {:>12}", "rotor", "phase [deg]"),
    ];
    lines.extend(r.best_phases_deg.iter().enumerate().map(|(k, p)| format!("{:<8} {p:>12.2}", k + 1)));
    lines.push(format!("sector mean OASPL      {:.2} dB", r.sector_mean_oaspl_db));
    lines.push(format!(
        "unsynchronised         {:.2} dB (reduction {:.2} dB)",
        r.baseline_sector_mean_oaspl_db, r.reduction_db
    ));
    lines.push(format!("evaluations            {} ({:?})", r.evaluations, r.termination));
    lines.extend(r.warnings.iter().map(|w| format!("warning: {w}")));
    if let Some(b) = &r.robustness {
        lines.push(format!(
            "phase error σ = {}°     optimum mean {:.2} dB, 90th percentile {:.2} dB ({} samples)",
            b.phase_error_deg, b.optimum_mean_db, b.optimum_p90_db, b.samples
        ));
        lines.push(format!(
            "random phases          mean {:.2} dB, 90th percentile {:.2} dB",
            b.baseline_mean_db, b.baseline_p90_db
        ));
    }
    for l in lines {
        writeln!(out, "{l}").context("writing")?;
    }
    Ok(())
}
