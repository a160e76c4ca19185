//! Interpolation kernels shared by the solvers: periodic cubic splines for tabulated loads and
//! four-point Lagrange weights for resampling signals on non-uniform abscissae.

use nalgebra::{DMatrix, DVector, linalg::LU};

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum InterpError {
    #[error("a periodic spline needs at least 3 knots, got {0}")]
    TooFewKnots(usize),
    #[error("knots must increase strictly and span less than one period")]
    KnotsNotIncreasing,
    #[error("{values} values for {knots} knots")]
    LengthMismatch { knots: usize, values: usize },
}

/// Knots of a periodic cubic spline with the factorised system for its second derivatives, shared
/// by every data set tabulated on the same knots.
#[derive(Debug, Clone)]
pub struct PeriodicKnots {
    x: Vec<f64>,
    period: f64,
    lu: LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

/// A C²-continuous periodic cubic spline through tabulated values.
#[derive(Debug, Clone)]
pub struct PeriodicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Second derivative at each knot.
    m: Vec<f64>,
    period: f64,
}

impl PeriodicKnots {
    /// Knots `x` in `[x₀, x₀ + period)`, strictly increasing.
    pub fn new(x: &[f64], period: f64) -> Result<Self, InterpError> {
        let n = x.len();
        if n < 3 {
            return Err(InterpError::TooFewKnots(n));
        }
        if x.windows(2).any(|w| w[1] <= w[0]) || x[n - 1] - x[0] >= period {
            return Err(InterpError::KnotsNotIncreasing);
        }
        let h = |i: usize| interval(x, period, i);
        let mut a = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            let prev = (i + n - 1) % n;
            a[(i, prev)] += h(prev);
            a[(i, i)] += 2.0 * (h(prev) + h(i));
            a[(i, (i + 1) % n)] += h(i);
        }
        Ok(PeriodicKnots { x: x.to_vec(), period, lu: a.lu() })
    }

    /// The spline through `y` on these knots.
    pub fn fit(&self, y: &[f64]) -> Result<PeriodicSpline, InterpError> {
        let n = self.x.len();
        if y.len() != n {
            return Err(InterpError::LengthMismatch { knots: n, values: y.len() });
        }
        let h = |i: usize| interval(&self.x, self.period, i);
        let rhs = DVector::from_iterator(
            n,
            (0..n).map(|i| {
                let prev = (i + n - 1) % n;
                let next = (i + 1) % n;
                6.0 * ((y[next] - y[i]) / h(i) - (y[i] - y[prev]) / h(prev))
            }),
        );
        let m = self.lu.solve(&rhs).expect("periodic spline system is diagonally dominant");
        Ok(PeriodicSpline { x: self.x.clone(), y: y.to_vec(), m: m.as_slice().to_vec(), period: self.period })
    }
}

fn interval(x: &[f64], period: f64, i: usize) -> f64 {
    let n = x.len();
    if i + 1 < n { x[i + 1] - x[i] } else { x[0] + period - x[n - 1] }
}

impl PeriodicSpline {
    /// Value and first derivative at `at` (any real; wrapped into the period).
    pub fn eval(&self, at: f64) -> (f64, f64) {
        let n = self.x.len();
        let s = self.x[0] + (at - self.x[0]).rem_euclid(self.period);
        // Knot interval holding s; the last interval wraps to the first knot.
        let i = match self.x.partition_point(|&k| k <= s) {
            0 => n - 1,
            k => k - 1,
        };
        let next = (i + 1) % n;
        let h = interval(&self.x, self.period, i);
        let a = (self.x[i] + h - s) / h;
        let b = 1.0 - a;
        let (yi, yn, mi, mn) = (self.y[i], self.y[next], self.m[i], self.m[next]);
        let value = a * yi + b * yn + ((a * a * a - a) * mi + (b * b * b - b) * mn) * h * h / 6.0;
        let slope = (yn - yi) / h + ((3.0 * b * b - 1.0) * mn - (3.0 * a * a - 1.0) * mi) * h / 6.0;
        (value, slope)
    }
}

/// Weights of the cubic through four distinct nodes `x` evaluated at `at` (Lagrange form, one
/// division).
#[inline]
pub fn lagrange4(x: [f64; 4], at: f64) -> [f64; 4] {
    let d = [at - x[0], at - x[1], at - x[2], at - x[3]];
    let (x01, x02, x03) = (x[0] - x[1], x[0] - x[2], x[0] - x[3]);
    let (x12, x13, x23) = (x[1] - x[2], x[1] - x[3], x[2] - x[3]);
    let den = [x01 * x02 * x03, -x01 * x12 * x13, x02 * x12 * x23, -x03 * x13 * x23];
    let (p01, p23) = (den[0] * den[1], den[2] * den[3]);
    let inv = 1.0 / (p01 * p23);
    [
        d[1] * d[2] * d[3] * den[1] * p23 * inv,
        d[0] * d[2] * d[3] * den[0] * p23 * inv,
        d[0] * d[1] * d[3] * den[3] * p01 * inv,
        d[0] * d[1] * d[2] * den[2] * p01 * inv,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn periodic_spline_reproduces_a_harmonic() {
        // Non-uniform knots on [0, 2π): a first harmonic is reproduced to O(h⁴).
        let x: Vec<f64> = (0..48).map(|i| TAU * (i as f64 + 0.3 * (i as f64).sin()) / 48.0).collect();
        let y: Vec<f64> = x.iter().map(|&v| (v + 0.4).sin()).collect();
        let spline = PeriodicKnots::new(&x, TAU).unwrap().fit(&y).unwrap();
        for k in 0..500 {
            let at = -3.0 + 0.037 * k as f64;
            let (v, s) = spline.eval(at);
            assert!((v - (at + 0.4).sin()).abs() < 2e-5, "value at {at}");
            assert!((s - (at + 0.4).cos()).abs() < 1e-3, "slope at {at}");
        }
    }

    #[test]
    fn spline_interpolates_knots_and_wraps() {
        let x = [0.0, 1.0, 2.5, 4.0];
        let y = [1.0, -2.0, 0.5, 3.0];
        let spline = PeriodicKnots::new(&x, 5.0).unwrap().fit(&y).unwrap();
        for (xi, yi) in x.iter().zip(y) {
            assert!((spline.eval(*xi).0 - yi).abs() < 1e-12);
            assert!((spline.eval(xi + 10.0).0 - yi).abs() < 1e-12);
        }
    }

    #[test]
    fn spline_rejects_bad_knots() {
        assert_eq!(PeriodicKnots::new(&[0.0, 1.0], 2.0).unwrap_err(), InterpError::TooFewKnots(2));
        assert!(PeriodicKnots::new(&[0.0, 2.0, 1.0], 3.0).is_err());
        assert!(PeriodicKnots::new(&[0.0, 1.0, 3.0], 3.0).is_err());
    }

    #[test]
    fn lagrange_is_exact_for_cubics() {
        let x = [0.1, 0.35, 0.4, 0.9];
        let f = |t: f64| 2.0 - t + 3.0 * t * t - 0.5 * t * t * t;
        let w = lagrange4(x, 0.37);
        let got: f64 = (0..4).map(|i| w[i] * f(x[i])).sum();
        assert!((got - f(0.37)).abs() < 1e-13);
    }
}
