//! Cubic radial-basis-function interpolant with a linear tail on the (cos, sin) embedding of every
//! periodic variable, so the surrogate is periodic in each.
//!
//! # Reference
//! Powell (1992), The theory of radial basis function approximation in 1990; Forrester, Sóbester &
//! Keane (2008), §2.3; Gutmann (2001), J. Global Optim. 19 (cubic RBF with linear tail, the
//! saddle-point system solved here).

use super::{OptimError, Space};
use nalgebra::{DMatrix, DVector};

/// A fitted interpolant s(x) = Σ λ_i ‖e(x) − e(x_i)‖³ + c₀ + cᵀe(x).
#[derive(Debug, Clone)]
pub struct Rbf {
    space: Space,
    centres: Vec<Vec<f64>>,
    weights: Vec<f64>,
    tail: Vec<f64>,
}

impl Rbf {
    /// Interpolates `y` at `x`: needs at least 2·d + 1 points in general position (the linear tail's
    /// unisolvency on the embedding).
    pub fn fit(space: &Space, x: &[Vec<f64>], y: &[f64]) -> Result<Rbf, OptimError> {
        let (n, m) = (x.len(), 2 * space.dim() + 1);
        if y.len() != n || n < m {
            return Err(OptimError::Surrogate(format!("{n} points and {} values (need ≥ {m})", y.len())));
        }
        for (i, p) in x.iter().enumerate() {
            space.check(i, p)?;
        }
        if let Some(&value) = y.iter().find(|v| !v.is_finite()) {
            return Err(OptimError::NotFinite { what: "a training value", value });
        }
        let centres: Vec<Vec<f64>> = x.iter().map(|p| space.embed(p)).collect();
        let mut a = DMatrix::<f64>::zeros(n + m, n + m);
        for i in 0..n {
            for k in 0..n {
                a[(i, k)] = phi(&centres[i], &centres[k]);
            }
            let row = tail_row(&centres[i]);
            for (j, v) in row.into_iter().enumerate() {
                a[(i, n + j)] = v;
                a[(n + j, i)] = v;
            }
        }
        let mut b = DVector::<f64>::zeros(n + m);
        for (i, v) in y.iter().enumerate() {
            b[i] = *v;
        }
        let solution =
            a.lu().solve(&b).filter(|s| s.iter().all(|v| v.is_finite())).ok_or_else(|| {
                OptimError::Surrogate("RBF system is singular (points not in general position)".into())
            })?;
        Ok(Rbf {
            space: space.clone(),
            centres,
            weights: solution.rows(0, n).iter().copied().collect(),
            tail: solution.rows(n, m).iter().copied().collect(),
        })
    }

    /// The interpolant at `x`.
    pub fn predict(&self, x: &[f64]) -> f64 {
        let e = self.space.embed(x);
        let radial: f64 = self.centres.iter().zip(&self.weights).map(|(c, w)| w * phi(&e, c)).sum();
        radial + tail_row(&e).iter().zip(&self.tail).map(|(a, b)| a * b).sum::<f64>()
    }
}

fn phi(a: &[f64], b: &[f64]) -> f64 {
    let r2: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    r2 * r2.sqrt()
}

fn tail_row(e: &[f64]) -> Vec<f64> {
    std::iter::once(1.0).chain(e.iter().copied()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Interpolation to 1e-9 at the centres; a function in the tail's span (1, cos, sin) is
    /// reproduced everywhere (to 1e-9), as polynomial precision of the linear tail guarantees.
    #[test]
    fn interpolates_and_reproduces_its_tail() {
        let space = Space::uniform(2, 1.0).unwrap();
        let x: Vec<Vec<f64>> =
            (0..9).map(|i| vec![(i as f64 * 0.37).fract() - 0.5, (i as f64 * 0.61).fract() - 0.5]).collect();
        let f = |p: &[f64]| 1.0 + 2.0 * (std::f64::consts::TAU * p[0]).cos() - (std::f64::consts::TAU * p[1]).sin();
        let y: Vec<f64> = x.iter().map(|p| f(p)).collect();
        let s = Rbf::fit(&space, &x, &y).unwrap();
        for (p, v) in x.iter().zip(&y) {
            assert!((s.predict(p) - v).abs() < 1e-9);
        }
        assert!((s.predict(&[0.1, 0.2]) - f(&[0.1, 0.2])).abs() < 1e-9);
    }
}
