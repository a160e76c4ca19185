//! `rotorphase optimise CASE --sector S [--method M] [--budget N] [--seed K] [--phase-error-deg σ]
//! [--rotor-model bemt|vortex] [--confirm …]`: the phase vector minimising the sector mean OASPL, by
//! the optimisers of `rotorphase::optim`.

use super::{Failure, common};
use anyhow::Context;
use rotorphase::acoustics::Sector;
use rotorphase::aero::vortex::VortexOptions;
use rotorphase::optim::{Event, Method};
use rotorphase::phasing::{FieldCache, FieldOptions, SectorMetric};
use rotorphase::pipeline::request::{
    ConfirmOptions, ConfirmRequest, Layout, Limits, OptimiseRequest, RefineOptions, RefineRequest, SolutionOptions,
};
use rotorphase::pipeline::{self, ConfirmModel, ConfirmProgress, FastRotorModel, Hooks, Subject};
use rotorphase::pipeline::{Constraint, FullConfirmation, GridSpec, SolvedGrid};
use rotorphase::report::svg::{self, Heatmap, Overlay, SectorOutline};
use std::io::Write;

/// The flags map one-to-one onto the fields of `OptimiseRequest` and `SolutionOptions`, the
/// service's job request; the defaults are the request's (`rotorphase::pipeline::request`).
#[derive(Debug, clap::Args)]
pub struct OptimiseArgs {
    /// Case file (TOML) or shipped case name, e.g. quad_forward
    pub case: String,
    /// front (default), port, starboard or custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M
    #[arg(long)]
    pub sector: Option<String>,
    /// The solution: grid, harmonics, rotor model
    #[command(flatten)]
    pub solution: common::SolutionArgs,
    /// gp (default; a process per observer), gp_scalar (one on the sector mean), gp_harmonics (a
    /// process per observer and harmonic on the pressure, linear in the rotors' phase factors: for
    /// 8+ rotors), rbf, random, de, exhaustive (2° grid), multistart (compass search) or lbfgs
    /// (multi-start L-BFGS on the analytic gradient); the last two take no constraints or trade-off
    #[arg(long, value_parser = common::enum_parser::<Method>())]
    pub method: Option<Method>,
    /// Most objective evaluations [default: gp, gp_scalar, gp_harmonics, rbf 15·(N−1), random/de 1000·(N−1), exhaustive the
    /// whole grid, multistart 100 000, lbfgs 20 000]
    #[arg(long)]
    pub budget: Option<u64>,
    /// Seed of every random choice (default 0); the same seed gives the same history
    #[arg(long)]
    pub seed: Option<u64>,
    /// Points proposed per surrogate iteration, 1 to 64 (default 1; kriging believer for gp)
    #[arg(long)]
    pub batch: Option<u32>,
    /// Standard deviation of each rotor's phase-controller error, 0 to 180 [deg]: adds the
    /// robustness block
    #[arg(long, allow_hyphen_values = true)]
    pub phase_error_deg: Option<f64>,
    /// Monte Carlo samples of the robustness block, 1 to 100 000 (default 2000)
    #[arg(long)]
    pub samples: Option<u32>,
    /// What the search minimises over the sector: mean (default, the mean OASPL), mean-a (mean
    /// dB(A)), bpf (mean BPF band level) or max (a soft maximum of the OASPL, T = 0.5 dB)
    #[arg(long, value_parser = common::enum_parser::<SectorMetric>())]
    pub objective: Option<SectorMetric>,
    /// Minimise the expected objective under this phase-controller error σ on every rotor,
    /// above 0 to 180 [deg], instead of the nominal sector mean
    #[arg(long, allow_hyphen_values = true)]
    pub robust_sigma_deg: Option<f64>,
    /// Error draws the robust objective averages, common to every point, 1 to 1000 (default 64)
    #[arg(long, requires = "robust_sigma_deg")]
    pub robust_samples: Option<u32>,
    /// A limit the returned phases must respect (repeatable): max-outside:DELTA_DB (the loudest
    /// observer outside the sector at most the unsynchronised loudest + DELTA), power:DELTA_DB
    /// (sound power through the 5° hemisphere, built too, at most the unsynchronised + DELTA) or
    /// max-in:SECTOR:LEVEL_DB (the loudest observer of SECTOR at most LEVEL)
    #[arg(long = "constraint", value_name = "CONSTRAINT", allow_hyphen_values = true)]
    pub constraints: Vec<String>,
    /// Trade the sector off against this second sector: the non-dominated set of the two sectors'
    /// objective (gp, default budget 40·(N−1))
    #[arg(long)]
    pub pareto: Option<String>,
    /// Write the trade-off's front as an SVG chart here (with --pareto)
    #[arg(long, requires = "pareto")]
    pub pareto_svg: Option<std::path::PathBuf>,
    /// Re-evaluate the best phases with the confirm model (default the full simulation: minutes)
    #[arg(long)]
    pub confirm: bool,
    /// full (default; free-wake vortex simulation, all rotors interacting) or direct (time-domain
    /// FW-H of the same isolated-rotor loads, seconds)
    #[arg(long, requires = "confirm", value_parser = common::enum_parser::<ConfirmModel>())]
    pub confirm_model: Option<ConfirmModel>,
    /// Revolution budget of the full confirm, 1 to 1000 (default 30); it stops earlier once the
    /// thrust is periodic
    #[arg(long, requires = "confirm")]
    pub confirm_revolutions: Option<u32>,
    /// Rotor turn per time step of the full confirm [deg] (default 10); 360/step a multiple of the
    /// blade count
    #[arg(long, requires = "confirm")]
    pub confirm_step_deg: Option<f64>,
    /// Lifting-line elements per blade of the full confirm, 4 to 100 (default 16)
    #[arg(long, requires = "confirm")]
    pub confirm_sections: Option<u32>,
    /// Initial vortex core radius of the full confirm over the chord at 0.75 R, 0.001 to 10 (default
    /// 0.8)
    #[arg(long, requires = "confirm")]
    pub confirm_core_over_c75: Option<f64>,
    /// Write the full confirm's difference map (full − fast OASPL) as an SVG contour map here
    /// (ground grids)
    #[arg(long, requires = "confirm")]
    pub confirm_map: Option<std::path::PathBuf>,
    /// After the full confirm, the full model in the loop: corrected fast model from the simulated
    /// loads, trust-region steps, the full simulation again (implies --confirm with the full model;
    /// the default for a vehicle's full confirm)
    #[arg(long, conflicts_with = "no_refine")]
    pub refine: bool,
    /// The full confirm alone, without the refinement a vehicle's full confirm has by default
    #[arg(long)]
    pub no_refine: bool,
    /// Most full simulations of --refine, the one at the fast optimum included, 1 to 20 (default 4)
    #[arg(long, requires = "refine")]
    pub refine_rounds: Option<u32>,
    /// --refine ends once the full model lies within this of the prediction and stops improving
    /// (default 0.5) [dB]
    #[arg(long, requires = "refine")]
    pub refine_tolerance_db: Option<f64>,
    /// JSON on stdout
    #[arg(long)]
    pub json: bool,
}

impl OptimiseArgs {
    /// The solution and optimisation requests the flags spell.
    fn requests(&self) -> Result<(SolutionOptions, OptimiseRequest), Failure> {
        let mut solution = self.solution.options()?;
        // the sound power is read on the hemisphere: the command line builds it beside the grid
        let power = self.constraints.iter().any(|c| matches!(Constraint::parse(c), Ok(Constraint::Power { .. })));
        let grids = solution.grids.get_or_insert_with(|| vec![GridSpec::GROUND]);
        if power && !grids.iter().any(|g| g.name() == "hemisphere") {
            grids.push(GridSpec::Hemisphere { step_deg: 5.0 });
        }
        let confirm = self.confirm.then_some(ConfirmRequest::Options(ConfirmOptions {
            model: self.confirm_model,
            revolutions: self.confirm_revolutions,
            step_deg: self.confirm_step_deg,
            sections: self.confirm_sections,
            core_over_c75: self.confirm_core_over_c75,
        }));
        let request = OptimiseRequest {
            sector: self.sector.clone(),
            method: self.method,
            budget: self.budget,
            seed: self.seed,
            batch: self.batch,
            phase_error_deg: self.phase_error_deg,
            samples: self.samples,
            objective: self.objective,
            robust_sigma_deg: self.robust_sigma_deg,
            robust_samples: self.robust_samples,
            constraints: (!self.constraints.is_empty()).then(|| self.constraints.clone()),
            pareto: self.pareto.clone(),
            confirm,
            refine: if self.no_refine {
                Some(RefineRequest::Enabled(false))
            } else {
                self.refine.then_some(RefineRequest::Options(RefineOptions {
                    rounds: self.refine_rounds,
                    tolerance_db: self.refine_tolerance_db,
                }))
            },
            ..OptimiseRequest::default()
        };
        Ok((solution, request))
    }
}

pub fn run(args: OptimiseArgs) -> Result<(), Failure> {
    let case = common::load_case(&args.case)?;
    let (solution, request) = args.requests()?;
    let solution = solution.validate().map_err(common::input_failure)?;
    // refused before the rotors are solved, the fields built and the search run
    let valid =
        request.validate(Layout::of_case(&case), &solution, &Limits::UNBOUNDED).map_err(common::input_failure)?;
    let confirm = valid.settings.confirm;
    if args.confirm_map.is_some() && !matches!(confirm.map(|c| c.model), Some(ConfirmModel::Full)) {
        return Err(Failure::bad_input("--confirm-map: only the full confirm model has a difference map"));
    }
    if args.confirm_map.is_some() && !matches!(valid.grid, GridSpec::Ground { .. }) {
        return Err(Failure::bad_input("--confirm-map: a map of the ground grid only"));
    }
    let quiet = args.json || solution.rotor_model == FastRotorModel::Bemt;
    let spinner = common::spinner(quiet, "trim, then each rotor alone with its free wake");
    let (config, trim) = pipeline::fast_configuration(&case, solution.rotor_model).map_err(common::pipeline_failure)?;
    spinner.finish_and_clear();
    let fast_vortex = solution.rotor_model.vortex_options(VortexOptions::default());
    let options = FieldOptions::for_harmonics(solution.bpf_harmonics, config.blades());
    let cache = FieldCache::default();
    let grids: Vec<SolvedGrid> = solution
        .grids
        .iter()
        .map(|&g| common::solved_grid(&config, g, options, &cache, args.json))
        .collect::<Result<_, _>>()?;
    let solved = grids.iter().find(|g| g.spec == valid.grid).expect("the request's grid is one of the solution's");
    let (method, sector_name) = (valid.settings.method, valid.sector_name.as_str());
    let bar = common::progress(args.json, &format!("{method} on {sector_name}"));
    let (mut on_trials, mut on_progress) = (
        |_: &[pipeline::Trial]| Ok(()),
        |event: &Event| {
            bar.set_length(event.budget as u64);
            bar.set_position(event.evaluations as u64);
            if let Some(b) = event.best {
                bar.set_message(format!("{method} on {sector_name}: best {b:.2} dB"));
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
        let what = p.round.map_or_else(|| "full confirm".to_string(), |r| format!("refinement round {r}"));
        if p.change.is_finite() {
            bar.set_message(format!("{what}: thrust change {:.2} %", 100.0 * p.change));
        } else {
            bar.set_message(what);
        }
    };
    let started = std::time::Instant::now();
    let clock = move || started.elapsed().as_secs_f64();
    let mut hooks = Hooks {
        replay: &[],
        cancel: None,
        on_trials: &mut on_trials,
        on_progress: &mut on_progress,
        on_confirm: &mut on_confirm,
        replay_rounds: &[],
        on_round: &mut |_| Ok(()),
        clock: Some(&clock),
    };
    let subject = Subject { name: &case.name, case: &case, trim: &trim, config: &config, fast_vortex };
    let outcome = pipeline::optimise(&subject, &grids, &valid, &mut hooks);
    bar.finish_and_clear();
    if let Some(b) = confirm_bar.get() {
        b.finish_and_clear();
    }
    // a confirm that failed keeps the search's report: it is printed, then the run fails (exit 1)
    let (report, failure) = match outcome {
        Ok(report) => (report, None),
        Err(e) => match e.kept_report().cloned() {
            Some(report) => (report, Some(common::pipeline_failure(e))),
            None => return Err(common::pipeline_failure(e)),
        },
    };
    if let (Some(path), Some(full)) = (&args.confirm_map, report.confirmation.as_ref().and_then(|c| c.full.as_ref())) {
        std::fs::write(path, difference_map(&case.name, solved, &valid.sector, sector_name, full))
            .map_err(|e| Failure::bad_input(format!("--confirm-map {}: {e}", path.display())))?;
    }
    if let (Some(path), Some(points), Some(summary)) = (&args.pareto_svg, &report.pareto, &report.pareto_summary) {
        std::fs::write(path, pareto_chart(&report, points, summary))
            .map_err(|e| Failure::bad_input(format!("--pareto-svg {}: {e}", path.display())))?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &report).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return failure.map_or(Ok(()), Err);
    }
    let r = &report;
    let mut lines = vec![
        format!(
            "case {}, sector {} ({} observers), method {}, seed {}, rotor model {}",
            r.case, r.sector, r.sector_observers, r.method, r.seed, r.rotor_model
        ),
        format!("{:<8} {:>12}", "rotor", "phase [deg]"),
    ];
    lines.extend(r.best_phases_deg.iter().enumerate().map(|(k, p)| format!("{:<8} {p:>12.2}", k + 1)));
    if r.objective != SectorMetric::Mean {
        let unit = if r.objective == SectorMetric::MeanA { "dB(A)" } else { "dB" };
        lines.push(format!(
            "objective {:<12} {:.2} {unit} (unsynchronised {:.2} {unit})",
            r.objective.to_string(),
            r.objective_db,
            r.baseline_objective_db
        ));
    }
    lines.push(format!("sector mean OASPL      {:.2} dB", r.sector_mean_oaspl_db));
    lines.push(format!(
        "unsynchronised         {:.2} dB (reduction {:.2} dB)",
        r.baseline_sector_mean_oaspl_db, r.reduction_db
    ));
    lines.push(format!("evaluations            {} ({:?})", r.evaluations, r.termination));
    lines.extend(r.warnings.iter().map(|w| format!("warning: {w}")));
    for c in &r.constraints {
        lines.push(format!(
            "constraint {:<20} {:.2} dB, limit {:.2} dB (unsynchronised {:.2} dB): {}",
            c.constraint,
            c.value_db,
            c.limit_db,
            c.baseline_db,
            if c.satisfied { "met" } else { "VIOLATED" }
        ));
    }
    if let (Some(points), Some(s)) = (&r.pareto, &r.pareto_summary) {
        lines.push(format!(
            "trade-off with {}: {} non-dominated points, hypervolume {:.2} dB² below the unsynchronised ({:.2}, {:.2}) dB",
            s.sector, s.points, s.hypervolume_db2, s.reference_db[0], s.reference_db[1]
        ));
        lines.push(format!("{:>12} {:>12}  phases [deg]", r.sector.clone() + " [dB]", s.sector.clone() + " [dB]"));
        lines.extend(points.iter().map(|p| {
            format!(
                "{:>12.2} {:>12.2}  {:?}",
                p.objectives_db[0],
                p.objectives_db[1],
                p.phases_deg.iter().map(|v| (v * 100.0).round() / 100.0).collect::<Vec<_>>()
            )
        }));
    }
    if let Some(b) = &r.robust {
        lines.push(format!(
            "robust search σ = {}°   expected {:.2} dB over {} error draws (the value searched)",
            b.sigma_deg, b.expected_db, b.samples
        ));
    }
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
    if let Some(f) = &r.refinement {
        lines.push(format!(
            "refinement             {} rounds, stop {} ({}{}): full model {:.2} dB at {:?}°, \
             full unsynchronised {:.2} dB (reduction {:.2} dB)",
            f.rounds.len(),
            f.stop,
            if f.converged { "converged" } else { "not converged" },
            if f.fixed_point { ", a fixed point" } else { "" },
            f.full_sector_mean_oaspl_db,
            f.phases_deg.iter().map(|p| (p * 100.0).round() / 100.0).collect::<Vec<_>>(),
            f.full_baseline_sector_mean_oaspl_db,
            f.confirmed_reduction_db
        ));
        lines.push(format!(
            "  against the starts   full at the fast optimum {:.2} dB, at the free-wake optimum {}: gain {:+.2} dB on the better",
            f.fast_optimum_full_db,
            f.free_wake_optimum_full_db.map_or("-".into(), |v| format!("{v:.2} dB")),
            f.gain_over_better_start_db
        ));
        lines.push(format!(
            "  predictions          {:.2} dB before the returned phases were simulated ({:+.2} dB off); the final \
             model (built there) predicted {} full simulations, largest error {}, gain left {}",
            f.predicted_sector_mean_oaspl_db,
            f.predicted_sector_mean_oaspl_db - f.full_sector_mean_oaspl_db,
            f.final_model_checks,
            f.final_model_max_error_db.map_or("-".into(), |e| format!("{e:.2} dB")),
            f.final_model_gain_left_db.map_or("-".into(), |g| format!("{g:.2} dB"))
        ));
        if let (Some(v), Some(round), Some(d)) =
            (f.cross_prediction_db, f.cross_prediction_round, f.cross_prediction_distance_deg)
        {
            lines.push(format!(
                "  leave-one-out        {v:.2} dB ({:+.2} dB off) from the loads of round {round}, {d:.1}° away",
                v - f.full_sector_mean_oaspl_db
            ));
        }
        lines.push(format!("  final model          {}: {}", f.final_model, f.final_model_reason));
        for q in &f.rounds {
            lines.push(format!(
                "  round {:<2} {:<17} predicted {:.2} dB{}, full {:.2} dB{}, trust radius {}, {} revolutions{}",
                q.round,
                q.proposed_by,
                q.predicted_db,
                q.discrepancy_db.map_or(String::new(), |d| format!(" (discrepancy {d:+.2} dB)")),
                q.full_db,
                if q.accepted { " (best)" } else { "" },
                q.trust_radius_deg.map_or("-".into(), |d| format!("{d:.1}°")),
                q.revolutions,
                q.wall_s.map_or(String::new(), |w| format!(", {w:.0} s"))
            ));
        }
    }
    for l in lines {
        writeln!(out, "{l}").context("writing")?;
    }
    failure.map_or(Ok(()), Err)
}

/// Colour of the unsynchronised reference cross of the trade-off chart.
const CROSS: &str = "#1b7a5a";

/// The trade-off's front: the non-dominated points joined in order, every other evaluation as
/// faint dots, the unsynchronised reference point as a cross.
fn pareto_chart(
    report: &pipeline::OptimiseReport,
    points: &[pipeline::ParetoPoint],
    summary: &pipeline::ParetoReport,
) -> String {
    // a non-finite point after each breaks the line: every evaluation an isolated dot
    let evaluated: Vec<(f64, f64)> = report
        .history
        .iter()
        .filter_map(|h| Some((h.value_db?, h.pareto_db?)))
        .flat_map(|p| [p, (f64::NAN, f64::NAN)])
        .collect();
    let front: Vec<(f64, f64)> = points.iter().map(|p| (p.objectives_db[0], p.objectives_db[1])).collect();
    let [a, b] = summary.reference_db;
    let series = vec![
        svg::Series { color: Some("#bbbbbb".into()), ..svg::Series::new("evaluations", evaluated) },
        svg::Series::new("non-dominated", front),
        svg::Series {
            dashed: true,
            color: Some(CROSS.into()),
            ..svg::Series::new("unsynchronised", vec![(a - 0.5, b), (a + 0.5, b)])
        },
        svg::Series {
            dashed: true,
            color: Some(CROSS.into()),
            ..svg::Series::new("", vec![(a, b - 0.5), (a, b + 0.5)])
        },
    ];
    svg::line_chart(
        &format!("{}: {} against {} ({})", report.case, report.sector, summary.sector, report.objective),
        &svg::Axis::linear(format!("{} sector [dB]", report.sector)),
        &svg::Axis::linear(format!("{} sector [dB]", summary.sector)),
        &series,
    )
}

/// The difference map on the ground grid, the sector outlined (as `rotorphase simulate` draws its
/// footprint difference).
fn difference_map(case: &str, solved: &SolvedGrid, sector: &Sector, name: &str, full: &FullConfirmation) -> String {
    let points = solved.grid.points_m.iter().map(|p| (p.x, p.y));
    let map = Heatmap::on_grid(points, full.difference_map_db.clone(), "ΔOASPL [dB]", true);
    let overlay = Overlay { sectors: vec![SectorOutline::of(sector, name)], ..Overlay::default() };
    svg::contour_map(&format!("{case}: full simulation − fast model at the best phases"), &map, &overlay)
}
