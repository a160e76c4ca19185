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

    /// Whether the value is the mean level of non-negative components, value = mean_k 10·log10(c_k)
    /// + const, and [`Objective::evaluate_batch_components`] returns them.
    fn has_components(&self) -> bool {
        false
    }

    /// The values with their components, in order (empty components unless `has_components`).
    fn evaluate_batch_components(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        self.evaluate_batch(points).into_iter().map(|r| r.map(|v| (v, Vec::new()))).collect()
    }
}

/// A closure as an objective (tests, analytic functions).
pub struct FnObjective<F> {
    /// Number of variables.
    pub dim: usize,
    /// The function; a non-finite value becomes an [`ObjectiveError`].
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
