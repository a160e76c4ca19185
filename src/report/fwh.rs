//! The JSON output of `rotorphase fwh` (field names are a contract).

use crate::acoustics::{ObserverSignal, signal};
use serde::Serialize;

/// The document `rotorphase fwh` prints.
#[derive(Debug, Clone, Serialize)]
pub struct FwhReport {
    /// One entry per observer, in input order.
    pub observers: Vec<ObserverReport>,
}

/// One observer's pressure signal and levels.
#[derive(Debug, Clone, Serialize)]
pub struct ObserverReport {
    /// Position at t = 0, as given [m].
    pub position_m: [f64; 3],
    /// Whether the observer translates with the hub, as given.
    pub moves_with_rotor: bool,
    /// Whether the signal is periodic over one revolution (then `harmonics` is filled).
    pub periodic: bool,
    /// Observer times [s].
    pub time_s: Vec<f64>,
    /// Thickness-noise pressure at each time [Pa].
    pub thickness_pa: Vec<f64>,
    /// Loading-noise pressure at each time [Pa].
    pub loading_pa: Vec<f64>,
    /// Acoustic pressure, thickness + loading, at each time [Pa].
    pub total_pa: Vec<f64>,
    /// Root-mean-square of the fluctuating pressure [Pa].
    pub p_rms_pa: f64,
    /// OASPL re 20 µPa [dB].
    pub oaspl_db: f64,
    /// A-weighted OASPL (IEC 61672) [dB(A)].
    pub oaspl_a_db: f64,
    /// Shaft orders over one revolution; empty when the signal is not periodic.
    pub harmonics: Vec<HarmonicReport>,
}

/// One shaft order of the total pressure.
#[derive(Debug, Clone, Serialize)]
pub struct HarmonicReport {
    /// Shaft order n, from 1 [-].
    pub order: usize,
    /// Its frequency n·Ω/2π [Hz].
    pub frequency_hz: f64,
    /// Peak amplitude of the order [Pa].
    pub amplitude_pa: f64,
    /// `20·log10(amplitude/√2 / 20 µPa)`; null for an amplitude of exactly zero.
    pub spl_db: Option<f64>,
}

impl ObserverReport {
    /// The report of signal `s` received at the observer given at `position_m` [m].
    pub fn new(position_m: [f64; 3], moves_with_rotor: bool, s: &ObserverSignal) -> Self {
        let harmonics = s
            .harmonics
            .as_ref()
            .map(|h| {
                (1..=h.total.coefficients.len())
                    .map(|n| {
                        let amplitude_pa = h.total.amplitude_pa(n);
                        HarmonicReport {
                            order: n,
                            frequency_hz: n as f64 * h.total.fundamental_hz,
                            amplitude_pa,
                            spl_db: (amplitude_pa > 0.0).then(|| signal::tone_spl_db(amplitude_pa)),
                        }
                    })
                    .collect()
            })
            .unwrap_or_default();
        ObserverReport {
            position_m,
            moves_with_rotor,
            periodic: s.harmonics.is_some(),
            time_s: s.time_s.clone(),
            thickness_pa: s.thickness_pa.clone(),
            loading_pa: s.loading_pa.clone(),
            total_pa: s.total_pa.clone(),
            p_rms_pa: s.p_rms_pa(),
            oaspl_db: s.oaspl_db(),
            oaspl_a_db: s.oaspl_a_db(),
            harmonics,
        }
    }
}
