//! Nelder–Mead simplex minimisation of a plain function of a `Vec<f64>`, for the inner problems
//! (likelihood, infill criterion). On a torus the simplex lives on the universal cover: the caller's
//! function wraps its argument, so a simplex straddling a seam stays convex; bounds likewise clamp.
//!
//! # Reference
//! Nelder & Mead (1965), A simplex method for function minimization, Comput. J. 7; coefficients
//! 1, 2, ½, ½ (Lagarias et al. 1998, SIAM J. Optim. 9).

/// Result of a local minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalMinimum {
    /// Best vertex of the final simplex (on the universal cover: not wrapped).
    pub x: Vec<f64>,
    /// The function's value there (+∞ where it was NaN).
    pub value: f64,
    /// Calls of the function made.
    pub evaluations: usize,
}

/// Minimises `f` from `x0` with an initial simplex of edges `step` along the axes, until
/// `max_evaluations` or the simplex's values span less than `f_tolerance`. NaN counts as +∞.
pub fn nelder_mead(
    f: &mut dyn FnMut(&[f64]) -> f64,
    x0: &[f64],
    step: &[f64],
    max_evaluations: usize,
    f_tolerance: f64,
) -> LocalMinimum {
    let n = x0.len();
    let mut evaluations = 0;
    let mut eval = |x: &[f64], count: &mut usize| {
        *count += 1;
        let v = f(x);
        if v.is_nan() { f64::INFINITY } else { v }
    };
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    simplex.push((x0.to_vec(), eval(x0, &mut evaluations)));
    for j in 0..n {
        let mut x = x0.to_vec();
        x[j] += step[j];
        let v = eval(&x, &mut evaluations);
        simplex.push((x, v));
    }
    let along =
        |from: &[f64], to: &[f64], t: f64| -> Vec<f64> { from.iter().zip(to).map(|(a, b)| a + t * (b - a)).collect() };
    while evaluations < max_evaluations {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        if (simplex[n].1 - simplex[0].1).abs() <= f_tolerance {
            break;
        }
        let mut centroid = vec![0.0; n];
        for (x, _) in &simplex[..n] {
            for (c, v) in centroid.iter_mut().zip(x) {
                *c += v / n as f64;
            }
        }
        let worst = simplex[n].clone();
        let reflected = along(&centroid, &worst.0, -1.0);
        let fr = eval(&reflected, &mut evaluations);
        if fr < simplex[0].1 {
            let expanded = along(&centroid, &worst.0, -2.0);
            let fe = eval(&expanded, &mut evaluations);
            simplex[n] = if fe < fr { (expanded, fe) } else { (reflected, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (reflected, fr);
        } else {
            let (towards, ft) = if fr < worst.1 { (reflected.clone(), fr) } else { (worst.0.clone(), worst.1) };
            let contracted = along(&centroid, &towards, 0.5);
            let fc = eval(&contracted, &mut evaluations);
            if fc < ft {
                simplex[n] = (contracted, fc);
            } else {
                let best = simplex[0].0.clone();
                for vertex in simplex.iter_mut().skip(1) {
                    let x = along(&best, &vertex.0, 0.5);
                    let v = eval(&x, &mut evaluations);
                    *vertex = (x, v);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (x, value) = simplex.swap_remove(0);
    LocalMinimum { x, value, evaluations }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Rosenbrock valley's minimum (1, 1) to 1e-4 from the classical start (−1.2, 1)
    /// (Nelder & Mead 1965 use this function).
    #[test]
    fn nelder_mead_finds_rosenbrock_minimum() {
        let mut f = |x: &[f64]| 100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2);
        let m = nelder_mead(&mut f, &[-1.2, 1.0], &[0.1, 0.1], 5000, 1e-20);
        assert!((m.x[0] - 1.0).abs() < 1e-4 && (m.x[1] - 1.0).abs() < 1e-4, "{:?}", m.x);
    }
}
