//! Validation against the NASA dual-rotor phase-synchronisation experiment (thesis ch. 4, table
//! 4.4 and 4.5): radiated BPF sound power of six rig configurations with the fast isolated-rotor
//! model, one geometry calibration for all, or with the full simulation of each rig
//! ([`nasa_full`]).

use crate::acoustics::signal::Harmonics;
use crate::acoustics::{HemisphereResolution, ObserverGrid};
use crate::aero::vortex::VortexOptions;
use crate::aero::{AeroError, Bemt};
use crate::case::shipped;
use crate::case::vehicle::{Case, CaseError, CaseKind};
use crate::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, PhasingError, Weighting, metrics};
use crate::simulate::{self, SimulateError};
use crate::trim::TrimError;
use rustfft::num_complex::Complex64;
use serde::Serialize;
use std::cell::RefCell;

/// Why the validation could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    /// A shipped rig case does not parse.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// Trimming or solving a rig's rotors failed (with the fast model, in [`nasa`]).
    #[error(transparent)]
    Trim(#[from] TrimError),
    /// A caller's rotor model failed (for [`nasa_with`]).
    #[error(transparent)]
    Aero(#[from] AeroError),
    /// The fields or their evaluation failed (field options, FW-H).
    #[error(transparent)]
    Phasing(#[from] PhasingError),
    /// A rig's full simulation failed (for [`nasa_full`]).
    #[error(transparent)]
    Simulate(#[from] SimulateError),
}

/// What the full simulation of one rig case adds to its [`NasaCase`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FullRun {
    /// The rig's total thrust with the fast model, beside the full simulation's
    /// [`NasaCase::thrust_n`] [N].
    pub fast_thrust_n: f64,
    /// Peak amplitude of the 2/rev harmonic (the BPF of these two-bladed rotors) of the rig's total
    /// thrust over the last revolution [N].
    pub thrust_2rev_n: f64,
    /// Revolutions simulated since the impulsive start [-].
    pub revolutions: usize,
    /// Whether the run stopped on periodic thrust (else on its revolution budget).
    pub periodic: bool,
    /// Per rotor, the revolution-to-revolution coherence γ² = |⟨H⟩|²/⟨|H|²⟩ of its 2/rev thrust
    /// harmonic H over the revolutions whose loads were averaged: 1 when every revolution repeats
    /// it, near 1/K for K revolutions of unrelated phase [-].
    pub coherence: Vec<f64>,
    /// Tip-vortex nodes (and particles converted from tip vortices) of the rotors within 3 cm of the
    /// rig's mid-plane (y = 0) and above the rotor plane at the end: the fountain's returning
    /// vortices [-].
    pub returned_tip_nodes: usize,
    /// Height of the highest of them above the rotor plane (0 when none) [m].
    pub highest_returned_m: f64,
}

/// Complex peak amplitude of order `h` of one period of `samples` (uniform in time).
fn harmonic(samples: &[f64], h: usize) -> Complex64 {
    2.0 * Harmonics::from_one_period(samples, 0.0, 1.0).coefficients[h - 1]
}

/// γ² = |⟨H⟩|²/⟨|H|²⟩ of harmonic `h` over the whole periods of `samples` (`per_period` each); 1
/// when the harmonic vanishes in every period (nothing to decorrelate).
pub fn coherence(samples: &[f64], per_period: usize, h: usize) -> f64 {
    let periods: Vec<_> = samples.chunks_exact(per_period).map(|p| harmonic(p, h)).collect();
    let k = periods.len() as f64;
    let power = periods.iter().map(|c| c.norm_sqr()).sum::<f64>() / k;
    if power == 0.0 {
        return 1.0;
    }
    (periods.iter().sum::<Complex64>() / k).norm_sqr() / power
}

/// The six cases with every rig simulated in full (`vortex`, the rig moved by `rig_shift_m` along x
/// while the acoustic placement stays: a physically identical run whose rounding differs), in table
/// order with what each run adds.
pub fn nasa_full(
    options: FieldOptions,
    vortex: VortexOptions,
    rig_shift_m: f64,
    cache: &FieldCache,
    progress: &dyn Fn(usize, usize),
) -> Result<Vec<(NasaCase, FullRun)>, ValidateError> {
    let runs = RefCell::new(Vec::new());
    let full = |case: &Case| -> Result<Configuration, ValidateError> {
        let (fast, trim) = Configuration::from_case(case, &Bemt { options: case.model })?;
        let mut moved = case.clone();
        let CaseKind::Rig { hubs, phases_rad } = &mut moved.kind else { unreachable!("NASA cases are rigs") };
        hubs.iter_mut().for_each(|h| h.position_m.x += rig_shift_m);
        let base_z = hubs.iter().map(|h| h.position_m.z).fold(f64::NEG_INFINITY, f64::max);
        let phases_rad = phases_rad.clone();
        let mut sim = simulate::simulation(&moved, &trim, &phases_rad, vortex)?;
        let outcome = sim.run(&|_, _| {}).map_err(SimulateError::from)?;
        let n = vortex.steps_per_revolution();
        let history = &outcome.thrust_history_n;
        let last: Vec<f64> = history[history.len() - n..].iter().map(|r| r.iter().sum()).collect();
        let averaged = &history[history.len().saturating_sub(n * vortex.load_revolutions)..];
        let coherence =
            (0..sim.rotors()).map(|k| coherence(&averaged.iter().map(|r| r[k]).collect::<Vec<_>>(), n, 2)).collect();
        let returned: Vec<f64> = sim
            .tip_vortices()
            .into_iter()
            .flatten()
            .chain(sim.tip_particles().iter().map(|p| p.position_m))
            .filter(|p| p.y.abs() < 0.03 && p.z > base_z)
            .map(|p| p.z - base_z)
            .collect();
        runs.borrow_mut().push(FullRun {
            fast_thrust_n: fast.loads.iter().map(|l| l.hub.thrust_n).sum(),
            thrust_2rev_n: harmonic(&last, 2).norm(),
            revolutions: outcome.termination.parts().1,
            periodic: outcome.converged(),
            coherence,
            returned_tip_nodes: returned.len(),
            highest_returned_m: returned.iter().fold(0.0f64, |m, z| m.max(*z)),
        });
        Ok(simulate::full_configuration(&fast, &outcome)?)
    };
    let cases = nasa_with(options, cache, &full, progress)?;
    Ok(cases.into_iter().zip(runs.into_inner()).collect())
}

/// One rig case of thesis table 4.5 with our numbers beside the experiment's and the thesis'.
#[derive(Debug, Clone, Serialize)]
pub struct NasaCase {
    /// Case letter of thesis table 4.5, `a` to `f`.
    pub id: &'static str,
    /// Name of the shipped rig case.
    pub case: &'static str,
    /// Single rotor, counter- or co-rotating, as the table names it.
    pub configuration: &'static str,
    /// ΔΨ of rotor 2 [deg]; null for the single rotor.
    pub phase_deg: Option<f64>,
    /// Total thrust of the rig [N].
    pub thrust_n: f64,
    /// Measured total thrust, thesis table 4.4 [N].
    pub experiment_thrust_n: f64,
    /// The thesis' computed total thrust, table 4.4 [N].
    pub thesis_thrust_n: f64,
    /// 10·log10(P/(2·P_single)) of the BPF tone through the full lower hemisphere at 1.9 m [dB].
    pub delta_pwl_db: f64,
    /// The same through the experiment's band, elevations 0 to −45° [dB].
    pub band_delta_pwl_db: f64,
    /// Measured ΔPWL, thesis table 4.5 [dB].
    pub experiment_delta_pwl_db: f64,
    /// The thesis' computed ΔPWL (UPM + APSIM), table 4.5 [dB].
    pub thesis_delta_pwl_db: f64,
    /// BPF SPL on the microphone arcs at elevation 0° and −45°: (azimuth [deg], SPL [dB]).
    pub polar_0_deg: Vec<(f64, f64)>,
    /// BPF SPL on the −45° arc: (azimuth [deg], SPL [dB]).
    pub polar_minus_45_deg: Vec<(f64, f64)>,
}

/// (id, case, configuration, experiment ΔPWL, thesis ΔPWL, experiment thrust, thesis thrust):
/// thesis tables 4.4 and 4.5.
const TABLE: [(&str, &str, &str, f64, f64, f64, f64); 6] = [
    ("a", "nasa_single", "single ccw rotor", -3.0, -3.0, 4.9, 5.3),
    ("b", "nasa_counter_0", "counter-rotating", 0.4, 0.2, 9.3, 10.6),
    ("c", "nasa_counter_90", "counter-rotating", -0.3, 0.1, 9.8, 10.5),
    ("d", "nasa_co_0", "co-rotating", 2.5, 2.5, 10.0, 10.6),
    ("e", "nasa_co_45", "co-rotating", -0.2, 0.0, 10.0, 10.5),
    ("f", "nasa_co_90", "co-rotating", -5.8, -5.6, 10.0, 10.5),
];

/// Rig microphone radius and the sound-power hemisphere (thesis §4.1) [m].
const RADIUS_M: f64 = 1.9;

/// The six cases with the fast model's loads, in table order; `progress(done, total)` after each.
pub fn nasa(
    options: FieldOptions,
    cache: &FieldCache,
    progress: &dyn Fn(usize, usize),
) -> Result<Vec<NasaCase>, ValidateError> {
    let fast = |case: &Case| Ok(Configuration::from_case(case, &Bemt { options: case.model })?.0);
    nasa_with(options, cache, &fast, progress)
}

/// [`nasa`] with every rotor simulated alone in its own free wake (`vortex` options) and
/// superposed: the thesis' procedure (isolated UPM rotors), without the rotors' interaction.
pub fn nasa_isolated_vortex(
    options: FieldOptions,
    vortex: VortexOptions,
    cache: &FieldCache,
    progress: &dyn Fn(usize, usize),
) -> Result<Vec<NasaCase>, ValidateError> {
    let isolated = |case: &Case| -> Result<Configuration, ValidateError> {
        let (fast, trim) = Configuration::from_case(case, &Bemt { options: case.model })?;
        Ok(simulate::isolated_configuration(case, &fast, &trim, vortex)?)
    };
    nasa_with(options, cache, &isolated, progress)
}

/// The six cases with the rotors' loads of `configure` (the full simulation, say) for each rig
/// case; the same acoustics, table and reference values as [`nasa`].
pub fn nasa_with(
    options: FieldOptions,
    cache: &FieldCache,
    configure: &dyn Fn(&Case) -> Result<Configuration, ValidateError>,
    progress: &dyn Fn(usize, usize),
) -> Result<Vec<NasaCase>, ValidateError> {
    let hemisphere = ObserverGrid::hemisphere(RADIUS_M, HemisphereResolution::DEFAULT).expect("fixed layout");
    let arcs = ObserverGrid::nasa_arcs();
    let mut single = None;
    let mut out = Vec::new();
    for (done, (id, name, configuration, experiment, thesis, experiment_thrust, thesis_thrust)) in
        TABLE.into_iter().enumerate()
    {
        let case = shipped::case(name).expect("shipped")?;
        let config = configure(&case)?;
        let phases = match &case.kind {
            CaseKind::Rig { phases_rad, .. } => phases_rad.clone(),
            CaseKind::Vehicle { .. } => unreachable!("NASA cases are rigs"),
        };
        let on = |grid: &ObserverGrid| -> Result<Vec<f64>, ValidateError> {
            let fields = config.fields(grid, options, cache, &|_, _| {})?;
            Ok(PhaseEvaluator::new(&fields)?.mean_square(&phases, Weighting::BpfBand)?)
        };
        let ms = on(&hemisphere)?;
        let intensity = metrics::intensity_w_m2(&ms, config.medium);
        let power = hemisphere.integrate(&intensity).expect("hemisphere has panels");
        let band = hemisphere.integrate_down_to(&intensity, -45.0).expect("hemisphere has panels");
        let (single_power, single_band) = *single.get_or_insert((power, band));
        let arc_levels: Vec<f64> = on(&arcs)?.into_iter().map(crate::phasing::level_db).collect();
        let angles = arcs.angles_deg.as_ref().expect("arcs have angles");
        let polar = |elevation: f64| {
            angles
                .iter()
                .zip(&arc_levels)
                .filter(|((el, _), _)| *el == elevation)
                .map(|((_, az), l)| (*az, *l))
                .collect()
        };
        out.push(NasaCase {
            id,
            case: name,
            configuration,
            phase_deg: (phases.len() > 1).then(|| phases[1].to_degrees()),
            thrust_n: config.loads.iter().map(|l| l.hub.thrust_n).sum(),
            experiment_thrust_n: experiment_thrust,
            thesis_thrust_n: thesis_thrust,
            delta_pwl_db: metrics::delta_pwl_db(power, 2.0 * single_power),
            band_delta_pwl_db: metrics::delta_pwl_db(band, 2.0 * single_band),
            experiment_delta_pwl_db: experiment,
            thesis_delta_pwl_db: thesis,
            polar_0_deg: polar(0.0),
            polar_minus_45_deg: polar(-45.0),
        });
        progress(done + 1, TABLE.len());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::{coherence, harmonic};
    use std::f64::consts::TAU;

    /// Closed forms: A·cos(2θ + φ) has a 2/rev harmonic of amplitude A; it repeats every
    /// revolution (γ² = 1), a sign flip every revolution cancels it (γ² = 0), and nothing to
    /// decorrelate is coherent. Tolerance 1e-12 (rounding of 36-point sums).
    #[test]
    fn coherence_of_closed_forms() {
        let n = 36;
        let wave = |sign: f64, j: usize| sign * 0.7 * (2.0 * TAU * j as f64 / n as f64 + 0.3).cos() + 4.9;
        let steady: Vec<f64> = (0..4 * n).map(|j| wave(1.0, j)).collect();
        assert!((harmonic(&steady[..n], 2).norm() - 0.7).abs() < 1e-12);
        assert!((coherence(&steady, n, 2) - 1.0).abs() < 1e-12);
        let flipping: Vec<f64> = (0..4 * n).map(|j| wave(if (j / n) % 2 == 0 { 1.0 } else { -1.0 }, j)).collect();
        assert!(coherence(&flipping, n, 2) < 1e-12);
        assert_eq!(coherence(&[4.9; 72], n, 2), 1.0);
    }
}
