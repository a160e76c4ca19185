//! What the front ends ask for, in one place: the raw solution, optimise and evaluate requests
//! (serde, every field optional, the defaults as named constants beside them) and their one
//! validation into the typed values that [`super::optimise`] and [`super::evaluate`] take. The
//! command line maps its flags one-to-one into these requests and the service deserialises them
//! from JSON, so both default, bound and refuse alike; only [`Limits`] (the service's cost caps)
//! differ between them.

use super::{
    ConfirmModel, ConfirmSettings, Constraint, EvaluationDetail, FastRotorModel, GridSpec, OptimiseSettings,
    RefineSettings, RobustSettings, parse_sector,
};
use crate::acoustics::Sector;
use crate::case::vehicle::{Case, CaseKind};
use crate::optim::Method;
use crate::phasing::{Configuration, SectorMetric};
use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fmt;

/// The sector of a request that names none.
pub const DEFAULT_SECTOR: &str = "front";
/// BPF harmonics a solution keeps unless asked otherwise [-].
pub const DEFAULT_BPF_HARMONICS: usize = 20;
/// Most BPF harmonics a solution keeps [-]: the field build grows linearly with them.
pub const MAX_BPF_HARMONICS: usize = 40;
/// The optimiser of a request that names none: the composite GP (a process per observer).
pub const DEFAULT_METHOD: Method = Method::Gp;
/// Seed of every random choice unless given [-].
pub const DEFAULT_SEED: u64 = 0;
/// Points proposed per surrogate or random iteration unless given [-].
pub const DEFAULT_BATCH: usize = 1;
/// Most points per iteration [-]: a batch is evaluated and refitted as one.
pub const MAX_BATCH: usize = 64;
/// Error draws of the robust objective unless given [-].
pub const DEFAULT_ROBUST_SAMPLES: usize = 64;
/// Most error draws of the robust objective [-].
pub const MAX_ROBUST_SAMPLES: usize = 1000;
/// Monte Carlo samples of the robustness block unless given [-].
pub const DEFAULT_SAMPLES: usize = 2000;
/// Most Monte Carlo samples of the robustness block [-].
pub const MAX_SAMPLES: usize = 100_000;
/// Largest phase-controller error σ [deg]: past half a turn a Gaussian phase error is as good as
/// uniform, the unsynchronised controller.
pub const MAX_PHASE_ERROR_DEG: f64 = 180.0;
/// Most constraints of one optimisation.
pub const MAX_CONSTRAINTS: usize = 8;

/// A request refused: the field it names (as the JSON request spells it; the command line turns
/// `a.b_c` into `--a-b-c`) and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct InputError {
    /// The field refused, as the JSON request spells it.
    pub field: String,
    /// Why, in words.
    pub reason: String,
}

impl InputError {
    /// The refusal of `field` for `reason`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        InputError { field: field.into(), reason: reason.into() }
    }
}

/// The cost caps of a front end: the service bounds the work one request may start, the command
/// line spends what its user asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Most evaluations of a surrogate method: every infill refits the surrogate, so its cost grows
    /// with the square of the history [-].
    pub max_surrogate_budget: usize,
    /// Most evaluations of any other method [-].
    pub max_budget: usize,
    /// Most phase vectors in one evaluation request [-].
    pub max_phase_vectors: usize,
    /// Most phase vectors in a request that also asks for maps or spectra [-].
    pub max_detailed_vectors: usize,
    /// Most observers whose spectra one request may ask for [-].
    pub max_spectra: usize,
    /// Most relative positions (strip points) one flyover may compute fields at [-].
    pub max_flyover_points: usize,
    /// Longest listening record [s].
    pub max_record_s: f64,
}

impl Limits {
    /// The command line's: none beyond what the types hold.
    pub const UNBOUNDED: Limits = Limits {
        max_surrogate_budget: usize::MAX,
        max_budget: usize::MAX,
        max_phase_vectors: usize::MAX,
        max_detailed_vectors: usize::MAX,
        max_spectra: usize::MAX,
        max_flyover_points: usize::MAX,
        max_record_s: 600.0,
    };

    /// The service's defaults (`max_phase_vectors` is a flag of `serve`).
    pub const SERVICE: Limits = Limits {
        max_surrogate_budget: 500,
        max_budget: 1_000_000,
        max_phase_vectors: 1000,
        max_detailed_vectors: 16,
        max_spectra: 16,
        max_flyover_points: 40_000,
        max_record_s: 30.0,
    };
}

/// What a request is checked against: the rotor count and blades of the case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Rotors of the case [-].
    pub rotors: usize,
    /// Blades of every rotor [-].
    pub blades: usize,
    /// Whether the case is a vehicle in flight (a rig otherwise, or unknown): a vehicle's full
    /// confirm refines by default.
    pub vehicle: bool,
}

impl Layout {
    /// The layout of a validated case (vehicle hubs or rig hubs).
    pub fn of_case(case: &Case) -> Layout {
        let (rotors, vehicle) = match &case.kind {
            CaseKind::Vehicle { vehicle, .. } => (vehicle.hubs.len(), true),
            CaseKind::Rig { hubs, .. } => (hubs.len(), false),
        };
        Layout { rotors, blades: case.rotor.blade_count, vehicle }
    }

    /// The layout of a solved configuration; whether it is a vehicle is not known there (`false`),
    /// so requests validated against it name the refinement explicitly (stored job specs do).
    pub fn of(config: &Configuration) -> Layout {
        Layout { rotors: config.rotors(), blades: config.blades(), vehicle: false }
    }
}

// ---- solutions ---------------------------------------------------------------------------------

/// How a solution is built from its case: grids, kept harmonics, single-rotor model.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SolutionOptions {
    /// Grids to build the rotor fields on, at most one per kind (default: the 5 m ground plane).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 1, max_items = 2)]
    pub grids: Option<Vec<GridSpec>>,
    /// BPF harmonics kept, 1 to 40 (default 20).
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 40)]
    pub bpf_harmonics: Option<u32>,
    /// Single-rotor solutions the fast model superposes: `bemt` (default; blade elements, seconds
    /// for a build) or `vortex` (every rotor simulated alone with its free wake at the default
    /// vortex options, the thesis' isolated-rotor UPM solutions; a minute or more per build).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotor_model: Option<FastRotorModel>,
}

/// A validated [`SolutionOptions`]: defaults resolved, grids checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidSolution {
    /// Grids to build the rotor fields on: at least one, at most one per kind, each buildable; the
    /// first is the default grid of optimise and evaluate requests.
    pub grids: Vec<GridSpec>,
    /// BPF harmonics kept, 1 to 40 [-].
    pub bpf_harmonics: usize,
    /// Single-rotor solutions the fast model superposes.
    pub rotor_model: FastRotorModel,
}

impl SolutionOptions {
    /// Defaults and ranges: the 5 m ground plane when no grids are given (an empty list is
    /// refused), no kind twice, every grid's resolution within its limits, 1 to 40 harmonics.
    pub fn validate(&self) -> Result<ValidSolution, InputError> {
        let grids = self.grids.clone().unwrap_or_else(|| vec![GridSpec::GROUND]);
        if grids.is_empty() {
            return Err(InputError::new("grids", "at least one grid"));
        }
        for (i, g) in grids.iter().enumerate() {
            g.build().map_err(|e| InputError::new("grids", e.to_string()))?;
            if grids[..i].iter().any(|o| o.name() == g.name()) {
                return Err(InputError::new("grids", format!("two {} grids", g.name())));
            }
        }
        let bpf_harmonics = self.bpf_harmonics.map_or(DEFAULT_BPF_HARMONICS, |h| h as usize);
        if !(1..=MAX_BPF_HARMONICS).contains(&bpf_harmonics) {
            return Err(InputError::new(
                "bpf_harmonics",
                format!("{bpf_harmonics}: expected 1 to {MAX_BPF_HARMONICS}"),
            ));
        }
        Ok(ValidSolution { grids, bpf_harmonics, rotor_model: self.rotor_model.unwrap_or_default() })
    }
}

impl ValidSolution {
    /// The grid named `name` (`ground` or `hemisphere`), or the first grid when `None`.
    pub fn grid(&self, name: Option<&str>) -> Result<GridSpec, InputError> {
        match name {
            None => Ok(self.grids[0]),
            Some(n) => self.grids.iter().copied().find(|g| g.name() == n).ok_or_else(|| {
                let names: Vec<&str> = self.grids.iter().map(GridSpec::name).collect();
                InputError::new("grid", format!("`{n}`: the solution has {}", names.join(", ")))
            }),
        }
    }

    /// The solution's id: a content hash of the canonical JSON of the validated case, the grids
    /// (by kind), the harmonics, the single-rotor model and [`super::MODEL_VERSION`], so the same
    /// request maps to the same solution on every machine and across restarts.
    pub fn id(&self, case: &Case) -> String {
        let mut grids = self.grids.clone();
        grids.sort_by_key(|g| g.name());
        let canonical = serde_json::json!({
            "model": super::MODEL_VERSION,
            "case": case,
            "grids": grids,
            "bpf_harmonics": self.bpf_harmonics,
            "rotor_model": self.rotor_model,
        });
        let mut text = String::new();
        write_canonical(&canonical, &mut text);
        let digest = Sha256::digest(text.as_bytes());
        digest.iter().take(16).map(|b| format!("{b:02x}")).collect()
    }
}

/// JSON text with every object's keys sorted, whatever order the map keeps (serde_json's
/// `preserve_order`, which any dependency may switch on, would keep insertion order).
fn write_canonical(value: &serde_json::Value, out: &mut String) {
    match value {
        serde_json::Value::Object(map) => {
            let mut entries: Vec<_> = map.iter().collect();
            entries.sort_by(|a, b| a.0.cmp(b.0));
            out.push('{');
            for (i, (k, v)) in entries.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&serde_json::Value::String(k.clone()).to_string());
                out.push(':');
                write_canonical(v, out);
            }
            out.push('}');
        }
        serde_json::Value::Array(items) => {
            out.push('[');
            for (i, v) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_canonical(v, out);
            }
            out.push(']');
        }
        other => out.push_str(&other.to_string()),
    }
}

// ---- optimisation ------------------------------------------------------------------------------

/// The confirm step as asked: `true` (the full model with its defaults), `false`, or its options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum ConfirmRequest {
    /// Whether to confirm, with the default options.
    Enabled(bool),
    /// Confirm with these options (the others keep their defaults).
    Options(ConfirmOptions),
}

/// The options of the confirm step; every field optional.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ConfirmOptions {
    /// `full` (default: the free-wake vortex simulation, all rotors interacting; minutes) or
    /// `direct` (the time-domain FW-H of the same isolated-rotor loads; seconds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ConfirmModel>,
    /// Revolution budget of the full confirm, 1 to 1000 (default 30); it stops earlier once the
    /// thrust is periodic.
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 1000)]
    pub revolutions: Option<u32>,
    /// Rotor turn per time step of the full confirm [deg], at most 45 with 360/step a whole
    /// multiple of the blade count (default 10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_deg: Option<f64>,
    /// Lifting-line elements per blade of the full confirm, 4 to 100 (default 16).
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 4, maximum = 100)]
    pub sections: Option<u32>,
    /// Initial vortex core radius of the full confirm over the chord at 0.75 R, 0.001 to 10
    /// (default 0.8).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.001, maximum = 10)]
    pub core_over_c75: Option<f64>,
}

impl ConfirmOptions {
    fn is_empty(&self) -> bool {
        *self == ConfirmOptions::default()
    }
}

/// The refinement as asked: `true` (its defaults), `false`, or its options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum RefineRequest {
    /// Whether to refine, with the default options.
    Enabled(bool),
    /// Refine with these options (the others keep their defaults).
    Options(RefineOptions),
}

/// The options of the refinement; every field optional.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RefineOptions {
    /// Most full simulations, the one at the fast optimum included, 1 to 20 (default 4).
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 20)]
    pub rounds: Option<u32>,
    /// The loop ends once the full model lies within this of the prediction and stops improving
    /// (default 0.5) [dB].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance_db: Option<f64>,
}

/// An optimisation over a sector of a solution's grid; every field optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct OptimiseRequest {
    /// The grid of the objective, `ground` or `hemisphere` (default: the solution's first grid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<String>,
    /// `front` (default), `port`, `starboard` or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sector: Option<String>,
    /// The optimiser (default `gp`, a process per observer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<Method>,
    /// Most evaluations (default: gp, gp_scalar, gp_harmonics, rbf 15·(N−1), random/de 1000·(N−1),
    /// exhaustive the 2° grid, multistart 100 000, lbfgs 20 000); the service allows at most 500
    /// for the surrogates (gp, gp_scalar, gp_harmonics, rbf) and 1 000 000 otherwise.
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1)]
    pub budget: Option<u64>,
    /// Seed of every random choice (default 0): the same seed gives the same history.
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0)]
    pub seed: Option<u64>,
    /// Points per surrogate or random iteration, 1 to 64 (default 1).
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 64)]
    pub batch: Option<u32>,
    /// Phase-controller error σ, 0 to 180 [deg]: adds the robustness block.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0, maximum = 180)]
    pub phase_error_deg: Option<f64>,
    /// Monte Carlo samples of the robustness block, 1 to 100 000 (default 2000).
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 100000)]
    pub samples: Option<u32>,
    /// What the search minimises over the sector: `mean` (default, the mean OASPL), `mean-a` (the
    /// mean dB(A)), `bpf` (the mean BPF band level) or `max` (a soft maximum of the OASPL).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<SectorMetric>,
    /// Minimise the expected objective under a phase-controller error of this σ on every rotor,
    /// above 0 to 180 [deg], instead of the nominal sector mean (the result gains `robust`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0, maximum = 180)]
    pub robust_sigma_deg: Option<f64>,
    /// Error draws the robust objective averages, common to every point, 1 to 1000 (default 64).
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 1000)]
    pub robust_samples: Option<u32>,
    /// Limits the returned phases must respect, each `max-outside:DELTA_DB` (the loudest observer
    /// outside the sector at most the unsynchronised loudest + DELTA), `power:DELTA_DB` (the sound
    /// power through the solution's hemisphere at most the unsynchronised + DELTA) or
    /// `max-in:SECTOR:LEVEL_DB` (the loudest observer of SECTOR at most LEVEL); at most 8. The
    /// result gains `constraints` and `feasible`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constraints: Option<Vec<String>>,
    /// A second sector to trade the first against: the search returns the non-dominated set of
    /// the two sectors' objective (expected hypervolume improvement; method `gp`, batch 1; default
    /// budget 40·(N−1)); the result gains `pareto`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto: Option<String>,
    /// Re-evaluate the best phases after the search: `true` (the full model with its defaults),
    /// `false` (default) or the options `{model, revolutions, step_deg, sections}`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confirm: Option<ConfirmRequest>,
    /// Deprecated alias of `confirm.model` (accepted for one release); implies `confirm`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(deprecated)]
    pub confirm_model: Option<ConfirmModel>,
    /// Deprecated alias of `confirm.revolutions` (accepted for one release); implies `confirm`.
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(deprecated, minimum = 1, maximum = 1000)]
    pub confirm_revolutions: Option<u32>,
    /// Deprecated alias of `confirm.step_deg` (accepted for one release); implies `confirm`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(deprecated)]
    pub confirm_step_deg: Option<f64>,
    /// Deprecated alias of `confirm.sections` (accepted for one release); implies `confirm`.
    #[serde(default, deserialize_with = "integer", skip_serializing_if = "Option::is_none")]
    #[schema(deprecated, minimum = 4, maximum = 100)]
    pub confirm_sections: Option<u32>,
    /// After the confirm, the full model in the loop: `true` (4 rounds, 0.5 dB), `false` or
    /// `{rounds, tolerance_db}`; implies the full confirm (refused with `direct`). Default: `true`
    /// for a vehicle with the full confirm, `false` otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refine: Option<RefineRequest>,
}

/// A validated [`OptimiseRequest`]: the grid and sector resolved, the settings with every default
/// filled in and the budget within the limits.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidOptimise {
    /// The objective's grid, one of the solution's.
    pub grid: GridSpec,
    /// The sector as named in the request (the report repeats it).
    pub sector_name: String,
    /// The sector `sector_name` names.
    pub sector: Sector,
    /// Method, budget (resolved), seed, batch, robustness and confirm.
    pub settings: OptimiseSettings,
}

impl OptimiseRequest {
    /// Defaults, ranges and cross-checks against the case's `layout`, the solution's grids and the
    /// front end's `limits`.
    pub fn validate(
        &self,
        layout: Layout,
        solution: &ValidSolution,
        limits: &Limits,
    ) -> Result<ValidOptimise, InputError> {
        if layout.rotors < 2 {
            return Err(InputError::new("case", "one rotor, no relative phase to optimise"));
        }
        let grid = solution.grid(self.grid.as_deref())?;
        let sector_name = self.sector.clone().unwrap_or_else(|| DEFAULT_SECTOR.into());
        let sector = parse_sector(&sector_name).map_err(|e| InputError::new("sector", e.to_string()))?;
        let method = self.method.unwrap_or(DEFAULT_METHOD);
        let batch = self.batch.map_or(DEFAULT_BATCH, |b| b as usize);
        if !(1..=MAX_BATCH).contains(&batch) {
            return Err(InputError::new("batch", format!("{batch}: expected 1 to {MAX_BATCH}")));
        }
        let samples = self.samples.map_or(DEFAULT_SAMPLES, |s| s as usize);
        if !(1..=MAX_SAMPLES).contains(&samples) {
            return Err(InputError::new("samples", format!("{samples}: expected 1 to {MAX_SAMPLES}")));
        }
        if let Some(s) = self.phase_error_deg.filter(|s| !(s.is_finite() && (0.0..=MAX_PHASE_ERROR_DEG).contains(s))) {
            return Err(InputError::new("phase_error_deg", format!("{s}: expected 0 to {MAX_PHASE_ERROR_DEG}")));
        }
        let objective = self.objective.unwrap_or_default();
        let robust = match (self.robust_sigma_deg, self.robust_samples) {
            (None, None) => None,
            (None, Some(_)) => {
                return Err(InputError::new("robust_samples", "needs robust_sigma_deg"));
            }
            (Some(sigma), samples) => {
                if !(sigma.is_finite() && sigma > 0.0 && sigma <= MAX_PHASE_ERROR_DEG) {
                    return Err(InputError::new(
                        "robust_sigma_deg",
                        format!("{sigma}: expected above 0 to {MAX_PHASE_ERROR_DEG}"),
                    ));
                }
                let samples = samples.map_or(DEFAULT_ROBUST_SAMPLES, |s| s as usize);
                if !(1..=MAX_ROBUST_SAMPLES).contains(&samples) {
                    return Err(InputError::new(
                        "robust_samples",
                        format!("{samples}: expected 1 to {MAX_ROBUST_SAMPLES}"),
                    ));
                }
                Some(RobustSettings { sigma_deg: sigma, samples })
            }
        };
        let constraints: Vec<Constraint> =
            self.constraints.iter().flatten().map(|c| Constraint::parse(c)).collect::<Result<_, _>>()?;
        if constraints.len() > MAX_CONSTRAINTS {
            return Err(InputError::new("constraints", format!("{}: at most {MAX_CONSTRAINTS}", constraints.len())));
        }
        for c in &constraints {
            c.check(solution)?;
        }
        // the gradient and harmonic searches see the objective alone
        if matches!(method, Method::Lbfgs | Method::GpHarmonics) && (!constraints.is_empty() || self.pareto.is_some()) {
            return Err(InputError::new("method", format!("{method} takes neither constraints nor a trade-off")));
        }
        if method == Method::GpHarmonics && robust.is_some() {
            return Err(InputError::new(
                "method",
                "gp_harmonics models the nominal harmonics, not the robust objective's expectation",
            ));
        }
        if method == Method::GpHarmonics && batch != 1 {
            return Err(InputError::new("batch", format!("{batch}: gp_harmonics proposes one point per iteration")));
        }
        if robust.is_some() && !constraints.is_empty() {
            return Err(InputError::new("constraints", "constraints are not built for the robust objective"));
        }
        if let Some(p) = &self.pareto {
            parse_sector(p).map_err(|e| InputError::new("pareto", e.reason))?;
            if method != Method::Gp || batch != 1 {
                return Err(InputError::new(
                    "pareto",
                    format!(
                        "the trade-off search is the composite GP's: method gp, batch 1 (not {method}, batch {batch})"
                    ),
                ));
            }
            if robust.is_some() {
                return Err(InputError::new("pareto", "the trade-off is not built for the robust objective"));
            }
            // the hypervolume infill composes the two sectors' component processes
            if !objective.is_mean() {
                return Err(InputError::new(
                    "pareto",
                    format!("the trade-off models the components of a mean objective, not `{objective}`"),
                ));
            }
        }
        let plain =
            robust.is_none() && objective == SectorMetric::Mean && constraints.is_empty() && self.pareto.is_none();
        let mut confirm = self.confirm_settings()?;
        let refine = match self.refine {
            // the refinement searches the full model's nominal sector mean
            Some(RefineRequest::Enabled(true) | RefineRequest::Options(_)) if robust.is_some() => {
                return Err(InputError::new("refine", "the refinement is not built for the robust objective"));
            }
            Some(RefineRequest::Enabled(true) | RefineRequest::Options(_)) if objective != SectorMetric::Mean => {
                return Err(InputError::new(
                    "refine",
                    format!("the refinement minimises the sector mean, not the `{objective}` objective"),
                ));
            }
            Some(RefineRequest::Enabled(true) | RefineRequest::Options(_)) if !plain => {
                return Err(InputError::new(
                    "refine",
                    "the refinement minimises the sector mean alone, without constraints or a trade-off",
                ));
            }
            None if !plain => None,
            // a vehicle's full confirm refines unless asked not to (the fast model's optimum alone
            // overstates the benefit where rotors and wakes interact)
            None if layout.vehicle && confirm.is_some_and(|c| c.model == ConfirmModel::Full) => {
                Some(RefineSettings::default())
            }
            None | Some(RefineRequest::Enabled(false)) => None,
            Some(RefineRequest::Enabled(true)) => Some(RefineSettings::default()),
            Some(RefineRequest::Options(o)) => Some(RefineSettings {
                rounds: o.rounds.map_or(super::refine::DEFAULT_ROUNDS, |r| r as usize),
                tolerance_db: o.tolerance_db.unwrap_or(super::refine::DEFAULT_TOLERANCE_DB),
            }),
        };
        if let Some(r) = &refine {
            r.validate()?;
            match confirm {
                None => confirm = Some(ConfirmSettings::default()),
                Some(c) if c.model == ConfirmModel::Direct => {
                    return Err(InputError::new("refine", "the refinement needs the full confirm, not `direct`"));
                }
                Some(_) => {}
            }
        }
        if let Some(c) = &confirm {
            c.vortex_options().validate(layout.blades).map_err(|e| InputError::new("confirm", e.to_string()))?;
        }
        let mut settings = OptimiseSettings {
            method,
            budget: self.budget.map(|b| usize::try_from(b).unwrap_or(usize::MAX)),
            seed: self.seed.unwrap_or(DEFAULT_SEED),
            batch,
            phase_error_deg: self.phase_error_deg,
            samples,
            confirm,
            refine,
            objective,
            robust,
            constraints,
            pareto: self.pareto.clone(),
        };
        let budget = settings.budget_for(layout.rotors - 1);
        let cap = if method.is_surrogate() { limits.max_surrogate_budget } else { limits.max_budget };
        if budget == 0 || budget > cap {
            return Err(InputError::new("budget", format!("{budget}: expected 1 to {cap} for {method}")));
        }
        settings.budget = Some(budget);
        Ok(ValidOptimise { grid, sector_name, sector, settings })
    }

    /// The confirm step asked for: `confirm` (a flag or its options) or the deprecated flat
    /// fields, which imply it; both forms at once, or options with `false`, are refused.
    fn confirm_settings(&self) -> Result<Option<ConfirmSettings>, InputError> {
        let flat = ConfirmOptions {
            model: self.confirm_model,
            revolutions: self.confirm_revolutions,
            step_deg: self.confirm_step_deg,
            sections: self.confirm_sections,
            core_over_c75: None,
        };
        // the flat fields alone imply the confirm; `true` takes them (or the defaults)
        let options = match (self.confirm, flat.is_empty()) {
            (Some(ConfirmRequest::Enabled(false)), false) => {
                return Err(InputError::new("confirm", "confirm_* fields given with `confirm: false`"));
            }
            (Some(ConfirmRequest::Options(_)), false) => {
                return Err(InputError::new("confirm", "options in `confirm` and in confirm_* fields: give one form"));
            }
            (Some(ConfirmRequest::Enabled(false)) | None, true) => return Ok(None),
            (Some(ConfirmRequest::Options(o)), true) => o,
            (Some(ConfirmRequest::Enabled(true)), _) | (None, false) => flat,
        };
        let defaults = ConfirmSettings::default();
        Ok(Some(ConfirmSettings {
            model: options.model.unwrap_or(defaults.model),
            revolutions: options.revolutions.map_or(defaults.revolutions, |r| r as usize),
            step_deg: options.step_deg.unwrap_or(defaults.step_deg),
            sections: options.sections.map_or(defaults.sections, |s| s as usize),
            core_over_chord75: options.core_over_c75.unwrap_or(defaults.core_over_chord75),
        }))
    }
}

// ---- evaluation --------------------------------------------------------------------------------

/// Phase vectors to evaluate on one grid of a solution, and what to report.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvaluateRequest {
    /// `ground` or `hemisphere` (default: the solution's first grid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<String>,
    /// `front` (default), `port`, `starboard` or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sector: Option<String>,
    /// One or many phase vectors [deg], one value per rotor (rotor 1 is the reference); the service
    /// takes at most 1000 per request.
    #[schema(min_items = 1, max_items = 1000)]
    pub phases_deg: Vec<Vec<f64>>,
    /// Also max, min, mean OASPL over the grid, mean dB(A), sound power (closed grids).
    #[serde(default)]
    pub grid_metrics: bool,
    /// Also the OASPL at every observer (the service: at most 16 phase vectors).
    #[serde(default)]
    pub map: bool,
    /// Also the spectra at these observer indices (the service: at most 16 observers and 16 phase
    /// vectors).
    #[serde(default, deserialize_with = "integers")]
    #[schema(max_items = 16)]
    pub spectra_at: Vec<u32>,
}

/// A validated [`EvaluateRequest`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidEvaluate {
    /// The grid to evaluate on, one of the solution's.
    pub grid: GridSpec,
    /// The sector as named in the request (the report repeats it).
    pub sector_name: String,
    /// The sector `sector_name` names.
    pub sector: Sector,
    /// The phase vectors [rad], one value per rotor.
    pub phases_rad: Vec<Vec<f64>>,
    /// What to compute beyond the sector mean.
    pub detail: EvaluationDetail,
}

impl EvaluateRequest {
    /// Defaults, counts and ranges against the case's `layout`, the solution's grids and `limits`
    /// (observer indices are checked against the grid by [`super::evaluate`]).
    pub fn validate(
        &self,
        layout: Layout,
        solution: &ValidSolution,
        limits: &Limits,
    ) -> Result<ValidEvaluate, InputError> {
        let vectors = self.phases_deg.len();
        if vectors == 0 || vectors > limits.max_phase_vectors {
            return Err(InputError::new(
                "phases_deg",
                format!("{vectors} phase vectors, expected 1 to {}", limits.max_phase_vectors),
            ));
        }
        let detailed = self.map || !self.spectra_at.is_empty();
        if detailed && vectors > limits.max_detailed_vectors {
            return Err(InputError::new(
                "phases_deg",
                format!(
                    "with map or spectra_at at most {} phase vectors, {vectors} given",
                    limits.max_detailed_vectors
                ),
            ));
        }
        if self.spectra_at.len() > limits.max_spectra {
            return Err(InputError::new("spectra_at", format!("at most {} observers", limits.max_spectra)));
        }
        if let Some(bad) = self.phases_deg.iter().find(|p| p.len() != layout.rotors || p.iter().any(|v| !v.is_finite()))
        {
            return Err(InputError::new(
                "phases_deg",
                format!("every vector needs {} finite phases, one has {}", layout.rotors, bad.len()),
            ));
        }
        let grid = solution.grid(self.grid.as_deref())?;
        let sector_name = self.sector.clone().unwrap_or_else(|| DEFAULT_SECTOR.into());
        let sector = parse_sector(&sector_name).map_err(|e| InputError::new("sector", e.to_string()))?;
        Ok(ValidEvaluate {
            grid,
            sector_name,
            sector,
            phases_rad: self.phases_deg.iter().map(|p| p.iter().map(|d| d.to_radians()).collect()).collect(),
            detail: EvaluationDetail {
                grid_metrics: self.grid_metrics,
                map: self.map,
                spectra_at: self.spectra_at.iter().map(|&i| i as usize).collect(),
            },
        })
    }
}

// ---- integers ----------------------------------------------------------------------------------

/// Fields of an object that no request type named (a request that flattens others collects them
/// here, since serde's `deny_unknown_fields` does not see through `flatten`).
pub type Unknown = BTreeMap<String, serde_json::Value>;

/// Refuses the first unknown field, naming it.
pub fn deny_unknown(unknown: &Unknown) -> Result<(), InputError> {
    match unknown.keys().next() {
        Some(k) => Err(InputError::new(k.clone(), "unknown field")),
        None => Ok(()),
    }
}

/// An optional integer given as any number with an integral value (`217` or `217.0`: JSON Schema
/// counts both as integers) or, from a query string, as such text.
pub fn integer<'de, D: Deserializer<'de>, T: TryFrom<u64>>(d: D) -> Result<Option<T>, D::Error> {
    let Some(v) = Option::<Integer>::deserialize(d)? else { return Ok(None) };
    T::try_from(v.0).map(Some).map_err(|_| de::Error::custom(format!("{} is out of range", v.0)))
}

/// A list of integers, each as [`integer`] takes it.
fn integers<'de, D: Deserializer<'de>, T: TryFrom<u64>>(d: D) -> Result<Vec<T>, D::Error> {
    Vec::<Integer>::deserialize(d)?
        .into_iter()
        .map(|v| T::try_from(v.0).map_err(|_| de::Error::custom(format!("{} is out of range", v.0))))
        .collect()
}

/// A non-negative integer from any integral number or its text.
struct Integer(u64);

impl<'de> Deserialize<'de> for Integer {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(IntegerVisitor)
    }
}

struct IntegerVisitor;

impl Visitor<'_> for IntegerVisitor {
    type Value = Integer;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a non-negative integer")
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Integer, E> {
        Ok(Integer(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Integer, E> {
        u64::try_from(v).map(Integer).map_err(|_| E::custom(format!("{v} is negative")))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Integer, E> {
        // 2^64 is the first f64 past u64::MAX
        if v.fract() == 0.0 && (0.0..18_446_744_073_709_551_616.0).contains(&v) {
            Ok(Integer(v as u64))
        } else {
            Err(E::custom(format!("{v} is not a non-negative integer")))
        }
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Integer, E> {
        match v.trim().parse::<u64>() {
            Ok(n) => Ok(Integer(n)),
            Err(_) => {
                v.trim().parse::<f64>().map_err(|_| E::custom(format!("`{v}` is not an integer"))).and_then(|f| {
                    self.visit_f64(f).map_err(|_: E| E::custom(format!("`{v}` is not a non-negative integer")))
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn optimise(json: serde_json::Value) -> Result<OptimiseRequest, serde_json::Error> {
        serde_json::from_value(json)
    }

    #[test]
    fn integers_accept_integral_numbers_and_refuse_the_rest() {
        let r = optimise(serde_json::json!({"budget": 217.0, "seed": 3, "batch": 2.0})).unwrap();
        assert_eq!((r.budget, r.seed, r.batch), (Some(217), Some(3), Some(2)));
        for bad in
            [serde_json::json!({"budget": 2.5}), serde_json::json!({"seed": -1}), serde_json::json!({"batch": 1e10})]
        {
            assert!(optimise(bad.clone()).is_err(), "{bad}");
        }
        let e: EvaluateRequest =
            serde_json::from_value(serde_json::json!({"phases_deg": [[0.0]], "spectra_at": [3.0]})).unwrap();
        assert_eq!(e.spectra_at, vec![3]);
    }

    fn quad() -> (Layout, ValidSolution) {
        (Layout { rotors: 4, blades: 2, vehicle: true }, SolutionOptions::default().validate().unwrap())
    }

    fn check(json: serde_json::Value, limits: &Limits) -> Result<ValidOptimise, InputError> {
        let (layout, solution) = quad();
        optimise(json).unwrap().validate(layout, &solution, limits)
    }

    #[test]
    fn defaults_are_the_named_constants() {
        let v = check(serde_json::json!({}), &Limits::UNBOUNDED).unwrap();
        assert_eq!((v.sector_name.as_str(), v.grid), (DEFAULT_SECTOR, GridSpec::GROUND));
        let s = &v.settings;
        assert_eq!(
            (s.method, s.seed, s.batch, s.samples),
            (DEFAULT_METHOD, DEFAULT_SEED, DEFAULT_BATCH, DEFAULT_SAMPLES)
        );
        assert_eq!((s.budget, s.confirm, s.phase_error_deg), (Some(45), None, None));
    }

    #[test]
    fn every_surrogate_is_capped_by_the_service_limit() {
        for method in Method::ALL {
            let r = check(serde_json::json!({"method": method, "budget": 501}), &Limits::SERVICE);
            assert_eq!(r.is_err(), method.is_surrogate(), "{method}");
            assert!(check(serde_json::json!({"method": method, "budget": 501}), &Limits::UNBOUNDED).is_ok());
        }
    }

    #[test]
    fn the_phase_error_range_does_not_depend_on_the_front_end() {
        for limits in [Limits::UNBOUNDED, Limits::SERVICE] {
            for (sigma, ok) in [(0.0, true), (180.0, true), (180.5, false), (-1.0, false)] {
                let r = check(serde_json::json!({"phase_error_deg": sigma}), &limits);
                assert_eq!(r.is_ok(), ok, "{sigma}: {r:?}");
            }
        }
    }

    #[test]
    fn confirm_as_flag_object_or_deprecated_fields() {
        let limits = Limits::UNBOUNDED;
        let settings = |json| check(json, &limits).map(|v| v.settings.confirm);
        let full = ConfirmSettings::default();
        assert_eq!(settings(serde_json::json!({"confirm": true})), Ok(Some(full)));
        assert_eq!(settings(serde_json::json!({"confirm": false})), Ok(None));
        let direct = ConfirmSettings { model: ConfirmModel::Direct, sections: 8, ..full };
        assert_eq!(settings(serde_json::json!({"confirm": {"model": "direct", "sections": 8}})), Ok(Some(direct)));
        assert_eq!(settings(serde_json::json!({"confirm_model": "direct", "confirm_sections": 8})), Ok(Some(direct)));
        assert!(settings(serde_json::json!({"confirm": false, "confirm_sections": 8})).is_err());
        assert!(settings(serde_json::json!({"confirm": {"sections": 8}, "confirm_sections": 8})).is_err());
        assert!(settings(serde_json::json!({"confirm": {"step_deg": 7.0}})).is_err(), "360/7 is not whole");
    }
}
