//! The hybrid wake: rolled-up filaments older than the conversion age become vortex particles
//! (`super::super::particles`), which move, spread and merge with the rest of the wake.

use super::*;

/// Gaussian particle core σ of a filament core r_c: the Lamb–Oseen vortex peaks at r_c = 1.12091·a
/// and a line of particles has a = √2·σ (`particles`).
pub(super) const SIGMA_OVER_CORE: f64 = 1.0 / (1.12091 * std::f64::consts::SQRT_2);

/// Particles of the same sense merge closer than this many mean cores (`particles::Merging`).
pub(super) const SAME_SENSE_OVERLAP: f64 = 0.2;

/// Largest spacing of the particles a filament becomes, in particle cores: overlapping blobs make
/// a tube (Cottet & Koumoutsakos §2.5: h/σ ≤ 1); sparser ones are a chain that stretching breaks up.
pub(super) const PARTICLE_SPACING: f64 = 1.0;

/// Particles weaker than this fraction of the strongest are dropped (what cancellation leaves).
pub(super) const NEGLIGIBLE_PARTICLE: f64 = 1e-4;

/// A vortex particle of the hybrid wake with the history its time march needs (as `Row`).
#[derive(Debug, Clone)]
pub(super) struct WakeParticle {
    pub(super) particle: Particle,
    /// 0-based rotor whose wake it came from (its core growth).
    pub(super) rotor: usize,
    /// Wake age in time steps at `born_step`.
    pub(super) age_at_birth: usize,
    pub(super) born_step: usize,
    /// Whether it was converted from a tip vortex (the returned-vortex count).
    pub(super) tip: bool,
    pub(super) u: Vector3<f64>,
    pub(super) u_prev: Option<Vector3<f64>>,
    pub(super) x_prev: Option<Vector3<f64>>,
    pub(super) start: Option<Vector3<f64>>,
    /// Stretching rate dα/dt from the last sweep, and one step earlier [m³/s²].
    pub(super) stretch: Vector3<f64>,
    pub(super) stretch_prev: Option<Vector3<f64>>,
}

impl WakeParticle {
    /// The |α|-weighted merge of `a` and `b`; their stretching rates add, as their strengths do.
    pub(super) fn merged(a: &WakeParticle, b: &WakeParticle) -> WakeParticle {
        let (na, nb) = (a.particle.strength_m3_s.norm(), b.particle.strength_m3_s.norm());
        let wa = if na + nb > 0.0 { na / (na + nb) } else { 0.5 };
        let mix = |x: Vector3<f64>, y: Vector3<f64>| x * wa + y * (1.0 - wa);
        let both = |x: Option<Vector3<f64>>, y: Option<Vector3<f64>>| x.zip(y).map(|(x, y)| mix(x, y));
        let heavier = if wa >= 0.5 { a } else { b };
        WakeParticle {
            particle: particles::merged(&a.particle, &b.particle),
            u: mix(a.u, b.u),
            u_prev: both(a.u_prev, b.u_prev),
            x_prev: both(a.x_prev, b.x_prev),
            start: both(a.start, b.start),
            stretch: a.stretch + b.stretch,
            stretch_prev: a.stretch_prev.zip(b.stretch_prev).map(|(x, y)| x + y),
            ..heavier.clone()
        }
    }
}

/// A far-wake ring leaving the filaments: its two trailers (between the newer and the older row)
/// and the shed segment on the newer row become particles.
pub(super) struct Conversion {
    pub(super) sheet: usize,
    pub(super) newer: Row,
    pub(super) gamma_newer: f64,
    pub(super) older: Row,
    pub(super) gamma_older: f64,
    /// Wake age of the older row [steps].
    pub(super) age: usize,
}

impl Simulation {
    /// The particles as the tree takes them.
    pub(super) fn particle_list(&self) -> Vec<Particle> {
        self.particles.iter().map(|wp| wp.particle).collect()
    }

    /// The wake's vortex particles now (none with `WakeModel::Filaments`).
    pub fn particles(&self) -> Vec<Particle> {
        self.particle_list()
    }

    /// Vortex particles in the wake now.
    pub fn wake_particles(&self) -> usize {
        self.particles.len()
    }

    /// The particles converted from tip vortices.
    pub fn tip_particles(&self) -> Vec<Particle> {
        self.particles.iter().filter(|wp| wp.tip).map(|wp| wp.particle).collect()
    }

    /// The particles of a far-wake ring leaving the filaments: each trailer and the shed segment on
    /// the newer row in pieces no longer than `PARTICLE_SPACING` cores (strength Γ·r₀ per piece), so the vorticity removed from the filaments is the vorticity added as particles. Cores: the
    /// filament's at that age, as a Gaussian (`SIGMA_OVER_CORE`); history: the nodes' averaged.
    pub(super) fn converted(&self, c: &Conversion, delta: &[f64]) -> Vec<WakeParticle> {
        let k = c.sheet / self.blades();
        let chi = self.setups[k].rotor.rotation.sign();
        let core_m = SIGMA_OVER_CORE * self.core_m(k, (c.age as f64 - 0.5) * self.dt_s, delta);
        let at = |row: &Row, side: usize, w: f64| -> [Option<Vector3<f64>>; 4] {
            let pick = |v: &[Vector3<f64>]| v.get(side).map(|x| *x * w);
            [
                pick(&row.x),
                row.start.as_deref().and_then(pick),
                row.u_prev.as_deref().and_then(pick),
                row.x_prev.as_deref().and_then(pick),
            ]
        };
        let blend = |parts: &[[Option<Vector3<f64>>; 4]]| -> [Option<Vector3<f64>>; 4] {
            std::array::from_fn(|q| parts.iter().try_fold(Vector3::zeros(), |sum, p| p[q].map(|v| sum + v)))
        };
        let particle = |state: [Option<Vector3<f64>>; 4], strength: Vector3<f64>, tip: bool| WakeParticle {
            particle: Particle { position_m: state[0].unwrap_or_default(), strength_m3_s: strength, core_m },
            rotor: k,
            age_at_birth: c.age,
            born_step: self.steps,
            tip,
            u: Vector3::zeros(),
            start: state[1],
            u_prev: state[2],
            x_prev: state[3],
            stretch: Vector3::zeros(),
            stretch_prev: None,
        };
        // pieces no longer than one core, so neighbouring particles overlap into a tube
        let pieces = |length: f64| ((length / (PARTICLE_SPACING * core_m)).ceil() as usize).clamp(1, 256);
        let mut out = Vec::new();
        for (side, sign, tip) in [(0, -1.0, false), (1, 1.0, true)] {
            let r0 = c.older.x[side] - c.newer.x[side];
            let n = pieces(r0.norm());
            for q in 0..n {
                let w = (q as f64 + 0.5) / n as f64;
                let state = blend(&[at(&c.newer, side, 1.0 - w), at(&c.older, side, w)]);
                out.push(particle(state, r0 * (sign * chi * c.gamma_older / n as f64), tip));
            }
        }
        let shed = chi * (c.gamma_older - c.gamma_newer);
        let span = c.newer.x[1] - c.newer.x[0];
        if shed.abs() > NEGLIGIBLE_PARTICLE * c.gamma_older.abs().max(1e-12) {
            let n = pieces(span.norm());
            for q in 0..n {
                let w = (q as f64 + 0.5) / n as f64;
                let state = blend(&[at(&c.newer, 0, 1.0 - w), at(&c.newer, 1, w)]);
                out.push(particle(state, span * (shed / n as f64), false));
            }
        }
        out
    }

    /// Drops particles older than their rotor's wake age (the wake's end, as for filaments) and
    /// those that cancellation left negligible, then merges overlapping ones.
    pub(super) fn prune_and_merge_particles(&mut self) {
        if self.particles.is_empty() {
            return;
        }
        let steps = self.steps;
        let lines = &self.lines;
        self.particles.retain(|wp| wp.age_at_birth + (steps - wp.born_step) <= lines[wp.rotor].max_rows);
        let strongest = self.particles.iter().map(|wp| wp.particle.strength_m3_s.norm()).fold(0.0, f64::max);
        self.particles.retain(|wp| wp.particle.strength_m3_s.norm() > NEGLIGIBLE_PARTICLE * strongest);
        let merging = Merging { opposite_overlap: self.options.merge_overlap, same_overlap: SAME_SENSE_OVERLAP };
        let pairs = particles::merge_pairs(&self.particle_list(), &merging);
        if pairs.is_empty() {
            return;
        }
        let mut gone = vec![false; self.particles.len()];
        for &(i, j) in &pairs {
            self.particles[i] = WakeParticle::merged(&self.particles[i], &self.particles[j]);
            gone[j] = true;
        }
        let mut q = 0;
        self.particles.retain(|_| {
            q += 1;
            !gone[q - 1]
        });
        self.particle_merges += pairs.len();
    }
}
