use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng, rngs::StdRng};
use rotorphase::acoustics::{ObserverGrid, Sector};
use rotorphase::aero::Bemt;
use rotorphase::case::shipped;
use rotorphase::optim::{Driver, Method, Objective, StopRules};
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, SectorObjective, Weighting};
fn feats(x: &[f64], b: f64, h2: bool) -> Vec<f64> {
    let mut e: Vec<[f64; 2]> = x.iter().map(|t| [(t * b).cos(), (t * b).sin()]).collect();
    let mut f = vec![1.0];
    for v in &e {
        f.extend_from_slice(v);
    }
    for j in 0..e.len() {
        for k in j + 1..e.len() {
            for a in 0..2 {
                for c in 0..2 {
                    f.push(e[j][a] * e[k][c]);
                }
            }
        }
    }
    if h2 {
        for t in x {
            f.push((2.0 * t * b).cos());
            f.push((2.0 * t * b).sin());
        }
    }
    e.clear();
    f
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args[1].as_str();
    let sname = args[2].as_str();
    let seeds: u64 = args[3].parse().unwrap();
    let h2 = std::env::var("H2").is_ok();
    let grid = ObserverGrid::thesis_ground();
    let case = shipped::case(name).unwrap().unwrap();
    let (config, _) = Configuration::from_case(&case, &Bemt { options: case.model }).unwrap();
    let fields = config.fields(&grid, FieldOptions::default(), &FieldCache::default(), &|_, _| {}).unwrap();
    let e = PhaseEvaluator::new(&fields).unwrap();
    let sector = match sname {
        "front" => Sector::FRONT,
        "port" => Sector::PORT,
        _ => Sector::STARBOARD,
    };
    let sec = e.restrict(&sector.select(&grid));
    let obj = SectorObjective { evaluator: &sec };
    let space = obj.space().unwrap();
    let mut o = Method::Multistart.optimizer(&space, 0, 1, None).unwrap();
    let r = Driver::new(space.clone(), StopRules::budget(100_000))
        .run(&obj, o.as_mut(), &mut |_| {})
        .unwrap()
        .best_value
        .unwrap();
    let d = obj.dim();
    let b = e.blades() as f64;
    let p = std::f64::consts::TAU / b;
    let ms = |x: &[f64]| sec.mean_square(&SectorObjective::phases(x), Weighting::Flat).unwrap();
    let mut ok = 0;
    for seed in 0..seeds {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut xs: Vec<Vec<f64>> =
            (0..4 * d + 4).map(|_| (0..d).map(|_| (rng.random::<f64>() - 0.5) * p).collect()).collect();
        let mut es: Vec<Vec<f64>> = xs.iter().map(|x| ms(x)).collect();
        let mut ys: Vec<f64> = xs.iter().map(|x| obj.evaluate(x).unwrap()).collect();
        let no = es[0].len();
        let mut line = String::new();
        while xs.len() < 15 * d {
            let n = xs.len();
            let nf = feats(&xs[0], b, h2).len();
            let a = DMatrix::from_fn(n, nf, |i, j| feats(&xs[i], b, h2)[j]);
            let scale: Vec<f64> = (0..no).map(|k| es.iter().map(|v| v[k]).sum::<f64>() / n as f64).collect();
            let y = DMatrix::from_fn(n, no, |i, k| es[i][k] / scale[k]);
            let pinv = a.pseudo_inverse(1e-8).unwrap();
            let c = pinv * y; // nf × no
            let model = |x: &[f64]| -> f64 {
                let f = feats(x, b, h2);
                let mut s = 0.0;
                for k in 0..no {
                    let mut v = 0.0;
                    for j in 0..nf {
                        v += f[j] * c[(j, k)];
                    }
                    s += 10.0 * (v.max(1e-4) * scale[k]).log10();
                }
                s / no as f64
            };
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&i, &j| ys[i].total_cmp(&ys[j]));
            let mut best = (vec![], f64::INFINITY);
            for st in 0..20 {
                let x0: Vec<f64> = if st < 4 {
                    xs[order[st]].clone()
                } else {
                    (0..d).map(|_| (rng.random::<f64>() - 0.5) * p).collect()
                };
                let mut g = |q: &[f64]| model(q);
                let m = rotorphase::optim::local::nelder_mead(&mut g, &x0, &vec![0.1 * p; d], 300, 1e-9);
                if m.value < best.1 {
                    best = (m.x, m.value);
                }
            }
            let mut x = best.0;
            space.wrap(&mut x);
            if xs.iter().any(|q| space.distance_sq(q, &x) < 1e-10) {
                x = (0..d).map(|_| (rng.random::<f64>() - 0.5) * p).collect();
            }
            es.push(ms(&x));
            ys.push(obj.evaluate(&x).unwrap());
            xs.push(x);
            let bm = ys.iter().cloned().fold(f64::INFINITY, f64::min);
            line += &format!(" {:.2}", bm - r);
        }
        let bm = ys.iter().cloned().fold(f64::INFINITY, f64::min);
        if bm <= r + 0.5 {
            ok += 1;
        }
        println!("seed {seed}:{line}");
    }
    println!("within 0.5: {ok}/{seeds}");
}
