//! Gaussian-process (kriging) surrogate on periodic variables: a squared-exponential kernel on the
//! (cos 2πx/P, sin 2πx/P) embedding e(x) of every variable, one length scale shared by all variables
//! or one per variable, optionally plus a weighted additive kernel of order two on the same
//! embedding, a constant mean estimated by generalised least squares, a nugget, and
//! maximum-likelihood hyperparameters from several Nelder–Mead starts on the concentrated likelihood.
//!
//! The additive part, 1 + Σ_j c_j/d + Σ_{j<k} c_j c_k/C(d, 2) with c_j = cos(2π(x_j − x′_j)/P_j)
//! (normalised to one at coincidence), spans the constant, the first harmonic of every variable and
//! the products of the first harmonics of every pair: a Bayesian trend of first-order
//! trigonometric polynomials with pairwise interactions. Functions that are nearly of that form
//! (the power of a few coherent sources whose phases are the variables is exactly so) are learnt
//! from few points, and the squared-exponential part models what is left locally.
//!
//! Written on nalgebra rather than egobox-gp: the embedding needs one length scale tied across each
//! pair of embedded coordinates, and n ≤ a few hundred points keeps dense Cholesky cheap.
//!
//! # Reference
//! Jones, Schonlau & Welch (1998), J. Global Optim. 13 (EGO; concentrated likelihood, eqs. 2–6,
//! predictor and its error, eqs. 7–9); Forrester, Sóbester & Keane (2008), *Engineering Design via
//! Surrogate Modelling*, §2.4 and §3 (likelihood, nugget/regression constant).

use super::local::nelder_mead;
use super::{OptimError, Space};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, RngExt};

/// Hyperparameter search (defaults in brackets).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpOptions {
    /// Random Nelder–Mead starts of the likelihood search besides the warm start [3].
    pub restarts: usize,
    /// Bounds of log10 θ, θ the inverse squared length scale on the embedding [−2, 2]: θ = 100
    /// decorrelates within ≈ 2 % of a period, θ = 0.01 is nearly flat.
    pub log10_theta: (f64, f64),
    /// Bounds of log10 of the nugget added to the correlation matrix [−10, −6]: enough for
    /// conditioning and for an objective summed in single precision, small enough that the
    /// predictor still interpolates a notch a few hundredths of the data range deep.
    pub log10_nugget: (f64, f64),
    /// Likelihood evaluations per start [60 + 40 per hyperparameter beyond the first].
    pub evaluations_per_start: Option<usize>,
    /// One length scale shared by every variable [true]: with the few tens of points of a small
    /// budget it is estimated far more reliably than one per variable (quad, three sectors, 10 m
    /// ground grid, 20 seeds each: 29 against 19 of 60 runs within 0.5 dB after 45 evaluations).
    pub isotropic: bool,
    /// Add the order-two additive kernel, its weight ρ fitted by maximum likelihood within
    /// `log10_additive` [true]. Quad, thesis ground, 20 seeds, 45 evaluations: within 0.5 dB of the
    /// reference in 19, 12, 10 runs (front, port, starboard) with it, 15, 6, 2 without.
    pub additive: bool,
    /// Bounds of log10 ρ, the additive kernel's variance relative to the squared exponential's
    /// [−3, 3].
    pub log10_additive: (f64, f64),
    /// The additive kernel's span [`Interactions::Pairs`].
    pub interactions: Interactions,
    /// Bounds of log10 β, the second harmonics' weight with [`Interactions::Differences`] [−2, 1].
    pub log10_second: (f64, f64),
}

impl Default for GpOptions {
    fn default() -> Self {
        GpOptions {
            restarts: 3,
            log10_theta: (-2.0, 2.0),
            log10_nugget: (-10.0, -6.0),
            evaluations_per_start: None,
            isotropic: true,
            additive: true,
            log10_additive: (-3.0, 3.0),
            interactions: Interactions::Pairs,
            log10_second: (-2.0, 1.0),
        }
    }
}

/// Hyperparameters of a fitted process.
#[derive(Debug, Clone, PartialEq)]
pub struct Hyper {
    /// Inverse squared length scales θ_j on the embedding, one per variable.
    pub theta: Vec<f64>,
    /// Nugget λ added to the diagonal.
    pub nugget: f64,
    /// Weight ρ of the additive kernel (0: none).
    pub additive: f64,
    /// Which harmonic interactions the additive kernel spans.
    pub interactions: Interactions,
    /// Weight β of the second harmonics of the differences relative to the first
    /// ([`Interactions::Differences`] only).
    pub second: f64,
}

/// The span of the additive kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interactions {
    /// The first harmonic of every variable and the products of those of every pair (order-two
    /// additive kernel): sums and differences of pairs of angles.
    Pairs,
    /// The first harmonic of every pairwise difference of the angles, a reference angle at 0
    /// included (1 + d + C(d, 2) cosines and sines): for functions of relative phases, invariant
    /// under a common shift of all angles and the reference — the power of coherent sources.
    Differences,
}

impl Hyper {
    /// Kernel value from the per-variable (cos φ_j, sin φ_j) of two points.
    pub(super) fn kernel(&self, pairs: impl Iterator<Item = (f64, f64)>) -> f64 {
        let (mut s, mut c1, mut c2, mut s1, mut d) = (0.0, 0.0, 0.0, 0.0, 0usize);
        let (mut cc2, mut ss2) = (0.0, 0.0);
        for ((c, sn), t) in pairs.zip(&self.theta) {
            s += t * (2.0 - 2.0 * c);
            c1 += c;
            c2 += c * c;
            s1 += sn;
            cc2 += 2.0 * c * c - 1.0;
            ss2 += 2.0 * sn * c;
            d += 1;
        }
        if self.additive == 0.0 {
            return (-s).exp();
        }
        let df = d as f64;
        let a = match self.interactions {
            // |1 + Σ_j e^{iφ_j}|²/(d + 1)²: the span of cos and sin of every pairwise difference,
            // the reference variable at 0 included,
            // and β times the same of the doubled angles
            Interactions::Differences => {
                let beta = self.second;
                (((1.0 + c1).powi(2) + s1 * s1) + beta * ((1.0 + cc2).powi(2) + ss2 * ss2))
                    / ((1.0 + beta) * (df + 1.0).powi(2))
            }
            // (1 + Σ_j c_j/d + Σ_{j<k} c_j c_k/C(d, 2)) normalised to one at coincidence
            Interactions::Pairs if d > 1 => {
                let pairs = (d * (d - 1) / 2) as f64;
                (1.0 + c1 / df + 0.5 * (c1 * c1 - c2) / pairs) / 3.0
            }
            Interactions::Pairs => 0.5 * (1.0 + c1),
        };
        (-s).exp() + self.additive * a
    }

    /// Prior variance of a point, in units of σ².
    pub(super) fn variance(&self) -> f64 {
        1.0 + self.additive
    }
}

/// The hyperparameters a fit searches, as log10 values within bounds: θ (one, or one per
/// variable), the nugget, then the additive weight ρ and the second-harmonic weight β when used.
pub(super) struct Layout {
    dim: usize,
    thetas: usize,
    additive: bool,
    second: bool,
    interactions: Interactions,
    pub(super) bounds: Vec<(f64, f64)>,
}

impl Layout {
    pub(super) fn new(options: &GpOptions, dim: usize) -> Layout {
        let thetas = if options.isotropic { 1 } else { dim };
        let second = options.additive && options.interactions == Interactions::Differences;
        let mut bounds = vec![options.log10_theta; thetas];
        bounds.push(options.log10_nugget);
        if options.additive {
            bounds.push(options.log10_additive);
        }
        if second {
            bounds.push(options.log10_second);
        }
        Layout { dim, thetas, additive: options.additive, second, interactions: options.interactions, bounds }
    }

    pub(super) fn decode(&self, p: &[f64]) -> Hyper {
        let v = |i: usize| 10f64.powf(p[i].clamp(self.bounds[i].0, self.bounds[i].1));
        let t = self.thetas;
        Hyper {
            theta: (0..self.dim).map(|j| v(j.min(t - 1))).collect(),
            nugget: v(t),
            additive: if self.additive { v(t + 1) } else { 0.0 },
            interactions: self.interactions,
            second: if self.second { v(t + 2) } else { 0.0 },
        }
    }

    /// The parameters of `h` (a mean log10 θ when one is shared); a weight that is off in `h`
    /// starts at the middle of its range.
    pub(super) fn encode(&self, h: &Hyper) -> Vec<f64> {
        let log = |v: f64, i: usize| if v > 0.0 { v.log10() } else { 0.5 * (self.bounds[i].0 + self.bounds[i].1) };
        let mut p: Vec<f64> = if self.thetas == 1 {
            vec![h.theta.iter().map(|t| t.log10()).sum::<f64>() / h.theta.len() as f64]
        } else {
            h.theta.iter().map(|t| t.log10()).collect()
        };
        p.push(h.nugget.log10());
        if self.additive {
            p.push(log(h.additive, p.len()));
        }
        if self.second {
            p.push(log(h.second, p.len()));
        }
        p
    }

    /// Every parameter at the middle of its range.
    pub(super) fn middle(&self) -> Vec<f64> {
        self.bounds.iter().map(|(lo, hi)| 0.5 * (lo + hi)).collect()
    }

    /// Initial Nelder–Mead steps: half a decade for θ, a decade for the others.
    pub(super) fn steps(&self) -> Vec<f64> {
        (0..self.bounds.len()).map(|i| if i < self.thetas { 0.5 } else { 1.0 }).collect()
    }
}

/// A fitted process.
#[derive(Debug, Clone)]
pub struct Gp {
    space: Space,
    x: Vec<Vec<f64>>,
    hyper: Hyper,
    y_offset: f64,
    y_scale: f64,
    mu: f64,
    sigma2: f64,
    l: DMatrix<f64>,
    /// R⁻¹(y − μ1), L⁻¹1, 1ᵀR⁻¹1 (standardised y).
    alpha: DVector<f64>,
    l_inv_one: DVector<f64>,
    one_r_one: f64,
    /// Concentrated negative log-likelihood at the fitted hyperparameters.
    nll: f64,
}

/// (cos φ, sin φ) of the angle φ = 2π(a − b)/P between two values of one variable: the embedded
/// dot product and cross product; |e(a) − e(b)|² = 2 − 2 cos φ.
pub(super) fn embedded(a: f64, b: f64, period: f64) -> (f64, f64) {
    let (s, c) = (std::f64::consts::TAU * (a - b) / period).sin_cos();
    (c, s)
}

/// One correlation matrix fitted to one or more columns of values: Cholesky factor, GLS mean and
/// variance of each column, R⁻¹(Y − 1μᵀ), and the concentrated negative log-likelihood summed
/// over the columns.
pub(super) struct Fit {
    pub(super) l: DMatrix<f64>,
    pub(super) alpha: DMatrix<f64>,
    pub(super) l_inv_one: DVector<f64>,
    pub(super) one_r_one: f64,
    pub(super) mu: Vec<f64>,
    pub(super) sigma2: Vec<f64>,
    pub(super) nll: f64,
}

/// Cholesky of R = K + λI and the GLS estimates of every column of `y`; None when R is not
/// positive definite.
pub(super) fn fit_fixed(embedded: &[DMatrix<(f64, f64)>], y: &DMatrix<f64>, hyper: &Hyper) -> Option<Fit> {
    let (n, m) = y.shape();
    let mut r = DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        for k in 0..i {
            let c = hyper.kernel(embedded.iter().map(|d| d[(i, k)]));
            r[(i, k)] = c;
            r[(k, i)] = c;
        }
        r[(i, i)] = hyper.variance() + hyper.nugget;
    }
    let chol = r.cholesky()?;
    let l = chol.l();
    let ones = DVector::from_element(n, 1.0);
    let l_inv_one = l.solve_lower_triangular(&ones)?;
    let l_inv_y = l.solve_lower_triangular(y)?;
    let one_r_one = l_inv_one.dot(&l_inv_one);
    let log_det: f64 = 2.0 * (0..n).map(|i| l[(i, i)].ln()).sum::<f64>();
    let (mut mu, mut sigma2) = (Vec::with_capacity(m), Vec::with_capacity(m));
    let mut nll = 0.0;
    let mut centred = y.clone();
    for k in 0..m {
        let mk = l_inv_one.dot(&l_inv_y.column(k)) / one_r_one;
        let res = l_inv_y.column(k) - &l_inv_one * mk;
        let s2 = (res.dot(&res) / n as f64).max(1e-300);
        nll += 0.5 * (n as f64 * s2.ln() + log_det);
        centred.column_mut(k).add_scalar_mut(-mk);
        mu.push(mk);
        sigma2.push(s2);
    }
    let alpha = chol.solve(&centred);
    Some(Fit { l, alpha, l_inv_one, one_r_one, mu, sigma2, nll })
}

impl Gp {
    /// Maximum-likelihood fit to values `y` at points `x` (≥ 2 points, finite values). `warm` is a
    /// previous fit's hyperparameters, tried as one more start.
    pub fn fit<R: Rng + ?Sized>(
        space: &Space,
        x: &[Vec<f64>],
        y: &[f64],
        options: &GpOptions,
        warm: Option<&Hyper>,
        rng: &mut R,
    ) -> Result<Gp, OptimError> {
        let (distances, ys, offset, scale) = prepare(space, x, y)?;
        let layout = Layout::new(options, space.dim());
        let mut starts: Vec<Vec<f64>> = Vec::new();
        if let Some(h) = warm {
            starts.push(layout.encode(h));
        }
        // one start with every parameter at the geometric middle of its range
        starts.push(layout.middle());
        for _ in 0..options.restarts {
            starts.push(layout.bounds.iter().map(|&(lo, hi)| rng.random_range(lo..hi)).collect());
        }
        let step = layout.steps();
        let budget = options.evaluations_per_start.unwrap_or(60 + 40 * step.len().saturating_sub(1));
        let mut best: Option<(Vec<f64>, f64)> = None;
        for s in starts {
            let mut f = |p: &[f64]| fit_fixed(&distances, &ys, &layout.decode(p)).map_or(f64::INFINITY, |fit| fit.nll);
            let m = nelder_mead(&mut f, &s, &step, budget, 1e-6);
            if best.as_ref().is_none_or(|(_, v)| m.value < *v) {
                best = Some((m.x, m.value));
            }
        }
        let (p, _) = best.expect("at least one start");
        Gp::assemble(space, x, &distances, &ys, offset, scale, layout.decode(&p))
    }

    /// A fit with given hyperparameters (kriging believer: the same process with one more point).
    pub fn with_hyperparameters(space: &Space, x: &[Vec<f64>], y: &[f64], hyper: &Hyper) -> Result<Gp, OptimError> {
        let (distances, ys, offset, scale) = prepare(space, x, y)?;
        Gp::assemble(space, x, &distances, &ys, offset, scale, hyper.clone())
    }

    fn assemble(
        space: &Space,
        x: &[Vec<f64>],
        distances: &[DMatrix<(f64, f64)>],
        ys: &DMatrix<f64>,
        y_offset: f64,
        y_scale: f64,
        hyper: Hyper,
    ) -> Result<Gp, OptimError> {
        let fit = fit_fixed(distances, ys, &hyper)
            .ok_or_else(|| OptimError::Surrogate("correlation matrix not positive definite".into()))?;
        Ok(Gp {
            space: space.clone(),
            x: x.to_vec(),
            hyper,
            y_offset,
            y_scale,
            mu: fit.mu[0],
            sigma2: fit.sigma2[0],
            l: fit.l,
            alpha: fit.alpha.column(0).into_owned(),
            l_inv_one: fit.l_inv_one,
            one_r_one: fit.one_r_one,
            nll: fit.nll,
        })
    }

    /// Predictive mean and standard deviation of the latent function at `x`, in the units of y.
    pub fn predict(&self, x: &[f64]) -> (f64, f64) {
        let p = self.space.periods();
        let r = DVector::from_iterator(
            self.x.len(),
            self.x.iter().map(|xi| self.hyper.kernel((0..x.len()).map(|j| embedded(x[j], xi[j], p[j])))),
        );
        let mean = self.mu + r.dot(&self.alpha);
        let v = self.l.solve_lower_triangular(&r).expect("Cholesky factor is non-singular");
        let u = 1.0 - self.l_inv_one.dot(&v);
        let var = self.sigma2 * (self.hyper.variance() - v.dot(&v) + u * u / self.one_r_one);
        (self.y_offset + self.y_scale * mean, self.y_scale * var.max(0.0).sqrt())
    }

    /// The fitted hyperparameters.
    pub fn hyperparameters(&self) -> &Hyper {
        &self.hyper
    }

    /// Concentrated negative log-likelihood of the standardised data.
    pub fn negative_log_likelihood(&self) -> f64 {
        self.nll
    }
}

type Prepared = (Vec<DMatrix<(f64, f64)>>, DMatrix<f64>, f64, f64);

/// Per-variable (cos, sin) matrices of the pairwise angles and the standardised values (one column).
fn prepare(space: &Space, x: &[Vec<f64>], y: &[f64]) -> Result<Prepared, OptimError> {
    if x.len() != y.len() || x.len() < 2 {
        return Err(OptimError::Surrogate(format!("{} points and {} values (need ≥ 2)", x.len(), y.len())));
    }
    for (i, p) in x.iter().enumerate() {
        space.check(i, p)?;
    }
    if let Some(&value) = y.iter().find(|v| !v.is_finite()) {
        return Err(OptimError::NotFinite { what: "a training value", value });
    }
    let n = x.len();
    let distances = (0..space.dim())
        .map(|j| DMatrix::from_fn(n, n, |i, k| embedded(x[i][j], x[k][j], space.periods()[j])))
        .collect();
    let offset = y.iter().sum::<f64>() / n as f64;
    let sd = (y.iter().map(|v| (v - offset).powi(2)).sum::<f64>() / n as f64).sqrt();
    let scale = if sd > 0.0 { sd } else { 1.0 };
    let ys = DMatrix::from_iterator(n, 1, y.iter().map(|v| (v - offset) / scale));
    Ok((distances, ys, offset, scale))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{SeedableRng, rngs::StdRng};

    /// The predictor interpolates its data (to 1e-3 of the data range; the nugget is ≤ 1e-6), is
    /// periodic (equal at x and x + P to 1e-12) and its error is small at data, larger between.
    #[test]
    fn interpolates_and_is_periodic() {
        let space = Space::uniform(1, 2.0).unwrap();
        let x: Vec<Vec<f64>> = (0..8).map(|i| vec![-1.0 + 0.25 * i as f64]).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|p| (std::f64::consts::PI * p[0]).sin() + 0.3 * (std::f64::consts::TAU * p[0]).cos())
            .collect();
        let gp = Gp::fit(&space, &x, &y, &GpOptions::default(), None, &mut StdRng::seed_from_u64(3)).unwrap();
        let range = 2.0;
        for (p, v) in x.iter().zip(&y) {
            assert!((gp.predict(p).0 - v).abs() < 1e-3 * range);
        }
        let (a, b) = (gp.predict(&[0.3]), gp.predict(&[2.3]));
        assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12);
        assert!(gp.predict(&[0.125]).1 > gp.predict(&[0.0]).1);
    }

    /// A first-order trigonometric polynomial with pairwise interactions (19 coefficients in three
    /// variables) is learnt from 30 points by the additive kernel: worst held-out error below 0.1 %
    /// of the data range (measured 1e-7), where the squared exponential alone exceeds 1 % (4 %).
    #[test]
    fn additive_kernel_learns_pairwise_harmonics() {
        let space = Space::uniform(3, std::f64::consts::PI).unwrap();
        let f = |x: &[f64]| {
            let c = |v: f64| (2.0 * v).cos();
            let s = |v: f64| (2.0 * v).sin();
            2.0 + c(x[0]) - 0.7 * s(x[1]) + 0.5 * (2.0 * (x[1] - x[2])).sin() + 0.8 * c(x[0]) * s(x[2])
                - 0.6 * (2.0 * (x[0] + x[1])).cos()
        };
        let mut rng = StdRng::seed_from_u64(5);
        let mut draw = |n: usize| -> Vec<Vec<f64>> {
            (0..n).map(|_| (0..3).map(|_| rng.random_range(-1.5..1.5)).collect()).collect()
        };
        let (train, test) = (draw(30), draw(200));
        let y: Vec<f64> = train.iter().map(|p| f(p)).collect();
        let worst = |options: &GpOptions| {
            let gp = Gp::fit(&space, &train, &y, options, None, &mut StdRng::seed_from_u64(1)).unwrap();
            test.iter().map(|p| (gp.predict(p).0 - f(p)).abs()).fold(0.0, f64::max)
        };
        let range = 6.0;
        let with = worst(&GpOptions::default());
        let without = worst(&GpOptions { additive: false, ..GpOptions::default() });
        assert!(with < 1e-3 * range, "additive kernel: worst error {with}");
        assert!(without > 1e-2 * range, "squared exponential alone: worst error {without}");
    }

    /// A function of the pairwise differences of three angles and a reference at 0 (first and
    /// second harmonics, like the power of four coherent sources) is learnt from 30 points by the
    /// difference kernel: worst held-out error below 0.1 % of the data range (measured 2e-6),
    /// where the order-two additive kernel (19 first-harmonic terms, no second harmonics) exceeds
    /// 1 % (measured 12 %).
    #[test]
    fn difference_kernel_learns_relative_phase_functions() {
        let period = std::f64::consts::PI;
        let f = |x: &[f64]| {
            let t = [0.0, 2.0 * x[0], 2.0 * x[1], 2.0 * x[2]];
            2.0 + (t[1] - 0.4).cos() + 0.8 * (t[2] - t[3]).sin() - 0.6 * (t[1] - t[3] + 1.0).cos()
                + 0.2 * (2.0 * (t[1] - t[2])).cos()
        };
        let mut rng = StdRng::seed_from_u64(8);
        let mut draw = |n: usize| -> Vec<Vec<f64>> {
            (0..n).map(|_| (0..3).map(|_| rng.random_range(-1.5..1.5)).collect()).collect()
        };
        let (train, test) = (draw(30), draw(200));
        let y: Vec<f64> = train.iter().map(|p| f(p)).collect();
        let worst = |space: &Space| {
            let options = GpOptions {
                interactions: if space.is_relative() { Interactions::Differences } else { Interactions::Pairs },
                ..GpOptions::default()
            };
            let gp = Gp::fit(space, &train, &y, &options, None, &mut StdRng::seed_from_u64(1)).unwrap();
            test.iter().map(|p| (gp.predict(p).0 - f(p)).abs()).fold(0.0, f64::max)
        };
        let range = 5.0;
        let differences = worst(&Space::relative_phases(3, period).unwrap());
        let pairs = worst(&Space::uniform(3, period).unwrap());
        assert!(differences < 1e-3 * range, "difference kernel: worst error {differences}");
        assert!(pairs > 1e-2 * range, "pairs kernel: worst error {pairs}");
    }
}
