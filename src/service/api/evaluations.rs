//! Synchronous acoustic evaluations of phase vectors on a solution.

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
