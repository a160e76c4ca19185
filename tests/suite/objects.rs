//! Solution payloads in an S3-compatible object store: a local S3 (`moto.server` from PyPI's
//! `moto[server]`, which `.ci/run` installs) on a loopback port, reached through the same
//! `object_store` client a deployment uses. Without moto the tests say so and pass, except under
//! `CI=true`, where they fail.

use super::postgres;
use super::service::{Server, TOKEN};
use rotorphase::service::payloads::Payloads;
use serde_json::json;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A moto S3 server on a free loopback port, stopped on drop.
struct Moto {
    child: Child,
    endpoint: String,
    http: reqwest::Client,
}

impl Moto {
    async fn start() -> Option<Moto> {
        let importable = Command::new("python3").args(["-c", "import moto.server"]).stderr(Stdio::null()).status();
        if !importable.is_ok_and(|s| s.success()) {
            let why = "python3 cannot import moto.server (pip install 'moto[server]'; .ci/run does)";
            assert!(std::env::var("CI").as_deref() != Ok("true"), "CI=true: {why}");
            eprintln!("S3 test skipped: {why}");
            return None;
        }
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let child = Command::new("python3")
            .args(["-m", "moto.server", "-H", "127.0.0.1", "-p", &port.to_string()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let moto = Moto { child, endpoint: format!("http://127.0.0.1:{port}"), http: reqwest::Client::new() };
        let deadline = Instant::now() + Duration::from_secs(60);
        while moto.http.get(&moto.endpoint).send().await.is_err() {
            assert!(Instant::now() < deadline, "moto did not answer on {}", moto.endpoint);
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        Some(moto)
    }

    /// Creates the bucket `name`.
    async fn bucket(&self, name: &str) -> String {
        let r = self.http.put(format!("{}/{name}", self.endpoint)).send().await.unwrap();
        assert!(r.status().is_success(), "creating bucket {name}: {}", r.status());
        name.to_string()
    }

    /// The S3 settings of the object store client, as `Payloads::from_url_with` takes them.
    fn options(&self) -> Vec<(String, String)> {
        [
            ("aws_endpoint", self.endpoint.as_str()),
            ("aws_allow_http", "true"),
            ("aws_access_key_id", "testing"),
            ("aws_secret_access_key", "testing"),
            ("aws_region", "us-east-1"),
        ]
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
    }

    /// The same settings as the `AWS_*` variables a `serve` process reads.
    fn env(&self) -> Vec<(String, String)> {
        self.options().into_iter().map(|(k, v)| (k.to_uppercase(), v)).collect()
    }

    /// The keys under `prefix` in `bucket`, from the S3 listing (ListObjectsV2).
    async fn keys(&self, bucket: &str, prefix: &str) -> Vec<String> {
        let url = format!("{}/{bucket}?list-type=2&prefix={prefix}", self.endpoint);
        let xml = self.http.get(url).send().await.unwrap().text().await.unwrap();
        let doc = roxmltree::Document::parse(&xml).unwrap();
        let mut keys: Vec<String> =
            doc.descendants().filter(|n| n.has_tag_name("Key")).filter_map(|n| n.text()).map(str::to_string).collect();
        keys.sort();
        keys
    }
}

impl Drop for Moto {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Create-if-absent on S3 (`If-None-Match: *`): the first writer wins, later and concurrent
/// writers leave its bytes, and reads, listing and removal go through the same client.
#[tokio::test(flavor = "multi_thread")]
async fn s3_payloads_are_written_once() {
    let Some(moto) = Moto::start().await else { return };
    let bucket = moto.bucket("rp-payloads").await;
    let payloads = Payloads::from_url_with(&format!("s3://{bucket}/solutions"), moto.options()).unwrap();
    assert!(payloads.put_once("abc", b"first".to_vec()).await.unwrap());
    assert!(!payloads.put_once("abc", b"second".to_vec()).await.unwrap());
    assert_eq!(payloads.get("abc").await.unwrap().as_deref(), Some(&b"first"[..]));
    assert_eq!(payloads.get("missing").await.unwrap(), None);

    // eight writers at once, each with its own bytes: exactly one wins and its bytes are stored
    let tasks: Vec<_> = (0..8u8)
        .map(|i| {
            let p = payloads.clone();
            tokio::spawn(async move { (i, p.put_once("race", vec![i; 1 << 16]).await.unwrap()) })
        })
        .collect();
    let mut winners = Vec::new();
    for t in tasks {
        let (i, won) = t.await.unwrap();
        if won {
            winners.push(i);
        }
    }
    assert_eq!(winners.len(), 1, "winners {winners:?}");
    assert_eq!(payloads.get("race").await.unwrap(), Some(vec![winners[0]; 1 << 16]));
    assert_eq!(payloads.ids().await.unwrap(), ["abc", "race"]);
    assert_eq!(moto.keys(&bucket, "solutions/").await, ["solutions/abc.sol", "solutions/race.sol"]);
    payloads.delete("abc").await.unwrap();
    payloads.delete("abc").await.unwrap();
    assert_eq!(payloads.get("abc").await.unwrap(), None);

    let e = Payloads::from_url_with("s3://rp-payloads", [("aws_no_such_setting", "1")]).unwrap_err().to_string();
    assert!(e.contains("unknown S3 setting aws_no_such_setting"), "{e}");
}

/// One api and workers on PostgreSQL sharing solutions through the bucket, no shared disk: a
/// worker runs on the payload the api built; with the payload gone, two fresh workers rebuild it
/// at once, one object stays and both jobs give the same result.
#[tokio::test(flavor = "multi_thread")]
async fn workers_share_solutions_through_s3() {
    let Some(pg) = postgres::server() else { return };
    let Some(moto) = Moto::start().await else { return };
    let bucket = moto.bucket("rp-solutions").await;
    let url = format!("s3://{bucket}/solutions");
    let db = postgres::fresh_database(&pg, "rp_s3_workers");
    let serve = |role: &str| -> Server {
        let args: Vec<String> =
            ["serve", "--addr", "127.0.0.1:0", "--database", &db, "--solutions-url", &url, "--role", role]
                .iter()
                .map(|a| a.to_string())
                .collect();
        Server::run_env(&args, Some(TOKEN), &moto.env())
    };
    let api = serve("api");
    let workers = [serve("worker")];
    let solution = api.quad_solution().await;
    assert_eq!(moto.keys(&bucket, "solutions/").await, [format!("solutions/{solution}.sol")]);
    let job = api.submit(json!({"solution_id": solution, "sector": "front", "seed": 3})).await;
    let done = api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
    let worker = done["worker"].as_str().unwrap().rsplit('-').nth(1).unwrap().parse::<u32>().unwrap();
    assert_eq!(worker, workers[0].pid(), "run by the worker on the payload the api stored: {done}");
    let first = api.get(&format!("/v1/jobs/{job}/result")).await.1["sector_mean_oaspl_db"].clone();
    drop(workers);

    let payloads = Payloads::from_url_with(&url, moto.options()).unwrap();
    payloads.delete(&solution).await.unwrap();
    let workers = [serve("worker"), serve("worker")];
    let jobs = [
        api.submit(json!({"solution_id": solution, "sector": "front", "seed": 3})).await,
        api.submit(json!({"solution_id": solution, "sector": "front", "seed": 3})).await,
    ];
    let mut holders = std::collections::BTreeSet::new();
    for job in &jobs {
        let done = api.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
        holders.insert(done["worker"].as_str().unwrap().to_string());
        let value = api.get(&format!("/v1/jobs/{job}/result")).await.1["sector_mean_oaspl_db"].clone();
        assert_eq!(value, first, "the rebuilt payload gives the first result");
    }
    assert_eq!(holders.len(), 2, "each worker ran one: {holders:?}");
    assert_eq!(moto.keys(&bucket, "solutions/").await, [format!("solutions/{solution}.sol")], "one payload");
    drop(workers);
}
