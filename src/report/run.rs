//! Everything `rotorphase run` reports for one case and one phase vector, as data: the thesis
//! table metrics (SPEC §7) for the unsynchronised reference and the phased vehicle, ground sector
//! means, and what the pictures show.

use crate::acoustics::{ObserverGrid, Sector};
use crate::phasing::{self, Configuration, PhaseEvaluator, PhasingError, Scratch, Weighting, metrics};
use serde::Serialize;

/// Hemisphere metrics of thesis tables 5.2 and 5.3.
#[derive(Debug, Clone, Serialize)]
pub struct HemisphereMetrics {
    /// Highest OASPL over the hemisphere [dB].
    pub max_spl_db: f64,
    /// Lowest OASPL over the hemisphere [dB].
    pub min_spl_db: f64,
    /// Mean of the OASPL values in dB over the hemisphere's points [dB].
    pub mean_spl_db: f64,
    /// Sound power through the hemisphere, Σ I·A over its panels [W].
    pub sound_power_w: f64,
    /// ΔPWL = 10·log10(P/P_reference); 0 for the reference itself [dB].
    pub delta_pwl_vs_reference_db: f64,
}

/// One ground sector's OASPL at the phases against the unsynchronised baseline.
#[derive(Debug, Clone, Serialize)]
pub struct SectorMetrics {
    /// Sector name: `front`, `port` or `starboard`.
    pub sector: String,
    /// Ground observers inside the sector [-].
    pub observers: usize,
    /// Mean of the observers' OASPL in dB, the optimisation objective (SPEC §6) [dB].
    pub mean_oaspl_db: f64,
    /// The same mean unsynchronised (rotors' mean squares summed) [dB].
    pub baseline_mean_oaspl_db: f64,
    /// `mean_oaspl_db − baseline_mean_oaspl_db`, negative when the phases help [dB].
    pub change_db: f64,
    /// Ground observer (x, y) of the sector's highest OASPL [m].
    pub max_observer_m: [f64; 2],
    /// Ground observer (x, y) of the sector's lowest OASPL [m].
    pub min_observer_m: [f64; 2],
    /// Highest OASPL in the sector [dB].
    pub max_oaspl_db: f64,
    /// Lowest OASPL in the sector [dB].
    pub min_oaspl_db: f64,
}

/// The numbers `rotorphase run` reports for one case and phase vector.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Case name.
    pub case: String,
    /// Phase vector, each wrapped to [−180°/B, 180°/B) (SPEC §1) [deg].
    pub phases_deg: Vec<f64>,
    /// Hemisphere metrics of the unsynchronised reference.
    pub reference: HemisphereMetrics,
    /// Hemisphere metrics at the phases.
    pub phased: HemisphereMetrics,
    /// Front, port and starboard sectors on the ground grid, in that order.
    pub ground: Vec<SectorMetrics>,
    /// Blade-passing frequency B·Ω/2π [Hz].
    pub bpf_hz: f64,
    /// Largest fraction of a rotor's mean square outside the kept orders, over both grids [-].
    pub truncation_loss: f64,
}

/// The evaluators a run needs.
pub struct RunFields<'a> {
    /// The configuration the fields were built from (air, blade count).
    pub config: &'a Configuration,
    /// The ground grid.
    pub ground: &'a ObserverGrid,
    /// Evaluator over every observer of `ground`.
    pub ground_fields: &'a PhaseEvaluator,
    /// The hemisphere grid, with panels for the sound power.
    pub hemisphere: &'a ObserverGrid,
    /// Evaluator over every observer of `hemisphere`.
    pub hemisphere_fields: &'a PhaseEvaluator,
}

/// Mean squares [Pa²] and levels [dB] of one phase vector and of the unsynchronised reference on
/// both grids, computed once for the summary, the CSV and the pictures.
pub struct Maps {
    /// Flat-weighted mean square at each ground observer at the phases [Pa²].
    pub ground_mean_square: Vec<f64>,
    /// OASPL at each ground observer at the phases [dB].
    pub ground_db: Vec<f64>,
    /// Unsynchronised OASPL at each ground observer [dB].
    pub ground_baseline_db: Vec<f64>,
    /// Flat-weighted mean square at each hemisphere observer at the phases [Pa²].
    pub hemisphere_mean_square: Vec<f64>,
    /// OASPL at each hemisphere observer at the phases [dB].
    pub hemisphere_db: Vec<f64>,
    /// Unsynchronised OASPL at each hemisphere observer [dB].
    pub hemisphere_baseline_db: Vec<f64>,
}

impl Maps {
    /// The maps at `phases_rad` [rad], one phase per rotor.
    pub fn new(f: &RunFields, phases_rad: &[f64]) -> Result<Maps, PhasingError> {
        let levels = |ms: &[f64]| ms.iter().map(|&m| phasing::level_db(m)).collect::<Vec<f64>>();
        let ground_mean_square = f.ground_fields.mean_square(phases_rad, Weighting::Flat)?;
        let hemisphere_mean_square = f.hemisphere_fields.mean_square(phases_rad, Weighting::Flat)?;
        Ok(Maps {
            ground_db: levels(&ground_mean_square),
            ground_baseline_db: levels(f.ground_fields.baseline_mean_square()),
            hemisphere_db: levels(&hemisphere_mean_square),
            hemisphere_baseline_db: levels(f.hemisphere_fields.baseline_mean_square()),
            ground_mean_square,
            hemisphere_mean_square,
        })
    }
}

fn hemisphere_metrics(f: &RunFields, ms: &[f64], levels: &[f64], reference_w: Option<f64>) -> HemisphereMetrics {
    let s = metrics::LevelSummary::of(levels).expect("grid not empty");
    let power = metrics::sound_power_w(f.hemisphere, ms, f.config.medium).expect("hemisphere has panels");
    HemisphereMetrics {
        max_spl_db: s.max_db,
        min_spl_db: s.min_db,
        mean_spl_db: s.mean_db,
        sound_power_w: power,
        delta_pwl_vs_reference_db: reference_w.map_or(0.0, |r| metrics::delta_pwl_db(power, r)),
    }
}

/// Summary of one phase vector [rad] against the unsynchronised reference.
pub fn summary(case: &str, f: &RunFields, maps: &Maps, phases_rad: &[f64]) -> Result<Summary, PhasingError> {
    let reference =
        hemisphere_metrics(f, f.hemisphere_fields.baseline_mean_square(), &maps.hemisphere_baseline_db, None);
    let phased =
        hemisphere_metrics(f, &maps.hemisphere_mean_square, &maps.hemisphere_db, Some(reference.sound_power_w));
    let levels = &maps.ground_db;
    let mut scratch = Scratch::default();
    let mut ground = Vec::new();
    for name in ["front", "port", "starboard"] {
        let indices = Sector::named(name).expect("named sector").select(f.ground);
        let sub = f.ground_fields.restrict(&indices);
        let mean = sub.mean_level_db(phases_rad, &mut scratch)?;
        let base = sub.baseline_mean_level_db();
        let s = metrics::LevelSummary::of_subset(levels, &indices).expect("sector not empty");
        let xy = |i: usize| [f.ground.points_m[i].x, f.ground.points_m[i].y];
        ground.push(SectorMetrics {
            sector: name.into(),
            observers: indices.len(),
            mean_oaspl_db: mean,
            baseline_mean_oaspl_db: base,
            change_db: mean - base,
            max_observer_m: xy(s.argmax),
            min_observer_m: xy(s.argmin),
            max_oaspl_db: s.max_db,
            min_oaspl_db: s.min_db,
        });
    }
    Ok(Summary {
        case: case.into(),
        phases_deg: phasing::wrapped_deg(phases_rad, f.config.blades()),
        reference,
        phased,
        ground,
        bpf_hz: f.ground_fields.fundamental_hz() * f.config.blades() as f64,
        truncation_loss: f.ground_fields.truncation_loss().max(f.hemisphere_fields.truncation_loss()),
    })
}
