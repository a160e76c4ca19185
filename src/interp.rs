//! Interpolation kernels shared by the solvers: periodic cubic splines for tabulated loads and
//! four-point Lagrange weights for resampling signals on non-uniform abscissae.

/// Why knots were refused or values could not be fitted on them.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum InterpError {
    /// Fewer than 3 knots, the count given [-].
    #[error("a periodic spline needs at least 3 knots, got {0}")]
    TooFewKnots(usize),
    /// The knots do not increase strictly or span a period or more, or a knot or the period is not
    /// finite.
    #[error("knots must increase strictly and span less than one period")]
    KnotsNotIncreasing,
    /// Not one value per knot.
    #[error("{values} values for {knots} knots")]
    LengthMismatch {
        /// Knots of the spline [-].
        knots: usize,
        /// Values given [-].
        values: usize,
    },
}

/// Knots of a periodic cubic spline with the factorised system for its second derivatives, shared
/// by every data set tabulated on the same knots.
///
/// The second derivatives `m` solve the cyclic tridiagonal system A·m = r,
/// `h[i-1]·m[i-1] + 2(h[i-1] + h[i])·m[i] + h[i]·m[i+1] = 6·((y[i+1] − y[i])/h[i] − (y[i] − y[i-1])/h[i-1])`,
/// indices modulo n, `h[i]` the interval after knot i. Written as a tridiagonal matrix B plus the
/// rank-one correction u·vᵀ that carries the two corner entries, it is solved by the Sherman–Morrison
/// formula `m = w − (v·w)/(1 + v·z)·z` with `B·w = r` and `B·z = u`. `new` LU-factorises B once
/// (Thomas algorithm, no pivoting: B stays strictly diagonally dominant) and solves for z; `fit` is
/// one forward and one back substitution and the correction: O(n) time and memory throughout.
///
/// Hand-written because nalgebra has no banded or cyclic solver: its dense LU costs O(n²) memory
/// and O(n³) time (a 7200-knot table would be a 0.4 GB matrix).
///
/// # Reference
/// Press, Teukolsky, Vetterling & Flannery, *Numerical Recipes*, 3rd ed. (2007), §2.4 (tridiagonal
/// systems) and §2.7.2 (cyclic tridiagonal systems by the Sherman–Morrison formula); the spline
/// equations as in §3.3 with the periodic end condition.
#[derive(Debug, Clone)]
pub struct PeriodicKnots {
    x: Vec<f64>,
    period: f64,
    /// Interval after each knot, the last one wrapping to the first knot plus a period.
    h: Vec<f64>,
    /// Sub-diagonal multipliers of B's LU factors (`lower[0]` unused).
    lower: Vec<f64>,
    /// Reciprocal pivots of B's LU factors.
    inv_pivot: Vec<f64>,
    /// z = B⁻¹·u.
    z: Vec<f64>,
    /// Last component of v (its first is 1, the others 0).
    v_last: f64,
    /// 1 / (1 + v·z).
    inv_denominator: f64,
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
        // Comparisons that fail on NaN, so that a NaN knot or period is refused too.
        let increasing = x.windows(2).all(|w| w[1] > w[0]);
        if !(increasing && x[n - 1] - x[0] < period && period.is_finite()) {
            return Err(InterpError::KnotsNotIncreasing);
        }
        let h: Vec<f64> = (0..n).map(|i| interval(x, period, i)).collect();
        // Row i: sub-diagonal h[i-1], diagonal 2(h[i-1] + h[i]), super-diagonal h[i]; the corners
        // A[0][n-1] = A[n-1][0] = h[n-1] (the matrix is symmetric).
        let corner = h[n - 1];
        // Sherman–Morrison split A = B + u·vᵀ with u = (γ, 0, …, 0, corner) and
        // v = (1, 0, …, 0, corner/γ); γ = −A[0][0] keeps B's first pivot away from cancellation.
        let gamma = -2.0 * (h[n - 1] + h[0]);
        let v_last = corner / gamma;
        let diagonal = |i: usize| {
            let d = 2.0 * (h[(i + n - 1) % n] + h[i]);
            if i == 0 {
                d - gamma
            } else if i == n - 1 {
                d - corner * v_last
            } else {
                d
            }
        };
        let mut lower = vec![0.0; n];
        let mut inv_pivot = vec![0.0; n];
        inv_pivot[0] = 1.0 / diagonal(0);
        for i in 1..n {
            lower[i] = h[i - 1] * inv_pivot[i - 1];
            inv_pivot[i] = 1.0 / (diagonal(i) - lower[i] * h[i - 1]);
        }
        let mut z = vec![0.0; n];
        z[0] = gamma;
        z[n - 1] = corner;
        solve_tridiagonal(&h, &lower, &inv_pivot, &mut z);
        let inv_denominator = 1.0 / (1.0 + z[0] + v_last * z[n - 1]);
        Ok(PeriodicKnots { x: x.to_vec(), period, h, lower, inv_pivot, z, v_last, inv_denominator })
    }

    /// The spline through `y` on these knots.
    pub fn fit(&self, y: &[f64]) -> Result<PeriodicSpline, InterpError> {
        let n = self.x.len();
        if y.len() != n {
            return Err(InterpError::LengthMismatch { knots: n, values: y.len() });
        }
        let h = &self.h;
        let mut m: Vec<f64> = (0..n)
            .map(|i| {
                let prev = (i + n - 1) % n;
                let next = (i + 1) % n;
                6.0 * ((y[next] - y[i]) / h[i] - (y[i] - y[prev]) / h[prev])
            })
            .collect();
        solve_tridiagonal(h, &self.lower, &self.inv_pivot, &mut m);
        let scale = (m[0] + self.v_last * m[n - 1]) * self.inv_denominator;
        for (mi, zi) in m.iter_mut().zip(&self.z) {
            *mi -= scale * zi;
        }
        Ok(PeriodicSpline { x: self.x.clone(), y: y.to_vec(), m, period: self.period })
    }
}

/// Overwrite `r` with B⁻¹·r, B the tridiagonal matrix with super- and sub-diagonal `h` (`h[i]` at
/// (i, i+1) and (i+1, i)) given by its LU factors: multipliers `lower` and reciprocal pivots.
fn solve_tridiagonal(h: &[f64], lower: &[f64], inv_pivot: &[f64], r: &mut [f64]) {
    let n = r.len();
    for i in 1..n {
        r[i] -= lower[i] * r[i - 1];
    }
    r[n - 1] *= inv_pivot[n - 1];
    for i in (0..n - 1).rev() {
        r[i] = (r[i] - h[i] * r[i + 1]) * inv_pivot[i];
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
    use rand::{RngExt, SeedableRng, rngs::StdRng};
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

    /// Random knots on [0, period): n sorted uniform draws, at least `min_gap` apart.
    fn random_knots(rng: &mut StdRng, n: usize, period: f64) -> Vec<f64> {
        loop {
            let mut x: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..period)).collect();
            x.sort_by(f64::total_cmp);
            let gaps = x.windows(2).map(|w| w[1] - w[0]).chain([x[0] + period - x[n - 1]]);
            if gaps.fold(f64::INFINITY, f64::min) > 1e-3 * period / n as f64 {
                return x;
            }
        }
    }

    /// The same cyclic system assembled densely and LU-solved by nalgebra.
    fn dense_second_derivatives(x: &[f64], period: f64, y: &[f64]) -> Vec<f64> {
        let n = x.len();
        let h = |i: usize| interval(x, period, i);
        let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut rhs = nalgebra::DVector::<f64>::zeros(n);
        for i in 0..n {
            let (prev, next) = ((i + n - 1) % n, (i + 1) % n);
            a[(i, prev)] += h(prev);
            a[(i, i)] += 2.0 * (h(prev) + h(i));
            a[(i, next)] += h(i);
            rhs[i] = 6.0 * ((y[next] - y[i]) / h(i) - (y[i] - y[prev]) / h(prev));
        }
        a.lu().solve(&rhs).unwrap().as_slice().to_vec()
    }

    /// Sherman–Morrison on the Thomas factors gives the dense solution to rounding: both solve a
    /// well-conditioned system (diagonally dominant, condition number ≲ 3·max h/min h), so 1e-12 of
    /// the largest |m| leaves room for the knot ratios drawn here.
    #[test]
    fn cyclic_solve_matches_dense_lu() {
        let mut rng = StdRng::seed_from_u64(0x5eed_2024);
        for n in [3, 4, 5, 8, 17, 64, 301] {
            for _ in 0..5 {
                let period = rng.random_range(0.5..10.0);
                let x0 = rng.random_range(-5.0..5.0);
                let x: Vec<f64> = random_knots(&mut rng, n, period).iter().map(|v| v + x0).collect();
                let y: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
                let got = PeriodicKnots::new(&x, period).unwrap().fit(&y).unwrap().m;
                let want = dense_second_derivatives(&x, period, &y);
                let scale = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                    assert!((g - w).abs() <= 1e-12 * scale, "n = {n}, m[{i}]: {g} vs {w}");
                }
            }
        }
    }

    /// At a knot the cubic's weights are a = 1, b = 0 and its correction terms vanish, so the
    /// tabulated value comes back bit for bit; an abscissa whole periods away only to the rounding
    /// of the shift itself (ulp(3·2π) ≈ 3.6e-15 times slopes up to about 3).
    #[test]
    fn spline_returns_the_tabulated_values() {
        let mut rng = StdRng::seed_from_u64(11);
        let x = random_knots(&mut rng, 97, TAU);
        let y: Vec<f64> = x.iter().map(|&v| (2.0 * v).sin() + 0.5 * (5.0 * v + 1.0).cos()).collect();
        let spline = PeriodicKnots::new(&x, TAU).unwrap().fit(&y).unwrap();
        for (xi, yi) in x.iter().zip(&y) {
            assert_eq!(spline.eval(*xi).0, *yi, "at {xi}");
            assert!((spline.eval(xi - 3.0 * TAU).0 - yi).abs() <= 1e-13, "at {xi} − 3 periods");
        }
    }

    /// Largest value and slope errors against sin and cos on a fine grid, and the largest interval.
    fn harmonic_errors(x: &[f64]) -> (f64, f64, f64) {
        let y: Vec<f64> = x.iter().map(|&v| v.sin()).collect();
        let spline = PeriodicKnots::new(x, TAU).unwrap().fit(&y).unwrap();
        let (mut value, mut slope) = (0.0f64, 0.0f64);
        for k in 0..4000 {
            let at = TAU * (k as f64 + 0.5) / 4000.0;
            let (v, s) = spline.eval(at);
            value = value.max((v - at.sin()).abs());
            slope = slope.max((s - at.cos()).abs());
        }
        let h_max = (0..x.len()).map(|i| interval(x, TAU, i)).fold(0.0, f64::max);
        (value, slope, h_max)
    }

    /// sin on non-uniform knots converges as h⁴ (value) and h³ (slope). Tolerances: the error bounds
    /// of cubic spline interpolation, ‖f − s‖ ≤ 5/384·h⁴·‖f⁗‖ and ‖f′ − s′‖ ≤ 1/24·h³·‖f⁗‖ with
    /// ‖f⁗‖ = 1 here (Hall & Meyer, J. Approx. Theory 16 (1976) 105–122; the periodic spline is
    /// the complete one with exact end slopes for a periodic f); and halving every interval divides
    /// the value error by 2⁴ = 16, accepted from 13 (observed order above 3.7).
    #[test]
    fn spline_converges_at_fourth_order() {
        let knots = |n: usize| -> Vec<f64> {
            // Smooth stretching, interval ratio up to about 2.3.
            (0..n).map(|i| TAU * i as f64 / n as f64).map(|t| t + 0.4 * t.sin()).collect()
        };
        let mut previous: Option<f64> = None;
        for n in [16, 32, 64, 128] {
            let (value, slope, h) = harmonic_errors(&knots(n));
            assert!(value <= 5.0 / 384.0 * h.powi(4), "n = {n}: value error {value:e}");
            assert!(slope <= h.powi(3) / 24.0, "n = {n}: slope error {slope:e}");
            if let Some(coarse) = previous {
                assert!(coarse / value > 13.0, "n = {n}: error ratio {}", coarse / value);
            }
            previous = Some(value);
        }
    }

    /// 7200 knots (0.05° steps): set up and fitted in well under a second (about half a millisecond;
    /// the dense factorisation took minutes on a 0.4 GB matrix), and as accurate as the h⁴ bound
    /// says; that bound (7.6e-15) is at the rounding level of the values, hence the few-ulp slack.
    #[test]
    fn fine_table_is_solved_in_linear_time() {
        let n = 7200;
        let x: Vec<f64> = (0..n).map(|j| TAU * j as f64 / n as f64).collect();
        let y: Vec<f64> = x.iter().map(|&v| v.cos()).collect();
        let start = std::time::Instant::now();
        let spline = PeriodicKnots::new(&x, TAU).unwrap().fit(&y).unwrap();
        let elapsed = start.elapsed();
        assert!(elapsed.as_secs_f64() < 1.0, "{elapsed:?}");
        assert!((spline.eval(0.0).0 - 1.0).abs() < 1e-15);
        let (value, slope, h) = harmonic_errors(&x);
        assert!(value <= 5.0 / 384.0 * h.powi(4) + 1e-15, "value error {value:e}");
        assert!(slope <= h.powi(3) / 24.0 + 1e-13, "slope error {slope:e}");
    }

    #[test]
    fn spline_rejects_bad_knots() {
        assert_eq!(PeriodicKnots::new(&[0.0, 1.0], 2.0).unwrap_err(), InterpError::TooFewKnots(2));
        assert!(PeriodicKnots::new(&[0.0, 2.0, 1.0], 3.0).is_err());
        assert!(PeriodicKnots::new(&[0.0, 1.0, 3.0], 3.0).is_err());
        assert!(PeriodicKnots::new(&[0.0, f64::NAN, 2.0], 3.0).is_err());
        assert!(PeriodicKnots::new(&[0.0, 1.0, 2.0], f64::NAN).is_err());
        assert_eq!(
            PeriodicKnots::new(&[0.0, 1.0, 2.0], 3.0).unwrap().fit(&[1.0, 2.0]).unwrap_err(),
            InterpError::LengthMismatch { knots: 3, values: 2 }
        );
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
