//! Routes, their request and response documents, and the OpenAPI description generated from them
//! (`api/openapi.yaml` is this, committed; a test fails when it drifts).

use super::error::{AppError, ErrorClass, Json, Path, Problem, Query};
use super::jobs::{FlyoverJobSpec, JobSpec, Jobs, StoredSpec};
use super::solutions::{SolutionError, SolutionSpec};
use super::store::{Inserted, JobRow, JobState, NewJob, SolutionRow, SolutionStatus, TrialRow};
use super::{AppState, timeout_layer};
use crate::case::{shipped, vehicle::Case, vehicle::CaseKind};
use crate::pipeline::flyover::FlyoverRequest;
use crate::pipeline::listen::ListenRequest;
use crate::pipeline::request::{
    EvaluateRequest, InputError, Layout, OptimiseRequest, SolutionOptions, Unknown, deny_unknown, integer,
};
use crate::pipeline::{self, ConfirmModel, ConfirmProgress, EvaluationReport, OptimiseReport};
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

mod cases;
mod evaluations;
mod jobs;
mod operations;
mod solutions;
mod studies;

use cases::*;
use evaluations::*;
use jobs::*;
use operations::*;
use solutions::*;
use studies::*;

/// Seconds a client should wait before polling a job or a solution being built.
const RETRY_AFTER_S: u64 = 1;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "rotorphase",
        description = "Tonal noise of multirotors and the rotor phases that steer it: cached solutions, \
                       acoustic evaluations and optimisation jobs. Every error is an RFC 9457 problem document."
    ),
    components(schemas(Problem)),
    modifiers(&BearerAuth),
    tags(
        (name = "cases", description = "The shipped case files"),
        (name = "solutions", description = "Cached isolated-rotor solutions and their rotor fields"),
        (name = "jobs", description = "Phase optimisation jobs"),
        (name = "studies", description = "Lists and products of jobs, fanned out one job per point"),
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
        .routes(routes!(get_grid))
        .routes(routes!(evaluate))
        .routes(routes!(create_job, list_jobs))
        .routes(routes!(create_flyover))
        .routes(routes!(listen))
        .routes(routes!(get_job, delete_job))
        .routes(routes!(job_trials))
        .routes(routes!(job_result))
        .routes(routes!(cancel_job))
        .routes(routes!(create_study))
        .routes(routes!(get_study))
        .routes(routes!(study_results))
        .layer(timeout_layer(timeout));
    bounded.merge(OpenApiRouter::new().routes(routes!(job_events)))
}

/// The OpenAPI document as JSON.
pub fn openapi_json() -> String {
    serde_json::to_string_pretty(&described()).expect("the description serialises")
}

/// The OpenAPI document as YAML, as committed in `api/openapi.yaml`.
pub fn openapi_yaml() -> String {
    yaml_serde::to_string(&described()).expect("the description serialises")
}

/// The routes' description with the request documents that flatten others written out as the
/// server reads them: one object of all their fields, no others (serde's `flatten` cannot deny
/// unknown fields, so the handlers refuse them), and exactly one source of the solution. It stays
/// JSON: utoipa's schema types cannot hold an object with a `oneOf` beside its properties.
fn described() -> serde_json::Value {
    let openapi = router(Duration::from_secs(1)).into_openapi();
    let mut doc = serde_json::to_value(&openapi).expect("the description serialises");
    let shipped: Vec<&str> = shipped::CASES.iter().map(|(n, _)| *n).collect();
    let schemas = doc["components"]["schemas"].as_object_mut().expect("components");
    for (name, sources) in [
        ("SolutionRequest", &["case", "case_toml"][..]),
        ("JobRequest", &["solution_id", "case", "case_toml"]),
        ("FlyoverJobRequest", &["solution_id", "case", "case_toml"]),
    ] {
        let flat = flattened(schemas, name, sources, &shipped);
        schemas.insert(name.to_string(), flat);
    }
    let paths = doc["paths"].as_object_mut().expect("paths");
    for (path, item) in paths.iter_mut() {
        for operation in item.as_object_mut().expect("a path item").values_mut() {
            shared_problems(path, operation);
        }
    }
    doc
}

/// Gives `operation` (at `path`) the problem answers its shape implies, where its annotation does
/// not name them: a JSON body, path or query may be malformed (400), a path parameter may name
/// nothing (404), a body may be too large (413) or not JSON (415), and a secured route refuses a
/// missing or wrong token (401). Every 4xx and 5xx answer is a problem document (RFC 9457).
fn shared_problems(path: &str, operation: &mut serde_json::Value) {
    let by_id = path.contains('{');
    let body = operation.get("requestBody").is_some();
    let query: Vec<&str> = operation["parameters"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|p| p["in"] == "query")
        .filter_map(|p| p["name"].as_str())
        .collect();
    let query = (!query.is_empty()).then(|| format!("query ({})", query.join(", ")));
    let malformed: Vec<&str> =
        [body.then_some("JSON"), by_id.then_some("path"), query.as_deref()].into_iter().flatten().collect();
    let mut implied = Vec::new();
    if !malformed.is_empty() {
        implied.push(("400", format!("Malformed {}", malformed.join(" or "))));
    }
    if operation.get("security").is_some() {
        implied.push(("401", "Missing or wrong bearer token".to_string()));
    }
    if by_id {
        // `/v1/jobs/{id}/result` names a job: the collection before the first parameter, singular
        let thing = path.split('/').take_while(|s| !s.starts_with('{')).last().unwrap_or_default();
        implied.push(("404", format!("No such {}", thing.trim_end_matches('s'))));
    }
    if body {
        implied.push(("413", "Body too large".to_string()));
        implied.push(("415", "Not JSON".to_string()));
    }
    let responses = operation["responses"].as_object_mut().expect("responses");
    for (status, description) in implied {
        responses.entry(status).or_insert_with(|| serde_json::json!({"description": description}));
    }
    for (status, response) in responses.iter_mut() {
        if (status.starts_with('4') || status.starts_with('5')) && response.get("content").is_none() {
            response["content"] = serde_json::json!({
                "application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}
            });
        }
    }
    responses.sort_keys();
}

/// The schema `name` (an `allOf` of referenced and inline objects) as one closed object with
/// exactly one of `sources` given as a string (`oneOf`); `case` lists `shipped`.
fn flattened(
    schemas: &serde_json::Map<String, serde_json::Value>,
    name: &str,
    sources: &[&str],
    shipped: &[&str],
) -> serde_json::Value {
    let schema = &schemas[name];
    let mut properties = serde_json::Map::new();
    for part in schema["allOf"].as_array().expect("a flattening schema is an allOf") {
        let part = match part["$ref"].as_str() {
            Some(r) => &schemas[r.trim_start_matches("#/components/schemas/")],
            None => part,
        };
        properties.extend(part["properties"].as_object().expect("an object schema").clone());
    }
    if let Some(case) = properties.get_mut("case") {
        case["enum"] = shipped.into();
    }
    // a source given as null is absent, so each branch asks for a string
    let one_of: Vec<serde_json::Value> =
        sources.iter().map(|s| serde_json::json!({"required": [s], "properties": {*s: {"type": "string"}}})).collect();
    serde_json::json!({
        "type": "object",
        "description": schema["description"],
        "properties": properties,
        "additionalProperties": false,
        "oneOf": one_of,
    })
}

/// The query of a paged list (`GET /v1/solutions`), oldest first: `page_size` items after the
/// position `page_token` names; no other parameter is accepted.
#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
#[serde(deny_unknown_fields)]
pub struct PageParams {
    /// Items per page, 1 to 100 (default 20).
    #[param(minimum = 1, maximum = 100)]
    #[serde(default, deserialize_with = "integer")]
    pub page_size: Option<u32>,
    /// The `next_page_token` of the previous page; empty or absent: the first page.
    #[param(pattern = "^(p[0-9a-f]{1,15})?$")]
    pub page_token: Option<String>,
}

fn page(size: Option<u32>, token: Option<&str>) -> Result<(i64, i64), AppError> {
    let size = size.unwrap_or(20);
    if !(1..=100).contains(&size) {
        return Err(AppError::new(ErrorClass::BadRequest, format!("page_size {size}: expected 1 to 100")));
    }
    // an empty token is the first page (AIP-158)
    let after = match token.filter(|t| !t.is_empty()) {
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

/// Bad input is 422; a failed computation (a simulation that diverged, a surrogate that could not
/// be fitted) is 500 with what failed, since the client needs the reason to change its request.
fn pipeline_error(e: pipeline::PipelineError) -> AppError {
    if e.is_bad_input() {
        AppError::validation(e.to_string())
    } else {
        AppError::new(ErrorClass::ComputationFailed, e.to_string())
    }
}

fn input_error(e: InputError) -> AppError {
    AppError::validation(e.to_string())
}

pub(super) async fn job_row(state: &AppState, id: &str) -> Result<JobRow, AppError> {
    state.store.job(id).await?.ok_or_else(|| AppError::not_found(format!("job {id}")))
}

/// Changes with the stored row and with each revolution of a running full confirm.
fn etag(row: &JobRow, jobs: &Jobs) -> String {
    match jobs.confirm_progress(row) {
        Some(p) => format!("\"{}-{}-r{}\"", row.id, row.version, p.revolution),
        None => format!("\"{}-{}\"", row.id, row.version),
    }
}
