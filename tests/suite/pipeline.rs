//! The pipeline the CLI and the service share: an optimisation resumed by replaying its recorded
//! trials equals the uninterrupted run (bit for bit: same seed, same proposals), and a record the
//! optimiser does not reproduce is evaluated afresh with a warning.

use rotorphase::case::shipped;
use rotorphase::optim::{Method, Termination};
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions};
use rotorphase::pipeline::{self, GridSpec, Hooks, OptimiseReport, OptimiseSettings, SolvedGrid, Trial};
use std::sync::atomic::{AtomicBool, Ordering};

fn quad() -> (Configuration, SolvedGrid) {
    let case = shipped::case("quad_forward").unwrap().unwrap();
    let (config, _) = pipeline::solve(&case).unwrap();
    let options = FieldOptions::for_harmonics(20, config.blades());
    let grid = GridSpec::Ground { spacing_m: 20.0 };
    let solved = SolvedGrid::build(&config, grid, options, &FieldCache::default(), &|_, _| {}).unwrap();
    (config, solved)
}

/// Runs with `replay`, cancelling once `stop_after` trials are recorded; the report and the new
/// trials it reported.
fn run(
    config: &Configuration,
    solved: &SolvedGrid,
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
    let mut hooks = Hooks { replay, cancel: Some(&cancel), on_trials: &mut on_trials, on_progress: &mut on_progress };
    let report = pipeline::optimise("quad_forward", config, solved, "front", settings, &mut hooks).unwrap();
    (report, recorded)
}

#[test]
fn replayed_trials_resume_a_run_exactly() {
    let (config, solved) = quad();
    for method in [Method::Gp, Method::De] {
        let settings = OptimiseSettings {
            method,
            budget: Some(if method == Method::Gp { 24 } else { 300 }),
            seed: 2,
            batch: 2,
            phase_error_deg: None,
            samples: 1,
            confirm: false,
        };
        let budget = settings.budget.unwrap();
        let (whole, all) = run(&config, &solved, &settings, &[], None);
        assert_eq!((whole.evaluations, all.len()), (budget, budget));

        let (part, first) = run(&config, &solved, &settings, &[], Some(budget / 2));
        assert_eq!(part.termination, Termination::Cancelled);
        assert!(first.len() >= budget / 2 && first.len() < budget, "{method:?}: {}", first.len());
        let (resumed, fresh) = run(&config, &solved, &settings, &first, None);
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
        let (diverged, again) = run(&config, &solved, &settings, &tampered, None);
        assert_eq!(diverged.evaluations, budget);
        assert_eq!(again.first().map(|t| t.evaluation), Some(4));
        assert!(diverged.warnings.iter().any(|w| w.contains("recorded trial 4")), "{:?}", diverged.warnings);
    }
}
