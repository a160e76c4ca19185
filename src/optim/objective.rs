//! The problem side of ask-and-tell: a function to minimise over a [`Space`](super::Space).

use rustfft::num_complex::Complex64;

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

    /// Whether [`Objective::evaluate_batch_gradients`] returns the gradient of the value.
    fn has_gradient(&self) -> bool {
        false
    }

    /// The values with their gradients with respect to every variable, in order (only where
    /// `has_gradient`; an error for every point otherwise).
    fn evaluate_batch_gradients(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
        points.iter().map(|_| Err(ObjectiveError("the objective has no gradient".into()))).collect()
    }

    /// Whether the value is composed from complex outputs each linear in the phase factors
    /// e^{i·h·2πx_j/P_j} of the variables (a reference variable at 0 included) for its own
    /// harmonic number h, and [`Objective::evaluate_batch_harmonics`] returns them: the sound of
    /// superposed sources whose phases are the variables.
    fn has_harmonics(&self) -> bool {
        false
    }

    /// The values with their components and complex outputs ([`Outputs::components`],
    /// [`Outputs::harmonics`]), in order (an error for every point unless `has_harmonics`).
    fn evaluate_batch_harmonics(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Outputs), ObjectiveError>> {
        points.iter().map(|_| Err(ObjectiveError("the objective has no harmonic outputs".into()))).collect()
    }

    /// Number of constraints the problem carries ([`Outputs::constraints`]).
    fn constraints(&self) -> usize {
        0
    }

    /// Number of objectives besides the value ([`Outputs::objectives`]): 0 for one objective, 1
    /// for a trade-off between two.
    fn extra_objectives(&self) -> usize {
        0
    }

    /// The values with everything else an evaluation yields, in order: the components (empty
    /// unless `has_components`), the constraints' and the further objectives'. By default the
    /// components alone.
    fn evaluate_batch_outputs(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Outputs), ObjectiveError>> {
        self.evaluate_batch_components(points)
            .into_iter()
            .map(|r| r.map(|(v, components)| (v, Outputs { components, ..Outputs::default() })))
            .collect()
    }
}

/// What one evaluation yields beside its value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Outputs {
    /// Components of the value (a composite objective; empty otherwise).
    pub components: Vec<f64>,
    /// Per constraint its non-negative components, in units of the constraint's limit: the
    /// constraint holds when no component exceeds 1 (a maximum of many, or one sum). A constraint
    /// with no component always holds.
    pub constraints: Vec<Vec<f64>>,
    /// Per further objective its value and its components (empty unless composite).
    pub objectives: Vec<(f64, Vec<f64>)>,
    /// Gradient of the value with respect to every variable (empty unless asked for).
    pub gradient: Vec<f64>,
    /// Complex outputs the value is composed from, linear in the variables' phase factors
    /// ([`Objective::has_harmonics`]; empty unless asked for).
    pub harmonics: Vec<Complex64>,
}

impl Outputs {
    /// Each constraint's margin 10·log10(max component) [dB]: ≤ 0 where it holds (−∞ without a
    /// component).
    pub fn constraint_db(&self) -> Vec<f64> {
        self.constraints.iter().map(|c| 10.0 * c.iter().copied().fold(0.0, f64::max).log10()).collect()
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
