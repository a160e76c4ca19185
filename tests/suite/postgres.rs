//! The test PostgreSQL: `ROTORPHASE_TEST_POSTGRES` names a server (`postgres://USER@HOST:PORT`,
//! trust authentication) on which tests create databases of their own with `psql`; `.ci/run`
//! starts one (Debian's PostgreSQL 15, installed when missing) and stops it afterwards. With
//! `ROTORPHASE_TEST_STORE=postgres` the service tests' servers keep their stores there instead of
//! in SQLite files, so the whole service suite runs on either.
//!
//! Without the variable the tests that need PostgreSQL say so and pass, except under `CI=true`,
//! where they fail.

use std::path::Path;
use std::process::Command;

/// The server URL, or `None` (with the reason printed) outside CI when none is set.
pub(crate) fn server() -> Option<String> {
    match std::env::var("ROTORPHASE_TEST_POSTGRES") {
        Ok(url) if !url.is_empty() => Some(url.trim_end_matches('/').to_string()),
        _ => {
            let why = "ROTORPHASE_TEST_POSTGRES names no PostgreSQL server (.ci/run starts one)";
            assert!(std::env::var("CI").as_deref() != Ok("true"), "CI=true: {why}");
            eprintln!("PostgreSQL test skipped: {why}");
            None
        }
    }
}

fn store_is_postgres() -> bool {
    std::env::var("ROTORPHASE_TEST_STORE").as_deref() == Ok("postgres")
}

/// A database name from a working directory's name (lower case, letters, digits and `_`).
fn name_of(dir: &Path) -> String {
    let base = dir.file_name().unwrap().to_string_lossy().to_lowercase();
    let name: String = base.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
    format!("rp_{}", name.trim_start_matches("rotorphase_service_"))
}

/// Drops and creates the database `name` on `server`; its URL.
pub(crate) fn fresh_database(server: &str, name: &str) -> String {
    let out = Command::new("psql")
        .arg(format!("{server}/postgres"))
        .args(["-v", "ON_ERROR_STOP=1", "-q", "-c"])
        .arg(format!("DROP DATABASE IF EXISTS {name} WITH (FORCE)"))
        .arg("-c")
        .arg(format!("CREATE DATABASE {name}"))
        .output()
        .expect("psql (Debian: postgresql-client)");
    assert!(out.status.success(), "creating {name}: {}", String::from_utf8_lossy(&out.stderr));
    format!("{server}/{name}")
}

/// With `ROTORPHASE_TEST_STORE=postgres`, a fresh database for the working directory `dir`.
pub(crate) fn fresh_database_of(dir: &Path) {
    if store_is_postgres() {
        let server = server().expect("ROTORPHASE_TEST_STORE=postgres needs ROTORPHASE_TEST_POSTGRES");
        fresh_database(&server, &name_of(dir));
    }
}

/// The database URL of the working directory `dir`: its SQLite file, or its PostgreSQL database
/// with `ROTORPHASE_TEST_STORE=postgres`.
pub(crate) fn database_of(dir: &Path) -> String {
    if store_is_postgres() {
        let server = server().expect("ROTORPHASE_TEST_STORE=postgres needs ROTORPHASE_TEST_POSTGRES");
        format!("{server}/{}", name_of(dir))
    } else {
        format!("sqlite://{}", dir.join("service.db").display())
    }
}
