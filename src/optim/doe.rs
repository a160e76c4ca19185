//! Designs of experiments on the unit torus [0, 1)^d.
//!
//! # Reference
//! McKay, Beckman & Conover (1979), Latin hypercube sampling; Morris & Mitchell (1995), maximin
//! designs; Forrester, Sóbester & Keane (2008), *Engineering Design via Surrogate Modelling*, §1.4.

use rand::{Rng, RngExt};

/// Default design size for d variables: 4·d + 4 (issue 5; ≈ Jones et al.'s 10·d is more than a
/// smooth periodic objective needs).
pub fn default_size(d: usize) -> usize {
    4 * d + 4
}

/// One random Latin hypercube: in every coordinate, each of the n strata [i/n, (i+1)/n) holds
/// exactly one point, at a uniform position inside it.
pub fn latin_hypercube<R: Rng + ?Sized>(n: usize, d: usize, rng: &mut R) -> Vec<Vec<f64>> {
    let mut points = vec![vec![0.0; d]; n];
    for j in 0..d {
        let mut strata: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            strata.swap(i, rng.random_range(0..=i));
        }
        for (p, s) in points.iter_mut().zip(strata) {
            p[j] = (s as f64 + rng.random::<f64>()) / n as f64;
        }
    }
    points
}

/// Smallest pairwise squared distance on the unit torus (∞ for fewer than two points).
pub fn min_distance_sq(points: &[Vec<f64>]) -> f64 {
    let mut best = f64::INFINITY;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            let d: f64 = a
                .iter()
                .zip(b)
                .map(|(x, y)| {
                    let t = (x - y).rem_euclid(1.0);
                    t.min(1.0 - t).powi(2)
                })
                .sum();
            best = best.min(d);
        }
    }
    best
}

/// The best of `candidates` (≥ 1) random Latin hypercubes by the maximin criterion on the torus.
pub fn maximin_latin_hypercube<R: Rng + ?Sized>(n: usize, d: usize, candidates: usize, rng: &mut R) -> Vec<Vec<f64>> {
    let mut best = latin_hypercube(n, d, rng);
    let mut best_d = min_distance_sq(&best);
    for _ in 1..candidates {
        let c = latin_hypercube(n, d, rng);
        let dc = min_distance_sq(&c);
        if dc > best_d {
            best = c;
            best_d = dc;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{SeedableRng, rngs::StdRng};

    /// Exact stratification (integer check), the maximin pick at least as spread as one random
    /// design from the same stream, same seed → same design.
    #[test]
    fn latin_hypercube_properties() {
        let (n, d) = (16, 3);
        let design = maximin_latin_hypercube(n, d, 30, &mut StdRng::seed_from_u64(1));
        for j in 0..d {
            let mut strata: Vec<usize> = design.iter().map(|p| (p[j] * n as f64).floor() as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..n).collect::<Vec<_>>());
        }
        let first = latin_hypercube(n, d, &mut StdRng::seed_from_u64(1));
        assert!(min_distance_sq(&design) >= min_distance_sq(&first));
        assert_eq!(design, maximin_latin_hypercube(n, d, 30, &mut StdRng::seed_from_u64(1)));
    }
}
