//! The HTTP service through a real client (reqwest) against the real binary on an ephemeral port:
//! the user flow against the CLI, durability across SIGKILL and SIGTERM, idempotency, cancel,
//! pagination, conditional polling, the error paths and auth; the committed OpenAPI file.
//! Grids are coarse (ground plane at 20 m, 384 observers) to keep the suite fast.

use reqwest::StatusCode;
use serde_json::{Value, json};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub(crate) const BIN: &str = env!("CARGO_BIN_EXE_rotorphase");
pub(crate) const TOKEN: &str = "test-token-0123456789abcdef";
const GRID: &str = "ground:20";
/// The quad's rotor phases of thesis table 5.2 (front sector) [deg].
const THESIS_FRONT: [f64; 4] = [0.0, 90.0, -45.0, -45.0];

/// A fresh working directory for one test's server(s).
pub(crate) fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rotorphase-service-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    super::postgres::fresh_database_of(&dir);
    dir
}

pub(crate) struct Server {
    child: Child,
    pub(crate) base: String,
    pub(crate) http: reqwest::Client,
}

impl Server {
    /// `rotorphase serve` on 127.0.0.1:0 with its database and cache in `dir` (the database in
    /// the test PostgreSQL instead when `ROTORPHASE_TEST_STORE=postgres`).
    pub(crate) fn start(dir: &Path, extra: &[&str], token: Option<&str>) -> Server {
        Server::launch(&super::postgres::database_of(dir), &dir.join("cache"), extra, token)
    }

    /// `rotorphase serve` on 127.0.0.1:0 on the database `db` with the cache `cache`.
    pub(crate) fn launch(db: &str, cache: &Path, extra: &[&str], token: Option<&str>) -> Server {
        let mut args: Vec<String> =
            ["serve", "--addr", "127.0.0.1:0", "--database", db, "--cache-dir"].iter().map(|a| a.to_string()).collect();
        args.push(cache.display().to_string());
        args.extend(extra.iter().map(|a| a.to_string()));
        Server::run(&args, token)
    }

    /// The binary with `args` (a `serve` that prints the address it listens on).
    pub(crate) fn run(args: &[String], token: Option<&str>) -> Server {
        Server::run_env(args, token, &[])
    }

    /// [`Server::run`] with extra environment variables.
    pub(crate) fn run_env(args: &[String], token: Option<&str>, env: &[(String, String)]) -> Server {
        let mut command = Command::new(BIN);
        command
            .args(args)
            .envs(env.iter().map(|(k, v)| (k, v)))
            .env("ROTORPHASE_LOG", "warn")
            .env_remove("ROTORPHASE_TOKEN")
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        if let Some(t) = token {
            command.env("ROTORPHASE_TOKEN", t);
        }
        let mut child = command.spawn().unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let base =
            line.trim().strip_prefix("listening on ").unwrap_or_else(|| panic!("server said `{line}`")).to_string();
        Server { child, base, http: reqwest::Client::new() }
    }

    /// The server's process id.
    pub(crate) fn pid(&self) -> u32 {
        self.child.id()
    }

    pub(crate) fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub(crate) async fn get(&self, path: &str) -> (StatusCode, Value) {
        let r = self.http.get(self.url(path)).send().await.unwrap();
        let status = r.status();
        (status, r.json().await.unwrap_or(Value::Null))
    }

    pub(crate) fn post(&self, path: &str) -> reqwest::RequestBuilder {
        self.http.post(self.url(path)).bearer_auth(TOKEN)
    }

    pub(crate) async fn send(request: reqwest::RequestBuilder) -> (StatusCode, reqwest::header::HeaderMap, Value) {
        let r = request.send().await.unwrap();
        let (status, headers) = (r.status(), r.headers().clone());
        (status, headers, r.json().await.unwrap_or(Value::Null))
    }

    /// A ready solution of the quad on the coarse ground grid.
    pub(crate) async fn quad_solution(&self) -> String {
        let body = json!({"case": "quad_forward", "grids": [{"kind": "ground", "spacing_m": 20.0}]});
        let (status, _, view) = Server::send(self.post("/v1/solutions").json(&body)).await;
        assert!(status == StatusCode::ACCEPTED || status == StatusCode::OK, "{status} {view}");
        let id = view["id"].as_str().unwrap().to_string();
        self.until(&format!("/v1/solutions/{id}"), |v| v["status"] == "ready").await;
        id
    }

    pub(crate) async fn submit(&self, body: Value) -> String {
        let (status, headers, view) = Server::send(self.post("/v1/jobs").json(&body)).await;
        assert_eq!(status, StatusCode::ACCEPTED, "{view}");
        let id = view["id"].as_str().unwrap().to_string();
        assert_eq!(headers["location"], format!("/v1/jobs/{id}").as_str());
        assert!(headers.contains_key("retry-after"));
        id
    }

    /// Polls `path` until `done` holds (bounded wait, not a timing assertion).
    pub(crate) async fn until(&self, path: &str, done: impl Fn(&Value) -> bool) -> Value {
        let deadline = Instant::now() + Duration::from_secs(180);
        loop {
            let (status, v) = self.get(path).await;
            assert_eq!(status, StatusCode::OK, "{path}: {v}");
            if done(&v) {
                return v;
            }
            assert!(v["state"] != "failed", "{path}: {v}");
            assert!(Instant::now() < deadline, "{path} never got there: {v}");
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }

    pub(crate) async fn trials(&self, job: &str) -> Vec<Value> {
        let (status, page) = self.get(&format!("/v1/jobs/{job}/trials?after=0&limit=10000")).await;
        assert_eq!(status, StatusCode::OK);
        page["trials"].as_array().unwrap().clone()
    }

    pub(crate) fn kill(mut self) {
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }

    /// SIGTERM, then the exit status.
    pub(crate) fn terminate(mut self) -> std::process::ExitStatus {
        let pid = self.child.id().to_string();
        assert!(Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
        self.child.wait().unwrap()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The command line's uninterrupted random search on the quad's front sector (the coarse grid).
pub(crate) fn uninterrupted(budget: usize, seed: u64) -> Value {
    let (budget, seed) = (budget.to_string(), seed.to_string());
    cli_json(&[
        "optimise",
        "quad_forward",
        "--sector",
        "front",
        "--grid",
        GRID,
        "--method",
        "random",
        "--budget",
        &budget,
        "--seed",
        &seed,
        "--json",
    ])
}

pub(crate) fn cli_json(args: &[&str]) -> Value {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn is_problem(headers: &reqwest::header::HeaderMap, body: &Value, status: StatusCode) {
    assert_eq!(headers["content-type"], "application/problem+json", "{body}");
    assert_eq!(body["status"], status.as_u16(), "{body}");
    assert!(body["type"].as_str().unwrap().starts_with("urn:rotorphase:problem:"), "{body}");
    assert!(body["detail"].is_string(), "{body}");
}

/// List cases → create the quad solution → evaluate the thesis front phases → a front-sector job
/// per method → poll (ETag) to succeeded → each result equals the CLI's for the same seed and
/// budget. Both front ends take one request type and call the same pipeline functions on the same
/// fields, so the documents are equal field for field (tolerance: none, every float bit for bit);
/// the direct confirm agrees with the fast value within 0.05 dB (the phasor ≡ direct FW-H
/// tolerance of tests/suite/phasing.rs).
#[tokio::test]
async fn user_flow_matches_the_cli() {
    let dir = workdir("flow");
    let server = Server::start(&dir, &[], None);
    let (status, cases) = server.get("/v1/cases").await;
    assert_eq!(status, StatusCode::OK);
    assert!(cases["cases"].as_array().unwrap().iter().any(|c| c["name"] == "quad_forward" && c["rotors"] == 4));

    let solution = server.quad_solution().await;
    let body = json!({"case": "quad_forward", "grids": [{"kind": "ground", "spacing_m": 20.0}]});
    let (status, _, again) = Server::send(server.post("/v1/solutions").json(&body)).await;
    assert_eq!((status, again["id"].as_str()), (StatusCode::OK, Some(solution.as_str())), "cached: 200, same id");

    let request = json!({"sector": "front", "phases_deg": [THESIS_FRONT, [0.0, 0.0, 0.0, 0.0]], "grid_metrics": true,
        "spectra_at": [3]});
    let (status, _, evaluation) =
        Server::send(server.post(&format!("/v1/solutions/{solution}/evaluations")).json(&request)).await;
    assert_eq!(status, StatusCode::OK, "{evaluation}");
    let phases = THESIS_FRONT.map(|p| p.to_string()).join(",");
    let file = dir.join("phases.csv");
    std::fs::write(&file, format!("{phases}\n0,0,0,0\n")).unwrap();
    let cli = cli_json(&[
        "evaluate",
        "quad_forward",
        "--phases-file",
        file.to_str().unwrap(),
        "--sector",
        "front",
        "--grid",
        GRID,
        "--grid-metrics",
        "--spectra-at",
        "3",
        "--json",
    ]);
    assert_eq!(evaluation, cli, "the service's evaluation document is the CLI's");
    let served = evaluation["results"][0]["sector_mean_oaspl_db"].as_f64().unwrap();
    assert!(
        served < evaluation["baseline_sector_mean_oaspl_db"].as_f64().unwrap() - 5.0,
        "the front phases quieten the front"
    );

    for (method, budget) in [("gp", 30), ("gp_scalar", 30), ("rbf", 30), ("de", 90)] {
        let mut body =
            json!({"solution_id": solution, "sector": "front", "method": method, "budget": budget, "seed": 3});
        if method == "gp" {
            body["confirm"] = json!({"model": "direct"});
        }
        let job = server.submit(body).await;
        if method == "gp" {
            conditional_polls_until_done(&server, &job).await;
        }
        let result = server.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        assert_eq!(result["progress"]["evaluations"], budget, "{result}");
        let (status, result) = server.get(&format!("/v1/jobs/{job}/result")).await;
        assert_eq!(status, StatusCode::OK);
        let budget = budget.to_string();
        let mut args = vec!["optimise", "quad_forward", "--sector", "front", "--grid", GRID, "--method", method];
        args.extend(["--budget", &budget, "--seed", "3", "--json"]);
        if method == "gp" {
            args.extend(["--confirm", "--confirm-model", "direct"]);
        }
        let cli = cli_json(&args);
        assert_eq!(result, cli, "{method}: the job's result is the CLI's");
        if method != "gp" {
            continue;
        }
        let trials = server.trials(&job).await;
        assert_eq!(trials.len(), 30);
        for (t, h) in trials.iter().zip(result["history"].as_array().unwrap()) {
            assert_eq!((&t["evaluation"], &t["value_db"]), (&h["evaluation"], &h["value_db"]));
        }
        let (status, t) = server.get(&format!("/v1/jobs/{job}/trials?after=25")).await;
        assert_eq!((status, t["trials"].as_array().unwrap().len(), &t["next_after"]), (StatusCode::OK, 5, &json!(30)));
        let c = &result["confirmation"];
        assert_eq!(c["model"], "direct", "{c}");
        assert!(c["difference_db"].as_f64().unwrap().abs() <= 0.05, "{c}");
        assert_eq!(c["fast_sector_mean_oaspl_db"], result["sector_mean_oaspl_db"]);
        // the event stream of a finished job: its state, then the end of the stream
        let text =
            server.http.get(server.url(&format!("/v1/jobs/{job}/events"))).send().await.unwrap().text().await.unwrap();
        assert!(text.contains("event: job") && text.contains("\"state\":\"succeeded\""), "{text}");
    }
    let metrics = server.http.get(server.url("/metrics")).send().await.unwrap().text().await.unwrap();
    assert!(metrics.contains("rotorphase_http_requests_total"), "{metrics}");
    server.kill();
}

/// Constraints and a trade-off through the service: a job with `constraints` (outside the sector
/// and the sound power, on a solution with the 5° hemisphere the command line builds for it) and a
/// job with `pareto` give the CLI's documents field for field (tolerance: none).
#[tokio::test]
async fn constrained_and_trade_off_jobs_match_the_cli() {
    let dir = workdir("constraints");
    let server = Server::start(&dir, &[], None);
    let body = json!({"case": "quad_forward", "grids": [{"kind": "ground", "spacing_m": 20.0},
        {"kind": "hemisphere", "step_deg": 5.0}]});
    let (status, _, created) = Server::send(server.post("/v1/solutions").json(&body)).await;
    assert!(status.is_success(), "{created}");
    let solution = created["id"].as_str().unwrap().to_string();
    server.until(&format!("/v1/solutions/{solution}"), |v| v["status"] == "ready").await;
    let jobs = [
        (
            json!({"solution_id": solution, "budget": 30, "seed": 3, "constraints": ["max-outside:-5", "power:-4.5"]}),
            vec!["--budget", "30", "--seed", "3", "--constraint", "max-outside:-5", "--constraint", "power:-4.5"],
        ),
        (
            json!({"solution_id": solution, "budget": 24, "seed": 3, "pareto": "port"}),
            vec!["--budget", "24", "--seed", "3", "--pareto", "port"],
        ),
    ];
    for (body, flags) in jobs {
        let job = server.submit(body).await;
        server.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        let (status, result) = server.get(&format!("/v1/jobs/{job}/result")).await;
        assert_eq!(status, StatusCode::OK);
        let mut args = vec!["optimise", "quad_forward", "--grid", GRID, "--json"];
        args.extend(flags);
        assert_eq!(result, cli_json(&args), "{args:?}: the job's result is the CLI's");
        assert!(result.get("constraints").is_some() || result.get("pareto").is_some(), "{result}");
    }
    server.kill();
}

/// A flyover job (a schedule searched for a ground area) gives the CLI's `flyover --json` document
/// field for field (its `solution_id` names the service's solution, whose grids the flyover does
/// not use, so it alone differs), and a WAV download is byte for byte the file `listen` writes.
#[tokio::test]
async fn flyover_jobs_and_wav_downloads_match_the_cli() {
    let dir = workdir("flyover");
    let server = Server::start(&dir, &[], None);
    let solution = server.quad_solution().await;
    let flyover = json!({"spacing_m": 25.0, "half_width_m": 100.0, "length_m": 500.0,
        "area": {"x_m": 250.0, "y_m": 0.0, "radius_m": 100.0}, "optimise_segments": 3, "seed": 2});
    let (status, headers, view) =
        Server::send(server.post("/v1/flyovers").json(&json!({"solution_id": solution, "flyover": flyover}))).await;
    assert_eq!(status, StatusCode::ACCEPTED, "{view}");
    assert_eq!(view["kind"], "flyover");
    let job = view["id"].as_str().unwrap().to_string();
    assert_eq!(headers["location"], format!("/v1/jobs/{job}").as_str());
    server.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
    let (status, mut result) = server.get(&format!("/v1/jobs/{job}/result")).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(result["solution_id"], solution.as_str());
    let mut cli = cli_json(&[
        "flyover",
        "quad_forward",
        "--spacing-m",
        "25",
        "--half-width-m",
        "100",
        "--length-m",
        "500",
        "--area",
        "250,0,100",
        "--optimise-segments",
        "3",
        "--seed",
        "2",
        "--json",
    ]);
    result.as_object_mut().unwrap().remove("solution_id");
    cli.as_object_mut().unwrap().remove("solution_id");
    assert_eq!(result, cli, "the flyover job's result is the CLI's");
    assert!(
        result["optimisation"]["scheduled_mean_sel_db"].as_f64()
            <= result["optimisation"]["constant_mean_sel_db"].as_f64()
    );
    // a bad flyover names its field inside `flyover`
    let bad = json!({"solution_id": solution, "flyover": {"optimise_segments": 3}});
    let (status, _, problem) = Server::send(server.post("/v1/flyovers").json(&bad)).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{problem}");
    assert!(problem.to_string().contains("flyover.optimise_segments"), "{problem}");

    let listen = json!({"phases_deg": [0.0, 10.0, 20.0, 30.0], "observer_m": [0.0, -50.0, -100.0], "seconds": 1.0});
    let r = server.post(&format!("/v1/solutions/{solution}/listen")).json(&listen).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    assert_eq!(r.headers()["content-type"], "audio/wav");
    let scale: f64 = r.headers()["x-pa-per-full-scale"].to_str().unwrap().parse().unwrap();
    let wav = r.bytes().await.unwrap();
    let out = dir.join("quad.wav");
    let summary = cli_json(&[
        "listen",
        "quad_forward",
        "--phases",
        "0,10,20,30",
        "--observer",
        "0,-50,-100",
        "--seconds",
        "1",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(wav.as_ref(), std::fs::read(&out).unwrap().as_slice(), "the download is the CLI's file");
    assert_eq!(scale, summary["files"][0]["pa_per_full_scale"].as_f64().unwrap());
    for bad in [
        json!({"observer_m": [0.0, 0.0, -100.0], "seconds": 120.0}),
        json!({"observer_m": [0.0, 0.0, -100.0], "seconds": 1e-9}),
        json!({"observer_m": [1e300, 0.0, -100.0], "seconds": 1.0}),
    ] {
        let (status, _, problem) =
            Server::send(server.post(&format!("/v1/solutions/{solution}/listen")).json(&bad)).await;
        assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{bad}: {problem}");
    }
    server.kill();
}

/// Polls a job with `If-None-Match` until it succeeds: 304 while unchanged, and 304 after the
/// final state too.
async fn conditional_polls_until_done(server: &Server, job: &str) {
    let (mut polls, mut not_modified, mut tag) = (0, 0, String::new());
    loop {
        let mut r = server.http.get(server.url(&format!("/v1/jobs/{job}")));
        if !tag.is_empty() {
            r = r.header("if-none-match", &tag);
        }
        let r = r.send().await.unwrap();
        polls += 1;
        if r.status() == StatusCode::NOT_MODIFIED {
            not_modified += 1;
            continue;
        }
        assert_eq!(r.status(), StatusCode::OK);
        tag = r.headers()["etag"].to_str().unwrap().to_string();
        let v: Value = r.json().await.unwrap();
        if v["state"] == "succeeded" {
            break;
        }
        assert!(polls < 100_000 && v["state"] != "failed", "{v}");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let r = server.http.get(server.url(&format!("/v1/jobs/{job}"))).header("if-none-match", &tag).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NOT_MODIFIED);
    assert!(not_modified <= polls);
}

/// A job whose full confirm diverges (45° steps, a vortex core of 0.001 chords) is accepted (the
/// options are within their ranges), then fails with the simulation's reason, its search's report
/// kept as the result: a failed computation, never bad input.
#[tokio::test]
async fn a_diverging_confirm_fails_the_job_with_its_reason() {
    let dir = workdir("diverge");
    let server = Server::start(&dir, &[], None);
    let solution = server.quad_solution().await;
    let job = server
        .submit(json!({"solution_id": solution, "budget": 5, "confirm": {"step_deg": 45.0, "core_over_c75": 0.001}}))
        .await;
    let view = server.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "failed" || v["state"] == "succeeded").await;
    assert_eq!(view["state"], "failed", "{view}");
    assert!(view["error"].as_str().unwrap().contains("diverged"), "{view}");
    let (status, result) = server.get(&format!("/v1/jobs/{job}/result")).await;
    assert_eq!(status, StatusCode::OK, "{result}");
    assert_eq!(result["evaluations"], 5);
    assert!(result.get("confirmation").is_none(), "{result}");
    server.kill();
}

/// SIGKILL while a job runs, restart on the same database: the job finishes, no trial is lost or
/// changed, earlier results are intact; a SIGTERM later checkpoints it (exit 0) and it finishes
/// after the next start. Random search replays exactly, so the result equals an uninterrupted
/// CLI run with the same seed (tolerance 1e-12 dB).
#[tokio::test]
async fn durability_across_kill_and_restart() {
    let dir = workdir("durability");
    // a killed server's job waits for its lease to expire: short leases keep the test short
    let leases = ["--lease-s", "2", "--heartbeat-s", "0.5"];
    let server = Server::start(&dir, &leases, None);
    let solution = server.quad_solution().await;
    let earlier = server.submit(json!({"solution_id": solution, "method": "random", "budget": 40, "seed": 1})).await;
    server.until(&format!("/v1/jobs/{earlier}"), |v| v["state"] == "succeeded").await;
    let (_, earlier_result) = server.get(&format!("/v1/jobs/{earlier}/result")).await;

    let budget = 1500;
    let job = server.submit(json!({"solution_id": solution, "method": "random", "budget": budget, "seed": 7})).await;
    let seen = server.until(&format!("/v1/jobs/{job}"), |v| v["progress"]["evaluations"].as_i64() > Some(100)).await;
    assert_eq!(seen["state"], "running", "{seen}");
    let before = server.trials(&job).await;
    server.kill();

    let server = Server::start(&dir, &leases, None);
    let (_, resumed) = server.get(&format!("/v1/jobs/{job}")).await;
    assert!(resumed["progress"]["evaluations"].as_i64().unwrap() >= before.len() as i64, "{resumed}");
    server
        .until(&format!("/v1/jobs/{job}"), |v| {
            v["attempts"] == 2 && v["progress"]["evaluations"].as_i64() > Some(before.len() as i64 + 50)
        })
        .await;
    // an open event stream must not hold the graceful stop: the server ends it and exits 0
    let mut events = server.http.get(server.url(&format!("/v1/jobs/{job}/events"))).send().await.unwrap();
    assert_eq!(events.status(), StatusCode::OK);
    // the first event is written when the body is first polled: read it before the stop, which
    // would otherwise race it (and re-queue the job first)
    let mut text = String::new();
    while !text.contains("\n\n") {
        let chunk = events.chunk().await.unwrap().expect("the first event before the stream ends");
        text.push_str(&String::from_utf8_lossy(&chunk));
    }
    let status = server.terminate();
    assert!(status.success(), "graceful stop: {status}");
    while let Some(chunk) = events.chunk().await.unwrap() {
        text.push_str(&String::from_utf8_lossy(&chunk));
    }
    assert!(text.contains("event: job") && text.contains("\"state\":\"running\""), "{text}");

    let server = Server::start(&dir, &leases, None);
    let done = server.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
    assert_eq!(done["attempts"], 3, "{done}");
    let after = server.trials(&job).await;
    assert_eq!(after.len(), budget);
    for (i, t) in after.iter().enumerate() {
        assert_eq!(t["evaluation"], i + 1);
    }
    assert_eq!(&after[..before.len()], &before[..], "recorded trials are kept as they were");
    let (_, result) = server.get(&format!("/v1/jobs/{job}/result")).await;
    let cli = uninterrupted(budget, 7);
    let (ours, theirs) =
        (result["sector_mean_oaspl_db"].as_f64().unwrap(), cli["sector_mean_oaspl_db"].as_f64().unwrap());
    assert!((ours - theirs).abs() <= 1e-12, "resumed {ours} dB, uninterrupted {theirs} dB");
    assert_eq!(result["best_phases_deg"], cli["best_phases_deg"]);
    assert!(result["warnings"].as_array().unwrap().is_empty(), "{}", result["warnings"]);
    let (_, earlier_again) = server.get(&format!("/v1/jobs/{earlier}/result")).await;
    assert_eq!(earlier_again, earlier_result);
    server.kill();
}

/// Idempotency keys, cancel of running and queued jobs, pagination and the state filter, the
/// queue limit (429), the body limit (413), 404/409/422, every one a problem document.
#[tokio::test]
async fn jobs_contract_and_error_paths() {
    let dir = workdir("contract");
    let server = Server::start(&dir, &["--max-queued-jobs", "3", "--max-body-bytes", "8192"], None);
    let solution = server.quad_solution().await;
    let long = json!({"solution_id": solution, "method": "random", "budget": 1000000, "batch": 1, "seed": 5});

    // idempotency: same key and body → the same job; same key, other body → 422
    let keyed = |body: &Value| server.post("/v1/jobs").header("idempotency-key", "k-1").json(body);
    let (s1, _, first) = Server::send(keyed(&long)).await;
    let (s2, _, second) = Server::send(keyed(&long)).await;
    assert_eq!((s1, s2), (StatusCode::ACCEPTED, StatusCode::ACCEPTED));
    assert_eq!(first["id"], second["id"]);
    let other = json!({"solution_id": solution, "method": "random", "budget": 1000000, "seed": 6});
    let (s3, h3, p3) = Server::send(keyed(&other)).await;
    is_problem(&h3, &p3, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(s3, StatusCode::UNPROCESSABLE_ENTITY);
    let running = first["id"].as_str().unwrap().to_string();
    server.until(&format!("/v1/jobs/{running}"), |v| v["state"] == "running").await;

    // three queued behind it fill the queue; the next is 429 with Retry-After
    let mut queued = Vec::new();
    for seed in 0..3 {
        queued.push(
            server.submit(json!({"solution_id": solution, "method": "random", "budget": 10, "seed": seed})).await,
        );
    }
    let (status, headers, problem) =
        Server::send(server.post("/v1/jobs").json(&json!({"solution_id": solution, "method": "random", "budget": 10})))
            .await;
    assert_eq!(status, StatusCode::TOO_MANY_REQUESTS);
    is_problem(&headers, &problem, status);
    assert!(headers.contains_key("retry-after"));

    // pagination over the four jobs, oldest first, and the state filter
    let mut ids = Vec::new();
    let mut token: Option<String> = None;
    loop {
        let path = match &token {
            Some(t) => format!("/v1/jobs?page_size=3&page_token={t}"),
            None => "/v1/jobs?page_size=3".to_string(),
        };
        let (status, page) = server.get(&path).await;
        assert_eq!(status, StatusCode::OK, "{page}");
        ids.extend(page["jobs"].as_array().unwrap().iter().map(|j| j["id"].as_str().unwrap().to_string()));
        match page["next_page_token"].as_str() {
            Some(t) => token = Some(t.to_string()),
            None => break,
        }
    }
    let expected: Vec<String> = std::iter::once(running.clone()).chain(queued.iter().cloned()).collect();
    assert_eq!(ids, expected);
    let (_, page) = server.get("/v1/jobs?state=queued").await;
    assert_eq!(page["jobs"].as_array().unwrap().len(), 3);
    // an empty token is the first page (AIP-158), an integral number an integer
    let (status, page) = server.get("/v1/jobs?page_size=3.0&page_token=").await;
    assert_eq!(status, StatusCode::OK, "{page}");
    let first: Vec<&str> = page["jobs"].as_array().unwrap().iter().map(|j| j["id"].as_str().unwrap()).collect();
    assert_eq!(first, ids[..3].iter().map(String::as_str).collect::<Vec<_>>());
    let (status, headers, problem) = Server::send(server.http.get(server.url("/v1/jobs?page_token=zz"))).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    is_problem(&headers, &problem, status);
    let (status, headers, problem) = Server::send(server.http.get(server.url("/v1/jobs?state=sleeping"))).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    is_problem(&headers, &problem, status);

    // 409: no result yet, a live job cannot be deleted, the solution is in use
    let (status, headers, problem) =
        Server::send(server.http.get(server.url(&format!("/v1/jobs/{running}/result")))).await;
    assert_eq!(status, StatusCode::CONFLICT);
    is_problem(&headers, &problem, status);
    let (status, _, _) = Server::send(server.http.delete(server.url(&format!("/v1/jobs/{running}")))).await;
    assert_eq!(status, StatusCode::CONFLICT);
    let (status, _, _) = Server::send(server.http.delete(server.url(&format!("/v1/solutions/{solution}")))).await;
    assert_eq!(status, StatusCode::CONFLICT);

    // cancel: a queued job at once (200), the running one after its batch (202, then cancelled)
    let (status, _, view) = Server::send(server.post(&format!("/v1/jobs/{}/cancel", queued[2]))).await;
    assert_eq!((status, &view["state"]), (StatusCode::OK, &json!("cancelled")));
    let (status, _, view) = Server::send(server.post(&format!("/v1/jobs/{running}/cancel"))).await;
    assert_eq!(status, StatusCode::ACCEPTED, "{view}");
    let done = server.until(&format!("/v1/jobs/{running}"), |v| v["state"] == "cancelled").await;
    let evaluations = done["progress"]["evaluations"].as_i64().unwrap();
    assert!(evaluations > 0 && evaluations < 1_000_000, "{done}");
    let (status, result) = server.get(&format!("/v1/jobs/{running}/result")).await;
    assert_eq!((status, &result["termination"]), (StatusCode::OK, &json!("cancelled")));
    assert_eq!(result["evaluations"].as_i64(), Some(evaluations));
    let (status, headers, problem) = Server::send(server.post(&format!("/v1/jobs/{running}/cancel"))).await;
    assert_eq!(status, StatusCode::CONFLICT);
    is_problem(&headers, &problem, status);
    let (status, _, _) = Server::send(server.http.delete(server.url(&format!("/v1/jobs/{}", queued[2])))).await;
    assert_eq!(status, StatusCode::NO_CONTENT);
    let (status, _) = server.get(&format!("/v1/jobs/{}", queued[2])).await;
    assert_eq!(status, StatusCode::NOT_FOUND);

    // 404s
    for path in ["/v1/jobs/nope", "/v1/solutions/nope", "/v1/cases/nope", "/v1/nowhere", "/v1/jobs/nope/trials"] {
        let (status, headers, problem) = Server::send(server.http.get(server.url(path))).await;
        assert_eq!(status, StatusCode::NOT_FOUND, "{path}");
        is_problem(&headers, &problem, status);
    }

    // 413 over the body limit; 400 malformed JSON; 415 not JSON; 422 bad values
    let big = json!({"phases_deg": vec![[0.0, 90.0, -45.0, -45.0]; 400]});
    let evaluations = format!("/v1/solutions/{solution}/evaluations");
    let (status, headers, problem) = Server::send(server.post(&evaluations).json(&big)).await;
    assert_eq!(status, StatusCode::PAYLOAD_TOO_LARGE);
    is_problem(&headers, &problem, status);
    let bad_json = server.post(&evaluations).header("content-type", "application/json").body("{\"phases_deg\": [[0,");
    let (status, headers, problem) = Server::send(bad_json).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    is_problem(&headers, &problem, status);
    let (status, headers, problem) = Server::send(server.post(&evaluations).body("phases")).await;
    assert_eq!(status, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    is_problem(&headers, &problem, status);
    let invalid = [
        (evaluations.as_str(), json!({"phases_deg": [[0.0, 90.0, -45.0]]})),
        (evaluations.as_str(), json!({"phases_deg": [[0.0, 90.0, -45.0, -45.0]], "sector": "aft"})),
        (evaluations.as_str(), json!({"phases_deg": [[0.0, 90.0, -45.0, -45.0]], "grid": "hemisphere"})),
        (evaluations.as_str(), json!({"phases_deg": "all"})),
        (evaluations.as_str(), json!({"phases_deg": [[0.0, 90.0, -45.0, -45.0]], "spectra_at": [100000]})),
        ("/v1/solutions", json!({"case": "quad_forward", "grids": [{"kind": "ground", "spacing_m": 1.0}]})),
        ("/v1/solutions", json!({"case": "zeppelin"})),
        ("/v1/solutions", json!({"case_toml": "[case]\nname = 3"})),
        ("/v1/jobs", json!({"solution_id": solution, "method": "simplex"})),
        ("/v1/jobs", json!({"solution_id": solution, "budget": 100000})),
        ("/v1/jobs", json!({"solution_id": solution, "method": "gp_scalar", "budget": 501})),
        ("/v1/jobs", json!({"solution_id": solution, "method": "rbf", "budget": 501})),
        ("/v1/jobs", json!({"solution_id": solution, "phase_error_deg": 180.5})),
        ("/v1/jobs", json!({"solution_id": solution, "phase_error_deg": -1.0})),
        ("/v1/jobs", json!({"solution_id": solution, "budget": 20.5})),
        ("/v1/jobs", json!({"solution_id": solution, "confirm": {"sections": 2}})),
        ("/v1/jobs", json!({"solution_id": solution, "confirm": {"sections": 8}, "confirm_sections": 8})),
        ("/v1/jobs", json!({"solution_id": solution, "sector": "front", "colour": "red"})),
        ("/v1/solutions", json!({"case": "quad_forward", "colour": "red"})),
        ("/v1/jobs", json!({"case": "nasa_single"})),
        ("/v1/jobs", json!({"solution_id": "nope"})),
        ("/v1/jobs", json!({"solution_id": solution, "case": "quad_forward"})),
        ("/v1/jobs", json!({"solution_id": solution, "confirm": true, "confirm_model": "vortex"})),
        ("/v1/jobs", json!({"solution_id": solution, "confirm_step_deg": 25.0})),
        ("/v1/jobs", json!({"solution_id": solution, "confirm_step_deg": -10.0})),
        ("/v1/jobs", json!({"solution_id": solution, "confirm_sections": 2})),
        ("/v1/jobs", json!({"solution_id": solution, "confirm_revolutions": 0})),
        ("/v1/jobs", json!({"solution_id": solution, "confirm": false, "confirm_model": "direct"})),
        ("/v1/jobs", json!({"solution_id": solution, "confirm_sections": "many"})),
        ("/v1/jobs", json!({"solution_id": solution, "rotor_model": "vortex"})),
        ("/v1/solutions", json!({"case": "quad_forward", "rotor_model": "panel"})),
    ];
    for (path, body) in invalid {
        let (status, headers, problem) = Server::send(server.post(path).json(&body)).await;
        assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{path} {body}: {problem}");
        is_problem(&headers, &problem, status);
    }
    let (_, page) = server.get("/v1/jobs").await;
    assert_eq!(page["jobs"].as_array().unwrap().len(), 3, "rejected submissions left no job");

    // the rotor model: `bemt` is the default (the same solution), `vortex` another solution whose
    // rotors are the isolated free-wake ones (a hovering rig rotor: within 10 % of blade elements,
    // the acceptance of `aero::vortex`, but not equal)
    let quad = |model: &str| json!({"case": "quad_forward", "grids": [{"kind": "ground", "spacing_m": 20.0}], "rotor_model": model});
    let (_, _, view) = Server::send(server.post("/v1/solutions").json(&quad("bemt"))).await;
    assert_eq!(view["id"].as_str(), Some(solution.as_str()));
    let rig = |model: &str| json!({"case": "nasa_single", "grids": [{"kind": "hemisphere", "step_deg": 45.0}], "rotor_model": model});
    let mut thrust = Vec::new();
    for model in ["bemt", "vortex"] {
        let (status, _, view) = Server::send(server.post("/v1/solutions").json(&rig(model))).await;
        assert!(status == StatusCode::ACCEPTED || status == StatusCode::OK, "{status} {view}");
        let id = view["id"].as_str().unwrap().to_string();
        let view = server.until(&format!("/v1/solutions/{id}"), |v| v["status"] == "ready").await;
        assert_eq!(view["summary"]["rotor_model"], model, "{view}");
        thrust.push(view["summary"]["rotors"][0]["thrust_n"].as_f64().unwrap());
    }
    let ratio = thrust[1] / thrust[0];
    assert!((ratio - 1.0).abs() < 0.1 && (ratio - 1.0).abs() > 1e-4, "vortex/bemt thrust {thrust:?}");
    server.kill();
}

/// The full confirm of a job (coarse options: 6 sections, 30° steps, 3 revolutions) is the CLI's
/// `optimise --confirm` for the same seed and options, identical to the last bit (the same
/// pipeline on the same solution); bad confirm options of the CLI exit 2 (bad input). A cancel
/// during a full confirm (seen through the job's `progress.phase`) finishes the job cancelled
/// with the search's result intact and the confirmation `stopped`.
#[tokio::test]
async fn full_confirm_matches_the_cli_and_cancels_between_revolutions() {
    let dir = workdir("confirm");
    let server = Server::start(&dir, &[], None);
    let solution = server.quad_solution().await;
    let job = server
        .submit(json!({"solution_id": solution, "method": "random", "budget": 20, "seed": 5,
            "confirm": true, "confirm_revolutions": 3, "confirm_step_deg": 30.0, "confirm_sections": 6}))
        .await;
    let (_, view) = server.get(&format!("/v1/jobs/{job}")).await;
    assert_eq!(view["confirm_model"], "full", "{view}");
    server.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
    let (_, result) = server.get(&format!("/v1/jobs/{job}/result")).await;
    let coarse = ["--confirm-revolutions", "3", "--confirm-step-deg", "30", "--confirm-sections", "6"];
    let mut args = vec!["optimise", "quad_forward", "--grid", GRID, "--method", "random", "--budget", "20"];
    args.extend(["--seed", "5", "--confirm", "--json"]);
    args.extend(coarse);
    let map = dir.join("difference.svg");
    args.extend(["--confirm-map", map.to_str().unwrap()]);
    let cli = cli_json(&args);
    let svg = std::fs::read_to_string(&map).unwrap();
    assert!(svg.contains("<svg") && svg.contains("ΔOASPL [dB]"), "an SVG of {} bytes", svg.len());
    assert_eq!(result["best_phases_deg"], cli["best_phases_deg"]);
    assert_eq!(result["confirmation"], cli["confirmation"]);
    let c = &result["confirmation"];
    assert_eq!(
        (&c["model"], &c["full"]["sections"], &c["full"]["step_deg"]),
        (&json!("full"), &json!(6), &json!(30.0))
    );
    assert_eq!(c["full"]["difference_map_db"].as_array().unwrap().len(), 384, "one per observer of ground:20");

    for bad in [["--confirm-step-deg", "25"], ["--confirm-model", "vortex"], ["--confirm-sections", "1"]] {
        let mut args = vec!["optimise", "quad_forward", "--grid", GRID, "--budget", "5", "--confirm", "--json"];
        args.extend(bad);
        let out = Command::new(BIN).args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", String::from_utf8_lossy(&out.stderr));
    }

    // a budget of revolutions the test never waits for: the cancel is what ends it
    let long = server
        .submit(json!({"solution_id": solution, "method": "random", "budget": 20, "seed": 5,
            "confirm_revolutions": 1000, "confirm_step_deg": 10.0, "confirm_sections": 12}))
        .await;
    let seen = server.until(&format!("/v1/jobs/{long}"), |v| v["progress"]["phase"] == "confirm").await;
    assert_eq!(seen["progress"]["confirm"]["revolutions"], 1000, "{seen}");
    assert!(seen["progress"]["confirm"]["revolution"].as_u64() >= Some(1), "{seen}");
    let (status, _, view) = Server::send(server.post(&format!("/v1/jobs/{long}/cancel"))).await;
    assert_eq!(status, StatusCode::ACCEPTED, "{view}");
    let done = server.until(&format!("/v1/jobs/{long}"), |v| v["state"] == "cancelled").await;
    assert_eq!(done["progress"]["phase"], "search", "{done}");
    let (status, cancelled) = server.get(&format!("/v1/jobs/{long}/result")).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!((&cancelled["evaluations"], &cancelled["termination"]), (&json!(20), &json!("budget")));
    assert_eq!(cancelled["best_phases_deg"], result["best_phases_deg"], "the search's result is intact");
    assert_eq!(cancelled["sector_mean_oaspl_db"], result["sector_mean_oaspl_db"]);
    assert_eq!(cancelled["confirmation"]["full"]["termination"], "stopped", "{}", cancelled["confirmation"]);
    server.kill();
}

/// A refined job (coarse confirm, 3 rounds) is the CLI's `optimise --refine` for the same seed and
/// options: the same rounds, phases, predictions, full values and stop, bit for bit (wall times
/// aside); its progress names the round; `refine` with the direct confirm is refused (422). Killed
/// (SIGKILL) in round 2 and restarted, a job takes round 1 from the store without simulating it
/// again and finishes with the same round 1 and the same round 2 (the free-wake start, impulsive).
#[tokio::test]
async fn refined_job_matches_the_cli() {
    let dir = workdir("refine");
    // the killed server's job waits for its lease to expire: short leases keep the test short
    let leases = ["--lease-s", "2", "--heartbeat-s", "0.5"];
    let server = Server::start(&dir, &leases, None);
    let solution = server.quad_solution().await;
    let confirm = json!({"revolutions": 3, "step_deg": 30.0, "sections": 6});
    let job = server
        .submit(json!({"solution_id": solution, "method": "random", "budget": 20, "seed": 5,
            "confirm": confirm, "refine": {"rounds": 3}}))
        .await;
    let seen =
        server.until(&format!("/v1/jobs/{job}"), |v| v["progress"]["confirm"]["round"].as_u64() >= Some(2)).await;
    assert_eq!(seen["progress"]["phase"], "confirm", "{seen}");
    server.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
    let (_, result) = server.get(&format!("/v1/jobs/{job}/result")).await;
    let mut args = vec!["optimise", "quad_forward", "--grid", GRID, "--method", "random", "--budget", "20"];
    args.extend(["--seed", "5", "--confirm", "--json", "--refine", "--refine-rounds", "3"]);
    args.extend(["--confirm-revolutions", "3", "--confirm-step-deg", "30", "--confirm-sections", "6"]);
    let cli = cli_json(&args);
    let strip = |v: &Value| {
        let mut v = v["refinement"].clone();
        for round in v["rounds"].as_array_mut().unwrap() {
            round.as_object_mut().unwrap().remove("wall_s");
        }
        v
    };
    let refinement = strip(&result);
    assert_eq!(refinement["rounds"].as_array().map(Vec::len), Some(3), "{refinement}");
    assert_eq!(refinement, strip(&cli));
    assert_eq!(result["confirmation"], cli["confirmation"]);
    assert!(result["refinement"]["rounds"][0]["wall_s"].as_f64() > Some(0.0), "{}", result["refinement"]);

    let (status, _, problem) = Server::send(server.post("/v1/jobs").json(&json!({"solution_id": solution,
        "confirm": {"model": "direct"}, "refine": true})))
    .await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{problem}");

    // SIGKILL in round 2: the restarted job takes round 1 from the store instead of simulating it
    let again = server
        .submit(json!({"solution_id": solution, "method": "random", "budget": 20, "seed": 5,
            "confirm": confirm, "refine": {"rounds": 3}}))
        .await;
    server.until(&format!("/v1/jobs/{again}"), |v| v["progress"]["confirm"]["round"].as_u64() >= Some(2)).await;
    server.kill();
    let server = Server::start(&dir, &leases, None);
    let done = server.until(&format!("/v1/jobs/{again}"), |v| v["state"] == "succeeded").await;
    assert_eq!(done["attempts"], 2, "{done}");
    let (_, resumed) = server.get(&format!("/v1/jobs/{again}/result")).await;
    let r = strip(&resumed);
    assert!(r["replayed_rounds"].as_u64() >= Some(1), "{r}");
    assert_eq!(r["rounds"][0], refinement["rounds"][0], "round 1 as recorded");
    assert_eq!(r["rounds"][1]["phases_deg"], refinement["rounds"][1]["phases_deg"], "the same proposal");
    assert_eq!(r["rounds"][1]["full_db"], refinement["rounds"][1]["full_db"], "round 2 starts impulsively either way");
    assert_eq!(r["rounds"].as_array().map(Vec::len), Some(3), "{r}");
    assert_eq!(resumed["confirmation"], result["confirmation"]);
    server.kill();
}

/// With a token, every mutating route answers 401 without it or with a wrong one and changes
/// nothing; reads stay public. Without a token a non-loopback address is refused at start.
#[tokio::test]
async fn bearer_token_guards_mutations() {
    let dir = workdir("auth");
    let server = Server::start(&dir, &[], Some(TOKEN));
    let body = json!({"case": "quad_forward", "grids": [{"kind": "ground", "spacing_m": 20.0}]});
    let anonymous = server.http.post(server.url("/v1/solutions")).json(&body);
    let wrong = server.http.post(server.url("/v1/solutions")).bearer_auth("not-the-token-at-all").json(&body);
    let job = json!({"case": "quad_forward", "method": "random", "budget": 10});
    let attempts = [
        anonymous,
        wrong,
        server.http.post(server.url("/v1/jobs")).json(&job),
        server.http.post(server.url("/v1/jobs")).bearer_auth("x").json(&job),
        server.http.post(server.url("/v1/jobs/nope/cancel")),
        server.http.delete(server.url("/v1/jobs/nope")),
        server.http.delete(server.url("/v1/solutions/nope")),
    ];
    for request in attempts {
        let (status, headers, problem) = Server::send(request).await;
        assert_eq!(status, StatusCode::UNAUTHORIZED, "{problem}");
        is_problem(&headers, &problem, status);
        assert_eq!(headers["www-authenticate"], "Bearer");
    }
    let (status, solutions) = server.get("/v1/solutions").await;
    assert_eq!((status, solutions["solutions"].as_array().unwrap().len()), (StatusCode::OK, 0), "no effect");
    let (_, jobs) = server.get("/v1/jobs").await;
    assert!(jobs["jobs"].as_array().unwrap().is_empty());
    let id = server.quad_solution().await;
    let (status, _) = server.get(&format!("/v1/solutions/{id}")).await;
    assert_eq!(status, StatusCode::OK);
    server.kill();

    let out = Command::new(BIN)
        .args(["serve", "--addr", "0.0.0.0:0", "--database"])
        .arg(format!("sqlite://{}", dir.join("open.db").display()))
        .env_remove("ROTORPHASE_TOKEN")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("without a bearer token"));
    assert!(!dir.join("open.db").exists(), "refused before touching the database");
}

/// The dashboard: `/` and its assets are public under `--protect-reads` while the data are not;
/// every response carries the strict policy (scripts, styles and connections from this origin
/// only, no `unsafe-inline` or `unsafe-eval`), the page has no inline script or style, the module
/// graph it loads is closed (every relative import is served), the versioned assets are cached for
/// good and gzipped, another version's path is a 404 problem. The grid route gives one position per
/// observer of the evaluation's map, in its order, and the sector's observers are those the
/// sector mean averages.
#[tokio::test(flavor = "multi_thread")]
async fn dashboard_is_served_under_its_policy_with_the_grid_it_draws() {
    let dir = workdir("dashboard");
    let server = Server::start(&dir, &["--protect-reads"], Some(TOKEN));
    let page = server.http.get(server.url("/")).send().await.unwrap();
    assert_eq!(page.status(), StatusCode::OK);
    let policy = page.headers()["content-security-policy"].to_str().unwrap().to_string();
    assert!(policy.contains("script-src 'self'") && policy.contains("default-src 'none'"), "{policy}");
    assert!(!policy.contains("unsafe"), "{policy}");
    assert!(page.headers()["content-type"].to_str().unwrap().starts_with("text/html"));
    let html = page.text().await.unwrap();
    let version = env!("CARGO_PKG_VERSION");
    assert!(html.contains(&format!("src=\"/ui/{version}/app.js\"")), "{html}");
    assert!(!html.contains("style=") && !html.contains("<style"), "inline style");
    for (i, _) in html.match_indices("<script") {
        assert!(html[i..].split('>').next().unwrap().contains(" src="), "inline script at {i}");
    }
    let (status, _) = server.get("/v1/cases").await;
    assert_eq!(status, StatusCode::UNAUTHORIZED, "data behind the token");

    // the module graph from app.js, every relative import fetched
    let mut pending = vec!["app.js".to_string(), "style.css".to_string()];
    let mut served = std::collections::BTreeSet::new();
    while let Some(name) = pending.pop() {
        if !served.insert(name.clone()) {
            continue;
        }
        let r = server
            .http
            .get(server.url(&format!("/ui/{version}/{name}")))
            .header("accept-encoding", "gzip")
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), StatusCode::OK, "{name}");
        assert!(r.headers()["cache-control"].to_str().unwrap().contains("immutable"), "{name}");
        assert!(r.headers().contains_key("content-security-policy"), "{name}");
        if name.ends_with(".js") {
            assert!(r.headers()["content-type"].to_str().unwrap().starts_with("text/javascript"), "{name}");
            assert_eq!(r.headers()["content-encoding"], "gzip", "{name}");
            let bytes = r.bytes().await.unwrap();
            let text = String::from_utf8(decompress(&bytes)).unwrap();
            if name.starts_with("vendor/") {
                continue;
            }
            let base = name.rsplit_once('/').map_or("", |(d, _)| d);
            for part in text.split("from \"./").skip(1) {
                let import = part.split('"').next().unwrap();
                pending.push(if base.is_empty() { import.to_string() } else { format!("{base}/{import}") });
            }
        }
    }
    assert!(served.contains("vendor/echarts.js") && served.contains("views.js"), "{served:?}");
    for notice in ["vendor/ECHARTS-LICENSE", "vendor/ECHARTS-NOTICE"] {
        let r = server.http.get(server.url(&format!("/ui/{version}/{notice}"))).send().await.unwrap();
        assert_eq!(r.status(), StatusCode::OK, "{notice}");
        assert!(r.text().await.unwrap().contains("Apache"), "{notice}");
    }
    let stale = server.http.get(server.url("/ui/0.0.0-old/app.js")).send().await.unwrap();
    let (status, headers) = (stale.status(), stale.headers().clone());
    let problem: Value = stale.json().await.unwrap();
    assert_eq!(status, StatusCode::NOT_FOUND);
    is_problem(&headers, &problem, status);

    // the grid the explorer draws (the same store, reads open)
    server.kill();
    let server = Server::start(&dir, &[], Some(TOKEN));
    let id = server.quad_solution().await;
    let read = |path: String| server.http.get(server.url(&path)).bearer_auth(TOKEN);
    let (status, _, grid) = Server::send(read(format!("/v1/solutions/{id}/grids/ground"))).await;
    assert_eq!(status, StatusCode::OK, "{grid}");
    let positions = grid["positions_m"].as_array().unwrap();
    assert_eq!(grid["observers"].as_u64().unwrap() as usize, positions.len());
    assert!(positions.iter().all(|p| p[2].as_f64() == Some(-150.0)), "the ground is 150 m below");
    let body = json!({"grid": "ground", "sector": "port", "phases_deg": [THESIS_FRONT], "map": true});
    let (status, _, evaluation) =
        Server::send(server.post(&format!("/v1/solutions/{id}/evaluations")).json(&body)).await;
    assert_eq!(status, StatusCode::OK, "{evaluation}");
    let map = evaluation["results"][0]["oaspl_map_db"].as_array().unwrap();
    assert_eq!(map.len(), positions.len());
    let port = grid["sectors"].as_array().unwrap().iter().find(|s| s["name"] == "port").unwrap();
    let inside: Vec<usize> =
        port["observers"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    assert_eq!(inside.len() as u64, evaluation["sector_observers"].as_u64().unwrap());
    // the objective is the mean of the observers' levels in dB; the map and the sector's
    // evaluator sum the same mean squares in single precision, hence 1e-3 dB (another observer
    // set moves the mean by tenths of a dB or more)
    let mean: f64 = inside.iter().map(|&i| map[i].as_f64().unwrap()).sum::<f64>() / inside.len() as f64;
    let reported = evaluation["results"][0]["sector_mean_oaspl_db"].as_f64().unwrap();
    assert!((mean - reported).abs() <= 1e-3, "the sector's observers average to {mean} dB, reported {reported}");
    // the unsynchronised map beside it (the reference of the dashboard's map of reductions)
    let baseline = evaluation["baseline_oaspl_map_db"].as_array().unwrap();
    assert_eq!(baseline.len(), positions.len());
    let mean: f64 = inside.iter().map(|&i| baseline[i].as_f64().unwrap()).sum::<f64>() / inside.len() as f64;
    let reported = evaluation["baseline_sector_mean_oaspl_db"].as_f64().unwrap();
    assert!((mean - reported).abs() <= 1e-3, "the baseline map averages to {mean} dB, reported {reported}");
    for (path, expected) in [
        (format!("/v1/solutions/{id}/grids/hemisphere"), StatusCode::NOT_FOUND),
        ("/v1/solutions/0123/grids/ground".to_string(), StatusCode::NOT_FOUND),
    ] {
        let (status, headers, problem) = Server::send(read(path.clone())).await;
        assert_eq!(status, expected, "{path}: {problem}");
        is_problem(&headers, &problem, status);
    }
}

/// A gzip body's bytes.
fn decompress(bytes: &[u8]) -> Vec<u8> {
    use std::io::Read;
    let mut out = Vec::new();
    flate2::read::GzDecoder::new(bytes).read_to_end(&mut out).unwrap();
    out
}

/// `api/openapi.yaml` is the description the code generates (regenerate with
/// `cargo run --release -- openapi > api/openapi.yaml`), and every error response of every
/// operation is documented as problem+json.
#[test]
fn openapi_file_is_current_and_documents_problems() {
    let committed = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("api/openapi.yaml")).unwrap();
    let generated = rotorphase::service::api::openapi_yaml();
    assert!(committed == generated, "api/openapi.yaml drifted: cargo run --release -- openapi > api/openapi.yaml");
    let doc: Value = serde_json::from_str(&rotorphase::service::api::openapi_json()).unwrap();
    let mut operations = 0;
    for (path, item) in doc["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap() {
            operations += 1;
            for (code, response) in op["responses"].as_object().unwrap() {
                if code.starts_with('4') || code.starts_with('5') {
                    assert!(response["content"]["application/problem+json"].is_object(), "{method} {path} {code}");
                }
            }
            let secured = op.get("security").is_some();
            let mutating = method != "get" && !path.ends_with("/evaluations") && !path.ends_with("/listen");
            assert_eq!(secured, mutating, "{method} {path}: security");
            if secured {
                assert!(op["responses"]["401"].is_object(), "{method} {path}: 401 documented");
            }
        }
    }
    assert_eq!(operations, 24);
}
