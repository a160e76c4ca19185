//! The one error type at the HTTP boundary: every non-2xx answer is an RFC 9457
//! `application/problem+json` document whose `type` names a stable error class. Axum's own
//! rejections (JSON body, path, query) go through the wrapping extractors here, and responses made
//! by layers (body limit, timeout, unknown route) are rewritten by [`problem_responses`].

use axum::extract::rejection::{JsonRejection, PathRejection, QueryRejection};
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::{HeaderValue, StatusCode, header, request::Parts};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// Media type of every error body; [`problem_responses`] leaves responses that carry it alone.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// An RFC 9457 problem document.
#[derive(Debug, Clone, Serialize, serde::Deserialize, utoipa::ToSchema)]
pub struct Problem {
    /// Stable identifier of the error class, e.g. `urn:rotorphase:problem:not-found`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Short summary of the class.
    pub title: String,
    /// The HTTP status code.
    pub status: u16,
    /// What went wrong with this request.
    pub detail: String,
}

/// The error classes; each has one `type` URI (its kebab-case name) and one status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::IntoStaticStr, strum::VariantArray)]
#[strum(serialize_all = "kebab-case")]
pub enum ErrorClass {
    /// 400: malformed JSON, a bad path or query (page size or token, trial range), or a client
    /// error status made by a layer that has no class of its own.
    BadRequest,
    /// 401: a route that needs the bearer token got none or a wrong one (with
    /// `WWW-Authenticate: Bearer`).
    Unauthorized,
    /// 404: no such route, case, solution or job.
    NotFound,
    /// 405: the route exists but does not take this method.
    MethodNotAllowed,
    /// 406: only a 406 made outside the handlers, rewritten by [`problem_responses`].
    NotAcceptable,
    /// 408: the request ran past [`Limits::request_timeout`](super::Limits::request_timeout).
    Timeout,
    /// 409: the target's state forbids the request: a solution still being built, failed, or used
    /// by a live job; a job with no result (yet), not finished (delete) or finished (cancel).
    Conflict,
    /// 412: only a 412 made outside the handlers, rewritten by [`problem_responses`].
    PreconditionFailed,
    /// 413: the body is larger than [`Limits::max_body_bytes`](super::Limits::max_body_bytes).
    PayloadTooLarge,
    /// 415: a JSON body without `Content-Type: application/json`.
    UnsupportedMediaType,
    /// 422: well-formed but refused: a body of the wrong shape, an unknown case or field, a bad
    /// grid, sector, phase vector or budget, an idempotency key reused with another body.
    Validation,
    /// 429: [`Limits::max_queued_jobs`](super::Limits::max_queued_jobs) jobs are queued already
    /// (with `Retry-After`).
    QueueFull,
    /// 500: the server itself failed (store, panic, unreadable stored data); the cause is logged
    /// and the body is generic.
    Internal,
    /// A computation failed (a simulation diverged, a surrogate could not be fitted): 500 with
    /// the reason, unlike [`ErrorClass::Internal`]'s generic body.
    ComputationFailed,
    /// 503: the store is unreachable or not fully migrated (`/readyz`).
    Unavailable,
}

impl ErrorClass {
    /// The HTTP status the class is answered with.
    pub fn status(self) -> StatusCode {
        match self {
            ErrorClass::BadRequest => StatusCode::BAD_REQUEST,
            ErrorClass::Unauthorized => StatusCode::UNAUTHORIZED,
            ErrorClass::NotFound => StatusCode::NOT_FOUND,
            ErrorClass::MethodNotAllowed => StatusCode::METHOD_NOT_ALLOWED,
            ErrorClass::NotAcceptable => StatusCode::NOT_ACCEPTABLE,
            ErrorClass::Timeout => StatusCode::REQUEST_TIMEOUT,
            ErrorClass::Conflict => StatusCode::CONFLICT,
            ErrorClass::PreconditionFailed => StatusCode::PRECONDITION_FAILED,
            ErrorClass::PayloadTooLarge => StatusCode::PAYLOAD_TOO_LARGE,
            ErrorClass::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            ErrorClass::Validation => StatusCode::UNPROCESSABLE_ENTITY,
            ErrorClass::QueueFull => StatusCode::TOO_MANY_REQUESTS,
            ErrorClass::Internal | ErrorClass::ComputationFailed => StatusCode::INTERNAL_SERVER_ERROR,
            ErrorClass::Unavailable => StatusCode::SERVICE_UNAVAILABLE,
        }
    }

    fn slug(self) -> &'static str {
        self.into()
    }

    /// The problem `type`: `urn:rotorphase:problem:` and the class's kebab-case name.
    pub fn type_uri(self) -> String {
        format!("urn:rotorphase:problem:{}", self.slug())
    }

    /// The class of an error status made outside the handlers.
    fn of_status(status: StatusCode) -> ErrorClass {
        match status.as_u16() {
            401 => ErrorClass::Unauthorized,
            404 => ErrorClass::NotFound,
            405 => ErrorClass::MethodNotAllowed,
            406 => ErrorClass::NotAcceptable,
            408 => ErrorClass::Timeout,
            409 => ErrorClass::Conflict,
            412 => ErrorClass::PreconditionFailed,
            413 => ErrorClass::PayloadTooLarge,
            415 => ErrorClass::UnsupportedMediaType,
            422 => ErrorClass::Validation,
            429 => ErrorClass::QueueFull,
            503 => ErrorClass::Unavailable,
            s if s >= 500 => ErrorClass::Internal,
            _ => ErrorClass::BadRequest,
        }
    }
}

/// A failed request: its class, what to tell the client, and optionally when to retry.
#[derive(Debug)]
pub struct AppError {
    /// The class: the problem's `type`, `title` and status.
    pub class: ErrorClass,
    /// The problem's `detail`, sent to the client as it is.
    pub detail: String,
    /// Sent as `Retry-After` when set [s].
    pub retry_after_s: Option<u64>,
}

impl AppError {
    /// An error of `class` telling `detail`, without `Retry-After`.
    pub fn new(class: ErrorClass, detail: impl Into<String>) -> Self {
        AppError { class, detail: detail.into(), retry_after_s: None }
    }

    /// 404: `{what} does not exist`.
    pub fn not_found(what: impl std::fmt::Display) -> Self {
        Self::new(ErrorClass::NotFound, format!("{what} does not exist"))
    }

    /// 422: the input is well-formed but refused, for the reason `detail`.
    pub fn validation(detail: impl Into<String>) -> Self {
        Self::new(ErrorClass::Validation, detail)
    }

    /// 409: the target's state forbids the request, as `detail` says.
    pub fn conflict(detail: impl Into<String>) -> Self {
        Self::new(ErrorClass::Conflict, detail)
    }

    /// A failure of the server itself: logged with its cause, answered with a generic body.
    pub fn internal(cause: impl std::fmt::Display) -> Self {
        tracing::error!(%cause, "internal error");
        Self::new(ErrorClass::Internal, "the server failed to handle the request; the cause is logged")
    }

    /// The same error telling the client to retry after `seconds` [s].
    pub fn retry_after(mut self, seconds: u64) -> Self {
        self.retry_after_s = Some(seconds);
        self
    }
}

impl From<super::store::StoreError> for AppError {
    fn from(e: super::store::StoreError) -> Self {
        AppError::internal(e)
    }
}

/// The problem+json response of a class and detail.
pub fn problem(class: ErrorClass, detail: &str) -> Response {
    let body = Problem {
        kind: class.type_uri(),
        title: class.status().canonical_reason().unwrap_or("Error").to_string(),
        status: class.status().as_u16(),
        detail: detail.to_string(),
    };
    let mut response = (class.status(), axum::Json(body)).into_response();
    response.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
    response
}

impl IntoResponse for AppError {
    fn into_response(self) -> Response {
        if self.class.status().is_client_error() {
            tracing::debug!(detail = %self.detail, "rejected request");
        }
        let mut response = problem(self.class, &self.detail);
        if let Some(s) = self.retry_after_s {
            response.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        response
    }
}

/// `axum::Json` whose rejections are problems: malformed JSON 400, wrong shape 422, wrong content
/// type 415, too large 413.
#[derive(Debug, Clone, Copy, Default)]
pub struct Json<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for Json<T> {
    type Rejection = AppError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        match axum::Json::<T>::from_request(req, state).await {
            Ok(axum::Json(v)) => Ok(Json(v)),
            Err(rejection) => Err(json_rejection(rejection)),
        }
    }
}

impl<T: Serialize> IntoResponse for Json<T> {
    fn into_response(self) -> Response {
        axum::Json(self.0).into_response()
    }
}

fn json_rejection(rejection: JsonRejection) -> AppError {
    let class = match &rejection {
        JsonRejection::JsonDataError(_) => ErrorClass::Validation,
        JsonRejection::JsonSyntaxError(_) => ErrorClass::BadRequest,
        JsonRejection::MissingJsonContentType(_) => ErrorClass::UnsupportedMediaType,
        other if other.status() == StatusCode::PAYLOAD_TOO_LARGE => ErrorClass::PayloadTooLarge,
        _ => ErrorClass::BadRequest,
    };
    AppError::new(class, rejection.body_text())
}

/// `axum::extract::Path` with problem rejections (400).
#[derive(Debug)]
pub struct Path<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned + Send> FromRequestParts<S> for Path<T> {
    type Rejection = AppError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        match axum::extract::Path::<T>::from_request_parts(parts, state).await {
            Ok(axum::extract::Path(v)) => Ok(Path(v)),
            Err(rejection) => Err(path_rejection(rejection)),
        }
    }
}

fn path_rejection(rejection: PathRejection) -> AppError {
    AppError::new(ErrorClass::BadRequest, rejection.body_text())
}

/// `axum::extract::Query` with problem rejections (400).
#[derive(Debug)]
pub struct Query<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequestParts<S> for Query<T> {
    type Rejection = AppError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        match axum::extract::Query::<T>::from_request_parts(parts, state).await {
            Ok(axum::extract::Query(v)) => Ok(Query(v)),
            Err(rejection) => Err(query_rejection(rejection)),
        }
    }
}

fn query_rejection(rejection: QueryRejection) -> AppError {
    AppError::new(ErrorClass::BadRequest, rejection.body_text())
}

/// Rewrites error responses that are not problem documents yet (made by layers or the router:
/// body limit, timeout, unknown route, method not allowed) into problems of their status.
pub async fn problem_responses(request: Request, next: Next) -> Response {
    let response = next.run(request).await;
    let status = response.status();
    if !(status.is_client_error() || status.is_server_error()) {
        return response;
    }
    let is_problem =
        response.headers().get(header::CONTENT_TYPE).is_some_and(|v| v.as_bytes() == PROBLEM_JSON.as_bytes());
    if is_problem {
        return response;
    }
    let (parts, body) = response.into_parts();
    let text = axum::body::to_bytes(body, 64 * 1024).await.unwrap_or_default();
    let class = ErrorClass::of_status(status);
    let detail = match String::from_utf8_lossy(&text).trim() {
        "" => status.canonical_reason().unwrap_or("error").to_string(),
        t => t.to_string(),
    };
    let mut rewritten = problem(class, &detail);
    *rewritten.status_mut() = status;
    for name in [header::ALLOW, header::RETRY_AFTER, header::WWW_AUTHENTICATE] {
        if let Some(v) = parts.headers.get(&name) {
            rewritten.headers_mut().insert(name, v.clone());
        }
    }
    rewritten
}

/// A panic in a handler: 500 with a generic body, the server keeps running.
pub fn panic_response(cause: Box<dyn std::any::Any + Send + 'static>) -> Response {
    let message = cause
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| cause.downcast_ref::<&str>().copied())
        .unwrap_or("(no message)");
    tracing::error!(panic = message, "handler panicked");
    problem(ErrorClass::Internal, "the server failed to handle the request; the cause is logged")
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::body::Body;
    use axum::routing::get;
    use tower::ServiceExt;

    /// A panicking handler is answered 500 with a problem document, and the service keeps serving.
    #[tokio::test]
    async fn a_panic_is_a_problem_not_a_crash() {
        async fn boom() -> &'static str {
            panic!("deliberate")
        }
        let router = axum::Router::new()
            .route("/boom", get(boom))
            .route("/fine", get(|| async { "fine" }))
            .layer(tower_http::catch_panic::CatchPanicLayer::custom(panic_response));
        let request = |uri: &str| Request::builder().uri(uri).body(Body::empty()).unwrap();
        let response = router.clone().oneshot(request("/boom")).await.unwrap();
        assert_eq!(response.status(), StatusCode::INTERNAL_SERVER_ERROR);
        assert_eq!(response.headers()[header::CONTENT_TYPE], PROBLEM_JSON);
        let body = axum::body::to_bytes(response.into_body(), 4096).await.unwrap();
        let problem: Problem = serde_json::from_slice(&body).unwrap();
        assert_eq!((problem.kind.as_str(), problem.status), ("urn:rotorphase:problem:internal", 500));
        assert_eq!(router.oneshot(request("/fine")).await.unwrap().status(), StatusCode::OK);
    }

    /// Responses made outside the handlers become problems of their status.
    #[tokio::test]
    async fn layer_errors_become_problems() {
        let router = axum::Router::new()
            .route("/teapot", get(|| async { (StatusCode::IM_A_TEAPOT, "short and stout") }))
            .layer(axum::middleware::from_fn(problem_responses));
        let response = router.oneshot(Request::builder().uri("/teapot").body(Body::empty()).unwrap()).await.unwrap();
        assert_eq!(response.status(), StatusCode::IM_A_TEAPOT);
        let body = axum::body::to_bytes(response.into_body(), 4096).await.unwrap();
        let problem: Problem = serde_json::from_slice(&body).unwrap();
        assert_eq!(
            (problem.kind.as_str(), problem.detail.as_str()),
            ("urn:rotorphase:problem:bad-request", "short and stout")
        );
    }
}
