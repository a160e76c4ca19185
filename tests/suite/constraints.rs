//! Constraints and trade-offs (issue 19) on cases/quad_forward.toml, through the one request path
//! (`OptimiseRequest::validate` → `pipeline::optimise`), against the exhaustive 2° grid of the
//! relative phases (90³ = 729 000 points, every observer of the grid evaluated at each).
//!
//! Grids: the ground plane at 20 m (23 × 16 observers) and the hemisphere at 15° for the sound
//! power, so that the exhaustive reference takes seconds; 20 BPF harmonics as the default
//! solution has.

use rayon::prelude::*;
use rotorphase::case::shipped;
use rotorphase::case::vehicle::Case;
use rotorphase::optim::pareto;
use rotorphase::phasing::{
    Configuration, FieldCache, FieldOptions, PhaseEvaluator, SectorObjective, Weighting, level_db,
};
use rotorphase::pipeline::request::{Layout, Limits, OptimiseRequest, SolutionOptions, ValidSolution};
use rotorphase::pipeline::{self, GridSpec, Hooks, OptimiseReport, SolvedGrid, Subject};
use rotorphase::trim::TrimResult;
use std::sync::OnceLock;

const GROUND: GridSpec = GridSpec::Ground { spacing_m: 20.0 };
const HEMISPHERE: GridSpec = GridSpec::Hemisphere { step_deg: 15.0 };
/// Points per period of the exhaustive grid: 2° of a two-bladed rotor's 180°.
const STEPS: usize = 90;
/// Seeds per criterion, and how many must meet it (issue 19: ≥ 16 of 20).
const SEEDS: u64 = 20;
const NEEDED: usize = 16;

struct Quad {
    case: Case,
    trim: TrimResult,
    config: Configuration,
    solution: ValidSolution,
    grids: Vec<SolvedGrid>,
    /// Sound power per flat mean square at each hemisphere observer, A_i/(ρc) [W/Pa²].
    power_weights: Vec<f64>,
    exhaustive: Vec<Point>,
}

/// What the exhaustive grid records at one phase vector.
#[derive(Debug, Clone, Copy)]
struct Point {
    front_db: f64,
    port_db: f64,
    /// The loudest observer of the ground grid outside the front sector [dB].
    outside_max_db: f64,
    /// Sound power level through the hemisphere [dB re 1 pW].
    power_db: f64,
}

fn phases_of(index: usize) -> Vec<f64> {
    let period = std::f64::consts::PI;
    let mut x = [0.0; 3];
    let mut i = index;
    for v in x.iter_mut().rev() {
        *v = -period / 2.0 + (i % STEPS) as f64 * period / STEPS as f64;
        i /= STEPS;
    }
    SectorObjective::phases(&x)
}

/// Sound power level of flat mean squares on the hemisphere [dB re 1 pW].
fn power_db(q: &Quad, ms: &[f64]) -> f64 {
    let p: f64 = q.power_weights.iter().zip(ms).map(|(w, v)| w * v).sum();
    10.0 * (p / 1e-12).log10()
}

fn sector(q: &Quad, name: &str) -> Vec<usize> {
    q.grids[0].sector_indices(name, &pipeline::parse_sector(name).unwrap()).unwrap()
}

fn mean_db(ms: &[f64], indices: &[usize]) -> f64 {
    indices.iter().map(|&i| level_db(ms[i])).sum::<f64>() / indices.len() as f64
}

fn max_db(ms: &[f64], indices: &[usize]) -> f64 {
    indices.iter().map(|&i| level_db(ms[i])).fold(f64::NEG_INFINITY, f64::max)
}

/// Every quantity of the tests at `phases`, by direct evaluation of every observer.
fn direct(q: &Quad, phases: &[f64], front: &[usize], port: &[usize], outside: &[usize]) -> Point {
    let ms = q.grids[0].evaluator.mean_square(phases, Weighting::Flat).unwrap();
    let hemi = q.grids[1].evaluator.mean_square(phases, Weighting::Flat).unwrap();
    Point {
        front_db: mean_db(&ms, front),
        port_db: mean_db(&ms, port),
        outside_max_db: max_db(&ms, outside),
        power_db: power_db(q, &hemi),
    }
}

fn outside_front(q: &Quad) -> Vec<usize> {
    let front = sector(q, "front");
    (0..q.grids[0].grid.len()).filter(|i| !front.contains(i)).collect()
}

fn quad() -> &'static Quad {
    static QUAD: OnceLock<Quad> = OnceLock::new();
    QUAD.get_or_init(|| {
        let case = shipped::case("quad_forward").unwrap().unwrap();
        let (config, trim) = pipeline::solve(&case).unwrap();
        let solution =
            SolutionOptions { grids: Some(vec![GROUND, HEMISPHERE]), ..SolutionOptions::default() }.validate().unwrap();
        let options = FieldOptions::for_harmonics(solution.bpf_harmonics, config.blades());
        let cache = FieldCache::default();
        let grids: Vec<SolvedGrid> = solution
            .grids
            .iter()
            .map(|&g| SolvedGrid::build(&config, g, options, &cache, &|_, _| {}).unwrap())
            .collect();
        let medium = rotorphase::phasing::medium_of(&case);
        let rho_c = medium.density_kg_m3 * medium.speed_of_sound_m_s;
        let power_weights = grids[1].grid.integration_weights().unwrap().iter().map(|a| a / rho_c).collect();
        let mut q = Quad { case, trim, config, solution, grids, power_weights, exhaustive: Vec::new() };
        let (front, port, outside) = (sector(&q, "front"), sector(&q, "port"), outside_front(&q));
        q.exhaustive =
            (0..STEPS.pow(3)).into_par_iter().map(|i| direct(&q, &phases_of(i), &front, &port, &outside)).collect();
        q
    })
}

/// The request's report (no hooks beyond the defaults).
fn optimise(q: &Quad, request: OptimiseRequest) -> OptimiseReport {
    let valid = request.validate(Layout::of_case(&q.case), &q.solution, &Limits::UNBOUNDED).unwrap();
    let mut hooks = Hooks {
        replay: &[],
        cancel: None,
        on_trials: &mut |_| Ok(()),
        on_progress: &mut |_| {},
        on_confirm: &mut |_| {},
        replay_rounds: &[],
        on_round: &mut |_| Ok(()),
        clock: None,
    };
    let subject = Subject { name: "quad_forward", case: &q.case, trim: &q.trim, config: &q.config, fast_vortex: None };
    pipeline::optimise(&subject, &q.grids, &valid, &mut hooks).unwrap()
}

fn constrained(constraint: &str, seed: u64, budget: u64) -> OptimiseRequest {
    OptimiseRequest {
        sector: Some("front".into()),
        seed: Some(seed),
        budget: Some(budget),
        constraints: Some(vec![constraint.into()]),
        ..OptimiseRequest::default()
    }
}

/// Issue 19 acceptance, and the same with binding limits: with a constraint on the loudest
/// observer outside the front sector (the unsynchronised maximum + δ) or on the sound power (the
/// unsynchronised + δ), the GP's point is feasible by direct evaluation of every observer and its
/// sector mean within 0.5 dB of the exhaustive grid's best feasible point, at 2 × the
/// unconstrained budget (90), for ≥ 16 of 20 seeds. δ = 0 outside the sector is the case
/// (it does not bind on this grid: the front optimum is already 4 dB below the limit outside);
/// −5 dB outside and −4.5 dB of power do bind (the unconstrained optimum violates them), checked
/// on 10 seeds each (≥ 8) to keep the suite's time; what they cost in reduction is printed
/// (docs/validation.md).
#[test]
fn constrained_searches_reach_the_exhaustive_feasible_optimum() {
    let q = quad();
    let front = sector(q, "front");
    let baseline = q.grids[0].evaluator.restrict(&front).baseline_mean_level_db();
    let unconstrained = q.exhaustive.iter().map(|p| p.front_db).fold(f64::INFINITY, f64::min);
    for (constraint, quantity, seeds) in [
        ("max-outside:0", (|p: &Point| p.outside_max_db) as fn(&Point) -> f64, SEEDS),
        ("max-outside:-5", |p: &Point| p.outside_max_db, SEEDS / 2),
        ("power:-4.5", |p: &Point| p.power_db, SEEDS / 2),
    ] {
        let limit = optimise(q, constrained(constraint, 0, 3)).constraints[0].limit_db;
        let best =
            q.exhaustive.iter().filter(|p| quantity(p) <= limit).map(|p| p.front_db).fold(f64::INFINITY, f64::min);
        let results: Vec<(bool, f64, bool)> = (0..seeds)
            .into_par_iter()
            .map(|seed| {
                let r = optimise(q, constrained(constraint, seed, 90));
                let check = direct(q, &deg_to_rad(&r.best_phases_deg), &front, &front, &outside_front(q));
                let feasible = quantity(&check) <= limit;
                assert_eq!(feasible, r.feasible.unwrap(), "{constraint}, seed {seed}: the report agrees");
                assert!((check.front_db - r.sector_mean_oaspl_db).abs() < 1e-3);
                (feasible, r.sector_mean_oaspl_db - best, r.evaluations <= 90)
            })
            .collect();
        let met = results.iter().filter(|(f, gap, within)| *f && *gap <= 0.5 && *within).count();
        let reachable = q.exhaustive.iter().map(quantity).fold(f64::INFINITY, f64::min);
        eprintln!(
            "{constraint}: limit {limit:.2} dB (lowest on the grid {reachable:.2} dB); exhaustive best feasible reduction {:.2} dB (unconstrained {:.2} dB, \
             cost {:.2} dB); GP at 90: {met}/{seeds} feasible within 0.5 dB, gaps {:?} dB",
            baseline - best,
            baseline - unconstrained,
            best - unconstrained,
            results.iter().map(|(f, g, _)| if *f { (g * 100.0).round() / 100.0 } else { f64::NAN }).collect::<Vec<_>>()
        );
        let needed = NEEDED * seeds as usize / SEEDS as usize;
        assert!(met >= needed, "{constraint}: {met} of {seeds} seeds");
    }
}

/// The gradient and harmonic searches through the request path, on the quad's front sector
/// against the exhaustive 2° grid's best: `gp_harmonics` at the GP's budget 15·(N−1) = 45 and
/// `lbfgs` at 2000 end at most 0.01 dB above it (below it between the nodes) for 5 seeds each,
/// their reports checked by direct evaluation; `gp_harmonics` says the data were phase-linear
/// by giving no warning. Both refuse constraints and a trade-off, `gp_harmonics` the robust
/// objective and batches, naming the field.
#[test]
fn gradient_and_harmonic_searches_reach_the_exhaustive_optimum() {
    use rotorphase::optim::Method;
    let q = quad();
    let front = sector(q, "front");
    let best = q.exhaustive.iter().map(|p| p.front_db).fold(f64::INFINITY, f64::min);
    for (method, budget) in [(Method::GpHarmonics, 45), (Method::Lbfgs, 2000)] {
        for seed in 0..5 {
            let request = OptimiseRequest {
                sector: Some("front".into()),
                method: Some(method),
                seed: Some(seed),
                budget: Some(budget),
                ..OptimiseRequest::default()
            };
            let r = optimise(q, request);
            let check = direct(q, &deg_to_rad(&r.best_phases_deg), &front, &front, &outside_front(q));
            assert!((check.front_db - r.sector_mean_oaspl_db).abs() < 1e-3);
            let gap = r.sector_mean_oaspl_db - best;
            eprintln!("{} seed {seed}: {gap:+.4} dB from the grid's best {best:.3} dB", method.name());
            assert!(gap <= 0.01, "{} seed {seed}: {gap} dB", method.name());
            assert!(r.warnings.is_empty(), "{:?}", r.warnings);
        }
    }
    let layout = Layout::of_case(&q.case);
    let with = |method: Method| OptimiseRequest { method: Some(method), ..OptimiseRequest::default() };
    for (request, field) in [
        (OptimiseRequest { method: Some(Method::Lbfgs), ..constrained("power:0", 0, 10) }, "method"),
        (OptimiseRequest { method: Some(Method::GpHarmonics), ..constrained("power:0", 0, 10) }, "method"),
        (OptimiseRequest { pareto: Some("port".into()), ..with(Method::GpHarmonics) }, "method"),
        (OptimiseRequest { robust_sigma_deg: Some(5.0), ..with(Method::GpHarmonics) }, "method"),
        (OptimiseRequest { batch: Some(2), ..with(Method::GpHarmonics) }, "batch"),
    ] {
        let e = request.validate(layout, &q.solution, &Limits::UNBOUNDED).unwrap_err();
        assert_eq!(e.field, field, "{e:?}");
    }
}

fn deg_to_rad(deg: &[f64]) -> Vec<f64> {
    deg.iter().map(|d| d.to_radians()).collect()
}

/// Issue 19 acceptance: front against port, the hypervolume of the returned non-dominated set
/// within 2 % of the exhaustive grid's non-dominated set at 40·(N−1) = 120 evaluations, for ≥ 16 of
/// 20 seeds. Reference point: the unsynchronised level of each sector (the result's own). The
/// reported objectives are checked against direct evaluation.
#[test]
fn the_trade_off_front_matches_the_exhaustive_grid() {
    let q = quad();
    let pairs: Vec<(f64, f64)> = q.exhaustive.iter().map(|p| (p.front_db, p.port_db)).collect();
    let reference_report =
        optimise(q, OptimiseRequest { pareto: Some("port".into()), budget: Some(20), ..OptimiseRequest::default() });
    let [ra, rb] = reference_report.pareto_summary.unwrap().reference_db;
    let exhaustive = pareto::hypervolume(&pareto::front(&pairs), (ra, rb));
    let (front, port) = (sector(q, "front"), sector(q, "port"));
    let ratios: Vec<f64> = (0..SEEDS)
        .into_par_iter()
        .map(|seed| {
            let r = optimise(
                q,
                OptimiseRequest { pareto: Some("port".into()), seed: Some(seed), ..OptimiseRequest::default() },
            );
            assert_eq!(r.evaluations, 120, "the default budget is 40·(N−1)");
            let points = r.pareto.unwrap();
            for p in &points {
                let d = direct(q, &deg_to_rad(&p.phases_deg), &front, &port, &[0]);
                assert!(
                    (d.front_db - p.objectives_db[0]).abs() < 1e-3 && (d.port_db - p.objectives_db[1]).abs() < 1e-3
                );
            }
            r.pareto_summary.unwrap().hypervolume_db2 / exhaustive
        })
        .collect();
    // the returned points are not on the 2° grid: a set may dominate a little more than its
    // nodes do, so "within 2 %" counts both ways
    let met = ratios.iter().filter(|r| (**r - 1.0).abs() <= 0.02).count();
    eprintln!(
        "pareto front/port: exhaustive hypervolume {exhaustive:.2} dB² below ({ra:.2}, {rb:.2}) dB; returned/exhaustive {:?}",
        ratios.iter().map(|r| (r * 1000.0).round() / 1000.0).collect::<Vec<_>>()
    );
    assert!(met >= NEEDED, "{met} of {SEEDS} seeds within 2 %");
}

/// Bad constraints are refused naming the field, before anything is computed.
#[test]
fn bad_constraints_are_refused() {
    let q = quad();
    let layout = Layout::of_case(&q.case);
    let ground_only = SolutionOptions::default().validate().unwrap();
    for (request, solution, says) in [
        (constrained("loudest:3", 0, 10), &q.solution, "unknown kind"),
        (constrained("max-outside:x", 0, 10), &q.solution, "not a number"),
        (constrained("max-in:north:60", 0, 10), &q.solution, "north"),
        (constrained("power:0", 0, 10), &ground_only, "hemisphere"),
        (OptimiseRequest { robust_sigma_deg: Some(5.0), ..constrained("power:0", 0, 10) }, &q.solution, "robust"),
        (
            OptimiseRequest {
                pareto: Some("port".into()),
                method: Some(rotorphase::optim::Method::De),
                ..OptimiseRequest::default()
            },
            &q.solution,
            "method gp",
        ),
        (
            OptimiseRequest {
                pareto: Some("port".into()),
                objective: Some(rotorphase::phasing::SectorMetric::Max),
                ..OptimiseRequest::default()
            },
            &q.solution,
            "mean objective",
        ),
    ] {
        let e = request.validate(layout, solution, &Limits::UNBOUNDED).unwrap_err();
        assert!(e.reason.contains(says), "{e:?}");
        assert!(e.field == "constraints" || e.field == "pareto", "{e:?}");
    }
}

/// The coherent bound leaves out only observers that cannot reach a limit: at every one of 2000
/// random phase vectors no left-out observer exceeds it.
#[test]
fn observers_left_out_of_a_constraint_cannot_reach_it() {
    use rand::{RngExt, SeedableRng};
    let q = quad();
    let e: &PhaseEvaluator = &q.grids[0].evaluator;
    let bound = e.coherent_bound_mean_square();
    let limit = bound.iter().copied().fold(0.0, f64::max) * 0.25;
    let left_out: Vec<usize> = (0..bound.len()).filter(|&i| bound[i] < limit).collect();
    assert!(!left_out.is_empty() && left_out.len() < bound.len());
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    for _ in 0..2000 {
        let phases: Vec<f64> = (0..4).map(|_| rng.random_range(-3.2..3.2)).collect();
        let ms = e.mean_square(&phases, Weighting::Flat).unwrap();
        assert!(left_out.iter().all(|&i| ms[i] <= bound[i] * (1.0 + 1e-5)));
    }
}
