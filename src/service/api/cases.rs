//! The shipped case files.

use super::*;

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

/// The shipped cases.
#[utoipa::path(get, path = "/v1/cases", tag = "cases", responses((status = 200, body = CaseList)))]
pub(super) async fn list_cases() -> Result<Json<CaseList>, AppError> {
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
    ))]
pub(super) async fn get_case(Path(name): Path<String>) -> Result<Json<CaseDetail>, AppError> {
    let (n, text) =
        shipped::CASES.iter().find(|(n, _)| *n == name).ok_or_else(|| AppError::not_found(format!("case {name}")))?;
    let case = shipped::case(n).expect("listed").map_err(AppError::internal)?;
    Ok(Json(CaseDetail { summary: summarise(&case), toml: text.to_string() }))
}
