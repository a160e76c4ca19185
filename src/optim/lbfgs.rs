//! Multi-start L-BFGS on an objective's analytic gradient, as ask and tell: one point per ask
//! (a random start or a line-search trial), its value and gradient told back.
//!
//! On the torus of phases the objective is smooth and periodic, so the search runs on the
//! universal cover (the driver wraps every point it evaluates). Each start descends until the
//! gradient or the decrease vanishes, or a line search fails, then the next start is drawn. In
//! 7–17 phases a step costs one evaluation of value and gradient (about four evaluations of the
//! sector objective), where a compass poll costs 2·d.
//!
//! Written here rather than taken from `argmin`: its solvers own the loop, while the driver's
//! budget, cancellation, progress and history need the ask-and-tell shape.
//!
//! # Reference
//! Nocedal & Wright (2006), *Numerical Optimization*, 2nd ed., Algorithm 7.4 (two-loop recursion),
//! eq. 7.20 (initial Hessian scaling) and §3.1 (Armijo backtracking).

use super::methods::Optimizer;
use super::{OptimError, Record, Space};
use rand::{SeedableRng, rngs::StdRng};
use std::collections::VecDeque;

/// Curvature pairs kept.
const MEMORY: usize = 8;
/// Armijo sufficient-decrease constant.
const ARMIJO: f64 = 1e-4;
/// Backtracking halvings before a start is given up.
const MOST_HALVINGS: usize = 40;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// One descent in progress.
#[derive(Debug, Clone)]
struct Descent {
    x: Vec<f64>,
    value: f64,
    gradient: Vec<f64>,
    pairs: VecDeque<(Vec<f64>, Vec<f64>)>,
    direction: Vec<f64>,
    step: f64,
    halvings: usize,
    steps: usize,
}

/// Multi-start L-BFGS (see the module documentation).
#[derive(Debug)]
pub struct LbfgsSearch {
    rng: StdRng,
    /// First step of a start: its largest variable change as a fraction of the period [0.05].
    pub first_step: f64,
    /// A start ends when a step lowers the value by less than this [1e-9].
    pub value_tolerance: f64,
    /// A start ends after this many accepted steps [500].
    pub most_steps: usize,
    /// Every other start, once a descent has ended, a kick of the lowest end so far instead of a
    /// uniform point: every variable moved by N(0, (kick·period)²) [None: uniform starts only].
    /// Good optima of rugged landscapes lie near other good ones (basin hopping).
    pub kick: Option<f64>,
    descent: Option<Descent>,
    /// The point asked for, unwrapped: the driver tells the wrapped one, and the curvature pairs
    /// need differences on the universal cover.
    pending: Option<Vec<f64>>,
    gradients: Vec<Option<Vec<f64>>>,
    ends: Vec<(Vec<f64>, f64)>,
}

impl LbfgsSearch {
    /// The default settings, seeded by `seed`; the first ask is a uniform random start.
    pub fn new(seed: u64) -> LbfgsSearch {
        LbfgsSearch {
            rng: StdRng::seed_from_u64(seed),
            first_step: 0.05,
            value_tolerance: 1e-9,
            most_steps: 500,
            kick: None,
            descent: None,
            pending: None,
            gradients: Vec::new(),
            ends: Vec::new(),
        }
    }

    /// Where each finished descent ended, with its value, in the order they ended (on the
    /// universal cover: wrap before comparing points).
    pub fn ends(&self) -> &[(Vec<f64>, f64)] {
        &self.ends
    }

    /// Counts `x` (value `value`) as an end already found: kicks may start from it.
    pub fn add_end(&mut self, x: Vec<f64>, value: f64) {
        self.ends.push((x, value));
    }

    /// A failed line-search trial: half the step, and the start given up after
    /// [`MOST_HALVINGS`].
    fn backtrack(&mut self) {
        if let Some(d) = &mut self.descent {
            d.step /= 2.0;
            d.halvings += 1;
            if d.halvings > MOST_HALVINGS {
                self.finish();
            }
        }
    }

    fn finish(&mut self) {
        if let Some(d) = self.descent.take() {
            self.ends.push((d.x, d.value));
        }
    }

    /// −H·g by the two-loop recursion, H₀ = γI with γ = sᵀy/yᵀy of the newest pair.
    fn direction(pairs: &VecDeque<(Vec<f64>, Vec<f64>)>, g: &[f64]) -> Vec<f64> {
        let mut q: Vec<f64> = g.to_vec();
        let mut alphas = Vec::with_capacity(pairs.len());
        for (s, y) in pairs.iter().rev() {
            let a = dot(s, &q) / dot(y, s);
            q.iter_mut().zip(y).for_each(|(qi, yi)| *qi -= a * yi);
            alphas.push(a);
        }
        let gamma = pairs.back().map_or(1.0, |(s, y)| dot(s, y) / dot(y, y));
        q.iter_mut().for_each(|v| *v *= gamma);
        for ((s, y), a) in pairs.iter().zip(alphas.iter().rev()) {
            let b = dot(y, &q) / dot(y, s);
            q.iter_mut().zip(s).for_each(|(qi, si)| *qi += (a - b) * si);
        }
        q.iter_mut().for_each(|v| *v = -*v);
        q
    }

    fn trial(d: &Descent) -> Vec<f64> {
        d.x.iter().zip(&d.direction).map(|(x, p)| x + d.step * p).collect()
    }

    /// A fresh descent from `x`: steepest descent scaled so its largest change is `first_step`
    /// of the period.
    fn start(&self, space: &Space, x: Vec<f64>, value: f64, gradient: Vec<f64>) -> Option<Descent> {
        let largest = gradient.iter().zip(space.periods()).map(|(g, p)| g.abs() / p).fold(0.0, f64::max);
        if !(largest > 0.0 && largest.is_finite()) {
            return None;
        }
        let direction: Vec<f64> = gradient.iter().map(|g| -g).collect();
        Some(Descent {
            x,
            value,
            gradient,
            pairs: VecDeque::new(),
            direction,
            step: self.first_step / largest,
            halvings: 0,
            steps: 0,
        })
    }
}

impl Optimizer for LbfgsSearch {
    fn ask(&mut self, space: &Space, _: &[Record], _max: usize) -> Result<Vec<Vec<f64>>, OptimError> {
        let point = match &self.descent {
            Some(d) => LbfgsSearch::trial(d),
            None => {
                let lowest = self.ends.iter().min_by(|a, b| a.1.total_cmp(&b.1));
                match (self.kick, lowest) {
                    (Some(kick), Some((x, _))) if self.ends.len() % 2 == 1 => {
                        let x = x.clone();
                        x.iter()
                            .zip(space.periods())
                            .map(|(v, p)| v + kick * p * super::robust::gaussian(&mut self.rng))
                            .collect()
                    }
                    _ => space.random_point(&mut self.rng),
                }
            }
        };
        self.pending = Some(point.clone());
        Ok(vec![point])
    }

    fn wants_gradients(&self) -> bool {
        true
    }

    fn tell_gradients(&mut self, _points: &[Vec<f64>], gradients: &[Option<Vec<f64>>]) {
        self.gradients = gradients.to_vec();
    }

    fn tell(&mut self, space: &Space, _points: &[Vec<f64>], values: &[Option<f64>]) -> Result<(), OptimError> {
        let point = self.pending.take().ok_or_else(|| OptimError::Invalid("told before asked".into()))?;
        let gradient = std::mem::take(&mut self.gradients).into_iter().next().flatten();
        let value = values.first().copied().flatten();
        let (Some(value), Some(gradient)) = (value, gradient) else {
            // a failed evaluation counts as a failed trial
            self.backtrack();
            return Ok(());
        };
        let Some(d) = &mut self.descent else {
            self.descent = self.start(space, point, value, gradient);
            return Ok(());
        };
        if value > d.value + ARMIJO * d.step * dot(&d.gradient, &d.direction) {
            self.backtrack();
            return Ok(());
        }
        let decrease = d.value - value;
        let s: Vec<f64> = point.iter().zip(&d.x).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = gradient.iter().zip(&d.gradient).map(|(a, b)| a - b).collect();
        if dot(&s, &y) > 1e-12 * (dot(&s, &s) * dot(&y, &y)).sqrt() {
            d.pairs.push_back((s, y));
            if d.pairs.len() > MEMORY {
                d.pairs.pop_front();
            }
        }
        d.x = point;
        d.value = value;
        d.gradient = gradient;
        d.steps += 1;
        let mut direction = LbfgsSearch::direction(&d.pairs, &d.gradient);
        if dot(&direction, &d.gradient) >= 0.0 {
            d.pairs.clear();
            direction = d.gradient.iter().map(|g| -g).collect();
        }
        d.direction = direction;
        d.step = 1.0;
        d.halvings = 0;
        if decrease < self.value_tolerance || d.steps >= self.most_steps {
            self.finish();
        } else if d.pairs.is_empty() {
            // steepest descent again: rescale as a first step
            let (x, v, g) = (d.x.clone(), d.value, d.gradient.clone());
            self.descent = self.start(space, x, v, g);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::{Driver, Objective, ObjectiveError, StopRules};

    /// Σ_j (j + 1)·(1 − cos(x_j − a_j)) + 0.3·(1 − cos(x_0 − x_1 − a_0 + a_1)): smooth, periodic,
    /// its minimum 0 at a, ill-conditioned across the variables.
    struct Bowl {
        a: Vec<f64>,
    }

    impl Bowl {
        fn value_and_gradient(&self, x: &[f64]) -> (f64, Vec<f64>) {
            let c = x[0] - x[1] - self.a[0] + self.a[1];
            let mut v = 0.3 * (1.0 - c.cos());
            let mut g = vec![0.0; x.len()];
            g[0] += 0.3 * c.sin();
            g[1] -= 0.3 * c.sin();
            for (j, (xj, aj)) in x.iter().zip(&self.a).enumerate() {
                let w = (j + 1) as f64;
                v += w * (1.0 - (xj - aj).cos());
                g[j] += w * (xj - aj).sin();
            }
            (v, g)
        }
    }

    impl Objective for Bowl {
        fn dim(&self) -> usize {
            self.a.len()
        }

        fn evaluate(&self, x: &[f64]) -> Result<f64, ObjectiveError> {
            Ok(self.value_and_gradient(x).0)
        }

        fn has_gradient(&self) -> bool {
            true
        }

        fn evaluate_batch_gradients(&self, points: &[Vec<f64>]) -> Vec<Result<(f64, Vec<f64>), ObjectiveError>> {
            points.iter().map(|x| Ok(self.value_and_gradient(x))).collect()
        }
    }

    /// In 12 ill-conditioned variables the search reaches the minimum (0) to 1e-8 within 300
    /// evaluations of value and gradient.
    #[test]
    fn descends_to_the_minimum() {
        let a: Vec<f64> = (0..12).map(|j| 0.4 * j as f64 - 2.0).collect();
        let f = Bowl { a };
        let space = Space::uniform(12, std::f64::consts::TAU).unwrap();
        let mut search = LbfgsSearch::new(3);
        let out = Driver::new(space, StopRules::budget(300)).run(&f, &mut search, &mut |_| {}).unwrap();
        let best = out.best_value.unwrap();
        assert!(best < 1e-8, "best {best}");
    }

    /// Without the objective's gradient the driver refuses the method rather than searching blind.
    #[test]
    fn needs_a_gradient() {
        let f = crate::optim::objective::FnObjective { dim: 2, f: |x: &[f64]| x[0].cos() + x[1].cos() };
        let space = Space::uniform(2, std::f64::consts::TAU).unwrap();
        let r = Driver::new(space, StopRules::budget(10)).run(&f, &mut LbfgsSearch::new(0), &mut |_| {});
        assert!(matches!(r, Err(OptimError::Invalid(_))), "{r:?}");
    }
}
