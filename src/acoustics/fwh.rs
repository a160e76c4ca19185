//! The FW-H solver: source-time-dominant evaluation of compact F1A for every element sample,
//! reception times in closed form, resampling onto a uniform observer-time grid, parallel over
//! observers.

use super::AcousticsError;
use super::f1a::{ReceivedColumns, compact_f1a, reception_delay};
use super::signal::{self, Harmonics};
use super::source::{CompactRotor, ElementTable};
use crate::interp::lagrange4;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Still air the sound travels through.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Medium {
    /// Ambient density ρ₀ [kg/m³].
    pub density_kg_m3: f64,
    /// Speed of sound c [m/s].
    pub speed_of_sound_m_s: f64,
}

/// A point observer translating at constant velocity in the medium frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observer {
    /// Position at t = 0 [m].
    pub position_m: Vector3<f64>,
    /// Constant velocity [m/s]; zero for an observer fixed in the medium.
    pub velocity_m_s: Vector3<f64>,
}

/// A uniform observer-time grid `t_i = start + i·duration/samples`, i = 0..samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverTime {
    /// First grid time [s].
    pub start_s: f64,
    /// Window length; the last sample lies one step before its end [s].
    pub duration_s: f64,
    /// Number of grid times [-].
    pub samples: usize,
}

impl ObserverTime {
    /// Grid spacing duration/samples [s].
    pub fn step_s(&self) -> f64 {
        self.duration_s / self.samples as f64
    }

    /// The grid times t_i [s], in increasing order.
    pub fn times(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.samples).map(move |i| self.start_s + i as f64 * self.step_s())
    }
}

/// Everything the solver needs: medium, rotors, observers, resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct FwhProblem {
    /// Air the sound travels through.
    pub medium: Medium,
    /// The radiating rotors, indexed from 0 in errors.
    pub rotors: Vec<CompactRotor>,
    /// Points where pressure is computed, one [`ObserverSignal`] each, in this order.
    pub observers: Vec<Observer>,
    /// Uniform source-time samples per revolution (default 256 in the JSON contract).
    pub source_samples_per_revolution: usize,
    /// Common observer-time grid; `None`: one revolution of the first rotor from the moment every
    /// element's signal has arrived, sampled like the source.
    pub observer_time: Option<ObserverTime>,
}

/// Thickness, loading and total harmonics of a periodic signal.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalHarmonics {
    /// Harmonics of the thickness-noise pressure.
    pub thickness: Harmonics,
    /// Harmonics of the loading-noise pressure.
    pub loading: Harmonics,
    /// Harmonics of their sum.
    pub total: Harmonics,
}

/// Acoustic pressure at one observer.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverSignal {
    /// Observer times of the grid [s].
    pub time_s: Vec<f64>,
    /// Thickness-noise pressure at each time [Pa].
    pub thickness_pa: Vec<f64>,
    /// Loading-noise pressure at each time [Pa].
    pub loading_pa: Vec<f64>,
    /// Acoustic pressure, thickness + loading, at each time [Pa].
    pub total_pa: Vec<f64>,
    /// Shaft-order harmonics over exactly one revolution, when the signal is periodic (observer
    /// moving with every hub, all rotors at one speed).
    pub harmonics: Option<SignalHarmonics>,
}

impl ObserverSignal {
    /// Mean-square of the fluctuating pressure [Pa²]: from the harmonics when periodic, else from
    /// the time series with its mean removed.
    pub fn mean_square_pa2(&self) -> f64 {
        match &self.harmonics {
            Some(h) => h.total.mean_square_pa2(),
            None => signal::fluctuation_mean_square_pa2(&self.total_pa),
        }
    }

    /// Root-mean-square pressure [Pa].
    pub fn p_rms_pa(&self) -> f64 {
        self.mean_square_pa2().sqrt()
    }

    /// Overall sound pressure level 10·log10(p_rms²/p_ref²), p_ref = 20 µPa [dB].
    pub fn oaspl_db(&self) -> f64 {
        signal::level_db(self.mean_square_pa2())
    }

    /// A-weighted OASPL [dB(A)]: per shaft order when periodic; otherwise the window is treated as
    /// one period of its own and weighted per FFT bin.
    pub fn oaspl_a_db(&self) -> f64 {
        let weighted = match &self.harmonics {
            Some(h) => h.total.a_weighted_mean_square_pa2(),
            None => {
                let n = self.total_pa.len();
                let duration = if n > 1 { (self.time_s[1] - self.time_s[0]) * n as f64 } else { 1.0 };
                Harmonics::from_one_period(&self.total_pa, self.time_s[0], duration).a_weighted_mean_square_pa2()
            }
        };
        signal::level_db(weighted)
    }
}

/// Minimum source–observer distance below which an observer counts as sitting on a source [m].
const ON_SOURCE_DISTANCE_M: f64 = 1e-6;

impl FwhProblem {
    fn validate(&self) -> Result<(), AcousticsError> {
        let Medium { density_kg_m3: rho, speed_of_sound_m_s: c } = self.medium;
        if !(rho.is_finite() && rho > 0.0 && c.is_finite() && c > 0.0) {
            return Err(AcousticsError::InvalidProblem("density and speed of sound must be positive".into()));
        }
        if self.rotors.is_empty() || self.observers.is_empty() {
            return Err(AcousticsError::InvalidProblem("at least one rotor and one observer are needed".into()));
        }
        if self.source_samples_per_revolution < 8 {
            return Err(AcousticsError::InvalidProblem("at least 8 source samples per revolution are needed".into()));
        }
        for (i, o) in self.observers.iter().enumerate() {
            if !o.position_m.iter().chain(o.velocity_m_s.iter()).all(|x| x.is_finite()) {
                return Err(AcousticsError::InvalidProblem(format!(
                    "observer {i}: position and velocity must be finite"
                )));
            }
            if o.velocity_m_s.norm() >= c {
                return Err(AcousticsError::InvalidProblem(format!(
                    "observer {i} moves at or above the speed of sound"
                )));
            }
        }
        if let Some(w) = self.observer_time
            && !(w.start_s.is_finite() && w.duration_s.is_finite() && w.duration_s > 0.0 && w.samples >= 2)
        {
            return Err(AcousticsError::InvalidProblem(
                "observer time needs a finite start, a positive duration and at least 2 samples".into(),
            ));
        }
        Ok(())
    }

    /// Common revolution period when every rotor turns at the same speed [s].
    fn common_period_s(&self) -> Option<f64> {
        let t0 = self.rotors[0].motion.period_s();
        self.rotors.iter().all(|r| (r.motion.period_s() - t0).abs() <= 1e-12 * t0).then_some(t0)
    }

    fn is_periodic_at(&self, observer: &Observer) -> bool {
        let tolerance = 1e-12 * self.medium.speed_of_sound_m_s;
        self.common_period_s().is_some()
            && self.rotors.iter().all(|r| (r.motion.velocity_m_s - observer.velocity_m_s).norm() <= tolerance)
    }
}

/// Pressure histories at every observer (parallel over observers).
pub fn solve(problem: &FwhProblem) -> Result<Vec<ObserverSignal>, AcousticsError> {
    problem.validate()?;
    let Medium { density_kg_m3: rho, speed_of_sound_m_s: c } = problem.medium;
    let n = problem.source_samples_per_revolution;
    let tables = problem
        .rotors
        .iter()
        .enumerate()
        .map(|(k, rotor)| rotor.element_tables(k, n, rho, c))
        .collect::<Result<Vec<_>, _>>()?
        .concat();
    problem
        .observers
        .par_iter()
        .enumerate()
        .map(|(index, observer)| observe(problem, &tables, index, observer))
        .collect()
}

/// Received thickness and loading pressure of one element at one reception time.
#[derive(Debug, Clone, Copy, Default)]
struct Node {
    t_s: f64,
    thickness_pa: f64,
    loading_pa: f64,
}

/// One element's received signal as nodes increasing in time, resampled by a four-point cubic.
///
/// Periodic: `nodes[k]` is source sample k − 1 for k = 0..N + 3, the ends wrapped by one period, so
/// a time reduced into the first period finds its stencil without index arithmetic. Otherwise the
/// nodes cover the requested window with two nodes to spare at either end.
struct ReceivedSeries<'a> {
    nodes: &'a [Node],
    period_s: Option<f64>,
}

impl ReceivedSeries<'_> {
    /// Adds the cubic interpolant of the series at each grid time to `thickness` and `loading`.
    fn accumulate(&self, grid: &ObserverTime, scratch: &mut Stencils, thickness: &mut [f64], loading: &mut [f64]) {
        let nodes = self.nodes;
        let dt = grid.step_s();
        // Periodic: times are reduced into [t₀, t₀ + T) with t₀ the arrival of source sample 0.
        let first = nodes[1].t_s;
        let period = self.period_s.unwrap_or(0.0);
        let mut shift = match self.period_s {
            Some(period) => ((grid.start_s - first) / period).floor() * period,
            None => 0.0,
        };
        let bracket = |t: f64| nodes.partition_point(|n| n.t_s <= t).clamp(2, nodes.len() - 2) - 1;
        let mut j = bracket(grid.start_s - shift);
        scratch.first.clear();
        scratch.local_t.clear();
        for i in 0..grid.samples {
            let mut t = grid.start_s + i as f64 * dt - shift;
            if self.period_s.is_some() && t >= first + period {
                shift += period;
                t -= period;
                j = bracket(t);
            }
            while nodes[j + 1].t_s <= t {
                j += 1;
            }
            scratch.first.push(j - 1);
            scratch.local_t.push(t);
        }
        interpolate(nodes, scratch, thickness, loading);
    }
}

/// Per grid time, the first of its four stencil nodes and the time reduced into the nodes' range.
#[derive(Debug, Default)]
struct Stencils {
    first: Vec<usize>,
    local_t: Vec<f64>,
}

/// Four-point Lagrange interpolation at every stencil, added to the outputs.
fn interpolate(nodes: &[Node], stencils: &Stencils, thickness: &mut [f64], loading: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { interpolate_avx2(nodes, stencils, thickness, loading) };
        return;
    }
    interpolate_portable(nodes, stencils, thickness, loading);
}

/// The same loop compiled for AVX2 (gathers, four lanes); no FMA, so bit-identical results.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn interpolate_avx2(nodes: &[Node], stencils: &Stencils, thickness: &mut [f64], loading: &mut [f64]) {
    interpolate_portable(nodes, stencils, thickness, loading);
}

#[inline(always)]
fn interpolate_portable(nodes: &[Node], stencils: &Stencils, thickness: &mut [f64], loading: &mut [f64]) {
    let m = stencils.first.len();
    let (first, local_t) = (&stencils.first[..m], &stencils.local_t[..m]);
    let (thickness, loading) = (&mut thickness[..m], &mut loading[..m]);
    for i in 0..m {
        let [a, b, c, d] = [nodes[first[i]], nodes[first[i] + 1], nodes[first[i] + 2], nodes[first[i] + 3]];
        let w = lagrange4([a.t_s, b.t_s, c.t_s, d.t_s], local_t[i]);
        thickness[i] += w[0] * a.thickness_pa + w[1] * b.thickness_pa + w[2] * c.thickness_pa + w[3] * d.thickness_pa;
        loading[i] += w[0] * a.loading_pa + w[1] * b.loading_pa + w[2] * c.loading_pa + w[3] * d.loading_pa;
    }
}

fn observe(
    problem: &FwhProblem,
    tables: &[ElementTable],
    index: usize,
    observer: &Observer,
) -> Result<ObserverSignal, AcousticsError> {
    let c = problem.medium.speed_of_sound_m_s;
    let n = problem.source_samples_per_revolution;
    let period = problem.rotors[0].motion.period_s();
    let periodic = problem.is_periodic_at(observer);
    let position_at = |tau: f64| observer.position_m + observer.velocity_m_s * tau;
    let arrival = |table: &ElementTable, j: i64| {
        let s = table.sample(j);
        s.tau_s + reception_delay(position_at(s.tau_s) - s.y, observer.velocity_m_s, c)
    };

    let window = problem.observer_time.unwrap_or_else(|| ObserverTime {
        start_s: tables.iter().map(|t| arrival(t, 0)).fold(f64::NEG_INFINITY, f64::max),
        duration_s: period,
        samples: n,
    });
    let one_revolution = periodic && (window.duration_s - period).abs() <= 1e-9 * period;
    let spectrum_grid = (periodic && !one_revolution).then_some(ObserverTime {
        start_s: window.start_s,
        duration_s: period,
        samples: n,
    });

    let mut thickness = vec![0.0; window.samples];
    let mut loading = vec![0.0; window.samples];
    let spectrum_len = spectrum_grid.map_or(0, |g| g.samples);
    let mut spectrum_thickness = vec![0.0; spectrum_len];
    let mut spectrum_loading = vec![0.0; spectrum_len];
    let t_last = window.start_s + (window.samples - 1) as f64 * window.step_s();

    if periodic {
        on_a_blade_path(problem, index, observer)?;
    }
    let mut nodes: Vec<Node> = Vec::with_capacity(n + 3);
    let mut received = ReceivedColumns::default();
    let mut stencils = Stencils::default();
    for table in tables {
        let violation = |distance_m: f64, mach_r: f64| {
            if distance_m.is_nan() || distance_m <= ON_SOURCE_DISTANCE_M {
                Some(AcousticsError::ObserverOnSource {
                    observer: index,
                    rotor: table.rotor,
                    blade: table.blade,
                    section: table.section,
                })
            } else if mach_r.is_nan() || mach_r.abs() >= 1.0 {
                Some(AcousticsError::SupersonicSource {
                    observer: index,
                    rotor: table.rotor,
                    blade: table.blade,
                    section: table.section,
                    mach_r,
                })
            } else {
                None
            }
        };
        nodes.clear();
        if periodic {
            let r = &mut received;
            table.columns.receive_all(table.constants, observer.position_m, observer.velocity_m_s, c, r);
            if let Some(e) = r.distance_m.iter().zip(&r.mach_r).find_map(|(&d, &m)| violation(d, m)) {
                return Err(e);
            }
            let node = |j: usize, shift: f64| Node {
                t_s: r.t_s[j] + shift,
                thickness_pa: r.thickness_pa[j],
                loading_pa: r.loading_pa[j],
            };
            nodes.push(node(n - 1, -period));
            nodes.extend((0..n).map(|j| node(j, 0.0)));
            nodes.extend([node(0, period), node(1, period)]);
        } else {
            let (lo, hi) = covering_range(|j| arrival(table, j), window.start_s, t_last, n, period);
            for j in lo - 1..=hi + 2 {
                let s = table.sample(j);
                let r = compact_f1a(&s, table.constants, position_at(s.tau_s), observer.velocity_m_s, c);
                if let Some(e) = violation(r.distance_m, r.mach_r) {
                    return Err(e);
                }
                nodes.push(Node { t_s: r.t_s, thickness_pa: r.thickness_pa, loading_pa: r.loading_pa });
            }
        }
        let series = ReceivedSeries { nodes: &nodes, period_s: periodic.then_some(period) };
        series.accumulate(&window, &mut stencils, &mut thickness, &mut loading);
        if let Some(grid) = spectrum_grid {
            series.accumulate(&grid, &mut stencils, &mut spectrum_thickness, &mut spectrum_loading);
        }
    }

    let total: Vec<f64> = thickness.iter().zip(&loading).map(|(a, b)| a + b).collect();
    let harmonics = periodic.then(|| {
        let (grid, th, lo) = match spectrum_grid {
            Some(grid) => (grid, spectrum_thickness.as_slice(), spectrum_loading.as_slice()),
            None => (window, thickness.as_slice(), loading.as_slice()),
        };
        let tot: Vec<f64> = th.iter().zip(lo).map(|(a, b)| a + b).collect();
        SignalHarmonics {
            thickness: Harmonics::from_one_period(th, grid.start_s, period),
            loading: Harmonics::from_one_period(lo, grid.start_s, period),
            total: Harmonics::from_one_period(&tot, grid.start_s, period),
        }
    });
    Ok(ObserverSignal {
        time_s: window.times().collect(),
        thickness_pa: thickness,
        loading_pa: loading,
        total_pa: total,
        harmonics,
    })
}

/// With the observer moving with the hubs, every element sweeps a fixed circle around it: the
/// observer must not lie on one (the sampled distance check alone can step over the circle).
fn on_a_blade_path(problem: &FwhProblem, index: usize, observer: &Observer) -> Result<(), AcousticsError> {
    for (k, rotor) in problem.rotors.iter().enumerate() {
        let m = &rotor.motion;
        let offset = observer.position_m - m.hub_m;
        let axial = offset.dot(&m.axis);
        let in_plane = (offset - m.axis * axial).norm();
        for (section, &radius) in rotor.sections.radius_m.iter().enumerate() {
            if (in_plane - radius).hypot(axial) <= ON_SOURCE_DISTANCE_M {
                return Err(AcousticsError::ObserverOnSource { observer: index, rotor: k, blade: 0, section });
            }
        }
    }
    Ok(())
}

/// Source indices `(lo, hi)` with `t(lo) ≤ t_first` and `t(hi) ≥ t_last` for a reception time
/// `t(j)` that increases with j (subsonic source), starting from the guess of a delay at j = 0.
fn covering_range(t: impl Fn(i64) -> f64, t_first: f64, t_last: f64, n: usize, period: f64) -> (i64, i64) {
    let dtau = period / n as f64;
    let delay0 = t(0);
    let mut lo = ((t_first - delay0) / dtau).floor() as i64;
    while t(lo) > t_first {
        lo -= (t(lo) - t_first).div_euclid(dtau).max(1.0) as i64;
    }
    let mut hi = ((t_last - delay0) / dtau).ceil() as i64;
    while t(hi) < t_last {
        hi += (t_last - t(hi)).div_euclid(dtau).max(1.0) as i64;
    }
    (lo, hi.max(lo + 1))
}
