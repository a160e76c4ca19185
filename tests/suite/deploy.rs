//! `deploy/` exercised without a container runtime or a cluster: the compose topology's own
//! commands run as local processes on the test PostgreSQL, and the Slurm batch script runs a real
//! worker (outside Slurm) that hands its job back on the SIGTERM Slurm sends before the time limit.
//! The files' syntax is checked by `.ci/run` (hadolint, the compose schema, kustomize and
//! kubernetes-validate, shellcheck).

use super::postgres;
use super::service::{BIN, Server, TOKEN, workdir};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn deploy(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy").join(path)
}

/// A compose service's command with the container's addresses and paths replaced by local ones.
fn local_command(service: &Value, database: &str, cache: &Path) -> Vec<String> {
    let command: Vec<String> =
        service["command"].as_array().unwrap().iter().map(|a| a.as_str().unwrap().to_string()).collect();
    let mut out = Vec::new();
    let mut args = command.iter();
    while let Some(a) = args.next() {
        out.push(a.clone());
        let replaced = match a.as_str() {
            "--addr" => Some("127.0.0.1:0".to_string()),
            "--database" => Some(database.to_string()),
            "--cache-dir" => Some(cache.display().to_string()),
            _ => None,
        };
        if let Some(value) = replaced {
            let given = args.next().expect("a flag's value");
            assert!(!given.is_empty());
            out.push(value);
        }
    }
    out
}

#[tokio::test(flavor = "multi_thread")]
async fn the_compose_topology_runs_as_local_processes() {
    let Some(pg) = postgres::server() else { return };
    let text = std::fs::read_to_string(deploy("compose/compose.yaml")).unwrap();
    let compose: Value = yaml_serde::from_str(&text).unwrap();
    let services = &compose["services"];
    assert!(services["postgres"]["healthcheck"].is_object(), "the database is waited for");
    let replicas = services["worker"]["deploy"]["replicas"].as_u64().unwrap();
    assert!(replicas >= 2, "{replicas} workers");
    let db = postgres::fresh_database(&pg, "rp_deploy_compose");
    let dir = workdir("deploy-compose");
    // one volume of solutions for every process, as in the file
    let cache = dir.join("solutions");
    let api = Server::run(&local_command(&services["api"], &db, &cache), Some(TOKEN));
    let workers: Vec<Server> =
        (0..replicas).map(|_| Server::run(&local_command(&services["worker"], &db, &cache), Some(TOKEN))).collect();
    let body = json!({"case": "quad_forward", "grids": [{"kind": "ground", "spacing_m": 20.0}]});
    let (status, _, view) = Server::send(api.post("/v1/solutions").json(&body)).await;
    assert!(status.is_success(), "{view}");
    let solution = view["id"].as_str().unwrap().to_string();
    api.until(&format!("/v1/solutions/{solution}"), |v| v["status"] == "ready").await;
    let mut ran = Vec::new();
    for seed in 0..2 {
        let job = api.submit(json!({"solution_id": solution, "sector": "front", "seed": seed})).await;
        let done = api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        let worker = done["worker"].as_str().unwrap().rsplit('-').nth(1).unwrap().parse::<u32>().unwrap();
        assert!(workers.iter().any(|w| w.pid() == worker), "run by a worker, not the api: {done}");
        ran.push(worker);
    }
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 1, "one solution file in the shared volume");
    // a job naming a case: the api builds its solution while a worker has claimed the job and
    // waits for the build
    let job = api
        .submit(json!({"case": "hexa_forward", "grids": [{"kind": "ground", "spacing_m": 20.0}], "sector": "port"}))
        .await;
    let done = api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
    assert_eq!(done["attempts"], 1, "{done}");
    eprintln!("compose topology: api + {replicas} workers; jobs run by worker processes {ran:?}");

    // the payload lost from the shared volume and two fresh workers (nothing in memory), one job
    // each at once: both rebuild it, the first file written is kept and both run on it
    drop(workers);
    std::fs::remove_file(cache.join(format!("{solution}.sol"))).unwrap();
    let workers: Vec<Server> =
        (0..2).map(|_| Server::run(&local_command(&services["worker"], &db, &cache), Some(TOKEN))).collect();
    let jobs: Vec<String> = vec![
        api.submit(json!({"solution_id": solution, "sector": "port", "seed": 7})).await,
        api.submit(json!({"solution_id": solution, "sector": "port", "seed": 7})).await,
    ];
    let mut values = Vec::new();
    let mut holders = std::collections::BTreeSet::new();
    for job in &jobs {
        let done = api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        holders.insert(done["worker"].as_str().unwrap().to_string());
        values.push(api.get(&format!("/v1/jobs/{job}/result")).await.1["sector_mean_oaspl_db"].clone());
    }
    assert_eq!(holders.len(), 2, "each worker ran one: {holders:?}");
    assert_eq!(values[0], values[1], "the same payload, the same result");
    drop(workers);
    let files: Vec<String> = std::fs::read_dir(&cache)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(&solution))
        .collect();
    assert_eq!(files, [format!("{solution}.sol")], "one payload, no temporary file left");
}

#[tokio::test(flavor = "multi_thread")]
async fn the_slurm_script_runs_a_worker_that_hands_its_job_back_on_term() {
    let Some(pg) = postgres::server() else { return };
    let script = deploy("slurm/workers.sbatch");
    let text = std::fs::read_to_string(&script).unwrap();
    let directive = |name: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(&format!("#SBATCH --{name}=")))
            .unwrap_or_else(|| panic!("#SBATCH --{name}"))
            .to_string()
    };
    assert!(directive("array").starts_with("0-"), "an array of workers");
    // Slurm signals the batch shell (B:) ahead of the limit, long enough for a batch to finish
    let signal = directive("signal");
    let lead: u64 = signal.strip_prefix("B:TERM@").expect("TERM to the batch shell").parse().unwrap();
    assert!(lead >= 60, "{signal}");
    directive("time");

    let db = postgres::fresh_database(&pg, "rp_deploy_slurm");
    let dir = workdir("deploy-slurm");
    let api = Server::launch(&db, &dir.join("api"), &["--role", "api"], None);
    let body = json!({"case": "quad_forward", "grids": [{"kind": "ground", "spacing_m": 20.0}]});
    let (_, _, view) = Server::send(api.post("/v1/solutions").json(&body)).await;
    let solution = view["id"].as_str().unwrap().to_string();
    api.until(&format!("/v1/solutions/{solution}"), |v| v["status"] == "ready").await;
    let job = api
        .submit(json!({"solution_id": solution, "sector": "front", "method": "random", "budget": 1_000_000, "seed": 1}))
        .await;
    let mut task = Command::new("bash")
        .arg(&script)
        .env("ROTORPHASE_BIN", BIN)
        .env("ROTORPHASE_DATABASE", &db)
        .env("ROTORPHASE_CACHE", dir.join("node-cache"))
        .env("ROTORPHASE_LOG", "warn")
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    api.until(&format!("/v1/jobs/{job}"), |v| v["progress"]["evaluations"].as_i64() > Some(100)).await;
    // what Slurm does at the time limit's lead: SIGTERM to the batch shell
    let signalled = Instant::now();
    assert!(Command::new("kill").args(["-TERM", &task.id().to_string()]).status().unwrap().success());
    let released = api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "queued").await;
    let waited = signalled.elapsed();
    assert!(released["worker"].is_null() && released["attempts"] == 1, "{released}");
    let status = task.wait().unwrap();
    assert!(status.success(), "the batch script exits cleanly: {status}");
    assert!(waited < Duration::from_secs(30), "released after {waited:?}, not by the lease's expiry");
    eprintln!("measured: the Slurm task's job back in the queue {:.2} s after SIGTERM", waited.as_secs_f64());
}
