//! Any phase vector's field by phase factors alone: Σ_k P_{k,n}(x)·e^{i·n·ΔΨ_k}. Harmonics are
//! packed order-major, rotor, then observer in f32 so the sum vectorises across observers.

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

/// Phase superposition over the rotor fields of one grid.
#[derive(Debug, Clone)]
pub struct PhaseEvaluator {
    rotors: usize,
    observers: usize,
    blades: usize,
    orders: Vec<usize>,
    fundamental_hz: f64,
    /// `re[(m·rotors + k)·observers + i]`, likewise `im` [Pa].
    re: Vec<f32>,
    im: Vec<f32>,
    /// Unsynchronised mean square Σ_n 2 Σ_k |P_{k,n}|² per observer [Pa²], flat weighting.
    baseline: Vec<f64>,
    truncation_loss: f64,
}

/// Working space of one evaluation; reuse it to evaluate without allocating.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    mean_square: Vec<f32>,
    /// Per rotor: e^{i·B·ΔΨ}, its running power e^{i·n·ΔΨ}, and that power in f32.
    steps: Vec<Complex64>,
    powers: Vec<Complex64>,
    phasors: Vec<(f32, f32)>,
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
        let mut re = vec![0.0f32; orders * rotors * observers];
        let mut im = vec![0.0f32; orders * rotors * observers];
        let mut baseline = vec![0.0f64; observers];
        for m in 0..orders {
            for (k, f) in fields.iter().enumerate() {
                for i in 0..observers {
                    let p = f.at(i, m);
                    re[(m * rotors + k) * observers + i] = p.re as f32;
                    im[(m * rotors + k) * observers + i] = p.im as f32;
                    baseline[i] += 2.0 * p.norm_sqr();
                }
            }
        }
        Ok(PhaseEvaluator {
            rotors,
            observers,
            blades: first.blades,
            orders: first.orders.clone(),
            fundamental_hz: first.fundamental_hz,
            re,
            im,
            baseline,
            truncation_loss: fields.iter().map(|f| f.truncation_loss).fold(0.0, f64::max),
        })
    }

    /// The same evaluator on a subset of its observers (a sector), in the order given.
    pub fn restrict(&self, indices: &[usize]) -> PhaseEvaluator {
        let n = indices.len();
        let blocks = self.orders.len() * self.rotors;
        let pick = |v: &[f32]| {
            (0..blocks)
                .flat_map(|b| indices.iter().map(move |&i| (b, i)))
                .map(|(b, i)| v[b * self.observers + i])
                .collect()
        };
        PhaseEvaluator {
            rotors: self.rotors,
            observers: n,
            blades: self.blades,
            orders: self.orders.clone(),
            fundamental_hz: self.fundamental_hz,
            re: pick(&self.re),
            im: pick(&self.im),
            baseline: indices.iter().map(|&i| self.baseline[i]).collect(),
            truncation_loss: self.truncation_loss,
        }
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
    /// in its own sense), into `scratch.mean_square` [Pa²].
    fn evaluate_into(&self, phases_rad: &[f64], weighting: Weighting, scratch: &mut Scratch) {
        let obs = self.observers;
        let Scratch { mean_square, steps, powers, phasors } = scratch;
        mean_square.clear();
        mean_square.resize(obs, 0.0);
        // e^{i·n·ΔΨ} for the kept orders n = B, 2B, … by repeated multiplication (f64: the
        // recurrence loses n·ε, far below the f32 of the packed harmonics).
        steps.clear();
        steps.extend(phases_rad.iter().map(|&p| Complex64::from_polar(1.0, (self.blades as f64 * p).rem_euclid(TAU))));
        powers.clone_from(steps);
        phasors.resize(self.rotors, (0.0, 0.0));
        for (m, &n) in self.orders.iter().enumerate() {
            debug_assert_eq!(n, (m + 1) * self.blades, "orders are the BPF harmonics");
            let weight = self.weight(m, weighting);
            if weight != 0.0 {
                for (z, w) in phasors.iter_mut().zip(powers.iter()) {
                    *z = (w.re as f32, w.im as f32);
                }
                let base = m * self.rotors * obs;
                let block = base..base + self.rotors * obs;
                kernel::order_sum(&self.re[block.clone()], &self.im[block], phasors, weight, mean_square);
            }
            for (w, s) in powers.iter_mut().zip(steps.iter()) {
                *w *= s;
            }
        }
    }

    /// Mean-square pressure at every observer [Pa²].
    pub fn mean_square(&self, phases_rad: &[f64], weighting: Weighting) -> Result<Vec<f64>, PhasingError> {
        self.check(phases_rad)?;
        let mut scratch = Scratch::default();
        self.evaluate_into(phases_rad, weighting, &mut scratch);
        Ok(scratch.mean_square.iter().map(|&v| v as f64).collect())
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
        let value = metric.of_mean_squares(&scratch.mean_square);
        Ok((value, scratch.mean_square.iter().map(|&v| (v as f64).max(1e-30)).collect()))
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
        Ok(metric.of_mean_squares(&scratch.mean_square))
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
                let base = (m * self.rotors + k) * obs;
                for (i, s) in sum.iter_mut().enumerate() {
                    let (re, im) = (self.re[base + i] as f64, self.im[base + i] as f64);
                    *s += w * (re * re + im * im);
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
                let base = (m * self.rotors + k) * obs;
                for (i, s) in sum.iter_mut().enumerate() {
                    *s += (self.re[base + i] as f64).hypot(self.im[base + i] as f64);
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
        let at = (m * self.rotors + k) * self.observers + observer;
        Complex64::new(self.re[at] as f64, self.im[at] as f64)
            * Complex64::from_polar(1.0, self.orders[m] as f64 * phase_rad)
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

/// Mean of 10·log10(x_i/p_ref²) without a logarithm per value: the product of the values is
/// carried as mantissa × 2^exponent, renormalised every few factors.
fn mean_of_levels_db(mean_square: &[f32]) -> f64 {
    let mut mantissa = 1.0f64;
    let mut exponent: i64 = 0;
    for chunk in mean_square.chunks(16) {
        for &v in chunk {
            mantissa *= (v as f64).max(1e-30);
        }
        let bits = mantissa.to_bits();
        exponent += ((bits >> 52) & 0x7ff) as i64 - 1023;
        mantissa = f64::from_bits((bits & !(0x7ff << 52)) | (1023 << 52));
    }
    let n = mean_square.len() as f64;
    let log10_sum = mantissa.log10() + exponent as f64 * std::f64::consts::LOG10_2;
    10.0 * log10_sum / n - 10.0 * (P_REF_PA * P_REF_PA).log10()
}

mod kernel {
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

    /// Adds `weight·|Σ_k P_k z_k|²` for one order to `ms`, with P_k the rotors'
    /// packed harmonics (rotor-major, then observer) and z_k their phase factors.
    pub fn order_sum(re: &[f32], im: &[f32], phasors: &[(f32, f32)], weight: f32, ms: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            unsafe { order_sum_avx2_fma(re, im, phasors, weight, ms) };
            return;
        }
        order_sum_generic::<Plain>(re, im, phasors, weight, ms);
    }

    /// Eight observers per instruction with fused multiply-adds.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn order_sum_avx2_fma(re: &[f32], im: &[f32], phasors: &[(f32, f32)], weight: f32, ms: &mut [f32]) {
        order_sum_generic::<Fused>(re, im, phasors, weight, ms);
    }

    /// Observers per register block: the partial sums stay in registers across the rotors.
    const BLOCK: usize = 16;

    #[inline(always)]
    fn order_sum_generic<M: MulAdd>(re: &[f32], im: &[f32], phasors: &[(f32, f32)], weight: f32, ms: &mut [f32]) {
        let n = ms.len();
        let full = n / BLOCK * BLOCK;
        for start in (0..full).step_by(BLOCK) {
            let (mut sr, mut si) = ([0.0f32; BLOCK], [0.0f32; BLOCK]);
            for (k, &(zr, zi)) in phasors.iter().enumerate() {
                let pr = &re[k * n + start..k * n + start + BLOCK];
                let pi = &im[k * n + start..k * n + start + BLOCK];
                for l in 0..BLOCK {
                    sr[l] = M::mul_add(pr[l], zr, M::mul_add(-pi[l], zi, sr[l]));
                    si[l] = M::mul_add(pr[l], zi, M::mul_add(pi[l], zr, si[l]));
                }
            }
            for l in 0..BLOCK {
                ms[start + l] = M::mul_add(weight, M::mul_add(sr[l], sr[l], si[l] * si[l]), ms[start + l]);
            }
        }
        for i in full..n {
            let (mut sr, mut si) = (0.0f32, 0.0f32);
            for (k, &(zr, zi)) in phasors.iter().enumerate() {
                let (pr, pi) = (re[k * n + i], im[k * n + i]);
                sr = M::mul_add(pr, zr, M::mul_add(-pi, zi, sr));
                si = M::mul_add(pr, zi, M::mul_add(pi, zr, si));
            }
            ms[i] = M::mul_add(weight, M::mul_add(sr, sr, si * si), ms[i]);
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
