//! The ask-and-tell driver: one loop owns the budget, the stop rules, cancellation and progress
//! events; optimisers only propose points and hear back their values.

use super::methods::Optimizer;
use super::objective::{Objective, ObjectiveError, Outputs};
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
    /// Each constraint's margin [dB of the constraint's quantity over its limit]: ≤ 0 where it
    /// holds; empty without constraints or when the point failed.
    pub constraint_db: Vec<f64>,
    /// The further objectives' values (a trade-off); empty with one objective or a failed point.
    pub objectives: Vec<f64>,
}

/// Added to a value per dB by which the worst constraint is exceeded in what optimisers are told
/// (those that model constraints read them from the outputs instead) (a static penalty; Coello (2002), Comput. Methods Appl. Mech.
/// Engrg. 191, §3.1): 10 dB per dB puts a point 0.1 dB over a limit behind any feasible point
/// within 1 dB of it.
pub const PENALTY_PER_DB: f64 = 10.0;

impl Record {
    /// Whether every constraint holds (always, without constraints).
    pub fn feasible(&self) -> bool {
        self.constraint_db.iter().all(|m| *m <= 0.0)
    }

    /// The largest constraint margin above 0 [dB]; 0 when feasible.
    pub fn violation_db(&self) -> f64 {
        self.constraint_db.iter().copied().fold(0.0, f64::max)
    }

    /// The value with [`PENALTY_PER_DB`] per dB of violation; `None` for a failed point.
    pub fn penalised(&self) -> Option<f64> {
        self.value.as_ref().ok().map(|v| v + PENALTY_PER_DB * self.violation_db())
    }

    /// Whether this record ranks before `other`: feasible before infeasible, then the lower
    /// value among feasible points and the lower violation among infeasible ones.
    fn better_than(&self, other: &Record) -> bool {
        match (&self.value, &other.value) {
            (Ok(a), Ok(b)) => match (self.feasible(), other.feasible()) {
                (true, true) => a < b,
                (true, false) => true,
                (false, true) => false,
                (false, false) => self.violation_db() < other.violation_db(),
            },
            (Ok(_), Err(_)) => true,
            _ => false,
        }
    }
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
    /// Lowest value so far (of a feasible point, with constraints); `None` while there is none.
    pub best: Option<f64>,
}

/// The result of a run: best point (if any evaluation succeeded), full history, reason to stop.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Point of the lowest value (the first found, on ties); `None` if nothing succeeded. With
    /// constraints the lowest feasible value, or while none is feasible the least violation.
    pub best_point: Option<Vec<f64>>,
    /// Its value.
    pub best_value: Option<f64>,
    /// Whether the best point satisfies every constraint (true without constraints).
    pub best_feasible: bool,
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
        let mut best: Option<usize> = None;
        let (mut iteration, mut stalled) = (0usize, 0usize);
        let mut warnings = Vec::new();
        let full_outputs = objective.constraints() > 0
            || objective.extra_objectives() > 0
            || (optimizer.wants_components() && objective.has_components());
        let harmonics = optimizer.wants_harmonics();
        if harmonics && (objective.constraints() > 0 || objective.extra_objectives() > 0 || !objective.has_harmonics())
        {
            return Err(OptimError::Invalid(
                "this method needs an objective composed from phase-linear outputs, without constraints or a second objective".into(),
            ));
        }
        let full_outputs = full_outputs || harmonics;
        let gradients = optimizer.wants_gradients();
        if gradients && full_outputs {
            return Err(OptimError::Invalid("this method takes neither constraints nor a second objective".into()));
        }
        if gradients && !objective.has_gradient() {
            return Err(OptimError::Invalid("this method needs the objective's gradient, which it has not".into()));
        }
        let best_feasible_value = |history: &[Record], best: Option<usize>| {
            best.map(|i| &history[i]).filter(|r| r.feasible()).and_then(|r| r.value.as_ref().ok().copied())
        };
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
            let mut told_gradients = Vec::new();
            let (values, outputs): (Vec<_>, Vec<_>) = if gradients {
                let values = objective
                    .evaluate_batch_gradients(&points)
                    .into_iter()
                    .map(|r| match r {
                        Ok((v, g)) => {
                            told_gradients.push(Some(g));
                            Ok(v)
                        }
                        Err(e) => {
                            told_gradients.push(None);
                            Err(e)
                        }
                    })
                    .collect();
                (values, vec![None; points.len()])
            } else if full_outputs {
                let outputs = if harmonics {
                    objective.evaluate_batch_harmonics(&points)
                } else {
                    objective.evaluate_batch_outputs(&points)
                };
                outputs
                    .into_iter()
                    .map(|r| match r {
                        Ok((v, o)) => (Ok(v), Some(o)),
                        Err(e) => (Err(e), None),
                    })
                    .unzip()
            } else {
                (objective.evaluate_batch(&points), vec![None; points.len()])
            };
            if values.len() != points.len() {
                return Err(OptimError::Invalid(format!(
                    "the objective returned {} values for {} points",
                    values.len(),
                    points.len()
                )));
            }
            iteration += 1;
            let before = best_feasible_value(&history, best);
            let mut told = Vec::with_capacity(values.len());
            let mut told_outputs = Vec::with_capacity(values.len());
            for ((point, value), out) in points.iter().zip(values).zip(outputs) {
                let value = value.and_then(|v| {
                    if v.is_finite() { Ok(v) } else { Err(ObjectiveError(format!("non-finite value {v}"))) }
                });
                let out = out.filter(|_| value.is_ok());
                let record = Record {
                    evaluation: history.len() + 1,
                    iteration,
                    point: point.clone(),
                    value,
                    constraint_db: out.as_ref().map_or_else(Vec::new, Outputs::constraint_db),
                    objectives: out.as_ref().map_or_else(Vec::new, |o| o.objectives.iter().map(|(v, _)| *v).collect()),
                };
                if record.value.is_ok() && best.is_none_or(|b| record.better_than(&history[b])) {
                    best = Some(history.len());
                }
                told.push(record.penalised());
                told_outputs.push(out);
                history.push(record);
            }
            if gradients {
                optimizer.tell_gradients(&points, &told_gradients);
            }
            optimizer.tell(&self.space, &points, &told)?;
            if full_outputs {
                optimizer.tell_outputs(&points, &told_outputs);
            }
            let after = best_feasible_value(&history, best);
            let improved = match (before, after) {
                (None, Some(_)) => true,
                (Some(a), Some(b)) => b < a,
                _ => false,
            };
            stalled = if improved { 0 } else { stalled + 1 };
            progress(&Event { iteration, evaluations: history.len(), budget: rules.budget, best: after });
            if let (Some(t), Some(b)) = (rules.target, after)
                && b <= t
            {
                break Termination::TargetReached;
            }
            if rules.patience.is_some_and(|k| stalled >= k) {
                break Termination::NoImprovement;
            }
        };
        Ok(Outcome {
            best_point: best.map(|i| history[i].point.clone()),
            best_value: best.and_then(|i| history[i].value.as_ref().ok().copied()),
            best_feasible: best.is_none_or(|i| history[i].feasible()),
            history,
            iterations: iteration,
            termination,
            warnings,
        })
    }
}
