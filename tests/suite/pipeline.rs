//! The pipeline the CLI and the service share: an optimisation resumed by replaying its recorded
//! trials equals the uninterrupted run (bit for bit: same seed, same proposals), and a record the
//! optimiser does not reproduce is evaluated afresh with a warning.

use rotorphase::aero::vortex::VortexOptions;
use rotorphase::case::shipped;
use rotorphase::case::vehicle::Case;
use rotorphase::optim::{Method, Termination};
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions};
use rotorphase::pipeline::request::{
    ConfirmOptions, ConfirmRequest, Layout, Limits, OptimiseRequest, SolutionOptions, ValidOptimise,
};
use rotorphase::pipeline::{
    self, ConfirmModel, ConfirmProgress, ConfirmSettings, FastRotorModel, GridSpec, Hooks, OptimiseReport,
    OptimiseSettings, RefineSettings, RoundCheckpoint, SolvedGrid, Subject, Trial,
};
use rotorphase::simulate;
use rotorphase::trim::TrimResult;
use std::sync::atomic::{AtomicBool, Ordering};

struct Quad {
    case: Case,
    trim: TrimResult,
    config: Configuration,
    solved: SolvedGrid,
    /// The options of the isolated free-wake rotors behind `config` (`None`: blade elements).
    fast_vortex: Option<VortexOptions>,
}

impl Quad {
    fn subject(&self) -> Subject<'_> {
        Subject {
            name: "quad_forward",
            case: &self.case,
            trim: &self.trim,
            config: &self.config,
            fast_vortex: self.fast_vortex,
        }
    }
}

/// The quad on the ground plane at `spacing_m`.
fn quad(spacing_m: f64) -> Quad {
    quad_on(FastRotorModel::Bemt, VortexOptions::default(), spacing_m)
}

/// The quad's fast model on `model` (`vortex`: isolated rotors simulated with `options`), on the
/// ground plane at `spacing_m`.
fn quad_on(model: FastRotorModel, options: VortexOptions, spacing_m: f64) -> Quad {
    let case = shipped::case("quad_forward").unwrap().unwrap();
    let (bemt, trim) = pipeline::solve(&case).unwrap();
    let config = model.configuration(&case, &bemt, &trim, options).unwrap();
    let field_options = FieldOptions::for_harmonics(20, config.blades());
    let grid = GridSpec::Ground { spacing_m };
    let solved = SolvedGrid::build(&config, grid, field_options, &FieldCache::default(), &|_, _| {}).unwrap();
    Quad { case, trim, config, solved, fast_vortex: model.vortex_options(options) }
}

/// The front sector of the quad's grid with `settings`, as validation would give them.
fn front(quad: &Quad, settings: &OptimiseSettings) -> ValidOptimise {
    on_sector(quad, "front", settings)
}

/// The sector `name` of the quad's grid with `settings`.
fn on_sector(quad: &Quad, name: &str, settings: &OptimiseSettings) -> ValidOptimise {
    let sector = pipeline::parse_sector(name).unwrap();
    ValidOptimise { grid: quad.solved.spec, sector_name: name.into(), sector, settings: settings.clone() }
}

/// Runs with `replay`, cancelling once `stop_after` trials are recorded; the report and the new
/// trials it reported.
fn run(
    quad: &Quad,
    settings: &OptimiseSettings,
    replay: &[Trial],
    stop_after: Option<usize>,
) -> (OptimiseReport, Vec<Trial>) {
    run_on(quad, "front", settings, replay, stop_after)
}

/// [`run`] on the sector `sector`.
fn run_on(
    quad: &Quad,
    sector: &str,
    settings: &OptimiseSettings,
    replay: &[Trial],
    stop_after: Option<usize>,
) -> (OptimiseReport, Vec<Trial>) {
    let cancel = AtomicBool::new(false);
    let mut recorded = Vec::new();
    let mut on_trials = |t: &[Trial]| {
        recorded.extend_from_slice(t);
        if stop_after.is_some_and(|n| replay.len() + recorded.len() >= n) {
            cancel.store(true, Ordering::Relaxed);
        }
        Ok(())
    };
    let mut on_progress = |_: &rotorphase::optim::Event| {};
    let mut hooks = Hooks {
        replay,
        cancel: Some(&cancel),
        on_trials: &mut on_trials,
        on_progress: &mut on_progress,
        on_confirm: &mut |_| {},
        replay_rounds: &[],
        on_round: &mut |_| Ok(()),
        clock: None,
    };
    let report = pipeline::optimise(
        &quad.subject(),
        std::slice::from_ref(&quad.solved),
        &on_sector(quad, sector, settings),
        &mut hooks,
    )
    .unwrap();
    (report, recorded)
}

/// A run cancelled halfway and resumed from its recorded trials equals the whole run bit for bit
/// — gp (batches of 2), de, gp_harmonics and lbfgs —, and a record the optimiser does not propose
/// again is evaluated afresh from there with a warning.
#[test]
fn replayed_trials_resume_a_run_exactly() {
    let quad = quad(20.0);
    for method in [Method::Gp, Method::De, Method::GpHarmonics, Method::Lbfgs] {
        let settings = OptimiseSettings {
            method,
            budget: Some(if method.is_surrogate() { 24 } else { 300 }),
            seed: 2,
            batch: if matches!(method, Method::Gp | Method::De) { 2 } else { 1 },
            phase_error_deg: None,
            samples: 1,
            confirm: None,
            refine: None,
            objective: Default::default(),
            robust: None,
            constraints: Vec::new(),
            pareto: None,
        };
        let budget = settings.budget.unwrap();
        let (whole, all) = run(&quad, &settings, &[], None);
        assert_eq!((whole.evaluations, all.len()), (budget, budget));

        let (part, first) = run(&quad, &settings, &[], Some(budget / 2));
        assert_eq!(part.termination, Termination::Cancelled);
        assert!(first.len() >= budget / 2 && first.len() < budget, "{method:?}: {}", first.len());
        let (resumed, fresh) = run(&quad, &settings, &first, None);
        assert_eq!(fresh.len(), budget - first.len(), "{method:?}: replayed trials are not evaluated again");
        assert_eq!(fresh.first().map(|t| t.evaluation), Some(first.len() + 1));
        assert_eq!(resumed.sector_mean_oaspl_db.to_bits(), whole.sector_mean_oaspl_db.to_bits(), "{method:?}");
        assert_eq!(resumed.best_phases_deg, whole.best_phases_deg);
        let values = |r: &OptimiseReport| r.history.iter().map(|h| h.value_db.map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(values(&resumed), values(&whole), "{method:?}: the same history");
        assert!(resumed.warnings.is_empty(), "{:?}", resumed.warnings);

        // a record the optimiser does not propose again: evaluated afresh from there, with a warning
        let mut tampered = first.clone();
        tampered[3].point[0] += 0.1;
        let (diverged, again) = run(&quad, &settings, &tampered, None);
        assert_eq!(diverged.evaluations, budget);
        assert_eq!(again.first().map(|t| t.evaluation), Some(4));
        assert!(diverged.warnings.iter().any(|w| w.contains("recorded trial 4")), "{:?}", diverged.warnings);
    }
}

/// Coarse options of the full confirm for tests: 6 sections, 30° steps (12 per revolution, a
/// multiple of the 2 blades), 3 revolutions.
/// The robust search (issue 19): its reported expectation is the mean of the nominal sector mean
/// over its error draws at the returned phases (recomputed here, 1e-9 dB), the closing polish
/// never worsens the search's value, the reported sector mean is the nominal level there, and an
/// interrupted robust run resumes to the same result bit for bit. The acceptance: at σ = 5° the
/// robust optimum's expected level by the robustness block's independent Monte Carlo (2000
/// samples, the same draws at both points) is below the nominal optimum's (on this 20 m grid the
/// nominal optimum is a sharp notch; the printed figures are those of docs/validation.md).
#[test]
fn robust_search_minimises_the_expected_level() {
    use rotorphase::phasing::{RobustObjective, Scratch, SectorMetric};
    use rotorphase::pipeline::RobustSettings;
    let quad = quad(20.0);
    let nominal = OptimiseSettings {
        method: Method::Gp,
        budget: Some(45),
        seed: 0,
        batch: 1,
        phase_error_deg: Some(5.0),
        samples: 2000,
        confirm: None,
        refine: None,
        objective: Default::default(),
        robust: None,
        constraints: Vec::new(),
        pareto: None,
    };
    let robust = OptimiseSettings { robust: Some(RobustSettings { sigma_deg: 5.0, samples: 64 }), ..nominal.clone() };
    let (n, _) = run(&quad, &nominal, &[], None);
    let (r, all) = run(&quad, &robust, &[], None);
    let block = r.robust.unwrap();
    assert!(block.expected_db <= block.searched_db, "{block:?}");
    assert!(block.polish_evaluations > 0 && block.polish_evaluations <= 200, "{block:?}");

    let sector = pipeline::parse_sector("front").unwrap();
    let in_sector = quad.solved.evaluator.restrict(&quad.solved.sector_indices("front", &sector).unwrap());
    let phases: Vec<f64> = r.best_phases_deg.iter().map(|p| p.to_radians()).collect();
    let nominal_there = in_sector.mean_level_db(&phases, &mut Scratch::default()).unwrap();
    assert!((r.sector_mean_oaspl_db - nominal_there).abs() < 1e-9);
    let draws =
        RobustObjective::new(&in_sector, SectorMetric::Mean, 5f64.to_radians(), 64, RobustSettings::seed(0)).draws;
    let by_hand = draws
        .iter()
        .map(|e| {
            let p: Vec<f64> = phases.iter().zip(e).map(|(p, e)| p + e).collect();
            in_sector.mean_level_db(&p, &mut Scratch::default()).unwrap()
        })
        .sum::<f64>()
        / 64.0;
    assert!((block.expected_db - by_hand).abs() < 1e-9, "{} vs {by_hand}", block.expected_db);

    let (first, head) = run(&quad, &robust, &[], Some(20));
    assert_eq!(first.termination, Termination::Cancelled);
    let (resumed, _) = run(&quad, &robust, &head, None);
    assert_eq!(resumed.best_phases_deg, r.best_phases_deg);
    assert_eq!(resumed.robust.unwrap().expected_db, block.expected_db);
    assert_eq!(all.len(), 45);

    let (mc_robust, mc_nominal) = (r.robustness.unwrap().optimum_mean_db, n.robustness.unwrap().optimum_mean_db);
    assert!(mc_robust < mc_nominal, "robust {mc_robust} dB, nominal {mc_nominal} dB");
    eprintln!(
        "robust search sigma 5 deg: expected {:.4} dB over its 64 draws (searched {:.4}, {} polish evaluations), \
         nominal level {:.4} dB; Monte Carlo 2000: robust optimum {mc_robust:.4} dB, nominal optimum {mc_nominal:.4} dB \
         (nominal level {:.4} dB)",
        block.expected_db, block.searched_db, block.polish_evaluations, r.sector_mean_oaspl_db, n.sector_mean_oaspl_db
    );
}

/// Objectives beyond the flat mean (issue 19), quad front sector, gp at 45 evaluations: each
/// search's optimum beats the `mean` search's optimum on its own objective; `objective_db` is the
/// objective recomputed here at the returned phases from the per-observer levels (the dB(A) and
/// BPF-band means, and the soft maximum T·ln Σ exp(L_i/T), T = 0.5 dB; 1e-9 dB); the baselines of
/// `mean` agree with the sector's unsynchronised mean (1e-4 dB: the packed harmonics are f32).
#[test]
fn objectives_beyond_the_flat_mean() {
    use rotorphase::phasing::{SOFT_MAX_TEMPERATURE_DB, SectorMetric};
    let quad = quad(20.0);
    let sector = pipeline::parse_sector("front").unwrap();
    let in_sector = quad.solved.evaluator.restrict(&quad.solved.sector_indices("front", &sector).unwrap());
    let settings = |objective| OptimiseSettings {
        method: Method::Gp,
        budget: Some(45),
        seed: 0,
        batch: 1,
        phase_error_deg: None,
        samples: 1,
        confirm: None,
        refine: None,
        objective,
        robust: None,
        constraints: Vec::new(),
        pareto: None,
    };
    let (mean, _) = run(&quad, &settings(SectorMetric::Mean), &[], None);
    assert_eq!(mean.objective_db, mean.sector_mean_oaspl_db);
    assert!((mean.baseline_objective_db - mean.baseline_sector_mean_oaspl_db).abs() < 1e-4);
    let value_at = |phases_deg: &[f64], metric: SectorMetric| {
        let phases: Vec<f64> = phases_deg.iter().map(|p| p.to_radians()).collect();
        let levels = in_sector.levels_db(&phases, metric.weighting()).unwrap();
        match metric {
            SectorMetric::Max => {
                let t = SOFT_MAX_TEMPERATURE_DB;
                t * levels.iter().map(|l| (l / t).exp()).sum::<f64>().ln()
            }
            _ => levels.iter().sum::<f64>() / levels.len() as f64,
        }
    };
    for metric in [SectorMetric::MeanA, SectorMetric::Bpf, SectorMetric::Max] {
        let (own, _) = run(&quad, &settings(metric), &[], None);
        assert_eq!(own.objective, metric);
        assert!((own.objective_db - value_at(&own.best_phases_deg, metric)).abs() < 1e-9, "{metric}");
        let theirs = value_at(&mean.best_phases_deg, metric);
        eprintln!(
            "{metric}: its optimum {:.3} dB, the mean optimum's {theirs:.3} dB, unsynchronised {:.3} dB; \
             sector mean OASPL there {:.3} dB (mean optimum {:.3} dB)",
            own.objective_db, own.baseline_objective_db, own.sector_mean_oaspl_db, mean.sector_mean_oaspl_db
        );
        assert!(own.objective_db < theirs, "{metric}: {} vs the mean optimum's {theirs}", own.objective_db);
    }
}

fn quick_confirm(model: ConfirmModel) -> ConfirmSettings {
    ConfirmSettings { model, revolutions: 3, step_deg: 30.0, sections: 6, ..ConfirmSettings::default() }
}

/// A 20-evaluation random search, then `confirm`.
fn search_then(confirm: ConfirmSettings) -> OptimiseSettings {
    OptimiseSettings {
        method: Method::Random,
        budget: Some(20),
        seed: 5,
        batch: 1,
        phase_error_deg: None,
        samples: 1,
        confirm: Some(confirm),
        refine: None,
        objective: Default::default(),
        robust: None,
        constraints: Vec::new(),
        pareto: None,
    }
}

fn confirmed(quad: &Quad, confirm: ConfirmSettings) -> OptimiseReport {
    run(quad, &search_then(confirm), &[], None).0
}

/// The full confirm is the full simulation of the case at the best phases, nothing else: it equals
/// an independent `simulate::simulation` + `run` + `full_configuration` + `compare` at the same
/// phases, options, grid and field options (1e-9 dB, the same computation in another order), its
/// difference map is full − fast per observer, and its isolated-rotor mean equals
/// `simulate::isolated_configuration` + `levels` (1e-9 dB).
#[test]
fn full_confirm_equals_an_independent_simulation() {
    let quad = quad(50.0);
    let settings = quick_confirm(ConfirmModel::Full);
    let report = confirmed(&quad, settings);
    let c = report.confirmation.as_ref().expect("a confirmation");
    let full = c.full.as_ref().expect("the full model's block");
    assert_eq!(c.model, ConfirmModel::Full);
    assert_eq!((full.sections, full.step_deg, full.max_revolutions), (6, 30.0, 3));
    assert!(full.termination == "periodic" || full.termination == "budget", "{}", full.termination);

    let phases: Vec<f64> = report.best_phases_deg.iter().map(|p| p.to_radians()).collect();
    let mut sim = simulate::simulation(&quad.case, &quad.trim, &phases, settings.vortex_options()).unwrap();
    let outcome = sim.run(&|_, _| {}).unwrap();
    let full_config = simulate::full_configuration(&quad.config, &outcome).unwrap();
    let sector = pipeline::parse_sector("front").unwrap();
    let cmp =
        simulate::compare(&quad.config, &full_config, &quad.solved.grid, Some(&sector), &phases, quad.solved.options)
            .unwrap();
    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-9, "{what}: {a} vs {b}");
    close(c.confirmed_sector_mean_oaspl_db, cmp.full_sector_mean_db, "confirmed sector mean");
    close(c.fast_sector_mean_oaspl_db, cmp.fast_sector_mean_db, "fast sector mean");
    close(c.fast_sector_mean_oaspl_db, report.sector_mean_oaspl_db, "fast value = the optimiser's");
    close(c.difference_db, cmp.full_sector_mean_db - cmp.fast_sector_mean_db, "difference");
    assert_eq!(full.difference_map_db.len(), quad.solved.grid.len());
    for (i, d) in full.difference_map_db.iter().enumerate() {
        close(*d, cmp.full_db[i] - cmp.fast_db[i], &format!("difference map at observer {i}"));
    }
    let in_sector: Vec<f64> = sector.select(&quad.solved.grid).iter().map(|&i| full.difference_map_db[i]).collect();
    assert_eq!(c.sector_observers, in_sector.len());
    close(full.sector_difference_mean_db, in_sector.iter().sum::<f64>() / in_sector.len() as f64, "sector mean Δ");
    assert!(full.sector_difference_min_db <= full.sector_difference_mean_db);
    assert!(full.sector_difference_max_db >= full.sector_difference_mean_db);
    // the interaction is not nothing: a model that ignored the simulated loads would pass the rest
    assert!(full.difference_map_db.iter().any(|d| d.abs() > 1e-3), "{:?}", full.difference_map_db);
    // the isolated free-wake rotors: each rotor alone through `VortexModel`, superposed
    let isolated =
        simulate::isolated_configuration(&quad.case, &quad.config, &quad.trim, settings.vortex_options()).unwrap();
    let indices = sector.select(&quad.solved.grid);
    let alone =
        simulate::levels(&isolated, &quad.solved.grid, &indices, &phases, quad.solved.options).unwrap().sector_mean_db;
    close(full.isolated_sector_mean_oaspl_db.expect("isolated rotors"), alone, "isolated sector mean");
    close(full.interaction_db.expect("interaction"), cmp.full_sector_mean_db - alone, "interaction");
    assert!((alone - cmp.fast_sector_mean_db).abs() > 1e-3, "isolated free-wake rotors equal the fast model");
}

/// The thesis' procedure: the fast model on isolated free-wake rotors. Its loads are those of
/// `simulate::isolated_configuration` (bit for bit) and not the blade elements'; the report says
/// `vortex`; a full confirm with the same options takes the fast model as the isolated rotors
/// (equal to 1e-9 dB, no second simulation) so the difference is the interaction alone, and
/// confirms the same full simulation as with blade elements (1e-9 dB: the full loads do not depend
/// on the fast model's), with that simulation's unsynchronised mean and reduction (1e-9 dB); with
/// other options the isolated rotors are simulated again.
#[test]
fn vortex_rotor_model_superposes_isolated_free_wakes() {
    let settings = quick_confirm(ConfirmModel::Full);
    let options = settings.vortex_options();
    let bemt = quad(50.0);
    let quad = quad_on(FastRotorModel::Vortex, options, 50.0);
    let isolated = simulate::isolated_configuration(&quad.case, &bemt.config, &quad.trim, options).unwrap();
    // Debug forms: a budget warning's change may be NaN, which `==` never equals
    assert_eq!(format!("{:?}", quad.config.loads), format!("{:?}", isolated.loads));
    assert_ne!(quad.config.loads, bemt.config.loads);

    let report = confirmed(&quad, settings);
    assert_eq!(report.rotor_model, FastRotorModel::Vortex);
    let c = report.confirmation.as_ref().expect("a confirmation");
    let full = c.full.as_ref().expect("the full model's block");
    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-9, "{what}: {a} vs {b}");
    close(full.isolated_sector_mean_oaspl_db.expect("isolated rotors"), c.fast_sector_mean_oaspl_db, "isolated");
    close(full.interaction_db.expect("interaction"), c.difference_db, "interaction = confirmed − fast");
    let phases: Vec<f64> = report.best_phases_deg.iter().map(|p| p.to_radians()).collect();
    let mut sim = simulate::simulation(&quad.case, &quad.trim, &phases, options).unwrap();
    let full_config = simulate::full_configuration(&bemt.config, &sim.run(&|_, _| {}).unwrap()).unwrap();
    let indices = pipeline::parse_sector("front").unwrap().select(&quad.solved.grid);
    let levels = simulate::levels(&full_config, &quad.solved.grid, &indices, &phases, quad.solved.options).unwrap();
    close(c.confirmed_sector_mean_oaspl_db, levels.sector_mean_db, "confirmed = the full simulation");
    close(full.baseline_sector_mean_oaspl_db, levels.sector_baseline_db, "the full model's unsynchronised mean");
    close(full.reduction_db, levels.sector_baseline_db - levels.sector_mean_db, "the full model's reduction");

    let other = ConfirmSettings { step_deg: 20.0, ..settings };
    let report = confirmed(&quad, other);
    let c = report.confirmation.as_ref().expect("a confirmation");
    let alone = c.full.as_ref().and_then(|f| f.isolated_sector_mean_oaspl_db).expect("isolated rotors");
    assert!((alone - c.fast_sector_mean_oaspl_db).abs() > 1e-3, "other options, same isolated rotors: {alone}");
}

/// A cancel raised during the full confirm stops it after the revolution in progress: the search's
/// result is kept, the confirmation says `stopped` after 1 revolution.
#[test]
fn cancel_stops_the_full_confirm_between_revolutions() {
    let quad = quad(50.0);
    let settings = search_then(ConfirmSettings { revolutions: 50, ..quick_confirm(ConfirmModel::Full) });
    let cancel = AtomicBool::new(false);
    let mut revolutions = Vec::new();
    let mut on_confirm = |p: &ConfirmProgress| {
        revolutions.push((p.revolution, p.revolutions));
        cancel.store(true, Ordering::Relaxed);
    };
    let mut hooks = Hooks {
        replay: &[],
        cancel: Some(&cancel),
        on_trials: &mut |_| Ok(()),
        on_progress: &mut |_| {},
        on_confirm: &mut on_confirm,
        replay_rounds: &[],
        on_round: &mut |_| Ok(()),
        clock: None,
    };
    let report =
        pipeline::optimise(&quad.subject(), std::slice::from_ref(&quad.solved), &front(&quad, &settings), &mut hooks)
            .unwrap();
    assert_eq!(revolutions, vec![(1, 50)]);
    assert_eq!((report.evaluations, report.termination), (20, Termination::Budget));
    let c = report.confirmation.as_ref().unwrap();
    assert!(report.confirmation_stopped());
    assert_eq!(c.full.as_ref().map(|f| (f.termination.as_str(), f.revolutions)), Some(("stopped", 1)));
    assert_eq!(c.full.as_ref().map(|f| f.isolated_sector_mean_oaspl_db), Some(None), "no isolated rotors after a stop");
    let uncancelled = confirmed(&quad, quick_confirm(ConfirmModel::Direct));
    assert_eq!(report.best_phases_deg, uncancelled.best_phases_deg, "the search's result is intact");
}

/// Confirm options outside the simulation's limits are refused as bad input by the request's
/// validation, before anything is solved or searched.
#[test]
fn bad_confirm_options_are_bad_input() {
    let case = shipped::case("quad_forward").unwrap().unwrap();
    let solution = SolutionOptions::default().validate().unwrap();
    let quick = quick_confirm(ConfirmModel::Full);
    for (bad, model) in [
        (ConfirmOptions { step_deg: Some(25.0), ..ConfirmOptions::default() }, ConfirmModel::Full),
        (ConfirmOptions { step_deg: Some(120.0), ..ConfirmOptions::default() }, ConfirmModel::Full),
        (ConfirmOptions { sections: Some(2), ..ConfirmOptions::default() }, ConfirmModel::Full),
        (ConfirmOptions { revolutions: Some(0), ..ConfirmOptions::default() }, ConfirmModel::Direct),
    ] {
        let confirm = ConfirmOptions {
            model: Some(model),
            revolutions: bad.revolutions.or(Some(quick.revolutions as u32)),
            step_deg: bad.step_deg.or(Some(quick.step_deg)),
            sections: bad.sections.or(Some(quick.sections as u32)),
            core_over_c75: None,
        };
        let request = OptimiseRequest {
            budget: Some(5),
            confirm: Some(ConfirmRequest::Options(confirm)),
            ..OptimiseRequest::default()
        };
        let e = request.validate(Layout::of_case(&case), &solution, &Limits::UNBOUNDED).unwrap_err();
        assert_eq!(e.field, "confirm", "{confirm:?}: {e}");
        assert!(pipeline::PipelineError::from(e).is_bad_input());
    }
}

/// A refinement after the quick full confirm, `rounds` full simulations at most.
fn refined(quad: &Quad, rounds: usize, tolerance_db: f64) -> OptimiseReport {
    refined_on(quad, "front", rounds, tolerance_db)
}

/// [`refined`] on another sector.
fn refined_on(quad: &Quad, sector: &str, rounds: usize, tolerance_db: f64) -> OptimiseReport {
    let settings = OptimiseSettings {
        refine: Some(RefineSettings { rounds, tolerance_db }),
        ..search_then(quick_confirm(ConfirmModel::Full))
    };
    run_on(quad, sector, &settings, &[], None).0
}

/// The loads-corrected model is the full model at the phases it was built from: built from an
/// independent simulation at the fast optimum, its sector mean there equals the full model's
/// (`simulate::levels` of the simulated loads) and the refinement's first round to 1e-6 dB (the
/// criterion), while at other phases it differs from the fast model (it carries the simulated
/// loads). With one round the refinement is that confirm alone: stop `rounds`, the fast optimum
/// returned, its confirmation equal to the plain confirm's.
#[test]
fn corrected_model_equals_the_full_model_at_its_phases() {
    let quad = quad(50.0);
    let report = refined(&quad, 1, 0.5);
    let r = report.refinement.as_ref().expect("a refinement");
    assert_eq!((r.rounds.len(), r.stop.as_str(), r.converged), (1, "rounds", false));
    assert_eq!(r.phases_deg, report.best_phases_deg);
    let plain = confirmed(&quad, quick_confirm(ConfirmModel::Full));
    let c = report.confirmation.as_ref().unwrap();
    assert_eq!(
        c.confirmed_sector_mean_oaspl_db.to_bits(),
        plain.confirmation.unwrap().confirmed_sector_mean_oaspl_db.to_bits()
    );

    let phases: Vec<f64> = report.best_phases_deg.iter().map(|p| p.to_radians()).collect();
    let options = quick_confirm(ConfirmModel::Full).vortex_options();
    let outcome = simulate::simulation(&quad.case, &quad.trim, &phases, options).unwrap().run(&|_, _| {}).unwrap();
    let corrected = pipeline::corrected_model(&quad.config, &quad.solved, &outcome).unwrap();
    let indices = pipeline::parse_sector("front").unwrap().select(&quad.solved.grid);
    let in_sector = corrected.evaluator.restrict(&indices);
    let mean =
        |e: &rotorphase::phasing::PhaseEvaluator, p: &[f64]| e.mean_level_db(p, &mut Default::default()).unwrap();
    let full_config = simulate::full_configuration(&quad.config, &outcome).unwrap();
    let full = simulate::levels(&full_config, &quad.solved.grid, &indices, &phases, quad.solved.options).unwrap();
    let at = mean(&in_sector, &phases);
    assert!((at - full.sector_mean_db).abs() <= 1e-6, "corrected {at} vs full {}", full.sector_mean_db);
    assert!(
        (at - r.full_sector_mean_oaspl_db).abs() <= 1e-6,
        "corrected {at} vs round 1 {}",
        r.full_sector_mean_oaspl_db
    );
    let elsewhere = [0.0, 0.4, -0.9, 1.2];
    let fast = quad.solved.evaluator.restrict(&indices);
    assert!(
        (mean(&in_sector, &elsewhere) - mean(&fast, &elsewhere)).abs() > 0.1,
        "the corrected model is the fast one"
    );
}

/// The discrepancy fields agree with the rounds: it is engaged by the loop's first prediction
/// (round 3 on) off by more than the tolerance and carried by no round before; a model proposal
/// after it is a `discrepancy_model` one exactly when it carries a discrepancy; the final model is
/// the discrepancy one exactly when engaged and its leave-one-out error is the smaller; every
/// finished round but the returned one is compared on.
fn discrepancy_as_documented(r: &rotorphase::pipeline::Refinement) {
    let missed = r.rounds.iter().skip(2).find(|q| (q.full_db - q.predicted_db).abs() > r.tolerance_db);
    assert_eq!(r.discrepancy_engaged_round, missed.map(|q| q.round));
    let engaged = r.discrepancy_engaged_round.unwrap_or(usize::MAX);
    for q in &r.rounds {
        if q.round <= engaged {
            assert_eq!(q.discrepancy_db, None, "round {}", q.round);
        }
        if q.proposed_by != "poll" {
            assert_eq!(q.proposed_by == "discrepancy_model", q.discrepancy_db.is_some(), "round {}", q.round);
        }
    }
    let finished = r.rounds.iter().filter(|q| q.termination != "stopped").count();
    assert_eq!(r.model_comparison_points, finished - 1);
    let (c, d) = (r.corrected_model_rms_error_db.unwrap(), r.discrepancy_model_rms_error_db.unwrap());
    assert!(c.is_finite() && d.is_finite() && c >= 0.0 && d >= 0.0, "{c} {d}");
    let expected = if r.discrepancy_engaged_round.is_some() && d < c { "discrepancy_model" } else { "corrected_model" };
    assert_eq!(r.final_model, expected, "{}", r.final_model_reason);
    assert!(r.final_model_reason.contains(&format!("{c:.2} dB")), "{}", r.final_model_reason);
}

/// The loop ends on each of its rules: with a generous budget on `local_optimum` (every relative
/// phase polled ±5° from the returned phases without a gain of 0.1 dB; front sector) and on
/// `agreement` (port sector, a tolerance every prediction meets), after one round on `rounds`
/// (the test above), and on `stopped`; the returned round the best accepted one. Round 2 is the thesis procedure at the same settings,
/// bit for bit: the same search on the isolated free-wake rotors and the full confirm at its
/// optimum (`--rotor-model vortex --confirm`); the returned design is never worse than either
/// start. A cancel during round 2 ends it `stopped` with round 1 intact and checkpointed, and the
/// run resumed from that checkpoint takes round 1 without simulating it and simulates the same
/// round 2 (an impulsive start either way: equal to the bit).
#[test]
fn refinement_terminates_on_its_rules() {
    let quad = quad(50.0);
    let report = refined(&quad, 12, 0.5);
    let r = report.refinement.as_ref().unwrap();
    assert!(r.converged && r.stop == "local_optimum", "{} after {}", r.stop, r.rounds.len());
    assert!(r.rounds.len() <= 12);
    let first = r.rounds[0].full_db;
    assert!(r.full_sector_mean_oaspl_db <= first, "{} worse than {first}", r.full_sector_mean_oaspl_db);
    let best = r.rounds.iter().filter(|q| q.accepted).map(|q| q.full_db).fold(f64::INFINITY, f64::min);
    assert_eq!(r.full_sector_mean_oaspl_db, best);
    assert_eq!(r.gain_over_fast_optimum_db, r.full_sector_mean_oaspl_db - first);
    let options = quick_confirm(ConfirmModel::Full).vortex_options();
    let thesis = confirmed(&quad_on(FastRotorModel::Vortex, options, 50.0), quick_confirm(ConfirmModel::Full));
    let second = &r.rounds[1];
    assert_eq!((second.proposed_by.as_str(), second.model_round), ("free_wake_optimum", None));
    assert_eq!(second.phases_deg, thesis.best_phases_deg);
    assert_eq!(second.predicted_db.to_bits(), thesis.sector_mean_oaspl_db.to_bits());
    let thesis_full = thesis.confirmation.as_ref().unwrap().confirmed_sector_mean_oaspl_db;
    assert_eq!(second.full_db.to_bits(), thesis_full.to_bits());
    assert_eq!(r.free_wake_optimum_full_db, Some(thesis_full));
    let better = first.min(thesis_full);
    assert!(
        r.full_sector_mean_oaspl_db <= better,
        "{} worse than the better start {better}",
        r.full_sector_mean_oaspl_db
    );
    assert_eq!(r.gain_over_better_start_db, r.full_sector_mean_oaspl_db - better);
    let returned = r.rounds.iter().position(|q| q.phases_deg == r.phases_deg).unwrap() + 1;
    let checks: Vec<_> = r.rounds.iter().filter(|q| q.model_round == Some(returned)).collect();
    assert_eq!(r.final_model_checks, checks.len());
    let largest = checks.iter().map(|q| (q.full_db - q.predicted_db).abs()).reduce(f64::max);
    assert_eq!(r.final_model_max_error_db, largest);
    assert!(r.final_model_gain_left_db.is_some_and(|g| g >= 0.0));
    // the leave-one-out prediction comes from the nearest other round's loads
    let cross = r.cross_prediction_round.expect("another finished round");
    assert_ne!(cross, returned);
    assert!(r.cross_prediction_db.is_some_and(f64::is_finite));
    assert!(r.cross_prediction_distance_deg.is_some_and(|d| d > 0.0 && d <= 90.0));
    let polls: Vec<_> = checks.iter().filter(|q| q.proposed_by == "poll").collect();
    assert!(polls.len() >= 6, "{} polls of the returned round", polls.len());
    assert!(polls.iter().all(|q| q.full_db > r.full_sector_mean_oaspl_db - 0.1));
    discrepancy_as_documented(r);

    // the other rule: a tolerance every prediction meets ends the loop on the first corrected-model
    // proposal that does not improve (on the port sector, where the model proposes before it polls)
    let port = refined_on(&quad, "port", 12, 10.0);
    let p = port.refinement.as_ref().unwrap();
    assert_eq!((p.stop.as_str(), p.converged), ("agreement", true), "after {} rounds", p.rounds.len());
    let last = p.rounds.last().unwrap();
    assert_eq!((last.proposed_by.as_str(), last.accepted), ("corrected_model", false));
    discrepancy_as_documented(p);
    assert_eq!((p.discrepancy_engaged_round, p.final_model.as_str()), (None, "corrected_model"));

    // a tolerance no prediction meets engages the discrepancy at the loop's first round, and from
    // then on every model proposal carries it where it predicts the other rounds better
    let strict = refined_on(&quad, "port", 5, 0.01);
    let q = strict.refinement.as_ref().unwrap();
    discrepancy_as_documented(q);
    assert_eq!(q.discrepancy_engaged_round, Some(3), "{:?}", q.rounds);
    assert_eq!(q.model_comparison_points, q.rounds.len() - 1);

    let settings = OptimiseSettings {
        refine: Some(RefineSettings { rounds: 3, tolerance_db: 0.5 }),
        ..search_then(quick_confirm(ConfirmModel::Full))
    };
    let refine = |replay: &[RoundCheckpoint], cancel_in: Option<usize>| {
        let cancel = AtomicBool::new(false);
        let mut checkpoints = Vec::new();
        let mut simulated = Vec::new();
        let mut on_confirm = |p: &ConfirmProgress| {
            simulated.push(p.round);
            if p.round == cancel_in {
                cancel.store(true, Ordering::Relaxed);
            }
        };
        let mut on_round = |c: &RoundCheckpoint| {
            checkpoints.push(c.clone());
            Ok(())
        };
        let mut hooks = Hooks {
            replay: &[],
            cancel: Some(&cancel),
            on_trials: &mut |_| Ok(()),
            on_progress: &mut |_| {},
            on_confirm: &mut on_confirm,
            replay_rounds: replay,
            on_round: &mut on_round,
            clock: None,
        };
        let report = pipeline::optimise(
            &quad.subject(),
            std::slice::from_ref(&quad.solved),
            &front(&quad, &settings),
            &mut hooks,
        )
        .unwrap();
        (report, checkpoints, simulated)
    };
    let (whole, _, _) = refine(&[], None);
    let (stopped, checkpoints, _) = refine(&[], Some(2));
    let s = stopped.refinement.as_ref().unwrap();
    assert_eq!((s.stop.as_str(), s.converged, s.rounds.len()), ("stopped", false, 2));
    assert!(stopped.confirmation_stopped());
    assert_eq!(s.rounds[0], whole.refinement.as_ref().unwrap().rounds[0], "round 1 intact");
    assert_eq!(checkpoints.len(), 1, "a stopped round keeps no checkpoint");
    // resumed from the checkpoint: round 1 is taken, not simulated; the rest is simulated afresh
    let (resumed, _, simulated) = refine(&checkpoints, None);
    let r = resumed.refinement.as_ref().unwrap();
    assert_eq!(r.replayed_rounds, 1);
    assert!(!simulated.contains(&Some(1)), "round 1 simulated again: {simulated:?}");
    assert_eq!(r.rounds[0], whole.refinement.as_ref().unwrap().rounds[0]);
    assert_eq!(
        resumed.confirmation.as_ref().map(|c| c.confirmed_sector_mean_oaspl_db.to_bits()),
        whole.confirmation.as_ref().map(|c| c.confirmed_sector_mean_oaspl_db.to_bits())
    );
    assert_eq!(r.rounds[1].phases_deg, whole.refinement.as_ref().unwrap().rounds[1].phases_deg, "the same proposal");
    assert_eq!(r.rounds[1].full_db.to_bits(), whole.refinement.as_ref().unwrap().rounds[1].full_db.to_bits());
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}
