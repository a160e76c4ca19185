//! Validation against the NASA dual-rotor phase-synchronisation experiment (thesis ch. 4, table
//! 4.4 and 4.5): radiated BPF sound power of six rig configurations with the fast isolated-rotor
//! model, one geometry calibration for all.

use crate::acoustics::{HemisphereResolution, ObserverGrid};
use crate::aero::{AeroError, Bemt};
use crate::case::shipped;
use crate::case::vehicle::{Case, CaseError, CaseKind};
use crate::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, PhasingError, Weighting, metrics};
use crate::trim::TrimError;
use serde::Serialize;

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
