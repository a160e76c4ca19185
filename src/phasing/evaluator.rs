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

    /// Mean-square pressure per observer for phases ΔΨ [rad] (SPEC §1: rotor k advanced by ΔΨ_k
    /// in its own sense), into `scratch.mean_square[..observers]` [Pa²].
    fn evaluate_into(&self, phases_rad: &[f64], weighting: Weighting, scratch: &mut Scratch) {
        let Scratch { mean_square, steps, powers, factors, active, reverse } = scratch;
        active.clear();
        active.extend((0..self.orders.len()).map(|m| (m, self.weight(m, weighting))).filter(|&(_, w)| w != 0.0));
        // |Σ_k P_k z_k|² = |Σ_k P_k z_k z̄_1|²: relative to rotor 1 its factor is 1, a product
        // saved. The powers e^{i·n·ΔΨ} for n = B, 2B, … by repeated multiplication (f64: the
        // recurrence loses n·ε, far below the f32 of the packed harmonics).
        let (blades, reference) = (self.blades as f64, phases_rad[0]);
        steps.clear();
        steps
            .extend(phases_rad.iter().map(|&p| Complex64::from_polar(1.0, (blades * (p - reference)).rem_euclid(TAU))));
        powers.clone_from(steps);
        factors.clear();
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
        mean_square.clear();
        mean_square.resize(self.observers.div_ceil(LANES) * LANES, 0.0);
        let blocks = kernel::Blocks { harmonics: &self.packed, orders: self.orders.len(), rotors: self.rotors };
        kernel::sweep(blocks, factors, active, *reverse, mean_square);
        *reverse = !*reverse;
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
    /// `rotors` per order, rotor 1's being 1. Each block is summed alone, so the result does
    /// not depend on the direction of the sweep.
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
        let outs = ms.as_chunks_mut::<LANES>().0;
        let n = outs.len();
        // plain loops, no closures: a closure would not inherit the caller's target features
        for j in 0..n {
            let b = if reverse { n - 1 - j } else { j };
            let h = &harmonics[b * per_block..(b + 1) * per_block];
            match common {
                Some(w) => block::<M, true>(h, rotors, factors, active, w, &mut outs[b]),
                None => block::<M, false>(h, rotors, factors, active, 1.0, &mut outs[b]),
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
}
