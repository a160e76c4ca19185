//! The discrepancy of a loads-corrected model, δ(x) = full(x) − corrected(x), as a Gaussian
//! process over the relative phases on the optimiser's periodic kernel, fitted to every full
//! simulation of the job: the additive correction of a multi-fidelity model (Kennedy & O'Hagan
//! 2000, Biometrika 87, with the scale factor ρ = 1: the corrected model is already in dB of the
//! same quantity; Forrester, Sóbester & Keane 2008, §8.1).
//!
//! The corrected model is exact at the simulation it was built from, so δ is zero there and grows
//! where the loads' dependence on the phases moves the full model away from it. The refinement
//! adds δ only where that is measured to help (see [`Comparison`]): the data are a few full
//! simulations, and a process fitted to three points can as well add an error as remove one.

use crate::optim::gp::{Gp, GpOptions};
use crate::optim::{OptimError, Space};
use rand::SeedableRng;
use rand::rngs::StdRng;

/// The optimiser's kernel, with a nugget allowed up to a tenth of the process variance: the full
/// model at one phase vector repeats to about 0.2 dB only (continued from different wakes,
/// docs/validation.md), which a process interpolating every simulation would read as structure.
fn options() -> GpOptions {
    GpOptions { log10_nugget: (-8.0, -1.0), ..GpOptions::default() }
}

/// δ fitted to the residuals of some simulations.
pub(super) enum Discrepancy {
    /// One simulation: its residual everywhere (the generalised-least-squares mean of one point).
    Constant(f64),
    /// Two or more: the process's predictive mean.
    Process(Box<Gp>),
}

impl Discrepancy {
    /// δ from residuals `r` [dB] at relative phases `x` [rad] (at least one), the hyperparameters
    /// by maximum likelihood from starts seeded by `seed`.
    pub(super) fn fit(space: &Space, x: &[Vec<f64>], r: &[f64], seed: u64) -> Result<Discrepancy, OptimError> {
        match r {
            [] => Err(OptimError::Surrogate("a discrepancy needs at least one simulation".into())),
            [only] => Ok(Discrepancy::Constant(*only)),
            _ => {
                let mut rng = StdRng::seed_from_u64(seed);
                Ok(Discrepancy::Process(Box::new(Gp::fit(space, x, r, &options(), None, &mut rng)?)))
            }
        }
    }

    /// The predicted discrepancy at `x` [dB].
    pub(super) fn mean(&self, x: &[f64]) -> f64 {
        match self {
            Discrepancy::Constant(v) => *v,
            Discrepancy::Process(gp) => gp.predict(x).0,
        }
    }
}

/// How well the corrected model alone and the corrected model plus δ predict the job's other full
/// simulations: the corrected model's error at each (it never saw them) and δ's leave-one-out
/// error (δ fitted to all simulations but that one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Comparison {
    /// Simulations compared (all but the corrected model's own) [-].
    pub points: usize,
    /// RMS of full − corrected over them [dB].
    pub corrected_rms_db: f64,
    /// RMS of full − (corrected + δ without that simulation) over them [dB].
    pub discrepancy_rms_db: f64,
}

impl Comparison {
    /// Whether adding δ predicted the other simulations better.
    pub(super) fn prefers_discrepancy(&self) -> bool {
        self.discrepancy_rms_db < self.corrected_rms_db
    }
}

/// The comparison over residuals `r` at `x`, the corrected model's own simulation at `own` (kept in
/// every fit, never left out); `None` without another simulation.
pub(super) fn compare(
    space: &Space,
    x: &[Vec<f64>],
    r: &[f64],
    own: usize,
    seed: u64,
) -> Result<Option<Comparison>, OptimError> {
    let (mut corrected, mut discrepancy, mut points) = (0.0, 0.0, 0);
    for i in (0..r.len()).filter(|&i| i != own) {
        let without = Discrepancy::fit(space, &all_but(x, i), &all_but(r, i), seed)?;
        corrected += r[i] * r[i];
        discrepancy += (r[i] - without.mean(&x[i])).powi(2);
        points += 1;
    }
    Ok((points > 0).then(|| Comparison {
        points,
        corrected_rms_db: (corrected / points as f64).sqrt(),
        discrepancy_rms_db: (discrepancy / points as f64).sqrt(),
    }))
}

/// `v` without its element `i`.
fn all_but<T: Clone>(v: &[T], i: usize) -> Vec<T> {
    v.iter().enumerate().filter(|&(k, _)| k != i).map(|(_, e)| e.clone()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A discrepancy the kernel can represent (a first harmonic of the phase plus a constant, the
    /// form of a level difference from one interfering source) is learnt from eight points: the
    /// leave-one-out error is below a tenth of the corrected model's (the residual's RMS), and the
    /// comparison prefers δ. A pure noise residual is not: δ does not help by much there, and
    /// with the residual zero at the corrected model's own point δ stays within the data's range.
    #[test]
    fn learns_a_smooth_discrepancy_and_compares_honestly() {
        let period = std::f64::consts::TAU / 2.0;
        let space = Space::relative_phases(1, period).unwrap();
        let x: Vec<Vec<f64>> = (0..8).map(|i| vec![-0.5 * period + period * i as f64 / 8.0]).collect();
        let smooth = |v: f64| 3.0 + 2.0 * (std::f64::consts::TAU * v / period).cos();
        let r: Vec<f64> = x.iter().map(|p| smooth(p[0]) - smooth(x[0][0])).collect();
        let c = compare(&space, &x, &r, 0, 7).unwrap().unwrap();
        assert_eq!(c.points, 7);
        assert!(c.discrepancy_rms_db < 0.1 * c.corrected_rms_db, "{c:?}");
        assert!(c.prefers_discrepancy());
        let fitted = Discrepancy::fit(&space, &x, &r, 7).unwrap();
        let between = vec![x[3][0] + period / 16.0];
        assert!((fitted.mean(&between) - (smooth(between[0]) - smooth(x[0][0]))).abs() < 0.05);

        let noise = [0.0, 0.8, -0.6, 0.3, -0.9, 0.5, -0.2, 0.7];
        let fitted = Discrepancy::fit(&space, &x, &noise, 7).unwrap();
        for p in &x {
            let m = fitted.mean(p);
            assert!((-0.9 - 1e-9..=0.8 + 1e-9).contains(&m), "{m}");
        }
        let c = compare(&space, &x, &noise, 0, 7).unwrap().unwrap();
        assert!(c.discrepancy_rms_db > 0.5 * c.corrected_rms_db, "{c:?}");
    }

    /// One simulation besides the corrected model's own: δ without it is the own residual (zero),
    /// so the two models predict it alike; none: no comparison.
    #[test]
    fn two_simulations_compare_equal_and_one_not_at_all() {
        let space = Space::relative_phases(2, std::f64::consts::PI).unwrap();
        let x = vec![vec![0.1, -0.2], vec![0.4, 0.3]];
        let c = compare(&space, &x, &[0.0, 2.5], 0, 1).unwrap().unwrap();
        assert_eq!(c.points, 1);
        assert_eq!(c.corrected_rms_db, 2.5);
        assert_eq!(c.discrepancy_rms_db, 2.5);
        assert!(!c.prefers_discrepancy());
        assert!(compare(&space, &x[..1], &[0.0], 0, 1).unwrap().is_none());
    }
}
