//! The problem side of ask-and-tell: a function to minimise over a [`Space`](super::Space).

/// Why one point could not be evaluated; the driver records it and carries on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ObjectiveError(pub String);

/// A function to minimise. Implementations may evaluate a batch in parallel but must return the
/// values in the order of the points, so that what the driver records does not depend on threads.
pub trait Objective {
    /// Number of variables.
    fn dim(&self) -> usize;

    /// The value at one point (lower is better).
    fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError>;

    /// The values at several points, in order; sequential unless overridden.
    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Result<f64, ObjectiveError>> {
        points.iter().map(|x| self.evaluate(x)).collect()
    }
}

/// A closure as an objective (tests, analytic functions).
pub struct FnObjective<F> {
    pub dim: usize,
    pub f: F,
}

impl<F: Fn(&[f64]) -> f64 + Sync> Objective for FnObjective<F> {
    fn dim(&self) -> usize {
        self.dim
    }

    fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
        let v = (self.f)(x);
        if v.is_finite() { Ok(v) } else { Err(ObjectiveError(format!("value {v}"))) }
    }
}
