//! Many processes on one PostgreSQL: an `api` process and `worker` processes claiming jobs under
//! leases (heartbeat, expiry, the attempt as fencing token). Each test makes a database of its
//! own on the test server ([`super::postgres`]); the reference runs are single SQLite processes
//! and the command line, with the same seeds.

use super::postgres;
use super::service::{Server, uninterrupted, workdir};
use serde_json::{Value, json};
use std::collections::BTreeSet;
use std::process::Command;
use std::time::{Duration, Instant};

/// The cases and sectors of the thesis' six optimisations (quad and hexa, three sectors each).
const SIX: [(&str, &str); 6] = [
    ("quad_forward", "front"),
    ("quad_forward", "port"),
    ("quad_forward", "starboard"),
    ("hexa_forward", "front"),
    ("hexa_forward", "port"),
    ("hexa_forward", "starboard"),
];

async fn solution(server: &Server, case: &str) -> String {
    let body = json!({"case": case, "grids": [{"kind": "ground", "spacing_m": 20.0}]});
    let (status, _, view) = Server::send(server.post("/v1/solutions").json(&body)).await;
    assert!(status.is_success(), "{status} {view}");
    let id = view["id"].as_str().unwrap().to_string();
    server.until(&format!("/v1/solutions/{id}"), |v| v["status"] == "ready").await;
    id
}

fn signal(pid: u32, name: &str) {
    assert!(Command::new("kill").args([&format!("-{name}"), &pid.to_string()]).status().unwrap().success());
}

/// The worker of `view` is the process `pid` (its lease owner is `host-pid-tag`).
fn held_by(view: &Value, pid: u32) -> bool {
    view["worker"].as_str().is_some_and(|w| w.rsplit('-').nth(1) == Some(&pid.to_string()))
}

fn contiguous(trials: &[Value], budget: usize) {
    assert_eq!(trials.len(), budget, "every evaluation recorded once");
    for (i, t) in trials.iter().enumerate() {
        assert_eq!(t["evaluation"], i + 1, "trials contiguous");
    }
}

fn same_result(ours: &Value, reference: &Value) {
    let (a, b) = (ours["sector_mean_oaspl_db"].as_f64().unwrap(), reference["sector_mean_oaspl_db"].as_f64().unwrap());
    assert!((a - b).abs() <= 1e-12, "{a} dB against {b} dB");
    assert_eq!(ours["best_phases_deg"], reference["best_phases_deg"]);
}

#[tokio::test(flavor = "multi_thread")]
async fn one_api_and_three_workers_run_six_jobs_once_each() {
    let Some(pg) = postgres::server() else { return };
    // the reference: one SQLite process running the six jobs itself
    let dir = workdir("workers-six-sqlite");
    let single = Server::launch(&format!("sqlite://{}", dir.join("one.db").display()), &dir.join("cache"), &[], None);
    let mut reference = Vec::new();
    for (case, sector) in SIX {
        let id = solution(&single, case).await;
        let job = single.submit(json!({"solution_id": id, "sector": sector, "seed": 11})).await;
        let done = single.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        assert_eq!(done["attempts"], 1);
        reference.push(single.get(&format!("/v1/jobs/{job}/result")).await.1);
    }
    single.kill();

    // one api storing the jobs, then three workers, each with a cache of its own
    let db = postgres::fresh_database(&pg, "rp_workers_six");
    let dir = workdir("workers-six");
    let api = Server::launch(&db, &dir.join("api"), &["--role", "api"], None);
    let mut jobs = Vec::new();
    for (case, sector) in SIX {
        let id = solution(&api, case).await;
        jobs.push(api.submit(json!({"solution_id": id, "sector": sector, "seed": 11})).await);
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    for job in &jobs {
        assert_eq!(api.get(&format!("/v1/jobs/{job}")).await.1["state"], "queued", "the api runs no job");
    }
    let workers: Vec<Server> = (0..3)
        .map(|k| {
            Server::launch(
                &db,
                &dir.join(format!("worker{k}")),
                &["--role", "worker", "--lease-s", "5", "--heartbeat-s", "1"],
                None,
            )
        })
        .collect();
    let mut ran = BTreeSet::new();
    for (job, expected) in jobs.iter().zip(&reference) {
        let done = api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        assert_eq!(done["attempts"], 1, "run exactly once: {done}");
        let worker =
            workers.iter().position(|w| held_by(&done, w.pid())).unwrap_or_else(|| panic!("no worker of ours: {done}"));
        ran.insert(worker);
        let (_, result) = api.get(&format!("/v1/jobs/{job}/result")).await;
        same_result(&result, expected);
        assert_eq!(result["history"], expected["history"], "the same trials in the same order");
    }
    assert_eq!(ran.len(), 3, "every worker ran a job: {ran:?}");

    // the same six as one study (a product of cases and sectors): its table equals the six jobs
    let study = json!({"name": "thesis six", "base": {"grids": [{"kind": "ground", "spacing_m": 20.0}], "seed": 11},
        "axes": {"case": ["quad_forward", "hexa_forward"], "sector": ["front", "port", "starboard"]}});
    let (status, headers, view) = Server::send(api.post("/v1/studies").json(&study)).await;
    assert_eq!(status, reqwest::StatusCode::ACCEPTED, "{view}");
    let id = view["id"].as_str().unwrap();
    assert_eq!(headers["location"], format!("/v1/studies/{id}").as_str());
    assert_eq!(view["points"], 6);
    let done = api.until(&format!("/v1/studies/{id}"), |v| v["finished"] == true).await;
    assert_eq!(done["states"], json!({"succeeded": 6}), "{done}");
    let csv = api.http.get(api.url(&format!("/v1/studies/{id}/results.csv"))).send().await.unwrap();
    assert!(csv.headers()["content-type"].to_str().unwrap().starts_with("text/csv"));
    let csv = csv.text().await.unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| head.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name} in {head:?}"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6, "{csv}");
    let mut study_workers = BTreeSet::new();
    for (row, ((case, sector), expected)) in rows.iter().zip(SIX.iter().zip(&reference)) {
        assert_eq!((row[column("case")], row[column("sector")]), (*case, *sector), "product order: {csv}");
        assert_eq!(row[column("state")], "succeeded");
        let value: f64 = row[column("sector_mean_oaspl_db")].parse().unwrap();
        let single = expected["sector_mean_oaspl_db"].as_f64().unwrap();
        assert!((value - single).abs() <= 1e-12, "{case} {sector}: study {value} dB, single job {single} dB");
        let phases: Vec<f64> = row[column("best_phases_deg")].split(';').map(|p| p.parse().unwrap()).collect();
        assert_eq!(json!(phases), expected["best_phases_deg"], "{case} {sector}");
        let (_, job) = api.get(&format!("/v1/jobs/{}", row[column("job_id")])).await;
        study_workers.insert(workers.iter().position(|w| held_by(&job, w.pid())).expect("a worker of ours"));
    }
    eprintln!("the study's six jobs ran on workers {study_workers:?}");
    let (status, _, problem) =
        Server::send(api.post("/v1/studies").json(&json!({"axes": {"sector": ["front", "aft"]},
        "base": {"solution_id": "0123"}})))
        .await;
    assert_eq!(status, reqwest::StatusCode::UNPROCESSABLE_ENTITY, "{problem}");
    assert!(problem["detail"].as_str().unwrap().starts_with("point 0: "), "the point is named: {problem}");
}

#[tokio::test(flavor = "multi_thread")]
async fn a_dead_or_stalled_worker_s_job_is_taken_over_and_the_stalled_one_writes_nothing() {
    let Some(pg) = postgres::server() else { return };
    let lease = 3.0;
    let flags = ["--role", "worker", "--lease-s", "3", "--heartbeat-s", "0.5"];
    let db = postgres::fresh_database(&pg, "rp_workers_takeover");
    let dir = workdir("workers-takeover");
    let api = Server::launch(&db, &dir.join("api"), &["--role", "api"], None);
    let quad = solution(&api, "quad_forward").await;
    let mut workers: Vec<Option<Server>> =
        (0..2).map(|k| Some(Server::launch(&db, &dir.join(format!("w{k}")), &flags, None))).collect();
    let budget = 3000;

    // SIGKILL the worker mid-job: another claims it once the lease has run out (attempt 2)
    let job = api
        .submit(json!({"solution_id": quad, "sector": "front", "method": "random", "budget": budget, "seed": 3}))
        .await;
    let seen = api.until(&format!("/v1/jobs/{job}"), |v| v["progress"]["evaluations"].as_i64() > Some(100)).await;
    let k = workers.iter().position(|w| w.as_ref().is_some_and(|w| held_by(&seen, w.pid()))).expect("a worker of ours");
    workers[k].take().unwrap().kill();
    let killed = Instant::now();
    let taken = api.until(&format!("/v1/jobs/{job}"), |v| v["attempts"] == 2).await;
    let waited = killed.elapsed().as_secs_f64();
    assert!(waited <= lease + 10.0, "taken over after {waited:.1} s (lease {lease} s)");
    assert_ne!(taken["worker"], seen["worker"], "another worker took it");
    eprintln!("measured: a killed worker's job claimed again {waited:.1} s after the kill (lease {lease} s)");
    api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
    contiguous(&api.trials(&job).await, budget);
    let reference = uninterrupted(budget, 3);
    same_result(&api.get(&format!("/v1/jobs/{job}/result")).await.1, &reference);

    // SIGSTOP the worker past its lease, let the other take the job, SIGCONT: the stalled
    // worker's writes are fenced off (progress never goes back, the job ends as attempt 2's)
    workers[k] = Some(Server::launch(&db, &dir.join("w2"), &flags, None));
    let job = api
        .submit(json!({"solution_id": quad, "sector": "front", "method": "random", "budget": budget, "seed": 4}))
        .await;
    let seen = api.until(&format!("/v1/jobs/{job}"), |v| v["progress"]["evaluations"].as_i64() > Some(100)).await;
    let stalled = workers.iter().flatten().find(|w| held_by(&seen, w.pid())).expect("a worker of ours").pid();
    signal(stalled, "STOP");
    let taken = api.until(&format!("/v1/jobs/{job}"), |v| v["attempts"] == 2 && v["worker"] != seen["worker"]).await;
    let at_takeover = taken["progress"]["evaluations"].as_i64().unwrap();
    signal(stalled, "CONT");
    let mut last = at_takeover;
    let done = loop {
        let (_, v) = api.get(&format!("/v1/jobs/{job}")).await;
        let now = v["progress"]["evaluations"].as_i64().unwrap();
        assert!(now >= last, "progress went back from {last} to {now}: a stalled write landed");
        assert_eq!(v["attempts"], 2, "{v}");
        last = now;
        if v["state"] == "succeeded" {
            break v;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    assert_eq!(done["worker"], taken["worker"], "finished by the worker that took it over");
    contiguous(&api.trials(&job).await, budget);
    same_result(&api.get(&format!("/v1/jobs/{job}/result")).await.1, &uninterrupted(budget, 4));
}

#[tokio::test(flavor = "multi_thread")]
async fn a_terminated_worker_hands_its_job_over_at_once() {
    let Some(pg) = postgres::server() else { return };
    // the default 30 s lease: a handover well before it is the release, not an expiry
    let db = postgres::fresh_database(&pg, "rp_workers_sigterm");
    let dir = workdir("workers-sigterm");
    let api = Server::launch(&db, &dir.join("api"), &["--role", "api"], None);
    let quad = solution(&api, "quad_forward").await;
    let first = Server::launch(&db, &dir.join("w0"), &["--role", "worker"], None);
    let budget = 3000;
    let job = api
        .submit(json!({"solution_id": quad, "sector": "front", "method": "random", "budget": budget, "seed": 5}))
        .await;
    api.until(&format!("/v1/jobs/{job}"), |v| v["progress"]["evaluations"].as_i64() > Some(100)).await;
    let second = Server::launch(&db, &dir.join("w1"), &["--role", "worker"], None);
    let stopped = Instant::now();
    assert!(first.terminate().success(), "a graceful stop");
    let taken = api.until(&format!("/v1/jobs/{job}"), |v| v["attempts"] == 2).await;
    let waited = stopped.elapsed().as_secs_f64();
    assert!(held_by(&taken, second.pid()), "{taken}");
    assert!(waited < 30.0, "handed over after {waited:.1} s: the lease expired instead of being released");
    eprintln!("measured: a SIGTERM'd worker's job claimed by another {waited:.2} s after the signal");
    api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
    contiguous(&api.trials(&job).await, budget);
    same_result(&api.get(&format!("/v1/jobs/{job}/result")).await.1, &uninterrupted(budget, 5));
}

/// Claim latency (a job submitted to idle workers, until a worker holds it: LISTEN/NOTIFY, not
/// the one-second poll) and the queue's throughput with trivial jobs (one evaluation each) for 1
/// and 4 workers; printed, not asserted (shared 2-core machines).
#[tokio::test(flavor = "multi_thread")]
async fn queue_claim_latency_and_throughput_are_measured() {
    let Some(pg) = postgres::server() else { return };
    let db = postgres::fresh_database(&pg, "rp_workers_queue");
    let dir = workdir("workers-queue");
    let cache = dir.join("solutions");
    let api = Server::launch(&db, &cache, &["--role", "api", "--max-queued-jobs", "1000"], None);
    let quad = solution(&api, "quad_forward").await;
    let trivial = json!({"solution_id": quad, "sector": "front", "method": "random", "budget": 1, "seed": 0});
    for count in [1, 4] {
        let workers: Vec<Server> =
            (0..count).map(|_| Server::launch(&db, &cache, &["--role", "worker"], None)).collect();
        // every worker's solution in memory first
        let warm: Vec<String> = submit_many(&api, &trivial, 2 * count).await;
        for job in &warm {
            api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        }
        let mut latencies = Vec::new();
        for _ in 0..10 {
            tokio::time::sleep(Duration::from_millis(200)).await;
            let submitted = Instant::now();
            let job = api.submit(trivial.clone()).await;
            loop {
                let (_, v) = api.get(&format!("/v1/jobs/{job}")).await;
                if v["state"] != "queued" {
                    break;
                }
                tokio::time::sleep(Duration::from_millis(2)).await;
            }
            latencies.push(submitted.elapsed().as_secs_f64() * 1e3);
            api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        }
        latencies.sort_by(f64::total_cmp);
        let jobs = 100;
        let started = Instant::now();
        let ids = submit_many(&api, &trivial, jobs).await;
        for job in &ids {
            api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        }
        let rate = jobs as f64 / started.elapsed().as_secs_f64();
        eprintln!(
            "measured: {count} worker(s): claim latency median {:.1} ms (max {:.1} ms, 10 jobs, submit to held); \
             {rate:.1} trivial jobs/s over {jobs}",
            latencies[latencies.len() / 2],
            latencies[latencies.len() - 1]
        );
        drop(workers);
    }
}

/// Submits `n` copies of `body` one after another; their ids.
async fn submit_many(api: &Server, body: &Value, n: usize) -> Vec<String> {
    let mut ids = Vec::with_capacity(n);
    for _ in 0..n {
        ids.push(api.submit(body.clone()).await);
    }
    ids
}
