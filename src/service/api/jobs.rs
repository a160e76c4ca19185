//! Optimisation and flyover jobs: submit, list, poll, trials, result, cancel, delete, events.

use super::*;

#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
#[serde(deny_unknown_fields)]
pub struct JobListParams {
    /// Only jobs in this state.
    pub state: Option<JobState>,
    /// Items per page, 1 to 100 (default 20).
    #[param(minimum = 1, maximum = 100)]
    #[serde(default, deserialize_with = "integer")]
    pub page_size: Option<u32>,
    /// The `next_page_token` of the previous page; empty or absent: the first page.
    #[param(pattern = "^(p[0-9a-f]{1,15})?$")]
    pub page_token: Option<String>,
}

/// An optimisation: the solution (exactly one of `solution_id`, `case` and `case_toml`; with a case
/// it is solved and cached first), the sector, the method with its budget and seed, and the
/// optional robustness and confirm steps. The flat `confirm_*` fields are deprecated aliases of the
/// `confirm` object's, accepted for one release.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
pub struct JobRequest {
    /// A solution made before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solution_id: Option<String>,
    /// A shipped case, solved (and cached) first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub case: Option<String>,
    /// An inline case file (TOML text), solved (and cached) first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub case_toml: Option<String>,
    /// With `case`/`case_toml`: the solution's grids, harmonics and rotor model (as for
    /// `POST /v1/solutions`).
    #[serde(flatten)]
    pub solution: SolutionOptions,
    /// The optimisation.
    #[serde(flatten)]
    pub optimise: OptimiseRequest,
    /// Fields no request type names: refused.
    #[serde(flatten, skip_serializing)]
    #[schema(ignore)]
    pub unknown: Unknown,
}

/// One server-sent event of a job's stream, as a client's parser sees it.
#[derive(ToSchema)]
#[allow(dead_code)] // describes the wire format; the stream writes it through axum's `Event`
pub struct JobEvent {
    /// The event's name: `job`.
    #[schema(pattern = "^job$")]
    event: String,
    /// The job's `JobView` document as JSON text.
    data: String,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct JobProgress {
    pub evaluations: i64,
    pub budget: i64,
    /// `search`, or `confirm` while the full confirm runs (then `confirm` tells where it is);
    /// `flyover` for a flyover job.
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
    /// `optimise` (`POST /v1/jobs`) or `flyover` (`POST /v1/flyovers`).
    pub kind: String,
    pub state: JobState,
    pub solution_id: String,
    /// The objective's grid; `flyover` for a flyover job.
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
    /// The worker process holding the job (host, process id, random part), or the one that
    /// finished it; null while queued.
    pub worker: Option<String>,
    pub created_at_ms: i64,
    pub updated_at_ms: i64,
}

impl JobView {
    /// The stored job, with the live progress of its confirm from `jobs`.
    fn of(row: &JobRow, jobs: &Jobs) -> Result<JobView, AppError> {
        let spec = match serde_json::from_str::<StoredSpec>(&row.request).map_err(AppError::internal)? {
            StoredSpec::Optimise(spec) => spec,
            StoredSpec::Flyover(f) => return Ok(JobView::of_flyover(row, &f)),
        };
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
            kind: "optimise".into(),
            state: row.state,
            solution_id: row.solution_id.clone(),
            grid: spec.grid,
            sector: spec.sector,
            method: spec.settings.method.to_string(),
            seed: spec.settings.seed,
            confirm: spec.confirm,
            confirm_model,
            progress: {
                let confirm = jobs.confirm_progress(row);
                let phase = if confirm.is_some() { "confirm" } else { "search" };
                JobProgress { evaluations: row.evaluations, budget: row.budget, phase, confirm }
            },
            best,
            error: row.error.clone(),
            attempts: row.attempts,
            worker: row.lease_owner.clone(),
            created_at_ms: row.created_at_ms,
            updated_at_ms: row.updated_at_ms,
        })
    }
}

impl JobView {
    /// A flyover job: its area as the sector, `schedule` or `constant` as the method.
    fn of_flyover(row: &JobRow, spec: &FlyoverJobSpec) -> JobView {
        let f = &spec.flyover;
        JobView {
            id: row.id.clone(),
            kind: "flyover".into(),
            state: row.state,
            solution_id: row.solution_id.clone(),
            grid: "flyover".into(),
            sector: f.area.map_or(String::new(), |a| format!("area:{}:{}:{}", a.x_m, a.y_m, a.radius_m)),
            method: if f.optimise_segments.is_some() { "schedule" } else { "constant" }.into(),
            seed: f.seed.unwrap_or(0),
            confirm: false,
            confirm_model: None,
            progress: JobProgress { evaluations: row.evaluations, budget: row.budget, phase: "flyover", confirm: None },
            best: None,
            error: row.error.clone(),
            attempts: row.attempts,
            worker: row.lease_owner.clone(),
            created_at_ms: row.created_at_ms,
            updated_at_ms: row.updated_at_ms,
        }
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
    #[serde(default, deserialize_with = "integer")]
    pub after: Option<i64>,
    /// Most trials returned, 1 to 10 000 (default 1000).
    #[param(minimum = 1, maximum = 10000)]
    #[serde(default, deserialize_with = "integer")]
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

pub(super) fn bad(detail: String) -> AppError {
    AppError::validation(detail)
}

/// Where a job's solution comes from: exactly one of a solution made before, a shipped case and an
/// inline case file, the last two with the solution's options.
struct SolutionSource<'a> {
    solution_id: &'a Option<String>,
    case: &'a Option<String>,
    case_toml: &'a Option<String>,
    options: &'a SolutionOptions,
}

impl SolutionSource<'_> {
    /// The solution's spec, read from the store or made from the case.
    async fn spec(&self, state: &AppState) -> Result<SolutionSpec, AppError> {
        let given = [self.solution_id.is_some(), self.case.is_some(), self.case_toml.is_some()];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err(bad("give exactly one of `solution_id`, `case` and `case_toml`".into()));
        }
        match self.solution_id {
            Some(id) => {
                if *self.options != SolutionOptions::default() {
                    return Err(bad(
                        "`grids`, `bpf_harmonics` and `rotor_model` go with `case`/`case_toml`, not `solution_id`"
                            .into(),
                    ));
                }
                let row =
                    state.store.solution(id).await?.ok_or_else(|| bad(format!("solution {id} does not exist")))?;
                serde_json::from_str::<SolutionSpec>(&row.request).map_err(AppError::internal)
            }
            None => SolutionRequest {
                case: self.case.clone(),
                case_toml: self.case_toml.clone(),
                options: self.options.clone(),
                unknown: Unknown::new(),
            }
            .spec(),
        }
    }
}

/// Validates a job request into its stored form and the solution it needs.
pub(super) async fn job_spec(state: &AppState, request: &JobRequest) -> Result<(JobSpec, usize), AppError> {
    deny_unknown(&request.unknown).map_err(input_error)?;
    let solution_spec = SolutionSource {
        solution_id: &request.solution_id,
        case: &request.case,
        case_toml: &request.case_toml,
        options: &request.solution,
    }
    .spec(state)
    .await?;
    let (solution_id, case) = solution_spec.validate().map_err(pipeline_error)?;
    let options = solution_spec.options().map_err(input_error)?;
    let valid = request
        .optimise
        .validate(Layout::of_case(&case), &options, &state.limits.request_limits())
        .map_err(input_error)?;
    let budget = valid.settings.budget.expect("validation resolves the budget");
    if request.solution_id.is_none() {
        state.solutions.ensure(&solution_spec).await.map_err(solution_error)?;
    }
    Ok((JobSpec::new(solution_id, &valid), budget))
}

pub(super) fn random_id() -> String {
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
            headers(("Location" = String, description = "The job"), ("Retry-After" = u64, description = "Seconds")),
            links(("GetJob" = (operation_id = "get_job", parameters(("id" = "$response.body#/id")))), ("JobTrials" = (operation_id = "job_trials", parameters(("id" = "$response.body#/id")))), ("JobResult" = (operation_id = "job_result", parameters(("id" = "$response.body#/id")))), ("CancelJob" = (operation_id = "cancel_job", parameters(("id" = "$response.body#/id")))), ("DeleteJob" = (operation_id = "delete_job", parameters(("id" = "$response.body#/id")))), ("JobEvents" = (operation_id = "job_events", parameters(("id" = "$response.body#/id")))))),
        (status = 422, description = "Invalid request, or an idempotency key reused with another body"),
        (status = 429, description = "The queue is full",
            headers(("Retry-After" = u64, description = "Seconds"))),
    ))]
pub(super) async fn create_job(
    State(state): State<AppState>,
    headers: HeaderMap,
    Json(request): Json<JobRequest>,
) -> Result<Response, AppError> {
    let canonical = serde_json::to_string(&request).expect("plain data serialises");
    submit(&state, &headers, &canonical, async {
        let (spec, budget) = job_spec(&state, &request).await?;
        Ok((serde_json::to_string(&spec).expect("plain data serialises"), spec.solution_id, budget))
    })
    .await
}

/// Queues the job `spec` makes (its stored JSON, solution and budget), unless the request's
/// `Idempotency-Key` names a job already: then that job, when `canonical` (the request) is the
/// same; the spec is only made for a new job.
async fn submit(
    state: &AppState,
    headers: &HeaderMap,
    canonical: &str,
    spec: impl std::future::Future<Output = Result<(String, String, usize), AppError>>,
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
    let (request, solution_id, budget) = spec.await?;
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
        request,
        solution_id,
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

/// A flyover: the solution (exactly one of `solution_id`, `case` and `case_toml`; with a case it is
/// solved and cached first) and the pass, as `rotorphase flyover` takes it.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
pub struct FlyoverJobRequest {
    /// A solution made before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solution_id: Option<String>,
    /// A shipped case, solved (and cached) first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub case: Option<String>,
    /// An inline case file (TOML text), solved (and cached) first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub case_toml: Option<String>,
    /// With `case`/`case_toml`: the solution's grids, harmonics and rotor model (as for
    /// `POST /v1/solutions`; the flyover computes its own fields from the solution's loads).
    #[serde(flatten)]
    pub solution: SolutionOptions,
    /// The pass: phases or a schedule, path, microphones, area, schedule search.
    #[serde(default)]
    pub flyover: FlyoverRequest,
    /// Fields no request type names: refused.
    #[serde(flatten, skip_serializing)]
    #[schema(ignore)]
    pub unknown: Unknown,
}

/// Submits a flyover job: 202 with its `Location` (a job like an optimisation's: poll it, follow
/// its events, take its result, a `FlyoverReport`, from `/v1/jobs/{id}/result`). With an
/// `Idempotency-Key`, the same key and body give the same job.
#[utoipa::path(post, path = "/v1/flyovers", tag = "jobs", request_body = FlyoverJobRequest,
    params(("Idempotency-Key" = Option<String>, Header, description = "Makes retries safe: same key and body, same job")),
    security(("bearer" = [])),
    responses(
        (status = 202, description = "Queued (or the job of this idempotency key)", body = JobView,
            headers(("Location" = String, description = "The job"), ("Retry-After" = u64, description = "Seconds")),
            links(("GetJob" = (operation_id = "get_job", parameters(("id" = "$response.body#/id")))), ("JobResult" = (operation_id = "job_result", parameters(("id" = "$response.body#/id")))))),
        (status = 422, description = "Invalid request, or an idempotency key reused with another body"),
        (status = 429, description = "The queue is full",
            headers(("Retry-After" = u64, description = "Seconds"))),
    ))]
pub(super) async fn create_flyover(
    State(state): State<AppState>,
    headers: HeaderMap,
    Json(request): Json<FlyoverJobRequest>,
) -> Result<Response, AppError> {
    let canonical = serde_json::to_string(&request).expect("plain data serialises");
    submit(&state, &headers, &canonical, async {
        deny_unknown(&request.unknown).map_err(input_error)?;
        let solution_spec = SolutionSource {
            solution_id: &request.solution_id,
            case: &request.case,
            case_toml: &request.case_toml,
            options: &request.solution,
        }
        .spec(&state)
        .await?;
        let (solution_id, case) = solution_spec.validate().map_err(pipeline_error)?;
        request
            .flyover
            .validate(Layout::of_case(&case), &state.limits.request_limits())
            .map_err(|e| input_error(InputError::new(format!("flyover.{}", e.field), e.reason)))?;
        if request.solution_id.is_none() {
            state.solutions.ensure(&solution_spec).await.map_err(solution_error)?;
        }
        let spec = FlyoverJobSpec { solution_id: solution_id.clone(), flyover: request.flyover.clone() };
        Ok((serde_json::to_string(&spec).expect("plain data serialises"), solution_id, 1))
    })
    .await
}

/// The jobs, oldest first, optionally in one state.
#[utoipa::path(get, path = "/v1/jobs", tag = "jobs", params(JobListParams),
    responses(
        (status = 200, body = JobList),
    ))]
pub(super) async fn list_jobs(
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
        (status = 200, body = JobView, headers(("ETag" = String, description = "Changes with every change of the job")),
            links(("JobTrials" = (operation_id = "job_trials", parameters(("id" = "$response.body#/id")))), ("JobResult" = (operation_id = "job_result", parameters(("id" = "$response.body#/id")))), ("JobEvents" = (operation_id = "job_events", parameters(("id" = "$response.body#/id")))))),
        (status = 304, description = "Unchanged since the given ETag"),
    ))]
pub(super) async fn get_job(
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
        (status = 409, description = "The job is not finished"),
    ))]
pub(super) async fn delete_job(State(state): State<AppState>, Path(id): Path<String>) -> Result<StatusCode, AppError> {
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
    ))]
pub(super) async fn job_trials(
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
        (status = 409, description = "Not finished, failed, or cancelled before any evaluation"),
    ))]
pub(super) async fn job_result(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, AppError> {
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
        (status = 409, description = "The job has finished"),
    ))]
pub(super) async fn cancel_job(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, AppError> {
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
        (status = 200, description = "An event stream of JobView documents", content_type = "text/event-stream", body = JobEvent),
    ))]
pub(super) async fn job_events(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, AppError> {
    job_row(&state, &id).await?;
    let changes = tokio_stream::wrappers::BroadcastStream::new(state.jobs.subscribe());
    let mut shutdown = state.jobs.shutdown_signal();
    let stopped = async move {
        let _ = shutdown.wait_for(|s| *s).await;
    };
    // the current state first, then one event per change of this job: heard from this
    // process's runner at once, and from workers in other processes by a look every second
    let wanted = id.clone();
    let local = changes.filter_map(move |c| {
        let hit = matches!(&c, Ok(c) if c.0 == wanted) || c.is_err();
        async move { hit.then_some(()) }
    });
    let polls = tokio_stream::wrappers::IntervalStream::new(tokio::time::interval(Duration::from_secs(1))).map(|_| ());
    let ticks = futures_util::stream::once(async {}).chain(futures_util::stream::select(local, polls));
    let stream = futures_util::stream::unfold(
        (ticks.boxed(), state, id, false, String::new()),
        |(mut ticks, state, id, done, mut sent)| async move {
            if done {
                return None;
            }
            loop {
                ticks.next().await?;
                let row = state.store.job(&id).await.ok().flatten()?;
                let tag = etag(&row, &state.jobs);
                if tag == sent {
                    continue;
                }
                sent = tag;
                let last = row.state.is_final();
                let event = match JobView::of(&row, &state.jobs) {
                    Ok(view) => Event::default().event("job").json_data(&view).ok()?,
                    Err(_) => return None,
                };
                return Some((Ok::<_, Infallible>(event), (ticks, state, id, last, sent)));
            }
        },
    )
    .take_until(stopped);
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()).into_response())
}
