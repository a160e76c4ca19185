//! Synchronous acoustic evaluations of phase vectors on a solution, and listening records.

use super::*;

/// Metrics of one or many phase vectors by phase superposition (synchronous).
#[utoipa::path(post, path = "/v1/solutions/{id}/evaluations", tag = "solutions",
    params(("id" = String, Path, description = "Solution id")),
    request_body = EvaluateRequest,
    responses(
        (status = 200, body = EvaluationReport),
        (status = 409, description = "The solution is being built or failed"),
        (status = 422, description = "Bad grid, sector, phase vectors or limits"),
    ))]
pub(super) async fn evaluate(
    State(state): State<AppState>,
    Path(id): Path<String>,
    Json(request): Json<EvaluateRequest>,
) -> Result<Json<EvaluationReport>, AppError> {
    let solution = state.solutions.get(&id).await.map_err(solution_error)?;
    let valid = request
        .validate(Layout::of(&solution.config), &solution.valid(), &state.limits.request_limits())
        .map_err(input_error)?;
    let report = state
        .cpu
        .run(move || -> Result<EvaluationReport, pipeline::PipelineError> {
            let grid = solution.grid(valid.grid.name()).expect("validated against the solution's grids");
            let (in_sector, _) = solution.sector(grid, &valid.sector_name, &valid.sector)?;
            let report = pipeline::evaluate_request(
                &solution.id,
                &solution.case_name,
                grid,
                &solution.config,
                &in_sector,
                &valid,
            )?;
            metrics::counter!("rotorphase_phase_vectors_evaluated_total").increment(report.results.len() as u64);
            Ok(report)
        })
        .await
        .map_err(AppError::internal)?
        .map_err(pipeline_error)?;
    Ok(Json(report))
}

/// Which record of a listening request to return.
#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
#[serde(deny_unknown_fields)]
pub struct ListenParams {
    /// `phased` (default) or `unsynchronised` (rotor k's phase drifting at k·0.25 rev/s).
    #[param(pattern = "^(phased|unsynchronised)$")]
    pub record: Option<String>,
}

/// The pressure at one observer as a WAV file (16-bit PCM, mono, 44.1 kHz, the case's
/// propagation applied), as `rotorphase listen` writes it; the header `X-Pa-Per-Full-Scale` gives
/// the pressure of full scale (synchronous; the service: at most 30 s).
#[utoipa::path(post, path = "/v1/solutions/{id}/listen", tag = "solutions",
    params(("id" = String, Path, description = "Solution id"), ListenParams),
    request_body = ListenRequest,
    responses(
        (status = 200, description = "The record", content_type = "audio/wav",
            headers(("X-Pa-Per-Full-Scale" = f64, description = "Pressure of a full-scale sample [Pa]"))),
        (status = 409, description = "The solution is being built or failed"),
        (status = 422, description = "Bad phases, observer or length"),
    ))]
pub(super) async fn listen(
    State(state): State<AppState>,
    Path(id): Path<String>,
    Query(params): Query<ListenParams>,
    Json(request): Json<ListenRequest>,
) -> Result<Response, AppError> {
    let unsynchronised = match params.record.as_deref() {
        None | Some("phased") => false,
        Some("unsynchronised") => true,
        Some(other) => return Err(bad(format!("record: `{other}` is neither phased nor unsynchronised"))),
    };
    let solution = state.solutions.get(&id).await.map_err(solution_error)?;
    let valid = request.validate(Layout::of(&solution.config), &state.limits.request_limits()).map_err(input_error)?;
    let l = state
        .cpu
        .run(move || pipeline::listen::listen(&solution.config, solution.options, &valid))
        .await
        .map_err(AppError::internal)?
        .map_err(pipeline_error)?;
    let record = if unsynchronised { &l.unsynchronised_pa } else { &l.phased_pa };
    let (bytes, scale) = crate::report::sound::wav_bytes(record, l.sample_rate_hz).map_err(AppError::internal)?;
    let scale = HeaderValue::from_str(&format!("{scale:e}")).map_err(AppError::internal)?;
    Ok((
        [
            (header::CONTENT_TYPE, HeaderValue::from_static("audio/wav")),
            (header::HeaderName::from_static("x-pa-per-full-scale"), scale),
        ],
        bytes,
    )
        .into_response())
}
