//! `rotorphase optimise CASE --sector S [--method M] [--budget N] [--seed K] [--phase-error-deg σ]
//! [--rotor-model bemt|vortex] [--confirm …]`: the phase vector minimising the sector mean OASPL, by
//! the optimisers of `rotorphase::optim`.

use super::{Failure, common};
use anyhow::Context;
use rotorphase::acoustics::Sector;
use rotorphase::optim::{Event, Method};
use rotorphase::phasing::{FieldCache, FieldOptions};
use rotorphase::pipeline::{
    self, ConfirmModel, ConfirmProgress, ConfirmSettings, FastRotorModel, Hooks, OptimiseSettings, Subject,
};
use rotorphase::pipeline::{FullConfirmation, GridSpec, SolvedGrid};
use rotorphase::report::svg::{self, Heatmap, Overlay, SectorOutline};
use std::io::Write;

#[derive(Debug, clap::Args)]
pub struct OptimiseArgs {
    /// Case file (TOML) or shipped case name, e.g. quad_forward
    pub case: String,
    /// front, port, starboard or custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M
    #[arg(long, default_value = "front")]
    pub sector: String,
    /// ground[:SPACING_M] (default 5 m) or hemisphere[:STEP_DEG] (default 5°)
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
    /// Single-rotor solutions the fast model superposes: bemt (blade elements, milliseconds) or
    /// vortex (every rotor simulated alone with its free wake at the confirm's step and sections, as
    /// the thesis superposed isolated UPM rotors; a minute or so). The trim stays the blade-element one
    #[arg(long, default_value = "bemt")]
    pub rotor_model: String,
    /// Re-evaluate the best phases with the confirm model (default the full simulation: minutes)
    #[arg(long)]
    pub confirm: bool,
    /// full (free-wake vortex simulation, all rotors interacting) or direct (time-domain FW-H of
    /// the same isolated-rotor loads, seconds)
    #[arg(long, requires = "confirm", default_value = "full")]
    pub confirm_model: String,
    /// Revolution budget of the full confirm; it stops earlier once the thrust is periodic
    #[arg(long, requires = "confirm", default_value_t = ConfirmSettings::default().revolutions)]
    pub confirm_revolutions: usize,
    /// Rotor turn per time step of the full confirm [deg]; 360/step a multiple of the blade count
    #[arg(long, requires = "confirm", default_value_t = ConfirmSettings::default().step_deg)]
    pub confirm_step_deg: f64,
    /// Lifting-line elements per blade of the full confirm
    #[arg(long, requires = "confirm", default_value_t = ConfirmSettings::default().sections)]
    pub confirm_sections: usize,
    /// Write the full confirm's difference map (full − fast OASPL) as an SVG contour map here
    /// (ground grids)
    #[arg(long, requires = "confirm")]
    pub confirm_map: Option<std::path::PathBuf>,
    /// JSON on stdout
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: OptimiseArgs) -> Result<(), Failure> {
    let rotor_model = FastRotorModel::parse(&args.rotor_model)
        .ok_or_else(|| Failure::bad_input(format!("--rotor-model {}: expected bemt or vortex", args.rotor_model)))?;
    let method = Method::parse(&args.method).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        Failure::bad_input(format!("--method {}: expected one of {}", args.method, names.join(", ")))
    })?;
    if let Some(s) = args.phase_error_deg.filter(|s| !(s.is_finite() && *s >= 0.0)) {
        return Err(Failure::bad_input(format!("--phase-error-deg {s}: expected a finite value ≥ 0")));
    }
    let confirm = if args.confirm {
        let model = ConfirmModel::parse(&args.confirm_model).ok_or_else(|| {
            Failure::bad_input(format!("--confirm-model {}: expected full or direct", args.confirm_model))
        })?;
        Some(ConfirmSettings {
            model,
            revolutions: args.confirm_revolutions,
            step_deg: args.confirm_step_deg,
            sections: args.confirm_sections,
        })
    } else {
        None
    };
    let case = common::load_case(&args.case)?;
    let spec = common::grid(&args.grid)?;
    if args.confirm_map.is_some() && !matches!(confirm.map(|c| c.model), Some(ConfirmModel::Full)) {
        return Err(Failure::bad_input("--confirm-map: only the full confirm model has a difference map"));
    }
    if args.confirm_map.is_some() && !matches!(spec, GridSpec::Ground { .. }) {
        return Err(Failure::bad_input("--confirm-map: a map of the ground grid only"));
    }
    let (bemt, trim) = common::configuration(&case)?;
    let settings = OptimiseSettings {
        method,
        budget: args.budget,
        seed: args.seed,
        batch: args.batch,
        phase_error_deg: args.phase_error_deg,
        samples: args.samples,
        confirm,
    };
    // refused before the isolated rotors are simulated, the fields built and the search run
    settings.validate(&bemt).map_err(common::pipeline_failure)?;
    let fast_vortex = rotor_model.vortex_options(confirm.unwrap_or_default().vortex_options());
    let config = match fast_vortex {
        None => bemt,
        Some(options) => {
            let spinner = common::spinner(args.json, &format!("each of the {} rotors alone", bemt.rotors()));
            let config =
                FastRotorModel::Vortex.configuration(&case, &bemt, &trim, options).map_err(common::pipeline_failure)?;
            spinner.finish_and_clear();
            config
        }
    };
    let options = FieldOptions::for_harmonics(args.bpf_harmonics, config.blades());
    let solved = common::solved_grid(&config, spec, options, &FieldCache::default(), args.json)?;
    let bar = common::progress(args.json, &format!("{} on {}", method.name(), args.sector));
    let (mut on_trials, mut on_progress) = (
        |_: &[pipeline::Trial]| Ok(()),
        |event: &Event| {
            bar.set_length(event.budget as u64);
            bar.set_position(event.evaluations as u64);
            if let Some(b) = event.best {
                bar.set_message(format!("{} on {}: best {b:.2} dB", method.name(), args.sector));
            }
        },
    );
    let confirm_bar = std::cell::OnceCell::new();
    let mut on_confirm = |p: &ConfirmProgress| {
        let bar = confirm_bar.get_or_init(|| {
            bar.finish_and_clear();
            common::progress(args.json, "full confirm, revolutions")
        });
        bar.set_length(p.revolutions as u64);
        bar.set_position(p.revolution as u64);
        if p.change.is_finite() {
            bar.set_message(format!("full confirm: thrust change {:.2} %", 100.0 * p.change));
        }
    };
    let mut hooks = Hooks {
        replay: &[],
        cancel: None,
        on_trials: &mut on_trials,
        on_progress: &mut on_progress,
        on_confirm: &mut on_confirm,
    };
    let subject = Subject { name: &case.name, case: &case, trim: &trim, config: &config, fast_vortex };
    let report =
        pipeline::optimise(&subject, &solved, &args.sector, &settings, &mut hooks).map_err(common::pipeline_failure)?;
    bar.finish_and_clear();
    if let Some(b) = confirm_bar.get() {
        b.finish_and_clear();
    }
    if let (Some(path), Some(full)) = (&args.confirm_map, report.confirmation.as_ref().and_then(|c| c.full.as_ref())) {
        let sector = common::sector(&args.sector)?;
        std::fs::write(path, difference_map(&case.name, &solved, &sector, &args.sector, full))
            .map_err(|e| Failure::bad_input(format!("--confirm-map {}: {e}", path.display())))?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &report).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return Ok(());
    }
    let r = &report;
    let mut lines = vec![
        format!(
            "case {}, sector {} ({} observers), method {}, seed {}, rotor model {}",
            r.case,
            r.sector,
            r.sector_observers,
            args.method,
            r.seed,
            r.rotor_model.name()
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
    if let Some(c) = &r.confirmation {
        lines.push(format!(
            "confirmed              {:.2} dB (fast {:.2} dB, difference {:+.3} dB): {}",
            c.confirmed_sector_mean_oaspl_db, c.fast_sector_mean_oaspl_db, c.difference_db, c.model_description
        ));
        if let Some(f) = &c.full {
            lines.push(format!(
                "full simulation        {} after {} revolutions ({} sections, {}° steps); sector difference \
                 {:+.2} to {:+.2} dB, mean {:+.2} dB",
                f.termination,
                f.revolutions,
                f.sections,
                f.step_deg,
                f.sector_difference_min_db,
                f.sector_difference_max_db,
                f.sector_difference_mean_db
            ));
            lines.push(format!(
                "full, unsynchronised   {:.2} dB (reduction {:.2} dB)",
                f.baseline_sector_mean_oaspl_db, f.reduction_db
            ));
            if let (Some(alone), Some(interaction)) = (f.isolated_sector_mean_oaspl_db, f.interaction_db) {
                lines.push(format!(
                    "isolated free wakes    {alone:.2} dB (each rotor simulated alone, superposed): interaction {interaction:+.2} dB"
                ));
            }
            lines.extend(f.warnings.iter().map(|w| format!("confirm warning: {w}")));
        }
    }
    for l in lines {
        writeln!(out, "{l}").context("writing")?;
    }
    Ok(())
}

/// The difference map on the ground grid, the sector outlined (as `rotorphase simulate` draws its
/// footprint difference).
fn difference_map(case: &str, solved: &SolvedGrid, sector: &Sector, name: &str, full: &FullConfirmation) -> String {
    let points = solved.grid.points_m.iter().map(|p| (p.x, p.y));
    let map = Heatmap::on_grid(points, full.difference_map_db.clone(), "ΔOASPL [dB]", true);
    let overlay = Overlay { sectors: vec![SectorOutline::of(sector, name)], ..Overlay::default() };
    svg::contour_map(&format!("{case}: full simulation − fast model at the best phases"), &map, &overlay)
}
