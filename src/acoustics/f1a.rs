//! Farassat's formulation 1A for compact (lifting-line) source elements, and the closed-form
//! reception time at a constant-velocity observer.
//!
//! # Reference
//! F. Farassat, "Derivation of Formulations 1 and 1A of Farassat", NASA/TM-2007-214853.
//! Compact monopole: R. Lopes, "Compact Assumption Applied to the Monopole Term of Farassat's
//! Formulations", AIAA 2016-2721: `4π p_T = ρ₀ V ∂²/∂t² [1/(r|1−M_r|)]` with V = Λ·Δr.
//! Compact dipole (formulation 1): `4π p_L = (1/c) ∂/∂t [f·r̂/(r|1−M_r|)] + [f·r̂/(r²|1−M_r|)]`.
//! Observer-time derivatives are `∂/∂t = 1/(1−M_r) ∂/∂τ` at a fixed observer position; the
//! observer's own motion only selects which position is used.

use nalgebra::Vector3;

/// Kinematic and load state of one compact source element at one source time τ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceSample {
    /// Source time τ [s].
    pub tau_s: f64,
    /// Position y and its derivatives y', y'', y''' [m, m/s, m/s², m/s³].
    pub y: Vector3<f64>,
    /// Velocity y' [m/s].
    pub y1: Vector3<f64>,
    /// Acceleration y'' [m/s²].
    pub y2: Vector3<f64>,
    /// Jerk y''' [m/s³].
    pub y3: Vector3<f64>,
    /// Force per unit span exerted *on the fluid* and its time derivative [N/m, N/(m·s)].
    pub f: Vector3<f64>,
    /// Time derivative f' of the force per unit span on the fluid [N/(m·s)].
    pub f1: Vector3<f64>,
}

/// Signal received from one source sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Received {
    /// Reception time t [s].
    pub t_s: f64,
    /// Thickness-noise pressure p_T [Pa].
    pub thickness_pa: f64,
    /// Loading-noise pressure p_L [Pa].
    pub loading_pa: f64,
    /// Source Mach number towards the observer, M_r = y'·r̂/c.
    pub mach_r: f64,
    /// Source–observer distance at emission → reception [m].
    pub distance_m: f64,
}

/// Constants of one element: `ρ₀·Λ·Δr/(4π)` and `Δr/(4π·c)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementConstants {
    /// ρ₀·Λ·Δr/(4π), Λ the cross-section area and Δr the span [kg].
    pub thickness: f64,
    /// Δr/(4π·c) [s].
    pub loading: f64,
}

impl ElementConstants {
    /// Constants of an element of cross-section `area_m2` [m²] and span `span_m` [m] in air of
    /// density `density_kg_m3` [kg/m³] and sound speed `speed_of_sound_m_s` [m/s].
    pub fn new(density_kg_m3: f64, speed_of_sound_m_s: f64, area_m2: f64, span_m: f64) -> Self {
        let four_pi = 4.0 * std::f64::consts::PI;
        ElementConstants {
            thickness: density_kg_m3 * area_m2 * span_m / four_pi,
            loading: span_m / (four_pi * speed_of_sound_m_s),
        }
    }
}

/// Reception delay t − τ of a signal emitted at τ from a point at `r0` = x(τ) − y(τ) relative to an
/// observer moving at constant `observer_velocity` (subsonic), in a medium at rest:
/// `t − τ = (|r|/c)·(M_or + √(M_or² + 1 − M_o²))/(1 − M_o²)`.
#[inline(always)]
pub fn reception_delay(r0: Vector3<f64>, observer_velocity: Vector3<f64>, c: f64) -> f64 {
    // The root of (c² − v²)Δt² − 2(r·v)Δt − |r|² = 0 taken without normalising r first.
    let rv = r0.dot(&observer_velocity);
    let a = c * c - observer_velocity.norm_squared();
    (rv + (rv * rv + a * r0.norm_squared()).sqrt()) / a
}

/// Pressure from one compact element sample at the observer that sits at `observer_at_tau` at the
/// emission time and moves at `observer_velocity`.
///
/// The vector derivatives of r̂ only ever appear dotted with the source velocity or the load, so
/// everything reduces to scalar products of r̂ with y', y'', y''', f, f' and of y' with y'', f.
#[inline(always)]
pub fn compact_f1a(
    s: &SourceSample,
    k: ElementConstants,
    observer_at_tau: Vector3<f64>,
    observer_velocity: Vector3<f64>,
    c: f64,
) -> Received {
    let r0 = observer_at_tau - s.y;
    let delay = reception_delay(r0, observer_velocity, c);
    let rv = r0 + observer_velocity * delay;
    let r = c * delay;
    let inv_r = 1.0 / r;
    let rhat = rv * inv_r;
    let inv_c = 1.0 / c;

    let (ra, rb, rj) = (rhat.dot(&s.y1), rhat.dot(&s.y2), rhat.dot(&s.y3));
    let (aa, ab) = (s.y1.norm_squared(), s.y1.dot(&s.y2));
    let (fr, f1r, fa) = (rhat.dot(&s.f), rhat.dot(&s.f1), s.f.dot(&s.y1));

    // With rv' = −y' and rv'' = −y'' at a fixed observer point: r' = −r̂·y',
    // r'' = (|y'|² − rv·y'' − r'²)/r, r̂' = (−y' + r̂ (r̂·y'))/r.
    let r1 = -ra;
    let r2 = (aa - r * rb - ra * ra) * inv_r;
    let a_rhat1 = (ra * ra - aa) * inv_r;
    let b_rhat1 = (rb * ra - ab) * inv_r;
    let f_rhat1 = (fr * ra - fa) * inv_r;
    // y'·r̂'' from r̂'' = (2 r'² r̂ − r r'' r̂ + 2 r' y' − r y'')/r².
    let a_rhat2 = (2.0 * r1 * r1 * ra - r * r2 * ra + 2.0 * r1 * aa - r * ab) * inv_r * inv_r;

    let mr = ra * inv_c;
    let mr1 = (rb + a_rhat1) * inv_c;
    let mr2 = (rj + 2.0 * b_rhat1 + a_rhat2) * inv_c;

    // R_nm = r^−n (1 − M_r)^−m and their τ-derivatives.
    let r01 = 1.0 / (1.0 - mr);
    let r11 = inv_r * r01;
    let r02 = r01 * r01;
    let r21 = r11 * inv_r;
    let r10d = -inv_r * inv_r * r1;
    let r01d = r02 * mr1;
    let g = -inv_r * r1 + r01 * mr1;
    let r11d = g * r11;
    let r11dd = (-r10d * r1 - inv_r * r2 + r01d * mr1 + r01 * mr2) * r11 + g * r11d;

    let thickness = k.thickness * (r02 * r11dd + r01 * r01d * r11d);
    let loading = k.loading * (f1r * r01 * r11 + r01 * (r11d * fr + r11 * f_rhat1) + c * r21 * fr);

    Received { t_s: s.tau_s + delay, thickness_pa: thickness, loading_pa: loading, mach_r: mr, distance_m: r }
}

/// Source samples of one element stored column-wise, so the kernel runs across samples in SIMD
/// lanes for one observer.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SampleColumns {
    tau: Vec<f64>,
    /// Components of y, y′, y″, y‴, f, f′: `v[3·q + axis]` for quantity q.
    v: [Vec<f64>; 18],
}

/// Received signals of every sample of one element, column-wise.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReceivedColumns {
    /// Reception time of each sample [s].
    pub t_s: Vec<f64>,
    /// Thickness-noise pressure of each sample [Pa].
    pub thickness_pa: Vec<f64>,
    /// Loading-noise pressure of each sample [Pa].
    pub loading_pa: Vec<f64>,
    /// Source Mach number towards the observer of each sample [-].
    pub mach_r: Vec<f64>,
    /// Source–observer distance of each sample at emission → reception [m].
    pub distance_m: Vec<f64>,
}

impl SampleColumns {
    /// The samples transposed into columns, in the given order.
    pub fn new(samples: &[SourceSample]) -> Self {
        let mut columns = SampleColumns { tau: samples.iter().map(|s| s.tau_s).collect(), ..Default::default() };
        for (q, column) in columns.v.iter_mut().enumerate() {
            *column = samples.iter().map(|s| [s.y, s.y1, s.y2, s.y3, s.f, s.f1][q / 3][q % 3]).collect();
        }
        columns
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.tau.len()
    }

    /// Sample `i` as a struct (for index arithmetic off the vectorised path).
    pub fn get(&self, i: usize) -> SourceSample {
        let at = |q: usize| Vector3::new(self.v[3 * q][i], self.v[3 * q + 1][i], self.v[3 * q + 2][i]);
        SourceSample { tau_s: self.tau[i], y: at(0), y1: at(1), y2: at(2), y3: at(3), f: at(4), f1: at(5) }
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.tau.is_empty()
    }

    /// [`compact_f1a`] for every sample at the observer that sits at `observer_at_zero` at t = 0,
    /// written into `out` (resized to the sample count). Bit-identical on every instruction set.
    pub fn receive_all(
        &self,
        k: ElementConstants,
        observer_at_zero: Vector3<f64>,
        observer_velocity: Vector3<f64>,
        c: f64,
        out: &mut ReceivedColumns,
    ) {
        let n = self.len();
        for column in [&mut out.t_s, &mut out.thickness_pa, &mut out.loading_pa, &mut out.mach_r, &mut out.distance_m] {
            column.resize(n, 0.0);
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.receive_all_avx2(k, observer_at_zero, observer_velocity, c, out) };
            return;
        }
        self.receive_all_portable(k, observer_at_zero, observer_velocity, c, out);
    }

    /// The same loop compiled for AVX2: four samples per instruction. No fused multiply-add is
    /// enabled, so results equal the portable path's bit for bit.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn receive_all_avx2(
        &self,
        k: ElementConstants,
        x0: Vector3<f64>,
        v: Vector3<f64>,
        c: f64,
        out: &mut ReceivedColumns,
    ) {
        self.receive_all_portable(k, x0, v, c, out);
    }

    #[inline(always)]
    fn receive_all_portable(
        &self,
        k: ElementConstants,
        x0: Vector3<f64>,
        v: Vector3<f64>,
        c: f64,
        out: &mut ReceivedColumns,
    ) {
        let n = self.len();
        let col = |q: usize| &self.v[q][..n];
        let tau = &self.tau[..n];
        let quantity = |q: usize| [col(3 * q), col(3 * q + 1), col(3 * q + 2)];
        let (y, y1, y2, y3, f, f1) = (quantity(0), quantity(1), quantity(2), quantity(3), quantity(4), quantity(5));
        let t_s = &mut out.t_s[..n];
        let thickness = &mut out.thickness_pa[..n];
        let loading = &mut out.loading_pa[..n];
        let mach = &mut out.mach_r[..n];
        let distance = &mut out.distance_m[..n];
        for j in 0..n {
            let at = |a: [&[f64]; 3]| Vector3::new(a[0][j], a[1][j], a[2][j]);
            let sample =
                SourceSample { tau_s: tau[j], y: at(y), y1: at(y1), y2: at(y2), y3: at(y3), f: at(f), f1: at(f1) };
            let r = compact_f1a(&sample, k, x0 + v * tau[j], v, c);
            t_s[j] = r.t_s;
            thickness[j] = r.thickness_pa;
            loading[j] = r.loading_pa;
            mach[j] = r.mach_r;
            distance[j] = r.distance_m;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed-form delay against bisection of t − τ − |x(t) − y(τ)|/c = 0 (1e-12 s).
    #[test]
    fn reception_delay_matches_a_root_finder() {
        let c = 340.0;
        let cases = [
            (Vector3::new(30.0, -4.0, 2.0), Vector3::new(0.0, 0.0, 0.0)),
            (Vector3::new(30.0, -4.0, 2.0), Vector3::new(68.0, 0.0, 10.0)),
            (Vector3::new(-150.0, 20.0, -150.0), Vector3::new(-100.0, 30.0, 50.0)),
            (Vector3::new(0.0, 0.0, 1e-3), Vector3::new(0.0, 0.0, 300.0)),
        ];
        for (r0, v) in cases {
            let residual = |dt: f64| dt - (r0 + v * dt).norm() / c;
            let (mut lo, mut hi) = (0.0, 10.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if residual(mid) > 0.0 { hi = mid } else { lo = mid }
            }
            let exact = reception_delay(r0, v, c);
            assert!((exact - 0.5 * (lo + hi)).abs() < 1e-12, "{r0:?} {v:?}");
        }
    }
}
