//! Any phase vector's field by phase factors alone: Σ_k P_{k,n}(x)·e^{i·n·ΔΨ_k}. Harmonics are
//! packed in f32 by blocks of 16 observers, order then rotor within a block, so one block's sums
//! stay in registers across every rotor and order and the sweep reads memory in one stream.

use super::PhasingError;
use super::field::RotorField;
use crate::acoustics::signal::{P_REF_PA, a_weighting_db};
use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;

/// Spectral weighting of a level.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// All kept orders: OASPL.
    Flat,
    /// IEC 61672 A-weighting per order: OASPL in dB(A).
    A,
    /// The blade-passing frequency alone (order B): the BPF band level.
    BpfBand,
}

/// What a search minimises over a sector's observers.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    strum::EnumString,
    strum::Display,
    strum::VariantArray,
    strum::VariantNames,
    utoipa::ToSchema,
)]
#[serde(rename_all = "kebab-case")]
#[strum(serialize_all = "kebab-case")]
pub enum SectorMetric {
    /// Mean over the observers of the OASPL [dB] (SPEC §6, the thesis' objective).
    #[default]
    Mean,
    /// Mean over the observers of the A-weighted OASPL [dB(A)].
    MeanA,
    /// Mean over the observers of the BPF band level [dB].
    Bpf,
    /// Soft maximum over the observers of the OASPL, T·ln Σ_i exp(L_i/T) with T = 0.5 dB: above
    /// the largest level by at most T·ln n, and by about 0.35 dB where one observer stands 1 dB
    /// above the rest [dB].
    Max,
}

/// Temperature of the soft maximum [dB].
pub const SOFT_MAX_TEMPERATURE_DB: f64 = 0.5;

impl SectorMetric {
    /// The weighting of the levels the metric summarises.
    pub fn weighting(self) -> Weighting {
        match self {
            SectorMetric::Mean | SectorMetric::Max => Weighting::Flat,
            SectorMetric::MeanA => Weighting::A,
            SectorMetric::Bpf => Weighting::BpfBand,
        }
    }

    /// Whether the metric is a mean of levels, mean_i 10·log10(c_i) + const, whose components a
    /// composite surrogate can model.
    pub fn is_mean(self) -> bool {
        self != SectorMetric::Max
    }

    /// The metric of per-observer mean squares [Pa²].
    pub fn of_mean_squares(self, mean_square: &[f32]) -> f64 {
        match self {
            SectorMetric::Max => {
                let levels: Vec<f64> = mean_square.iter().map(|&v| level_db(v as f64)).collect();
                let top = levels.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let t = SOFT_MAX_TEMPERATURE_DB;
                top + t * levels.iter().map(|l| ((l - top) / t).exp()).sum::<f64>().ln()
            }
            _ => mean_of_levels_db(mean_square),
        }
    }
}

/// Observers per block of the packed harmonics: two AVX2 registers of f32.
const LANES: usize = 16;

/// Phase vectors per sweep of [`PhaseEvaluator::metric_db_batch`]: enough that a block's loads
/// are a small part of its work (benchmark `phasing`: 2, 4, 8 and 16 measured), few enough
/// that their mean squares stay in L1 beside the block.
pub const BATCH: usize = 8;

/// One rotor's harmonic of one order at the observers of a block: real parts, then imaginary
/// parts [Pa].
type Lanes = [[f32; LANES]; 2];

/// Phase superposition over the rotor fields of one grid.
#[derive(Debug, Clone)]
pub struct PhaseEvaluator {
    rotors: usize,
    observers: usize,
    blades: usize,
    orders: Vec<usize>,
    fundamental_hz: f64,
    /// `packed[(b·orders + m)·rotors + k]`: rotor k's order-m harmonic at the observers
    /// b·LANES.. of block b, zero past the last observer [Pa].
    packed: Vec<Lanes>,
    /// Unsynchronised mean square Σ_n 2 Σ_k |P_{k,n}|² per observer [Pa²], flat weighting.
    baseline: Vec<f64>,
    truncation_loss: f64,
}

/// Working space of one evaluation; reuse it to evaluate without allocating.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    /// Per observer, padded to whole blocks [Pa²].
    mean_square: Vec<f32>,
    /// Per rotor: e^{i·B·(ΔΨ_k − ΔΨ_1)} and its running power e^{i·n·(ΔΨ_k − ΔΨ_1)}.
    steps: Vec<Complex64>,
    powers: Vec<Complex64>,
    /// Per weighted order and rotor, the phase factor c + i·d as (c, c + d, d − c).
    factors: Vec<[f32; 3]>,
    /// The orders of non-zero weight: (order index, weight).
    active: Vec<(usize, f32)>,
    /// Sweep the blocks last to first next time: a sweep then starts where the previous one
    /// ended, on harmonics still in cache when they exceed it a little (the hexa's front
    /// sector: 537 kB).
    reverse: bool,
}

/// Harmonics `harmonic(m, k, i)` of `orders` × `rotors` × `observers` in blocks of [`LANES`].
fn pack(
    rotors: usize,
    orders: usize,
    observers: usize,
    harmonic: impl Fn(usize, usize, usize) -> (f32, f32),
) -> Vec<Lanes> {
    let mut packed = vec![[[0.0; LANES]; 2]; observers.div_ceil(LANES) * orders * rotors];
    for i in 0..observers {
        for m in 0..orders {
            for k in 0..rotors {
                let h = &mut packed[((i / LANES) * orders + m) * rotors + k];
                (h[0][i % LANES], h[1][i % LANES]) = harmonic(m, k, i);
            }
        }
    }
    packed
}

impl PhaseEvaluator {
    /// Combines fields computed on the same grid with the same orders.
    pub fn new<F: std::borrow::Borrow<RotorField>>(fields: &[F]) -> Result<Self, PhasingError> {
        let fields: Vec<&RotorField> = fields.iter().map(|f| f.borrow()).collect();
        let first = *fields.first().ok_or_else(|| PhasingError::Mismatch("no rotor fields".into()))?;
        for f in &fields {
            if f.observers != first.observers || f.orders != first.orders || f.grid_name != first.grid_name {
                return Err(PhasingError::Mismatch(format!(
                    "field on {} differs from field on {}",
                    f.grid_name, first.grid_name
                )));
            }
            if (f.fundamental_hz - first.fundamental_hz).abs() > 1e-9 * first.fundamental_hz {
                return Err(PhasingError::Mismatch("rotors turn at different speeds".into()));
            }
        }
        let (rotors, observers, orders) = (fields.len(), first.observers, first.orders.len());
        let baseline = (0..observers)
            .map(|i| (0..orders).flat_map(|m| fields.iter().map(move |f| 2.0 * f.at(i, m).norm_sqr())).sum())
            .collect();
        let packed = pack(rotors, orders, observers, |m, k, i| {
            let p = fields[k].at(i, m);
            (p.re as f32, p.im as f32)
        });
        Ok(PhaseEvaluator {
            rotors,
            observers,
            blades: first.blades,
            orders: first.orders.clone(),
            fundamental_hz: first.fundamental_hz,
            packed,
            baseline,
            truncation_loss: fields.iter().map(|f| f.truncation_loss).fold(0.0, f64::max),
        })
    }

    /// The same evaluator on a subset of its observers (a sector), in the order given.
    pub fn restrict(&self, indices: &[usize]) -> PhaseEvaluator {
        PhaseEvaluator {
            rotors: self.rotors,
            observers: indices.len(),
            blades: self.blades,
            orders: self.orders.clone(),
            fundamental_hz: self.fundamental_hz,
            packed: pack(self.rotors, self.orders.len(), indices.len(), |m, k, i| self.harmonic(m, k, indices[i])),
            baseline: indices.iter().map(|&i| self.baseline[i]).collect(),
            truncation_loss: self.truncation_loss,
        }
    }

    /// Rotor k's order-m harmonic at observer i as packed, (re, im) [Pa].
    fn harmonic(&self, m: usize, k: usize, i: usize) -> (f32, f32) {
        let h = &self.packed[((i / LANES) * self.orders.len() + m) * self.rotors + k];
        (h[0][i % LANES], h[1][i % LANES])
    }

    /// Number of rotors, the length of every phase vector.
    pub fn rotors(&self) -> usize {
        self.rotors
    }

    /// Number of observers (of the sector, after [`PhaseEvaluator::restrict`]).
    pub fn observers(&self) -> usize {
        self.observers
    }

    /// Blades per rotor B; phases are periodic in 2π/B.
    pub fn blades(&self) -> usize {
        self.blades
    }

    /// Shaft orders kept, B, 2B, …, M·B.
    pub fn orders(&self) -> &[usize] {
        &self.orders
    }

    /// Shaft frequency Ω/2π [Hz].
    pub fn fundamental_hz(&self) -> f64 {
        self.fundamental_hz
    }

    /// Largest fraction of any rotor's mean-square pressure at any observer outside the kept orders.
    pub fn truncation_loss(&self) -> f64 {
        self.truncation_loss
    }

    /// Unsynchronised (random relative phases) mean square per observer, Σ_n 2 Σ_k |P_{k,n}|² [Pa²].
    pub fn baseline_mean_square(&self) -> &[f64] {
        &self.baseline
    }

    fn check(&self, phases_rad: &[f64]) -> Result<(), PhasingError> {
        if phases_rad.len() != self.rotors {
            return Err(PhasingError::Phases(format!("{} phases for {} rotors", phases_rad.len(), self.rotors)));
        }
        if phases_rad.iter().any(|p| !p.is_finite()) {
            return Err(PhasingError::Phases("phases must be finite".into()));
        }
        Ok(())
    }

    fn weight(&self, m: usize, weighting: Weighting) -> f32 {
        match weighting {
            Weighting::Flat => 2.0,
            Weighting::A => {
                (2.0 * 10f64.powf(a_weighting_db(self.orders[m] as f64 * self.fundamental_hz) / 10.0)) as f32
            }
            Weighting::BpfBand => {
                if self.orders[m] == self.blades {
                    2.0
                } else {
                    0.0
                }
            }
        }
    }

    /// The weighted orders of `weighting` into `active`: (order index, weight), zero weights
    /// left out.
    fn active_orders(&self, weighting: Weighting, active: &mut Vec<(usize, f32)>) {
        active.clear();
        active.extend((0..self.orders.len()).map(|m| (m, self.weight(m, weighting))).filter(|&(_, w)| w != 0.0));
    }

    /// The phase factors of phases ΔΨ [rad] for the orders `active`, appended to `factors` as
    /// the kernel takes them: per active order and rotor, z = c + i·d as (c, c + d, d − c).
    fn push_factors(
        &self,
        phases_rad: &[f64],
        active: &[(usize, f32)],
        steps: &mut Vec<Complex64>,
        powers: &mut Vec<Complex64>,
        factors: &mut Vec<[f32; 3]>,
    ) {
        // |Σ_k P_k z_k|² = |Σ_k P_k z_k z̄_1|²: relative to rotor 1 its factor is 1, a product
        // saved. The powers e^{i·n·ΔΨ} for n = B, 2B, … by repeated multiplication (f64: the
        // recurrence loses n·ε, far below the f32 of the packed harmonics).
        let (blades, reference) = (self.blades as f64, phases_rad[0]);
        steps.clear();
        steps
            .extend(phases_rad.iter().map(|&p| Complex64::from_polar(1.0, (blades * (p - reference)).rem_euclid(TAU))));
        powers.clone_from(steps);
        let mut weighted = active.iter().map(|&(m, _)| m).peekable();
        for (m, &n) in self.orders.iter().enumerate() {
            debug_assert_eq!(n, (m + 1) * self.blades, "orders are the BPF harmonics");
            if weighted.next_if_eq(&m).is_some() {
                factors.extend(powers.iter().map(|w| [w.re as f32, (w.re + w.im) as f32, (w.im - w.re) as f32]));
            }
            for (w, s) in powers.iter_mut().zip(steps.iter()) {
                *w *= s;
            }
        }
    }

    /// Mean-square pressure per observer for phases ΔΨ [rad] (SPEC §1: rotor k advanced by ΔΨ_k
    /// in its own sense), into `scratch.mean_square[..observers]` [Pa²].
    fn evaluate_into(&self, phases_rad: &[f64], weighting: Weighting, scratch: &mut Scratch) {
        let Scratch { mean_square, steps, powers, factors, active, reverse } = scratch;
        self.active_orders(weighting, active);
        factors.clear();
        self.push_factors(phases_rad, active, steps, powers, factors);
        mean_square.clear();
        mean_square.resize(self.observers.div_ceil(LANES) * LANES, 0.0);
        let blocks = kernel::Blocks { harmonics: &self.packed, orders: self.orders.len(), rotors: self.rotors };
        kernel::sweep(blocks, factors, active, *reverse, mean_square);
        *reverse = !*reverse;
    }

    /// `metric` over the observers at each of several phase vectors [dB], equal bit for bit to
    /// [`PhaseEvaluator::metric_db`] of each. Up to [`BATCH`] vectors share one sweep: a block of
    /// harmonics is read from memory once and from L1 for the others, where one vector's sweep
    /// streams every block from L2 or L3 (the hexa's front sector, 537 kB, exceeds a 512 kB L2),
    /// so the sweep is bound by the multiply-adds instead of the loads (benchmark `phasing`).
    pub fn metric_db_batch<P: AsRef<[f64]>>(
        &self,
        phases_rad: &[P],
        metric: SectorMetric,
        scratch: &mut Scratch,
    ) -> Result<Vec<f64>, PhasingError> {
        for p in phases_rad {
            self.check(p.as_ref())?;
        }
        let Scratch { mean_square, steps, powers, factors, active, .. } = scratch;
        self.active_orders(metric.weighting(), active);
        let padded = self.observers.div_ceil(LANES) * LANES;
        let blocks = kernel::Blocks { harmonics: &self.packed, orders: self.orders.len(), rotors: self.rotors };
        let mut values = Vec::with_capacity(phases_rad.len());
        for group in phases_rad.chunks(BATCH) {
            factors.clear();
            for p in group {
                self.push_factors(p.as_ref(), active, steps, powers, factors);
            }
            mean_square.clear();
            mean_square.resize(group.len() * padded, 0.0);
            kernel::sweep(blocks, factors, active, false, mean_square);
            values.extend(mean_square.chunks_exact(padded).map(|ms| metric.of_mean_squares(&ms[..self.observers])));
        }
        Ok(values)
    }

    /// Mean-square pressure at every observer [Pa²].
    pub fn mean_square(&self, phases_rad: &[f64], weighting: Weighting) -> Result<Vec<f64>, PhasingError> {
        self.check(phases_rad)?;
        let mut scratch = Scratch::default();
        self.evaluate_into(phases_rad, weighting, &mut scratch);
        Ok(scratch.mean_square[..self.observers].iter().map(|&v| v as f64).collect())
    }

    /// Level at every observer, 10·log10(p²/p_ref²) [dB].
    pub fn levels_db(&self, phases_rad: &[f64], weighting: Weighting) -> Result<Vec<f64>, PhasingError> {
        Ok(self.mean_square(phases_rad, weighting)?.into_iter().map(level_db).collect())
    }

    /// The sector objective and the flat mean squares it averages, from one evaluation: ([dB],
    /// [Pa²] per observer).
    pub fn mean_level_db_with_mean_squares(
        &self,
        phases_rad: &[f64],
        scratch: &mut Scratch,
    ) -> Result<(f64, Vec<f64>), PhasingError> {
        self.metric_db_with_mean_squares(phases_rad, SectorMetric::Mean, scratch)
    }

    /// Mean over the observers of the flat OASPL [dB]: the sector objective (SPEC §6).
    pub fn mean_level_db(&self, phases_rad: &[f64], scratch: &mut Scratch) -> Result<f64, PhasingError> {
        self.metric_db(phases_rad, SectorMetric::Mean, scratch)
    }

    /// `metric` over the observers at phases ΔΨ, with the weighted mean squares it summarises
    /// ([dB], [Pa²] per observer).
    pub fn metric_db_with_mean_squares(
        &self,
        phases_rad: &[f64],
        metric: SectorMetric,
        scratch: &mut Scratch,
    ) -> Result<(f64, Vec<f64>), PhasingError> {
        self.check(phases_rad)?;
        self.evaluate_into(phases_rad, metric.weighting(), scratch);
        let mean_square = &scratch.mean_square[..self.observers];
        Ok((metric.of_mean_squares(mean_square), mean_square.iter().map(|&v| (v as f64).max(1e-30)).collect()))
    }

    /// `metric` over the observers at phases ΔΨ [dB].
    pub fn metric_db(
        &self,
        phases_rad: &[f64],
        metric: SectorMetric,
        scratch: &mut Scratch,
    ) -> Result<f64, PhasingError> {
        self.check(phases_rad)?;
        self.evaluate_into(phases_rad, metric.weighting(), scratch);
        Ok(metric.of_mean_squares(&scratch.mean_square[..self.observers]))
    }

    /// `metric` over the observers at phases ΔΨ with its gradient ∂/∂ΔΨ_k for every rotor k
    /// ([dB], [dB/rad]; the gradient sums to zero, a common shift changing nothing).
    ///
    /// With S_i = Σ_n w_n |p_{i,n}|², p_{i,n} = Σ_k u_{i,n,k}, u = P_{k,n} e^{i·n·ΔΨ_k}:
    /// ∂S_i/∂ΔΨ_k = −2 Σ_n w_n·n·Im(p̄_{i,n} u_{i,n,k}), and the metric's derivative is
    /// Σ_i c_i ∂S_i/S_i with c_i = 10/(ln 10·I) for a mean, 10/ln 10 times the soft maximum's
    /// weight of observer i for `Max`. One sweep for the mean squares, one for the gradient:
    /// about four evaluations (benchmark `phasing_per_rotor`), where central differences cost 2N.
    pub fn metric_db_with_gradient(
        &self,
        phases_rad: &[f64],
        metric: SectorMetric,
        scratch: &mut Scratch,
    ) -> Result<(f64, Vec<f64>), PhasingError> {
        self.check(phases_rad)?;
        let weighting = metric.weighting();
        self.evaluate_into(phases_rad, weighting, scratch);
        let mean_square = &scratch.mean_square[..self.observers];
        let value = metric.of_mean_squares(mean_square);
        let db = 10.0 / std::f64::consts::LN_10;
        // c_i / S_i per observer, zero in the padding past the last observer
        let mut q = vec![0.0f32; self.observers.div_ceil(LANES) * LANES];
        let floor = |v: f32| (v as f64).max(1e-30);
        match metric {
            SectorMetric::Max => {
                let levels: Vec<f64> = mean_square.iter().map(|&v| level_db(v as f64)).collect();
                let top = levels.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let t = SOFT_MAX_TEMPERATURE_DB;
                let weights: Vec<f64> = levels.iter().map(|l| ((l - top) / t).exp()).collect();
                let total: f64 = weights.iter().sum();
                for (i, (&w, &s)) in weights.iter().zip(mean_square).enumerate() {
                    q[i] = (db * w / total / floor(s)) as f32;
                }
            }
            _ => {
                let c = db / self.observers as f64;
                for (qi, &s) in q.iter_mut().zip(mean_square) {
                    *qi = (c / floor(s)) as f32;
                }
            }
        }
        let (blades, reference) = (self.blades as f64, phases_rad[0]);
        let orders = self.orders.len();
        // e^{i·n·(ΔΨ_k − ΔΨ_1)} per order and rotor by repeated multiplication, as in an evaluation
        let steps: Vec<Complex64> = phases_rad
            .iter()
            .map(|&p| Complex64::from_polar(1.0, (blades * (p - reference)).rem_euclid(TAU)))
            .collect();
        let mut powers = steps.clone();
        let mut factors = Vec::with_capacity(orders * self.rotors);
        let mut scale = Vec::with_capacity(orders);
        for (m, &n) in self.orders.iter().enumerate() {
            debug_assert_eq!(n, (m + 1) * self.blades, "orders are the BPF harmonics");
            scale.push((self.weight(m, weighting) as f64 * n as f64) as f32);
            factors.extend(powers.iter().map(|w| (w.re as f32, w.im as f32)));
            for (w, s) in powers.iter_mut().zip(&steps) {
                *w *= s;
            }
        }
        // per rotor and lane Σ w_n·n·(c_i/S_i)·Im(p̄u), summed over blocks and orders; lanes add up last
        let mut sums = vec![[0.0f32; LANES]; self.rotors];
        let blocks = kernel::Blocks { harmonics: &self.packed, orders, rotors: self.rotors };
        kernel::gradient(blocks, &factors, &scale, &q, &mut sums);
        let gradient = sums.iter().map(|s| -2.0 * s.iter().map(|&v| v as f64).sum::<f64>()).collect();
        Ok((value, gradient))
    }

    /// `metric` over the observers at phases ΔΨ with the weighted mean squares it summarises and
    /// the summed harmonics Σ_k P_{k,n} e^{i·n·(ΔΨ_k − ΔΨ_1)} of every observer and kept order
    /// (`[observer · orders + m]`, relative to rotor 1's phase) ([dB], [Pa²], [Pa]).
    pub fn metric_db_with_harmonics(
        &self,
        phases_rad: &[f64],
        metric: SectorMetric,
        scratch: &mut Scratch,
    ) -> Result<(f64, Vec<f64>, Vec<Complex64>), PhasingError> {
        let (value, mean_squares) = self.metric_db_with_mean_squares(phases_rad, metric, scratch)?;
        let orders = self.orders.len();
        let factors: Vec<Complex64> = (0..orders)
            .flat_map(|m| {
                let n = self.orders[m] as f64;
                phases_rad.iter().map(move |&p| Complex64::from_polar(1.0, (n * (p - phases_rad[0])).rem_euclid(TAU)))
            })
            .collect();
        let mut harmonics = vec![Complex64::new(0.0, 0.0); self.observers * orders];
        for (i, slot) in harmonics.chunks_exact_mut(orders).enumerate() {
            for (m, h) in slot.iter_mut().enumerate() {
                for k in 0..self.rotors {
                    let (re, im) = self.harmonic(m, k, i);
                    *h += Complex64::new(re as f64, im as f64) * factors[m * self.rotors + k];
                }
            }
        }
        Ok((value, mean_squares, harmonics))
    }

    /// An evaluator of the same rotors, observers, orders and weighting with other harmonics:
    /// `harmonic(m, k, i)` is rotor k's order-m harmonic at observer i relative to rotor 1's
    /// phase [Pa] (a fitted model of this evaluator's, say).
    pub fn with_harmonics(&self, harmonic: impl Fn(usize, usize, usize) -> Complex64) -> PhaseEvaluator {
        let (rotors, orders, observers) = (self.rotors, self.orders.len(), self.observers);
        let baseline = (0..observers)
            .map(|i| {
                (0..orders)
                    .flat_map(|m| (0..rotors).map(move |k| (m, k)))
                    .map(|(m, k)| 2.0 * harmonic(m, k, i).norm_sqr())
                    .sum()
            })
            .collect();
        PhaseEvaluator {
            packed: pack(rotors, orders, observers, |m, k, i| {
                let h = harmonic(m, k, i);
                (h.re as f32, h.im as f32)
            }),
            baseline,
            orders: self.orders.clone(),
            ..*self
        }
    }

    /// `metric` of the unsynchronised rotors: per observer the incoherent sum of every rotor's
    /// weighted mean square [dB].
    pub fn baseline_metric_db(&self, metric: SectorMetric) -> f64 {
        let obs = self.observers;
        let mut sum = vec![0.0f64; obs];
        for m in 0..self.orders.len() {
            let w = self.weight(m, metric.weighting()) as f64;
            if w == 0.0 {
                continue;
            }
            for k in 0..self.rotors {
                for (i, s) in sum.iter_mut().enumerate() {
                    let (re, im) = self.harmonic(m, k, i);
                    *s += w * ((re as f64).powi(2) + (im as f64).powi(2));
                }
            }
        }
        let as_f32: Vec<f32> = sum.iter().map(|&v| v as f32).collect();
        metric.of_mean_squares(&as_f32)
    }

    /// Largest flat mean square any phase vector can give each observer, Σ_n 2(Σ_k |P_{k,n}|)²
    /// (every rotor's harmonic in phase with the others') [Pa²]: an observer below a limit here
    /// is below it whatever the phases.
    pub fn coherent_bound_mean_square(&self) -> Vec<f64> {
        let obs = self.observers;
        let mut bound = vec![0.0f64; obs];
        let mut sum = vec![0.0f64; obs];
        for m in 0..self.orders.len() {
            sum.iter_mut().for_each(|v| *v = 0.0);
            for k in 0..self.rotors {
                for (i, s) in sum.iter_mut().enumerate() {
                    let (re, im) = self.harmonic(m, k, i);
                    *s += (re as f64).hypot(im as f64);
                }
            }
            for (b, s) in bound.iter_mut().zip(&sum) {
                *b += 2.0 * s * s;
            }
        }
        bound
    }

    /// Mean over the observers of the unsynchronised OASPL [dB].
    pub fn baseline_mean_level_db(&self) -> f64 {
        self.baseline.iter().map(|&v| level_db(v)).sum::<f64>() / self.observers as f64
    }

    /// Harmonics Σ_k P_{k,n} e^{inΔΨ_k} at one observer, per kept order [Pa].
    pub fn spectrum(&self, observer: usize, phases_rad: &[f64]) -> Result<Vec<Complex64>, PhasingError> {
        self.check(phases_rad)?;
        Ok((0..self.orders.len())
            .map(|m| (0..self.rotors).map(|k| self.rotor_harmonic(observer, m, k, phases_rad[k])).sum())
            .collect())
    }

    /// Rotor k's harmonic of order index m at `observer`, with its phase applied.
    pub fn rotor_harmonic(&self, observer: usize, m: usize, k: usize, phase_rad: f64) -> Complex64 {
        let (re, im) = self.harmonic(m, k, observer);
        Complex64::new(re as f64, im as f64) * Complex64::from_polar(1.0, self.orders[m] as f64 * phase_rad)
    }

    /// Pressure of each rotor and of their sum at `observer` over one revolution from t = 0,
    /// `samples` points, from the kept harmonics: `(time_s, per_rotor[k][i], total[i])`.
    pub fn time_series(&self, observer: usize, phases_rad: &[f64], samples: usize) -> Result<TimeSeries, PhasingError> {
        self.check(phases_rad)?;
        let period = 1.0 / self.fundamental_hz;
        let time_s: Vec<f64> = (0..samples).map(|i| i as f64 * period / samples as f64).collect();
        let per_rotor: Vec<Vec<f64>> = (0..self.rotors)
            .map(|k| {
                time_s
                    .iter()
                    .map(|&t| {
                        (0..self.orders.len())
                            .map(|m| {
                                let p = self.rotor_harmonic(observer, m, k, phases_rad[k]);
                                2.0 * (p * Complex64::from_polar(1.0, TAU * self.orders[m] as f64 * t / period)).re
                            })
                            .sum()
                    })
                    .collect()
            })
            .collect();
        let total = (0..samples).map(|i| per_rotor.iter().map(|r| r[i]).sum()).collect();
        Ok(TimeSeries { time_s, per_rotor_pa: per_rotor, total_pa: total })
    }
}

/// Pressure histories reconstructed from harmonics.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    /// Sample times over one revolution from t = 0 [s].
    pub time_s: Vec<f64>,
    /// Pressure of each rotor with its phase, `[rotor][sample]` [Pa].
    pub per_rotor_pa: Vec<Vec<f64>>,
    /// Pressure of all rotors together [Pa].
    pub total_pa: Vec<f64>,
}

/// 10·log10(p²/p_ref²) [dB], floored at a mean square of 1e-30 Pa² so a perfect null stays finite.
pub fn level_db(mean_square_pa2: f64) -> f64 {
    10.0 * (mean_square_pa2.max(1e-30) / (P_REF_PA * P_REF_PA)).log10()
}

/// The mean square of a level, p_ref²·10^(L/10) [Pa²]; the inverse of [`level_db`].
pub fn mean_square_of_level(level_db: f64) -> f64 {
    P_REF_PA * P_REF_PA * 10f64.powf(level_db / 10.0)
}

/// Mean of 10·log10(x_i/p_ref²) without a logarithm per value, x_i floored at 1e-30: each
/// value's binary exponent is summed exactly and its mantissa in [1, 2) multiplied into one of
/// eight products (eight so the loop vectorises), renormalised before 2^1024.
fn mean_of_levels_db(mean_square: &[f32]) -> f64 {
    const WAYS: usize = 8;
    let mut mantissa = [1.0f64; WAYS];
    let mut exponent = [0i64; WAYS];
    let factor = |mantissa: &mut f64, exponent: &mut i64, v: f32| {
        let bits = v.max(1e-30).to_bits();
        *exponent += (bits >> 23) as i64 - 127;
        *mantissa *= f32::from_bits((bits & 0x007f_ffff) | (127 << 23)) as f64;
    };
    // at most 512 factors in [1, 2) per product between renormalisations
    for run in mean_square.chunks(512 * WAYS) {
        let (chunks, tail) = run.as_chunks::<WAYS>();
        for chunk in chunks {
            for ((m, e), &v) in mantissa.iter_mut().zip(exponent.iter_mut()).zip(chunk) {
                factor(m, e, v);
            }
        }
        for ((m, e), &v) in mantissa.iter_mut().zip(exponent.iter_mut()).zip(tail) {
            factor(m, e, v);
        }
        for (m, e) in mantissa.iter_mut().zip(exponent.iter_mut()) {
            let bits = m.to_bits();
            *e += ((bits >> 52) & 0x7ff) as i64 - 1023;
            *m = f64::from_bits((bits & !(0x7ff << 52)) | (1023 << 52));
        }
    }
    let log2_product: f64 = mantissa.iter().zip(&exponent).map(|(m, &e)| m.log2() + e as f64).sum();
    let n = mean_square.len() as f64;
    10.0 * std::f64::consts::LOG10_2 * log2_product / n - 10.0 * (P_REF_PA * P_REF_PA).log10()
}

mod kernel {
    use super::{LANES, Lanes};

    /// How `a·b + c` is formed: fused where the CPU has FMA (one rounding), plain elsewhere. The
    /// choice is made once per CPU, so results repeat exactly on a machine; across machines
    /// they may differ in the last f32 bit.
    trait MulAdd {
        fn mul_add(a: f32, b: f32, c: f32) -> f32;
    }

    struct Fused;
    struct Plain;

    impl MulAdd for Fused {
        #[inline(always)]
        fn mul_add(a: f32, b: f32, c: f32) -> f32 {
            a.mul_add(b, c)
        }
    }

    impl MulAdd for Plain {
        #[inline(always)]
        fn mul_add(a: f32, b: f32, c: f32) -> f32 {
            a * b + c
        }
    }

    /// The packed harmonics of an evaluator, [`LANES`] observers at a time.
    #[derive(Clone, Copy)]
    pub struct Blocks<'a> {
        pub harmonics: &'a [Lanes],
        pub orders: usize,
        pub rotors: usize,
    }

    /// Σ_m w_m |Σ_k P_{k,m} z_{k,m}|² per observer into `ms` (whole blocks), for the weighted
    /// orders `active` (index, w_m) and their factors z = c + i·d as (c, c + d, d − c),
    /// `rotors` per order, rotor 1's being 1; for one phase vector or several, `factors` holding
    /// each vector's in turn and `ms` its mean squares in turn, every block read once for all.
    /// Each block is summed alone, so the result depends neither on the direction of the sweep
    /// nor on the other vectors.
    pub fn sweep(blocks: Blocks, factors: &[[f32; 3]], active: &[(usize, f32)], reverse: bool, ms: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            unsafe { sweep_avx2_fma(blocks, factors, active, reverse, ms) };
            return;
        }
        sweep_generic::<Plain>(blocks, factors, active, reverse, ms);
    }

    /// Eight observers per instruction with fused multiply-adds.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn sweep_avx2_fma(blocks: Blocks, factors: &[[f32; 3]], active: &[(usize, f32)], reverse: bool, ms: &mut [f32]) {
        sweep_generic::<Fused>(blocks, factors, active, reverse, ms);
    }

    #[inline(always)]
    fn sweep_generic<M: MulAdd>(
        blocks: Blocks,
        factors: &[[f32; 3]],
        active: &[(usize, f32)],
        reverse: bool,
        ms: &mut [f32],
    ) {
        let Blocks { harmonics, orders, rotors } = blocks;
        // one weight for all (flat, BPF band): applied once per observer instead of per order
        let common = active.first().map(|&(_, w)| w).filter(|&w| active.iter().all(|&(_, v)| v == w));
        let per_block = orders * rotors;
        let n = harmonics.len() / per_block;
        let per_vector = active.len() * rotors;
        let vectors = factors.len() / per_vector.max(1);
        let outs = ms.as_chunks_mut::<LANES>().0;
        // plain loops, no closures: a closure would not inherit the caller's target features
        for j in 0..n {
            let b = if reverse { n - 1 - j } else { j };
            let h = &harmonics[b * per_block..(b + 1) * per_block];
            for v in 0..vectors {
                let z = &factors[v * per_vector..(v + 1) * per_vector];
                let out = &mut outs[v * n + b];
                match common {
                    Some(w) => block::<M, true>(h, rotors, z, active, w, out),
                    None => block::<M, false>(h, rotors, z, active, 1.0, out),
                }
            }
        }
    }

    /// Per rotor and lane, Σ over blocks and orders of scale_m·q_i·Im(p̄_{i,m}·u_{i,m,k}) with
    /// u = P·z (factors z = (c, d) per order and rotor) and p = Σ_k u, into `sums`.
    pub fn gradient(blocks: Blocks, factors: &[(f32, f32)], scale: &[f32], q: &[f32], sums: &mut [[f32; LANES]]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            unsafe { gradient_avx2_fma(blocks, factors, scale, q, sums) };
            return;
        }
        gradient_generic::<Plain>(blocks, factors, scale, q, sums);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn gradient_avx2_fma(blocks: Blocks, factors: &[(f32, f32)], scale: &[f32], q: &[f32], sums: &mut [[f32; LANES]]) {
        gradient_generic::<Fused>(blocks, factors, scale, q, sums);
    }

    #[inline(always)]
    fn gradient_generic<M: MulAdd>(
        blocks: Blocks,
        factors: &[(f32, f32)],
        scale: &[f32],
        q: &[f32],
        sums: &mut [[f32; LANES]],
    ) {
        let Blocks { harmonics, orders, rotors } = blocks;
        let mut u = vec![[[0.0f32; LANES]; 2]; rotors];
        let per_block = orders * rotors;
        let n = harmonics.len() / per_block;
        for b in 0..n {
            let qb = &q[b * LANES..(b + 1) * LANES];
            for m in 0..orders {
                if scale[m] == 0.0 {
                    continue;
                }
                let h = &harmonics[b * per_block + m * rotors..b * per_block + (m + 1) * rotors];
                let z = &factors[m * rotors..(m + 1) * rotors];
                let (mut pr, mut pi) = ([0.0f32; LANES], [0.0f32; LANES]);
                for k in 0..rotors {
                    let (c, d) = z[k];
                    let [a, bb] = &h[k];
                    let uk = &mut u[k];
                    for l in 0..LANES {
                        let re = M::mul_add(a[l], c, -bb[l] * d);
                        let im = M::mul_add(a[l], d, bb[l] * c);
                        uk[0][l] = re;
                        uk[1][l] = im;
                        pr[l] += re;
                        pi[l] += im;
                    }
                }
                let mut w = [0.0f32; LANES];
                for l in 0..LANES {
                    w[l] = qb[l] * scale[m];
                }
                for k in 0..rotors {
                    let uk = &u[k];
                    let sum = &mut sums[k];
                    for l in 0..LANES {
                        let cross = M::mul_add(pr[l], uk[1][l], -pi[l] * uk[0][l]);
                        sum[l] = M::mul_add(w[l], cross, sum[l]);
                    }
                }
            }
        }
    }

    /// One block: per order the three-multiplication complex product, Σ_k (P_k z_k) =
    /// (R + S) + i·(I + S) with S = Σ c(a + b), R = Σ −b(c + d), I = Σ a(d − c) for P = a + i·b,
    /// one multiplication in four saved; the partial sums stay in registers.
    #[inline(always)]
    fn block<M: MulAdd, const COMMON: bool>(
        harmonics: &[Lanes],
        rotors: usize,
        factors: &[[f32; 3]],
        active: &[(usize, f32)],
        common: f32,
        out: &mut [f32; LANES],
    ) {
        let (mut xx, mut yy) = ([0.0f32; LANES], [0.0f32; LANES]);
        for (&(m, w), z) in active.iter().zip(factors.chunks_exact(rotors)) {
            let h = &harmonics[m * rotors..(m + 1) * rotors];
            let [mut r, mut i] = h[0];
            let mut s = [0.0f32; LANES];
            for ([a, b], &[c, c_plus_d, d_minus_c]) in h[1..].iter().zip(&z[1..]) {
                for l in 0..LANES {
                    s[l] = M::mul_add(c, a[l] + b[l], s[l]);
                    r[l] = M::mul_add(-b[l], c_plus_d, r[l]);
                    i[l] = M::mul_add(a[l], d_minus_c, i[l]);
                }
            }
            for l in 0..LANES {
                let (x, y) = (r[l] + s[l], i[l] + s[l]);
                let (wx, wy) = if COMMON { (x, y) } else { (w * x, w * y) };
                xx[l] = M::mul_add(wx, x, xx[l]);
                yy[l] = M::mul_add(wy, y, yy[l]);
            }
        }
        for l in 0..LANES {
            out[l] = common * (xx[l] + yy[l]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_of_levels_without_logarithms() {
        let values: Vec<f32> = (0..1000).map(|i| 1e-6 * (1.0 + i as f32).powf(1.7)).collect();
        let direct = values.iter().map(|&v| level_db(v as f64)).sum::<f64>() / values.len() as f64;
        assert!((mean_of_levels_db(&values) - direct).abs() < 1e-9);
    }

    /// `rotors` two-bladed rotors with 20 BPF orders of random phase falling as 1/m, at `observers`.
    fn synthetic(rotors: usize, observers: usize, uniform: &mut impl FnMut() -> f64) -> PhaseEvaluator {
        let orders: Vec<usize> = (1..=20).map(|m| 2 * m).collect();
        let fields: Vec<RotorField> = (0..rotors)
            .map(|_| RotorField {
                grid_name: "synthetic".into(),
                blades: 2,
                fundamental_hz: 40.0,
                harmonics: (0..observers * orders.len())
                    .map(|j| Complex64::from_polar((0.5 + 0.5 * uniform()) / (1 + j % 20) as f64, TAU * uniform()))
                    .collect(),
                orders: orders.clone(),
                observers,
                truncation_loss: 0.0,
            })
            .collect();
        PhaseEvaluator::new(&fields).unwrap()
    }

    fn xorshift(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Mean squares of 1 to 8 rotors (both parities of the kernel's two sums, a rotor alone)
    /// at 37 observers against Σ_n w_n |Σ_k P_k e^{i·n·ΔΨ_k}|² in f64 from the spectra, for the
    /// flat and A weightings (relative 1e-5: f32 sums of 20 orders).
    #[test]
    fn mean_squares_equal_the_spectra() {
        let mut uniform = xorshift(0x0dd_ba11_cafe_f00d);
        for rotors in 1..=8 {
            let e = synthetic(rotors, 37, &mut uniform);
            let phases: Vec<f64> = (0..rotors).map(|_| 6.0 * uniform() - 3.0).collect();
            for weighting in [Weighting::Flat, Weighting::A] {
                let fast = e.mean_square(&phases, weighting).unwrap();
                for (i, v) in fast.iter().enumerate() {
                    let direct: f64 = e
                        .spectrum(i, &phases)
                        .unwrap()
                        .iter()
                        .enumerate()
                        .map(|(m, p)| e.weight(m, weighting) as f64 * p.norm_sqr())
                        .sum();
                    assert!((v - direct).abs() < 1e-5 * direct, "{rotors} rotors, observer {i}: {v} against {direct}");
                }
            }
        }
    }

    /// A batch of 19 phase vectors (two full sweeps of [`BATCH`] and a partial one) at 37
    /// observers: every metric equal bit for bit to the vectors evaluated one at a time.
    #[test]
    fn batch_equals_single_evaluations() {
        let mut uniform = xorshift(0x9e37_79b9_7f4a_7c15);
        let e = synthetic(7, 37, &mut uniform);
        let batch: Vec<Vec<f64>> = (0..19).map(|_| (0..7).map(|_| 6.0 * uniform() - 3.0).collect()).collect();
        let mut scratch = Scratch::default();
        for metric in [SectorMetric::Mean, SectorMetric::MeanA, SectorMetric::Bpf, SectorMetric::Max] {
            let values = e.metric_db_batch(&batch, metric, &mut scratch).unwrap();
            assert_eq!(values.len(), batch.len());
            for (p, v) in batch.iter().zip(&values) {
                assert_eq!(v.to_bits(), e.metric_db(p, metric, &mut scratch).unwrap().to_bits(), "{metric}");
            }
        }
        assert!(e.metric_db_batch(&[vec![0.0; 6]], SectorMetric::Mean, &mut scratch).is_err());
    }

    /// Seven rotors (two blades, 20 BPF orders falling as 1/m) at 37 observers, three blocks with
    /// padding: the analytic gradient of every metric against central differences of the value
    /// (h = 1e-3 rad, the f32 harmonics' rounding: 2e-3 dB/rad or 0.5 %), summing to zero.
    #[test]
    fn gradient_matches_central_differences() {
        let (rotors, observers) = (7, 37);
        let mut uniform = xorshift(0x2545_f491_4f6c_dd1d);
        let e = synthetic(rotors, observers, &mut uniform);
        let phases: Vec<f64> = (0..rotors).map(|_| 3.0 * uniform()).collect();
        let mut scratch = Scratch::default();
        for metric in [SectorMetric::Mean, SectorMetric::MeanA, SectorMetric::Bpf, SectorMetric::Max] {
            let (value, gradient) = e.metric_db_with_gradient(&phases, metric, &mut scratch).unwrap();
            assert!((value - e.metric_db(&phases, metric, &mut scratch).unwrap()).abs() < 1e-12);
            assert!(gradient.iter().sum::<f64>().abs() < 1e-3, "{metric}: {gradient:?}");
            let h = 1e-3;
            for k in 0..rotors {
                let mut at = |d: f64| {
                    let mut p = phases.clone();
                    p[k] += d;
                    e.metric_db(&p, metric, &mut scratch).unwrap()
                };
                let fd = (at(h) - at(-h)) / (2.0 * h);
                let tolerance = 2e-3 + 5e-3 * fd.abs();
                assert!((gradient[k] - fd).abs() < tolerance, "{metric} rotor {k}: {} against {fd}", gradient[k]);
            }
        }
    }
}
