//! Surrogates of composite objectives: when the value is the mean level of many non-negative
//! components, value = mean_k 10·log10(c_k) + const, every component is modelled by a Gaussian
//! process (one correlation matrix shared by all, hyperparameters by maximum likelihood over a
//! subset of them) and the value is predicted by composing the predictions. The components are
//! smoother than their mean level — each may pass through zero where the level has a log
//! singularity — and each carries information the single value averages away.
//!
//! # Reference
//! Astudillo & Frazier (2019), Bayesian optimization of composite functions, ICML (composite
//! expected improvement); the per-component process is that of [`super::gp`].

use super::gp::{GpOptions, Hyper, Layout, embedded, fit_fixed};
use super::local::nelder_mead;
use super::{OptimError, Space};
use nalgebra::{DMatrix, DVector};

/// Components below this fraction of their data mean count as this fraction: a level floor 60 dB
/// below the mean, deep enough for any notch the data can resolve.
const FLOOR: f64 = 1e-6;

/// Gauss–Hermite nodes and weights for E[f(Z)], Z ~ N(0, 1) (8 points, probabilists' form; the
/// weights sum to one).
const HERMITE: [(f64, f64); 8] = [
    (-4.144_547_186_125_894, 1.126_145_383_753_677e-4),
    (-2.802_485_861_287_542, 9.635_220_120_788_268e-3),
    (-1.636_519_042_435_108, 1.172_399_076_617_591e-1),
    (-0.539_079_811_351_375, 3.730_122_576_790_774e-1),
    (0.539_079_811_351_375, 3.730_122_576_790_774e-1),
    (1.636_519_042_435_108, 1.172_399_076_617_591e-1),
    (2.802_485_861_287_542, 9.635_220_120_788_268e-3),
    (4.144_547_186_125_894, 1.126_145_383_753_677e-4),
];

/// The level of a component vector: mean_k 10·log10(c_k/s_k), s_k the data mean of component k.
/// One logarithm for all: the product is carried as mantissa × 2^exponent, renormalised as it goes.
fn level(c: impl Iterator<Item = f64>, scale: &[f64]) -> f64 {
    let (mut mantissa, mut exponent, mut n) = (1.0f64, 0i64, 0usize);
    for (v, s) in c.zip(scale) {
        mantissa *= v.max(FLOOR * s) / s;
        n += 1;
        if n % 16 == 0 {
            let bits = mantissa.to_bits();
            exponent += ((bits >> 52) & 0x7ff) as i64 - 1023;
            mantissa = f64::from_bits((bits & !(0x7ff << 52)) | (1023 << 52));
        }
    }
    10.0 * (mantissa.log10() + exponent as f64 * std::f64::consts::LOG10_2) / n as f64
}

/// The data every fit starts from: the components checked and scaled by their data means, and
/// the embedded coordinate differences of the points.
struct Prepared {
    /// Component k of point i over its data mean, n × m.
    y: DMatrix<f64>,
    /// Data mean of each component.
    scale: Vec<f64>,
    distances: Vec<DMatrix<(f64, f64)>>,
}

impl Prepared {
    fn new(space: &Space, x: &[Vec<f64>], components: &[Vec<f64>]) -> Result<Prepared, OptimError> {
        let n = x.len();
        let m = components.first().map_or(0, Vec::len);
        if n < 2 || components.len() != n || m == 0 || components.iter().any(|c| c.len() != m) {
            return Err(OptimError::Surrogate(format!("{n} points with {} component vectors", components.len())));
        }
        if let Some(&value) = components.iter().flatten().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(OptimError::NotFinite { what: "a component", value });
        }
        for (i, p) in x.iter().enumerate() {
            space.check(i, p)?;
        }
        let scale: Vec<f64> =
            (0..m).map(|k| (components.iter().map(|c| c[k]).sum::<f64>() / n as f64).max(f64::MIN_POSITIVE)).collect();
        let y = DMatrix::from_fn(n, m, |i, k| components[i][k] / scale[k]);
        let distances = (0..space.dim())
            .map(|j| DMatrix::from_fn(n, n, |i, k| embedded(x[i][j], x[k][j], space.periods()[j])))
            .collect();
        Ok(Prepared { y, scale, distances })
    }
}

/// Processes of every component on one set of points.
#[derive(Debug, Clone)]
pub struct ComponentModel {
    space: Space,
    x: Vec<Vec<f64>>,
    hyper: Hyper,
    /// Data mean of each component; components are modelled divided by it.
    scale: Vec<f64>,
    l: DMatrix<f64>,
    /// R⁻¹(Y − 1μᵀ), n × m.
    alpha: DMatrix<f64>,
    mu: Vec<f64>,
    sigma: Vec<f64>,
    l_inv_one: DVector<f64>,
    one_r_one: f64,
    /// Lowest level of the data, in the model's units.
    best: f64,
}

impl ComponentModel {
    /// Fits the processes of `components[i]` (one vector per point of `x`, all of one length m ≥ 1,
    /// finite and ≥ 0). Hyperparameters: those `options` searches, by maximum likelihood summed
    /// over at most `subset` evenly spaced components, one Nelder–Mead search from `start` (a
    /// previous fit's) or from the middle of every range.
    pub fn fit(
        space: &Space,
        x: &[Vec<f64>],
        components: &[Vec<f64>],
        options: &GpOptions,
        start: Option<&Hyper>,
        subset: usize,
    ) -> Result<ComponentModel, OptimError> {
        let Prepared { y, scale, distances } = Prepared::new(space, x, components)?;
        let m = scale.len();
        let stride = m.div_ceil(subset.max(1));
        let columns: Vec<usize> = (0..m).step_by(stride).collect();
        let y_sub = y.select_columns(&columns);
        let layout = Layout::new(options, space.dim());
        let step = layout.steps();
        let mut f = |p: &[f64]| fit_fixed(&distances, &y_sub, &layout.decode(p)).map_or(f64::INFINITY, |s| s.nll);
        let p0 = start.map_or_else(|| layout.middle(), |h| layout.encode(h));
        let found = nelder_mead(&mut f, &p0, &step, 60 + 40 * (step.len() - 1), 1e-6);
        let hyper = layout.decode(&found.x);
        ComponentModel::assemble(space, x, components, &distances, y, scale, hyper)
    }

    /// The processes of `components[i]` with the hyperparameters `hyper` of another fit on the same
    /// points (a constraint's or a second objective's processes sharing the objective's
    /// correlation): no likelihood search.
    pub fn with_hyperparameters(
        space: &Space,
        x: &[Vec<f64>],
        components: &[Vec<f64>],
        hyper: &Hyper,
    ) -> Result<ComponentModel, OptimError> {
        let Prepared { y, scale, distances } = Prepared::new(space, x, components)?;
        ComponentModel::assemble(space, x, components, &distances, y, scale, hyper.clone())
    }

    fn assemble(
        space: &Space,
        x: &[Vec<f64>],
        components: &[Vec<f64>],
        distances: &[DMatrix<(f64, f64)>],
        y: DMatrix<f64>,
        scale: Vec<f64>,
        hyper: Hyper,
    ) -> Result<ComponentModel, OptimError> {
        let s = fit_fixed(distances, &y, &hyper)
            .ok_or_else(|| OptimError::Surrogate("component correlation matrix not positive definite".into()))?;
        let best = components.iter().map(|c| level(c.iter().copied(), &scale)).fold(f64::INFINITY, f64::min);
        Ok(ComponentModel {
            space: space.clone(),
            x: x.to_vec(),
            hyper,
            scale,
            l: s.l,
            alpha: s.alpha,
            mu: s.mu,
            sigma: s.sigma2.iter().map(|v| v.sqrt()).collect(),
            l_inv_one: s.l_inv_one,
            one_r_one: s.one_r_one,
            best,
        })
    }

    /// The correlations of `x` with the data and the common standardised deviation s(x) there
    /// (component k's standard deviation is s(x)·σ_k·scale_k): the same for every model fitted on
    /// the same points with the same hyperparameters ([`ComponentModel::with_hyperparameters`]).
    pub fn shared(&self, x: &[f64]) -> Shared {
        let p = self.space.periods();
        let r = DVector::from_iterator(
            self.x.len(),
            self.x.iter().map(|xi| self.hyper.kernel((0..x.len()).map(|j| embedded(x[j], xi[j], p[j])))),
        );
        let v = self.l.solve_lower_triangular(&r).expect("Cholesky factor is non-singular");
        let u = 1.0 - self.l_inv_one.dot(&v);
        let s2 = self.hyper.variance() - v.dot(&v) + u * u / self.one_r_one;
        Shared { r, s: s2.max(0.0).sqrt() }
    }

    /// Predicted means of the components (in their units) at the point of `at`.
    fn means(&self, at: &Shared) -> Vec<f64> {
        let means = self.alpha.tr_mul(&at.r);
        means.iter().zip(&self.mu).zip(&self.scale).map(|((a, mu), s)| (mu + a) * s).collect()
    }

    fn predict(&self, x: &[f64]) -> (Vec<f64>, f64) {
        let at = self.shared(x);
        (self.means(&at), at.s)
    }

    /// The shared hyperparameters fitted.
    pub fn hyperparameters(&self) -> &Hyper {
        &self.hyper
    }

    /// Predicted level of the mean components at `x`, relative to the data's lowest [dB].
    pub fn mean_level(&self, x: &[f64]) -> f64 {
        let (means, _) = self.predict(x);
        level(means.into_iter(), &self.scale) - self.best
    }

    /// Composite expected improvement over the data's lowest level [dB], the components' errors
    /// taken as fully correlated (one standard normal for all): E[max(0, best − level(μ + Zσ))] by
    /// 8-point Gauss–Hermite quadrature.
    pub fn expected_improvement(&self, x: &[f64]) -> f64 {
        self.expected_improvement_below(x, self.best)
    }

    /// The level of a component vector in the model's units (those of `best`, `mean_level` + the
    /// data's lowest, and `node_levels`) [dB].
    pub fn level_of(&self, components: &[f64]) -> f64 {
        level(components.iter().copied(), &self.scale)
    }

    /// Composite expected improvement below `best`, a level in the model's units ([`level_of`]
    /// of a data point: the lowest feasible one, say) [dB].
    ///
    /// [`level_of`]: ComponentModel::level_of
    pub fn expected_improvement_below(&self, x: &[f64], best: f64) -> f64 {
        self.expected_improvement_below_at(&self.shared(x), best)
    }

    /// [`ComponentModel::expected_improvement_below`] at the point of `at`.
    pub fn expected_improvement_below_at(&self, at: &Shared, best: f64) -> f64 {
        self.node_levels_at(at).iter().zip(&HERMITE).map(|(l, &(_, w))| w * (best - l).max(0.0)).sum()
    }

    /// The predicted level at the 8 Gauss–Hermite nodes z of one standard normal shared by every
    /// component, level(μ + zσ), with the nodes' weights in [`HERMITE`] order (model units) [dB].
    pub fn node_levels(&self, x: &[f64]) -> [f64; 8] {
        self.node_levels_at(&self.shared(x))
    }

    /// [`ComponentModel::node_levels`] at the point of `at`.
    pub fn node_levels_at(&self, at: &Shared) -> [f64; 8] {
        let (means, s) = (self.means(at), at.s);
        HERMITE.map(|(z, _)| {
            let c = means.iter().zip(&self.sigma).zip(&self.scale).map(|((m, sd), sc)| m + z * s * sd * sc);
            level(c, &self.scale)
        })
    }

    /// Probability that no component exceeds 1 (a constraint in units of its limit), the errors
    /// fully correlated as in the expected improvement: every component rises with the one
    /// standard normal Z, so the event is Z ≤ min_k (1 − μ_k)/σ_k and its probability Φ of that.
    pub fn probability_within_limit(&self, x: &[f64]) -> f64 {
        self.probability_within_limit_at(&self.shared(x))
    }

    /// [`ComponentModel::probability_within_limit`] at the point of `at`, which must come from a
    /// model on the same points and hyperparameters.
    pub fn probability_within_limit_at(&self, at: &Shared) -> f64 {
        let (means, s) = (self.means(at), at.s);
        let z = means
            .iter()
            .zip(&self.sigma)
            .zip(&self.scale)
            .map(|((m, sd), sc)| {
                let spread = s * sd * sc;
                if spread > 0.0 {
                    (1.0 - m) / spread
                } else if *m <= 1.0 {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                }
            })
            .fold(f64::INFINITY, f64::min);
        if z == f64::INFINITY {
            1.0
        } else if z == f64::NEG_INFINITY {
            0.0
        } else {
            super::ei::norm_cdf(z)
        }
    }
}

/// What every model on the same points and hyperparameters shares at one point
/// ([`ComponentModel::shared`]): the correlations with the data and the standardised deviation.
#[derive(Debug, Clone)]
pub struct Shared {
    r: DVector<f64>,
    s: f64,
}

/// Gauss–Hermite weights of [`ComponentModel::node_levels`]' nodes, in order.
pub fn node_weights() -> [f64; 8] {
    HERMITE.map(|(_, w)| w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::gp::Interactions;
    use crate::optim::{Driver, Method, Objective, ObjectiveError, StopRules, SurrogateKind, SurrogateSearch};
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    use rustfft::num_complex::Complex64;

    /// Mean level of m interference patterns |a_0 + Σ_k a_k e^{2i·x_k}|² (three variables of period
    /// π, random complex a): each component is a quadratic form in the embedding, like the mean
    /// square of coherent sources whose phases are the variables.
    struct Interference {
        a: Vec<Vec<Complex64>>,
    }

    impl Interference {
        fn new(m: usize, seed: u64) -> Interference {
            let mut rng = StdRng::seed_from_u64(seed);
            let a = (0..m)
                .map(|_| {
                    (0..4).map(|_| Complex64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))).collect()
                })
                .collect();
            Interference { a }
        }

        fn components(&self, x: &[f64]) -> Vec<f64> {
            self.a
                .iter()
                .map(|a| {
                    let z = a[0] + (0..3).map(|k| a[k + 1] * Complex64::from_polar(1.0, 2.0 * x[k])).sum::<Complex64>();
                    z.norm_sqr()
                })
                .collect()
        }
    }

    impl Objective for Interference {
        fn dim(&self) -> usize {
            3
        }

        fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
            let c = self.components(x);
            Ok(c.iter().map(|v| 10.0 * v.log10()).sum::<f64>() / c.len() as f64)
        }

        fn has_components(&self) -> bool {
            true
        }

        fn evaluate_batch_components(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
            points.iter().map(|x| Ok((self.evaluate(x)?, self.components(x)))).collect()
        }
    }

    fn uniform(rng: &mut StdRng) -> Vec<f64> {
        (0..3).map(|_| rng.random_range(-1.5..1.5)).collect()
    }

    /// The one-log level equals the mean of the logarithms (1e-9 dB) across 200 factors spanning
    /// twelve decades.
    #[test]
    fn level_is_the_mean_of_logarithms() {
        let c: Vec<f64> = (0..200).map(|i| 10f64.powf(-6.0 + 0.06 * i as f64)).collect();
        let scale = vec![1.0; 200];
        let direct = c.iter().map(|v| 10.0 * v.log10()).sum::<f64>() / 200.0;
        assert!((level(c.iter().copied(), &scale) - direct).abs() < 1e-9);
    }

    /// From 30 points, level differences between held-out points are predicted within 0.1 dB
    /// (worst of 100; the components lie in the span of the additive kernel).
    #[test]
    fn component_model_predicts_levels() {
        let f = Interference::new(40, 2);
        let space = Space::uniform(3, std::f64::consts::PI).unwrap();
        let mut rng = StdRng::seed_from_u64(9);
        let x: Vec<Vec<f64>> = (0..30).map(|_| uniform(&mut rng)).collect();
        let c: Vec<Vec<f64>> = x.iter().map(|p| f.components(p)).collect();
        let options = GpOptions::default();
        let start =
            Hyper { theta: vec![1.0; 3], nugget: 1e-8, additive: 1.0, interactions: Interactions::Pairs, second: 0.0 };
        let model = ComponentModel::fit(&space, &x, &c, &options, Some(&start), 24).unwrap();
        let origin = vec![0.0; 3];
        let (p0, t0) = (model.mean_level(&origin), f.evaluate(&origin).unwrap());
        let worst = (0..100)
            .map(|_| uniform(&mut rng))
            .map(|p| ((model.mean_level(&p) - p0) - (f.evaluate(&p).unwrap() - t0)).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.1, "worst level error {worst} dB");
    }

    /// Modelling the components beats modelling the value: on 60 interference patterns, after 45
    /// evaluations, the component GP ends within 0.6 dB of the minimum (reference: 20 000-evaluation
    /// multi-start compass search) and below the scalar GP on the warped value, for each of three
    /// seeds (measured: 0.30, 0.14, 0.55 against 0.94, 1.19, 1.15 dB).
    #[test]
    fn composite_search_beats_the_scalar_one() {
        let f = Interference::new(60, 4);
        let space = Space::uniform(3, std::f64::consts::PI).unwrap();
        let mut reference = Method::Multistart.optimizer(&space, 0, 1, None).unwrap();
        let r = Driver::new(space.clone(), StopRules::budget(20_000))
            .run(&f, reference.as_mut(), &mut |_| {})
            .unwrap()
            .best_value
            .unwrap();
        for seed in 0..3 {
            let gap = |composite: bool| {
                let mut gp = SurrogateSearch::new(SurrogateKind::Gp, &space, seed, 1);
                gp.warp_scale = Some(10.0 / std::f64::consts::LN_10);
                gp.composite = composite;
                let out = Driver::new(space.clone(), StopRules::budget(45)).run(&f, &mut gp, &mut |_| {}).unwrap();
                out.best_value.unwrap() - r
            };
            let (components, scalar) = (gap(true), gap(false));
            assert!(components < 0.6 && components < scalar, "seed {seed}: {components} against {scalar} dB");
        }
    }
}
