//! Derivative-free optimisation of expensive functions of periodic variables: designs of
//! experiments, surrogates (Gaussian process, RBF), expected-improvement infill, reference methods
//! (random search, differential evolution, exhaustive grid, multi-start compass search) and one
//! ask-and-tell driver that owns budget, stop rules and progress events.
//!
//! Knows nothing about rotors: a problem is an [`Objective`] over a [`Space`] of periodic variables.
//! Pure: no I/O, no clocks; every random choice comes from a seed, and nothing recorded depends on
//! the thread count.

pub mod composite;
pub mod doe;
pub mod driver;
pub mod ei;
pub mod gp;
pub mod lbfgs;
pub mod local;
pub mod methods;
pub mod objective;
pub mod pareto;
pub mod rbf;
pub mod robust;

pub use driver::{Driver, Event, Outcome, Record, StopRules, Termination};
pub use lbfgs::LbfgsSearch;
pub use methods::{
    CompassSearch, DifferentialEvolution, Exhaustive, Method, Optimizer, RandomSearch, SurrogateKind, SurrogateSearch,
};
pub use objective::{Objective, ObjectiveError, Outputs};
pub use robust::Spread;

/// Why an optimisation could not be set up or went on no further.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum OptimError {
    /// A space with no variable was asked for.
    #[error("the search space has no variables")]
    NoVariables,
    /// A variable's period is not positive and finite.
    #[error("variable {index}: period {period} is not positive and finite")]
    BadPeriod {
        /// Variable index, 0-based.
        index: usize,
        /// Period given.
        period: f64,
    },
    /// The stop rules allow no evaluation.
    #[error("the evaluation budget is 0")]
    ZeroBudget,
    /// A number the run depends on (target, coordinate, training value, component, perturbation
    /// σ, warping scale) is NaN or infinite.
    #[error("{what} is not finite: {value}")]
    NotFinite {
        /// Which number.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Settings or shapes that do not fit together (objective and space sizes, batch lengths, a
    /// grid too large, no Monte Carlo sample, a failed Monte Carlo evaluation).
    #[error("{0}")]
    Invalid(String),
    /// A surrogate cannot be fitted: too few points, or a singular or indefinite system.
    #[error("surrogate: {0}")]
    Surrogate(String),
    /// A point proposed by the optimiser has the wrong number of coordinates.
    #[error("point {index} has {got} coordinates, the space {expected}")]
    Dimension {
        /// Position of the point in the history, 0-based.
        index: usize,
        /// Coordinates it has.
        got: usize,
        /// Variables of the space.
        expected: usize,
    },
}

/// A box of periodic variables: variable j lives on [−P_j/2, P_j/2) and wraps around.
#[derive(Debug, Clone, PartialEq)]
pub struct Space {
    periods: Vec<f64>,
    relative: bool,
}

impl Space {
    /// Every period positive and finite; at least one variable.
    pub fn new(periods: Vec<f64>) -> Result<Space, OptimError> {
        if periods.is_empty() {
            return Err(OptimError::NoVariables);
        }
        if let Some((index, &period)) = periods.iter().enumerate().find(|(_, p)| !(p.is_finite() && **p > 0.0)) {
            return Err(OptimError::BadPeriod { index, period });
        }
        Ok(Space { periods, relative: false })
    }

    /// `d` variables sharing one period.
    pub fn uniform(d: usize, period: f64) -> Result<Space, OptimError> {
        Space::new(vec![period; d])
    }

    /// `d` angles of one period relative to a reference angle fixed at 0, for functions that
    /// depend on the angles only through their pairwise differences, the reference's included
    /// (phases of coherent sources): the Gaussian process then spans those differences
    /// ([`gp::Interactions::Differences`]).
    pub fn relative_phases(d: usize, period: f64) -> Result<Space, OptimError> {
        Ok(Space { relative: true, ..Space::uniform(d, period)? })
    }

    /// Whether the variables are relative phases ([`Space::relative_phases`]).
    pub fn is_relative(&self) -> bool {
        self.relative
    }

    /// Number of variables d.
    pub fn dim(&self) -> usize {
        self.periods.len()
    }

    /// Period P_j of every variable, in the variables' own unit.
    pub fn periods(&self) -> &[f64] {
        &self.periods
    }

    /// Wraps every coordinate to [−P/2, P/2).
    pub fn wrap(&self, x: &mut [f64]) {
        for (v, p) in x.iter_mut().zip(&self.periods) {
            *v = (*v + p / 2.0).rem_euclid(*p) - p / 2.0;
            // rem_euclid may round up to exactly p for tiny negative inputs
            if *v >= p / 2.0 {
                *v -= p;
            }
        }
    }

    /// The point whose coordinates, in units of their period, are `u` ∈ [0, 1)^d (designs are made
    /// on the unit torus); wrapped.
    pub fn from_unit(&self, u: &[f64]) -> Vec<f64> {
        let mut x: Vec<f64> = u.iter().zip(&self.periods).map(|(u, p)| (u - 0.5) * p).collect();
        self.wrap(&mut x);
        x
    }

    /// A uniform random point of the torus (d draws of `rng`).
    pub fn random_point<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> Vec<f64> {
        use rand::RngExt;
        let u: Vec<f64> = (0..self.dim()).map(|_| rng.random::<f64>()).collect();
        self.from_unit(&u)
    }

    /// Squared distance on the torus with each coordinate scaled by its period (dimensionless).
    pub fn distance_sq(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .zip(&self.periods)
            .map(|((a, b), p)| {
                let t = ((a - b) / p).rem_euclid(1.0);
                let t = t.min(1.0 - t);
                t * t
            })
            .sum()
    }

    /// The (cos 2πx/P, sin 2πx/P) embedding of every coordinate: 2·d values, a standard kernel on it
    /// is periodic in every variable.
    pub fn embed(&self, x: &[f64]) -> Vec<f64> {
        let mut e = Vec::with_capacity(2 * x.len());
        for (v, p) in x.iter().zip(&self.periods) {
            let a = std::f64::consts::TAU * v / p;
            e.push(a.cos());
            e.push(a.sin());
        }
        e
    }

    /// Checks a point's size and finiteness.
    pub fn check(&self, index: usize, x: &[f64]) -> Result<(), OptimError> {
        if x.len() != self.dim() {
            return Err(OptimError::Dimension { index, got: x.len(), expected: self.dim() });
        }
        match x.iter().find(|v| !v.is_finite()) {
            Some(&value) => Err(OptimError::NotFinite { what: "a coordinate", value }),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wrapping is exact to rounding and lands in [−P/2, P/2).
    #[test]
    fn wrap_and_distance() {
        let s = Space::uniform(2, 2.0).unwrap();
        let mut x = [1.0, -3.5];
        s.wrap(&mut x);
        assert_eq!(x, [-1.0, 0.5]);
        assert!((s.distance_sq(&[0.95, 0.0], &[-0.95, 0.0]) - 0.0025).abs() < 1e-12);
        assert_eq!(Space::new(vec![]), Err(OptimError::NoVariables));
        assert!(matches!(Space::new(vec![1.0, f64::NAN]), Err(OptimError::BadPeriod { index: 1, .. })));
    }
}
