//! Routes, their request and response documents, and the OpenAPI description generated from them
//! (`api/openapi.yaml` is this, committed; a test fails when it drifts).

use super::error::{AppError, ErrorClass, Json, Path, Problem, Query};
use super::jobs::{JobSpec, Jobs};
use super::solutions::{SolutionError, SolutionSpec};
use super::store::{Inserted, JobRow, JobState, NewJob, SolutionRow, SolutionStatus, TrialRow};
use super::{AppState, timeout_layer};
use crate::case::{shipped, vehicle::Case, vehicle::CaseKind};
use crate::optim::Method;
use crate::pipeline::{
    self, ConfirmModel, ConfirmProgress, ConfirmSettings, EvaluationDetail, FastRotorModel, GridSpec, Metrics,
    OptimiseReport,
};
use axum::extract::State;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use futures_util::StreamExt;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::convert::Infallible;
use std::time::Duration;
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
use utoipa::{IntoParams, Modify, OpenApi, ToSchema};
use utoipa_axum::{router::OpenApiRouter, routes};

/// Seconds a client should wait before polling a job or a solution being built.
const RETRY_AFTER_S: u64 = 1;
/// Most phase vectors in a request that also asks for maps or spectra.
const MAX_DETAILED_VECTORS: usize = 16;
/// Most observers whose spectra one request may ask for.
const MAX_SPECTRA: usize = 16;
/// Most evaluations of a surrogate job (each infill refits the surrogate).
const MAX_SURROGATE_BUDGET: usize = 500;
/// Most evaluations of any job.
const MAX_BUDGET: usize = 1_000_000;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "rotorphase",
        description = "Tonal noise of multirotors and the rotor phases that steer it: cached solutions, \
                       acoustic evaluations and optimisation jobs. Every error is an RFC 9457 problem document."
    ),
    modifiers(&BearerAuth),
    tags(
        (name = "cases", description = "The shipped case files"),
        (name = "solutions", description = "Cached isolated-rotor solutions and their rotor fields"),
        (name = "jobs", description = "Phase optimisation jobs"),
        (name = "operations", description = "Health, readiness, metrics")
    )
)]
struct ApiDoc;

struct BearerAuth;

impl Modify for BearerAuth {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "bearer",
            SecurityScheme::Http(HttpBuilder::new().scheme(HttpAuthScheme::Bearer).build()),
        );
    }
}

/// The API routes with their OpenAPI description; `timeout` applies to all but event streams.
pub fn router(timeout: Duration) -> OpenApiRouter<AppState> {
    let bounded = OpenApiRouter::with_openapi(ApiDoc::openapi())
        .routes(routes!(healthz))
        .routes(routes!(readyz))
        .routes(routes!(metrics_text))
        .routes(routes!(list_cases))
        .routes(routes!(get_case))
        .routes(routes!(create_solution, list_solutions))
        .routes(routes!(get_solution, delete_solution))
        .routes(routes!(evaluate))
        .routes(routes!(create_job, list_jobs))
        .routes(routes!(get_job, delete_job))
        .routes(routes!(job_trials))
        .routes(routes!(job_result))
        .routes(routes!(cancel_job))
        .layer(timeout_layer(timeout));
    bounded.merge(OpenApiRouter::new().routes(routes!(job_events)))
}

/// The OpenAPI document as JSON.
pub fn openapi_json() -> String {
    router(Duration::from_secs(1)).into_openapi().to_pretty_json().expect("the description serialises")
}

/// The OpenAPI document as YAML, as committed in `api/openapi.yaml`.
pub fn openapi_yaml() -> String {
    router(Duration::from_secs(1)).into_openapi().to_yaml().expect("the description serialises")
}

// ---- documents ---------------------------------------------------------------------------------

#[derive(Debug, Serialize, ToSchema)]
pub struct Health {
    /// `ok`.
    pub status: String,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct CaseSummary {
    pub name: String,
    pub description: String,
    /// `vehicle` (trimmed in level flight) or `rig` (fixed pitch, hover).
    pub kind: String,
    pub rotors: usize,
    pub blades: usize,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct CaseList {
    pub cases: Vec<CaseSummary>,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct CaseDetail {
    #[serde(flatten)]
    pub summary: CaseSummary,
    /// The case file (TOML), units in every key.
    pub toml: String,
}

fn summarise(case: &Case) -> CaseSummary {
    let (kind, rotors) = match &case.kind {
        CaseKind::Vehicle { vehicle, .. } => ("vehicle", vehicle.hubs.len()),
        CaseKind::Rig { hubs, .. } => ("rig", hubs.len()),
    };
    CaseSummary {
        name: case.name.clone(),
        description: case.description.clone(),
        kind: kind.into(),
        rotors,
        blades: case.rotor.blade_count,
    }
}

/// A case by shipped name or inline TOML, with the grids and harmonics to build.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SolutionRequest {
    /// A shipped case (`GET /v1/cases`); give this or `case_toml`.
    pub case: Option<String>,
    /// An inline case file (TOML text); give this or `case`.
    pub case_toml: Option<String>,
    /// Grids to build the rotor fields on, at most one per kind (default: the 5 m ground plane).
    pub grids: Option<Vec<GridSpec>>,
    /// BPF harmonics kept, 1 to 40 (default 20).
    #[schema(minimum = 1, maximum = 40)]
    pub bpf_harmonics: Option<u32>,
    /// Single-rotor solutions the fast model superposes: `bemt` (default; blade elements, seconds
    /// for a build) or `vortex` (every rotor simulated alone with its free wake at the default
    /// vortex options, the thesis' isolated-rotor UPM solutions; a minute or more per build).
    pub rotor_model: Option<FastRotorModel>,
}

impl SolutionRequest {
    fn spec(&self) -> Result<SolutionSpec, AppError> {
        let grids = self.grids.clone().unwrap_or_else(|| vec![GridSpec::GROUND]);
        let harmonics = self.bpf_harmonics.unwrap_or(20) as usize;
        let rotor_model = self.rotor_model.unwrap_or_default();
        match (&self.case, &self.case_toml) {
            (Some(name), None) => SolutionSpec::shipped(name, grids, harmonics, rotor_model).ok_or_else(|| {
                let names: Vec<&str> = shipped::CASES.iter().map(|(n, _)| *n).collect();
                AppError::validation(format!("case `{name}` is not a shipped case ({})", names.join(", ")))
            }),
            (None, Some(toml)) => {
                let case = Case::parse(toml, "case_toml").map_err(|e| AppError::validation(e.to_string()))?;
                Ok(SolutionSpec {
                    case_name: case.name,
                    case_toml: toml.clone(),
                    grids,
                    bpf_harmonics: harmonics,
                    rotor_model,
                })
            }
            _ => Err(AppError::validation("give exactly one of `case` and `case_toml`")),
        }
    }
}

#[derive(Debug, Serialize, ToSchema)]
pub struct SolutionView {
    /// Content hash of the validated case, grids, harmonics and model version.
    pub id: String,
    pub case: String,
    pub status: SolutionStatus,
    /// Trim state, per-rotor loads, grids: once ready.
    #[schema(value_type = Option<Object>)]
    pub summary: Option<serde_json::Value>,
    /// Why the build failed.
    pub error: Option<String>,
    pub created_at_ms: i64,
    pub updated_at_ms: i64,
}

impl SolutionView {
    fn of(row: &SolutionRow) -> SolutionView {
        SolutionView {
            id: row.id.clone(),
            case: row.case_name.clone(),
            status: row.status,
            summary: row.summary.as_deref().and_then(|s| serde_json::from_str(s).ok()),
            error: row.error.clone(),
            created_at_ms: row.created_at_ms,
            updated_at_ms: row.updated_at_ms,
        }
    }
}

#[derive(Debug, Serialize, ToSchema)]
pub struct SolutionList {
    pub solutions: Vec<SolutionView>,
    /// Pass as `page_token` for the next page; absent on the last.
    pub next_page_token: Option<String>,
}

#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
#[serde(deny_unknown_fields)]
pub struct PageParams {
    /// Items per page, 1 to 100 (default 20).
    #[param(minimum = 1, maximum = 100)]
    pub page_size: Option<u32>,
    /// The `next_page_token` of the previous page.
    pub page_token: Option<String>,
}

#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
#[serde(deny_unknown_fields)]
pub struct JobListParams {
    /// Only jobs in this state.
    pub state: Option<JobState>,
    /// Items per page, 1 to 100 (default 20).
    #[param(minimum = 1, maximum = 100)]
    pub page_size: Option<u32>,
    /// The `next_page_token` of the previous page.
    pub page_token: Option<String>,
}

fn page(size: Option<u32>, token: Option<&str>) -> Result<(i64, i64), AppError> {
    let size = size.unwrap_or(20);
    if !(1..=100).contains(&size) {
        return Err(AppError::new(ErrorClass::BadRequest, format!("page_size {size}: expected 1 to 100")));
    }
    let after = match token {
        None => 0,
        Some(t) => {
            t.strip_prefix('p').and_then(|h| i64::from_str_radix(h, 16).ok()).filter(|v| *v >= 0).ok_or_else(|| {
                AppError::new(ErrorClass::BadRequest, format!("page_token `{t}` is not a token this server gave"))
            })?
        }
    };
    Ok((after, size as i64))
}

fn token_after(seq: i64) -> String {
    format!("p{seq:x}")
}

/// Phase vectors to evaluate on one grid of a solution, and what to report.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvaluationRequest {
    /// `ground` or `hemisphere` (default: the solution's first grid).
    pub grid: Option<String>,
    /// `front`, `port`, `starboard` or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M` (default front).
    pub sector: Option<String>,
    /// One or many phase vectors [deg], one value per rotor (rotor 1 is the reference); at most
    /// 1000 per request.
    #[schema(min_items = 1, max_items = 1000)]
    pub phases_deg: Vec<Vec<f64>>,
    /// Also max, min, mean OASPL over the grid, mean dB(A), sound power (closed grids).
    #[serde(default)]
    pub grid_metrics: bool,
    /// Also the OASPL at every observer (at most 16 phase vectors).
    #[serde(default)]
    pub map: bool,
    /// Also the spectra at these observer indices (at most 16 observers and 16 phase vectors).
    #[serde(default)]
    #[schema(max_items = 16)]
    pub spectra_at: Vec<u32>,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct EvaluationResponse {
    pub solution_id: String,
    pub grid: String,
    pub sector: String,
    pub observers: usize,
    pub sector_observers: usize,
    /// Unsynchronised: per observer the incoherent sum of the rotors' mean squares.
    pub baseline_sector_mean_oaspl_db: f64,
    /// Largest share of any rotor's mean square outside the kept harmonics [-].
    pub truncation_loss: f64,
    pub results: Vec<Metrics>,
}

/// An optimisation: the solution (or a case to build it from), the sector, the method and its
/// budget and seed.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct JobRequest {
    /// A solution made before; give this, `case` or `case_toml`.
    pub solution_id: Option<String>,
    /// A shipped case, solved (and cached) first.
    pub case: Option<String>,
    /// An inline case file (TOML text), solved (and cached) first.
    pub case_toml: Option<String>,
    /// With `case`/`case_toml`: the grids of the solution (default: the 5 m ground plane).
    pub grids: Option<Vec<GridSpec>>,
    /// With `case`/`case_toml`: BPF harmonics kept, 1 to 40 (default 20).
    #[schema(minimum = 1, maximum = 40)]
    pub bpf_harmonics: Option<u32>,
    /// With `case`/`case_toml`: the single-rotor model of the solution, `bemt` (default) or
    /// `vortex` (as for `POST /v1/solutions`).
    pub rotor_model: Option<FastRotorModel>,
    /// The grid of the objective, `ground` or `hemisphere` (default: the solution's first grid).
    pub grid: Option<String>,
    /// `front`, `port`, `starboard` or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M` (default front).
    pub sector: Option<String>,
    /// gp (default; a process per observer), gp_scalar (one on the sector mean), rbf, random, de,
    /// exhaustive or multistart.
    pub method: Option<String>,
    /// Most evaluations (default: gp, gp_scalar, rbf 15·(N−1), random/de 1000·(N−1), exhaustive the 2° grid,
    /// multistart 100 000); at most 500 for the surrogates and 1 000 000 otherwise.
    #[schema(minimum = 1, maximum = 1000000)]
    pub budget: Option<u64>,
    /// Seed of every random choice (default 0): the same seed gives the same history.
    #[schema(minimum = 0)]
    pub seed: Option<u64>,
    /// Points per surrogate or random iteration, 1 to 64 (default 1).
    #[schema(minimum = 1, maximum = 64)]
    pub batch: Option<u32>,
    /// Phase-controller error σ [deg]: adds the robustness block.
    pub phase_error_deg: Option<f64>,
    /// Monte Carlo samples of the robustness block, 1 to 100 000 (default 2000).
    #[schema(minimum = 1, maximum = 100000)]
    pub samples: Option<u32>,
    /// Re-evaluate the best phases after the search (default false; `true` alone: the full model
    /// with its default options). Implied by any `confirm_*` field.
    pub confirm: Option<bool>,
    /// `full` (default: the free-wake vortex simulation, all rotors interacting; minutes) or
    /// `direct` (the time-domain FW-H of the same isolated-rotor loads; seconds).
    pub confirm_model: Option<String>,
    /// Revolution budget of the full confirm, 1 to 1000 (default 30); it stops earlier once the
    /// thrust is periodic.
    #[schema(minimum = 1, maximum = 1000)]
    pub confirm_revolutions: Option<u32>,
    /// Rotor turn per time step of the full confirm [deg], at most 45 with 360/step a whole
    /// multiple of the blade count (default 10).
    pub confirm_step_deg: Option<f64>,
    /// Lifting-line elements per blade of the full confirm, 4 to 100 (default 16).
    #[schema(minimum = 4, maximum = 100)]
    pub confirm_sections: Option<u32>,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct JobProgress {
    pub evaluations: i64,
    pub budget: i64,
    /// `search`, or `confirm` while the full confirm runs (then `confirm` tells where it is).
    pub phase: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub confirm: Option<ConfirmProgress>,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct JobBest {
    pub sector_mean_oaspl_db: f64,
    pub phases_deg: Vec<f64>,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct JobView {
    pub id: String,
    pub state: JobState,
    pub solution_id: String,
    pub grid: String,
    pub sector: String,
    pub method: String,
    pub seed: u64,
    pub confirm: bool,
    /// `full` or `direct` when `confirm`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub confirm_model: Option<ConfirmModel>,
    pub progress: JobProgress,
    /// Best so far.
    pub best: Option<JobBest>,
    /// Why the job failed.
    pub error: Option<String>,
    /// Starts by a worker; above 1 after a resume.
    pub attempts: i64,
    pub created_at_ms: i64,
    pub updated_at_ms: i64,
}

impl JobView {
    /// The stored job, with the live progress of its confirm from `jobs`.
    fn of(row: &JobRow, jobs: &Jobs) -> Result<JobView, AppError> {
        let spec: JobSpec = serde_json::from_str(&row.request).map_err(AppError::internal)?;
        let best = match (row.best_value_db, &row.best_phases_deg) {
            (Some(v), Some(p)) => Some(JobBest {
                sector_mean_oaspl_db: v,
                phases_deg: serde_json::from_str(p).map_err(AppError::internal)?,
            }),
            _ => None,
        };
        let confirm_model = spec.confirm_settings().map(|c| c.model);
        Ok(JobView {
            id: row.id.clone(),
            state: row.state,
            solution_id: row.solution_id.clone(),
            grid: spec.grid,
            sector: spec.sector,
            method: spec.method,
            seed: spec.seed,
            confirm: spec.confirm,
            confirm_model,
            progress: {
                let confirm = jobs.confirm_progress(&row.id);
                let phase = if confirm.is_some() { "confirm" } else { "search" };
                JobProgress { evaluations: row.evaluations, budget: row.budget, phase, confirm }
            },
            best,
            error: row.error.clone(),
            attempts: row.attempts,
            created_at_ms: row.created_at_ms,
            updated_at_ms: row.updated_at_ms,
        })
    }
}

#[derive(Debug, Serialize, ToSchema)]
pub struct JobList {
    pub jobs: Vec<JobView>,
    /// Pass as `page_token` for the next page; absent on the last.
    pub next_page_token: Option<String>,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct TrialView {
    pub evaluation: i64,
    pub iteration: i64,
    /// The full phase vector, rotor 1 = 0 [deg].
    pub phases_deg: Vec<f64>,
    /// Sector mean OASPL; null when the evaluation failed.
    pub value_db: Option<f64>,
    pub error: Option<String>,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct TrialPage {
    pub job_id: String,
    pub trials: Vec<TrialView>,
    /// Pass as `after` for the next trials.
    pub next_after: i64,
    pub state: JobState,
}

#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
#[serde(deny_unknown_fields)]
pub struct TrialParams {
    /// Only trials with a larger evaluation number (default 0).
    #[param(minimum = 0)]
    pub after: Option<i64>,
    /// Most trials returned, 1 to 10 000 (default 1000).
    #[param(minimum = 1, maximum = 10000)]
    pub limit: Option<u32>,
}

fn trial_view(row: TrialRow) -> Result<TrialView, AppError> {
    Ok(TrialView {
        evaluation: row.evaluation,
        iteration: row.iteration,
        phases_deg: serde_json::from_str(&row.phases_deg).map_err(AppError::internal)?,
        value_db: row.value_db,
        error: row.error,
    })
}

// ---- helpers -----------------------------------------------------------------------------------

fn location(path: String) -> [(header::HeaderName, HeaderValue); 2] {
    [
        (header::LOCATION, HeaderValue::from_str(&path).expect("ids are ASCII")),
        (header::RETRY_AFTER, HeaderValue::from(RETRY_AFTER_S)),
    ]
}

fn solution_error(e: SolutionError) -> AppError {
    match e {
        SolutionError::NotFound(id) => AppError::not_found(format!("solution {id}")),
        SolutionError::Building(id) => {
            AppError::conflict(format!("solution {id} is still being built")).retry_after(RETRY_AFTER_S)
        }
        SolutionError::Failed { id, error } => AppError::conflict(format!("solution {id} failed: {error}")),
        SolutionError::Store(e) => AppError::internal(e),
        SolutionError::Internal(e) => AppError::internal(e),
    }
}

fn pipeline_error(e: pipeline::PipelineError) -> AppError {
    if e.is_bad_input() { AppError::validation(e.to_string()) } else { AppError::internal(e) }
}

async fn job_row(state: &AppState, id: &str) -> Result<JobRow, AppError> {
    state.store.job(id).await?.ok_or_else(|| AppError::not_found(format!("job {id}")))
}

/// Changes with the stored row and with each revolution of a running full confirm (not stored).
fn etag(row: &JobRow, jobs: &Jobs) -> String {
    match jobs.confirm_progress(&row.id) {
        Some(p) => format!("\"{}-{}-r{}\"", row.id, row.version, p.revolution),
        None => format!("\"{}-{}\"", row.id, row.version),
    }
}

// ---- operations --------------------------------------------------------------------------------

/// Liveness: the process answers.
#[utoipa::path(get, path = "/healthz", tag = "operations", responses((status = 200, body = Health)))]
async fn healthz() -> Json<Health> {
    Json(Health { status: "ok".into() })
}

/// Readiness: the store answers and its migrations are applied.
#[utoipa::path(get, path = "/readyz", tag = "operations", responses(
    (status = 200, body = Health),
    (status = 503, description = "Store unreachable or not migrated", body = Problem, content_type = "application/problem+json"),
))]
async fn readyz(State(state): State<AppState>) -> Result<Json<Health>, AppError> {
    state.store.ready().await.map_err(|e| AppError::new(ErrorClass::Unavailable, e.to_string()))?;
    Ok(Json(Health { status: "ok".into() }))
}

/// Prometheus metrics (text exposition format).
#[utoipa::path(get, path = "/metrics", tag = "operations", responses(
    (status = 200, description = "Metrics", body = String, content_type = "text/plain"),
))]
async fn metrics_text(State(state): State<AppState>) -> impl IntoResponse {
    ([(header::CONTENT_TYPE, HeaderValue::from_static("text/plain; version=0.0.4"))], state.metrics.render())
}

// ---- cases -------------------------------------------------------------------------------------

/// The shipped cases.
#[utoipa::path(get, path = "/v1/cases", tag = "cases", responses((status = 200, body = CaseList)))]
async fn list_cases() -> Result<Json<CaseList>, AppError> {
    let cases = shipped::CASES
        .iter()
        .map(|(name, _)| shipped::case(name).expect("listed").map(|c| summarise(&c)).map_err(AppError::internal))
        .collect::<Result<_, _>>()?;
    Ok(Json(CaseList { cases }))
}

/// One shipped case with its TOML text.
#[utoipa::path(get, path = "/v1/cases/{name}", tag = "cases",
    params(("name" = String, Path, description = "Shipped case name, e.g. quad_forward")),
    responses(
        (status = 200, body = CaseDetail),
        (status = 400, description = "Malformed path", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such case", body = Problem, content_type = "application/problem+json"),
    ))]
async fn get_case(Path(name): Path<String>) -> Result<Json<CaseDetail>, AppError> {
    let (n, text) =
        shipped::CASES.iter().find(|(n, _)| *n == name).ok_or_else(|| AppError::not_found(format!("case {name}")))?;
    let case = shipped::case(n).expect("listed").map_err(AppError::internal)?;
    Ok(Json(CaseDetail { summary: summarise(&case), toml: text.to_string() }))
}

// ---- solutions ---------------------------------------------------------------------------------

/// Trims the case and builds its isolated-rotor solutions and rotor fields: 200 with the cached
/// solution when it exists, else 202 and its `Location` (poll it until `ready`).
#[utoipa::path(post, path = "/v1/solutions", tag = "solutions", request_body = SolutionRequest,
    security(("bearer" = [])),
    responses(
        (status = 200, description = "The solution exists", body = SolutionView),
        (status = 202, description = "Being built", body = SolutionView,
            headers(("Location" = String, description = "The solution"), ("Retry-After" = u64, description = "Seconds"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 401, description = "Missing or wrong bearer token", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid case, grid or harmonics", body = Problem, content_type = "application/problem+json"),
    ))]
async fn create_solution(
    State(state): State<AppState>,
    Json(request): Json<SolutionRequest>,
) -> Result<Response, AppError> {
    let spec = request.spec()?;
    spec.validate().map_err(pipeline_error)?;
    let (row, _) = state.solutions.ensure(&spec).await.map_err(solution_error)?;
    let view = SolutionView::of(&row);
    if row.status == SolutionStatus::Ready {
        return Ok((StatusCode::OK, Json(view)).into_response());
    }
    Ok((StatusCode::ACCEPTED, location(format!("/v1/solutions/{}", row.id)), Json(view)).into_response())
}

/// The solutions, oldest first.
#[utoipa::path(get, path = "/v1/solutions", tag = "solutions", params(PageParams),
    responses(
        (status = 200, body = SolutionList),
        (status = 400, description = "Bad page_size or page_token", body = Problem, content_type = "application/problem+json"),
    ))]
async fn list_solutions(
    State(state): State<AppState>,
    Query(params): Query<PageParams>,
) -> Result<Json<SolutionList>, AppError> {
    let (after, size) = page(params.page_size, params.page_token.as_deref())?;
    let rows = state.store.solutions(after, size + 1).await?;
    let more = rows.len() as i64 > size;
    let rows = &rows[..rows.len().min(size as usize)];
    Ok(Json(SolutionList {
        solutions: rows.iter().map(SolutionView::of).collect(),
        next_page_token: rows.last().filter(|_| more).map(|r| token_after(r.seq)),
    }))
}

/// One solution: status, trim state, per-rotor loads, grids.
#[utoipa::path(get, path = "/v1/solutions/{id}", tag = "solutions",
    params(("id" = String, Path, description = "Solution id")),
    responses(
        (status = 200, body = SolutionView),
        (status = 400, description = "Malformed path", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such solution", body = Problem, content_type = "application/problem+json"),
    ))]
async fn get_solution(State(state): State<AppState>, Path(id): Path<String>) -> Result<Json<SolutionView>, AppError> {
    let row = state.store.solution(&id).await?.ok_or_else(|| AppError::not_found(format!("solution {id}")))?;
    Ok(Json(SolutionView::of(&row)))
}

/// Deletes a solution and its cache; refused while it is built or used by a live job.
#[utoipa::path(delete, path = "/v1/solutions/{id}", tag = "solutions",
    params(("id" = String, Path, description = "Solution id")),
    security(("bearer" = [])),
    responses(
        (status = 204, description = "Deleted"),
        (status = 400, description = "Malformed path", body = Problem, content_type = "application/problem+json"),
        (status = 401, description = "Missing or wrong bearer token", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such solution", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "Being built or used by a live job", body = Problem, content_type = "application/problem+json"),
    ))]
async fn delete_solution(State(state): State<AppState>, Path(id): Path<String>) -> Result<StatusCode, AppError> {
    let row = state.store.solution(&id).await?.ok_or_else(|| AppError::not_found(format!("solution {id}")))?;
    if row.status == SolutionStatus::Building || state.solutions.is_building(&id) {
        return Err(AppError::conflict(format!("solution {id} is being built")));
    }
    let live = state.store.live_jobs_of(&id).await?;
    if live > 0 {
        return Err(AppError::conflict(format!("solution {id} is used by {live} queued or running job(s)")));
    }
    state.solutions.delete(&id).await.map_err(solution_error)?;
    Ok(StatusCode::NO_CONTENT)
}

/// Metrics of one or many phase vectors by phase superposition (synchronous).
#[utoipa::path(post, path = "/v1/solutions/{id}/evaluations", tag = "solutions",
    params(("id" = String, Path, description = "Solution id")),
    request_body = EvaluationRequest,
    responses(
        (status = 200, body = EvaluationResponse),
        (status = 400, description = "Malformed JSON or path", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such solution", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The solution is being built or failed", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Bad grid, sector, phase vectors or limits", body = Problem, content_type = "application/problem+json"),
    ))]
async fn evaluate(
    State(state): State<AppState>,
    Path(id): Path<String>,
    Json(request): Json<EvaluationRequest>,
) -> Result<Json<EvaluationResponse>, AppError> {
    let vectors = request.phases_deg.len();
    if vectors == 0 || vectors > state.limits.max_phase_vectors {
        return Err(AppError::validation(format!(
            "phases_deg: {vectors} phase vectors, expected 1 to {}",
            state.limits.max_phase_vectors
        )));
    }
    let detailed = request.map || !request.spectra_at.is_empty();
    if detailed && vectors > MAX_DETAILED_VECTORS {
        return Err(AppError::validation(format!(
            "map and spectra_at: at most {MAX_DETAILED_VECTORS} phase vectors, {vectors} given"
        )));
    }
    if request.spectra_at.len() > MAX_SPECTRA {
        return Err(AppError::validation(format!("spectra_at: at most {MAX_SPECTRA} observers")));
    }
    let solution = state.solutions.get(&id).await.map_err(solution_error)?;
    let grid_name = request.grid.clone().unwrap_or_else(|| solution.grids[0].spec.name().to_string());
    let sector_name = request.sector.clone().unwrap_or_else(|| "front".into());
    let sector = pipeline::parse_sector(&sector_name).map_err(pipeline_error)?;
    let rotors = solution.config.rotors();
    if let Some(bad) = request.phases_deg.iter().find(|p| p.len() != rotors || p.iter().any(|v| !v.is_finite())) {
        return Err(AppError::validation(format!(
            "phases_deg: every vector needs {rotors} finite phases, one has {}",
            bad.len()
        )));
    }
    let phases: Vec<Vec<f64>> = request.phases_deg.iter().map(|p| p.iter().map(|d| d.to_radians()).collect()).collect();
    let detail = EvaluationDetail {
        grid_metrics: request.grid_metrics,
        map: request.map,
        spectra_at: request.spectra_at.iter().map(|&i| i as usize).collect(),
    };
    let response = state
        .cpu
        .run(move || -> Result<EvaluationResponse, pipeline::PipelineError> {
            let grid = solution.grid(&grid_name).ok_or_else(|| {
                let names: Vec<&str> = solution.grids.iter().map(|g| g.spec.name()).collect();
                pipeline::PipelineError::Invalid(format!("grid `{grid_name}`: this solution has {}", names.join(", ")))
            })?;
            let (in_sector, sector_observers) = solution.sector(grid, &sector_name, &sector)?;
            let results = pipeline::evaluate(grid, &solution.config, &in_sector, &phases, &detail)?;
            metrics::counter!("rotorphase_phase_vectors_evaluated_total").increment(results.len() as u64);
            Ok(EvaluationResponse {
                solution_id: solution.id.clone(),
                grid: grid_name,
                sector: sector_name,
                observers: grid.grid.len(),
                sector_observers,
                baseline_sector_mean_oaspl_db: in_sector.baseline_mean_level_db(),
                truncation_loss: grid.evaluator.truncation_loss(),
                results,
            })
        })
        .await
        .map_err(AppError::internal)?
        .map_err(pipeline_error)?;
    Ok(Json(response))
}

// ---- jobs --------------------------------------------------------------------------------------

fn bad(detail: String) -> AppError {
    AppError::validation(detail)
}

/// Validates a job request into its stored form and the solution it needs.
async fn job_spec(state: &AppState, request: &JobRequest) -> Result<(JobSpec, usize), AppError> {
    let given = [request.solution_id.is_some(), request.case.is_some(), request.case_toml.is_some()];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(bad("give exactly one of `solution_id`, `case` and `case_toml`".into()));
    }
    let solution_spec = match &request.solution_id {
        Some(id) => {
            if request.grids.is_some() || request.bpf_harmonics.is_some() || request.rotor_model.is_some() {
                return Err(bad(
                    "`grids`, `bpf_harmonics` and `rotor_model` go with `case`/`case_toml`, not `solution_id`".into(),
                ));
            }
            let row = state.store.solution(id).await?.ok_or_else(|| bad(format!("solution {id} does not exist")))?;
            serde_json::from_str::<SolutionSpec>(&row.request).map_err(AppError::internal)?
        }
        None => SolutionRequest {
            case: request.case.clone(),
            case_toml: request.case_toml.clone(),
            grids: request.grids.clone(),
            bpf_harmonics: request.bpf_harmonics,
            rotor_model: request.rotor_model,
        }
        .spec()?,
    };
    let (solution_id, case) = solution_spec.validate().map_err(pipeline_error)?;
    let grid = request.grid.clone().unwrap_or_else(|| solution_spec.grids[0].name().to_string());
    if !solution_spec.grids.iter().any(|g| g.name() == grid) {
        return Err(bad(format!("grid `{grid}`: the solution has no such grid")));
    }
    let sector = request.sector.clone().unwrap_or_else(|| "front".into());
    pipeline::parse_sector(&sector).map_err(pipeline_error)?;
    let rotors = summarise(&case).rotors;
    if rotors < 2 {
        return Err(bad(format!("case {}: one rotor, no relative phase to optimise", case.name)));
    }
    let spec = JobSpec {
        solution_id,
        grid,
        sector,
        method: request.method.clone().unwrap_or_else(|| "gp".into()),
        budget: request.budget.map(|b| b as usize),
        seed: request.seed.unwrap_or(0),
        batch: request.batch.unwrap_or(1) as usize,
        phase_error_deg: request.phase_error_deg,
        samples: request.samples.unwrap_or(2000) as usize,
        confirm: false,
        confirm_settings: None,
    };
    let spec = JobSpec { confirm_settings: confirm_settings(request)?, ..spec };
    let spec = JobSpec { confirm: spec.confirm_settings.is_some(), ..spec };
    let settings = spec.settings().map_err(pipeline_error)?;
    if let Some(c) = &settings.confirm {
        c.validate(summarise(&case).blades).map_err(pipeline_error)?;
    }
    let budget = settings.budget_for(rotors - 1);
    let limit = if matches!(settings.method, Method::Gp | Method::Rbf) { MAX_SURROGATE_BUDGET } else { MAX_BUDGET };
    if budget == 0 || budget > limit {
        return Err(bad(format!("budget {budget}: expected 1 to {limit} for {}", settings.method.name())));
    }
    if !(1..=64).contains(&spec.batch) {
        return Err(bad(format!("batch {}: expected 1 to 64", spec.batch)));
    }
    if !(1..=100_000).contains(&spec.samples) {
        return Err(bad(format!("samples {}: expected 1 to 100000", spec.samples)));
    }
    if let Some(s) = spec.phase_error_deg.filter(|s| !(s.is_finite() && *s >= 0.0 && *s <= 180.0)) {
        return Err(bad(format!("phase_error_deg {s}: expected 0 to 180")));
    }
    if request.solution_id.is_none() {
        state.solutions.ensure(&solution_spec).await.map_err(solution_error)?;
    }
    Ok((spec, budget))
}

/// The confirm step of a request: `confirm: true` alone is the full model with its defaults; any
/// `confirm_*` field implies `confirm`, and contradicts `confirm: false`.
fn confirm_settings(request: &JobRequest) -> Result<Option<ConfirmSettings>, AppError> {
    let options_given = request.confirm_model.is_some()
        || request.confirm_revolutions.is_some()
        || request.confirm_step_deg.is_some()
        || request.confirm_sections.is_some();
    match request.confirm {
        Some(false) if options_given => return Err(bad("confirm_* fields given with `confirm: false`".into())),
        Some(false) => return Ok(None),
        None if !options_given => return Ok(None),
        _ => {}
    }
    let defaults = ConfirmSettings::default();
    let model = match &request.confirm_model {
        None => defaults.model,
        Some(m) => {
            ConfirmModel::parse(m).ok_or_else(|| bad(format!("confirm_model `{m}`: expected full or direct")))?
        }
    };
    Ok(Some(ConfirmSettings {
        model,
        revolutions: request.confirm_revolutions.map_or(defaults.revolutions, |r| r as usize),
        step_deg: request.confirm_step_deg.unwrap_or(defaults.step_deg),
        sections: request.confirm_sections.map_or(defaults.sections, |s| s as usize),
    }))
}

fn random_id() -> String {
    let bytes: [u8; 16] = rand::random();
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Submits an optimisation: 202 with its `Location`. With an `Idempotency-Key`, the same key and
/// body give the same job; the same key with another body is refused (422).
#[utoipa::path(post, path = "/v1/jobs", tag = "jobs", request_body = JobRequest,
    params(("Idempotency-Key" = Option<String>, Header, description = "Makes retries safe: same key and body, same job")),
    security(("bearer" = [])),
    responses(
        (status = 202, description = "Queued (or the job of this idempotency key)", body = JobView,
            headers(("Location" = String, description = "The job"), ("Retry-After" = u64, description = "Seconds"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 401, description = "Missing or wrong bearer token", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid request, or an idempotency key reused with another body", body = Problem, content_type = "application/problem+json"),
        (status = 429, description = "The queue is full", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u64, description = "Seconds"))),
    ))]
async fn create_job(
    State(state): State<AppState>,
    headers: HeaderMap,
    Json(request): Json<JobRequest>,
) -> Result<Response, AppError> {
    let key = match headers.get("idempotency-key") {
        None => None,
        Some(v) => {
            let k = v.to_str().map_err(|_| bad("Idempotency-Key: not visible ASCII".into()))?;
            if k.is_empty() || k.len() > 200 {
                return Err(bad("Idempotency-Key: 1 to 200 characters".into()));
            }
            Some(k.to_string())
        }
    };
    let canonical = serde_json::to_string(&request).expect("plain data serialises");
    let request_hash: String = Sha256::digest(canonical.as_bytes()).iter().map(|b| format!("{b:02x}")).collect();
    let existing = |row: JobRow| -> Result<Response, AppError> {
        if row.request_hash != request_hash {
            return Err(bad("Idempotency-Key was used before with another request body".into()));
        }
        Ok((StatusCode::ACCEPTED, location(format!("/v1/jobs/{}", row.id)), Json(JobView::of(&row, &state.jobs)?))
            .into_response())
    };
    if let Some(k) = &key
        && let Some(row) = state.store.job_by_key(k).await?
    {
        return existing(row);
    }
    let (spec, budget) = job_spec(&state, &request).await?;
    let queued = state.store.count_jobs(&[JobState::Queued]).await?;
    if queued >= state.limits.max_queued_jobs as i64 {
        return Err(AppError::new(
            ErrorClass::QueueFull,
            format!("{queued} jobs are queued (the limit is {}); retry later", state.limits.max_queued_jobs),
        )
        .retry_after(5));
    }
    let new = NewJob {
        id: random_id(),
        idempotency_key: key,
        request_hash: request_hash.clone(),
        request: serde_json::to_string(&spec).expect("plain data serialises"),
        solution_id: spec.solution_id.clone(),
        budget: budget as i64,
    };
    match state.store.insert_job(new).await? {
        Inserted::New(row) => {
            metrics::counter!("rotorphase_jobs_submitted_total").increment(1);
            state.jobs.wake();
            Ok((StatusCode::ACCEPTED, location(format!("/v1/jobs/{}", row.id)), Json(JobView::of(&row, &state.jobs)?))
                .into_response())
        }
        Inserted::Existing(row) => existing(row),
    }
}

/// The jobs, oldest first, optionally in one state.
#[utoipa::path(get, path = "/v1/jobs", tag = "jobs", params(JobListParams),
    responses(
        (status = 200, body = JobList),
        (status = 400, description = "Bad state, page_size or page_token", body = Problem, content_type = "application/problem+json"),
    ))]
async fn list_jobs(
    State(state): State<AppState>,
    Query(params): Query<JobListParams>,
) -> Result<Json<JobList>, AppError> {
    let (after, size) = page(params.page_size, params.page_token.as_deref())?;
    let rows = state.store.jobs(params.state, after, size + 1).await?;
    let more = rows.len() as i64 > size;
    let rows = &rows[..rows.len().min(size as usize)];
    Ok(Json(JobList {
        jobs: rows.iter().map(|r| JobView::of(r, &state.jobs)).collect::<Result<_, _>>()?,
        next_page_token: rows.last().filter(|_| more).map(|r| token_after(r.seq)),
    }))
}

/// State, progress (evaluations done and budget) and best so far; `ETag` for conditional polls.
#[utoipa::path(get, path = "/v1/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "Job id"),
           ("If-None-Match" = Option<String>, Header, description = "An ETag of this job: 304 while unchanged")),
    responses(
        (status = 200, body = JobView, headers(("ETag" = String, description = "Changes with every change of the job"))),
        (status = 304, description = "Unchanged since the given ETag"),
        (status = 400, description = "Malformed path", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
    ))]
async fn get_job(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
) -> Result<Response, AppError> {
    let row = job_row(&state, &id).await?;
    let tag = etag(&row, &state.jobs);
    let tag_value = HeaderValue::from_str(&tag).expect("ids are ASCII");
    let matches = headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.split(',').any(|t| t.trim() == tag || t.trim() == "*"));
    if matches {
        return Ok((StatusCode::NOT_MODIFIED, [(header::ETAG, tag_value)]).into_response());
    }
    Ok(([(header::ETAG, tag_value)], Json(JobView::of(&row, &state.jobs)?)).into_response())
}

/// Deletes a finished job with its trials and result.
#[utoipa::path(delete, path = "/v1/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "Job id")),
    security(("bearer" = [])),
    responses(
        (status = 204, description = "Deleted"),
        (status = 400, description = "Malformed path", body = Problem, content_type = "application/problem+json"),
        (status = 401, description = "Missing or wrong bearer token", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job is not finished", body = Problem, content_type = "application/problem+json"),
    ))]
async fn delete_job(State(state): State<AppState>, Path(id): Path<String>) -> Result<StatusCode, AppError> {
    let row = job_row(&state, &id).await?;
    if !state.store.delete_job(&id).await? {
        return Err(AppError::conflict(format!("job {id} is {}: cancel it first", row.state.as_str())));
    }
    state.jobs.notify(&id);
    Ok(StatusCode::NO_CONTENT)
}

/// Trials after evaluation `after`, in order (incremental polling for dashboards).
#[utoipa::path(get, path = "/v1/jobs/{id}/trials", tag = "jobs",
    params(("id" = String, Path, description = "Job id"), TrialParams),
    responses(
        (status = 200, body = TrialPage),
        (status = 400, description = "Malformed path or query", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
    ))]
async fn job_trials(
    State(state): State<AppState>,
    Path(id): Path<String>,
    Query(params): Query<TrialParams>,
) -> Result<Json<TrialPage>, AppError> {
    let after = params.after.unwrap_or(0);
    let limit = params.limit.unwrap_or(1000);
    if after < 0 || !(1..=10_000).contains(&limit) {
        return Err(AppError::new(ErrorClass::BadRequest, "after ≥ 0 and limit 1 to 10000"));
    }
    let row = job_row(&state, &id).await?;
    let trials = state.store.trials(&id, after, limit as i64).await?;
    let next_after = trials.last().map_or(after, |t| t.evaluation);
    Ok(Json(TrialPage {
        job_id: id,
        trials: trials.into_iter().map(trial_view).collect::<Result<_, _>>()?,
        next_after,
        state: row.state,
    }))
}

/// The result of a succeeded (or cancelled) job: best phases, fast and confirmed values, history.
#[utoipa::path(get, path = "/v1/jobs/{id}/result", tag = "jobs",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, body = OptimiseReport),
        (status = 400, description = "Malformed path", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "Not finished, failed, or cancelled before any evaluation", body = Problem, content_type = "application/problem+json"),
    ))]
async fn job_result(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, AppError> {
    let row = job_row(&state, &id).await?;
    match (&row.result, row.state) {
        (Some(result), _) => {
            Ok(([(header::CONTENT_TYPE, HeaderValue::from_static("application/json"))], result.clone()).into_response())
        }
        (None, JobState::Failed) => {
            Err(AppError::conflict(format!("job {id} failed: {}", row.error.unwrap_or_default())))
        }
        (None, s) if s.is_final() => Err(AppError::conflict(format!("job {id} was {} without a result", s.as_str()))),
        (None, s) => {
            Err(AppError::conflict(format!("job {id} is {}: no result yet", s.as_str())).retry_after(RETRY_AFTER_S))
        }
    }
}

/// Cancels a job: a queued job at once (200), a running one after its current batch (202,
/// `cancelling`, then `cancelled` with the best so far as its result).
#[utoipa::path(post, path = "/v1/jobs/{id}/cancel", tag = "jobs",
    params(("id" = String, Path, description = "Job id")),
    security(("bearer" = [])),
    responses(
        (status = 200, description = "Cancelled", body = JobView),
        (status = 202, description = "Cancelling", body = JobView),
        (status = 400, description = "Malformed path", body = Problem, content_type = "application/problem+json"),
        (status = 401, description = "Missing or wrong bearer token", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has finished", body = Problem, content_type = "application/problem+json"),
    ))]
async fn cancel_job(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, AppError> {
    loop {
        let row = job_row(&state, &id).await?;
        let moved = match row.state {
            JobState::Queued => state.store.transition(&id, &[JobState::Queued], JobState::Cancelled, true).await?,
            JobState::Running => state.store.transition(&id, &[JobState::Running], JobState::Cancelling, true).await?,
            JobState::Cancelling => true,
            s => return Err(AppError::conflict(format!("job {id} has finished ({})", s.as_str()))),
        };
        if moved {
            state.jobs.cancel(&id);
            let now = job_row(&state, &id).await?;
            let status = if now.state == JobState::Cancelled { StatusCode::OK } else { StatusCode::ACCEPTED };
            return Ok((status, Json(JobView::of(&now, &state.jobs)?)).into_response());
        }
        // the state changed between the read and the update (claimed or finished): look again
    }
}

/// Server-sent events: `job` with the job's state document on every change; the stream ends when
/// the job is final or the server stops.
#[utoipa::path(get, path = "/v1/jobs/{id}/events", tag = "jobs",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "An event stream of JobView documents", content_type = "text/event-stream", body = String),
        (status = 400, description = "Malformed path", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
    ))]
async fn job_events(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, AppError> {
    job_row(&state, &id).await?;
    let changes = tokio_stream::wrappers::BroadcastStream::new(state.jobs.subscribe());
    let mut shutdown = state.jobs.shutdown_signal();
    let stopped = async move {
        let _ = shutdown.wait_for(|s| *s).await;
    };
    // the current state first, then one event per change of this job
    let wanted = id.clone();
    let ticks = futures_util::stream::once(async {}).chain(changes.filter_map(move |c| {
        let hit = matches!(&c, Ok(c) if c.0 == wanted) || c.is_err();
        async move { hit.then_some(()) }
    }));
    let stream =
        futures_util::stream::unfold((ticks.boxed(), state, id, false), |(mut ticks, state, id, done)| async move {
            if done {
                return None;
            }
            ticks.next().await?;
            let row = state.store.job(&id).await.ok().flatten()?;
            let last = row.state.is_final();
            let event = match JobView::of(&row, &state.jobs) {
                Ok(view) => Event::default().event("job").json_data(&view).ok()?,
                Err(_) => return None,
            };
            Some((Ok::<_, Infallible>(event), (ticks, state, id, last)))
        })
        .take_until(stopped);
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()).into_response())
}
