//! Persistence of solution metadata, jobs, trials and results behind the [`Store`] trait. The one
//! implementation, [`SqlStore`], runs the same portable SQL on SQLite (the default, a file created
//! on first start) and PostgreSQL through sqlx's `Any` driver; migrations live in `migrations/`.
//! Every write is committed before the call returns, so what a handler acknowledges is on disk.

use futures_util::future::BoxFuture;
use sqlx::any::{AnyPoolOptions, AnyRow};
use sqlx::{AnyPool, Row};
use std::time::{SystemTime, UNIX_EPOCH};

/// Why a store call failed. The HTTP handlers answer every one of these 500 (`/readyz`: 503).
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The database failed a query or the connection (unreachable, locked past the busy timeout,
    /// a constraint other than the idempotency key's).
    #[error("database: {0}")]
    Database(#[from] sqlx::Error),
    /// Applying the migrations failed in [`SqlStore::connect`].
    #[error("migrations: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    /// The database URL is neither `sqlite:…` nor `postgres://…`/`postgresql://…`; returned by
    /// [`SqlStore::connect`] before anything is opened.
    #[error("database URL `{0}`: expected sqlite://PATH or postgres://…")]
    Url(String),
    /// What the database holds is not what this version wrote: an unknown state or status name,
    /// fewer migrations applied than it ships ([`Store::ready`]), or a job gone right after its
    /// insert.
    #[error("stored row is malformed: {0}")]
    Malformed(String),
    /// A worker's write named an attempt that is no longer the job's: its lease expired and
    /// another worker claimed the job (or a shutdown released it). Nothing was written.
    #[error("job {0}: the lease is lost (another attempt holds the job)")]
    LeaseLost(String),
}

/// What every [`Store`] method returns: a boxed future of its value or a [`StoreError`], boxed so
/// that the trait stays object-safe (the service holds an `Arc<dyn Store>`).
pub type StoreResult<'a, T> = BoxFuture<'a, Result<T, StoreError>>;

spelled_enum! {
/// States of a job; `queued`, `running` and `cancelling` are live, the rest final.
#[derive(utoipa::ToSchema)]
pub enum JobState {
    /// Stored and waiting for a worker slot: [`Store::claim_next`] moves the oldest to `running`;
    /// a cancel moves it straight to `cancelled`. A job a shutdown interrupted comes back here
    /// ([`Store::release`]).
    Queued,
    /// Claimed by a worker under a lease it renews ([`Store::heartbeat`]); the worker commits its
    /// trials batch by batch. Leaves for `succeeded` or `failed` when the run ends, for
    /// `cancelling` on a cancel, back to `queued` on a shutdown; when its worker dies the lease
    /// expires and another worker claims it (then resumed from its trials).
    Running,
    /// Cancelled while running: the worker stops after its current batch (or confirm revolution)
    /// and stores `cancelled` (`failed` if the run errs first). Left `cancelling` by a worker that
    /// died, it is claimed again once the lease expires and cancelled at once.
    Cancelling,
    /// Final: the search, and the confirm when asked for, ran to the end; `result` holds the
    /// report. Only [`Store::delete_job`] removes it.
    Succeeded,
    /// Final: the run raised an error (stored request unreadable, solution failed, a pipeline or
    /// store error); `error` says why.
    Failed,
    /// Final: cancelled by a user, while queued (no result) or while running (the report of the
    /// search so far as `result`, when it made any evaluation).
    Cancelled,
}
}

impl JobState {
    /// Every state.
    pub const ALL: &[JobState] = <JobState as strum::VariantArray>::VARIANTS;

    /// The state's name, as stored and served.
    pub fn as_str(self) -> &'static str {
        self.into()
    }

    /// The state of a name, as [`JobState::as_str`] spells it.
    pub fn parse(text: &str) -> Option<JobState> {
        text.parse().ok()
    }

    /// Whether the job has ended (succeeded, failed or cancelled).
    pub fn is_final(self) -> bool {
        matches!(self, JobState::Succeeded | JobState::Failed | JobState::Cancelled)
    }
}

spelled_enum! {
/// Build state of a solution.
#[derive(utoipa::ToSchema)]
pub enum SolutionStatus {
    /// Registered, its build running (a build a stop interrupted is restarted at start-up):
    /// evaluations are answered 409 with `Retry-After`, jobs wait for it, a delete is refused.
    Building,
    /// Built: the cache file is written and `summary` set; evaluations and jobs use it.
    Ready,
    /// The build failed; `error` says why. The next request for the same solution builds it again
    /// (back to `building`).
    Failed,
}
}

impl SolutionStatus {
    /// The status's name, as stored and served.
    pub fn as_str(self) -> &'static str {
        self.into()
    }

    fn parse(text: &str) -> Result<SolutionStatus, StoreError> {
        text.parse().map_err(|_| StoreError::Malformed(format!("solution status `{text}`")))
    }
}

/// A row of the `solutions` table: a solution's metadata (the payload is in its cache file).
#[derive(Debug, Clone, PartialEq)]
pub struct SolutionRow {
    /// Content hash of the solution's validated case, grids, harmonics, rotor model and model
    /// version (32 hex digits); the primary key and the cache file's name.
    pub id: String,
    /// Creation order (1 + the largest at insertion); list pages continue after a `seq`.
    pub seq: i64,
    /// Name of the case: the shipped case's, or the `name` in an inline case's TOML.
    pub case_name: String,
    /// The canonical request (JSON), enough to rebuild the solution.
    pub request: String,
    /// Build state: `building` on insertion, set by [`Store::set_solution`] when a build ends or
    /// is retried.
    pub status: SolutionStatus,
    /// JSON summary once ready.
    pub summary: Option<String>,
    /// Why the last build failed; set with `failed`, cleared when the build is retried.
    pub error: Option<String>,
    /// When the row was inserted, Unix time [ms].
    pub created_at_ms: i64,
    /// When the status was last set, Unix time [ms].
    pub updated_at_ms: i64,
}

/// A row of the `jobs` table: an optimisation job, its progress and its outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRow {
    /// Random id made at submission (32 hex digits): the `{id}` of `/v1/jobs/{id}`.
    pub id: String,
    /// Creation order (1 + the largest at insertion): the queue's order and the list pages'.
    pub seq: i64,
    /// The `Idempotency-Key` header the job was submitted with, unique among jobs; `None` without.
    pub idempotency_key: Option<String>,
    /// SHA-256 of the submitted body as the service re-serialises it (64 hex digits): a retry with
    /// the same idempotency key must match it.
    pub request_hash: String,
    /// The validated job request (JSON).
    pub request: String,
    /// The solution the job optimises on ([`SolutionRow::id`]).
    pub solution_id: String,
    /// Where the job is in its life; see [`JobState`].
    pub state: JobState,
    /// A user asked to cancel: set by the cancel route's transition and kept across a requeue, so
    /// a resumed job ends `cancelled`.
    pub cancel_requested: bool,
    /// Objective evaluations recorded so far (the last recorded trial's number); set with every
    /// batch by [`Store::record`].
    pub evaluations: i64,
    /// Most objective evaluations of the search, resolved at submission.
    pub budget: i64,
    /// Lowest sector mean OASPL among the recorded trials [dB]; `None` until one succeeds.
    pub best_value_db: Option<f64>,
    /// JSON array.
    pub best_phases_deg: Option<String>,
    /// JSON result document once finished with one.
    pub result: Option<String>,
    /// Why the job failed; set with `failed` by [`Store::finish`].
    pub error: Option<String>,
    /// How many times a worker has started the job (> 1 after a resume); the fencing token of
    /// the current attempt's writes ([`Lease::attempt`]).
    pub attempts: i64,
    /// The worker holding the job's lease ([`Lease::owner`]), kept when the job ends (the worker
    /// that finished it); `None` before the first claim and after a release.
    pub lease_owner: Option<String>,
    /// When that lease runs out unless renewed, Unix time [ms].
    pub lease_expires_at_ms: Option<i64>,
    /// The running full confirm's progress as its worker last reported it (JSON), else `None`.
    pub confirm_progress: Option<String>,
    /// Grows with every change; the ETag.
    pub version: i64,
    /// When the job was submitted, Unix time [ms].
    pub created_at_ms: i64,
    /// When the row last changed (state, progress or outcome), Unix time [ms].
    pub updated_at_ms: i64,
}

/// A job to insert with [`Store::insert_job`]: stored `queued` with no evaluations, `attempts` 0
/// and `version` 1.
#[derive(Debug, Clone, PartialEq)]
pub struct NewJob {
    /// Fresh random id (32 hex digits).
    pub id: String,
    /// The submission's `Idempotency-Key`, if any: an insert with a key already taken returns that
    /// job instead.
    pub idempotency_key: Option<String>,
    /// SHA-256 of the submitted body (64 hex digits), for [`JobRow::request_hash`].
    pub request_hash: String,
    /// The validated job request, a [`JobSpec`](super::jobs::JobSpec) as JSON.
    pub request: String,
    /// The solution the job optimises on.
    pub solution_id: String,
    /// Most objective evaluations, resolved by validation.
    pub budget: i64,
}

/// The outcome of inserting a job with an idempotency key.
#[derive(Debug, Clone, PartialEq)]
pub enum Inserted {
    /// No job had the key (or there was none): the row just inserted, `queued`.
    New(JobRow),
    /// A job with this key exists already.
    Existing(JobRow),
}

/// A row of the `trials` table: one objective evaluation of a job, keyed by job and `evaluation`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialRow {
    /// 1-based position in the job's history; a job's trials are numbered 1, 2, … without gaps.
    pub evaluation: i64,
    /// 1-based ask-tell round of the optimiser that proposed the point.
    pub iteration: i64,
    /// The optimiser's variables [rad], exact: the hex of each f64's bits, comma-separated.
    pub point: String,
    /// JSON array of the full phase vector [deg].
    pub phases_deg: String,
    /// Sector mean OASPL [dB]; `None` when the evaluation failed.
    pub value_db: Option<f64>,
    /// Why the evaluation failed; `None` when it succeeded.
    pub error: Option<String>,
}

/// Where a job's progress stands after a batch of trials.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    /// Evaluations recorded, the last trial's number: stored as [`JobRow::evaluations`].
    pub evaluations: i64,
    /// Lowest sector mean OASPL so far, the replayed trials included [dB].
    pub best_value_db: Option<f64>,
    /// The full phase vector of that value, a JSON array [deg].
    pub best_phases_deg: Option<String>,
}

/// A final or intermediate state change of a job.
#[derive(Debug, Clone, PartialEq)]
pub struct Finish {
    /// The state the job moves to (the runner stores `succeeded`, `failed` or `cancelled`).
    pub state: JobState,
    /// The report (JSON) to store as [`JobRow::result`]; `None` after a failure or a cancel before
    /// any evaluation.
    pub result: Option<String>,
    /// The failure to store as [`JobRow::error`]; `None` unless the job failed.
    pub error: Option<String>,
}

/// A row of the `studies` table: a fan-out of jobs, one per point.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRow {
    /// Fresh random id (32 hex digits).
    pub id: String,
    /// The study's label, as submitted (may be empty).
    pub name: String,
    /// The submitted study request (JSON).
    pub request: String,
    /// Each point's own fields (JSON array of objects), in order.
    pub points: String,
    /// The job of each point (JSON array of ids), in the points' order.
    pub job_ids: String,
    /// When the study was submitted, Unix time [ms].
    pub created_at_ms: i64,
}

/// A worker's hold on a claimed job: every write of the run names it, and lands only while the
/// job's `attempts` still equals `attempt` (a stalled worker whose job was claimed again writes
/// nothing).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lease {
    /// The job.
    pub job_id: String,
    /// The claiming worker's name (host, process and a random part).
    pub owner: String,
    /// The attempt number the claim set.
    pub attempt: i64,
}

/// What a heartbeat found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Beat {
    /// The lease is renewed; `cancel` when a user asked to cancel the job.
    Held {
        /// A user asked to cancel the job.
        cancel: bool,
    },
    /// The job is another attempt's (or no longer exists): stop without writing.
    Lost,
}

/// What the service keeps. Methods commit before they resolve.
pub trait Store: Send + Sync + 'static {
    /// Reachable and migrated.
    fn ready(&self) -> StoreResult<'_, ()>;

    /// Inserts solution `id` as `building` with the next `seq` and returns its row; `None`, and
    /// nothing written, when a solution with this id exists.
    fn insert_solution(&self, id: &str, case_name: &str, request: &str) -> StoreResult<'_, Option<SolutionRow>>;
    /// The solution `id`; `None` when there is none.
    fn solution(&self, id: &str) -> StoreResult<'_, Option<SolutionRow>>;
    /// Ordered by creation, after `after_seq`.
    fn solutions(&self, after_seq: i64, limit: i64) -> StoreResult<'_, Vec<SolutionRow>>;
    /// Replaces the status, summary and error of solution `id` (`None` clears) and stamps
    /// `updated_at`; an unknown id changes nothing.
    fn set_solution(
        &self,
        id: &str,
        status: SolutionStatus,
        summary: Option<String>,
        error: Option<String>,
    ) -> StoreResult<'_, ()>;
    /// Deletes the row of solution `id` (its jobs stay); false when there was none.
    fn delete_solution(&self, id: &str) -> StoreResult<'_, bool>;
    /// Every solution still `building`, in creation order: at start-up, the builds a stop
    /// interrupted.
    fn solutions_building(&self) -> StoreResult<'_, Vec<SolutionRow>>;

    /// Inserts `job` as `queued` with the next `seq`; [`Inserted::Existing`] with the stored job,
    /// and nothing written, when its idempotency key is taken.
    fn insert_job(&self, job: NewJob) -> StoreResult<'_, Inserted>;
    /// The job `id`; `None` when there is none.
    fn job(&self, id: &str) -> StoreResult<'_, Option<JobRow>>;
    /// The job submitted with the idempotency key `key`, if any.
    fn job_by_key(&self, key: &str) -> StoreResult<'_, Option<JobRow>>;
    /// Ordered by creation, after `after_seq`, optionally in one state.
    fn jobs(&self, state: Option<JobState>, after_seq: i64, limit: i64) -> StoreResult<'_, Vec<JobRow>>;
    /// How many jobs are in one of `states`, which must not be empty (PostgreSQL refuses `IN ()`).
    fn count_jobs(&self, states: &[JobState]) -> StoreResult<'_, i64>;
    /// Jobs using a solution that are not final.
    fn live_jobs_of(&self, solution_id: &str) -> StoreResult<'_, i64>;
    /// Claims the oldest job that is queued, or live with an expired lease (its worker died or
    /// stalled), for `owner`: `running` (a `cancelling` one stays so, to be cancelled at once),
    /// the next attempt number, a lease of `lease_ms`.
    fn claim_next(&self, owner: &str, lease_ms: i64) -> StoreResult<'_, Option<JobRow>>;
    /// Renews `lease` for `lease_ms` and stores the confirm's progress; tells whether a cancel
    /// was asked for, or that the lease is lost.
    fn heartbeat(&self, lease: &Lease, lease_ms: i64, confirm_progress: Option<String>) -> StoreResult<'_, Beat>;
    /// Gives a job back to the queue at once (a shutdown): `queued`, `cancel_requested` kept (set
    /// when it was `cancelling`), no lease; false when the lease was lost already.
    fn release(&self, lease: &Lease) -> StoreResult<'_, bool>;
    /// Moves a job from one of `from` to `to`; false when it was in none of them.
    fn transition(&self, id: &str, from: &[JobState], to: JobState, cancel: bool) -> StoreResult<'_, bool>;
    /// Records trials (replacing any of the same evaluation) and the progress, in one transaction,
    /// if `lease` is still the job's ([`StoreError::LeaseLost`] and nothing written otherwise).
    fn record(&self, lease: &Lease, trials: Vec<TrialRow>, progress: Progress) -> StoreResult<'_, ()>;
    /// Sets the state, result and error of a running or cancelling job and ends its lease (the
    /// owner stays, as the worker that finished it), if
    /// `lease` is still the job's ([`StoreError::LeaseLost`] otherwise).
    fn finish(&self, lease: &Lease, finish: Finish) -> StoreResult<'_, ()>;
    /// At most `limit` trials of job `id` numbered above `after`, in order.
    fn trials(&self, id: &str, after: i64, limit: i64) -> StoreResult<'_, Vec<TrialRow>>;
    /// Keeps a finished refinement round's checkpoint (JSON), replacing one of the same round, if
    /// `lease` is still the job's.
    fn record_round(&self, lease: &Lease, round: i64, checkpoint: String) -> StoreResult<'_, ()>;
    /// The job's refinement checkpoints, in round order.
    fn rounds(&self, id: &str) -> StoreResult<'_, Vec<String>>;
    /// Deletes a final job and its trials; false when it is not final or does not exist.
    fn delete_job(&self, id: &str) -> StoreResult<'_, bool>;
    /// Stores a study whose jobs were inserted (`created_at_ms` and the sequence set here).
    fn insert_study(&self, study: StudyRow) -> StoreResult<'_, StudyRow>;
    /// The study `id`; `None` when there is none.
    fn study(&self, id: &str) -> StoreResult<'_, Option<StudyRow>>;
}

/// The current Unix time [ms] (0 for a clock before 1970): the stamp of every row.
pub fn now_ms() -> i64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as i64)
}

/// The store on an sqlx pool (SQLite or PostgreSQL).
#[derive(Debug, Clone)]
pub struct SqlStore {
    pool: AnyPool,
    /// PostgreSQL (row locks with `SKIP LOCKED`, `LISTEN`/`NOTIFY`) rather than SQLite (one
    /// writer at a time, polled).
    postgres: bool,
    /// The URL connected to (a listener opens a connection of its own).
    url: String,
}

/// The channel on which PostgreSQL tells idle workers that a job can be claimed.
const JOBS_CHANNEL: &str = "rotorphase_jobs";

static MIGRATOR: sqlx::migrate::Migrator = sqlx::migrate!("./migrations");

impl SqlStore {
    /// Connects (creating an SQLite file when missing) and applies the migrations.
    pub async fn connect(url: &str) -> Result<SqlStore, StoreError> {
        sqlx::any::install_default_drivers();
        let sqlite = url.starts_with("sqlite:");
        if !(sqlite || url.starts_with("postgres://") || url.starts_with("postgresql://")) {
            return Err(StoreError::Url(url.to_string()));
        }
        let url = if sqlite && !url.contains('?') { format!("{url}?mode=rwc") } else { url.to_string() };
        let pool = AnyPoolOptions::new()
            .max_connections(if sqlite { 4 } else { 8 })
            .after_connect(move |conn, _| {
                Box::pin(async move {
                    if sqlite {
                        // WAL lets readers go on while a job records trials; a writer waits its turn
                        sqlx::query("PRAGMA journal_mode = WAL").execute(&mut *conn).await?;
                        sqlx::query("PRAGMA busy_timeout = 10000").execute(&mut *conn).await?;
                        sqlx::query("PRAGMA synchronous = FULL").execute(&mut *conn).await?;
                    } else {
                        // a worker stopped inside a transaction (SIGSTOP, a stalled VM) would hold
                        // its job's row lock past the lease, and claims skip locked rows: the
                        // server ends such a session, its locks with it, after 5 s
                        sqlx::query("SET idle_in_transaction_session_timeout = '5s'").execute(&mut *conn).await?;
                    }
                    Ok(())
                })
            })
            .connect(&url)
            .await?;
        MIGRATOR.run(&pool).await?;
        Ok(SqlStore { pool, postgres: !sqlite, url })
    }

    /// Tells workers in every process that a job became claimable (PostgreSQL `NOTIFY`; nothing on
    /// SQLite, whose workers poll).
    async fn notify_workers(&self) -> Result<(), StoreError> {
        if self.postgres {
            sqlx::query(sql(format!("SELECT pg_notify('{JOBS_CHANNEL}', '')"))).execute(&self.pool).await?;
        }
        Ok(())
    }

    /// On PostgreSQL, runs `wake` whenever any process queues or releases a job (`LISTEN`), so
    /// that idle workers claim it at once rather than at their next poll; reconnects after a
    /// lost connection. `None` on SQLite.
    pub fn listen_for_jobs(&self, wake: impl Fn() + Send + Sync + 'static) -> Option<tokio::task::JoinHandle<()>> {
        if !self.postgres {
            return None;
        }
        let url = self.url.clone();
        Some(tokio::spawn(async move {
            loop {
                match sqlx::postgres::PgListener::connect(&url).await {
                    Ok(mut listener) => match listener.listen(JOBS_CHANNEL).await {
                        Ok(()) => {
                            // a job queued while no one listened is found by the next poll
                            wake();
                            while listener.recv().await.is_ok() {
                                wake();
                            }
                        }
                        Err(e) => tracing::warn!(error = %e, "listening for queued jobs"),
                    },
                    Err(e) => tracing::warn!(error = %e, "connecting the job listener"),
                }
                tokio::time::sleep(std::time::Duration::from_secs(1)).await;
            }
        }))
    }
}

const SOLUTION_COLUMNS: &str = "id, seq, case_name, request, status, summary, error, created_at, updated_at";
const JOB_COLUMNS: &str = "id, seq, idempotency_key, request_hash, request, solution_id, state, cancel_requested, \
     evaluations, budget, best_value_db, best_phases_deg, result, error, attempts, version, created_at, updated_at, \
     lease_owner, lease_expires_at, confirm_progress";

fn solution_row(row: &AnyRow) -> Result<SolutionRow, StoreError> {
    Ok(SolutionRow {
        id: row.try_get("id")?,
        seq: row.try_get("seq")?,
        case_name: row.try_get("case_name")?,
        request: row.try_get("request")?,
        status: SolutionStatus::parse(&row.try_get::<String, _>("status")?)?,
        summary: row.try_get("summary")?,
        error: row.try_get("error")?,
        created_at_ms: row.try_get("created_at")?,
        updated_at_ms: row.try_get("updated_at")?,
    })
}

fn job_row(row: &AnyRow) -> Result<JobRow, StoreError> {
    let state: String = row.try_get("state")?;
    Ok(JobRow {
        id: row.try_get("id")?,
        seq: row.try_get("seq")?,
        idempotency_key: row.try_get("idempotency_key")?,
        request_hash: row.try_get("request_hash")?,
        request: row.try_get("request")?,
        solution_id: row.try_get("solution_id")?,
        state: JobState::parse(&state).ok_or_else(|| StoreError::Malformed(format!("job state `{state}`")))?,
        cancel_requested: row.try_get::<i64, _>("cancel_requested")? != 0,
        evaluations: row.try_get("evaluations")?,
        budget: row.try_get("budget")?,
        best_value_db: row.try_get("best_value_db")?,
        best_phases_deg: row.try_get("best_phases_deg")?,
        result: row.try_get("result")?,
        error: row.try_get("error")?,
        attempts: row.try_get("attempts")?,
        lease_owner: row.try_get("lease_owner")?,
        lease_expires_at_ms: row.try_get("lease_expires_at")?,
        confirm_progress: row.try_get("confirm_progress")?,
        version: row.try_get("version")?,
        created_at_ms: row.try_get("created_at")?,
        updated_at_ms: row.try_get("updated_at")?,
    })
}

fn trial_row(row: &AnyRow) -> Result<TrialRow, StoreError> {
    Ok(TrialRow {
        evaluation: row.try_get("evaluation")?,
        iteration: row.try_get("iteration")?,
        point: row.try_get("point")?,
        phases_deg: row.try_get("phases_deg")?,
        value_db: row.try_get("value_db")?,
        error: row.try_get("error")?,
    })
}

/// `'a', 'b'` for an IN list of fixed state names (never user text).
fn state_list(states: &[JobState]) -> String {
    states.iter().map(|s| format!("'{}'", s.as_str())).collect::<Vec<_>>().join(", ")
}

/// A fenced write touched the job's row (`rows` is 1), else [`StoreError::LeaseLost`].
fn held(rows: u64, lease: &Lease) -> Result<(), StoreError> {
    if rows == 1 { Ok(()) } else { Err(StoreError::LeaseLost(lease.job_id.clone())) }
}

fn sql(text: String) -> sqlx::AssertSqlSafe<String> {
    sqlx::AssertSqlSafe(text)
}

impl Store for SqlStore {
    fn ready(&self) -> StoreResult<'_, ()> {
        Box::pin(async move {
            let applied: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM _sqlx_migrations WHERE success = TRUE")
                .fetch_one(&self.pool)
                .await?;
            let expected = MIGRATOR.iter().count() as i64;
            if applied < expected {
                return Err(StoreError::Malformed(format!("{applied} of {expected} migrations applied")));
            }
            Ok(())
        })
    }

    fn insert_solution(&self, id: &str, case_name: &str, request: &str) -> StoreResult<'_, Option<SolutionRow>> {
        let (id, case_name, request) = (id.to_string(), case_name.to_string(), request.to_string());
        Box::pin(async move {
            let now = now_ms();
            let inserted = sqlx::query(
                "INSERT INTO solutions (id, seq, case_name, request, status, created_at, updated_at) \
                 SELECT $1, COALESCE(MAX(seq), 0) + 1, $2, $3, 'building', $4, $4 FROM solutions \
                 WHERE TRUE ON CONFLICT (id) DO NOTHING",
            )
            .bind(&id)
            .bind(&case_name)
            .bind(&request)
            .bind(now)
            .execute(&self.pool)
            .await?
            .rows_affected();
            if inserted == 0 { Ok(None) } else { self.solution(&id).await }
        })
    }

    fn solution(&self, id: &str) -> StoreResult<'_, Option<SolutionRow>> {
        let id = id.to_string();
        Box::pin(async move {
            let q = sql(format!("SELECT {SOLUTION_COLUMNS} FROM solutions WHERE id = $1"));
            sqlx::query(q).bind(id).fetch_optional(&self.pool).await?.map(|r| solution_row(&r)).transpose()
        })
    }

    fn solutions(&self, after_seq: i64, limit: i64) -> StoreResult<'_, Vec<SolutionRow>> {
        Box::pin(async move {
            let q = sql(format!("SELECT {SOLUTION_COLUMNS} FROM solutions WHERE seq > $1 ORDER BY seq LIMIT $2"));
            let rows = sqlx::query(q).bind(after_seq).bind(limit).fetch_all(&self.pool).await?;
            rows.iter().map(solution_row).collect()
        })
    }

    fn set_solution(
        &self,
        id: &str,
        status: SolutionStatus,
        summary: Option<String>,
        error: Option<String>,
    ) -> StoreResult<'_, ()> {
        let id = id.to_string();
        Box::pin(async move {
            sqlx::query("UPDATE solutions SET status = $1, summary = $2, error = $3, updated_at = $4 WHERE id = $5")
                .bind(status.as_str())
                .bind(summary)
                .bind(error)
                .bind(now_ms())
                .bind(id)
                .execute(&self.pool)
                .await?;
            Ok(())
        })
    }

    fn delete_solution(&self, id: &str) -> StoreResult<'_, bool> {
        let id = id.to_string();
        Box::pin(async move {
            let n = sqlx::query("DELETE FROM solutions WHERE id = $1").bind(id).execute(&self.pool).await?;
            Ok(n.rows_affected() > 0)
        })
    }

    fn solutions_building(&self) -> StoreResult<'_, Vec<SolutionRow>> {
        Box::pin(async move {
            let q = sql(format!("SELECT {SOLUTION_COLUMNS} FROM solutions WHERE status = 'building' ORDER BY seq"));
            let rows = sqlx::query(q).fetch_all(&self.pool).await?;
            rows.iter().map(solution_row).collect()
        })
    }

    fn insert_job(&self, job: NewJob) -> StoreResult<'_, Inserted> {
        Box::pin(async move {
            let now = now_ms();
            // two API processes may take the same next `seq` at once: the loser inserts again
            let mut tries = 0;
            loop {
                let result = sqlx::query(
                    "INSERT INTO jobs (id, seq, idempotency_key, request_hash, request, solution_id, state, \
                     cancel_requested, evaluations, budget, attempts, version, created_at, updated_at) \
                     SELECT $1, COALESCE(MAX(seq), 0) + 1, $2, $3, $4, $5, 'queued', 0, 0, $6, 0, 1, $7, $7 FROM jobs",
                )
                .bind(&job.id)
                .bind(&job.idempotency_key)
                .bind(&job.request_hash)
                .bind(&job.request)
                .bind(&job.solution_id)
                .bind(job.budget)
                .bind(now)
                .execute(&self.pool)
                .await;
                match result {
                    Ok(_) => break,
                    Err(sqlx::Error::Database(e)) if e.is_unique_violation() => {
                        if job.idempotency_key.is_some() {
                            let q = sql(format!("SELECT {JOB_COLUMNS} FROM jobs WHERE idempotency_key = $1"));
                            if let Some(row) =
                                sqlx::query(q).bind(&job.idempotency_key).fetch_optional(&self.pool).await?
                            {
                                return Ok(Inserted::Existing(job_row(&row)?));
                            }
                        }
                        tries += 1;
                        if tries == 8 {
                            return Err(sqlx::Error::Database(e).into());
                        }
                    }
                    Err(e) => return Err(e.into()),
                }
            }
            self.notify_workers().await?;
            let row = self.job(&job.id).await?.ok_or_else(|| StoreError::Malformed("inserted job vanished".into()))?;
            Ok(Inserted::New(row))
        })
    }

    fn job(&self, id: &str) -> StoreResult<'_, Option<JobRow>> {
        let id = id.to_string();
        Box::pin(async move {
            let q = sql(format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = $1"));
            sqlx::query(q).bind(id).fetch_optional(&self.pool).await?.map(|r| job_row(&r)).transpose()
        })
    }

    fn job_by_key(&self, key: &str) -> StoreResult<'_, Option<JobRow>> {
        let key = key.to_string();
        Box::pin(async move {
            let q = sql(format!("SELECT {JOB_COLUMNS} FROM jobs WHERE idempotency_key = $1"));
            sqlx::query(q).bind(key).fetch_optional(&self.pool).await?.map(|r| job_row(&r)).transpose()
        })
    }

    fn jobs(&self, state: Option<JobState>, after_seq: i64, limit: i64) -> StoreResult<'_, Vec<JobRow>> {
        Box::pin(async move {
            let rows = match state {
                Some(s) => {
                    let q = sql(format!(
                        "SELECT {JOB_COLUMNS} FROM jobs WHERE state = $1 AND seq > $2 ORDER BY seq LIMIT $3"
                    ));
                    sqlx::query(q).bind(s.as_str()).bind(after_seq).bind(limit).fetch_all(&self.pool).await?
                }
                None => {
                    let q = sql(format!("SELECT {JOB_COLUMNS} FROM jobs WHERE seq > $1 ORDER BY seq LIMIT $2"));
                    sqlx::query(q).bind(after_seq).bind(limit).fetch_all(&self.pool).await?
                }
            };
            rows.iter().map(job_row).collect()
        })
    }

    fn count_jobs(&self, states: &[JobState]) -> StoreResult<'_, i64> {
        let q = sql(format!("SELECT COUNT(*) FROM jobs WHERE state IN ({})", state_list(states)));
        Box::pin(async move { Ok(sqlx::query_scalar(q).fetch_one(&self.pool).await?) })
    }

    fn live_jobs_of(&self, solution_id: &str) -> StoreResult<'_, i64> {
        let id = solution_id.to_string();
        let q = sql(format!(
            "SELECT COUNT(*) FROM jobs WHERE solution_id = $1 AND state IN ({})",
            state_list(&[JobState::Queued, JobState::Running, JobState::Cancelling])
        ));
        Box::pin(async move { Ok(sqlx::query_scalar(q).bind(id).fetch_one(&self.pool).await?) })
    }

    fn claim_next(&self, owner: &str, lease_ms: i64) -> StoreResult<'_, Option<JobRow>> {
        // one statement: the oldest job that is queued or whose lease ran out, taken with a new
        // attempt number and lease. PostgreSQL skips rows another worker is claiming; SQLite
        // runs one writer at a time, which serialises claims by itself.
        let lock = if self.postgres { " FOR UPDATE SKIP LOCKED" } else { "" };
        let q = sql(format!(
            "UPDATE jobs SET state = CASE WHEN state = 'cancelling' THEN 'cancelling' ELSE 'running' END, \
             cancel_requested = CASE WHEN state = 'cancelling' THEN 1 ELSE cancel_requested END, \
             attempts = attempts + 1, lease_owner = $1, lease_expires_at = $2, confirm_progress = NULL, \
             version = version + 1, updated_at = $3 \
             WHERE id = (SELECT id FROM jobs WHERE state = 'queued' \
                 OR (state IN ('running', 'cancelling') AND COALESCE(lease_expires_at, 0) < $3) \
                 ORDER BY seq LIMIT 1{lock}) \
             RETURNING {JOB_COLUMNS}"
        ));
        let owner = owner.to_string();
        Box::pin(async move {
            let now = now_ms();
            let row = sqlx::query(q).bind(owner).bind(now + lease_ms).bind(now).fetch_optional(&self.pool).await?;
            row.as_ref().map(job_row).transpose()
        })
    }

    fn heartbeat(&self, lease: &Lease, lease_ms: i64, confirm_progress: Option<String>) -> StoreResult<'_, Beat> {
        let lease = lease.clone();
        Box::pin(async move {
            let row = sqlx::query(
                "UPDATE jobs SET lease_expires_at = $1, confirm_progress = $2 \
                 WHERE id = $3 AND attempts = $4 AND state IN ('running', 'cancelling') RETURNING cancel_requested",
            )
            .bind(now_ms() + lease_ms)
            .bind(confirm_progress)
            .bind(&lease.job_id)
            .bind(lease.attempt)
            .fetch_optional(&self.pool)
            .await?;
            Ok(match row {
                Some(r) => Beat::Held { cancel: r.try_get::<i64, _>("cancel_requested")? != 0 },
                None => Beat::Lost,
            })
        })
    }

    fn release(&self, lease: &Lease) -> StoreResult<'_, bool> {
        let lease = lease.clone();
        Box::pin(async move {
            let n = sqlx::query(
                "UPDATE jobs SET cancel_requested = CASE WHEN state = 'cancelling' THEN 1 ELSE cancel_requested END, \
                 state = 'queued', lease_owner = NULL, lease_expires_at = NULL, confirm_progress = NULL, \
                 version = version + 1, updated_at = $1 \
                 WHERE id = $2 AND attempts = $3 AND state IN ('running', 'cancelling')",
            )
            .bind(now_ms())
            .bind(&lease.job_id)
            .bind(lease.attempt)
            .execute(&self.pool)
            .await?;
            if n.rows_affected() == 1 {
                self.notify_workers().await?;
            }
            Ok(n.rows_affected() == 1)
        })
    }

    fn transition(&self, id: &str, from: &[JobState], to: JobState, cancel: bool) -> StoreResult<'_, bool> {
        let id = id.to_string();
        let q = sql(format!(
            "UPDATE jobs SET state = $1, cancel_requested = CASE WHEN $2 = 1 THEN 1 ELSE cancel_requested END, \
             version = version + 1, updated_at = $3 WHERE id = $4 AND state IN ({})",
            state_list(from)
        ));
        Box::pin(async move {
            let n = sqlx::query(q)
                .bind(to.as_str())
                .bind(i64::from(cancel))
                .bind(now_ms())
                .bind(id)
                .execute(&self.pool)
                .await?;
            Ok(n.rows_affected() == 1)
        })
    }

    fn record(&self, lease: &Lease, trials: Vec<TrialRow>, progress: Progress) -> StoreResult<'_, ()> {
        let lease = lease.clone();
        Box::pin(async move {
            let mut tx = self.pool.begin().await?;
            // the fence first: it takes the row's lock, so a claim waits for this batch or wins
            let fenced = sqlx::query(
                "UPDATE jobs SET evaluations = $1, best_value_db = $2, best_phases_deg = $3, version = version + 1, \
                 updated_at = $4 WHERE id = $5 AND attempts = $6",
            )
            .bind(progress.evaluations)
            .bind(progress.best_value_db)
            .bind(progress.best_phases_deg)
            .bind(now_ms())
            .bind(&lease.job_id)
            .bind(lease.attempt)
            .execute(&mut *tx)
            .await?;
            // a lost lease: the transaction is dropped, and with it rolled back
            held(fenced.rows_affected(), &lease)?;
            for t in &trials {
                sqlx::query(
                    "INSERT INTO trials (job_id, evaluation, iteration, point, phases_deg, value_db, error) \
                     VALUES ($1, $2, $3, $4, $5, $6, $7) ON CONFLICT (job_id, evaluation) DO UPDATE SET \
                     iteration = excluded.iteration, point = excluded.point, phases_deg = excluded.phases_deg, \
                     value_db = excluded.value_db, error = excluded.error",
                )
                .bind(&lease.job_id)
                .bind(t.evaluation)
                .bind(t.iteration)
                .bind(&t.point)
                .bind(&t.phases_deg)
                .bind(t.value_db)
                .bind(&t.error)
                .execute(&mut *tx)
                .await?;
            }
            tx.commit().await?;
            Ok(())
        })
    }

    fn finish(&self, lease: &Lease, finish: Finish) -> StoreResult<'_, ()> {
        let lease = lease.clone();
        Box::pin(async move {
            let n = sqlx::query(
                "UPDATE jobs SET state = $1, result = $2, error = $3, lease_expires_at = NULL, \
                 confirm_progress = NULL, version = version + 1, updated_at = $4 WHERE id = $5 AND attempts = $6",
            )
            .bind(finish.state.as_str())
            .bind(finish.result)
            .bind(finish.error)
            .bind(now_ms())
            .bind(&lease.job_id)
            .bind(lease.attempt)
            .execute(&self.pool)
            .await?;
            held(n.rows_affected(), &lease)
        })
    }

    fn trials(&self, id: &str, after: i64, limit: i64) -> StoreResult<'_, Vec<TrialRow>> {
        let id = id.to_string();
        Box::pin(async move {
            let rows = sqlx::query(
                "SELECT evaluation, iteration, point, phases_deg, value_db, error FROM trials \
                 WHERE job_id = $1 AND evaluation > $2 ORDER BY evaluation LIMIT $3",
            )
            .bind(id)
            .bind(after)
            .bind(limit)
            .fetch_all(&self.pool)
            .await?;
            rows.iter().map(trial_row).collect()
        })
    }

    fn record_round(&self, lease: &Lease, round: i64, checkpoint: String) -> StoreResult<'_, ()> {
        let lease = lease.clone();
        Box::pin(async move {
            let mut tx = self.pool.begin().await?;
            let fenced = sqlx::query("UPDATE jobs SET version = version + 1 WHERE id = $1 AND attempts = $2")
                .bind(&lease.job_id)
                .bind(lease.attempt)
                .execute(&mut *tx)
                .await?;
            // a lost lease: the transaction is dropped, and with it rolled back
            held(fenced.rows_affected(), &lease)?;
            sqlx::query(
                "INSERT INTO job_rounds (job_id, round, checkpoint) VALUES ($1, $2, $3) \
                 ON CONFLICT (job_id, round) DO UPDATE SET checkpoint = excluded.checkpoint",
            )
            .bind(&lease.job_id)
            .bind(round)
            .bind(checkpoint)
            .execute(&mut *tx)
            .await?;
            tx.commit().await?;
            Ok(())
        })
    }

    fn rounds(&self, id: &str) -> StoreResult<'_, Vec<String>> {
        let id = id.to_string();
        Box::pin(async move {
            let rows = sqlx::query("SELECT checkpoint FROM job_rounds WHERE job_id = $1 ORDER BY round")
                .bind(id)
                .fetch_all(&self.pool)
                .await?;
            rows.iter().map(|r| Ok(r.try_get::<String, _>("checkpoint")?)).collect()
        })
    }

    fn delete_job(&self, id: &str) -> StoreResult<'_, bool> {
        let id = id.to_string();
        let q = sql(format!(
            "DELETE FROM jobs WHERE id = $1 AND state IN ({})",
            state_list(&[JobState::Succeeded, JobState::Failed, JobState::Cancelled])
        ));
        Box::pin(async move {
            let mut tx = self.pool.begin().await?;
            let n = sqlx::query(q).bind(&id).execute(&mut *tx).await?.rows_affected();
            if n == 1 {
                sqlx::query("DELETE FROM trials WHERE job_id = $1").bind(&id).execute(&mut *tx).await?;
                sqlx::query("DELETE FROM job_rounds WHERE job_id = $1").bind(&id).execute(&mut *tx).await?;
            }
            tx.commit().await?;
            Ok(n == 1)
        })
    }

    fn insert_study(&self, study: StudyRow) -> StoreResult<'_, StudyRow> {
        Box::pin(async move {
            let now = now_ms();
            for _ in 0..8 {
                let inserted = sqlx::query(
                    "INSERT INTO studies (id, seq, name, request, points, job_ids, created_at) \
                     SELECT $1, COALESCE(MAX(seq), 0) + 1, $2, $3, $4, $5, $6 FROM studies",
                )
                .bind(&study.id)
                .bind(&study.name)
                .bind(&study.request)
                .bind(&study.points)
                .bind(&study.job_ids)
                .bind(now)
                .execute(&self.pool)
                .await;
                match inserted {
                    Ok(_) => return Ok(StudyRow { created_at_ms: now, ..study }),
                    // another API process took the same sequence number: again
                    Err(sqlx::Error::Database(e)) if e.is_unique_violation() => continue,
                    Err(e) => return Err(e.into()),
                }
            }
            Err(StoreError::Malformed("no free study sequence number after 8 tries".into()))
        })
    }

    fn study(&self, id: &str) -> StoreResult<'_, Option<StudyRow>> {
        let id = id.to_string();
        Box::pin(async move {
            let row = sqlx::query("SELECT id, name, request, points, job_ids, created_at FROM studies WHERE id = $1")
                .bind(id)
                .fetch_optional(&self.pool)
                .await?;
            row.map(|r| -> Result<StudyRow, StoreError> {
                Ok(StudyRow {
                    id: r.try_get("id")?,
                    name: r.try_get("name")?,
                    request: r.try_get("request")?,
                    points: r.try_get("points")?,
                    job_ids: r.try_get("job_ids")?,
                    created_at_ms: r.try_get("created_at")?,
                })
            })
            .transpose()
        })
    }
}
