//! Spectra and levels of acoustic pressure signals: shaft-order harmonics of periodic signals by
//! FFT over exactly one revolution, p_rms, OASPL and A-weighted OASPL.

use rustfft::{FftPlanner, num_complex::Complex64};

/// Reference pressure for sound pressure levels in air [Pa].
pub const P_REF_PA: f64 = 2e-5;

/// Complex harmonics of a periodic signal, `p(t) = Σ_n P_n·e^{i·n·Ω·t}`, for n = 1..=N.
#[derive(Debug, Clone, PartialEq)]
pub struct Harmonics {
    /// Frequency of order 1 (the shaft frequency) [Hz].
    pub fundamental_hz: f64,
    /// `coefficients[n − 1]` = P_n [Pa]; the peak amplitude of order n is 2·|P_n|.
    pub coefficients: Vec<Complex64>,
}

impl Harmonics {
    /// Harmonics of `samples` taken at `t₀ + i·T/M`, i = 0..M, over one period T. Orders up to
    /// below the Nyquist limit, `⌈M/2⌉ − 1`.
    pub fn from_one_period(samples: &[f64], t0_s: f64, period_s: f64) -> Harmonics {
        let m = samples.len();
        let mut buffer: Vec<Complex64> = samples.iter().map(|&p| Complex64::new(p, 0.0)).collect();
        FftPlanner::new().plan_fft_forward(m).process(&mut buffer);
        let omega = std::f64::consts::TAU / period_s;
        let highest = m.div_ceil(2).saturating_sub(1);
        let coefficients = (1..=highest)
            .map(|n| buffer[n] * Complex64::from_polar(1.0 / m as f64, -(n as f64) * omega * t0_s))
            .collect();
        Harmonics { fundamental_hz: 1.0 / period_s, coefficients }
    }

    /// Peak amplitude of order `n` (1-based) [Pa].
    pub fn amplitude_pa(&self, n: usize) -> f64 {
        2.0 * self.coefficients[n - 1].norm()
    }

    /// Mean-square pressure of the AC part, Σ 2|P_n|² [Pa²].
    pub fn mean_square_pa2(&self) -> f64 {
        self.coefficients.iter().map(|c| 2.0 * c.norm_sqr()).sum()
    }

    /// A-weighted mean-square pressure, each order weighted at its own frequency [Pa²].
    pub fn a_weighted_mean_square_pa2(&self) -> f64 {
        self.coefficients
            .iter()
            .enumerate()
            .map(|(i, c)| 2.0 * c.norm_sqr() * a_weight_power((i + 1) as f64 * self.fundamental_hz))
            .sum()
    }
}

/// A-weighting gain in dB at `frequency_hz` (IEC 61672-1 analytic form).
pub fn a_weighting_db(frequency_hz: f64) -> f64 {
    let f2 = frequency_hz * frequency_hz;
    let (f1, f2c, f3, f4) = (20.598997_f64, 107.65265_f64, 737.86223_f64, 12194.217_f64);
    let ra = f4 * f4 * f2 * f2 / ((f2 + f1 * f1) * ((f2 + f2c * f2c) * (f2 + f3 * f3)).sqrt() * (f2 + f4 * f4));
    20.0 * ra.log10() + 2.0
}

fn a_weight_power(frequency_hz: f64) -> f64 {
    10f64.powf(a_weighting_db(frequency_hz) / 10.0)
}

/// Level of a mean-square pressure, `10·log10(p²/p_ref²)` [dB].
pub fn level_db(mean_square_pa2: f64) -> f64 {
    10.0 * (mean_square_pa2 / (P_REF_PA * P_REF_PA)).log10()
}

/// SPL of a tone of peak amplitude `amplitude_pa`, `20·log10(A/√2/p_ref)` [dB].
pub fn tone_spl_db(amplitude_pa: f64) -> f64 {
    level_db(0.5 * amplitude_pa * amplitude_pa)
}

/// Mean-square of the fluctuation of uniformly sampled `samples` (mean removed) [Pa²].
pub fn fluctuation_mean_square_pa2(samples: &[f64]) -> f64 {
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    samples.iter().map(|p| (p - mean) * (p - mean)).sum::<f64>() / n
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// IEC 61672-1 table 3, to the 0.1 dB given there, at the exact base-10 mid-band frequencies
    /// 1000·10^(k/10) Hz of the nominal 31.5, 63, 100, 1000, 4000 and 10000 Hz bands.
    #[test]
    fn a_weighting_matches_iec_table() {
        for (k, a) in [(-15, -39.4), (-12, -26.2), (-10, -19.1), (0, 0.0), (6, 1.0), (10, -2.5)] {
            let f = 1000.0 * 10f64.powf(k as f64 / 10.0);
            assert!((a_weighting_db(f) - a).abs() < 0.05, "{f} Hz: {}", a_weighting_db(f));
        }
        assert!(a_weighting_db(1000.0).abs() < 3e-3);
    }

    #[test]
    fn harmonics_recover_amplitude_and_phase_from_any_start() {
        let period = 0.05;
        let omega = TAU / period;
        let t0 = 0.0137;
        let m = 64;
        let p = |t: f64| 3.0 * (2.0 * omega * t + 0.7).cos() + 0.5 * (5.0 * omega * t - 1.1).sin();
        let samples: Vec<f64> = (0..m).map(|i| p(t0 + i as f64 * period / m as f64)).collect();
        let h = Harmonics::from_one_period(&samples, t0, period);
        assert_eq!(h.coefficients.len(), 31);
        assert!((h.amplitude_pa(2) - 3.0).abs() < 1e-12);
        assert!((h.coefficients[1].arg() - 0.7).abs() < 1e-12);
        assert!((h.amplitude_pa(5) - 0.5).abs() < 1e-12);
        assert!((h.mean_square_pa2() - (4.5 + 0.125)).abs() < 1e-12);
        assert!((h.mean_square_pa2() - fluctuation_mean_square_pa2(&samples)).abs() < 1e-12);
        assert!((h.fundamental_hz - 20.0).abs() < 1e-12);
    }

    #[test]
    fn levels() {
        assert!((level_db(P_REF_PA * P_REF_PA) - 0.0).abs() < 1e-12);
        assert!((tone_spl_db(2f64.sqrt()) - 93.9794).abs() < 1e-4);
    }
}
