//! The sector objective as an `optim::Objective`: the variables are the N − 1 relative phases
//! ΔΨ_2..ΔΨ_N [rad] (rotor 1 the reference at 0), each periodic with period 2π/B (SPEC §6).

use super::evaluator::BATCH;
use super::{PhaseEvaluator, PhasingError, Scratch, SectorMetric};
use crate::optim::{Objective, ObjectiveError, OptimError, Outputs, Space};
use rayon::prelude::*;

/// Mean sector OASPL [dB] of a phase vector, evaluated in parallel over a batch.
#[derive(Debug, Clone, Copy)]
pub struct SectorObjective<'a> {
    /// Fields of the observers averaged over (an evaluator restricted to the sector's).
    pub evaluator: &'a PhaseEvaluator,
}

impl SectorObjective<'_> {
    /// The search space: N − 1 phases of period 2π/B relative to rotor 1's (the mean squares are
    /// sums over harmonics of |Σ_k P_k e^{inΔΨ_k}|², functions of the pairwise differences);
    /// `NoVariables` for a single rotor.
    pub fn space(&self) -> Result<Space, OptimError> {
        Space::relative_phases(self.evaluator.rotors() - 1, std::f64::consts::TAU / self.evaluator.blades() as f64)
    }

    /// The full phase vector [rad] of relative phases `x`: rotor 1 at 0.
    pub fn phases(x: &[f64]) -> Vec<f64> {
        std::iter::once(0.0).chain(x.iter().copied()).collect()
    }
}

impl<'a> SectorObjective<'a> {
    /// The same objective as a [`MetricObjective`] on the mean.
    fn metric(&self) -> MetricObjective<'a> {
        MetricObjective { evaluator: self.evaluator, metric: SectorMetric::Mean }
    }
}

impl Objective for SectorObjective<'_> {
    fn dim(&self) -> usize {
        self.evaluator.rotors() - 1
    }

    fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
        self.metric().evaluate(x)
    }

    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Result<f64, ObjectiveError>> {
        self.metric().evaluate_batch(points)
    }

    // the objective is mean 10·log10(p²/p_ref²) over observers: the mean squares are its components
    fn has_components(&self) -> bool {
        true
    }

    fn evaluate_batch_components(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.metric().evaluate_batch_components(points)
    }

    fn has_gradient(&self) -> bool {
        true
    }

    fn evaluate_batch_gradients(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.metric().evaluate_batch_gradients(points)
    }

    fn has_harmonics(&self) -> bool {
        true
    }

    fn evaluate_batch_harmonics(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Outputs), ObjectiveError>> {
        self.metric().evaluate_batch_harmonics(points)
    }
}

/// The sector objective over all N phases (rotor 1 included), for perturbing every rotor's phase
/// independently; a common shift changes nothing (SPEC §1).
#[derive(Debug, Clone, Copy)]
pub struct AllPhasesObjective<'a> {
    /// Fields of the observers averaged over (an evaluator restricted to the sector's).
    pub evaluator: &'a PhaseEvaluator,
}

impl AllPhasesObjective<'_> {
    /// N phases of period 2π/B.
    pub fn space(&self) -> Result<Space, OptimError> {
        Space::uniform(self.evaluator.rotors(), std::f64::consts::TAU / self.evaluator.blades() as f64)
    }
}

impl Objective for AllPhasesObjective<'_> {
    fn dim(&self) -> usize {
        self.evaluator.rotors()
    }

    fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
        self.evaluator.mean_level_db(x, &mut Scratch::default()).map_err(|e| ObjectiveError(e.to_string()))
    }

    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Result<f64, ObjectiveError>> {
        points
            .par_iter()
            .map_init(Scratch::default, |scratch, x| {
                self.evaluator.mean_level_db(x, scratch).map_err(|e| ObjectiveError(e.to_string()))
            })
            .collect()
    }
}

/// Any [`SectorMetric`] of the sector as an objective over the N − 1 relative phases; with
/// `Mean` it is [`SectorObjective`] exactly. The means of levels hand out their weighted mean
/// squares as components; the soft maximum has none.
#[derive(Debug, Clone, Copy)]
pub struct MetricObjective<'a> {
    /// Fields of the observers summarised (an evaluator restricted to the sector's).
    pub evaluator: &'a PhaseEvaluator,
    /// What is minimised.
    pub metric: SectorMetric,
}

impl MetricObjective<'_> {
    /// `value` at the phases of every point, in parallel; each value depends on its point alone
    /// and the output keeps the input order.
    fn batch<T: Send>(
        &self,
        points: &[Vec<f64>],
        value: impl Fn(&[f64], &mut Scratch) -> Result<T, PhasingError> + Sync,
    ) -> Vec<Result<T, ObjectiveError>> {
        points
            .par_iter()
            .map_init(Scratch::default, |scratch, x| {
                value(&SectorObjective::phases(x), scratch).map_err(|e| ObjectiveError(e.to_string()))
            })
            .collect()
    }
}

impl Objective for MetricObjective<'_> {
    fn dim(&self) -> usize {
        self.evaluator.rotors() - 1
    }

    fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
        self.evaluator
            .metric_db(&SectorObjective::phases(x), self.metric, &mut Scratch::default())
            .map_err(|e| ObjectiveError(e.to_string()))
    }

    // in parallel over groups of phase vectors sharing a sweep, each value equal bit for bit to
    // its point's alone; a group with a bad point is evaluated point by point, so only that
    // point fails
    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Result<f64, ObjectiveError>> {
        points
            .par_chunks(BATCH)
            .map_init(Scratch::default, |scratch, group| {
                let phases: Vec<Vec<f64>> = group.iter().map(|x| SectorObjective::phases(x)).collect();
                match self.evaluator.metric_db_batch(&phases, self.metric, scratch) {
                    Ok(values) => values.into_iter().map(Ok).collect(),
                    Err(_) => phases
                        .iter()
                        .map(|p| {
                            self.evaluator.metric_db(p, self.metric, scratch).map_err(|e| ObjectiveError(e.to_string()))
                        })
                        .collect::<Vec<_>>(),
                }
            })
            .flatten()
            .collect()
    }

    fn has_components(&self) -> bool {
        self.metric.is_mean()
    }

    fn evaluate_batch_components(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.batch(points, |phases, scratch| self.evaluator.metric_db_with_mean_squares(phases, self.metric, scratch))
    }

    fn has_gradient(&self) -> bool {
        true
    }

    // the observers' summed harmonics, order m the (m + 1)-th harmonic of the phases' period 2π/B
    fn has_harmonics(&self) -> bool {
        true
    }

    fn evaluate_batch_harmonics(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Outputs), ObjectiveError>> {
        self.batch(points, |phases, scratch| {
            let (value, mean_squares, harmonics) =
                self.evaluator.metric_db_with_harmonics(phases, self.metric, scratch)?;
            let components = if self.metric.is_mean() { mean_squares } else { Vec::new() };
            Ok((value, Outputs { components, harmonics, ..Outputs::default() }))
        })
    }

    // the relative phases are ΔΨ_2.. with ΔΨ_1 = 0: their gradient is the phases' from rotor 2 on
    fn evaluate_batch_gradients(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.batch(points, |phases, scratch| {
            let (v, g) = self.evaluator.metric_db_with_gradient(phases, self.metric, scratch)?;
            Ok((v, g[1..].to_vec()))
        })
    }
}

/// A sector metric under phase-controller error: the mean over fixed error draws ε_s of the
/// metric at ΔΨ + ε_s, every rotor (the reference too) off by an independent N(0, σ²)
/// [dB]. The draws are common to every point (common random numbers), so the objective is a
/// deterministic, smooth function a surrogate can model, an estimate of the expected level.
#[derive(Debug, Clone)]
pub struct RobustObjective<'a> {
    /// Fields of the observers averaged over (an evaluator restricted to the sector's).
    pub evaluator: &'a PhaseEvaluator,
    /// What is averaged over the draws.
    pub metric: SectorMetric,
    /// The error draws, one N-vector each [rad].
    pub draws: Vec<Vec<f64>>,
}

impl<'a> RobustObjective<'a> {
    /// `samples` draws of N(0, `sigma_rad`²) per rotor from `seed`, averaging `metric`.
    pub fn new(
        evaluator: &'a PhaseEvaluator,
        metric: SectorMetric,
        sigma_rad: f64,
        samples: usize,
        seed: u64,
    ) -> RobustObjective<'a> {
        use rand::SeedableRng;
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let draws = (0..samples)
            .map(|_| (0..evaluator.rotors()).map(|_| sigma_rad * crate::optim::robust::gaussian(&mut rng)).collect())
            .collect();
        RobustObjective { evaluator, metric, draws }
    }

    fn value(&self, x: &[f64], scratch: &mut Scratch) -> Result<f64, ObjectiveError> {
        let phases = SectorObjective::phases(x);
        let perturbed: Vec<Vec<f64>> =
            self.draws.iter().map(|draw| phases.iter().zip(draw).map(|(p, e)| p + e).collect()).collect();
        let values = self
            .evaluator
            .metric_db_batch(&perturbed, self.metric, scratch)
            .map_err(|e| ObjectiveError(e.to_string()))?;
        Ok(values.iter().sum::<f64>() / self.draws.len() as f64)
    }
}

impl Objective for RobustObjective<'_> {
    fn dim(&self) -> usize {
        self.evaluator.rotors() - 1
    }

    fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
        self.value(x, &mut Scratch::default())
    }

    // each value depends on its point alone and the output keeps the input order
    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Result<f64, ObjectiveError>> {
        points.par_iter().map_init(Scratch::default, |scratch, x| self.value(x, scratch)).collect()
    }

    fn has_gradient(&self) -> bool {
        true
    }

    // the mean over the draws of the metric's gradient at each perturbed phase vector
    fn evaluate_batch_gradients(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        points
            .par_iter()
            .map_init(Scratch::default, |scratch, x| {
                let phases = SectorObjective::phases(x);
                let (mut value, mut gradient) = (0.0, vec![0.0; x.len()]);
                for draw in &self.draws {
                    let perturbed: Vec<f64> = phases.iter().zip(draw).map(|(p, e)| p + e).collect();
                    let (v, g) = self
                        .evaluator
                        .metric_db_with_gradient(&perturbed, self.metric, scratch)
                        .map_err(|e| ObjectiveError(e.to_string()))?;
                    value += v;
                    gradient.iter_mut().zip(&g[1..]).for_each(|(a, b)| *a += b);
                }
                let n = self.draws.len() as f64;
                gradient.iter_mut().for_each(|v| *v /= n);
                Ok((value / n, gradient))
            })
            .collect()
    }
}

/// A limit on what the phases do outside the objective's observers, read from flat mean squares:
/// the loudest of some observers, or a weighted sum of them (a sound power through a grid's
/// panels).
#[derive(Debug, Clone)]
pub struct PhaseConstraint {
    /// The observers read, restricted to those that can reach the limit.
    evaluator: PhaseEvaluator,
    /// `None`: the largest mean square; `Some(w)`: Σ_i w_i·p²_i.
    weights: Option<Vec<f64>>,
    /// The limit in the quantity's unit: [Pa²] for the largest mean square, that of Σ w·p² for a
    /// sum.
    limit: f64,
}

impl PhaseConstraint {
    /// The loudest observer of `evaluator` at most `limit_db` [dB]. Observers that stay below
    /// the limit whatever the phases ([`PhaseEvaluator::coherent_bound_mean_square`], with a
    /// 1e-4 margin for the f32 harmonics) cannot decide it and are left out; with none left the
    /// constraint always holds.
    pub fn max_level(evaluator: &PhaseEvaluator, limit_db: f64) -> PhaseConstraint {
        let limit = super::evaluator::mean_square_of_level(limit_db);
        let bound = evaluator.coherent_bound_mean_square();
        let kept: Vec<usize> = (0..bound.len()).filter(|&i| bound[i] >= limit * (1.0 - 1e-4)).collect();
        PhaseConstraint { evaluator: evaluator.restrict(&kept), weights: None, limit }
    }

    /// Σ_i `weights`_i·p²_i over the observers of `evaluator` at most `limit`.
    pub fn weighted_sum(evaluator: &PhaseEvaluator, weights: Vec<f64>, limit: f64) -> PhaseConstraint {
        PhaseConstraint { evaluator: evaluator.clone(), weights: Some(weights), limit }
    }

    /// Observers the constraint reads (after leaving out those that cannot reach the limit).
    pub fn observers(&self) -> usize {
        self.evaluator.observers()
    }

    /// The components in units of the limit at `phases` (SPEC §1 phase vector): the kept
    /// observers' mean squares, or the one sum.
    fn components(&self, phases: &[f64], scratch: &mut Scratch) -> Result<Vec<f64>, PhasingError> {
        if self.evaluator.observers() == 0 {
            return Ok(Vec::new());
        }
        let (_, ms) = self.evaluator.metric_db_with_mean_squares(phases, SectorMetric::Mean, scratch)?;
        Ok(match &self.weights {
            None => ms.iter().map(|v| v / self.limit).collect(),
            Some(w) => vec![w.iter().zip(&ms).map(|(w, v)| w * v).sum::<f64>() / self.limit],
        })
    }
}

/// A sector metric to minimise under constraints, optionally traded off against a second sector's
/// metric: the value and its components are those of `objective`; every evaluation also hands out
/// each constraint's components and the second objective with its components.
#[derive(Debug, Clone)]
pub struct SectorProblem<'a> {
    /// What is minimised.
    pub objective: MetricObjective<'a>,
    /// The limits the phases must respect.
    pub constraints: Vec<&'a PhaseConstraint>,
    /// The other objective of a trade-off (`None`: one objective).
    pub second: Option<MetricObjective<'a>>,
}

impl SectorProblem<'_> {
    fn outputs(&self, x: &[f64], scratch: &mut Scratch) -> Result<(f64, Outputs), PhasingError> {
        let phases = SectorObjective::phases(x);
        let o = &self.objective;
        let (value, components) = if o.metric.is_mean() {
            o.evaluator.metric_db_with_mean_squares(&phases, o.metric, scratch)?
        } else {
            (o.evaluator.metric_db(&phases, o.metric, scratch)?, Vec::new())
        };
        let constraints = self.constraints.iter().map(|c| c.components(&phases, scratch)).collect::<Result<_, _>>()?;
        let objectives = match &self.second {
            None => Vec::new(),
            Some(s) if s.metric.is_mean() => vec![s.evaluator.metric_db_with_mean_squares(&phases, s.metric, scratch)?],
            Some(s) => vec![(s.evaluator.metric_db(&phases, s.metric, scratch)?, Vec::new())],
        };
        Ok((value, Outputs { components, constraints, objectives, ..Outputs::default() }))
    }
}

impl Objective for SectorProblem<'_> {
    fn dim(&self) -> usize {
        self.objective.dim()
    }

    fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
        self.objective.evaluate(x)
    }

    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Result<f64, ObjectiveError>> {
        self.objective.evaluate_batch(points)
    }

    fn has_components(&self) -> bool {
        self.objective.has_components()
    }

    fn evaluate_batch_components(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.objective.evaluate_batch_components(points)
    }

    fn constraints(&self) -> usize {
        self.constraints.len()
    }

    fn extra_objectives(&self) -> usize {
        usize::from(self.second.is_some())
    }

    fn evaluate_batch_outputs(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Outputs), ObjectiveError>> {
        points
            .par_iter()
            .map_init(Scratch::default, |scratch, x| {
                self.outputs(x, scratch).map_err(|e| ObjectiveError(e.to_string()))
            })
            .collect()
    }
}
