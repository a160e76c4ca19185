//! The `gp_harmonics` search: a Gaussian process on the sound itself rather than on its level.
//!
//! Each observer's order-n harmonic is, for rotors that superpose, p(ΔΨ) = Σ_k P_k e^{i·n·ΔΨ_k}:
//! linear in the rotors' phase factors with N unknown coefficients. A process on it with the
//! linear kernel k(ΔΨ, ΔΨ′) = Σ_k e^{i·n·(ΔΨ_k − ΔΨ′_k)} (complex coefficients a priori
//! independent, one variance per observer and order; a nugget 1e-10 of the Gram matrix's trace)
//! has as posterior mean the regularised least-squares fit of the told harmonics: once N points
//! are told it is the superposition itself, whatever N, where a process on each observer's mean
//! square (`gp`) spans all N² pairwise differences and in 7–17 dimensions does not resolve them
//! from 15·(N−1) points. The sector objective of the posterior mean is an evaluator like any other
//! ([`PhaseEvaluator::with_harmonics`]), minimised by multi-start L-BFGS on its analytic gradient,
//! every other descent from a kick of the best point so far (basin hopping), in independent
//! chains run in parallel; each infill proposes the lowest descent end not yet evaluated.
//!
//! The process is checked on every point before it learns it: its prediction of the point's
//! harmonics against the evaluation, relative in mean square. Above [`LINEAR_TOLERANCE`] (rotors
//! that interact, a model that is not a superposition) the data are not phase-linear, a warning
//! says so, and the per-observer composite GP of [`SurrogateSearch`] takes over with every point
//! told so far.
//!
//! # Reference
//! Rasmussen & Williams (2006), *Gaussian Processes for Machine Learning*, §2.1 (the weight-space
//! view: the linear kernel's posterior mean is ridge regression); Astudillo & Frazier (2019)
//! (composite objectives: model the inner function, compose the known outer one).

use super::evaluator::{PhaseEvaluator, SectorMetric};
use super::objective::{MetricObjective, SectorObjective};
use crate::optim::doe::maximin_latin_hypercube;
use crate::optim::{
    Driver, LbfgsSearch, OptimError, Optimizer, Outputs, Record, Space, StopRules, SurrogateKind, SurrogateSearch,
};
use nalgebra::DMatrix;
use rand::{SeedableRng, rngs::StdRng};
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;

/// Largest relative mean-square error of a predicted point for the data to count as phase-linear:
/// far above the f32 rounding of the fast model's harmonics (about 1e-13), far below any
/// interaction worth modelling (a 0.01 dB change is 2e-3).
pub const LINEAR_TOLERANCE: f64 = 1e-6;
/// Ridge nugget relative to the Gram matrix's mean diagonal.
const NUGGET: f64 = 1e-10;

/// Multi-start search of a sector metric through a process on its observers' harmonics (see the
/// module documentation).
#[derive(Debug)]
pub struct HarmonicSearch {
    /// The sector's evaluator: its rotors, observers, orders and weights shape the model.
    template: PhaseEvaluator,
    metric: SectorMetric,
    seed: u64,
    rng: StdRng,
    /// Points of the initial maximin Latin hypercube [N + 1: one more than the unknowns of each
    /// harmonic, so the last is already predicted].
    pub doe_size: usize,
    /// L-BFGS evaluations of the fitted model at the first infill, when it first becomes exact,
    /// per chain [40 000].
    pub first_inner_budget: usize,
    /// L-BFGS evaluations of the fitted model at every later infill, per chain: a few more
    /// descents each [500].
    pub inner_budget: usize,
    /// A descent on the model ends when a step gains less than this [1e-9 dB].
    pub inner_tolerance_db: f64,
    /// The inner search's kicks, as a fraction of the period ([`LbfgsSearch::kick`]): every other
    /// descent starts from the lowest point told so far (or the infill's lowest end) moved by
    /// N(0, (0.2·period)²) per phase [0.2]. ring18 starboard, 20 seeds, one chain: 15/20 within
    /// 0.5 dB of the reference with 0.2 and a first budget of 40 000, 6/20 with 0.1 and 10 000
    /// (docs/validation.md, "Eight to eighteen rotors").
    pub inner_kick: Option<f64>,
    /// Independent inner searches per infill, each with the inner budgets and its own seed, run
    /// in parallel; their ends are pooled, so the proposal does not depend on the threads [2]. The
    /// deepest basins of 17 phases are rare: ring18 starboard 20/20 with two chains, 15/20 with one.
    pub inner_chains: usize,
    started: bool,
    /// Per order: Σ conj(f)fᵀ over the told points, N × N.
    gram: Vec<DMatrix<Complex64>>,
    /// Per order: Σ conj(f)·yᵀ, N × observers.
    cross: Vec<DMatrix<Complex64>>,
    /// Per order: the posterior mean's coefficients, N × observers (once N points are told).
    coefficients: Option<Vec<DMatrix<Complex64>>>,
    told: Vec<Vec<f64>>,
    /// The worst relative prediction error so far and the evaluation it was at.
    worst_error: Option<(f64, usize)>,
    linear: bool,
    fallback: SurrogateSearch,
    infills: usize,
    warnings: Vec<String>,
}

impl HarmonicSearch {
    /// A search of `metric` over the relative phases of `evaluator`'s rotors (a sector's), seeded
    /// by `seed`; `warp_scale` is the fallback GP's output warping.
    pub fn new(
        evaluator: &PhaseEvaluator,
        metric: SectorMetric,
        seed: u64,
        warp_scale: Option<f64>,
    ) -> Result<HarmonicSearch, OptimError> {
        let space = SectorObjective { evaluator }.space()?;
        let mut fallback = SurrogateSearch::new(SurrogateKind::Gp, &space, seed, 1);
        fallback.warp_scale = warp_scale;
        fallback.skip_design();
        let (n, orders, observers) = (evaluator.rotors(), evaluator.orders().len(), evaluator.observers());
        Ok(HarmonicSearch {
            template: evaluator.clone(),
            metric,
            seed,
            rng: StdRng::seed_from_u64(seed),
            doe_size: n + 1,
            first_inner_budget: 40_000,
            inner_budget: 500,
            inner_tolerance_db: 1e-9,
            inner_kick: Some(0.2),
            inner_chains: 2,
            started: false,
            gram: vec![DMatrix::zeros(n, n); orders],
            cross: vec![DMatrix::zeros(n, observers); orders],
            coefficients: None,
            told: Vec::new(),
            worst_error: None,
            linear: true,
            fallback,
            infills: 0,
            warnings: Vec::new(),
        })
    }

    /// Whether every point told so far was predicted within [`LINEAR_TOLERANCE`].
    pub fn is_linear(&self) -> bool {
        self.linear
    }

    /// The worst relative prediction error of a told point and its evaluation number.
    pub fn worst_prediction_error(&self) -> Option<(f64, usize)> {
        self.worst_error
    }

    /// Phase factors e^{i·n_m·(ΔΨ_k − ΔΨ_1)} at relative phases `x`, per order index m.
    fn features(&self, x: &[f64]) -> Vec<Vec<Complex64>> {
        let phases = SectorObjective::phases(x);
        let factor = |n: f64| phases.iter().map(|&p| Complex64::from_polar(1.0, (n * p).rem_euclid(TAU))).collect();
        self.template.orders().iter().map(|&n| factor(n as f64)).collect()
    }

    /// Relative mean-square error of the current posterior mean at features `f` against `harmonics`.
    fn prediction_error(coefficients: &[DMatrix<Complex64>], f: &[Vec<Complex64>], harmonics: &[Complex64]) -> f64 {
        let orders = f.len();
        let (mut error, mut total) = (0.0, 0.0);
        for (w, (m, f)) in coefficients.iter().zip(f.iter().enumerate()) {
            for i in 0..w.ncols() {
                let predicted: Complex64 = (0..f.len()).map(|k| f[k] * w[(k, i)]).sum();
                let y = harmonics[i * orders + m];
                error += (y - predicted).norm_sqr();
                total += y.norm_sqr();
            }
        }
        error / total.max(f64::MIN_POSITIVE)
    }

    fn learn(&mut self, x: &[f64], features: &[Vec<Complex64>], harmonics: &[Complex64]) {
        let orders = features.len();
        for (m, f) in features.iter().enumerate() {
            let g = &mut self.gram[m];
            for (a, fa) in f.iter().enumerate() {
                for (b, fb) in f.iter().enumerate() {
                    g[(a, b)] += fa.conj() * fb;
                }
            }
            let c = &mut self.cross[m];
            for i in 0..self.template.observers() {
                let y = harmonics[i * orders + m];
                for (a, fa) in f.iter().enumerate() {
                    c[(a, i)] += fa.conj() * y;
                }
            }
        }
        self.told.push(x.to_vec());
        self.coefficients = if self.told.len() >= self.template.rotors() { self.solve() } else { None };
    }

    /// (A + λI)⁻¹B per order, λ the nugget times A's mean diagonal.
    fn solve(&self) -> Option<Vec<DMatrix<Complex64>>> {
        self.gram
            .iter()
            .zip(&self.cross)
            .map(|(a, b)| {
                let n = a.nrows();
                let lambda = NUGGET * (a.trace().re / n as f64).max(f64::MIN_POSITIVE);
                let regularised = a + DMatrix::<Complex64>::identity(n, n) * Complex64::new(lambda, 0.0);
                regularised.cholesky().map(|c| c.solve(b))
            })
            .collect()
    }

    /// The lowest descent end of the posterior mean not yet evaluated (a uniform point if every
    /// end was); kicks start from `best`, the lowest point told.
    fn infill(
        &mut self,
        space: &Space,
        coefficients: &[DMatrix<Complex64>],
        best: Option<(&[f64], f64)>,
    ) -> Result<Vec<f64>, OptimError> {
        let model = self.template.with_harmonics(|m, k, i| coefficients[m][(k, i)]);
        let objective = MetricObjective { evaluator: &model, metric: self.metric };
        let budget = if self.infills == 0 { self.first_inner_budget } else { self.inner_budget };
        // independent chains, each its own seed: the same ends whatever the threads
        let chains: Vec<LbfgsSearch> = (0..self.inner_chains.max(1) as u64)
            .into_par_iter()
            .map(|chain| {
                let mut inner = LbfgsSearch::new(self.seed ^ (0x5eed_0000 + self.infills as u64) ^ (chain << 40));
                inner.value_tolerance = self.inner_tolerance_db;
                inner.kick = self.inner_kick;
                if let (Some(_), Some((x, v))) = (self.inner_kick, best) {
                    inner.add_end(x.to_vec(), v);
                }
                Driver::new(space.clone(), StopRules::budget(budget)).run(&objective, &mut inner, &mut |_| {})?;
                Ok(inner)
            })
            .collect::<Result<_, OptimError>>()?;
        self.infills += 1;
        let mut ends: Vec<(Vec<f64>, f64)> = chains
            .iter()
            .flat_map(|inner| inner.ends())
            .map(|(x, v)| {
                let mut w = x.clone();
                space.wrap(&mut w);
                (w, *v)
            })
            .collect();
        ends.sort_by(|a, b| a.1.total_cmp(&b.1));
        let fresh = ends.into_iter().find(|(p, _)| self.told.iter().all(|q| space.distance_sq(q, p) > 1e-12));
        Ok(fresh.map_or_else(|| space.random_point(&mut self.rng), |(p, _)| p))
    }
}

impl Optimizer for HarmonicSearch {
    fn ask(&mut self, space: &Space, history: &[Record], max: usize) -> Result<Vec<Vec<f64>>, OptimError> {
        if !self.started {
            self.started = true;
            let design = maximin_latin_hypercube(self.doe_size, space.dim(), 50, &mut self.rng);
            return Ok(design.iter().map(|u| space.from_unit(u)).collect());
        }
        if !self.linear {
            return self.fallback.ask(space, history, max);
        }
        let best = history
            .iter()
            .filter_map(|r| r.value.as_ref().ok().map(|v| (r.point.as_slice(), *v)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match self.coefficients.take() {
            Some(c) => {
                let point = self.infill(space, &c, best);
                self.coefficients = Some(c);
                Ok(vec![point?])
            }
            // fewer successful points than unknowns: explore
            None => Ok(vec![space.random_point(&mut self.rng)]),
        }
    }

    fn tell(&mut self, space: &Space, points: &[Vec<f64>], values: &[Option<f64>]) -> Result<(), OptimError> {
        self.fallback.tell(space, points, values)
    }

    fn wants_harmonics(&self) -> bool {
        true
    }

    fn wants_components(&self) -> bool {
        true
    }

    fn tell_outputs(&mut self, points: &[Vec<f64>], outputs: &[Option<Outputs>]) {
        // the fallback models the components: it keeps no harmonics (179 kB a point at 18 rotors)
        let stripped: Vec<Option<Outputs>> =
            outputs.iter().map(|o| o.as_ref().map(|o| Outputs { harmonics: Vec::new(), ..o.clone() })).collect();
        self.fallback.tell_outputs(points, &stripped);
        for (x, o) in points.iter().zip(outputs) {
            if !self.linear {
                break;
            }
            let Some(o) = o else { continue };
            let features = self.features(x);
            if let Some(c) = &self.coefficients {
                let error = HarmonicSearch::prediction_error(c, &features, &o.harmonics);
                let evaluation = self.told.len() + 1;
                if self.worst_error.is_none_or(|(w, _)| error > w) {
                    self.worst_error = Some((error, evaluation));
                }
                if error.is_nan() || error > LINEAR_TOLERANCE {
                    self.linear = false;
                    self.warnings.push(format!(
                        "evaluation {evaluation}: the harmonics are not linear in the rotors' phase factors (relative \
                         prediction error {error:.2e} > {LINEAR_TOLERANCE:.0e}); the per-observer composite GP takes over"
                    ));
                    continue;
                }
            }
            self.learn(x, &features, &o.harmonics);
        }
    }

    fn take_warnings(&mut self) -> Vec<String> {
        let mut w = std::mem::take(&mut self.warnings);
        w.extend(self.fallback.take_warnings());
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::{Method, Objective, ObjectiveError};
    use crate::phasing::RotorField;
    use rand::RngExt;

    /// `rotors` two-bladed rotors with 8 BPF orders (amplitudes falling as 1/m, random phases) at
    /// 40 observers.
    fn synthetic(rotors: usize, seed: u64) -> PhaseEvaluator {
        let mut rng = StdRng::seed_from_u64(seed);
        let orders: Vec<usize> = (1..=8).map(|m| 2 * m).collect();
        let fields: Vec<RotorField> = (0..rotors)
            .map(|_| RotorField {
                grid_name: "synthetic".into(),
                blades: 2,
                fundamental_hz: 40.0,
                harmonics: (0..40 * orders.len())
                    .map(|j| {
                        Complex64::from_polar(
                            rng.random_range(0.5..1.0) / (1 + j % 8) as f64,
                            rng.random_range(0.0..TAU),
                        )
                    })
                    .collect(),
                orders: orders.clone(),
                observers: 40,
                truncation_loss: 0.0,
            })
            .collect();
        PhaseEvaluator::new(&fields).unwrap()
    }

    fn reference(e: &PhaseEvaluator) -> f64 {
        let obj = SectorObjective { evaluator: e };
        let mut lbfgs = Method::Lbfgs.optimizer(&obj.space().unwrap(), 0, 1, None).unwrap();
        let out = Driver::new(obj.space().unwrap(), StopRules::budget(40_000)).run(&obj, lbfgs.as_mut(), &mut |_| {});
        out.unwrap().best_value.unwrap()
    }

    /// Nine rotors (8 phases): after its N + 1 design points the process predicts every later
    /// point's harmonics to 1e-9 (relative mean square; f32 harmonics), and in 15·8 = 120
    /// evaluations it ends within 0.05 dB of a 40 000-evaluation L-BFGS multi-start, for three
    /// seeds.
    #[test]
    fn learns_a_superposition_and_finds_its_optimum() {
        let e = synthetic(9, 3);
        let r = reference(&e);
        let obj = SectorObjective { evaluator: &e };
        for seed in 0..3 {
            let mut search = HarmonicSearch::new(&e, SectorMetric::Mean, seed, None).unwrap();
            let out = Driver::new(obj.space().unwrap(), StopRules::budget(120)).run(&obj, &mut search, &mut |_| {});
            let out = out.unwrap();
            let (error, _) = search.worst_prediction_error().unwrap();
            assert!(search.is_linear() && error < 1e-9, "seed {seed}: prediction error {error}");
            let gap = out.best_value.unwrap() - r;
            assert!(gap < 0.05, "seed {seed}: {gap} dB above the reference {r}");
            assert!(out.warnings.is_empty(), "{:?}", out.warnings);
        }
    }

    /// A sector objective whose harmonics all scale with 1 + 0.3·cos(2π·x_1/P): not linear in the
    /// phase factors.
    struct Modulated<'a> {
        evaluator: &'a PhaseEvaluator,
    }

    impl Modulated<'_> {
        fn scale(x: &[f64]) -> f64 {
            1.0 + 0.3 * (2.0 * x[0]).cos()
        }
    }

    impl Objective for Modulated<'_> {
        fn dim(&self) -> usize {
            self.evaluator.rotors() - 1
        }

        fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
            let v = SectorObjective { evaluator: self.evaluator }.evaluate(x)?;
            Ok(v + 20.0 * Modulated::scale(x).log10())
        }

        fn has_components(&self) -> bool {
            true
        }

        fn has_harmonics(&self) -> bool {
            true
        }

        fn evaluate_batch_harmonics(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Outputs), ObjectiveError>> {
            let inner = SectorObjective { evaluator: self.evaluator }.evaluate_batch_harmonics(points);
            inner
                .into_iter()
                .zip(points)
                .map(|(r, x)| {
                    let (v, o) = r?;
                    let s = Modulated::scale(x);
                    Ok((
                        v + 20.0 * s.log10(),
                        Outputs {
                            components: o.components.iter().map(|c| c * s * s).collect(),
                            harmonics: o.harmonics.iter().map(|h| h * s).collect(),
                            ..Outputs::default()
                        },
                    ))
                })
                .collect()
        }
    }

    /// Where the harmonics are not phase-linear the first predicted point shows it, a warning
    /// says so, and the composite GP carries the search to its budget.
    #[test]
    fn hands_over_where_the_data_are_not_linear() {
        let e = synthetic(4, 5);
        let obj = Modulated { evaluator: &e };
        let mut search = HarmonicSearch::new(&e, SectorMetric::Mean, 0, None).unwrap();
        let space = SectorObjective { evaluator: &e }.space().unwrap();
        let out = Driver::new(space, StopRules::budget(30)).run(&obj, &mut search, &mut |_| {}).unwrap();
        assert!(!search.is_linear());
        let (error, evaluation) = search.worst_prediction_error().unwrap();
        assert!(error > 1e-3 && evaluation == 5, "{error} at {evaluation}");
        assert_eq!(out.history.len(), 30);
        assert!(out.warnings.iter().any(|w| w.contains("not linear")), "{:?}", out.warnings);
    }
}
