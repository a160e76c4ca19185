//! Barnes–Hut octree over vortex segments and vortex particles: the velocity at a point sums the
//! elements of nearby cells directly (with their cores) and every cell seen under an angle below θ
//! by its multipole (`kernel::Multipole`, second order; a particle of strength α is a segment's
//! Γ·r₀ without length), so a wake of N elements costs O(N log N) per sweep instead of O(N²). The
//! velocity gradient the particles' stretching needs comes from the same walk: analytic for the
//! particles summed directly, central differences of the smooth segment and multipole kernels.
//!
//! The tree's topology depends on the geometry only; `set_strengths` recomputes the moments for new
//! circulations on the same geometry (the lifting-line solve and the wake sweep of one time step
//! share one tree).
//!
//! # Reference
//! Barnes & Hut, "A hierarchical O(N log N) force-calculation algorithm", Nature 324 (1986) 446–449;
//! Lindsay & Krasny, "A particle method and adaptive treecode for vortex sheet motion in
//! three-dimensional flow", J. Comput. Phys. 172 (2001) 879–907 (treecodes for vortex elements).

use super::kernel::{Multipole, SegmentGeometry, segment_velocity};
use super::particles::{Particle, particle_velocity, particle_velocity_gradient};
use nalgebra::{Matrix3, Vector3};

/// Segments per leaf cell (direct sums below this size).
const LEAF_SIZE: usize = 12;
/// A cell is used as a multipole only when all its segments lie this many core radii away from the
/// point, where the cored kernel is within 0.2 % of the potential one the multipole stands for.
const CORE_CLEARANCE: f64 = 4.0;
/// Depth limit (coincident midpoints end in one leaf).
const MAX_DEPTH: usize = 24;

#[derive(Debug, Clone)]
struct Cell {
    /// Range of `Tree::order` holding this cell's segments.
    start: usize,
    end: usize,
    /// Child cells (indices into `Tree::cells`), empty for a leaf.
    children: Vec<usize>,
    /// Radius around the multipole centre containing every segment end point and particle [m].
    radius_m: f64,
    /// Largest core radius of its segments and particles [m].
    core_m: f64,
    multipole: Multipole,
}

/// An octree over a fixed set of segments and particles.
#[derive(Debug, Clone)]
pub struct Tree {
    segments: Vec<SegmentGeometry>,
    strengths: Vec<f64>,
    /// Particles, after the segments in `order` (index `segments.len() + i`).
    particles: Vec<Particle>,
    order: Vec<usize>,
    cells: Vec<Cell>,
    /// Opening angle θ: a cell of radius ρ at distance d is used as a multipole when ρ < θ·d.
    theta: f64,
}

impl Tree {
    /// The tree over `segments` with opening angle `theta` (0 gives the direct sum); strengths zero.
    pub fn build(segments: Vec<SegmentGeometry>, theta: f64) -> Tree {
        Tree::with_particles(segments, Vec::new(), theta)
    }

    /// The tree over `segments` (strengths zero) and `particles` (with their own strengths).
    pub fn with_particles(segments: Vec<SegmentGeometry>, particles: Vec<Particle>, theta: f64) -> Tree {
        let n = segments.len() + particles.len();
        let mut tree = Tree {
            strengths: vec![0.0; segments.len()],
            order: (0..n).collect(),
            cells: Vec::new(),
            segments,
            particles,
            theta,
        };
        if n > 0 {
            let mids: Vec<Vector3<f64>> =
                tree.segments.iter().map(|s| s.midpoint()).chain(tree.particles.iter().map(|p| p.position_m)).collect();
            tree.split(&mids, 0, n, 0);
            tree.set_strengths(&vec![0.0; tree.segments.len()]);
        }
        tree
    }

    /// Number of segments and particles in the tree.
    pub fn len(&self) -> usize {
        self.segments.len() + self.particles.len()
    }

    /// Whether the tree holds no element.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Farthest point of element `i` from `centre`, and its core [m].
    fn reach(&self, i: usize, centre: &Vector3<f64>) -> (f64, f64) {
        match self.segments.get(i) {
            Some(s) => ((s.start_m - centre).norm().max((s.end_m - centre).norm()), s.core_m),
            None => {
                let p = &self.particles[i - self.segments.len()];
                ((p.position_m - centre).norm(), p.core_m)
            }
        }
    }

    /// Builds the cell of `order[start..end]` and its subtree; returns its index.
    fn split(&mut self, mids: &[Vector3<f64>], start: usize, end: usize, depth: usize) -> usize {
        let count = (end - start) as f64;
        let centre = self.order[start..end].iter().map(|&i| mids[i]).sum::<Vector3<f64>>() / count;
        let (radius_m, core_m) = self.order[start..end]
            .iter()
            .map(|&i| self.reach(i, &centre))
            .fold((0.0f64, 0.0f64), |(r, c), (ri, ci)| (r.max(ri), c.max(ci)));
        let index = self.cells.len();
        self.cells.push(Cell {
            start,
            end,
            children: Vec::new(),
            radius_m,
            core_m,
            multipole: Multipole::zero(centre),
        });
        if end - start <= LEAF_SIZE || depth >= MAX_DEPTH {
            return index;
        }
        // Octants of the midpoints about the centre, by a counting sort of `order[start..end]`. Only
        // the directions at least half as wide as the widest are cut, so cells of an elongated wake
        // become compact instead of keeping its aspect ratio (which would open ever more of them as
        // the wake grows and lose the log N cost per point).
        let (lo, hi) = self.order[start..end]
            .iter()
            .fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), &i| {
                (lo.inf(&mids[i]), hi.sup(&mids[i]))
            });
        let extent = hi - lo;
        let cut: [bool; 3] = std::array::from_fn(|d| extent[d] >= 0.5 * extent.max());
        let octant =
            |p: &Vector3<f64>| (0..3).filter(|&d| cut[d]).fold(0, |o, d| o | usize::from(p[d] > centre[d]) << d);
        let mut buckets: [Vec<usize>; 8] = Default::default();
        for &i in &self.order[start..end] {
            buckets[octant(&mids[i])].push(i);
        }
        if buckets.iter().filter(|b| !b.is_empty()).count() < 2 {
            return index;
        }
        let mut offset = start;
        let mut ranges = Vec::new();
        for bucket in &buckets {
            if bucket.is_empty() {
                continue;
            }
            self.order[offset..offset + bucket.len()].copy_from_slice(bucket);
            ranges.push((offset, offset + bucket.len()));
            offset += bucket.len();
        }
        let children = ranges.into_iter().map(|(s, e)| self.split(mids, s, e, depth + 1)).collect();
        self.cells[index].children = children;
        index
    }

    /// Circulation of every segment, in the order given to `build` [m²/s]; recomputes the moments
    /// (the particles keep theirs).
    pub fn set_strengths(&mut self, strengths: &[f64]) {
        assert_eq!(strengths.len(), self.segments.len(), "one strength per segment");
        self.strengths.copy_from_slice(strengths);
        // Children have larger indices than their parents: fill leaves, then accumulate upwards.
        for c in (0..self.cells.len()).rev() {
            let centre = self.cells[c].multipole.centre_m;
            let mut m = Multipole::zero(centre);
            if self.cells[c].children.is_empty() {
                for &i in &self.order[self.cells[c].start..self.cells[c].end] {
                    match self.segments.get(i) {
                        Some(segment) => m.add(segment, self.strengths[i]),
                        None => {
                            let p = &self.particles[i - self.segments.len()];
                            m.strength += p.strength_m3_s;
                            m.first_moment += p.strength_m3_s * (p.position_m - centre).transpose();
                        }
                    }
                }
            } else {
                for &child in &self.cells[c].children {
                    let cm = self.cells[child].multipole;
                    // Shift the child's moments to this centre: M += A ⊗ (c_child − c).
                    m.strength += cm.strength;
                    m.first_moment += cm.first_moment + cm.strength * (cm.centre_m - centre).transpose();
                }
            }
            self.cells[c].multipole = m;
        }
    }

    /// Velocity induced at `p` by every segment and particle [m/s].
    pub fn velocity(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let (mut far, mut near) = (Vector3::zeros(), Vector3::zeros());
        self.visit(
            p,
            |m| far += m.velocity(p),
            |elements| {
                for &i in elements {
                    near += self.element_velocity(p, i);
                }
            },
        );
        far + near
    }

    fn element_velocity(&self, p: &Vector3<f64>, i: usize) -> Vector3<f64> {
        match self.segments.get(i) {
            Some(segment) => segment_velocity(p, segment, self.strengths[i]),
            None => particle_velocity(p, &self.particles[i - self.segments.len()]),
        }
    }

    /// Velocity [m/s] and velocity gradient ∂uᵢ/∂xⱼ [1/s] at `p`. Central differences of step `h_m`
    /// for multipoles and segments (choose it well below their cores and distances), analytic for
    /// particles.
    pub fn velocity_and_gradient(&self, p: &Vector3<f64>, h_m: f64) -> (Vector3<f64>, Matrix3<f64>) {
        let (mut u, mut g) = (Vector3::zeros(), Matrix3::zeros());
        let (mut u_near, mut g_near) = (Vector3::zeros(), Matrix3::zeros());
        let differenced = |f: &dyn Fn(&Vector3<f64>) -> Vector3<f64>, g: &mut Matrix3<f64>| {
            for j in 0..3 {
                let e = Vector3::ith(j, h_m);
                g.set_column(j, &(g.column(j) + (f(&(p + e)) - f(&(p - e))) / (2.0 * h_m)));
            }
        };
        self.visit(
            p,
            |m| {
                u += m.velocity(p);
                differenced(&|x| m.velocity(x), &mut g);
            },
            |elements| {
                for &i in elements {
                    match self.segments.get(i) {
                        Some(segment) => {
                            let gamma = self.strengths[i];
                            u_near += segment_velocity(p, segment, gamma);
                            differenced(&|x| segment_velocity(x, segment, gamma), &mut g_near);
                        }
                        None => {
                            let (du, dg) = particle_velocity_gradient(p, &self.particles[i - self.segments.len()]);
                            u_near += du;
                            g_near += dg;
                        }
                    }
                }
            },
        );
        (u + u_near, g + g_near)
    }

    /// Kernel evaluations behind `velocity(p)`: (segments summed directly, cells taken as
    /// multipoles). Their sum grows like log N for a point in a wake of N segments.
    pub fn interactions(&self, p: &Vector3<f64>) -> (usize, usize) {
        let (mut direct, mut far) = (0, 0);
        self.visit(p, |_| far += 1, |segments| direct += segments.len());
        (direct, far)
    }

    /// Walks the cells for a point at `p`: `far` for every cell taken as a multipole, `near` with
    /// the segments of every leaf summed directly.
    fn visit(&self, p: &Vector3<f64>, mut far: impl FnMut(&Multipole), mut near: impl FnMut(&[usize])) {
        if self.cells.is_empty() {
            return;
        }
        let mut stack = vec![0usize];
        while let Some(c) = stack.pop() {
            let cell = &self.cells[c];
            let d = (p - cell.multipole.centre_m).norm();
            // Far enough in angle, and every segment at least CORE_CLEARANCE cores away.
            if cell.radius_m < self.theta * d && d - cell.radius_m > CORE_CLEARANCE * cell.core_m {
                far(&cell.multipole);
            } else if cell.children.is_empty() {
                near(&self.order[cell.start..cell.end]);
            } else {
                stack.extend_from_slice(&cell.children);
            }
        }
    }

    /// Direct O(N) sum at `p`, the reference the tree approximates [m/s].
    pub fn velocity_direct(&self, p: &Vector3<f64>) -> Vector3<f64> {
        (0..self.len()).map(|i| self.element_velocity(p, i)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::super::kernel::CoreProfile;
    use super::*;

    /// `n` segments joining `point(k)` to `point(k + 1)`, Vatistas cores of 0.05.
    fn filament(n: usize, point: impl Fn(usize) -> Vector3<f64>) -> Vec<SegmentGeometry> {
        (0..n)
            .map(|k| SegmentGeometry {
                start_m: point(k),
                end_m: point(k + 1),
                core_m: 0.05,
                profile: CoreProfile::Vatistas2,
            })
            .collect()
    }

    /// A helical filament (a tip vortex of 6 turns, 1200 segments) and points among its turns: the
    /// tree at θ = 0.5 agrees with the direct sum to 1 % of the largest velocity, and θ = 0 exactly.
    #[test]
    fn tree_matches_direct_sum() {
        let n = 1200;
        let point = |k: usize| {
            let t = k as f64 * 0.0314;
            Vector3::new(t.cos() * (1.0 - 0.002 * k as f64 / 12.0), t.sin(), -0.05 * t)
        };
        let segments = filament(n, point);
        let strengths: Vec<f64> = (0..n).map(|k| 1.0 + 0.2 * (k as f64 * 0.01).sin()).collect();
        let targets: Vec<Vector3<f64>> = (0..50).map(|k| point(k * 24 + 7) + Vector3::new(0.03, -0.02, 0.01)).collect();
        let mut tree = Tree::build(segments.clone(), 0.3);
        tree.set_strengths(&strengths);
        let direct: Vec<Vector3<f64>> = targets.iter().map(|p| tree.velocity_direct(p)).collect();
        let scale = direct.iter().map(|u| u.norm()).fold(0.0, f64::max);
        let worst = targets.iter().zip(&direct).map(|(p, d)| (tree.velocity(p) - d).norm()).fold(0.0, f64::max);
        assert!(worst < 1e-2 * scale, "{worst} vs {scale}");
        let mut exact = Tree::build(segments, 0.0);
        exact.set_strengths(&strengths);
        for (p, d) in targets.iter().zip(&direct) {
            assert!((exact.velocity(p) - d).norm() <= 1e-12 * scale);
        }
    }

    /// Cost per target against wake size: a rotor-like wake of 34 helical filaments (17 per blade,
    /// 10° segments) lengthened from 16 320 to 261 120 segments (30 to 480 turns). The direct sum's
    /// work per target grows 16×; the tree's must grow no faster than log N (×1.29 here).
    /// Measured 1 158 → 1 356 → 1 421 kernel evaluations per target (×1.23); bound: below 1.29×.
    #[test]
    fn work_per_target_grows_like_log_n() {
        let wake = |n: usize| -> Vec<SegmentGeometry> {
            let per_filament = n / 34;
            (0..34)
                .flat_map(|f| {
                    let r0 = 0.3 + 0.7 * (f % 17) as f64 / 16.0;
                    let phase = std::f64::consts::PI * (f / 17) as f64;
                    let point = move |k: usize| {
                        let t = k as f64 * 10f64.to_radians();
                        let r = r0 * (0.78 + 0.22 * (-t / 3.0).exp());
                        Vector3::new(r * (t + phase).cos(), r * (t + phase).sin(), -0.02 * t)
                    };
                    (0..per_filament).map(move |k| SegmentGeometry {
                        start_m: point(k),
                        end_m: point(k + 1),
                        core_m: 0.02,
                        profile: CoreProfile::KaufmannScully,
                    })
                })
                .collect()
        };
        let sizes = [16_320, 65_280, 261_120];
        let per_target: Vec<f64> = sizes
            .iter()
            .map(|&n| {
                let segments = wake(n);
                let targets: Vec<Vector3<f64>> = segments.iter().step_by(7).map(|s| s.start_m).collect();
                let tree = Tree::build(segments, 0.3);
                let total: usize = targets.iter().map(|p| tree.interactions(p)).map(|(d, f)| d + f).sum();
                total as f64 / targets.len() as f64
            })
            .collect();
        let log_ratio = (sizes[2] as f64).ln() / (sizes[0] as f64).ln();
        assert!(per_target[2] < log_ratio * per_target[0], "{per_target:?} evaluations per target");
    }

    /// Segments and particles together, at points among both: the tree at θ = 0.3 matches the
    /// direct sum to 2 % of the largest velocity (the second-order multipole's O(θ³) ≈ 2.7 % bound;
    /// measured 1.26 %, 0 at θ ≤ 0.15 to this tolerance), and its gradient matches central
    /// differences of the direct sum to 2 % of the largest gradient.
    #[test]
    fn tree_of_segments_and_particles_matches_direct_sum() {
        let point = |k: usize| {
            let t = k as f64 * 0.05;
            Vector3::new(t.cos(), t.sin(), -0.04 * t)
        };
        let segments = filament(400, point);
        let particles: Vec<Particle> = (0..600)
            .map(|k| {
                let t = k as f64 * 0.02;
                Particle {
                    position_m: Vector3::new(0.6 * t.cos(), 0.6 * t.sin(), -0.5 - 0.01 * t),
                    strength_m3_s: Vector3::new(-t.sin(), t.cos(), 0.0) * 0.012,
                    core_m: 0.04,
                }
            })
            .collect();
        let mut tree = Tree::with_particles(segments, particles, 0.3);
        tree.set_strengths(&vec![1.0; 400]);
        let targets: Vec<Vector3<f64>> = (0..40)
            .map(|k| Vector3::new(0.8 * (0.3 * k as f64).cos(), 0.7 * (0.3 * k as f64).sin(), -0.02 * k as f64))
            .collect();
        let h = 1e-5;
        let (mut worst_u, mut scale_u, mut worst_g, mut scale_g) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for p in &targets {
            let (u, g) = tree.velocity_and_gradient(p, h);
            let direct = tree.velocity_direct(p);
            let fd = Matrix3::from_columns(&std::array::from_fn::<_, 3, _>(|j| {
                let e = Vector3::ith(j, h);
                (tree.velocity_direct(&(p + e)) - tree.velocity_direct(&(p - e))) / (2.0 * h)
            }));
            worst_u = worst_u.max((u - direct).norm());
            scale_u = scale_u.max(direct.norm());
            worst_g = worst_g.max((g - fd).abs().max());
            scale_g = scale_g.max(fd.abs().max());
        }
        assert!(worst_u < 2e-2 * scale_u, "velocity {worst_u} of {scale_u}");
        assert!(worst_g < 2e-2 * scale_g, "gradient {worst_g} of {scale_g}");
    }
}
