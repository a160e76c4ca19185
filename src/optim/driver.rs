//! The ask-and-tell driver: one loop owns the budget, the stop rules, cancellation and progress
//! events; optimisers only propose points and hear back their values.

use super::methods::Optimizer;
use super::objective::{Objective, ObjectiveError};
use super::{OptimError, Space};
use std::sync::atomic::{AtomicBool, Ordering};

/// When a run stops. The budget is required; the other rules are off when `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopRules {
    /// Most evaluations, failed ones included (> 0).
    pub budget: usize,
    /// Stop once a value ≤ target is found.
    pub target: Option<f64>,
    /// Stop after this many consecutive iterations (ask-tell rounds) without a strictly lower value.
    pub patience: Option<usize>,
}

impl StopRules {
    /// Only the budget: `budget` evaluations, no target, no patience.
    pub fn budget(budget: usize) -> StopRules {
        StopRules { budget, target: None, patience: None }
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// The evaluation budget is spent.
    Budget,
    /// A value at or below the target was found.
    TargetReached,
    /// `patience` iterations passed without improvement.
    NoImprovement,
    /// The cancel flag was raised.
    Cancelled,
    /// The optimiser had nothing left to propose (an exhaustive grid is complete).
    Exhausted,
}

/// One evaluation as recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// 1-based position in the history.
    pub evaluation: usize,
    /// 1-based ask-tell round that proposed it.
    pub iteration: usize,
    /// The point evaluated, wrapped into the space.
    pub point: Vec<f64>,
    /// Its objective value, or why it failed (a non-finite value counts as a failure).
    pub value: Result<f64, ObjectiveError>,
}

/// Reported after every iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Ask-tell round just completed, 1-based.
    pub iteration: usize,
    /// Evaluations done, failed ones included.
    pub evaluations: usize,
    /// Evaluation budget of the run.
    pub budget: usize,
    /// Lowest value so far; `None` while no evaluation has succeeded.
    pub best: Option<f64>,
}

/// The result of a run: best point (if any evaluation succeeded), full history, reason to stop.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Point of the lowest value (the first found, on ties); `None` if nothing succeeded.
    pub best_point: Option<Vec<f64>>,
    /// Lowest value found.
    pub best_value: Option<f64>,
    /// Every evaluation in order.
    pub history: Vec<Record>,
    /// Ask-tell rounds done.
    pub iterations: usize,
    /// Which rule stopped the run.
    pub termination: Termination,
    /// The optimiser's non-fatal findings, in order.
    pub warnings: Vec<String>,
}

impl Outcome {
    /// Evaluations until the running best first came within `gap` of `reference` (1-based), if it did.
    pub fn evaluations_to(&self, reference: f64, gap: f64) -> Option<usize> {
        self.history.iter().find(|r| matches!(r.value, Ok(v) if v <= reference + gap)).map(|r| r.evaluation)
    }
}

/// Runs optimisers on objectives over one space under one set of stop rules.
#[derive(Debug, Clone)]
pub struct Driver<'a> {
    /// The space every point is checked against and wrapped into.
    pub space: Space,
    /// Budget, target and patience.
    pub rules: StopRules,
    /// Raised by another thread (or a signal handler in the binary) to stop after the current batch.
    pub cancel: Option<&'a AtomicBool>,
}

impl<'a> Driver<'a> {
    /// A driver without a cancel flag.
    pub fn new(space: Space, rules: StopRules) -> Driver<'a> {
        Driver { space, rules, cancel: None }
    }

    /// Asks, evaluates (in batches, values in order), tells, until a stop rule fires.
    pub fn run(
        &self,
        objective: &dyn Objective,
        optimizer: &mut dyn Optimizer,
        progress: &mut dyn FnMut(&Event),
    ) -> Result<Outcome, OptimError> {
        let rules = self.rules;
        if rules.budget == 0 {
            return Err(OptimError::ZeroBudget);
        }
        if let Some(t) = rules.target.filter(|t| !t.is_finite()) {
            return Err(OptimError::NotFinite { what: "the target", value: t });
        }
        if objective.dim() != self.space.dim() {
            return Err(OptimError::Invalid(format!(
                "the objective has {} variables, the space {}",
                objective.dim(),
                self.space.dim()
            )));
        }
        let mut history: Vec<Record> = Vec::new();
        let mut best: Option<(usize, f64)> = None;
        let (mut iteration, mut stalled) = (0usize, 0usize);
        let mut warnings = Vec::new();
        let termination = loop {
            if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                break Termination::Cancelled;
            }
            let remaining = rules.budget - history.len();
            if remaining == 0 {
                break Termination::Budget;
            }
            let mut points = optimizer.ask(&self.space, &history, remaining)?;
            warnings.extend(optimizer.take_warnings());
            if points.is_empty() {
                break Termination::Exhausted;
            }
            points.truncate(remaining);
            for (i, p) in points.iter_mut().enumerate() {
                self.space.check(history.len() + i, p)?;
                self.space.wrap(p);
            }
            let composite = optimizer.wants_components() && objective.has_components();
            let (values, components): (Vec<_>, Vec<_>) = if composite {
                objective
                    .evaluate_batch_components(&points)
                    .into_iter()
                    .map(|r| match r {
                        Ok((v, c)) => (Ok(v), Some(c)),
                        Err(e) => (Err(e), None),
                    })
                    .unzip()
            } else {
                (objective.evaluate_batch(&points), Vec::new())
            };
            if values.len() != points.len() {
                return Err(OptimError::Invalid(format!(
                    "the objective returned {} values for {} points",
                    values.len(),
                    points.len()
                )));
            }
            iteration += 1;
            let mut improved = false;
            let mut told = Vec::with_capacity(values.len());
            for (point, value) in points.iter().zip(values) {
                let value = value.and_then(|v| {
                    if v.is_finite() { Ok(v) } else { Err(ObjectiveError(format!("non-finite value {v}"))) }
                });
                if let Ok(v) = value
                    && best.is_none_or(|(_, b)| v < b)
                {
                    best = Some((history.len(), v));
                    improved = true;
                }
                told.push(value.as_ref().ok().copied());
                history.push(Record { evaluation: history.len() + 1, iteration, point: point.clone(), value });
            }
            optimizer.tell(&self.space, &points, &told)?;
            if composite {
                let components: Vec<Option<Vec<f64>>> =
                    components.into_iter().zip(&told).map(|(c, v)| c.filter(|_| v.is_some())).collect();
                optimizer.tell_components(&points, &components);
            }
            stalled = if improved { 0 } else { stalled + 1 };
            progress(&Event {
                iteration,
                evaluations: history.len(),
                budget: rules.budget,
                best: best.map(|(_, v)| v),
            });
            if let (Some(t), Some((_, b))) = (rules.target, best)
                && b <= t
            {
                break Termination::TargetReached;
            }
            if rules.patience.is_some_and(|k| stalled >= k) {
                break Termination::NoImprovement;
            }
        };
        Ok(Outcome {
            best_point: best.map(|(i, _)| history[i].point.clone()),
            best_value: best.map(|(_, v)| v),
            history,
            iterations: iteration,
            termination,
            warnings,
        })
    }
}
