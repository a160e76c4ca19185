//! Studies: a list or a product of job requests fanned out into one job per point, and their
//! results gathered into one table.

use super::*;
use crate::service::store::StudyRow;
use serde_json::{Map, Value};

/// Most points in one study.
const MAX_POINTS: usize = 1000;

/// A study: `points` and the product of `axes`, each over `base`. A point is any set of fields
/// of `POST /v1/jobs`; an axis or point key `case.SECTION.KEY` (e.g. `case.flight.speed_m_s`,
/// `case.vehicle.adjacent_hub_distance_m`) sets that value in the point's case file instead (the
/// point's `case` or `case_toml`), so speeds and geometries are axes too.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
pub struct StudyRequest {
    /// A label, kept with the study.
    #[serde(default)]
    pub name: String,
    /// Fields every point shares.
    #[serde(default)]
    #[schema(value_type = Object)]
    pub base: Map<String, Value>,
    /// Points given one by one, each an object of fields over `base`.
    #[serde(default)]
    #[schema(value_type = Vec<Object>)]
    pub points: Vec<Map<String, Value>>,
    /// A product: each key a field, each value the list of its values; every combination is a
    /// point (after `points`), the axes in the order given, the last varying fastest.
    #[serde(default)]
    #[schema(value_type = Object)]
    pub axes: Map<String, Value>,
    /// Fields no request type names: refused.
    #[serde(flatten, skip_serializing)]
    #[schema(ignore)]
    pub unknown: Unknown,
}

/// A study and where its jobs stand.
#[derive(Debug, Serialize, ToSchema)]
pub struct StudyView {
    pub id: String,
    pub name: String,
    /// Points (one job each) [-].
    pub points: usize,
    /// Jobs per state (a deleted job counts as `deleted`).
    #[schema(value_type = Object)]
    pub states: Map<String, Value>,
    /// Every job has reached a final state (or was deleted).
    pub finished: bool,
    /// One row per point, in order.
    pub rows: Vec<StudyPoint>,
    pub created_at_ms: i64,
}

/// One point of a study: its own fields, its job and the job's result figures.
#[derive(Debug, Serialize, ToSchema)]
pub struct StudyPoint {
    /// Position in the study, from 0 [-].
    pub index: usize,
    /// The point's own fields (its axis values, or the fields given for it).
    #[schema(value_type = Object)]
    pub fields: Map<String, Value>,
    pub job_id: String,
    /// The job's state; null when the job was deleted.
    pub state: Option<JobState>,
    /// Fast model at the best phases [dB].
    pub sector_mean_oaspl_db: Option<f64>,
    /// Unsynchronised, fast model [dB].
    pub baseline_sector_mean_oaspl_db: Option<f64>,
    /// Baseline minus best, fast model [dB].
    pub reduction_db: Option<f64>,
    /// One per rotor [deg].
    pub best_phases_deg: Option<Vec<f64>>,
    /// The confirming model at the best phases, with a confirm [dB].
    pub confirmed_sector_mean_oaspl_db: Option<f64>,
    /// The full model at the refined phases, with a refinement [dB].
    pub refined_sector_mean_oaspl_db: Option<f64>,
    /// Why the job failed.
    pub error: Option<String>,
}

/// The point's own fields merged over `base`, with `case.*` keys written into its case file: the
/// job request it is.
fn job_request(base: &Map<String, Value>, own: &Map<String, Value>) -> Result<JobRequest, String> {
    let mut fields = base.clone();
    let mut case_keys = Vec::new();
    for (k, v) in own {
        fields.insert(k.clone(), v.clone());
    }
    fields.retain(|k, v| match k.strip_prefix("case.") {
        Some(path) => {
            case_keys.push((path.to_string(), v.clone()));
            false
        }
        None => true,
    });
    if !case_keys.is_empty() {
        let text = match (fields.remove("case"), fields.remove("case_toml")) {
            (Some(Value::String(name)), None) => shipped::CASES
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, t)| t.to_string())
                .ok_or_else(|| format!("case `{name}` is not a shipped case"))?,
            (None, Some(Value::String(text))) => text,
            _ => return Err("`case.*` keys need exactly one of `case` and `case_toml` (a string)".into()),
        };
        let mut table: toml::Table = text.parse().map_err(|e| format!("the case file: {e}"))?;
        for (path, value) in case_keys {
            set_toml(&mut table, &path, &value)?;
        }
        fields.insert("case_toml".into(), Value::String(table.to_string()));
    }
    serde_json::from_value(Value::Object(fields)).map_err(|e| e.to_string())
}

/// Sets `SECTION.KEY` of a case file to a JSON number, string or boolean.
fn set_toml(table: &mut toml::Table, path: &str, value: &Value) -> Result<(), String> {
    let (section, key) = path.split_once('.').ok_or_else(|| format!("`case.{path}`: expected case.SECTION.KEY"))?;
    let value = match value {
        Value::Number(n) if n.is_i64() => toml::Value::Integer(n.as_i64().expect("an i64")),
        Value::Number(n) => toml::Value::Float(n.as_f64().ok_or_else(|| format!("`case.{path}`: not a number"))?),
        Value::String(s) => toml::Value::String(s.clone()),
        Value::Bool(b) => toml::Value::Boolean(*b),
        _ => return Err(format!("`case.{path}`: expected a number, string or boolean")),
    };
    let section = table
        .entry(section.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        .as_table_mut()
        .ok_or_else(|| format!("`case.{path}`: `{section}` is not a section of the case file"))?;
    section.insert(key.to_string(), value);
    Ok(())
}

/// Every point's own fields: `points`, then the product of `axes`.
fn expand(request: &StudyRequest) -> Result<Vec<Map<String, Value>>, String> {
    let mut points = request.points.clone();
    if !request.axes.is_empty() {
        let mut product = vec![Map::new()];
        for (name, values) in &request.axes {
            let values = values
                .as_array()
                .filter(|v| !v.is_empty())
                .ok_or_else(|| format!("axis `{name}`: expected a non-empty list of values"))?;
            if product.len().saturating_mul(values.len()) > MAX_POINTS {
                return Err(format!("the axes make more than {MAX_POINTS} points"));
            }
            product = product
                .iter()
                .flat_map(|p| {
                    values.iter().map(move |v| {
                        let mut p = p.clone();
                        p.insert(name.clone(), v.clone());
                        p
                    })
                })
                .collect();
        }
        points.extend(product);
    }
    if points.is_empty() {
        return Err("a study needs `points` or `axes`".into());
    }
    if points.len() > MAX_POINTS {
        return Err(format!("{} points: at most {MAX_POINTS}", points.len()));
    }
    Ok(points)
}

/// Submits a study: every point validated as `POST /v1/jobs` validates a job (a point that fails
/// refuses the whole study, naming it), then one job per point; 202 with the study.
#[utoipa::path(post, path = "/v1/studies", tag = "studies", request_body = StudyRequest,
    security(("bearer" = [])),
    responses(
        (status = 202, description = "Every point queued as a job", body = StudyView,
            headers(("Location" = String, description = "The study"), ("Retry-After" = u64, description = "Seconds")),
            links(("GetStudy" = (operation_id = "get_study", parameters(("id" = "$response.body#/id")))),
                  ("StudyResults" = (operation_id = "study_results", parameters(("id" = "$response.body#/id")))))),
        (status = 422, description = "No points, too many, or a point that is not a valid job (named)"),
        (status = 429, description = "The queue has no room for every point",
            headers(("Retry-After" = u64, description = "Seconds"))),
    ))]
pub(super) async fn create_study(
    State(state): State<AppState>,
    Json(request): Json<StudyRequest>,
) -> Result<Response, AppError> {
    deny_unknown(&request.unknown).map_err(input_error)?;
    let points = expand(&request).map_err(bad)?;
    let mut specs = Vec::with_capacity(points.len());
    for (k, own) in points.iter().enumerate() {
        let job = job_request(&request.base, own).map_err(|e| bad(format!("point {k}: {e}")))?;
        let canonical = serde_json::to_string(&job).expect("plain data serialises");
        let (spec, budget) = job_spec(&state, &job).await.map_err(|mut e| {
            if matches!(e.class, ErrorClass::Validation) {
                e.detail = format!("point {k}: {}", e.detail);
            }
            e
        })?;
        specs.push((spec, budget, canonical));
    }
    let queued = state.store.count_jobs(&[JobState::Queued]).await?;
    let room = (state.limits.max_queued_jobs as i64 - queued).max(0);
    if specs.len() as i64 > room {
        return Err(AppError::new(
            ErrorClass::QueueFull,
            format!(
                "{} points, room for {room} more queued jobs (the limit is {}); retry later",
                specs.len(),
                state.limits.max_queued_jobs
            ),
        )
        .retry_after(5));
    }
    let mut job_ids = Vec::with_capacity(specs.len());
    for (spec, budget, canonical) in specs {
        let new = NewJob {
            id: random_id(),
            idempotency_key: None,
            request_hash: Sha256::digest(canonical.as_bytes()).iter().map(|b| format!("{b:02x}")).collect(),
            request: serde_json::to_string(&spec).expect("plain data serialises"),
            solution_id: spec.solution_id.clone(),
            budget: budget as i64,
        };
        match state.store.insert_job(new).await? {
            Inserted::New(row) | Inserted::Existing(row) => job_ids.push(row.id),
        }
    }
    metrics::counter!("rotorphase_jobs_submitted_total").increment(job_ids.len() as u64);
    state.jobs.wake();
    let row = state
        .store
        .insert_study(StudyRow {
            id: random_id(),
            name: request.name.clone(),
            request: serde_json::to_string(&request).expect("plain data serialises"),
            points: serde_json::to_string(&points).expect("plain data serialises"),
            job_ids: serde_json::to_string(&job_ids).expect("plain data serialises"),
            created_at_ms: 0,
        })
        .await?;
    let view = study_view(&state, &row).await?;
    Ok((StatusCode::ACCEPTED, location(format!("/v1/studies/{}", row.id)), Json(view)).into_response())
}

async fn study_view(state: &AppState, row: &StudyRow) -> Result<StudyView, AppError> {
    let points: Vec<Map<String, Value>> = serde_json::from_str(&row.points).map_err(AppError::internal)?;
    let job_ids: Vec<String> = serde_json::from_str(&row.job_ids).map_err(AppError::internal)?;
    let mut states = Map::new();
    let mut rows = Vec::with_capacity(job_ids.len());
    let mut finished = true;
    for (index, (fields, job_id)) in points.into_iter().zip(job_ids).enumerate() {
        let job = state.store.job(&job_id).await?;
        let name = job.as_ref().map_or("deleted", |j| j.state.as_str());
        let count = states.get(name).and_then(Value::as_u64).unwrap_or(0) + 1;
        states.insert(name.to_string(), Value::from(count));
        finished &= job.as_ref().is_none_or(|j| j.state.is_final());
        let result: Option<Value> =
            job.as_ref().and_then(|j| j.result.as_deref()).and_then(|t| serde_json::from_str(t).ok());
        let number = |pointer: &str| result.as_ref().and_then(|r| r.pointer(pointer)).and_then(Value::as_f64);
        rows.push(StudyPoint {
            index,
            fields,
            job_id,
            state: job.as_ref().map(|j| j.state),
            sector_mean_oaspl_db: number("/sector_mean_oaspl_db"),
            baseline_sector_mean_oaspl_db: number("/baseline_sector_mean_oaspl_db"),
            reduction_db: number("/reduction_db"),
            best_phases_deg: result
                .as_ref()
                .and_then(|r| r.get("best_phases_deg"))
                .and_then(|v| serde_json::from_value(v.clone()).ok()),
            confirmed_sector_mean_oaspl_db: number("/confirmation/confirmed_sector_mean_oaspl_db"),
            refined_sector_mean_oaspl_db: number("/refinement/full_sector_mean_oaspl_db"),
            error: job.and_then(|j| j.error),
        });
    }
    Ok(StudyView {
        id: row.id.clone(),
        name: row.name.clone(),
        points: rows.len(),
        states,
        finished,
        rows,
        created_at_ms: row.created_at_ms,
    })
}

async fn study_row(state: &AppState, id: &str) -> Result<StudyRow, AppError> {
    state.store.study(id).await?.ok_or_else(|| AppError::not_found(format!("study {id}")))
}

/// A study: its points, the state of each job and, once finished, each job's figures.
#[utoipa::path(get, path = "/v1/studies/{id}", tag = "studies",
    params(("id" = String, Path, description = "Study id")),
    responses((status = 200, body = StudyView), (status = 404, description = "No such study")))]
pub(super) async fn get_study(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<StudyView>, AppError> {
    let row = study_row(&state, &id).await?;
    Ok(Json(study_view(&state, &row).await?))
}

/// A CSV field: as is, or quoted when it holds a comma, a quote or a line break.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_string() }
}

/// The study as a table: one row per point, its fields' columns (every key any point has), the
/// job and its figures (dB), the best phases joined by `;` (deg).
#[utoipa::path(get, path = "/v1/studies/{id}/results.csv", tag = "studies",
    params(("id" = String, Path, description = "Study id")),
    responses((status = 200, description = "The table", content_type = "text/csv", body = String),
              (status = 404, description = "No such study")))]
pub(super) async fn study_results(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, AppError> {
    let row = study_row(&state, &id).await?;
    let view = study_view(&state, &row).await?;
    let mut keys: Vec<String> = Vec::new();
    for p in &view.rows {
        for k in p.fields.keys() {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    let mut head = vec!["index".to_string()];
    head.extend(keys.iter().cloned());
    head.extend(
        [
            "job_id",
            "state",
            "sector_mean_oaspl_db",
            "baseline_sector_mean_oaspl_db",
            "reduction_db",
            "confirmed_sector_mean_oaspl_db",
            "refined_sector_mean_oaspl_db",
            "best_phases_deg",
        ]
        .map(String::from),
    );
    let number = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let mut text = head.iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(",") + "\n";
    for p in &view.rows {
        let mut cells = vec![p.index.to_string()];
        for k in &keys {
            cells.push(match p.fields.get(k) {
                None | Some(Value::Null) => String::new(),
                Some(Value::String(s)) => s.clone(),
                Some(v) => v.to_string(),
            });
        }
        cells.push(p.job_id.clone());
        cells.push(p.state.map_or("deleted", JobState::as_str).to_string());
        cells.push(number(p.sector_mean_oaspl_db));
        cells.push(number(p.baseline_sector_mean_oaspl_db));
        cells.push(number(p.reduction_db));
        cells.push(number(p.confirmed_sector_mean_oaspl_db));
        cells.push(number(p.refined_sector_mean_oaspl_db));
        cells.push(
            p.best_phases_deg
                .as_ref()
                .map_or(String::new(), |v| v.iter().map(f64::to_string).collect::<Vec<_>>().join(";")),
        );
        text += &(cells.iter().map(|c| csv_field(c)).collect::<Vec<_>>().join(",") + "\n");
    }
    Ok(([(header::CONTENT_TYPE, HeaderValue::from_static("text/csv; charset=utf-8"))], text).into_response())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_make_the_product_in_order_and_case_keys_go_into_the_case_file() {
        let request: StudyRequest = serde_json::from_value(serde_json::json!({
            "base": {"case": "hexa_forward", "seed": 1},
            "axes": {"case.vehicle.adjacent_hub_distance_m": [3.0, 4.0], "sector": ["front", "port", "starboard"]}
        }))
        .unwrap();
        let points = expand(&request).unwrap();
        assert_eq!(points.len(), 6);
        assert_eq!(points[1]["sector"], "port", "the last axis varies fastest");
        assert_eq!(points[3]["case.vehicle.adjacent_hub_distance_m"], 4.0);
        let job = job_request(&request.base, &points[3]).unwrap();
        assert!(job.case.is_none());
        let text = job.case_toml.unwrap();
        let table: toml::Table = text.parse().unwrap();
        assert_eq!(table["vehicle"]["adjacent_hub_distance_m"].as_float(), Some(4.0));
        assert_eq!(table["case"]["name"].as_str(), Some("hexa_forward"));
        assert!(expand(&serde_json::from_value(serde_json::json!({})).unwrap()).is_err());
        let too_many =
            serde_json::json!({"axes": {"seed": (0..40).collect::<Vec<_>>(), "budget": (1..40).collect::<Vec<_>>()}});
        assert!(expand(&serde_json::from_value(too_many).unwrap()).unwrap_err().contains("more than"));
        assert!(csv_field("a,b") == "\"a,b\"" && csv_field("x") == "x");
    }
}
