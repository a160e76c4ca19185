//! `rotorphase serve [--addr 127.0.0.1:8080] [--database URL]`: the HTTP service, and
//! `rotorphase openapi`: its OpenAPI description (the source of `api/openapi.yaml`).

use super::Failure;
use anyhow::Context;
use rotorphase::service::{self, Config, Limits, PayloadLocation, Role};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Address to listen on; port 0 picks a free port (printed on stdout)
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// sqlite://PATH (created when missing) or postgres://USER@HOST/DB
    #[arg(long, default_value = "sqlite://rotorphase.db")]
    pub database: String,
    /// Directory of the solution payloads [default: rotorphase-cache beside an SQLite database,
    /// else in the working directory]
    #[arg(long)]
    pub cache_dir: Option<PathBuf>,
    /// Solution payloads shared by every process instead: s3://BUCKET/PREFIX (credentials,
    /// region and endpoint from the AWS_* variables) or file:///DIR
    #[arg(long, conflicts_with = "cache_dir")]
    pub solutions_url: Option<String>,
    /// File holding the bearer token of the mutating routes (else the ROTORPHASE_TOKEN variable)
    #[arg(long)]
    pub token_file: Option<PathBuf>,
    /// Require the token on the read routes too
    #[arg(long)]
    pub protect_reads: bool,
    /// Jobs running at once
    #[arg(long, default_value_t = Limits::default().job_workers)]
    pub job_workers: usize,
    /// What this process does: all (API and job workers), api (stores jobs for workers) or worker
    /// (claims jobs from the database; shares it with other processes)
    #[arg(long, default_value = "all", value_parser = role_value)]
    pub role: Role,
    /// How long a claim holds a job without a heartbeat [s]: a dead worker's job is claimed again
    /// this long after its last heartbeat
    #[arg(long, default_value_t = Limits::default().lease.as_secs_f64())]
    pub lease_s: f64,
    /// How often a worker renews its leases and hears cancels [s]
    #[arg(long, default_value_t = Limits::default().heartbeat.as_secs_f64())]
    pub heartbeat_s: f64,
    /// Jobs waiting in the queue before submissions get 429
    #[arg(long, default_value_t = Limits::default().max_queued_jobs)]
    pub max_queued_jobs: usize,
    /// Largest request body [bytes]
    #[arg(long, default_value_t = Limits::default().max_body_bytes)]
    pub max_body_bytes: usize,
    /// In-memory solution cache [MiB]
    #[arg(long, default_value_t = Limits::default().cache_bytes >> 20)]
    pub cache_mib: usize,
    /// Time allowed for one request [s]
    #[arg(long, default_value_t = Limits::default().request_timeout.as_secs())]
    pub request_timeout_s: u64,
}

fn role_value(text: &str) -> Result<Role, String> {
    text.parse().map_err(|_| {
        let names: Vec<String> = <Role as strum::VariantArray>::VARIANTS.iter().map(|r| r.to_string()).collect();
        format!("expected one of {}", names.join(", "))
    })
}

fn seconds(name: &str, value: f64) -> Result<Duration, Failure> {
    if value.is_finite() && value > 0.0 && value <= 86_400.0 {
        Ok(Duration::from_secs_f64(value))
    } else {
        Err(Failure::bad_input(format!("--{name} {value}: expected a time above 0 s and at most a day")))
    }
}

fn token(args: &ServeArgs) -> Result<Option<String>, Failure> {
    let raw = match &args.token_file {
        Some(path) => Some(
            std::fs::read_to_string(path)
                .map_err(|e| Failure::bad_input(format!("--token-file {}: {e}", path.display())))?,
        ),
        None => std::env::var("ROTORPHASE_TOKEN").ok(),
    };
    match raw.map(|t| t.trim().to_string()) {
        Some(t) if t.len() < 16 => Err(Failure::bad_input("the bearer token needs at least 16 characters")),
        other => Ok(other),
    }
}

pub fn run(args: ServeArgs) -> Result<(), Failure> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("ROTORPHASE_LOG")
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info,sqlx=warn")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let payloads = match (&args.solutions_url, &args.cache_dir) {
        (Some(url), _) => PayloadLocation::Url(url.clone()),
        (None, Some(dir)) => PayloadLocation::Directory(dir.clone()),
        (None, None) => {
            let db = args.database.strip_prefix("sqlite://").map(PathBuf::from);
            PayloadLocation::Directory(match db.as_ref().and_then(|p| p.parent()) {
                Some(dir) if !dir.as_os_str().is_empty() => dir.join("rotorphase-cache"),
                _ => PathBuf::from("rotorphase-cache"),
            })
        }
    };
    let config = Config {
        addr: args.addr,
        database_url: args.database.clone(),
        payloads,
        token: token(&args)?,
        protect_reads: args.protect_reads,
        limits: Limits {
            job_workers: args.job_workers.max(1),
            max_queued_jobs: args.max_queued_jobs,
            max_body_bytes: args.max_body_bytes,
            cache_bytes: args.cache_mib << 20,
            request_timeout: Duration::from_secs(args.request_timeout_s.max(1)),
            lease: seconds("lease-s", args.lease_s)?,
            heartbeat: seconds("heartbeat-s", args.heartbeat_s)?,
            ..Limits::default()
        },
        role: args.role,
    };
    if config.limits.heartbeat >= config.limits.lease {
        return Err(Failure::bad_input(format!(
            "--heartbeat-s {} must be shorter than --lease-s {}: a lease must outlive its renewals",
            args.heartbeat_s, args.lease_s
        )));
    }
    if config.token.is_none() && !config.addr.ip().is_loopback() {
        return Err(Failure::bad_input(format!(
            "refusing to listen on {} without a bearer token: set ROTORPHASE_TOKEN or --token-file, or bind to loopback",
            config.addr
        )));
    }
    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build().context("starting the runtime")?;
    runtime
        .block_on(service::serve(config, |addr| {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            let _ = writeln!(out, "listening on http://{addr}");
            let _ = out.flush();
        }))
        .map_err(|e| match e {
            service::ServiceError::Config(_) => Failure::bad_input(e),
            other => Failure::other(anyhow::Error::new(other)),
        })
}

/// `rotorphase openapi`: the YAML of `api/openapi.yaml` on stdout.
pub fn openapi() -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(service::api::openapi_yaml().as_bytes()).context("writing")?;
    Ok(())
}
