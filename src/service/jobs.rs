//! The optimisation job runner. Jobs are persisted queued before they are acknowledged; a
//! dispatcher claims the oldest queued job (or one whose lease ran out) whenever one of `workers`
//! slots is free and runs it on a blocking thread through [`pipeline::optimise`]. Any number of
//! processes may run dispatchers on one database: a claim takes a lease that a heartbeat renews,
//! and every write of the run names its attempt (the fencing token), so a worker that stalls past
//! its lease writes nothing once another has claimed the job. Every batch of trials is committed
//! with the job's progress before the optimiser hears its values, so a job whose worker died is
//! claimed again when the lease expires, and one a shutdown stopped is released at once; both are
//! resumed by replaying the recorded trials (the optimisers are deterministic for a seed): no
//! trial is lost or evaluated twice.

use super::solutions::{SolutionError, Solutions};
use super::store::{Beat, Finish, JobRow, JobState, Lease, Progress, Store, StoreError, TrialRow};
use crate::aero::vortex::VortexOptions;
use crate::optim::Termination;
use crate::phasing;
use crate::pipeline::flyover::FlyoverRequest;
use crate::pipeline::request::{
    ConfirmOptions, ConfirmRequest, Layout, Limits, OptimiseRequest, RefineOptions, RefineRequest, ValidOptimise,
};
use crate::pipeline::{
    self, ConfirmModel, ConfirmProgress, ConfirmSettings, Hooks, OptimiseSettings, PipelineError, RoundCheckpoint,
    Subject, Trial,
};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::{Notify, Semaphore, broadcast, watch};

/// The validated, stored form of a job request: every default resolved, so a change of a default
/// never changes a stored job. Read back, it is validated again into the [`ValidOptimise`] it was.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobSpec {
    /// The solution the job runs on ([`SolutionRow::id`](super::store::SolutionRow::id)).
    pub solution_id: String,
    /// Name of the objective's grid (`ground` or `hemisphere`), one of the solution's.
    pub grid: String,
    /// The sector as the request named it (`front`, `port`, `starboard` or `custom:…`).
    pub sector: String,
    /// Method, budget (resolved at submission: the method's default when the request gave none),
    /// seed (with the recorded trials it makes a resume replay exactly), batch, robustness block
    /// (its samples stored at their default even without one) and confirm model (stored as
    /// `confirm_settings`).
    #[serde(flatten)]
    pub settings: OptimiseSettings,
    /// Whether the best phases are re-evaluated after the search ([`JobSpec::confirm_settings`]).
    /// A spec stored with it and without `confirm_settings` was submitted before the full model
    /// existed and keeps the direct model it asked for.
    pub confirm: bool,
}

impl JobSpec {
    /// The stored form of a validated request on the solution `solution_id`.
    pub fn new(solution_id: String, valid: &ValidOptimise) -> JobSpec {
        JobSpec {
            solution_id,
            grid: valid.grid.name().to_string(),
            sector: valid.sector_name.clone(),
            settings: valid.settings.clone(),
            confirm: valid.settings.confirm.is_some(),
        }
    }

    /// The confirm step asked for, if any.
    pub fn confirm_settings(&self) -> Option<ConfirmSettings> {
        self.confirm.then(|| {
            self.settings.confirm.unwrap_or(ConfirmSettings { model: ConfirmModel::Direct, ..Default::default() })
        })
    }

    /// The request this spec stores, every field given.
    pub fn request(&self) -> OptimiseRequest {
        let confirm = self.confirm_settings().map(|c| {
            ConfirmRequest::Options(ConfirmOptions {
                model: Some(c.model),
                revolutions: Some(u32::try_from(c.revolutions).unwrap_or(u32::MAX)),
                step_deg: Some(c.step_deg),
                sections: Some(u32::try_from(c.sections).unwrap_or(u32::MAX)),
                core_over_c75: Some(c.core_over_chord75),
            })
        });
        let s = &self.settings;
        OptimiseRequest {
            grid: Some(self.grid.clone()),
            sector: Some(self.sector.clone()),
            method: Some(s.method),
            budget: s.budget.map(|b| b as u64),
            seed: Some(s.seed),
            batch: Some(u32::try_from(s.batch).unwrap_or(u32::MAX)),
            phase_error_deg: s.phase_error_deg,
            samples: Some(u32::try_from(s.samples).unwrap_or(u32::MAX)),
            objective: Some(s.objective),
            robust_sigma_deg: s.robust.map(|r| r.sigma_deg),
            robust_samples: s.robust.map(|r| u32::try_from(r.samples).unwrap_or(u32::MAX)),
            constraints: (!s.constraints.is_empty()).then(|| s.constraints.iter().map(|c| c.spelled()).collect()),
            pareto: s.pareto.clone(),
            confirm: Some(confirm.unwrap_or(ConfirmRequest::Enabled(false))),
            refine: Some(s.refine.map_or(RefineRequest::Enabled(false), |r| {
                RefineRequest::Options(RefineOptions {
                    rounds: Some(u32::try_from(r.rounds).unwrap_or(u32::MAX)),
                    tolerance_db: Some(r.tolerance_db),
                })
            })),
            ..OptimiseRequest::default()
        }
    }
}

/// The stored form of a flyover job: its solution and the request as given (validated at
/// submission, and again when it runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlyoverJobSpec {
    /// The solution the flyover's fields are computed from.
    pub solution_id: String,
    /// The flyover.
    pub flyover: FlyoverRequest,
}

/// What a stored job runs: an optimisation or a flyover (told apart by their fields).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum StoredSpec {
    /// A flyover job.
    Flyover(FlyoverJobSpec),
    /// An optimisation job.
    Optimise(JobSpec),
}

impl StoredSpec {
    /// The solution the job runs on.
    pub fn solution_id(&self) -> &str {
        match self {
            StoredSpec::Flyover(f) => &f.solution_id,
            StoredSpec::Optimise(o) => &o.solution_id,
        }
    }
}

/// A change of some job, for event streams.
#[derive(Debug, Clone)]
pub struct Changed(pub String);

/// How a dispatcher holds the jobs it claims.
#[derive(Debug, Clone)]
pub struct LeaseSettings {
    /// This process's name in `lease_owner`: host, process id and a random part.
    pub owner: String,
    /// How long a claim holds a job without a heartbeat.
    pub lease: Duration,
    /// How often a running job's lease is renewed (and a cancel from another process heard).
    pub heartbeat: Duration,
}

impl LeaseSettings {
    /// A lease of `lease` renewed every `heartbeat`, owned by this process.
    pub fn new(lease: Duration, heartbeat: Duration) -> LeaseSettings {
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .ok()
            .or_else(|| std::env::var("HOSTNAME").ok())
            .map(|h| h.trim().to_string())
            .filter(|h| !h.is_empty())
            .unwrap_or_else(|| "host".into());
        let tag: u32 = rand::random();
        LeaseSettings { owner: format!("{host}-{}-{tag:08x}", std::process::id()), lease, heartbeat }
    }

    fn lease_ms(&self) -> i64 {
        i64::try_from(self.lease.as_millis()).unwrap_or(i64::MAX)
    }
}

/// Flags of a running job.
#[derive(Debug, Default)]
struct Running {
    /// Stops the driver after the current batch (cancel, shutdown or a lost lease).
    stop: AtomicBool,
    /// The stop is a user's cancel (else a shutdown: the job is queued again).
    cancelled: AtomicBool,
    /// The lease is lost (another attempt holds the job): stop and write nothing.
    lost: AtomicBool,
    /// The full confirm's progress, while it runs (not stored: a resumed job confirms afresh).
    confirm: Mutex<Option<ConfirmProgress>>,
}

/// The job runner: the dispatcher, the worker slots, the stop flags of running jobs and the
/// broadcast of job changes that event streams follow.
pub struct Jobs {
    store: Arc<dyn Store>,
    solutions: Arc<Solutions>,
    workers: Arc<Semaphore>,
    worker_count: usize,
    leases: LeaseSettings,
    wake: Notify,
    running: Mutex<HashMap<String, Arc<Running>>>,
    shutdown: watch::Sender<bool>,
    changes: broadcast::Sender<Changed>,
}

impl Jobs {
    /// A runner on `store` and `solutions` running at most `workers` jobs at once under
    /// `leases`; nothing is claimed before [`Jobs::start`].
    pub fn new(store: Arc<dyn Store>, solutions: Arc<Solutions>, workers: usize, leases: LeaseSettings) -> Arc<Jobs> {
        Arc::new(Jobs {
            store,
            solutions,
            workers: Arc::new(Semaphore::new(workers)),
            worker_count: workers,
            leases,
            wake: Notify::new(),
            running: Mutex::default(),
            shutdown: watch::channel(false).0,
            changes: broadcast::channel(1024).0,
        })
    }

    /// Every later change of any job (claimed, batch recorded, confirm revolution, cancelled,
    /// ended, deleted); a receiver that lags behind gets `Lagged` and should read the job again.
    pub fn subscribe(&self) -> broadcast::Receiver<Changed> {
        self.changes.subscribe()
    }

    /// Turns `true` when [`Jobs::shutdown`] begins: event streams end on it.
    pub fn shutdown_signal(&self) -> watch::Receiver<bool> {
        self.shutdown.subscribe()
    }

    fn changed(&self, id: &str) {
        let _ = self.changes.send(Changed(id.to_string()));
    }

    /// A new job was queued.
    pub fn wake(&self) {
        self.wake.notify_one();
    }

    /// Raises the stop of a running job for a user's cancel (the store is already `cancelling`).
    pub fn cancel(&self, id: &str) {
        if let Some(r) = self.running.lock().expect("running lock").get(id) {
            r.cancelled.store(true, Ordering::Relaxed);
            r.stop.store(true, Ordering::Relaxed);
        }
        self.changed(id);
    }

    /// Where the full confirm of a running job is: this process's own when it runs the job,
    /// else as the job's worker last stored it.
    pub fn confirm_progress(&self, row: &JobRow) -> Option<ConfirmProgress> {
        let local = {
            let running = self.running.lock().expect("running lock");
            running.get(&row.id).map(|r| *r.confirm.lock().expect("confirm lock"))
        };
        match local {
            Some(p) => p,
            None if !row.state.is_final() => row.confirm_progress.as_deref().and_then(|t| serde_json::from_str(t).ok()),
            None => None,
        }
    }

    /// Tells subscribers that job `id` changed outside the runner, e.g. it was deleted.
    pub fn notify(&self, id: &str) {
        self.changed(id);
    }

    /// Claims and runs queued jobs until shutdown.
    pub fn start(self: &Arc<Self>) {
        let this = self.clone();
        tokio::spawn(async move {
            let mut shutdown = this.shutdown.subscribe();
            loop {
                if *shutdown.borrow() {
                    break;
                }
                let permit = tokio::select! {
                    p = this.workers.clone().acquire_owned() => p.expect("semaphore is never closed"),
                    _ = shutdown.changed() => break,
                };
                let claimed = match this.store.claim_next(&this.leases.owner, this.leases.lease_ms()).await {
                    Ok(c) => c,
                    Err(e) => {
                        tracing::error!(error = %e, "claiming a job");
                        None
                    }
                };
                let Some(job) = claimed else {
                    drop(permit);
                    tokio::select! {
                        _ = this.wake.notified() => {}
                        _ = tokio::time::sleep(Duration::from_secs(1)) => {}
                        _ = shutdown.changed() => break,
                    }
                    continue;
                };
                this.changed(&job.id);
                let runner = this.clone();
                tokio::spawn(async move {
                    let id = job.id.clone();
                    runner.run(job).await;
                    runner.running.lock().expect("running lock").remove(&id);
                    runner.changed(&id);
                    drop(permit);
                    runner.wake();
                });
            }
        });
    }

    /// Stops claiming, raises every running job's stop and waits (at most `grace`) for them to
    /// checkpoint and release their leases (back to the queue, for any worker).
    pub async fn shutdown(&self, grace: Duration) {
        let _ = self.shutdown.send(true);
        for r in self.running.lock().expect("running lock").values() {
            r.stop.store(true, Ordering::Relaxed);
        }
        let all = u32::try_from(self.worker_count).unwrap_or(u32::MAX);
        if tokio::time::timeout(grace, self.workers.acquire_many(all)).await.is_err() {
            tracing::warn!("jobs still running after the grace period; they resume from their trials on restart");
        }
    }

    async fn run(self: &Arc<Self>, job: JobRow) {
        let id = job.id.clone();
        let lease = Lease { job_id: id.clone(), owner: self.leases.owner.clone(), attempt: job.attempts };
        let flags = Arc::new(Running::default());
        if job.cancel_requested {
            flags.cancelled.store(true, Ordering::Relaxed);
            flags.stop.store(true, Ordering::Relaxed);
        }
        if *self.shutdown.borrow() {
            flags.stop.store(true, Ordering::Relaxed);
        }
        self.running.lock().expect("running lock").insert(id.clone(), flags.clone());
        // a cancel between the claim and the line above found no flags to raise
        if let Ok(Some(now)) = self.store.job(&id).await
            && (now.cancel_requested || now.state == JobState::Cancelling)
        {
            flags.cancelled.store(true, Ordering::Relaxed);
            flags.stop.store(true, Ordering::Relaxed);
        }
        let beating = self.heartbeat(lease.clone(), flags.clone());
        let finish = match self.execute(&job, &lease, &flags).await {
            Ok(finish) => finish,
            Err(e) => Some(Finish { state: JobState::Failed, result: None, error: Some(e) }),
        };
        beating.abort();
        let outcome = match finish {
            _ if flags.lost.load(Ordering::Relaxed) => Err(StoreError::LeaseLost(id.clone())),
            Some(f) => {
                let state = f.state;
                let finished = self.store.finish(&lease, f).await;
                if finished.is_ok() {
                    tracing::info!(job = %id, state = state.as_str(), "job finished");
                    metrics::counter!("rotorphase_jobs_finished_total", "state" => state.as_str()).increment(1);
                }
                finished
            }
            // interrupted by a shutdown: back to the queue at once, resumed from its trials
            None => self.store.release(&lease).await.map(|_| ()),
        };
        match outcome {
            Err(StoreError::LeaseLost(_)) => {
                tracing::warn!(job = %id, attempt = lease.attempt, "lease lost: another attempt holds the job; nothing written")
            }
            Err(e) => tracing::error!(job = %id, error = %e, "recording the end of a job"),
            Ok(()) => {}
        }
    }

    /// Renews the lease of a running job every heartbeat until `done`, stores its confirm
    /// progress, and raises the stop on a cancel asked of another process or a lost lease.
    fn heartbeat(self: &Arc<Self>, lease: Lease, flags: Arc<Running>) -> tokio::task::JoinHandle<()> {
        let this = self.clone();
        tokio::spawn(async move {
            loop {
                tokio::time::sleep(this.leases.heartbeat).await;
                let confirm = *flags.confirm.lock().expect("confirm lock");
                let confirm = confirm.and_then(|p| serde_json::to_string(&p).ok());
                match this.store.heartbeat(&lease, this.leases.lease_ms(), confirm).await {
                    Ok(Beat::Held { cancel: true }) => {
                        flags.cancelled.store(true, Ordering::Relaxed);
                        flags.stop.store(true, Ordering::Relaxed);
                    }
                    Ok(Beat::Held { cancel: false }) => {}
                    Ok(Beat::Lost) => {
                        tracing::warn!(job = %lease.job_id, attempt = lease.attempt, "lease lost; stopping");
                        flags.lost.store(true, Ordering::Relaxed);
                        flags.stop.store(true, Ordering::Relaxed);
                        return;
                    }
                    Err(e) => tracing::warn!(job = %lease.job_id, error = %e, "renewing the lease"),
                }
            }
        })
    }

    /// Runs one job; `None` when a shutdown interrupted it.
    async fn execute(
        self: &Arc<Self>,
        job: &JobRow,
        lease: &Lease,
        flags: &Arc<Running>,
    ) -> Result<Option<Finish>, String> {
        let stored: StoredSpec = serde_json::from_str(&job.request).map_err(|e| format!("stored request: {e}"))?;
        let stop = flags.clone();
        let solution = match self.solutions.wait(stored.solution_id(), || stop.stop.load(Ordering::Relaxed)).await {
            Ok(s) => s,
            Err(SolutionError::Failed { error, .. }) => return Err(format!("the solution failed: {error}")),
            // stopped while another process builds the solution: cancelled, or back to the queue
            Err(SolutionError::Building(_)) if flags.cancelled.load(Ordering::Relaxed) => {
                return Ok(Some(Finish { state: JobState::Cancelled, result: None, error: None }));
            }
            Err(SolutionError::Building(_)) => return Ok(None),
            Err(e) => return Err(e.to_string()),
        };
        let spec = match stored {
            StoredSpec::Flyover(f) => return Self::fly(solution, f, flags).await,
            StoredSpec::Optimise(spec) => spec,
        };
        let replay = self.replay(&job.id).await?;
        let rounds: Vec<RoundCheckpoint> = self
            .store
            .rounds(&job.id)
            .await
            .map_err(|e| e.to_string())?
            .iter()
            .map(|text| serde_json::from_str(text).map_err(|e| format!("stored refinement round: {e}")))
            .collect::<Result<_, _>>()?;
        let valid = spec
            .request()
            .validate(Layout::of(&solution.config), &solution.valid(), &Limits::UNBOUNDED)
            .map_err(|e| format!("stored request: {e}"))?;
        let handle = tokio::runtime::Handle::current();
        let (store, id, flags_run) = (self.store.clone(), job.id.clone(), flags.clone());
        let lease = lease.clone();
        let this = self.clone();
        let blades = solution.config.blades();
        let mut best: (Option<f64>, Option<String>) = (job.best_value_db, job.best_phases_deg.clone());
        for t in &replay {
            if let Ok(v) = t.value
                && best.0.is_none_or(|b| v < b)
            {
                best = (Some(v), Some(phases_json(&t.point, blades)));
            }
        }
        let outcome = tokio::task::spawn_blocking(move || {
            let mut on_trials = |trials: &[Trial]| -> Result<(), String> {
                let rows: Vec<TrialRow> = trials.iter().map(|t| trial_row(t, blades)).collect();
                for t in trials {
                    if let Ok(v) = t.value
                        && best.0.is_none_or(|b| v < b)
                    {
                        best = (Some(v), Some(phases_json(&t.point, blades)));
                    }
                }
                let evaluations = trials.last().map_or(0, |t| t.evaluation) as i64;
                let progress = Progress { evaluations, best_value_db: best.0, best_phases_deg: best.1.clone() };
                handle.block_on(store.record(&lease, rows, progress)).map_err(|e| e.to_string())?;
                metrics::counter!("rotorphase_trials_total").increment(trials.len() as u64);
                this.changed(&id);
                Ok(())
            };
            let mut on_progress = |_: &crate::optim::Event| {};
            let mut on_confirm = |p: &ConfirmProgress| {
                *flags_run.confirm.lock().expect("confirm lock") = Some(*p);
                this.changed(&id);
            };
            let (round_store, round_lease) = (store.clone(), lease.clone());
            let mut on_round = |c: &RoundCheckpoint| -> Result<(), String> {
                let text = serde_json::to_string(c).map_err(|e| e.to_string())?;
                handle
                    .block_on(round_store.record_round(&round_lease, c.record.round as i64, text))
                    .map_err(|e| e.to_string())
            };
            let started = std::time::Instant::now();
            let clock = move || started.elapsed().as_secs_f64();
            let mut hooks = Hooks {
                replay: &replay,
                cancel: Some(&flags_run.stop),
                on_trials: &mut on_trials,
                on_progress: &mut on_progress,
                on_confirm: &mut on_confirm,
                replay_rounds: &rounds,
                on_round: &mut on_round,
                clock: Some(&clock),
            };
            let subject = Subject {
                name: &solution.case_name,
                case: &solution.case,
                trim: &solution.trim,
                config: &solution.config,
                fast_vortex: solution.rotor_model.vortex_options(VortexOptions::default()),
            };
            pipeline::optimise(&subject, &solution.grids, &valid, &mut hooks)
        })
        .await
        .map_err(|e| format!("the job's thread failed: {e}"));
        // the confirm is over before the final state is stored: no view shows both
        *flags.confirm.lock().expect("confirm lock") = None;
        let outcome = outcome?;
        let cancelled = flags.cancelled.load(Ordering::Relaxed);
        let stopped = flags.stop.load(Ordering::Relaxed);
        // a stop during the confirm keeps the search's result: a cancel finishes the job cancelled
        // with it, a shutdown queues it again (resumed, it replays the search and confirms afresh)
        let interrupted =
            |r: &pipeline::OptimiseReport| r.termination == Termination::Cancelled || r.confirmation_stopped();
        match outcome {
            Ok(report) if interrupted(&report) && !cancelled => Ok(None),
            Ok(report) => {
                let state = if interrupted(&report) { JobState::Cancelled } else { JobState::Succeeded };
                let result = serde_json::to_string(&report).map_err(|e| e.to_string())?;
                Ok(Some(Finish { state, result: Some(result), error: None }))
            }
            Err(PipelineError::NoResult(Termination::Cancelled)) if !cancelled => Ok(None),
            Err(PipelineError::NoResult(Termination::Cancelled)) => {
                Ok(Some(Finish { state: JobState::Cancelled, result: None, error: None }))
            }
            Err(PipelineError::Hook(_)) if stopped && !cancelled => Ok(None),
            // the search's report stays the job's result; the job failed with the confirm's reason
            Err(e) if e.kept_report().is_some() => {
                let result = serde_json::to_string(&e.kept_report()).map_err(|e| e.to_string())?;
                Ok(Some(Finish { state: JobState::Failed, result: Some(result), error: Some(e.to_string()) }))
            }
            Err(e) => Err(e.to_string()),
        }
    }

    /// Runs a flyover job through [`pipeline::flyover::flyover`], as the command line does; a
    /// shutdown during the run queues it again (it reruns), a cancel finishes it without a result.
    async fn fly(
        solution: Arc<super::solutions::Solution>,
        spec: FlyoverJobSpec,
        flags: &Arc<Running>,
    ) -> Result<Option<Finish>, String> {
        let valid = spec
            .flyover
            .validate(Layout::of(&solution.config), &Limits::UNBOUNDED)
            .map_err(|e| format!("stored request: {e}"))?;
        let report = tokio::task::spawn_blocking(move || {
            pipeline::flyover::flyover(
                &solution.id,
                &solution.case_name,
                &solution.config,
                solution.options,
                &valid,
                &|_, _| {},
            )
        })
        .await
        .map_err(|e| format!("the job's thread failed: {e}"))?;
        if flags.cancelled.load(Ordering::Relaxed) {
            return Ok(Some(Finish { state: JobState::Cancelled, result: None, error: None }));
        }
        if flags.stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        Ok(Some(match report {
            Ok(r) => Finish {
                state: JobState::Succeeded,
                result: Some(serde_json::to_string(&r).map_err(|e| e.to_string())?),
                error: None,
            },
            Err(e) => Finish { state: JobState::Failed, result: None, error: Some(e.to_string()) },
        }))
    }

    /// The job's recorded trials as the optimiser's history.
    async fn replay(&self, id: &str) -> Result<Vec<Trial>, String> {
        let mut trials = Vec::new();
        let mut after = 0;
        loop {
            let page = self.store.trials(id, after, 10_000).await.map_err(|e| e.to_string())?;
            let Some(last) = page.last() else { break };
            after = last.evaluation;
            for row in page {
                let point =
                    decode_point(&row.point).ok_or_else(|| format!("stored trial {}: bad point", row.evaluation))?;
                trials.push(Trial {
                    evaluation: row.evaluation as usize,
                    iteration: row.iteration as usize,
                    point,
                    value: match (row.value_db, row.error) {
                        (Some(v), _) => Ok(v),
                        (None, e) => Err(e.unwrap_or_default()),
                    },
                });
            }
        }
        if trials.iter().enumerate().any(|(i, t)| t.evaluation != i + 1) {
            return Err("the recorded trials are not contiguous".into());
        }
        Ok(trials)
    }
}

fn phases_json(point: &[f64], blades: usize) -> String {
    let full = crate::phasing::SectorObjective::phases(point);
    serde_json::to_string(&phasing::wrapped_deg(&full, blades)).expect("numbers serialise")
}

fn trial_row(t: &Trial, blades: usize) -> TrialRow {
    TrialRow {
        evaluation: t.evaluation as i64,
        iteration: t.iteration as i64,
        point: encode_point(&t.point),
        phases_deg: phases_json(&t.point, blades),
        value_db: t.value.as_ref().ok().copied(),
        error: t.value.as_ref().err().cloned(),
    }
}

/// The optimiser's variables as the hex of their bits: the replay compares the optimiser's
/// proposals with the recorded points bit for bit, which a decimal round trip need not keep.
fn encode_point(point: &[f64]) -> String {
    point.iter().map(|v| format!("{:016x}", v.to_bits())).collect::<Vec<_>>().join(",")
}

fn decode_point(text: &str) -> Option<Vec<f64>> {
    if text.is_empty() {
        return Some(Vec::new());
    }
    text.split(',').map(|h| u64::from_str_radix(h, 16).ok().map(f64::from_bits)).collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn points_round_trip_bit_for_bit() {
        let point = [0.1 + 0.2, -1.2345678901234567, f64::MIN_POSITIVE, 1e-300, -0.0];
        let back = super::decode_point(&super::encode_point(&point)).unwrap();
        assert!(point.iter().zip(&back).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!(super::decode_point("zz"), None);
    }

    /// A job stored before the full model existed (`confirm` alone) reads back with the direct
    /// confirm it asked for, and a stored spec keeps the field names stored rows have.
    #[test]
    fn stored_specs_read_back() {
        use super::{ConfirmModel, JobSpec};
        let legacy = r#"{"solution_id":"s","grid":"ground","sector":"front","method":"gp","budget":30,
            "seed":7,"batch":1,"phase_error_deg":null,"samples":2000,"confirm":true}"#;
        let spec: JobSpec = serde_json::from_str(legacy).unwrap();
        assert_eq!(spec.confirm_settings().map(|c| c.model), Some(ConfirmModel::Direct));
        assert_eq!((spec.settings.seed, spec.settings.budget), (7, Some(30)));
        let written = serde_json::to_value(&spec).unwrap();
        let keys: Vec<&str> = written.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(
            keys,
            [
                "solution_id",
                "grid",
                "sector",
                "method",
                "budget",
                "seed",
                "batch",
                "phase_error_deg",
                "samples",
                "confirm"
            ]
        );
        let again: JobSpec = serde_json::from_value(written).unwrap();
        assert_eq!(again, spec);
    }
}
