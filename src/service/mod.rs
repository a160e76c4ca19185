//! The HTTP service: cached solutions, synchronous acoustic evaluations and optimisation jobs over
//! REST (axum on tokio). It calls only library functions (`pipeline`, `phasing`, `case`): nothing
//! is computed in a handler. CPU work runs on blocking threads behind a bounded pool, never on the
//! runtime's workers. See ARCHITECTURE.md for its invariants and README "Service" for the routes.

pub mod api;
pub mod error;
pub mod jobs;
pub mod payloads;
pub mod solutions;
pub mod store;
pub mod ui;

use axum::Router;
use axum::extract::{DefaultBodyLimit, MatchedPath, Request, State};
use axum::http::{HeaderName, HeaderValue, Method, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use jobs::Jobs;
use metrics_exporter_prometheus::PrometheusHandle;
use solutions::Solutions;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};
use store::{SqlStore, Store, StoreError};
use tokio::sync::Semaphore;
use tower::ServiceBuilder;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::compression::CompressionLayer;
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::TraceLayer;

/// Why the service did not start, or stopped serving ([`serve`], [`AppState::open`]).
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    /// Connecting, migrating or requeueing interrupted jobs in the store failed at start-up.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The solution payload store cannot be opened.
    #[error(transparent)]
    Payloads(#[from] payloads::PayloadError),
    /// The configuration is refused: listening beyond loopback without a bearer token.
    #[error("{0}")]
    Config(String),
    /// An I/O step failed: binding the address or serving.
    #[error("{what}: {source}")]
    Io {
        /// The step, e.g. `binding 0.0.0.0:8080`.
        what: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Restarting the interrupted solution builds failed ([`AppState::start`]).
    #[error("starting: {0}")]
    Start(String),
}

/// Limits of the service (defaults in [`Limits::default`], documented in the README).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest request body [bytes] (default 1 MiB): larger bodies get 413.
    pub max_body_bytes: usize,
    /// Most phase vectors in one evaluation request (default 1000).
    pub max_phase_vectors: usize,
    /// Jobs running at once (default 1: a job's batches already use every core through rayon).
    pub job_workers: usize,
    /// Most jobs waiting in the queue (default 64): further submissions get 429.
    pub max_queued_jobs: usize,
    /// Blocking CPU tasks at once for evaluations and cache loads (default: the core count).
    pub cpu_tasks: usize,
    /// Solution builds at once (default: half the cores, at least one). Builds take seconds to
    /// minutes, so they queue among themselves in a pool of their own and never in front of an
    /// evaluation, which takes milliseconds.
    pub build_tasks: usize,
    /// In-memory solution cache [bytes] (default 512 MiB); the disk cache is unbounded.
    pub cache_bytes: usize,
    /// Time allowed for one request (default 60 s; event streams are exempt): 408 after it.
    pub request_timeout: Duration,
    /// How long a worker's claim holds a job without a heartbeat (default 30 s): a job whose
    /// worker died is claimed by another this long after its last heartbeat.
    pub lease: Duration,
    /// How often a worker renews the leases of its running jobs and hears cancels asked of other
    /// processes (default 5 s).
    pub heartbeat: Duration,
}

impl Limits {
    /// The caps a request is validated against: the service's defaults with this server's phase
    /// vector limit.
    pub fn request_limits(&self) -> crate::pipeline::request::Limits {
        crate::pipeline::request::Limits {
            max_phase_vectors: self.max_phase_vectors,
            ..crate::pipeline::request::Limits::SERVICE
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_body_bytes: 1 << 20,
            max_phase_vectors: 1000,
            job_workers: 1,
            max_queued_jobs: 64,
            cpu_tasks: std::thread::available_parallelism().map_or(2, |n| n.get()),
            build_tasks: std::thread::available_parallelism().map_or(1, |n| (n.get() / 2).max(1)),
            cache_bytes: 512 << 20,
            request_timeout: Duration::from_secs(60),
            lease: Duration::from_secs(30),
            heartbeat: Duration::from_secs(5),
        }
    }
}

/// How to run the service.
#[derive(Debug, Clone)]
pub struct Config {
    /// Address to listen on; port 0 picks a free one. Beyond loopback it needs `token`.
    pub addr: SocketAddr,
    /// `sqlite://PATH` or `postgres://…`.
    pub database_url: String,
    /// Where solution payloads are stored.
    pub payloads: PayloadLocation,
    /// Bearer token of the mutating routes; required unless bound to a loopback address.
    pub token: Option<String>,
    /// Whether the read routes also need the token.
    pub protect_reads: bool,
    /// Sizes, counts and times the service allows.
    pub limits: Limits,
    /// What this process does: the API, the job workers, or both.
    pub role: Role,
}

/// Where a process stores solution payloads ([`payloads::Payloads`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PayloadLocation {
    /// A local directory (created when missing): one process, or several on one file system.
    Directory(PathBuf),
    /// `file:///DIR` or `s3://BUCKET/PREFIX` (credentials and endpoint from the `AWS_*`
    /// variables): shared by every process of a deployment.
    Url(String),
}

/// What a `serve` process does on a database it may share with others.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "snake_case")]
pub enum Role {
    /// The API and the job workers in one process (the default).
    #[default]
    All,
    /// The API only: jobs are stored for worker processes to run.
    Api,
    /// Job workers claiming from the database; the HTTP routes answer too (probes, metrics and
    /// the API on the same store).
    Worker,
}

/// The two pools of a solution store: long builds, short cache loads.
#[derive(Debug, Clone)]
pub struct Pools {
    /// Solution builds ([`Limits::build_tasks`]).
    pub builds: Cpu,
    /// Cache loads, shared with the evaluations ([`Limits::cpu_tasks`]).
    pub loads: Cpu,
}

/// A bounded pool for CPU work reached from async code.
#[derive(Debug, Clone)]
pub struct Cpu {
    permits: Arc<Semaphore>,
}

/// A task given to [`Cpu::run`] returned no value: it panicked, or the pool was closed.
#[derive(Debug, thiserror::Error)]
#[error("a CPU task failed: {0}")]
pub struct CpuError(String);

impl Cpu {
    /// A pool running at most `tasks` closures at once (at least 1).
    pub fn new(tasks: usize) -> Cpu {
        Cpu { permits: Arc::new(Semaphore::new(tasks.max(1))) }
    }

    /// Runs `f` on a blocking thread once a permit is free.
    pub async fn run<T: Send + 'static>(&self, f: impl FnOnce() -> T + Send + 'static) -> Result<T, CpuError> {
        let _permit = self.permits.acquire().await.map_err(|e| CpuError(e.to_string()))?;
        tokio::task::spawn_blocking(f).await.map_err(|e| CpuError(e.to_string()))
    }
}

/// Everything a handler reaches.
#[derive(Clone)]
pub struct AppState {
    /// Metadata of solutions, jobs and trials.
    pub store: Arc<dyn Store>,
    /// The solutions: builds, disk cache, in-memory LRU.
    pub solutions: Arc<Solutions>,
    /// The job runner: dispatcher, cancels, change events.
    pub jobs: Arc<Jobs>,
    /// The bounded pool for evaluations (and solution cache loads).
    pub cpu: Cpu,
    /// This server's limits ([`Config::limits`]).
    pub limits: Limits,
    /// Bearer token of the mutating routes (and, with `protect_reads`, the reads); `None`: no
    /// route asks for one.
    pub token: Option<Arc<str>>,
    /// Whether the read routes also need `token`.
    pub protect_reads: bool,
    /// Handle of the process-wide Prometheus recorder, rendered by `/metrics`.
    pub metrics: PrometheusHandle,
    /// What this process does ([`Config::role`]).
    pub role: Role,
}

/// The process-wide Prometheus recorder (installed once; several servers in one process share it).
fn prometheus() -> PrometheusHandle {
    static HANDLE: OnceLock<PrometheusHandle> = OnceLock::new();
    HANDLE
        .get_or_init(|| {
            let recorder = metrics_exporter_prometheus::PrometheusBuilder::new()
                .set_buckets(&[0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 10.0])
                .expect("non-empty buckets")
                .build_recorder();
            let handle = recorder.handle();
            if metrics::set_global_recorder(recorder).is_err() {
                tracing::warn!("a metrics recorder was installed already; /metrics stays empty");
            }
            handle
        })
        .clone()
}

impl AppState {
    /// Connects the store and applies migrations; the job dispatcher and the interrupted solution
    /// builds are started by [`AppState::start`]. Jobs left running by a process that died are not
    /// queued here (another process may be running them): their leases expire and a dispatcher
    /// claims them.
    pub async fn open(config: &Config) -> Result<AppState, ServiceError> {
        let payloads = match &config.payloads {
            PayloadLocation::Directory(dir) => payloads::Payloads::directory(dir)?,
            PayloadLocation::Url(url) => payloads::Payloads::from_url(url)?,
        };
        tracing::info!(location = payloads.location(), "solution payloads");
        let sql = Arc::new(SqlStore::connect(&config.database_url).await?);
        let store: Arc<dyn Store> = sql.clone();
        let cpu = Cpu::new(config.limits.cpu_tasks);
        let pools = Pools { builds: Cpu::new(config.limits.build_tasks), loads: cpu.clone() };
        let solutions = Arc::new(Solutions::new(store.clone(), payloads, pools, config.limits.cache_bytes));
        let leases = jobs::LeaseSettings::new(config.limits.lease, config.limits.heartbeat);
        tracing::info!(owner = %leases.owner, role = %config.role, "worker identity");
        let jobs = Jobs::new(store.clone(), solutions.clone(), config.limits.job_workers.max(1), leases);
        if config.role != Role::Api {
            let jobs = Arc::downgrade(&jobs);
            sql.listen_for_jobs(move || {
                if let Some(j) = jobs.upgrade() {
                    j.wake();
                }
            });
        }
        Ok(AppState {
            store,
            solutions,
            jobs,
            cpu,
            limits: config.limits,
            token: config.token.as_deref().map(Arc::from),
            protect_reads: config.protect_reads,
            metrics: prometheus(),
            role: config.role,
        })
    }

    /// Starts the job dispatcher (not in the `api` role) and the interrupted solution builds.
    pub async fn start(&self) -> Result<(), ServiceError> {
        let resumed = self.solutions.resume_builds().await.map_err(|e| ServiceError::Start(e.to_string()))?;
        if resumed > 0 {
            tracing::info!(solutions = resumed, "interrupted solution builds restarted");
        }
        if self.role != Role::Api {
            self.jobs.start();
        }
        Ok(())
    }
}

static REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// The router with every layer: request ids, tracing, metrics, problem documents, panics caught,
/// body limit, timeout (not on event streams), compression, auth. CORS stays off: no
/// cross-origin headers are sent, so browsers keep other origins out.
pub fn app(state: AppState) -> Router {
    let (api, _) = api::router(state.limits.request_timeout).split_for_parts();
    let openapi_json = api::openapi_json();
    let limits = state.limits;
    api.route(
        "/openapi.json",
        axum::routing::get(move || {
            let body = openapi_json.clone();
            async move { ([(header::CONTENT_TYPE, HeaderValue::from_static("application/json"))], body) }
        }),
    )
    .merge(ui::router())
    .method_not_allowed_fallback(|| async {
        error::AppError::new(error::ErrorClass::MethodNotAllowed, "method not allowed on this route")
    })
    .fallback(|| async { error::AppError::new(error::ErrorClass::NotFound, "no such route") })
    .layer(middleware::from_fn_with_state(state.clone(), auth))
    .layer(DefaultBodyLimit::max(limits.max_body_bytes))
    .layer(
        ServiceBuilder::new()
            .layer(SetRequestIdLayer::new(REQUEST_ID.clone(), MakeRequestUuid))
            .layer(TraceLayer::new_for_http().make_span_with(|request: &Request| {
                let id = request.headers().get(&REQUEST_ID).and_then(|v| v.to_str().ok()).unwrap_or("-");
                tracing::info_span!("request", method = %request.method(), uri = %request.uri(), request_id = %id)
            }))
            .layer(PropagateRequestIdLayer::new(REQUEST_ID.clone()))
            // outside the problem rewriting, which reads the bodies it replaces
            .layer(CompressionLayer::new())
            .layer(middleware::from_fn(record_metrics))
            .layer(middleware::from_fn(error::problem_responses))
            .layer(CatchPanicLayer::custom(error::panic_response))
            .layer(RequestBodyLimitLayer::new(limits.max_body_bytes)),
    )
    .with_state(state)
}

/// Wraps the timeout layer so that it answers 408 (rewritten to a problem by the outer layers).
pub fn timeout_layer(timeout: Duration) -> TimeoutLayer {
    TimeoutLayer::with_status_code(axum::http::StatusCode::REQUEST_TIMEOUT, timeout)
}

async fn record_metrics(request: Request, next: Next) -> Response {
    let started = Instant::now();
    let route = request.extensions().get::<MatchedPath>().map_or("unmatched", |p| p.as_str()).to_string();
    let method = request.method().as_str().to_string();
    let response = next.run(request).await;
    let status = response.status().as_u16().to_string();
    metrics::counter!("rotorphase_http_requests_total", "method" => method.clone(), "route" => route.clone(), "status" => status)
        .increment(1);
    metrics::histogram!("rotorphase_http_request_seconds", "method" => method, "route" => route)
        .record(started.elapsed().as_secs_f64());
    response
}

/// Whether `request` needs the bearer token: every mutating route, and the reads when protected.
/// Evaluations and listening records are POSTs that change nothing and count as reads.
fn needs_token(method: &Method, path: &str, protect_reads: bool) -> bool {
    let read = matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS);
    // the dashboard's page and assets are public; its data come through the routes below
    let open = matches!(path, "/healthz" | "/readyz" | "/metrics" | "/openapi.json") || (read && ui::is_ui_path(path));
    if open {
        return false;
    }
    let evaluation =
        path.starts_with("/v1/solutions/") && (path.ends_with("/evaluations") || path.ends_with("/listen"));
    let mutating = !(read || evaluation);
    mutating || protect_reads
}

/// Constant-time comparison (`subtle`): the time taken does not tell how much of a guess was right
/// (only whether its length was).
fn same_token(given: &[u8], expected: &[u8]) -> bool {
    use subtle::ConstantTimeEq;
    given.ct_eq(expected).into()
}

async fn auth(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let Some(token) = &state.token else { return next.run(request).await };
    if !needs_token(request.method(), request.uri().path(), state.protect_reads) {
        return next.run(request).await;
    }
    let given = request.headers().get(header::AUTHORIZATION).and_then(|v| v.to_str().ok());
    match given.and_then(|v| v.strip_prefix("Bearer ")) {
        Some(t) if same_token(t.as_bytes(), token.as_bytes()) => next.run(request).await,
        Some(_) => unauthorized("the bearer token is not valid"),
        None => unauthorized("this route needs `Authorization: Bearer <token>`"),
    }
}

fn unauthorized(detail: &str) -> Response {
    let mut r = error::AppError::new(error::ErrorClass::Unauthorized, detail).into_response();
    r.headers_mut().insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
    r
}

/// Runs the service until SIGTERM or Ctrl-C: then stops accepting, ends event streams, lets
/// running jobs checkpoint (they resume on the next start) and returns. `on_listen` hears the
/// bound address (port 0 picks a free one).
pub async fn serve(config: Config, on_listen: impl FnOnce(SocketAddr)) -> Result<(), ServiceError> {
    if config.token.is_none() && !config.addr.ip().is_loopback() {
        return Err(ServiceError::Config(format!(
            "refusing to listen on {} without a bearer token: set ROTORPHASE_TOKEN or --token-file, or bind to loopback",
            config.addr
        )));
    }
    let state = AppState::open(&config).await?;
    state.start().await?;
    let listener = tokio::net::TcpListener::bind(config.addr)
        .await
        .map_err(|source| ServiceError::Io { what: format!("binding {}", config.addr), source })?;
    let local = listener.local_addr().map_err(|source| ServiceError::Io { what: "local address".into(), source })?;
    on_listen(local);
    let jobs = state.jobs.clone();
    let router = app(state);
    let shutdown = async move {
        stop_signal().await;
        tracing::info!("stopping: ending event streams, checkpointing running jobs");
        // raising the flag ends event streams and the dispatcher; running jobs checkpoint
        jobs.shutdown(Duration::from_secs(20)).await;
    };
    axum::serve(listener, router)
        .with_graceful_shutdown(shutdown)
        .await
        .map_err(|source| ServiceError::Io { what: "serving".into(), source })?;
    tracing::info!("stopped");
    Ok(())
}

async fn stop_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = terminate => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn which_routes_need_the_token() {
        let cases = [
            (Method::POST, "/v1/jobs", false, true),
            (Method::DELETE, "/v1/solutions/ab", false, true),
            (Method::POST, "/v1/jobs/ab/cancel", false, true),
            (Method::POST, "/v1/solutions/ab/evaluations", false, false),
            (Method::POST, "/v1/solutions/ab/listen", false, false),
            (Method::POST, "/v1/solutions/ab/listen", true, true),
            (Method::POST, "/v1/flyovers", false, true),
            (Method::GET, "/v1/jobs", false, false),
            (Method::GET, "/v1/jobs", true, true),
            (Method::GET, "/healthz", true, false),
            (Method::GET, "/", true, false),
            (Method::GET, "/ui/0.1.0/app.js", true, false),
            (Method::GET, "/v1/solutions/ab/grids/ground", true, true),
            (Method::POST, "/ui/0.1.0/app.js", false, true),
        ];
        for (method, path, protect, expected) in cases {
            assert_eq!(needs_token(&method, path, protect), expected, "{method} {path}");
        }
        assert!(same_token(b"secret", b"secret"));
        assert!(!same_token(b"secreT", b"secret"));
        assert!(!same_token(b"secret1", b"secret"));
    }
}
