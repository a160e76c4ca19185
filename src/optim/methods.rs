//! The solver side of ask-and-tell: optimisers propose points from what they have heard. Each owns
//! its seeded random stream and uses it in a fixed order, so a seed fixes the history.

use super::composite::{ComponentModel, Shared};
use super::doe::{default_size, maximin_latin_hypercube};
use super::driver::Record;
use super::ei::log_expected_improvement;
use super::gp::{Gp, GpOptions, Hyper, Interactions};
use super::lbfgs::LbfgsSearch;
use super::local::nelder_mead;
use super::objective::Outputs;
use super::rbf::Rbf;
use super::{OptimError, Space};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use rayon::prelude::*;

/// An optimiser driven by [`Driver`](super::Driver).
pub trait Optimizer {
    /// The next points to evaluate, at most `max`; empty when there is nothing left to propose.
    fn ask(&mut self, space: &Space, history: &[Record], max: usize) -> Result<Vec<Vec<f64>>, OptimError>;

    /// The values of the points of the last ask that were evaluated (`None`: failed), in order,
    /// with a static penalty for any constraint violation ([`Record::penalised`]); an optimiser
    /// that models constraints reads them from [`tell_outputs`](Optimizer::tell_outputs).
    fn tell(&mut self, _space: &Space, _points: &[Vec<f64>], _values: &[Option<f64>]) -> Result<(), OptimError> {
        Ok(())
    }

    /// Whether the optimiser needs the objective's gradient ([`Optimizer::tell_gradients`] before
    /// each [`Optimizer::tell`]).
    fn wants_gradients(&self) -> bool {
        false
    }

    /// The gradients at the points about to be told (`None` where the evaluation failed).
    fn tell_gradients(&mut self, _points: &[Vec<f64>], _gradients: &[Option<Vec<f64>>]) {}

    /// Whether the optimiser models the complex outputs of an objective that has them
    /// ([`Objective::has_harmonics`]), told through [`Optimizer::tell_outputs`].
    fn wants_harmonics(&self) -> bool {
        false
    }

    /// Whether the optimiser models the components of a composite objective.
    fn wants_components(&self) -> bool {
        false
    }

    /// Everything else the points just told yielded (`None` for a failed point): components when
    /// `wants_components` and the objective has them, constraints and further objectives when the
    /// objective has them.
    fn tell_outputs(&mut self, _points: &[Vec<f64>], _outputs: &[Option<Outputs>]) {}

    /// Non-fatal findings since the last call (a surrogate that could not be fitted, …).
    fn take_warnings(&mut self) -> Vec<String> {
        Vec::new()
    }
}

spelled_enum! {
/// The optimisation methods, spelled as the command line and the service take them (`gp`,
/// `gp_scalar`, …): strum gives the names to parse and list, serde the same ones in JSON.
#[derive(utoipa::ToSchema)]
pub enum Method {
    /// [`SurrogateSearch`] with a Gaussian process: on the components when the objective has them.
    Gp,
    /// [`SurrogateSearch`] with one Gaussian process on the (warped) value alone.
    GpScalar,
    /// [`SurrogateSearch`] with a cubic RBF.
    Rbf,
    /// [`RandomSearch`].
    Random,
    /// [`DifferentialEvolution`].
    De,
    /// [`Exhaustive`] with 90 points per period (2° for a two-bladed rotor's 180°).
    Exhaustive,
    /// [`CompassSearch`].
    Multistart,
    /// [`LbfgsSearch`]: multi-start L-BFGS on the objective's analytic gradient.
    Lbfgs,
    /// A process per observer and harmonic on the complex pressure, linear in the rotors' phase
    /// factors (`phasing::HarmonicSearch`, built on a sector's evaluator).
    GpHarmonics,
}
}

impl Method {
    /// Every method, in the order the documentation lists them.
    pub const ALL: &[Method] = <Method as strum::VariantArray>::VARIANTS;

    /// The method's name (`gp_scalar`, …).
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// The method of a name, as [`Method::name`] spells it.
    pub fn parse(name: &str) -> Option<Method> {
        name.parse().ok()
    }

    /// Whether the method fits a surrogate to its history (each infill refits it, so its cost
    /// grows with the history): the budget caps tell these apart.
    pub fn is_surrogate(self) -> bool {
        matches!(self, Method::Gp | Method::GpScalar | Method::Rbf | Method::GpHarmonics)
    }

    /// The optimiser with its defaults; `batch` points per surrogate or random iteration (≥ 1).
    /// `warp_scale` is the surrogates' output warping (see [`SurrogateSearch::warp_scale`]).
    pub fn optimizer(
        self,
        space: &Space,
        seed: u64,
        batch: usize,
        warp_scale: Option<f64>,
    ) -> Result<Box<dyn Optimizer + Send>, OptimError> {
        if batch == 0 {
            return Err(OptimError::Invalid("batch size 0".into()));
        }
        if let Some(s) = warp_scale.filter(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(OptimError::NotFinite { what: "the warping scale", value: s });
        }
        let surrogate = |kind, composite| {
            let mut s = SurrogateSearch::new(kind, space, seed, batch);
            s.warp_scale = warp_scale;
            s.composite = composite;
            Box::new(s)
        };
        Ok(match self {
            Method::Gp => surrogate(SurrogateKind::Gp, true),
            Method::GpScalar => surrogate(SurrogateKind::Gp, false),
            Method::Rbf => surrogate(SurrogateKind::Rbf, false),
            Method::Random => Box::new(RandomSearch::new(seed, batch)),
            Method::De => Box::new(DifferentialEvolution::new(space, seed)),
            Method::Exhaustive => Box::new(Exhaustive::new(space, 90)?),
            Method::Multistart => Box::new(CompassSearch::new(seed)),
            Method::Lbfgs => Box::new(LbfgsSearch::new(seed)),
            Method::GpHarmonics => {
                return Err(OptimError::Invalid(
                    "gp_harmonics is built on a sector's evaluator (phasing::HarmonicSearch)".into(),
                ));
            }
        })
    }
}

/// The successful points and their values, penalised by any constraint violation.
fn successes(history: &[Record]) -> (Vec<Vec<f64>>, Vec<f64>) {
    history.iter().filter_map(|r| r.penalised().map(|v| (r.point.clone(), v))).unzip()
}

/// The maximum of `score` over the torus: every candidate scored, the best `starts` polished by
/// Nelder–Mead (on the universal cover, wrapped), the best result that is not a point already
/// `taken`. Starts are independent and collected in order, so threads change nothing.
fn maximise(
    space: &Space,
    candidates: &[Vec<f64>],
    score: &(dyn Fn(&[f64]) -> f64 + Sync),
    taken: &[Vec<f64>],
    starts: usize,
    f_tolerance: f64,
) -> Option<(f64, Vec<f64>)> {
    let wrapped = |p: &[f64]| {
        let mut w = p.to_vec();
        space.wrap(&mut w);
        w
    };
    let mut scored: Vec<(f64, Vec<f64>)> = candidates.iter().map(|p| (score(p), p.clone())).collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let step: Vec<f64> = space.periods().iter().map(|p| 0.05 * p).collect();
    let budget = 60 * space.dim() + 60;
    let polished: Vec<(f64, Vec<f64>)> = scored
        .par_iter()
        .take(starts)
        .map(|(_, start)| {
            let mut f = |p: &[f64]| -score(&wrapped(p));
            let m = nelder_mead(&mut f, start, &step, budget, f_tolerance);
            (-m.value, wrapped(&m.x))
        })
        .collect();
    polished
        .into_iter()
        .chain(scored.into_iter().take(1))
        .filter(|(v, p)| v.is_finite() && taken.iter().all(|q| space.distance_sq(q, p) > 1e-12))
        .fold(None, |acc: Option<(f64, Vec<f64>)>, c| match acc {
            Some(a) if a.0 >= c.0 => Some(a),
            _ => Some(c),
        })
}

/// Uniform random search, `batch` points per iteration.
#[derive(Debug)]
pub struct RandomSearch {
    rng: StdRng,
    batch: usize,
}

impl RandomSearch {
    /// A search seeded by `seed` asking `batch` points per iteration (fewer when the budget left
    /// is smaller).
    pub fn new(seed: u64, batch: usize) -> RandomSearch {
        RandomSearch { rng: StdRng::seed_from_u64(seed), batch }
    }
}

impl Optimizer for RandomSearch {
    fn ask(&mut self, space: &Space, _: &[Record], max: usize) -> Result<Vec<Vec<f64>>, OptimError> {
        Ok((0..self.batch.min(max)).map(|_| space.random_point(&mut self.rng)).collect())
    }
}

/// Every point of a regular grid with `steps` points per period (coordinates −P/2 + k·P/steps),
/// in lexicographic order, 4096 per iteration; then exhausted.
#[derive(Debug, Clone)]
pub struct Exhaustive {
    steps: usize,
    total: usize,
    next: usize,
}

impl Exhaustive {
    /// Refuses grids over 10⁹ points.
    pub fn new(space: &Space, steps: usize) -> Result<Exhaustive, OptimError> {
        let total = u32::try_from(space.dim()).ok().and_then(|d| steps.checked_pow(d)).filter(|t| *t <= 1_000_000_000);
        match total {
            Some(total) if steps > 0 => Ok(Exhaustive { steps, total, next: 0 }),
            _ => Err(OptimError::Invalid(format!("a grid of {steps}^{} points is too large", space.dim()))),
        }
    }
}

impl Optimizer for Exhaustive {
    fn ask(&mut self, space: &Space, _: &[Record], max: usize) -> Result<Vec<Vec<f64>>, OptimError> {
        let end = self.total.min(self.next + max.min(4096));
        let points = (self.next..end)
            .map(|mut index| {
                let mut x = vec![0.0; space.dim()];
                for (v, p) in x.iter_mut().zip(space.periods()).rev() {
                    *v = -p / 2.0 + (index % self.steps) as f64 * p / self.steps as f64;
                    index /= self.steps;
                }
                x
            })
            .collect();
        self.next = end;
        Ok(points)
    }
}

/// Differential evolution DE/rand/1/bin on the torus (trial vectors wrapped), one generation per
/// iteration; failed evaluations count as +∞.
///
/// # Reference
/// Storn & Price (1997), Differential evolution — a simple and efficient heuristic for global
/// optimization over continuous spaces, J. Global Optim. 11. Defaults as recommended there:
/// population 10·d (at least 10), F = 0.8, CR = 0.9; initial population a maximin Latin hypercube.
#[derive(Debug)]
pub struct DifferentialEvolution {
    rng: StdRng,
    /// Fixed at construction: 10·d, at least 10 (the mutation needs 4 distinct members).
    population_size: usize,
    /// Differential weight F, the factor of the difference vector in a mutation [0.8].
    pub f: f64,
    /// Crossover probability CR: each coordinate of a trial is the mutant's with this probability,
    /// one random coordinate always [0.9].
    pub cr: f64,
    population: Vec<(Vec<f64>, f64)>,
}

impl DifferentialEvolution {
    /// The reference's defaults on `space`, seeded by `seed`.
    pub fn new(space: &Space, seed: u64) -> DifferentialEvolution {
        DifferentialEvolution {
            rng: StdRng::seed_from_u64(seed),
            population_size: (10 * space.dim()).max(10),
            f: 0.8,
            cr: 0.9,
            population: Vec::new(),
        }
    }
}

impl Optimizer for DifferentialEvolution {
    fn ask(&mut self, space: &Space, _: &[Record], _max: usize) -> Result<Vec<Vec<f64>>, OptimError> {
        let np = self.population_size;
        if self.population.len() < np {
            let design = maximin_latin_hypercube(np, space.dim(), 20, &mut self.rng);
            return Ok(design.iter().map(|u| space.from_unit(u)).collect());
        }
        let d = space.dim();
        let mut trials = Vec::with_capacity(np);
        for i in 0..np {
            let mut pick = || loop {
                let k = self.rng.random_range(0..np);
                if k != i {
                    break k;
                }
            };
            let (a, b, c) = loop {
                let (a, b, c) = (pick(), pick(), pick());
                if a != b && b != c && a != c {
                    break (a, b, c);
                }
            };
            let forced = self.rng.random_range(0..d);
            let mut trial = self.population[i].0.clone();
            for (j, t) in trial.iter_mut().enumerate() {
                if j == forced || self.rng.random::<f64>() < self.cr {
                    let p = space.periods()[j];
                    // differences taken on the torus, the shortest way round
                    let diff = (self.population[b].0[j] - self.population[c].0[j] + p / 2.0).rem_euclid(p) - p / 2.0;
                    *t = self.population[a].0[j] + self.f * diff;
                }
            }
            space.wrap(&mut trial);
            trials.push(trial);
        }
        Ok(trials)
    }

    fn tell(&mut self, _: &Space, points: &[Vec<f64>], values: &[Option<f64>]) -> Result<(), OptimError> {
        let scored = points.iter().zip(values).map(|(p, v)| (p.clone(), v.unwrap_or(f64::INFINITY)));
        if self.population.len() < self.population_size {
            self.population.extend(scored);
        } else {
            for (slot, trial) in self.population.iter_mut().zip(scored) {
                if trial.1 <= slot.1 {
                    *slot = trial;
                }
            }
        }
        Ok(())
    }
}

/// Multi-start compass (coordinate pattern) search: poll ±step along every axis around the centre,
/// move to the best improving poll point or halve the step; below the smallest step restart from a
/// uniform random point. The large-budget reference where a grid is out of reach (d ≥ 5).
///
/// # Reference
/// Kolda, Lewis & Torczon (2003), Optimization by direct search, SIAM Review 45, §3 (compass search).
#[derive(Debug)]
pub struct CompassSearch {
    rng: StdRng,
    /// First step, as a fraction of each period [1/8].
    pub initial_step: f64,
    /// Restart below this step, as a fraction of each period [1e-4].
    pub min_step: f64,
    centre: Option<(Vec<f64>, f64)>,
    step: f64,
}

impl CompassSearch {
    /// The default steps, seeded by `seed`; the first ask is a uniform random start.
    pub fn new(seed: u64) -> CompassSearch {
        CompassSearch {
            rng: StdRng::seed_from_u64(seed),
            initial_step: 0.125,
            min_step: 1e-4,
            centre: None,
            step: 0.125,
        }
    }
}

impl Optimizer for CompassSearch {
    fn ask(&mut self, space: &Space, _: &[Record], _max: usize) -> Result<Vec<Vec<f64>>, OptimError> {
        let Some((centre, _)) = &self.centre else {
            self.step = self.initial_step;
            return Ok(vec![space.random_point(&mut self.rng)]);
        };
        let mut polls = Vec::with_capacity(2 * space.dim());
        for (j, p) in space.periods().iter().enumerate() {
            for sign in [1.0, -1.0] {
                let mut x = centre.clone();
                x[j] += sign * self.step * p;
                polls.push(x);
            }
        }
        Ok(polls)
    }

    fn tell(&mut self, _: &Space, points: &[Vec<f64>], values: &[Option<f64>]) -> Result<(), OptimError> {
        let best = points
            .iter()
            .zip(values)
            .filter_map(|(p, v)| v.map(|v| (p, v)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(p, v)| (p.clone(), v));
        match (&self.centre, best) {
            (None, Some(start)) => self.centre = Some(start),
            (None, None) => {}
            (Some((_, fc)), Some((p, v))) if v < *fc => self.centre = Some((p, v)),
            (Some(_), _) => {
                self.step /= 2.0;
                if self.step < self.min_step {
                    self.centre = None;
                }
            }
        }
        Ok(())
    }
}

/// Which surrogate a [`SurrogateSearch`] fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurrogateKind {
    /// Gaussian process, infill by maximum log expected improvement (EGO), batches by kriging believer.
    Gp,
    /// Cubic RBF, infill by the metric stochastic response surface (weighted surrogate value and
    /// distance to the data over random candidates, weights cycling 0.3 → 0.95).
    Rbf,
}

/// Design of experiments, then one surrogate fit and `batch` infill points per iteration.
///
/// # Reference
/// Jones, Schonlau & Welch (1998) (EGO); Ament et al. (2023) (log EI); Ginsbourger, Le Riche &
/// Carraro (2010), Kriging is well-suited to parallelize optimization (kriging believer);
/// Regis & Shoemaker (2007), INFORMS J. Comput. 19 (metric stochastic response surface).
#[derive(Debug)]
pub struct SurrogateSearch {
    kind: SurrogateKind,
    rng: StdRng,
    /// Points of the initial maximin Latin hypercube [4·d + 4].
    pub doe_size: usize,
    /// Infill points per iteration [1].
    pub batch: usize,
    /// The GP fits' hyperparameter search [defaults, with [`Interactions::Differences`] on a space
    /// of relative phases].
    pub gp_options: GpOptions,
    /// Nelder–Mead starts of the EI search, from the best of a random candidate set [8].
    pub infill_starts: usize,
    /// Output warping: the surrogate models exp((y − y_min)/scale), a monotone map with the same
    /// minimisers [None]. For levels in dB, scale 10/ln 10 models the power ratio, which stays
    /// smooth where the level dives into a cancellation notch.
    pub warp_scale: Option<f64>,
    /// Every k-th GP infill point minimises the predicted mean rather than maximising EI [None].
    pub exploit_every: Option<usize>,
    /// With an objective that has components and one point per iteration, the GP models every
    /// component ([`ComponentModel`]) and maximises the composite expected improvement [true].
    pub composite: bool,
    /// Outputs told so far, with their points (successful evaluations only, in order).
    data: Vec<(Vec<f64>, Outputs)>,
    warm_components: Option<Hyper>,
    warm: Option<Hyper>,
    warnings: Vec<String>,
    cycle: usize,
    started: bool,
}

impl SurrogateSearch {
    /// A `kind` search on `space` seeded by `seed` with `batch` infill points per iteration (at
    /// least 1), every other setting at its default.
    pub fn new(kind: SurrogateKind, space: &Space, seed: u64, batch: usize) -> SurrogateSearch {
        SurrogateSearch {
            kind,
            rng: StdRng::seed_from_u64(seed),
            doe_size: default_size(space.dim()),
            batch: batch.max(1),
            gp_options: GpOptions {
                interactions: if space.is_relative() { Interactions::Differences } else { Interactions::Pairs },
                ..GpOptions::default()
            },
            infill_starts: 8,
            warp_scale: None,
            exploit_every: None,
            composite: true,
            data: Vec::new(),
            warm_components: None,
            warm: None,
            warnings: Vec::new(),
            cycle: 0,
            started: false,
        }
    }

    /// Goes straight to the infill: the points told are another search's design.
    pub fn skip_design(&mut self) {
        self.started = true;
    }

    /// Random candidates: uniform, and Gaussian perturbations (σ = 5 % of a period) of the best points.
    fn candidates(&mut self, space: &Space, x: &[Vec<f64>], y: &[f64], count: usize) -> Vec<Vec<f64>> {
        let mut order: Vec<usize> = (0..y.len()).collect();
        order.sort_by(|&a, &b| y[a].total_cmp(&y[b]));
        let mut out: Vec<Vec<f64>> = (0..count).map(|_| space.random_point(&mut self.rng)).collect();
        for &i in order.iter().take(3) {
            for _ in 0..count / 4 {
                let mut p = x[i].clone();
                for (v, period) in p.iter_mut().zip(space.periods()) {
                    *v += 0.05 * period * super::robust::gaussian(&mut self.rng);
                }
                space.wrap(&mut p);
                out.push(p);
            }
        }
        out
    }

    fn gp_infill(&mut self, space: &Space, x: &[Vec<f64>], y: &[f64], q: usize) -> Result<Vec<Vec<f64>>, OptimError> {
        let mut gp = Gp::fit(space, x, y, &self.gp_options, self.warm.as_ref(), &mut self.rng)?;
        let hyper = gp.hyperparameters().clone();
        self.warm = Some(hyper.clone());
        let (mut xs, mut ys) = (x.to_vec(), y.to_vec());
        let mut chosen = Vec::with_capacity(q);
        for _ in 0..q {
            let best = ys.iter().copied().fold(f64::INFINITY, f64::min);
            let candidates = self.candidates(space, &xs, &ys, 100 * space.dim());
            // every `exploit_every`-th infill minimises the predicted mean instead (Sóbester, Leary &
            // Keane 2005: EI alone refines a found basin slowly)
            let exploit = self.exploit_every.is_some_and(|k| self.cycle % k == k - 1);
            let score = |p: &[f64]| {
                let (m, s) = gp.predict(p);
                if exploit { -m } else { log_expected_improvement(m, s, best) }
            };
            let pick = maximise(space, &candidates, &score, &xs, self.infill_starts, 1e-9);
            let point = match pick {
                Some((_, p)) => p,
                None => self.farthest(space, &xs),
            };
            // kriging believer: the process believes its own mean at the chosen point
            if chosen.len() + 1 < q {
                xs.push(point.clone());
                ys.push(gp.predict(&point).0);
                gp = Gp::with_hyperparameters(space, &xs, &ys, &hyper)?;
            }
            chosen.push(point);
            self.cycle += 1;
        }
        Ok(chosen)
    }

    /// One point maximising the composite expected improvement of the component processes (the
    /// predicted mean level where no improvement is expected anywhere). `y` ranks the told points
    /// for the candidate set.
    ///
    /// With constraints, each constraint's components get processes of their own on the
    /// objective's hyperparameters and the score is the expected improvement over the lowest
    /// feasible level times every constraint's probability of holding (Schonlau, Welch & Jones
    /// 1998); before any point is feasible, the probability alone. With a second objective the
    /// score is the expected hypervolume improvement of the pair over the non-dominated told
    /// points ([`super::pareto`]), each objective's level at its 8 Gauss–Hermite nodes (64
    /// combinations, the two objectives' errors independent), times the probability of
    /// feasibility.
    fn composite_infill(&mut self, space: &Space, y: &[f64]) -> Result<Vec<f64>, OptimError> {
        let x: Vec<Vec<f64>> = self.data.iter().map(|(p, _)| p.clone()).collect();
        let column =
            |f: &dyn Fn(&Outputs) -> Vec<f64>| -> Vec<Vec<f64>> { self.data.iter().map(|(_, o)| f(o)).collect() };
        let c = column(&|o| o.components.clone());
        let options = GpOptions { isotropic: true, ..self.gp_options };
        let model = ComponentModel::fit(space, &x, &c, &options, self.warm_components.as_ref(), 24)?;
        let hyper = model.hyperparameters().clone();
        self.warm_components = Some(hyper.clone());
        let outputs = &self.data[0].1;
        let mut constraint_models = Vec::new();
        for j in 0..outputs.constraints.len() {
            let cj = column(&|o| o.constraints[j].clone());
            if !cj[0].is_empty() {
                constraint_models.push(ComponentModel::with_hyperparameters(space, &x, &cj, &hyper)?);
            }
        }
        let feasible: Vec<bool> = self.data.iter().map(|(_, o)| o.constraint_db().iter().all(|m| *m <= 0.0)).collect();
        // the second objective's processes on the first's hyperparameters too: one correlation
        // vector per candidate serves every model
        let second = match outputs.objectives.first() {
            Some((_, c2)) if !c2.is_empty() => {
                let c2 = column(&|o| o.objectives[0].1.clone());
                let m2 = ComponentModel::with_hyperparameters(space, &x, &c2, &hyper)?;
                Some((m2, c2))
            }
            _ => None,
        };
        let pof_at = |at: &Shared| constraint_models.iter().map(|m| m.probability_within_limit_at(at)).product::<f64>();
        let pof = |p: &[f64]| pof_at(&model.shared(p));
        let candidates = self.candidates(space, &x, y, 100 * space.dim());
        let search =
            |score: &(dyn Fn(&[f64]) -> f64 + Sync)| maximise(space, &candidates, score, &x, self.infill_starts, 1e-12);
        let levels: Vec<f64> = c.iter().map(|ci| model.level_of(ci)).collect();
        let pick = match &second {
            Some((m2, c2)) => {
                let pairs: Vec<(f64, f64)> = levels
                    .iter()
                    .zip(c2)
                    .zip(&feasible)
                    .filter(|(_, f)| **f)
                    .map(|((l1, ci), _)| (*l1, m2.level_of(ci)))
                    .collect();
                let all2: Vec<f64> = c2.iter().map(|ci| m2.level_of(ci)).collect();
                let reference = (
                    levels.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                    all2.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                );
                let front = super::pareto::front(&pairs);
                let weights = super::composite::node_weights();
                let ehvi = |p: &[f64]| {
                    let at = model.shared(p);
                    let (a, b) = (model.node_levels_at(&at), m2.node_levels_at(&at));
                    let mut sum = 0.0;
                    for (la, wa) in a.iter().zip(&weights) {
                        for (lb, wb) in b.iter().zip(&weights) {
                            sum += wa * wb * super::pareto::improvement(&front, (*la, *lb), reference);
                        }
                    }
                    if sum > 0.0 { sum * pof_at(&at) } else { 0.0 }
                };
                match search(&ehvi) {
                    Some((v, p)) if v > 0.0 => Some(p),
                    _ => None,
                }
            }
            None => {
                let best =
                    levels.iter().zip(&feasible).filter(|(_, f)| **f).map(|(l, _)| *l).fold(f64::INFINITY, f64::min);
                let scored = if constraint_models.is_empty() {
                    search(&|p| model.expected_improvement(p))
                } else if best.is_finite() {
                    search(&|p| {
                        let at = model.shared(p);
                        let ei = model.expected_improvement_below_at(&at, best);
                        if ei > 0.0 { ei * pof_at(&at) } else { 0.0 }
                    })
                } else {
                    search(&pof)
                };
                match scored {
                    Some((v, p)) if v > 0.0 => Some(p),
                    // no improvement expected anywhere: the lowest predicted level among the
                    // points likely feasible
                    _ => search(&|p| -model.mean_level(p) - 100.0 * (0.5 - pof(p)).max(0.0)).map(|(_, p)| p),
                }
            }
        };
        Ok(pick.unwrap_or_else(|| self.farthest(space, &x)))
    }

    fn rbf_infill(&mut self, space: &Space, x: &[Vec<f64>], y: &[f64], q: usize) -> Result<Vec<Vec<f64>>, OptimError> {
        const WEIGHTS: [f64; 4] = [0.3, 0.5, 0.8, 0.95];
        let s = Rbf::fit(space, x, y)?;
        let mut taken: Vec<Vec<f64>> = x.to_vec();
        let mut chosen = Vec::with_capacity(q);
        for _ in 0..q {
            let w = WEIGHTS[self.cycle % WEIGHTS.len()];
            self.cycle += 1;
            let candidates = self.candidates(space, x, y, 200 * space.dim());
            let values: Vec<f64> = candidates.iter().map(|p| s.predict(p)).collect();
            let dists: Vec<f64> = candidates
                .iter()
                .map(|p| taken.iter().map(|t| space.distance_sq(t, p)).fold(f64::INFINITY, f64::min).sqrt())
                .collect();
            let range = |v: &[f64]| {
                let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                (lo, (hi - lo).max(1e-300))
            };
            let ((vl, vr), (dl, dr)) = (range(&values), range(&dists));
            let best = (0..candidates.len()).filter(|&i| dists[i] > 1e-6).min_by(|&a, &b| {
                let score = |i: usize| w * (values[i] - vl) / vr + (1.0 - w) * (1.0 - (dists[i] - dl) / dr);
                score(a).total_cmp(&score(b))
            });
            let point = match best {
                Some(i) => candidates[i].clone(),
                None => self.farthest(space, &taken),
            };
            taken.push(point.clone());
            chosen.push(point);
        }
        Ok(chosen)
    }

    /// The random candidate farthest from every point so far (exploration fallback).
    fn farthest(&mut self, space: &Space, taken: &[Vec<f64>]) -> Vec<f64> {
        (0..200)
            .map(|_| space.random_point(&mut self.rng))
            .map(|p| (taken.iter().map(|t| space.distance_sq(t, &p)).fold(f64::INFINITY, f64::min), p))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, p)| p)
            .expect("200 candidates")
    }
}

impl Optimizer for SurrogateSearch {
    fn ask(&mut self, space: &Space, history: &[Record], max: usize) -> Result<Vec<Vec<f64>>, OptimError> {
        if !self.started {
            self.started = true;
            let design = maximin_latin_hypercube(self.doe_size, space.dim(), 50, &mut self.rng);
            return Ok(design.iter().map(|u| space.from_unit(u)).collect());
        }
        let (x, mut y) = successes(history);
        if let Some(scale) = self.warp_scale {
            let low = y.iter().copied().fold(f64::INFINITY, f64::min);
            y.iter_mut().for_each(|v| *v = ((*v - low) / scale).min(700.0).exp());
        }
        let q = self.batch.min(max);
        let needed = match self.kind {
            SurrogateKind::Gp => 3,
            SurrogateKind::Rbf => 2 * space.dim() + 2,
        };
        if x.len() < needed {
            return Ok((0..q).map(|_| space.random_point(&mut self.rng)).collect());
        }
        let composite = self.kind == SurrogateKind::Gp
            && self.composite
            && q == 1
            && self.data.len() == x.len()
            && self.data.first().is_some_and(|(_, o)| !o.components.is_empty());
        let infill = match self.kind {
            // the candidates only rank the values, which the warping keeps in order
            SurrogateKind::Gp if composite => self.composite_infill(space, &y).map(|p| vec![p]),
            SurrogateKind::Gp => self.gp_infill(space, &x, &y, q),
            SurrogateKind::Rbf => self.rbf_infill(space, &x, &y, q),
        };
        match infill {
            // a surrogate that cannot be fitted (coincident points, singular system) costs one
            // exploratory iteration, not the run
            Err(OptimError::Surrogate(why)) => {
                self.warnings.push(format!("after {} evaluations: {why}; explored instead", history.len()));
                Ok(vec![self.farthest(space, &x)])
            }
            other => other,
        }
    }

    fn wants_components(&self) -> bool {
        self.kind == SurrogateKind::Gp && self.composite
    }

    fn tell_outputs(&mut self, points: &[Vec<f64>], outputs: &[Option<Outputs>]) {
        for (p, o) in points.iter().zip(outputs) {
            if let Some(o) = o {
                self.data.push((p.clone(), o.clone()));
            }
        }
    }

    fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }
}
