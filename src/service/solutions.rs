//! Cached solutions: trimmed isolated-rotor solutions and their rotor fields on the requested
//! grids, built once per content hash on the CPU pool, stored as one payload per solution
//! ([`super::payloads`]: a directory or an S3 bucket) with an in-memory LRU bounded in bytes in
//! front of it.

use super::Pools;
use super::payloads::Payloads;
use super::store::{SolutionRow, SolutionStatus, Store, StoreError};
use crate::acoustics::{Medium, ObserverGrid, Sector};
use crate::aero::BladeLoads;
use crate::case::vehicle::Case;
use crate::geometry::Hub;
use crate::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator, Placement, RotorField};
use crate::pipeline::request::{SolutionOptions, ValidSolution};
use crate::pipeline::{self, FastRotorModel, GridSpec, InputError, MODEL_VERSION, PipelineError, SolvedGrid};
use crate::trim::TrimResult;
use rustfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::num::NonZeroUsize;
use std::sync::{Arc, Mutex};

/// What a solution is built from: the case (its TOML text), the grids, the kept harmonics and the
/// single-rotor model. Stored with the solution, so a lost payload can be rebuilt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolutionSpec {
    /// Name of the case: the shipped case's, or the `name` in the inline TOML.
    pub case_name: String,
    /// The case file's TOML text, parsed and validated again whenever the spec is.
    pub case_toml: String,
    /// The observer grids the rotor fields are built on.
    pub grids: Vec<GridSpec>,
    /// Blade-passing-frequency harmonics kept in the fields, 1 to 40.
    pub bpf_harmonics: usize,
    /// Absent in specs stored before the choice existed: blade elements.
    #[serde(default)]
    pub rotor_model: FastRotorModel,
}

impl SolutionSpec {
    /// The spec of a validated request for the case `case_name` with the TOML text `case_toml`.
    pub fn new(case_name: String, case_toml: String, options: ValidSolution) -> SolutionSpec {
        let ValidSolution { grids, bpf_harmonics, rotor_model } = options;
        SolutionSpec { case_name, case_toml, grids, bpf_harmonics, rotor_model }
    }

    /// The validated options of the spec.
    pub fn options(&self) -> Result<ValidSolution, InputError> {
        SolutionOptions {
            grids: Some(self.grids.clone()),
            bpf_harmonics: Some(u32::try_from(self.bpf_harmonics).unwrap_or(u32::MAX)),
            rotor_model: Some(self.rotor_model),
        }
        .validate()
    }

    /// Validates the case and the options; the id is [`ValidSolution::id`].
    pub fn validate(&self) -> Result<(String, Case), PipelineError> {
        let case = Case::parse(&self.case_toml, &format!("case {}", self.case_name))
            .map_err(|e| InputError::new("case_toml", e.to_string()))?;
        let id = self.options()?.id(&case);
        Ok((id, case))
    }
}

/// A built solution in memory.
#[derive(Debug)]
pub struct Solution {
    /// Content hash of the solution's validated inputs (32 hex digits), as
    /// [`SolutionSpec::validate`] gives it.
    pub id: String,
    /// Name of the case the solution was built from.
    pub case_name: String,
    /// The validated case (the full confirm simulates it).
    pub case: Case,
    /// The fast configuration: every rotor's isolated loads, their placement and the medium.
    pub config: Configuration,
    /// The trim the loads come from: state, convergence, warnings.
    pub trim: TrimResult,
    /// The single-rotor solutions of `config`'s loads (`vortex`: `VortexOptions::default()`).
    pub rotor_model: FastRotorModel,
    /// Harmonics kept and samples per revolution of the rotor fields.
    pub options: FieldOptions,
    /// Field data is dropped once the evaluators hold it.
    pub grids: Vec<SolvedGrid>,
    sectors: Mutex<HashMap<(String, String), Arc<PhaseEvaluator>>>,
}

/// Restricted evaluators kept per solution; evaluations and jobs reuse them.
const SECTORS_KEPT: usize = 64;

impl Solution {
    /// The validated options the solution was built from, without validating them again (which
    /// would build every observer grid): its grids in order, harmonics and rotor model.
    pub fn valid(&self) -> ValidSolution {
        ValidSolution {
            grids: self.grids.iter().map(|g| g.spec).collect(),
            bpf_harmonics: self.options.bpf_harmonics,
            rotor_model: self.rotor_model,
        }
    }

    /// The solved grid named `name` (`ground` or `hemisphere`); `None` when the solution has none.
    pub fn grid(&self, name: &str) -> Option<&SolvedGrid> {
        self.grids.iter().find(|g| g.spec.name() == name)
    }

    /// The evaluator restricted to `sector` on `grid`, cached.
    pub fn sector(
        &self,
        grid: &SolvedGrid,
        sector_name: &str,
        sector: &Sector,
    ) -> Result<(Arc<PhaseEvaluator>, usize), InputError> {
        let key = (grid.spec.name().to_string(), sector_name.to_string());
        if let Some(e) = self.sectors.lock().expect("sector lock").get(&key) {
            return Ok((e.clone(), e.observers()));
        }
        let indices = grid.sector_indices(sector_name, sector)?;
        let restricted = Arc::new(grid.evaluator.restrict(&indices));
        let mut sectors = self.sectors.lock().expect("sector lock");
        if sectors.len() >= SECTORS_KEPT {
            sectors.clear();
        }
        sectors.insert(key, restricted.clone());
        Ok((restricted, indices.len()))
    }

    /// Approximate memory held [bytes].
    fn bytes(&self) -> usize {
        let loads: usize = self
            .config
            .loads
            .iter()
            .map(|l| 16 * l.azimuth_deg.len() * l.section_radius_m.len() + 64 * l.section_radius_m.len())
            .sum();
        let grids: usize = self
            .grids
            .iter()
            .map(|g| {
                let e = &g.evaluator;
                8 * e.orders().len() * e.rotors() * e.observers() + 32 * g.grid.len()
            })
            .sum();
        loads + grids + 4096
    }

    /// The summary the API shows: trim state, per-rotor loads, grids.
    pub fn summary(&self) -> serde_json::Value {
        let s = &self.trim.state;
        serde_json::json!({
            "trim": {
                "pitch_attitude_deg": s.pitch_attitude_rad.to_degrees(),
                "collective_deg": s.collective_rad.iter().map(|c| c.to_degrees()).collect::<Vec<_>>(),
                "residual": s.residual,
                "iterations": s.iterations,
                "converged": self.trim.converged,
                "warnings": self.trim.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            },
            // the loads the fields were built from (with `vortex`, the isolated free-wake rotors)
            "rotors": self.config.loads.iter().enumerate().map(|(k, l)| serde_json::json!({
                "rotor": k + 1,
                "rotation": l.rotation,
                "blades": l.blade_count,
                "rpm": l.omega_rad_s * 60.0 / std::f64::consts::TAU,
                "thrust_n": l.hub.thrust_n,
                "torque_nm": l.hub.torque_nm,
                "power_w": l.hub.power_w,
                "interference_inflow_m_s": s.interference_inflow_m_s.get(k),
                "warnings": l.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "grids": self.grids.iter().map(|g| serde_json::json!({
                "name": g.spec.name(),
                "spec": g.spec,
                "observers": g.grid.len(),
                "truncation_loss": g.evaluator.truncation_loss(),
            })).collect::<Vec<_>>(),
            "bpf_harmonics": self.options.bpf_harmonics,
            "samples_per_revolution": self.options.samples_per_revolution,
            "rotor_model": self.rotor_model,
            // a phase vector to start evaluations from: the rig's own phases, zeros for a vehicle
            "case_phases_deg": match &self.case.kind {
                crate::case::vehicle::CaseKind::Rig { phases_rad, .. } => phases_rad.iter().map(|p| p.to_degrees()).collect(),
                crate::case::vehicle::CaseKind::Vehicle { .. } => vec![0.0; self.config.rotors()],
            },
            "model": MODEL_VERSION,
        })
    }
}

/// Builds a solution from its spec (CPU-heavy: run it on the pool).
fn build(id: &str, spec: &SolutionSpec) -> Result<Solution, PipelineError> {
    let (_, case) = spec.validate()?;
    let (config, trim) = pipeline::fast_configuration(&case, spec.rotor_model)?;
    let options = FieldOptions::for_harmonics(spec.bpf_harmonics, config.blades());
    let cache = FieldCache::default();
    let grids = spec
        .grids
        .iter()
        .map(|&g| SolvedGrid::build(&config, g, options, &cache, &|_, _| {}))
        .collect::<Result<_, _>>()?;
    Ok(Solution {
        id: id.to_string(),
        case_name: spec.case_name.clone(),
        case,
        config,
        trim,
        rotor_model: spec.rotor_model,
        options,
        grids,
        sectors: Mutex::default(),
    })
}

// ---- stored payload -----------------------------------------------------------------------------

const MAGIC: &[u8; 8] = b"RPSOL01\n";

#[derive(Serialize, Deserialize)]
struct Header {
    id: String,
    case_name: String,
    model: String,
    loads: Vec<BladeLoads>,
    hubs: Vec<Hub>,
    pitch_attitude_rad: f64,
    speed_m_s: f64,
    /// Absent in payloads written before climbs and descents: level flight.
    #[serde(default)]
    flight_path_angle_rad: f64,
    /// Absent in payloads written before turns and sideslip: straight flight.
    #[serde(default)]
    bank_angle_rad: f64,
    #[serde(default)]
    sideslip_rad: f64,
    #[serde(default)]
    roll_attitude_rad: f64,
    density_kg_m3: f64,
    speed_of_sound_m_s: f64,
    trim: TrimResult,
    #[serde(default)]
    rotor_model: FastRotorModel,
    bpf_harmonics: usize,
    samples_per_revolution: usize,
    grids: Vec<GridHeader>,
}

#[derive(Serialize, Deserialize)]
struct GridHeader {
    spec: GridSpec,
    fields: Vec<FieldHeader>,
}

#[derive(Serialize, Deserialize)]
struct FieldHeader {
    grid_name: String,
    blades: usize,
    fundamental_hz: f64,
    orders: Vec<usize>,
    observers: usize,
    truncation_loss: f64,
}

/// JSON header, then every field's harmonics as little-endian f64 (re, im) pairs.
fn encode(solution: &Solution) -> Vec<u8> {
    let c = &solution.config;
    let header = Header {
        id: solution.id.clone(),
        case_name: solution.case_name.clone(),
        model: MODEL_VERSION.into(),
        loads: c.loads.clone(),
        hubs: c.placement.hubs.clone(),
        pitch_attitude_rad: c.placement.pitch_attitude_rad,
        speed_m_s: c.placement.speed_m_s,
        flight_path_angle_rad: c.placement.flight_path_angle_rad,
        bank_angle_rad: c.placement.bank_angle_rad,
        sideslip_rad: c.placement.sideslip_rad,
        roll_attitude_rad: c.placement.roll_attitude_rad,
        density_kg_m3: c.medium.density_kg_m3,
        speed_of_sound_m_s: c.medium.speed_of_sound_m_s,
        trim: solution.trim.clone(),
        rotor_model: solution.rotor_model,
        bpf_harmonics: solution.options.bpf_harmonics,
        samples_per_revolution: solution.options.samples_per_revolution,
        grids: solution
            .grids
            .iter()
            .map(|g| GridHeader {
                spec: g.spec,
                fields: g
                    .fields
                    .iter()
                    .map(|f| FieldHeader {
                        grid_name: f.grid_name.clone(),
                        blades: f.blades,
                        fundamental_hz: f.fundamental_hz,
                        orders: f.orders.clone(),
                        observers: f.observers,
                        truncation_loss: f.truncation_loss,
                    })
                    .collect(),
            })
            .collect(),
    };
    let json = serde_json::to_vec(&header).expect("plain data serialises");
    let mut out = Vec::with_capacity(json.len() + 16);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(json.len() as u64).to_le_bytes());
    out.extend_from_slice(&json);
    for g in &solution.grids {
        for f in &g.fields {
            for h in &f.harmonics {
                out.extend_from_slice(&h.re.to_le_bytes());
                out.extend_from_slice(&h.im.to_le_bytes());
            }
        }
    }
    out
}

/// The solution in `bytes`, of the validated `case` its request names.
fn decode(bytes: &[u8], case: Case) -> Result<Solution, String> {
    let rest = bytes.strip_prefix(MAGIC.as_slice()).ok_or("not a solution file")?;
    let (len, rest) = rest.split_at_checked(8).ok_or("truncated")?;
    let len = u64::from_le_bytes(len.try_into().expect("8 bytes")) as usize;
    let (json, mut data) = rest.split_at_checked(len).ok_or("truncated header")?;
    let h: Header = serde_json::from_slice(json).map_err(|e| e.to_string())?;
    if h.model != MODEL_VERSION {
        return Err(format!("written by model {}", h.model));
    }
    let config = Configuration {
        loads: h.loads,
        placement: Placement {
            hubs: h.hubs,
            pitch_attitude_rad: h.pitch_attitude_rad,
            speed_m_s: h.speed_m_s,
            flight_path_angle_rad: h.flight_path_angle_rad,
            bank_angle_rad: h.bank_angle_rad,
            sideslip_rad: h.sideslip_rad,
            roll_attitude_rad: h.roll_attitude_rad,
        },
        medium: Medium { density_kg_m3: h.density_kg_m3, speed_of_sound_m_s: h.speed_of_sound_m_s },
        propagation: case.propagation,
    };
    let options = FieldOptions { bpf_harmonics: h.bpf_harmonics, samples_per_revolution: h.samples_per_revolution };
    let mut grids = Vec::new();
    for g in h.grids {
        let grid: ObserverGrid = g.spec.build().map_err(|e| e.to_string())?;
        let mut fields = Vec::new();
        for f in g.fields {
            let n = f.observers * f.orders.len();
            let (chunk, tail) = data.split_at_checked(16 * n).ok_or("truncated fields")?;
            data = tail;
            let harmonics = chunk
                .chunks_exact(16)
                .map(|c| {
                    let re = f64::from_le_bytes(c[..8].try_into().expect("8 bytes"));
                    let im = f64::from_le_bytes(c[8..].try_into().expect("8 bytes"));
                    Complex64::new(re, im)
                })
                .collect();
            fields.push(Arc::new(RotorField {
                grid_name: f.grid_name,
                blades: f.blades,
                fundamental_hz: f.fundamental_hz,
                orders: f.orders,
                harmonics,
                observers: f.observers,
                truncation_loss: f.truncation_loss,
            }));
        }
        grids.push(SolvedGrid::from_fields(g.spec, grid, options, fields).map_err(|e| e.to_string())?);
    }
    if !data.is_empty() {
        return Err("trailing bytes".into());
    }
    Ok(Solution {
        id: h.id,
        case_name: h.case_name,
        case,
        config,
        trim: h.trim,
        rotor_model: h.rotor_model,
        options,
        grids,
        sectors: Mutex::default(),
    })
}

// ---- registry ----------------------------------------------------------------------------------

/// Why a solution cannot be had; the HTTP answer of each is in its variant.
#[derive(Debug, thiserror::Error)]
pub enum SolutionError {
    /// No solution has this id (404).
    #[error("solution {0} does not exist")]
    NotFound(String),
    /// The solution's build has not ended (409 with `Retry-After`).
    #[error("solution {0} is still being built")]
    Building(String),
    /// The solution's last build failed (409); the next request that registers it builds again.
    #[error("solution {id} failed: {error}")]
    Failed {
        /// Id of the solution whose build failed (32 hex digits).
        id: String,
        /// Why the build failed, as stored in its row.
        error: String,
    },
    /// The store failed (500).
    #[error(transparent)]
    Store(#[from] StoreError),
    /// Anything else (500): a stored spec that no longer reads or validates, a payload that
    /// cannot be written or removed, a rebuild that failed, a CPU task that panicked.
    #[error("{0}")]
    Internal(String),
}

/// Memory LRU bounded in bytes.
struct Lru {
    entries: lru::LruCache<String, Arc<Solution>>,
    bytes: usize,
    capacity_bytes: usize,
}

impl Lru {
    fn insert(&mut self, solution: Arc<Solution>) {
        let size = solution.bytes();
        if let Some(old) = self.entries.put(solution.id.clone(), solution) {
            self.bytes -= old.bytes();
        }
        self.bytes += size;
        // the entry just inserted stays even when alone it exceeds the bound
        while self.bytes > self.capacity_bytes && self.entries.len() > 1 {
            if let Some((_, evicted)) = self.entries.pop_lru() {
                self.bytes -= evicted.bytes();
            }
        }
        metrics::gauge!("rotorphase_solution_cache_bytes").set(self.bytes as f64);
    }

    fn remove(&mut self, id: &str) {
        if let Some(old) = self.entries.pop(id) {
            self.bytes -= old.bytes();
        }
    }
}

/// Resolves to the outcome of a build once it ends.
type BuildDone = tokio::sync::watch::Receiver<Option<Result<(), String>>>;

/// The solutions the service knows: metadata in the store, payloads in a directory or a bucket,
/// built ones in memory.
pub struct Solutions {
    store: Arc<dyn Store>,
    payloads: Payloads,
    pools: Pools,
    lru: Mutex<Lru>,
    /// Builds in progress, to wait on.
    building: Mutex<HashMap<String, BuildDone>>,
}

impl Solutions {
    /// The registry on `store`, with the payloads in `payloads` and about `capacity_bytes`
    /// [bytes] of solutions in memory (one solution larger than that alone is still kept).
    pub fn new(store: Arc<dyn Store>, payloads: Payloads, pools: Pools, capacity_bytes: usize) -> Solutions {
        Solutions {
            store,
            payloads,
            pools,
            lru: Mutex::new(Lru {
                entries: lru::LruCache::new(NonZeroUsize::new(4096).expect("non-zero")),
                bytes: 0,
                capacity_bytes,
            }),
            building: Mutex::default(),
        }
    }

    /// Registers `spec` and starts its build unless it exists: (row, created).
    pub async fn ensure(self: &Arc<Self>, spec: &SolutionSpec) -> Result<(SolutionRow, bool), SolutionError> {
        let (id, _) = spec.validate().map_err(|e| SolutionError::Internal(e.to_string()))?;
        let request = serde_json::to_string(spec).expect("plain data serialises");
        if let Some(row) = self.store.insert_solution(&id, &spec.case_name, &request).await? {
            self.start_build(id, spec.clone());
            return Ok((row, true));
        }
        let row = self.store.solution(&id).await?.ok_or_else(|| SolutionError::NotFound(id.clone()))?;
        if row.status == SolutionStatus::Failed {
            // a failed build is retried on the next request (the failure may have been transient)
            self.store.set_solution(&id, SolutionStatus::Building, None, None).await?;
            self.start_build(id.clone(), spec.clone());
            let row = self.store.solution(&id).await?.ok_or_else(|| SolutionError::NotFound(id.clone()))?;
            return Ok((row, true));
        }
        Ok((row, false))
    }

    /// At start-up: builds interrupted by a stop are started again.
    pub async fn resume_builds(self: &Arc<Self>) -> Result<usize, SolutionError> {
        let rows = self.store.solutions_building().await?;
        for row in &rows {
            let spec: SolutionSpec = serde_json::from_str(&row.request)
                .map_err(|e| SolutionError::Internal(format!("stored request of {}: {e}", row.id)))?;
            self.start_build(row.id.clone(), spec);
        }
        Ok(rows.len())
    }

    fn start_build(self: &Arc<Self>, id: String, spec: SolutionSpec) {
        let (tx, rx) = tokio::sync::watch::channel(None);
        {
            let mut building = self.building.lock().expect("building lock");
            if building.contains_key(&id) {
                return;
            }
            building.insert(id.clone(), rx);
        }
        let this = self.clone();
        tokio::spawn(async move {
            let outcome = this.build_and_save(&id, &spec).await;
            let status = match &outcome {
                Ok(solution) => {
                    let summary = solution.summary().to_string();
                    this.lru.lock().expect("lru lock").insert(solution.clone());
                    this.store.set_solution(&id, SolutionStatus::Ready, Some(summary), None).await
                }
                Err(e) => {
                    tracing::warn!(solution = %id, error = %e, "solution build failed");
                    this.store.set_solution(&id, SolutionStatus::Failed, None, Some(e.clone())).await
                }
            };
            if let Err(e) = &status {
                tracing::error!(solution = %id, error = %e, "recording a solution build");
            }
            this.building.lock().expect("building lock").remove(&id);
            let _ = tx.send(Some(outcome.map(|_| ()).and(status.map_err(|e| e.to_string()))));
        });
    }

    async fn build_and_save(&self, id: &str, spec: &SolutionSpec) -> Result<Arc<Solution>, String> {
        let started = std::time::Instant::now();
        let solution = self.build_first_wins(id, spec).await?;
        metrics::histogram!("rotorphase_solution_build_seconds").record(started.elapsed().as_secs_f64());
        Ok(Arc::new(solution))
    }

    /// Builds solution `id` and stores its payload unless another process stored one first, in
    /// which case that payload is the one used (a solution is content-addressed and its build
    /// deterministic, so the bytes agree; reading them back keeps every process on one copy).
    async fn build_first_wins(&self, id: &str, spec: &SolutionSpec) -> Result<Solution, String> {
        let (id_owned, spec_owned) = (id.to_string(), spec.clone());
        let (solution, bytes) = self
            .pools
            .builds
            .run(move || -> Result<(Solution, Vec<u8>), String> {
                let solution = build(&id_owned, &spec_owned).map_err(|e| e.to_string())?;
                let bytes = encode(&solution);
                Ok((solution, bytes))
            })
            .await
            .map_err(|e| e.to_string())??;
        let written = self.payloads.put_once(id, bytes).await.map_err(|e| e.to_string())?;
        let solution = if written {
            solution
        } else {
            tracing::info!(solution = %id, "another process stored this payload first; using its copy");
            match self.payloads.get(id).await.map_err(|e| e.to_string())? {
                Some(theirs) => self.decode(spec, theirs).await.unwrap_or(solution),
                None => solution,
            }
        };
        Ok(without_fields(solution))
    }

    /// Decodes a stored payload of `spec` on the load pool.
    async fn decode(&self, spec: &SolutionSpec, bytes: Vec<u8>) -> Result<Solution, String> {
        let spec = spec.clone();
        self.pools
            .loads
            .run(move || {
                let (_, case) = spec.validate().map_err(|e| format!("stored request: {e}"))?;
                decode(&bytes, case)
            })
            .await
            .map_err(|e| e.to_string())?
    }

    /// The built solution `id`: from memory, else from its stored payload, else rebuilt from its
    /// stored spec when the payload is gone or unusable.
    pub async fn get(&self, id: &str) -> Result<Arc<Solution>, SolutionError> {
        if let Some(hit) = self.lru.lock().expect("lru lock").entries.get(id) {
            return Ok(hit.clone());
        }
        let row = self.store.solution(id).await?.ok_or_else(|| SolutionError::NotFound(id.to_string()))?;
        match row.status {
            SolutionStatus::Building => return Err(SolutionError::Building(id.to_string())),
            SolutionStatus::Failed => {
                return Err(SolutionError::Failed { id: id.to_string(), error: row.error.unwrap_or_default() });
            }
            SolutionStatus::Ready => {}
        }
        let spec: SolutionSpec = serde_json::from_str(&row.request)
            .map_err(|e| SolutionError::Internal(format!("stored request of {id}: {e}")))?;
        let internal = |e: String| SolutionError::Internal(e);
        let stored = self.payloads.get(id).await.map_err(|e| internal(e.to_string()))?;
        let present = stored.is_some();
        let decoded = match stored {
            Some(bytes) => self.decode(&spec, bytes).await,
            None => Err("no stored payload".to_string()),
        };
        let solution = match decoded {
            Ok(s) => without_fields(s),
            Err(why) => {
                tracing::warn!(solution = %id, why, "solution payload unusable; rebuilding");
                if present {
                    self.payloads.delete(id).await.map_err(|e| internal(e.to_string()))?;
                }
                self.build_first_wins(id, &spec).await.map_err(internal)?
            }
        };
        let solution = Arc::new(solution);
        self.lru.lock().expect("lru lock").insert(solution.clone());
        Ok(solution)
    }

    /// Waits for a build in progress, then [`Solutions::get`]. A build in another process (an
    /// `api` process building for the job a worker claimed) is followed in the store every half
    /// second until it ends or `give_up` says so (the job was stopped).
    pub async fn wait(&self, id: &str, give_up: impl Fn() -> bool) -> Result<Arc<Solution>, SolutionError> {
        loop {
            let rx = self.building.lock().expect("building lock").get(id).cloned();
            if let Some(mut rx) = rx {
                let _ = rx.wait_for(|s| s.is_some()).await;
            }
            match self.get(id).await {
                Err(SolutionError::Building(_)) if !give_up() => {
                    tokio::time::sleep(std::time::Duration::from_millis(500)).await;
                }
                other => return other,
            }
        }
    }

    /// Removes metadata, stored payload and memory copy.
    pub async fn delete(&self, id: &str) -> Result<bool, SolutionError> {
        let deleted = self.store.delete_solution(id).await?;
        self.lru.lock().expect("lru lock").remove(id);
        self.payloads.delete(id).await.map_err(|e| SolutionError::Internal(e.to_string()))?;
        Ok(deleted)
    }

    /// Whether this process is building solution `id` right now.
    pub fn is_building(&self, id: &str) -> bool {
        self.building.lock().expect("building lock").contains_key(id)
    }
}

/// The solution as kept in memory: the per-grid rotor fields live in the payload only.
fn without_fields(mut solution: Solution) -> Solution {
    for g in &mut solution.grids {
        g.fields.clear();
    }
    solution
}
