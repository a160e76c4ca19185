//! The search's objective (the sector mean, or its robust expectation) with a record of every
//! evaluation and a replay of an earlier run's trials.

use super::*;
use crate::optim::{Objective, ObjectiveError, Outputs};
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};

/// The search's objective with a record of every evaluation and a replay of an earlier run.
pub(super) struct Recording<'a, 'h> {
    pub(super) inner: &'a dyn Objective,
    pub(super) replay: &'h [Trial],
    pub(super) cancel: Option<&'h AtomicBool>,
    /// Raised to stop the driver: by `cancel`, or when recording failed.
    pub(super) stop: &'h AtomicBool,
    pub(super) state: RefCell<RecordingState<'h>>,
}

pub(super) struct RecordingState<'h> {
    /// Evaluations so far (replayed and new).
    pub(super) done: usize,
    /// Ask-tell rounds so far.
    pub(super) iteration: usize,
    /// Still following the recorded trials.
    pub(super) replaying: bool,
    pub(super) on_trials: &'h mut dyn FnMut(&[Trial]) -> Result<(), String>,
    pub(super) failure: Option<String>,
    pub(super) warnings: Vec<String>,
}

/// A value with its other outputs (empty when not asked for), or why the point failed.
pub(super) type Evaluated = Result<(f64, Outputs), ObjectiveError>;

/// What a batch evaluation returns beside the values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Wanted {
    Values,
    Outputs,
    Gradients,
    Harmonics,
}

impl Recording<'_, '_> {
    /// Values (and what else is `wanted`: the components, constraints and further objectives,
    /// the gradients, or the harmonics) of a batch: recorded trials replayed while the optimiser
    /// follows them, fresh points evaluated once and reported before they are returned. Replayed
    /// points' outputs, which are not recorded, come from the objective.
    fn record(&self, points: &[Vec<f64>], wanted: Wanted) -> Vec<Evaluated> {
        let mut state = self.state.borrow_mut();
        state.iteration += 1;
        let start = state.done;
        let mut values: Vec<Option<Evaluated>> = vec![None; points.len()];
        if state.replaying {
            for (i, p) in points.iter().enumerate() {
                match self.replay.get(start + i) {
                    Some(t) if t.point == *p => {
                        values[i] = Some(t.value.clone().map(|v| (v, Outputs::default())).map_err(ObjectiveError))
                    }
                    Some(_) => {
                        state.replaying = false;
                        state.warnings.push(format!(
                            "resume: the optimiser proposed another point than recorded trial {}; evaluated afresh from there",
                            start + i + 1
                        ));
                        break;
                    }
                    None => {
                        state.replaying = false;
                        break;
                    }
                }
            }
        }
        let (replayed, fresh): (Vec<usize>, Vec<usize>) = (0..points.len()).partition(|&i| values[i].is_some());
        if wanted != Wanted::Values && !replayed.is_empty() {
            let batch: Vec<Vec<f64>> = replayed.iter().map(|&i| points[i].clone()).collect();
            for (&i, c) in replayed.iter().zip(self.evaluate_wanted(&batch, wanted)) {
                if let (Some(Ok((_, slot))), Ok((_, c))) = (values[i].as_mut(), c) {
                    *slot = c;
                }
            }
        }
        if !fresh.is_empty() {
            let batch: Vec<Vec<f64>> = fresh.iter().map(|&i| points[i].clone()).collect();
            let computed = self.evaluate_wanted(&batch, wanted);
            let trials: Vec<Trial> = fresh
                .iter()
                .zip(&computed)
                .map(|(&i, v)| Trial {
                    evaluation: start + i + 1,
                    iteration: state.iteration,
                    point: points[i].clone(),
                    value: v.as_ref().map(|(v, _)| *v).map_err(|e| e.0.clone()),
                })
                .collect();
            if let Err(e) = (state.on_trials)(&trials) {
                state.failure.get_or_insert(e);
                self.stop.store(true, Ordering::Relaxed);
            }
            for (&i, v) in fresh.iter().zip(computed) {
                values[i] = Some(v);
            }
        }
        state.done += points.len();
        // a cancel raised before the resume takes effect once the recorded trials are replayed
        let replayed = !state.replaying || state.done >= self.replay.len();
        if replayed && self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            self.stop.store(true, Ordering::Relaxed);
        }
        values.into_iter().map(|v| v.expect("every point has a value")).collect()
    }

    fn evaluate_wanted(&self, batch: &[Vec<f64>], wanted: Wanted) -> Vec<Evaluated> {
        match wanted {
            Wanted::Values => {
                self.inner.evaluate_batch(batch).into_iter().map(|r| r.map(|v| (v, Outputs::default()))).collect()
            }
            Wanted::Outputs => self.inner.evaluate_batch_outputs(batch),
            Wanted::Harmonics => self.inner.evaluate_batch_harmonics(batch),
            Wanted::Gradients => self
                .inner
                .evaluate_batch_gradients(batch)
                .into_iter()
                .map(|r| r.map(|(v, gradient)| (v, Outputs { gradient, ..Outputs::default() })))
                .collect(),
        }
    }
}

impl Objective for Recording<'_, '_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
        self.evaluate_batch(&[x.to_vec()]).pop().expect("one point, one value")
    }

    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Result<f64, ObjectiveError>> {
        self.record(points, Wanted::Values).into_iter().map(|r| r.map(|(v, _)| v)).collect()
    }

    fn has_components(&self) -> bool {
        self.inner.has_components()
    }

    fn evaluate_batch_components(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.record(points, Wanted::Outputs).into_iter().map(|r| r.map(|(v, o)| (v, o.components))).collect()
    }

    fn has_gradient(&self) -> bool {
        self.inner.has_gradient()
    }

    fn has_harmonics(&self) -> bool {
        self.inner.has_harmonics()
    }

    fn evaluate_batch_harmonics(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Outputs), ObjectiveError>> {
        self.record(points, Wanted::Harmonics)
    }

    fn evaluate_batch_gradients(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.record(points, Wanted::Gradients).into_iter().map(|r| r.map(|(v, o)| (v, o.gradient))).collect()
    }

    fn constraints(&self) -> usize {
        self.inner.constraints()
    }

    fn extra_objectives(&self) -> usize {
        self.inner.extra_objectives()
    }

    fn evaluate_batch_outputs(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Outputs), ObjectiveError>> {
        self.record(points, Wanted::Outputs)
    }
}
