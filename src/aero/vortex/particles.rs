//! Vortex particles: Gaussian vortex blobs with vector strengths, their velocity and velocity
//! gradient, stretching, viscous core spreading and merging, and a free particle field that marches
//! them (the closed-form tests run on it; the full simulation's hybrid wake uses the same pieces).
//!
//! A particle at x_p of strength α = ∫ω dV [m³/s] and core σ carries the vorticity
//! α·ζ_σ(|x − x_p|), ζ_σ(r) = exp(−r²/2σ²)/((2π)^{3/2}σ³), and induces
//! u(x) = q(ρ)/(4π r³) · α × d,  d = x − x_p, r = |d|, ρ = r/σ,  q(ρ) = erf(ρ/√2) − √(2/π)·ρ·e^{−ρ²/2}
//! (the potential vortex element far away, solid rotation inside the core). A line of particles of
//! core σ is a vortex tube of Gaussian vorticity exp(−r²/a²) with a = √2·σ, so the Lamb–Oseen vortex
//! of age t is σ² = 2νt, and viscous diffusion is core spreading dσ²/dt = 2ν.
//!
//! Stretching uses the transposed scheme dα/dt = (∇u)ᵀ·α: with the particles' own field it
//! conserves the total vorticity Σα exactly (the classical (α·∇)u does not). Core spreading alone
//! never removes vorticity, so particles of opposite sign that overlap are merged (strengths summed,
//! position and core from the strength-weighted moments): where two wakes of opposite vorticity
//! meet, their circulation cancels instead of passing on at full strength.
//!
//! # Reference
//! Winckelmans & Leonard, "Contributions to vortex particle methods for the computation of
//! three-dimensional incompressible unsteady flows", J. Comput. Phys. 109 (1993) 247–273 (kernel,
//! transposed scheme, conservation); Cottet & Koumoutsakos, *Vortex Methods* (2000), ch. 2–5 (core
//! spreading, merging); Saffman, "The velocity of viscous vortex rings", Stud. Appl. Math. 49 (1970)
//! 371–380; Alvarez & Ning, "Reformulated vortex particle method and meshless large eddy simulation
//! of multirotor aircraft", J. Comput. Phys. (2024) (rotor wakes as particle fields).

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use std::collections::HashMap;
use std::f64::consts::PI;

/// √(2/π).
const SQRT_2_OVER_PI: f64 = 0.797_884_560_802_865_4;

/// One vortex particle.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particle {
    /// Position [m].
    pub position_m: Vector3<f64>,
    /// Vector strength α = ∫ω dV [m³/s].
    pub strength_m3_s: Vector3<f64>,
    /// Gaussian core σ [m].
    pub core_m: f64,
}

/// f(r) = q(r/σ)/(4π r³) and f'(r)/r, the radial factor of the kernel and of its gradient; series
/// below ρ = 10⁻³ where the closed form cancels.
#[inline]
fn kernel_factors(r: f64, sigma: f64) -> (f64, f64) {
    let rho = r / sigma;
    let s3 = sigma * sigma * sigma;
    if rho < 1e-3 {
        let f = SQRT_2_OVER_PI / (4.0 * PI * s3) * (1.0 / 3.0 - rho * rho / 10.0);
        let df_over_r = -SQRT_2_OVER_PI / (4.0 * PI * s3 * sigma * sigma) / 5.0;
        return (f, df_over_r);
    }
    let r3 = r * r * r;
    if rho > 8.0 {
        // the potential element: q = 1 − O(e^{−32})
        let f = 1.0 / (4.0 * PI * r3);
        return (f, -3.0 * f / (r * r));
    }
    let g = (-0.5 * rho * rho).exp();
    let q = libm::erf(rho / std::f64::consts::SQRT_2) - SQRT_2_OVER_PI * rho * g;
    let dq = SQRT_2_OVER_PI * rho * rho * g;
    let f = q / (4.0 * PI * r3);
    let df = dq / (sigma * 4.0 * PI * r3) - 3.0 * f / r;
    (f, df / r)
}

/// Velocity induced at `p` by `particle` [m/s].
#[inline]
pub fn particle_velocity(p: &Vector3<f64>, particle: &Particle) -> Vector3<f64> {
    let d = p - particle.position_m;
    let (f, _) = kernel_factors(d.norm(), particle.core_m);
    particle.strength_m3_s.cross(&d) * f
}

/// Velocity and its gradient ∂uᵢ/∂xⱼ induced at `p` by `particle` ([m/s], [1/s]).
#[inline]
pub fn particle_velocity_gradient(p: &Vector3<f64>, particle: &Particle) -> (Vector3<f64>, Matrix3<f64>) {
    let d = p - particle.position_m;
    let (f, df_over_r) = kernel_factors(d.norm(), particle.core_m);
    let a = particle.strength_m3_s;
    let axd = a.cross(&d);
    // ∂(α × d)ᵢ/∂dⱼ = ε_ikj αₖ: the matrix of d ↦ α × d
    let cross = Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0);
    (axd * f, axd * d.transpose() * df_over_r + cross * f)
}

/// Rate of change of a particle's strength under the velocity gradient at its position, transposed
/// scheme (∇u)ᵀ·α [m³/s²].
#[inline]
pub fn stretching(strength: &Vector3<f64>, gradient: &Matrix3<f64>) -> Vector3<f64> {
    gradient.transpose() * strength
}

/// When particles are merged.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Merging {
    /// Particles of opposite sign (α₁·α₂ < 0) merge closer than this many mean cores [-].
    pub opposite_overlap: f64,
    /// Particles of the same sense merge closer than this many mean cores (keeps the count bounded
    /// where stretching packs them) [-].
    pub same_overlap: f64,
}

impl Default for Merging {
    /// Opposite sign within one mean core (their Gaussians overlap at more than e^{−1/4} of the
    /// peak), the same sense within a fifth of a core.
    fn default() -> Self {
        Merging { opposite_overlap: 1.0, same_overlap: 0.2 }
    }
}

/// Merges overlapping particles in place (`merging`), each particle at most once per call, and
/// returns how many merges took place. A merged particle carries α₁ + α₂ at the |α|-weighted mean
/// position, with the |α|-weighted second moment of both cores and positions as its core, so the
/// total vorticity is exactly conserved.
pub fn merge(particles: &mut Vec<Particle>, merging: &Merging) -> usize {
    let pairs = merge_pairs(particles, merging);
    let mut gone = vec![false; particles.len()];
    for &(i, j) in &pairs {
        particles[i] = merged(&particles[i], &particles[j]);
        gone[j] = true;
    }
    let mut k = 0;
    particles.retain(|_| {
        k += 1;
        !gone[k - 1]
    });
    pairs.len()
}

/// The pairs (i, j), i < j, that `merge` would merge: each particle in at most one pair, each i
/// with its most overlapping free partner (a spatial hash of cells one reach wide, so O(N)).
pub fn merge_pairs(particles: &[Particle], merging: &Merging) -> Vec<(usize, usize)> {
    let n = particles.len();
    let reach =
        particles.iter().map(|p| p.core_m).fold(0.0, f64::max) * merging.opposite_overlap.max(merging.same_overlap);
    if n < 2 || reach <= 0.0 {
        return Vec::new();
    }
    let cell = |x: &Vector3<f64>| -> [i64; 3] { std::array::from_fn(|d| (x[d] / reach).floor() as i64) };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in particles.iter().enumerate() {
        grid.entry(cell(&p.position_m)).or_default().push(i);
    }
    let mut taken = vec![false; n];
    let mut pairs = Vec::new();
    for i in 0..n {
        if taken[i] {
            continue;
        }
        let c = cell(&particles[i].position_m);
        let mut best: Option<(usize, f64)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else { continue };
                    for &j in list {
                        if j <= i || taken[j] {
                            continue;
                        }
                        let (a, b) = (&particles[i], &particles[j]);
                        let distance = (a.position_m - b.position_m).norm();
                        let opposite = a.strength_m3_s.dot(&b.strength_m3_s) < 0.0;
                        let overlap = if opposite { merging.opposite_overlap } else { merging.same_overlap };
                        let limit = overlap * 0.5 * (a.core_m + b.core_m);
                        if distance < limit && best.is_none_or(|(_, d)| distance / limit < d) {
                            best = Some((j, distance / limit));
                        }
                    }
                }
            }
        }
        if let Some((j, _)) = best {
            taken[i] = true;
            taken[j] = true;
            pairs.push((i, j));
        }
    }
    pairs
}

/// One particle for two: strengths summed, |α|-weighted position and second moment.
pub fn merged(a: &Particle, b: &Particle) -> Particle {
    let (wa, wb) = (a.strength_m3_s.norm(), b.strength_m3_s.norm());
    let (wa, wb) = if wa + wb > 0.0 { (wa / (wa + wb), wb / (wa + wb)) } else { (0.5, 0.5) };
    let position_m = a.position_m * wa + b.position_m * wb;
    let spread = |p: &Particle| p.core_m * p.core_m + (p.position_m - position_m).norm_squared() / 3.0;
    Particle {
        position_m,
        strength_m3_s: a.strength_m3_s + b.strength_m3_s,
        core_m: (wa * spread(a) + wb * spread(b)).sqrt(),
    }
}

/// Total vorticity Σα of `particles` [m³/s].
pub fn total_vorticity(particles: &[Particle]) -> Vector3<f64> {
    particles.iter().map(|p| p.strength_m3_s).sum()
}

/// Linear impulse ½·Σ x × α of `particles` (per unit density) [m⁴/s].
pub fn linear_impulse(particles: &[Particle]) -> Vector3<f64> {
    particles.iter().map(|p| p.position_m.cross(&p.strength_m3_s)).sum::<Vector3<f64>>() * 0.5
}

/// A field of particles alone in unbounded fluid of viscosity ν, marched by Heun's method (second
/// order), with direct O(N²) sums or the Barnes–Hut tree: the reference dynamics of the particles,
/// sized for tests and examples.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleField {
    /// The particles.
    pub particles: Vec<Particle>,
    /// Kinematic viscosity ν (core spreading dσ²/dt = 2ν) [m²/s].
    pub viscosity_m2_s: f64,
    /// Merging of overlapping particles after each step (None: never).
    pub merging: Option<Merging>,
    /// Barnes–Hut opening angle of the rates (0: direct sums) [-].
    pub opening_angle: f64,
    /// Time since the start [s].
    pub time_s: f64,
}

impl ParticleField {
    /// Velocity and velocity gradient of the field at every point of `points`.
    pub fn velocities(&self, points: &[Vector3<f64>]) -> Vec<(Vector3<f64>, Matrix3<f64>)> {
        points
            .par_iter()
            .map(|x| {
                self.particles.iter().fold((Vector3::zeros(), Matrix3::zeros()), |(u, g), p| {
                    let (du, dg) = particle_velocity_gradient(x, p);
                    (u + du, g + dg)
                })
            })
            .collect()
    }

    /// Velocity of the field at `p` [m/s].
    pub fn velocity(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.particles.iter().map(|q| particle_velocity(p, q)).sum()
    }

    /// Rates (dx/dt, dα/dt) of every particle.
    fn rates(&self) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        let points: Vec<Vector3<f64>> = self.particles.iter().map(|p| p.position_m).collect();
        let fields = if self.opening_angle > 0.0 {
            let tree = super::Tree::with_particles(Vec::new(), self.particles.clone(), self.opening_angle);
            let h = 1e-2 * self.particles.iter().map(|p| p.core_m).fold(f64::INFINITY, f64::min);
            points.par_iter().map(|x| tree.velocity_and_gradient(x, h)).collect()
        } else {
            self.velocities(&points)
        };
        fields.into_iter().zip(&self.particles).map(|((u, g), p)| (u, stretching(&p.strength_m3_s, &g))).collect()
    }

    /// One step of `dt_s`: Heun's predictor–corrector on positions and strengths, exact core
    /// spreading, then merging. Returns the merges of this step.
    pub fn advance(&mut self, dt_s: f64) -> usize {
        let start = self.particles.clone();
        let spread = 2.0 * self.viscosity_m2_s * dt_s;
        let first = self.rates();
        for (p, (u, s)) in self.particles.iter_mut().zip(&first) {
            p.position_m += dt_s * u;
            p.strength_m3_s += dt_s * s;
            p.core_m = (p.core_m * p.core_m + spread).sqrt();
        }
        let second = self.rates();
        for ((p, p0), ((u0, s0), (u1, s1))) in self.particles.iter_mut().zip(&start).zip(first.iter().zip(&second)) {
            p.position_m = p0.position_m + 0.5 * dt_s * (u0 + u1);
            p.strength_m3_s = p0.strength_m3_s + 0.5 * dt_s * (s0 + s1);
        }
        self.time_s += dt_s;
        self.merging.map_or(0, |m| merge(&mut self.particles, &m))
    }
}

/// Particles of a thin vortex ring: radius `radius_m` about the z axis in the plane z = `z_m`,
/// circulation `gamma` [m²/s] (positive: moving towards +z), Gaussian core vorticity ∝ exp(−r²/a²),
/// a = `core_a_m`. `per_turn` stations round the ring; the core is resolved by a square lattice of
/// spacing `lattice_m` out to 3a of sub-particles with core `sub_core_m` (the lattice weights are the
/// Gaussian of a₀² = a² − 2σ_s², so the blobs rebuild a); `lattice_m` of zero puts one particle of
/// core a/√2 per station.
pub fn vortex_ring(
    radius_m: f64,
    z_m: f64,
    gamma: f64,
    core_a_m: f64,
    per_turn: usize,
    lattice_m: f64,
    sub_core_m: f64,
) -> Vec<Particle> {
    let mut section: Vec<(f64, f64, f64, f64)> = Vec::new();
    if lattice_m <= 0.0 {
        section.push((0.0, 0.0, 1.0, core_a_m / std::f64::consts::SQRT_2));
    } else {
        let a0 = (core_a_m * core_a_m - 2.0 * sub_core_m * sub_core_m).max(0.0).sqrt();
        let extent = 3.0 * a0;
        let n = (extent / lattice_m).floor() as i64;
        for i in -n..=n {
            for j in -n..=n {
                let (dr, dz) = (i as f64 * lattice_m, j as f64 * lattice_m);
                if dr * dr + dz * dz <= extent * extent + 1e-12 {
                    let w = if a0 > 0.0 { (-(dr * dr + dz * dz) / (a0 * a0)).exp() } else { 1.0 };
                    section.push((dr, dz, w, sub_core_m));
                }
            }
        }
        let total: f64 = section.iter().map(|s| s.2).sum();
        section.iter_mut().for_each(|s| s.2 /= total);
    }
    (0..per_turn)
        .flat_map(|k| {
            let theta = std::f64::consts::TAU * k as f64 / per_turn as f64;
            let (s, c) = theta.sin_cos();
            section.iter().map(move |&(dr, dz, w, core_m)| {
                let r = radius_m + dr;
                let length = std::f64::consts::TAU * r / per_turn as f64;
                Particle {
                    position_m: Vector3::new(r * c, r * s, z_m + dz),
                    strength_m3_s: Vector3::new(-s, c, 0.0) * (gamma * w * length),
                    core_m,
                }
            })
        })
        .collect()
}

/// Axial position of a ring's vorticity centroid Z = ∫ω r² z dA / ∫ω r² dA (Saffman's definition; a
/// particle's ω dA is |α|/r for its length ∝ r, r the distance from the z axis) and its rate dZ/dt
/// from the particle velocities ([m], [m/s]); the rate is the ring's speed.
pub fn ring_centroid(field: &ParticleField, particles: &[usize]) -> (f64, f64) {
    let points: Vec<Vector3<f64>> = particles.iter().map(|&i| field.particles[i].position_m).collect();
    let velocities: Vec<Vector3<f64>> = points.par_iter().map(|x| field.velocity(x)).collect();
    let (mut num, mut den, mut dnum, mut dden) = (0.0, 0.0, 0.0, 0.0);
    for ((&i, x), u) in particles.iter().zip(&points).zip(&velocities) {
        let r2 = x.x * x.x + x.y * x.y;
        let w = field.particles[i].strength_m3_s.norm() / r2.sqrt();
        let dr2 = 2.0 * (x.x * u.x + x.y * u.y);
        num += w * r2 * x.z;
        den += w * r2;
        dnum += w * (dr2 * x.z + r2 * u.z);
        dden += w * dr2;
    }
    let z = num / den;
    (z, (dnum - z * dden) / den)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(particles: Vec<Particle>, viscosity_m2_s: f64) -> ParticleField {
        ParticleField { particles, viscosity_m2_s, merging: None, opening_angle: 0.0, time_s: 0.0 }
    }

    /// The analytic gradient against central differences of the velocity (relative 1e-6), at
    /// distances from inside the core (including the series branch) to far outside.
    #[test]
    fn gradient_is_the_derivative_of_the_velocity() {
        let p = Particle {
            position_m: Vector3::new(0.1, -0.2, 0.3),
            strength_m3_s: Vector3::new(0.3, -0.5, 0.8),
            core_m: 0.2,
        };
        for offset in [Vector3::new(1e-5, 0.0, 0.0), Vector3::new(0.05, 0.1, -0.02), Vector3::new(0.5, -0.4, 0.9)] {
            let x = p.position_m + offset;
            let (_, g) = particle_velocity_gradient(&x, &p);
            let h = 1e-6;
            for j in 0..3 {
                let e = Vector3::ith(j, h);
                let fd = (particle_velocity(&(x + e), &p) - particle_velocity(&(x - e), &p)) / (2.0 * h);
                for i in 0..3 {
                    let scale = g.abs().max().max(1e-12);
                    assert!((g[(i, j)] - fd[i]).abs() < 1e-6 * scale, "{i}{j}: {} vs {}", g[(i, j)], fd[i]);
                }
            }
        }
    }

    /// A thin ring (R = 1, a = 0.1, Γ = 1, Gaussian core) moves at Saffman's
    /// U = Γ/(4πR)[ln(8R/a) − 0.558] = 0.3043; the resolved core's centroid speed within 2 %.
    #[test]
    fn thin_ring_speed() {
        let per_turn = 120;
        let ring = vortex_ring(1.0, 0.0, 1.0, 0.1, per_turn, 0.04, 0.05);
        let section = ring.len() / per_turn;
        let f = field(ring, 0.0);
        let (_, speed) = ring_centroid(&f, &(0..section).collect::<Vec<_>>());
        let expected = (80.0f64.ln() - 0.558) / (4.0 * PI);
        eprintln!("thin ring: {speed:.5} (Saffman {expected:.5}, {:+.2} %)", 100.0 * (speed / expected - 1.0));
        assert!((speed / expected - 1.0).abs() < 0.02, "{speed} vs {expected}");
    }

    /// Saffman's viscous ring: a ring started at t₀ = 2 with the core √(4νt₀) (ν = 10⁻³, R = 1,
    /// Γ = 1), marched with core spreading, moves at U = Γ/(4πR)[ln(8R/√(4νt)) − 0.558]: 0.3043 at
    /// t = 2.5 within 3 %, and slower at t = 3 than at 2.5.
    #[test]
    fn viscous_ring_slows_as_saffman_says() {
        let (nu, t0, per_turn): (f64, f64, usize) = (1e-3, 2.0, 120);
        let ring = vortex_ring(1.0, 0.0, 1.0, (4.0 * nu * t0).sqrt(), per_turn, 0.035, 0.055);
        let section: Vec<usize> = (0..ring.len() / per_turn).collect();
        let mut f =
            ParticleField { particles: ring, viscosity_m2_s: nu, merging: None, opening_angle: 0.3, time_s: t0 };
        let saffman = |t: f64| (8.0 / (4.0 * nu * t).sqrt()).ln() / (4.0 * PI) - 0.558 / (4.0 * PI);
        // the core turns at up to ω₀/2 = Γ/(2πa²) ≈ 20 rad/s: ¼ rad per step
        let dt = 0.0125;
        let mut speeds = Vec::new();
        for target in [2.5, 3.0] {
            while f.time_s < target - 1e-9 {
                f.advance(dt);
            }
            let (_, speed) = ring_centroid(&f, &section);
            eprintln!("viscous ring at t = {target}: {speed:.5} (Saffman {:.5})", saffman(target));
            speeds.push(speed);
        }
        assert!((speeds[0] / saffman(2.5) - 1.0).abs() < 0.03, "{} vs {}", speeds[0], saffman(2.5));
        assert!(speeds[1] < speeds[0], "{speeds:?}");
    }

    /// Leapfrogging rings (Γ = 1, R₀ = 0.7906, a = 0.1R₀, ΔZ = R₀): period ≈ 8.75 within 5 %, the
    /// time between the first and third passes of one ring through the other. Over the run the total
    /// vorticity stays within 1 % of Σ|α| of zero and the linear impulse within 1 % of its start.
    #[test]
    fn leapfrogging_rings() {
        let (r0, per_turn) = (0.7906, 160);
        let mut particles = vortex_ring(r0, 0.0, 1.0, 0.1 * r0, per_turn, 0.0, 0.0);
        particles.extend(vortex_ring(r0, r0, 1.0, 0.1 * r0, per_turn, 0.0, 0.0));
        let magnitude: f64 = particles.iter().map(|p| p.strength_m3_s.norm()).sum();
        let impulse0 = linear_impulse(&particles);
        let mut f = field(particles, 0.0);
        let dt = 0.025;
        let gap = |f: &ParticleField| {
            let z = |range: std::ops::Range<usize>| f.particles[range].iter().map(|p| p.position_m.z).sum::<f64>();
            (z(per_turn..2 * per_turn) - z(0..per_turn)) / per_turn as f64
        };
        let mut passes = Vec::new();
        let mut previous = gap(&f);
        let (mut worst_vorticity, mut worst_impulse) = (0.0f64, 0.0f64);
        while passes.len() < 3 && f.time_s < 14.0 {
            f.advance(dt);
            let now = gap(&f);
            if now * previous < 0.0 {
                passes.push(f.time_s - dt * now / (now - previous));
            }
            previous = now;
            worst_vorticity = worst_vorticity.max(total_vorticity(&f.particles).norm() / magnitude);
            worst_impulse = worst_impulse.max((linear_impulse(&f.particles) - impulse0).norm() / impulse0.norm());
        }
        eprintln!("leapfrogging: passes at {passes:?}, Σα {worst_vorticity:.1e} of Σ|α|, impulse {worst_impulse:.1e}");
        assert_eq!(passes.len(), 3, "{passes:?}");
        let period = passes[2] - passes[0];
        assert!((period / 8.75 - 1.0).abs() < 0.05, "period {period}");
        assert!(worst_vorticity < 0.01 && worst_impulse < 0.01, "{worst_vorticity} {worst_impulse}");
    }

    /// A straight line of particles (Γ = 1, ν = 10⁻³, started at σ₀ = 0.05, i.e. t₀ = σ₀²/2ν) is
    /// the Lamb–Oseen vortex: at t = 5 the swirl peaks at 1.12091·√(4νt) with height
    /// 0.63817·Γ/(2π·√(4νt)), both within 2 %.
    #[test]
    fn line_of_particles_diffuses_as_lamb_oseen() {
        let (nu, sigma0, h) = (1e-3, 0.05, 0.04);
        let n = 1001;
        let particles: Vec<Particle> = (0..n)
            .map(|i| Particle {
                position_m: Vector3::new(0.0, 0.0, (i as f64 - (n / 2) as f64) * h),
                strength_m3_s: Vector3::new(0.0, 0.0, h),
                core_m: sigma0,
            })
            .collect();
        let mut f = field(particles, nu);
        f.time_s = sigma0 * sigma0 / (2.0 * nu);
        while f.time_s < 5.0 - 1e-9 {
            f.advance(0.25);
        }
        let width = (4.0 * nu * f.time_s).sqrt();
        let (mut peak_r, mut peak_v) = (0.0, 0.0);
        for k in 1..2000 {
            let r = k as f64 * 2.5 * width / 2000.0;
            let v = f.velocity(&Vector3::new(r, 0.0, 0.0)).y;
            if v > peak_v {
                (peak_r, peak_v) = (r, v);
            }
        }
        let (r_expected, v_expected) = (1.12091 * width, 0.63817 / (2.0 * PI * width));
        eprintln!("Lamb–Oseen: peak at {peak_r:.5} ({r_expected:.5}), {peak_v:.5} ({v_expected:.5})");
        assert!((peak_r / r_expected - 1.0).abs() < 0.02 && (peak_v / v_expected - 1.0).abs() < 0.02);
    }

    /// Two antiparallel Gaussian tubes (±Γ, 0.2 apart, ν = 10⁻³) cancel by diffusion across their
    /// symmetry plane at the erf rate: the circulation of one half-plane, the line integral of the
    /// marched field's velocity along the plane, is Γ·erf(d/(2√(4νt))) within 2 % of Γ at t = 2, 5
    /// and 10 (merging off: this is the diffusion itself).
    #[test]
    fn antiparallel_tubes_cancel_at_the_erf_rate() {
        let (nu, d, h, sigma0) = (1e-3, 0.2, 0.04, 0.03);
        let n = 801;
        let line = |x: f64, sign: f64| {
            (0..n).map(move |i| Particle {
                position_m: Vector3::new(x, 0.0, (i as f64 - (n / 2) as f64) * h),
                strength_m3_s: Vector3::new(0.0, 0.0, sign * h),
                core_m: sigma0,
            })
        };
        let mut f = field(line(0.5 * d, 1.0).chain(line(-0.5 * d, -1.0)).collect(), nu);
        f.time_s = sigma0 * sigma0 / (2.0 * nu);
        for target in [2.0, 5.0, 10.0] {
            while f.time_s < target - 1e-9 {
                f.advance(0.1);
            }
            // circulation of x > 0: −∫u_y(0, y) dy, on y = d·sinh(s) out to |y| ≈ 10⁴ d
            let y0 = f.particles[0].position_m.y;
            let (steps, s_max) = (4000, 10.0f64);
            let ds = 2.0 * s_max / steps as f64;
            let half: f64 = (0..steps)
                .map(|k| {
                    let s = -s_max + (k as f64 + 0.5) * ds;
                    let y = y0 + d * s.sinh();
                    -f.velocity(&Vector3::new(0.0, y, 0.0)).y * d * s.cosh() * ds
                })
                .sum();
            let expected = libm::erf(d / (2.0 * (4.0 * nu * f.time_s).sqrt()));
            eprintln!("antiparallel tubes at t = {target}: {half:.4} (erf {expected:.4})");
            assert!((half - expected).abs() < 0.02, "t = {target}: {half} vs {expected}");
        }
    }

    /// Merging: a coincident opposite pair annihilates, a distant one is left alone, and the total
    /// vorticity of a random cloud is unchanged to rounding (1e-12 of Σ|α|).
    #[test]
    fn merging_cancels_opposite_overlapping_particles() {
        let p = |x: f64, a: f64, core_m: f64| Particle {
            position_m: Vector3::new(x, 0.0, 0.0),
            strength_m3_s: Vector3::new(0.0, a, 0.0),
            core_m,
        };
        let mut pair = vec![p(0.0, 1.0, 0.1), p(0.05, -1.0, 0.1), p(1.0, 1.0, 0.1), p(1.5, -1.0, 0.1)];
        assert_eq!(merge(&mut pair, &Merging::default()), 1);
        assert_eq!(pair.len(), 3);
        assert!(pair[0].strength_m3_s.norm() < 1e-15);
        let mut cloud: Vec<Particle> = (0..500)
            .map(|i| {
                let t = i as f64;
                Particle {
                    position_m: Vector3::new((1.3 * t).sin(), (0.7 * t).cos(), (2.9 * t).sin()) * 0.3,
                    strength_m3_s: Vector3::new((0.3 * t).cos(), (1.1 * t).sin(), (0.5 * t).sin()),
                    core_m: 0.05,
                }
            })
            .collect();
        let (before, magnitude) = (total_vorticity(&cloud), cloud.iter().map(|p| p.strength_m3_s.norm()).sum::<f64>());
        let merges = merge(&mut cloud, &Merging::default());
        assert!(merges > 0);
        assert!((total_vorticity(&cloud) - before).norm() < 1e-12 * magnitude);
    }
}
