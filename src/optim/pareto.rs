//! Two objectives at once: the non-dominated set of (f₁, f₂) pairs to minimise, its hypervolume
//! against a reference point, and the hypervolume a new pair adds.
//!
//! Hand-written: in two dimensions the front sorted by f₁ has f₂ decreasing, and the dominated
//! area is a sum of rectangles (O(k log k)); no crate in the dependency tree computes it.
//!
//! # Reference
//! Zitzler & Thiele (1999), Multiobjective evolutionary algorithms: a comparative case study and
//! the strength Pareto approach, IEEE Trans. Evol. Comput. 3 (hypervolume); Emmerich, Giannakoglou
//! & Naujoks (2006), Single- and multiobjective evolutionary optimization assisted by Gaussian
//! random field metamodels, IEEE Trans. Evol. Comput. 10 (expected hypervolume improvement).

/// Whether `a` dominates `b`: no worse in both, better in one.
pub fn dominates(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 <= b.0 && a.1 <= b.1 && (a.0 < b.0 || a.1 < b.1)
}

/// Indices of the non-dominated pairs (duplicates kept once, the first), sorted by f₁ rising.
pub fn non_dominated(pairs: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> =
        (0..pairs.len()).filter(|&i| pairs[i].0.is_finite() && pairs[i].1.is_finite()).collect();
    order.sort_by(|&a, &b| pairs[a].0.total_cmp(&pairs[b].0).then(pairs[a].1.total_cmp(&pairs[b].1)).then(a.cmp(&b)));
    let mut kept = Vec::new();
    let mut lowest_f2 = f64::INFINITY;
    for i in order {
        // sorted by f₁ (ties by f₂): a pair is non-dominated when its f₂ is below every earlier one
        if pairs[i].1 < lowest_f2 {
            lowest_f2 = pairs[i].1;
            kept.push(i);
        }
    }
    kept
}

/// The non-dominated pairs of `pairs`, sorted by f₁ rising (f₂ falling).
pub fn front(pairs: &[(f64, f64)]) -> Vec<(f64, f64)> {
    non_dominated(pairs).into_iter().map(|i| pairs[i]).collect()
}

/// Area dominated by `front` (sorted by f₁ rising, f₂ falling, as [`front`] returns it) and
/// bounded by `reference`; pairs beyond the reference in either objective add nothing.
pub fn hypervolume(front: &[(f64, f64)], reference: (f64, f64)) -> f64 {
    let mut area = 0.0;
    let mut ceiling = reference.1;
    for &(a, b) in front {
        if a < reference.0 && b < ceiling {
            area += (reference.0 - a) * (ceiling - b);
            ceiling = b;
        }
    }
    area
}

/// Hypervolume that `q` adds to `front` (sorted as [`front`] returns it) within `reference`.
pub fn improvement(front: &[(f64, f64)], q: (f64, f64), reference: (f64, f64)) -> f64 {
    if q.0 >= reference.0 || q.1 >= reference.1 || front.iter().any(|&p| p.0 <= q.0 && p.1 <= q.1) {
        return 0.0;
    }
    // the new region is q's box minus what the front already covers of it: the front's points
    // with f₁ in [q₁, ref₁) cut it into steps
    let mut area = 0.0;
    let mut ceiling = reference.1.min(front.iter().filter(|p| p.0 <= q.0).map(|p| p.1).fold(f64::INFINITY, f64::min));
    let mut left = q.0;
    for &(a, b) in front.iter().filter(|p| p.0 > q.0 && p.0 < reference.0) {
        if b < q.1 {
            // from here on the front is below q in f₂: the rest of q's box is covered
            area += (a - left) * (ceiling - q.1).max(0.0);
            return area;
        }
        area += (a - left) * (ceiling - q.1).max(0.0);
        left = a;
        ceiling = ceiling.min(b);
    }
    area + (reference.0 - left) * (ceiling - q.1).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng, rngs::StdRng};

    /// Three pairs of a staircase: the area by hand, and one dominated pair changes nothing.
    #[test]
    fn staircase_area() {
        let pairs = [(1.0, 3.0), (2.0, 2.0), (3.0, 1.0), (2.5, 2.5)];
        assert_eq!(non_dominated(&pairs), vec![0, 1, 2]);
        let f = front(&pairs);
        // reference (4, 4): 3·1 + 2·1 + 1·1 = 6
        assert!((hypervolume(&f, (4.0, 4.0)) - 6.0).abs() < 1e-12);
        assert_eq!(improvement(&f, (2.5, 2.5), (4.0, 4.0)), 0.0);
    }

    /// The improvement of a pair equals the difference of the hypervolumes with and without it
    /// (1e-9), for 2000 random fronts and pairs, the reference inside the data too.
    #[test]
    fn improvement_is_the_hypervolume_difference() {
        let mut rng = StdRng::seed_from_u64(3);
        for _ in 0..2000 {
            let n = rng.random_range(0..8);
            let pairs: Vec<(f64, f64)> =
                (0..n).map(|_| (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0))).collect();
            let reference = (rng.random_range(0.5..1.2), rng.random_range(0.5..1.2));
            let f = front(&pairs);
            let q = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
            let mut with = pairs.clone();
            with.push(q);
            let direct = hypervolume(&front(&with), reference) - hypervolume(&f, reference);
            let got = improvement(&f, q, reference);
            assert!((got - direct).abs() < 1e-9, "{pairs:?} + {q:?} in {reference:?}: {got} vs {direct}");
        }
    }
}
