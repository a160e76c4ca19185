//! The phase-optimiser acceptance table (issue 5): for the quad and hexa of the shipped forward-
//! flight cases on the thesis ground plane, sectors front, port and starboard, and `--seeds` seeds
//! (default 20), the evaluations each method needs to come within 0.5 and 0.2 dB of the reference
//! optimum, and how often the GP gets within 0.5 dB in 15·(N−1) evaluations.
//!
//! Reference optimum: the better of a multi-start compass search (100 000 evaluations) and, for
//! the quad, the exhaustive 2° grid (90³ points) polished by the same search.
//!
//! `cargo run --release --example optim_table [-- --seeds 20] [--methods gp,gp_scalar,rbf,de,random]`

use rayon::prelude::*;
use rotorphase::acoustics::{ObserverGrid, Sector};
use rotorphase::aero::Bemt;
use rotorphase::case::shipped;
use rotorphase::optim::{Driver, Method, Objective, Outcome, StopRules};
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, SectorObjective};

const WARP_DB: f64 = 10.0 / std::f64::consts::LN_10;

fn run(obj: &SectorObjective, method: Method, seed: u64, rules: StopRules) -> Outcome {
    let space = obj.space().unwrap();
    let mut o = method.optimizer(&space, seed, 1, Some(WARP_DB)).unwrap();
    Driver::new(space, rules).run(obj, o.as_mut(), &mut |_| {}).unwrap()
}

fn median(mut v: Vec<Option<usize>>) -> String {
    v.sort_by_key(|x| x.unwrap_or(usize::MAX));
    match v[v.len() / 2] {
        Some(n) => n.to_string(),
        None => "—".into(),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.iter().position(|a| a == "--seeds").map_or(20, |i| args[i + 1].parse().unwrap());
    // a subset of the methods, e.g. `--methods gp,gp_scalar`
    let only: Option<Vec<Method>> = args
        .iter()
        .position(|a| a == "--methods")
        .map(|i| args[i + 1].split(',').map(|m| Method::parse(m).expect("a method name")).collect());
    let grid = ObserverGrid::thesis_ground();
    println!(
        "| case | sector | reference [dB] | baseline [dB] | reduction [dB] | method | budget | median evals to 0.5 dB | to 0.2 dB | within 0.5 dB at 15·(N−1) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut notes = Vec::new();
    for name in ["quad_forward", "hexa_forward"] {
        let case = shipped::case(name).unwrap().unwrap();
        let (config, _) = Configuration::from_case(&case, &Bemt { options: case.model }).unwrap();
        let fields = config.fields(&grid, FieldOptions::default(), &FieldCache::default(), &|_, _| {}).unwrap();
        let e = PhaseEvaluator::new(&fields).unwrap();
        let mut optima = Vec::new();
        for (sname, sector) in [("front", Sector::FRONT), ("port", Sector::PORT), ("starboard", Sector::STARBOARD)] {
            let sec = e.restrict(&sector.select(&grid));
            let obj = SectorObjective { evaluator: &sec };
            let d = obj.dim();
            let mut reference = run(&obj, Method::Multistart, 0, StopRules::budget(100_000));
            if d == 3 {
                let grid_best = run(&obj, Method::Exhaustive, 0, StopRules::budget(1_000_000));
                if grid_best.best_value < reference.best_value {
                    reference = grid_best;
                }
            }
            let (r, x) = (reference.best_value.unwrap(), reference.best_point.unwrap());
            let baseline = sec.baseline_mean_level_db();
            let small = 15 * d;
            // surrogate runs go on to 20·(N−1) so that medians beyond the 15·(N−1) criterion show
            let surrogate = 20 * d;
            let mut medians = Vec::new();
            for (method, budget) in [
                (Method::Gp, surrogate),
                (Method::GpScalar, surrogate),
                (Method::Rbf, surrogate),
                (Method::De, 20_000),
                (Method::Random, 20_000),
            ] {
                if only.as_ref().is_some_and(|o| !o.contains(&method)) {
                    medians.push("—".into());
                    continue;
                }
                let rules = StopRules { budget, target: Some(r + 0.2), patience: None };
                let runs: Vec<Outcome> = (0..seeds).into_par_iter().map(|s| run(&obj, method, s, rules)).collect();
                let to05: Vec<Option<usize>> = runs.iter().map(|o| o.evaluations_to(r, 0.5)).collect();
                let to02: Vec<Option<usize>> = runs.iter().map(|o| o.evaluations_to(r, 0.2)).collect();
                let success = to05.iter().filter(|n| n.is_some_and(|n| n <= small)).count();
                medians.push(median(to05.clone()));
                println!(
                    "| {name} | {sname} | {r:.2} | {baseline:.2} | {:.2} | {} | {budget} | {} | {} | {}/{seeds} |",
                    baseline - r,
                    method.name(),
                    median(to05),
                    median(to02),
                    success
                );
            }
            if let (Ok(gp), Ok(de)) = (medians[0].parse::<f64>(), medians[3].parse::<f64>()) {
                notes.push(format!("{name} {sname}: DE needs {:.0}× the GP's median evaluations to 0.5 dB", de / gp));
            }
            optima.push((sname, x, r, sec));
        }
        // SPEC §1 mirror: rotor k ↔ N+1−k, ΔΨ'_j = ΔΨ_{N+1−j} − ΔΨ_N
        let port = SectorObjective::phases(&optima[1].1);
        let n = port.len();
        let mirrored: Vec<f64> = (1..n).map(|j| port[n - 1 - j] - port[n - 1]).collect();
        let starboard = SectorObjective { evaluator: &optima[2].3 };
        let score = starboard.evaluate(&mirrored).unwrap();
        notes.push(format!(
            "{name}: port optimum mirrored scores {score:.3} dB on starboard, starboard optimum {:.3} dB (difference {:+.3} dB)",
            optima[2].2,
            score - optima[2].2
        ));
        for (sname, x, r, _) in &optima {
            let deg: Vec<String> =
                SectorObjective::phases(x).iter().map(|p| format!("{:.1}", p.to_degrees())).collect();
            notes.push(format!("{name} {sname}: optimum [{}] deg, {r:.3} dB", deg.join(", ")));
        }
    }
    for n in notes {
        println!("\n{n}");
    }
}
