//! Cached isolated-rotor solutions: create, list, get, delete.

use super::*;

/// A case by shipped name or inline TOML (exactly one of `case` and `case_toml`), with the grids,
/// harmonics and single-rotor model to build.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
pub struct SolutionRequest {
    /// A shipped case (`GET /v1/cases`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub case: Option<String>,
    /// An inline case file (TOML text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub case_toml: Option<String>,
    /// Grids, harmonics, rotor model.
    #[serde(flatten)]
    pub options: SolutionOptions,
    /// Fields no request type names: refused.
    #[serde(flatten, skip_serializing)]
    #[schema(ignore)]
    pub unknown: Unknown,
}

impl SolutionRequest {
    /// The validated spec of the solution asked for.
    pub(super) fn spec(&self) -> Result<SolutionSpec, AppError> {
        deny_unknown(&self.unknown).map_err(input_error)?;
        let options = self.options.validate().map_err(input_error)?;
        match (&self.case, &self.case_toml) {
            (Some(name), None) => {
                let (n, text) = shipped::CASES.iter().find(|(n, _)| *n == name).ok_or_else(|| {
                    let names: Vec<&str> = shipped::CASES.iter().map(|(n, _)| *n).collect();
                    AppError::validation(format!("case `{name}` is not a shipped case ({})", names.join(", ")))
                })?;
                Ok(SolutionSpec::new(n.to_string(), text.to_string(), options))
            }
            (None, Some(toml)) => {
                let case = Case::parse(toml, "case_toml").map_err(|e| AppError::validation(e.to_string()))?;
                Ok(SolutionSpec::new(case.name, toml.clone(), options))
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

/// Trims the case and builds its isolated-rotor solutions and rotor fields: 200 with the cached
/// solution when it exists, else 202 and its `Location` (poll it until `ready`).
#[utoipa::path(post, path = "/v1/solutions", tag = "solutions", request_body = SolutionRequest,
    security(("bearer" = [])),
    responses(
        (status = 200, description = "The solution exists", body = SolutionView,
            links(("GetSolution" = (operation_id = "get_solution", parameters(("id" = "$response.body#/id")))), ("DeleteSolution" = (operation_id = "delete_solution", parameters(("id" = "$response.body#/id")))), ("EvaluatePhases" = (operation_id = "evaluate", parameters(("id" = "$response.body#/id")))), ("SubmitJob" = (operation_id = "create_job", request_body = json!({"solution_id": "$response.body#/id"}))))),
        (status = 202, description = "Being built", body = SolutionView,
            headers(("Location" = String, description = "The solution"), ("Retry-After" = u64, description = "Seconds")),
            links(("GetSolution" = (operation_id = "get_solution", parameters(("id" = "$response.body#/id")))), ("DeleteSolution" = (operation_id = "delete_solution", parameters(("id" = "$response.body#/id")))), ("EvaluatePhases" = (operation_id = "evaluate", parameters(("id" = "$response.body#/id")))), ("SubmitJob" = (operation_id = "create_job", request_body = json!({"solution_id": "$response.body#/id"}))))),
        (status = 422, description = "Invalid case, grid or harmonics"),
    ))]
pub(super) async fn create_solution(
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
    ))]
pub(super) async fn list_solutions(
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
        (status = 200, body = SolutionView,
            links(("EvaluatePhases" = (operation_id = "evaluate", parameters(("id" = "$response.body#/id")))),
                ("SubmitJob" = (operation_id = "create_job", request_body = json!({"solution_id": "$response.body#/id"}))))),
    ))]
pub(super) async fn get_solution(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<SolutionView>, AppError> {
    let row = state.store.solution(&id).await?.ok_or_else(|| AppError::not_found(format!("solution {id}")))?;
    Ok(Json(SolutionView::of(&row)))
}

/// Deletes a solution and its cache; refused while it is built or used by a live job.
#[utoipa::path(delete, path = "/v1/solutions/{id}", tag = "solutions",
    params(("id" = String, Path, description = "Solution id")),
    security(("bearer" = [])),
    responses(
        (status = 204, description = "Deleted"),
        (status = 409, description = "Being built or used by a live job"),
    ))]
pub(super) async fn delete_solution(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<StatusCode, AppError> {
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

/// A solution's observer grid: every observer's position and the named sectors on it.
#[derive(Debug, Serialize, ToSchema)]
pub struct GridView {
    /// The solution's id.
    pub solution_id: String,
    /// `ground` or `hemisphere`.
    pub grid: String,
    /// Its kind and resolution.
    pub spec: pipeline::GridSpec,
    /// Observers [-].
    pub observers: usize,
    /// Position of every observer relative to the vehicle centre, local horizontal frame (x ahead,
    /// y to port, z up), in the order of every map and `spectra_at` index [m].
    pub positions_m: Vec<[f64; 3]>,
    /// The named sectors, with the observers of this grid inside each.
    pub sectors: Vec<SectorView>,
}

/// A circular sector on the ground, centred below the vehicle.
#[derive(Debug, Serialize, ToSchema)]
pub struct SectorView {
    /// `front`, `port` or `starboard`.
    pub name: String,
    /// Azimuth of the centre line, 0 ahead, positive to port [deg].
    pub centre_deg: f64,
    /// Half the opening angle [deg].
    pub half_width_deg: f64,
    /// Ground radius [m].
    pub radius_m: f64,
    /// Indices of this grid's observers inside it (the sector mean's observers) [-].
    pub observers: Vec<usize>,
}

/// Observer positions of one of a solution's grids, and the named sectors on it (the maps of
/// evaluations and results are in this order).
#[utoipa::path(get, path = "/v1/solutions/{id}/grids/{grid}", tag = "solutions",
    params(
        ("id" = String, Path, description = "Solution id"),
        ("grid" = String, Path, description = "`ground` or `hemisphere`"),
    ),
    responses(
        (status = 200, body = GridView),
        (status = 404, description = "No such solution, or it has no such grid"),
        (status = 409, description = "The solution is being built or failed"),
    ))]
pub(super) async fn get_grid(
    State(state): State<AppState>,
    Path((id, grid)): Path<(String, String)>,
) -> Result<Json<GridView>, AppError> {
    let solution = state.solutions.get(&id).await.map_err(solution_error)?;
    let solved = solution.grid(&grid).ok_or_else(|| {
        AppError::not_found(format!("grid `{grid}` of solution {id} (it has: {})", grid_names(&solution)))
    })?;
    let positions_m = solved.grid.points_m.iter().map(|p| [p.x, p.y, p.z]).collect();
    let sectors = ["front", "port", "starboard"]
        .into_iter()
        .map(|name| {
            let s = crate::acoustics::Sector::named(name).expect("a named sector");
            SectorView {
                name: name.into(),
                centre_deg: s.centre_deg,
                half_width_deg: s.half_width_deg,
                radius_m: s.radius_m,
                observers: s.select(&solved.grid),
            }
        })
        .collect();
    Ok(Json(GridView {
        solution_id: solution.id.clone(),
        grid: solved.spec.name().into(),
        spec: solved.spec,
        observers: solved.grid.len(),
        positions_m,
        sectors,
    }))
}

fn grid_names(solution: &crate::service::solutions::Solution) -> String {
    solution.grids.iter().map(|g| g.spec.name()).collect::<Vec<_>>().join(", ")
}
