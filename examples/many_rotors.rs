//! The eVTOL-scale optimiser table: for the octa and the ring cases on the thesis ground plane
//! (5 m grid, 20 BPF harmonics), sectors front, port and starboard, a reference optimum by
//! multi-start L-BFGS with basin hopping (every other start a kick of 0.2 period from the lowest
//! end so far) whose budget is doubled until two doublings in a row change it by less than
//! 0.05 dB, the compass multi-start at its default 100 000 evaluations beside it, then runs of
//! each method at 15·(N−1) evaluations: how many end within 0.5 dB of the reference, the median
//! evaluations to get there, the gaps, the median search wall time of the runs (the field build
//! excluded; the runs share the two cores) and that of seed 0 run alone on both.
//!
//! `cargo run --release --example many_rotors [-- --cases octa_forward,ring12_forward]
//! [--sectors front,port] [--methods gp_harmonics:20,gp:1] [--reference-only] [--reference DB]`
//!
//! `--reference DB` takes a known optimum (of every sector asked) instead of the ladder, for a
//! floor found otherwise: uniform-start L-BFGS, say, where it went lower than the kicked one.

use rayon::prelude::*;
use rotorphase::acoustics::{ObserverGrid, Sector};
use rotorphase::aero::Bemt;
use rotorphase::case::shipped;
use rotorphase::optim::{Driver, LbfgsSearch, Method, Optimizer, Outcome, StopRules};
use rotorphase::phasing::{
    Configuration, FieldCache, FieldOptions, HarmonicSearch, PhaseEvaluator, SectorMetric, SectorObjective,
};
use std::time::Instant;

const WARP_DB: f64 = 10.0 / std::f64::consts::LN_10;
/// First L-BFGS budget of the reference; doubled until two doublings move it by < 0.05 dB.
const FIRST_REFERENCE_BUDGET: usize = 10_000;
const MOST_REFERENCE_BUDGET: usize = 640_000;
const COMPASS_BUDGET: usize = 100_000;

fn optimizer(sector: &PhaseEvaluator, method: Method, seed: u64) -> Box<dyn Optimizer + Send> {
    let space = SectorObjective { evaluator: sector }.space().unwrap();
    match method {
        Method::GpHarmonics => Box::new(HarmonicSearch::new(sector, SectorMetric::Mean, seed, Some(WARP_DB)).unwrap()),
        m => m.optimizer(&space, seed, 1, Some(WARP_DB)).unwrap(),
    }
}

fn run(sector: &PhaseEvaluator, method: Method, seed: u64, rules: StopRules) -> (Outcome, f64) {
    let obj = SectorObjective { evaluator: sector };
    let space = obj.space().unwrap();
    let mut o = optimizer(sector, method, seed);
    let started = Instant::now();
    let out = Driver::new(space, rules).run(&obj, o.as_mut(), &mut |_| {}).unwrap();
    (out, started.elapsed().as_secs_f64())
}

/// Multi-start L-BFGS, every other start kicked by N(0, (0.2·period)²) from the lowest end so
/// far: on ring18 it finds the starboard optimum (45.22 dB) and its mirror image in the port
/// sector, where uniform starts alone stopped at 45.47 dB on port after 640 000 evaluations.
fn reference(sector: &PhaseEvaluator, budget: usize) -> Outcome {
    let obj = SectorObjective { evaluator: sector };
    let mut search = LbfgsSearch::new(0);
    search.kick = Some(0.2);
    Driver::new(obj.space().unwrap(), StopRules::budget(budget)).run(&obj, &mut search, &mut |_| {}).unwrap()
}

fn arg<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    args.iter().position(|a| a == name).map(|i| args[i + 1].as_str())
}

fn median<T: Copy + PartialOrd>(mut v: Vec<T>) -> T {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cases = arg(&args, "--cases").unwrap_or("octa_forward,ring12_forward,ring18_forward");
    let sectors = arg(&args, "--sectors").unwrap_or("front,port,starboard");
    let methods: Vec<(Method, u64)> = arg(&args, "--methods")
        .unwrap_or("gp_harmonics:20,gp:1")
        .split(',')
        .map(|m| {
            let (name, seeds) = m.split_once(':').expect("METHOD:SEEDS");
            (Method::parse(name).expect("a method name"), seeds.parse().expect("a seed count"))
        })
        .collect();
    let reference_only = args.iter().any(|a| a == "--reference-only");
    let given: Option<f64> = arg(&args, "--reference").map(|v| v.parse().expect("a level in dB"));
    let grid = ObserverGrid::thesis_ground();
    println!(
        "| case | sector | baseline [dB] | reference (lbfgs, kicked) [dB] | its budget | last two doublings [dB] | compass 100 000 [dB] | method | budget | within 0.5 dB | median evals to 0.5 dB | median gap [dB] | worst gap [dB] | median search wall [s] | seed 0 alone [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for name in cases.split(',') {
        let case = shipped::case(name).expect("a shipped case").expect("it parses");
        let start = Instant::now();
        let (config, _) = Configuration::from_case(&case, &Bemt { options: case.model }).unwrap();
        let fields = config.fields(&grid, FieldOptions::default(), &FieldCache::default(), &|_, _| {}).unwrap();
        eprintln!("{name}: trim and {} fields in {:.1} s", fields.len(), start.elapsed().as_secs_f64());
        let e = PhaseEvaluator::new(&fields).unwrap();
        // the sectors' references in parallel: each doubling ladder is sequential
        let names: Vec<&str> = sectors.split(',').collect();
        let references: Vec<(PhaseEvaluator, String, f64)> = names
            .par_iter()
            .map(|&sname| {
                let sector = match sname {
                    "front" => Sector::FRONT,
                    "port" => Sector::PORT,
                    "starboard" => Sector::STARBOARD,
                    other => panic!("unknown sector {other}"),
                };
                let sec = e.restrict(&sector.select(&grid));
                let baseline = sec.baseline_mean_level_db();
                if let Some(r) = given {
                    let head = format!("| {name} | {sname} | {baseline:.2} | {r:.2} (given) | — | — | — |");
                    return (sec, head, r);
                }
                let mut budget = FIRST_REFERENCE_BUDGET;
                let mut best = reference(&sec, budget);
                let mut changes: Vec<f64> = Vec::new();
                while budget < MOST_REFERENCE_BUDGET {
                    let doubled = reference(&sec, 2 * budget);
                    let change = doubled.best_value.unwrap() - best.best_value.unwrap();
                    budget *= 2;
                    eprintln!("{name} {sname}: lbfgs {budget} → {:.3} dB ({change:+.3})", doubled.best_value.unwrap());
                    best = doubled;
                    changes.push(change);
                    if changes.len() >= 2 && changes[changes.len() - 2..].iter().all(|c| c.abs() < 0.05) {
                        break;
                    }
                }
                let r = best.best_value.unwrap();
                let last = changes[changes.len().saturating_sub(2)..]
                    .iter()
                    .map(|c| format!("{c:+.3}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let compass = run(&sec, Method::Multistart, 0, StopRules::budget(COMPASS_BUDGET)).0.best_value.unwrap();
                let deg: Vec<String> = SectorObjective::phases(best.best_point.as_ref().unwrap())
                    .iter()
                    .map(|p| format!("{:.1}", p.to_degrees()))
                    .collect();
                eprintln!("{name} {sname}: reference {r:.3} dB at [{}] deg", deg.join(", "));
                let head = format!("| {name} | {sname} | {baseline:.2} | {r:.2} | {budget} | {last} | {compass:.2} |");
                (sec, head, r)
            })
            .collect();
        for (sec, head, r) in references {
            let d = sec.rotors() - 1;
            if reference_only {
                println!("{head} — | — | — | — | — | — | — | — |");
                continue;
            }
            let small = 15 * d;
            for &(method, seeds) in &methods {
                let runs: Vec<(Outcome, f64)> =
                    (0..seeds).into_par_iter().map(|s| run(&sec, method, s, StopRules::budget(small))).collect();
                let to05: Vec<usize> =
                    runs.iter().map(|(o, _)| o.evaluations_to(r, 0.5).unwrap_or(usize::MAX)).collect();
                let success = to05.iter().filter(|&&n| n <= small).count();
                let gaps: Vec<f64> = runs.iter().map(|(o, _)| o.best_value.unwrap() - r).collect();
                let worst = gaps.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let evals = match median(to05) {
                    usize::MAX => "—".to_string(),
                    n => n.to_string(),
                };
                let wall = median(runs.iter().map(|(_, w)| *w).collect());
                let alone = run(&sec, method, 0, StopRules::budget(small)).1;
                println!(
                    "{head} {} | {small} | {success}/{seeds} | {evals} | {:.2} | {worst:.2} | {wall:.1} | {alone:.1} |",
                    method.name(),
                    median(gaps)
                );
            }
        }
    }
}
