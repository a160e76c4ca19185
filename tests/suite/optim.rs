//! The optimiser (`rotorphase::optim`) through its public surface: analytic periodic functions,
//! stop rules, reproducibility across seeds and thread counts, bad requests, and the trimmed quad of
//! cases/quad_forward.toml on a 10 m ground grid against its exhaustive optimum.

use rotorphase::acoustics::{ObserverGrid, Sector};
use rotorphase::aero::Bemt;
use rotorphase::case::shipped;
use rotorphase::optim::local::nelder_mead;
use rotorphase::optim::objective::FnObjective;
use rotorphase::optim::{
    Driver, Exhaustive, Method, Objective, OptimError, Optimizer, Outcome, Space, StopRules, Termination,
};
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, SectorObjective};
use std::f64::consts::{LN_10, PI, TAU};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

/// 3 − cos(x₁ − a) − cos(x₂ − b) − cos(x₁ − x₂ − a + b) on [−π, π)²: smooth, 2π-periodic, one
/// minimum 0 at (a, b) = (2.0, −2.5), which sits near the seam of x₁ and x₂.
fn coupled(x: &[f64]) -> f64 {
    let (a, b) = (2.0, -2.5);
    3.0 - (x[0] - a).cos() - (x[1] - b).cos() - (x[0] - x[1] - a + b).cos()
}

fn drive(space: &Space, f: &dyn Objective, method: Method, seed: u64, batch: usize, rules: StopRules) -> Outcome {
    let mut o = method.optimizer(space, seed, batch, None).unwrap();
    Driver::new(space.clone(), rules).run(f, o.as_mut(), &mut |_| {}).unwrap()
}

/// The GP reaches the minimum of a smooth periodic function to 1e-3 (of a range of 6) within 30
/// evaluations for every one of 3 seeds, one point or batches of 3 per iteration (kriging believer).
#[test]
fn gp_finds_the_minimum_of_a_smooth_periodic_function() {
    let space = Space::uniform(2, TAU).unwrap();
    let f = FnObjective { dim: 2, f: coupled };
    for seed in 0..3 {
        for batch in [1, 3] {
            let out = drive(&space, &f, Method::Gp, seed, batch, StopRules::budget(30));
            assert!(out.best_value.unwrap() < 1e-3, "seed {seed} batch {batch}: {:?}", out.best_value);
            if batch == 3 {
                // 12-point design, then 6 rounds of 3
                assert_eq!(out.iterations, 7);
            }
        }
    }
}

/// Every stop rule gives its termination reason, and the history accounts for every evaluation.
#[test]
fn termination_reasons() {
    let space = Space::uniform(2, TAU).unwrap();
    let f = FnObjective { dim: 2, f: coupled };
    let out = drive(&space, &f, Method::Random, 1, 7, StopRules::budget(20));
    assert_eq!((out.termination, out.history.len(), out.iterations), (Termination::Budget, 20, 3));

    let rules = StopRules { budget: 10_000, target: Some(0.5), patience: None };
    let out = drive(&space, &f, Method::De, 1, 1, rules);
    assert_eq!(out.termination, Termination::TargetReached);
    assert!(out.best_value.unwrap() <= 0.5 && out.history.len() < 10_000);

    let flat = FnObjective { dim: 2, f: |_: &[f64]| 1.0 };
    let rules = StopRules { budget: 10_000, target: None, patience: Some(5) };
    let out = drive(&space, &flat, Method::Random, 1, 4, rules);
    assert_eq!((out.termination, out.iterations), (Termination::NoImprovement, 6));

    // a 6 × 6 grid: 36 points, then nothing left to propose; its best point is the brute-force one
    let mut grid = Exhaustive::new(&space, 6).unwrap();
    let out = Driver::new(space.clone(), StopRules::budget(100)).run(&f, &mut grid, &mut |_| {}).unwrap();
    assert_eq!((out.termination, out.history.len()), (Termination::Exhausted, 36));
    let brute = (0..36)
        .map(|i| coupled(&[-PI + (i / 6) as f64 * TAU / 6.0, -PI + (i % 6) as f64 * TAU / 6.0]))
        .fold(f64::INFINITY, f64::min);
    assert_eq!(out.best_value, Some(brute));

    // cancelled from the progress callback after the first iteration
    let cancel = AtomicBool::new(false);
    let mut driver = Driver::new(space.clone(), StopRules::budget(100));
    driver.cancel = Some(&cancel);
    let mut o = Method::Random.optimizer(&space, 1, 5, None).unwrap();
    let out = driver.run(&f, o.as_mut(), &mut |_| cancel.store(true, Ordering::Relaxed)).unwrap();
    assert_eq!((out.termination, out.history.len()), (Termination::Cancelled, 5));
}

/// Failed points are recorded and skipped; bad requests are typed errors.
#[test]
fn failures_are_data_and_bad_requests_are_errors() {
    let space = Space::uniform(2, TAU).unwrap();
    let holes = FnObjective { dim: 2, f: |x: &[f64]| if x[0] > 0.0 { f64::NAN } else { coupled(x) } };
    let out = drive(&space, &holes, Method::Gp, 2, 1, StopRules::budget(20));
    let failed = out.history.iter().filter(|r| r.value.is_err()).count();
    assert!(failed > 0 && failed < 20, "{failed} failures");
    assert!(out.history.iter().filter_map(|r| r.value.as_ref().ok()).all(|v| *v >= out.best_value.unwrap()));

    let f = FnObjective { dim: 2, f: coupled };
    let mut o = Method::Random.optimizer(&space, 1, 1, None).unwrap();
    let run = |rules: StopRules, o: &mut dyn Optimizer| Driver::new(space.clone(), rules).run(&f, o, &mut |_| {});
    assert_eq!(run(StopRules::budget(0), o.as_mut()).unwrap_err(), OptimError::ZeroBudget);
    let nan_target = StopRules { budget: 5, target: Some(f64::NAN), patience: None };
    assert!(matches!(run(nan_target, o.as_mut()), Err(OptimError::NotFinite { .. })));
    let wrong = FnObjective { dim: 3, f: coupled };
    assert!(matches!(
        Driver::new(space.clone(), StopRules::budget(5)).run(&wrong, o.as_mut(), &mut |_| {}),
        Err(OptimError::Invalid(_))
    ));
    assert_eq!(Space::uniform(0, TAU), Err(OptimError::NoVariables));
    assert!(Method::Gp.optimizer(&space, 1, 0, None).is_err());
    assert!(Method::Gp.optimizer(&space, 1, 1, Some(f64::NAN)).is_err());
}

const OPTIONS: FieldOptions = FieldOptions { bpf_harmonics: 10, samples_per_revolution: 160 };
const WARP_DB: f64 = 10.0 / LN_10;

struct Quad {
    grid: ObserverGrid,
    evaluator: PhaseEvaluator,
}

/// `name`'s trimmed fields on the 10 m ground grid at the test resolution.
fn solved(name: &str) -> Quad {
    let case = shipped::case(name).unwrap().unwrap();
    let (config, _) = Configuration::from_case(&case, &Bemt { options: case.model }).unwrap();
    let grid = ObserverGrid::ground(450.0, 300.0, 150.0, 10.0).unwrap();
    let fields = config.fields(&grid, OPTIONS, &FieldCache::default(), &|_, _| {}).unwrap();
    let evaluator = PhaseEvaluator::new(&fields).unwrap();
    Quad { grid, evaluator }
}

fn quad() -> &'static Quad {
    static QUAD: OnceLock<Quad> = OnceLock::new();
    QUAD.get_or_init(|| solved("quad_forward"))
}

fn hexa() -> &'static Quad {
    static HEXA: OnceLock<Quad> = OnceLock::new();
    HEXA.get_or_init(|| solved("hexa_forward"))
}

/// Same seed, same history — bit for bit — with the objective's batches and the infill starts on 1
/// or 2 threads; another seed, another history. Batches of 2, and for the GP also single points
/// (its component path).
#[test]
fn histories_are_reproducible_whatever_the_thread_count() {
    let q = quad();
    let sector = q.evaluator.restrict(&Sector::FRONT.select(&q.grid));
    let obj = SectorObjective { evaluator: &sector };
    let space = obj.space().unwrap();
    for (method, batch) in [(Method::Gp, 1), (Method::Gp, 2), (Method::Rbf, 2), (Method::De, 2), (Method::Lbfgs, 1)] {
        let on = |threads: usize, seed: u64| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut o = method.optimizer(&space, seed, batch, Some(WARP_DB)).unwrap();
                Driver::new(space.clone(), StopRules::budget(40)).run(&obj, o.as_mut(), &mut |_| {}).unwrap()
            })
        };
        let a = on(1, 5);
        assert_eq!(a, on(2, 5), "{method:?}");
        assert_ne!(a.history, on(2, 6).history, "{method:?}");
    }
}

/// Issue 5 acceptance on the quad's front sector (10 m grid, 10 BPF harmonics): the GP comes
/// within 0.5 dB of the exhaustive optimum (3° grid polished by Nelder–Mead) within 15·(N−1) = 45
/// evaluations in at least 80 % of 10 seeds (measured 8). docs/validation.md's table has all sectors and
/// 20 seeds on the 5 m grid.
#[test]
fn gp_on_the_quad_front_sector_comes_within_half_a_decibel_of_the_exhaustive_optimum() {
    let q = quad();
    let sector = q.evaluator.restrict(&Sector::FRONT.select(&q.grid));
    let obj = SectorObjective { evaluator: &sector };
    let space = obj.space().unwrap();
    let mut grid = Exhaustive::new(&space, 60).unwrap();
    let exhaustive = Driver::new(space.clone(), StopRules::budget(300_000)).run(&obj, &mut grid, &mut |_| {}).unwrap();
    assert_eq!(exhaustive.termination, Termination::Exhausted);
    let mut f = |x: &[f64]| obj.evaluate(x).unwrap();
    let start = exhaustive.best_point.unwrap();
    let polished = nelder_mead(&mut f, &start, &[0.02; 3], 2000, 1e-9);
    let reference = polished.value.min(exhaustive.best_value.unwrap());
    assert!(sector.baseline_mean_level_db() - reference > 10.0, "a deep optimum (thesis ≈ 10 dB)");
    let gaps: Vec<f64> = (0..10)
        .map(|seed| {
            let mut o = Method::Gp.optimizer(&space, seed, 1, Some(WARP_DB)).unwrap();
            let out = Driver::new(space.clone(), StopRules::budget(45)).run(&obj, o.as_mut(), &mut |_| {}).unwrap();
            out.best_value.unwrap() - reference
        })
        .collect();
    assert!(gaps.iter().all(|g| *g > -1e-3), "nothing beats the reference: {gaps:?}");
    assert!(gaps.iter().filter(|g| **g <= 0.5).count() >= 8, "gaps {gaps:?} dB");
}

/// Multi-start L-BFGS on the analytic gradient reaches the quad front sector's exhaustive optimum
/// (3° grid polished by Nelder–Mead, 216 000 + 2000 evaluations) within 0.01 dB in 2000
/// evaluations for each of three seeds, and on the hexa (5 free phases, no grid possible) it
/// ends at or below a 50 000-evaluation compass multi-start with 5000.
#[test]
fn lbfgs_reaches_the_reference_optima() {
    let q = quad();
    let sector = q.evaluator.restrict(&Sector::FRONT.select(&q.grid));
    let obj = SectorObjective { evaluator: &sector };
    let space = obj.space().unwrap();
    let mut grid = Exhaustive::new(&space, 60).unwrap();
    let exhaustive = Driver::new(space.clone(), StopRules::budget(300_000)).run(&obj, &mut grid, &mut |_| {}).unwrap();
    let mut f = |x: &[f64]| obj.evaluate(x).unwrap();
    let polished = nelder_mead(&mut f, &exhaustive.best_point.unwrap(), &[0.02; 3], 2000, 1e-9);
    let reference = polished.value.min(exhaustive.best_value.unwrap());
    for seed in 0..3 {
        let out = drive(&space, &obj, Method::Lbfgs, seed, 1, StopRules::budget(2000));
        let gap = out.best_value.unwrap() - reference;
        eprintln!("quad front, lbfgs seed {seed}: {gap:+.4} dB from the reference {reference:.3} dB");
        assert!(gap < 0.01, "seed {seed}: {gap} dB");
    }
    let h = hexa();
    let sector = h.evaluator.restrict(&Sector::FRONT.select(&h.grid));
    let obj = SectorObjective { evaluator: &sector };
    let space = obj.space().unwrap();
    let lbfgs = drive(&space, &obj, Method::Lbfgs, 0, 1, StopRules::budget(5000)).best_value.unwrap();
    let compass = drive(&space, &obj, Method::Multistart, 0, 1, StopRules::budget(50_000)).best_value.unwrap();
    eprintln!("hexa front: lbfgs 5000 {lbfgs:.3} dB, compass 50 000 {compass:.3} dB");
    assert!(lbfgs <= compass + 1e-6, "lbfgs {lbfgs} against compass {compass} dB");
}

/// The sector objective's components are its observers' flat mean squares, and the value that
/// comes with them is the value alone, bit for bit (the composite GP and the others see one
/// objective).
#[test]
fn sector_components_are_the_mean_squares_behind_the_value() {
    let q = quad();
    let sector = q.evaluator.restrict(&Sector::PORT.select(&q.grid));
    let obj = SectorObjective { evaluator: &sector };
    assert!(obj.has_components());
    let points = vec![vec![0.3, -1.1, 0.7], vec![-0.2, 0.9, 1.4]];
    for (x, r) in points.iter().zip(obj.evaluate_batch_components(&points)) {
        let (value, components) = r.unwrap();
        assert_eq!(value, obj.evaluate(x).unwrap());
        let ms = sector.mean_square(&SectorObjective::phases(x), rotorphase::phasing::Weighting::Flat).unwrap();
        assert_eq!(components, ms);
    }
}
