//! The sector objective as an `optim::Objective`: the variables are the N − 1 relative phases
//! ΔΨ_2..ΔΨ_N [rad] (rotor 1 the reference at 0), each periodic with period 2π/B (SPEC §6).

use super::{PhaseEvaluator, PhasingError, Scratch, SectorMetric};
use crate::optim::{Objective, ObjectiveError, OptimError, Space};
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

    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Result<f64, ObjectiveError>> {
        self.batch(points, |phases, scratch| self.evaluator.metric_db(phases, self.metric, scratch))
    }

    fn has_components(&self) -> bool {
        self.metric.is_mean()
    }

    fn evaluate_batch_components(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.batch(points, |phases, scratch| self.evaluator.metric_db_with_mean_squares(phases, self.metric, scratch))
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
        let mut sum = 0.0;
        for draw in &self.draws {
            let perturbed: Vec<f64> = phases.iter().zip(draw).map(|(p, e)| p + e).collect();
            sum += self
                .evaluator
                .metric_db(&perturbed, self.metric, scratch)
                .map_err(|e| ObjectiveError(e.to_string()))?;
        }
        Ok(sum / self.draws.len() as f64)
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
}
