//! Robustness of an optimum to controller error: the distribution of the objective when every
//! variable is off by an independent Gaussian error, by seeded Monte Carlo.

use super::objective::Objective;
use super::{OptimError, Space};
use rand::{Rng, RngExt, SeedableRng, rngs::StdRng};

/// Mean and 90th percentile of the sampled values (percentile: nearest rank, ⌈0.9·n⌉-th smallest).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Spread {
    /// Mean of the sampled values.
    pub mean: f64,
    /// 90th percentile of the sampled values.
    pub p90: f64,
    /// Monte Carlo samples drawn.
    pub samples: usize,
}

/// A standard normal deviate (Box–Muller; two uniforms per deviate, the second output discarded so
/// the stream use is fixed).
pub fn gaussian<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn spread(objective: &dyn Objective, points: Vec<Vec<f64>>) -> Result<Spread, OptimError> {
    let mut values = Vec::with_capacity(points.len());
    for (i, v) in objective.evaluate_batch(&points).into_iter().enumerate() {
        values.push(v.map_err(|e| OptimError::Invalid(format!("Monte Carlo sample {i}: {e}")))?);
    }
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    values.sort_by(f64::total_cmp);
    let rank = (0.9 * n as f64).ceil() as usize;
    Ok(Spread { mean, p90: values[rank.clamp(1, n) - 1], samples: n })
}

fn check(samples: usize, sigma: f64) -> Result<(), OptimError> {
    if samples == 0 {
        return Err(OptimError::Invalid("0 Monte Carlo samples".into()));
    }
    if !(sigma.is_finite() && sigma >= 0.0) {
        return Err(OptimError::NotFinite { what: "the error standard deviation", value: sigma });
    }
    Ok(())
}

/// The objective at `x` + ε, ε_j ~ N(0, σ_j²) independent (σ in the units of the variables).
pub fn perturbed(
    objective: &dyn Objective,
    space: &Space,
    x: &[f64],
    sigma: f64,
    samples: usize,
    seed: u64,
) -> Result<Spread, OptimError> {
    check(samples, sigma)?;
    space.check(0, x)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let points = (0..samples)
        .map(|_| {
            let mut p: Vec<f64> = x.iter().map(|v| v + sigma * gaussian(&mut rng)).collect();
            space.wrap(&mut p);
            p
        })
        .collect();
    spread(objective, points)
}

/// The objective at independent uniform points of the space (an unsynchronised controller).
pub fn uniform(objective: &dyn Objective, space: &Space, samples: usize, seed: u64) -> Result<Spread, OptimError> {
    check(samples, 0.0)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let points = (0..samples)
        .map(|_| space.from_unit(&(0..space.dim()).map(|_| rng.random::<f64>()).collect::<Vec<_>>()))
        .collect();
    spread(objective, points)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::objective::FnObjective;

    /// f(x) = x² under N(0, σ²): E = σ² exactly, p90 = σ²·χ²₁(0.9) = 2.7055·σ² (chi-square table);
    /// 20 000 samples give ≈ 1 % standard error on the mean, tolerance 3 %.
    #[test]
    fn gaussian_error_moments() {
        let space = Space::uniform(1, 100.0).unwrap();
        let f = FnObjective { dim: 1, f: |x: &[f64]| x[0] * x[0] };
        let s = perturbed(&f, &space, &[0.0], 0.5, 20_000, 9).unwrap();
        assert!((s.mean / 0.25 - 1.0).abs() < 0.03, "{s:?}");
        assert!((s.p90 / (2.7055 * 0.25) - 1.0).abs() < 0.03, "{s:?}");
        assert!(matches!(perturbed(&f, &space, &[0.0], f64::NAN, 10, 1), Err(OptimError::NotFinite { .. })));
    }
}
