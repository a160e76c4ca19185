//! Where solution payloads live: one object per solution, `{id}.sol` (the id is the hash of what
//! the solution is built from, so a name never changes meaning), through `object_store` — a local
//! directory by default, an S3-compatible bucket that every process of a deployment shares.
//!
//! Writes are create-if-absent: on a directory a staged file hard-linked into place, on S3 a PUT
//! with `If-None-Match: *`. Two processes building the same solution at once both try; the first
//! write wins and the other reads the winner's bytes, so every process serves one payload.

use object_store::aws::{AmazonS3Builder, AmazonS3ConfigKey};
use object_store::local::LocalFileSystem;
use object_store::path::Path;
use object_store::{ObjectStore, ObjectStoreExt, PutMode, PutOptions, PutPayload};
use std::sync::Arc;

/// Why a payload could not be read, written or removed, or the store not opened.
#[derive(Debug, thiserror::Error)]
pub enum PayloadError {
    /// The store answered with an error (network, permissions, a full disk).
    #[error("solution payloads at {location}: {source}")]
    Store {
        /// The store's location as configured, e.g. `s3://bucket/solutions`.
        location: String,
        /// The object store's error.
        source: object_store::Error,
    },
    /// The location is not one the service can open.
    #[error("solution payload location {location}: {why}")]
    Location {
        /// The location as given.
        location: String,
        /// What is wrong with it.
        why: String,
    },
}

/// The payload store of one process.
#[derive(Debug, Clone)]
pub struct Payloads {
    store: Arc<dyn ObjectStore>,
    prefix: Path,
    location: String,
}

impl Payloads {
    /// Payloads in the local directory `dir` (created when missing).
    pub fn directory(dir: &std::path::Path) -> Result<Payloads, PayloadError> {
        let location = dir.display().to_string();
        std::fs::create_dir_all(dir)
            .map_err(|e| PayloadError::Location { location: location.clone(), why: e.to_string() })?;
        let store = LocalFileSystem::new_with_prefix(dir)
            .map_err(|source| PayloadError::Store { location: location.clone(), source })?;
        Ok(Payloads { store: Arc::new(store), prefix: Path::default(), location })
    }

    /// Payloads at a URL: `file:///DIR`, or `s3://BUCKET[/PREFIX]` with the credentials, region
    /// and endpoint from the standard `AWS_*` variables (`AWS_ENDPOINT` and `AWS_ALLOW_HTTP=true`
    /// for an S3-compatible server such as MinIO or Ceph on plain HTTP).
    pub fn from_url(url: &str) -> Result<Payloads, PayloadError> {
        Payloads::from_url_with(url, std::iter::empty::<(String, String)>())
    }

    /// [`Payloads::from_url`] with S3 settings given here rather than in the environment, named
    /// as `object_store`'s `AmazonS3ConfigKey` parses them (`aws_endpoint`, `aws_allow_http`,
    /// `aws_access_key_id`, …); they override the `AWS_*` variables.
    pub fn from_url_with<K: AsRef<str>, V: Into<String>>(
        url: &str,
        options: impl IntoIterator<Item = (K, V)>,
    ) -> Result<Payloads, PayloadError> {
        let bad = |why: String| PayloadError::Location { location: url.to_string(), why };
        let (scheme, rest) =
            url.split_once("://").ok_or_else(|| bad("expected file://DIR or s3://BUCKET/PREFIX".into()))?;
        match scheme {
            "file" => {
                if !rest.starts_with('/') {
                    return Err(bad("a file:// location needs an absolute path (file:///DIR)".into()));
                }
                Payloads::directory(std::path::Path::new(rest))
            }
            "s3" => {
                let (bucket, prefix) = rest.split_once('/').unwrap_or((rest, ""));
                if bucket.is_empty() {
                    return Err(bad("no bucket".into()));
                }
                let mut builder = AmazonS3Builder::from_env().with_bucket_name(bucket);
                for (key, value) in options {
                    let key: AmazonS3ConfigKey =
                        key.as_ref().parse().map_err(|_| bad(format!("unknown S3 setting {}", key.as_ref())))?;
                    builder = builder.with_config(key, value);
                }
                let store =
                    builder.build().map_err(|source| PayloadError::Store { location: url.to_string(), source })?;
                let prefix = Path::parse(prefix.trim_end_matches('/')).map_err(|e| bad(format!("the prefix: {e}")))?;
                Ok(Payloads { store: Arc::new(store), prefix, location: url.to_string() })
            }
            other => Err(bad(format!("unknown scheme {other}: expected file or s3"))),
        }
    }

    /// The location as configured (for logs and errors).
    pub fn location(&self) -> &str {
        &self.location
    }

    fn path(&self, id: &str) -> Path {
        self.prefix.clone().join(format!("{id}.sol"))
    }

    fn failed(&self, source: object_store::Error) -> PayloadError {
        PayloadError::Store { location: self.location.clone(), source }
    }

    /// Writes the payload of solution `id` unless one is stored already: true when this call
    /// wrote it, false when another writer was first (its bytes stay).
    pub async fn put_once(&self, id: &str, bytes: Vec<u8>) -> Result<bool, PayloadError> {
        let options = PutOptions { mode: PutMode::Create, ..PutOptions::default() };
        match self.store.put_opts(&self.path(id), PutPayload::from(bytes), options).await {
            Ok(_) => Ok(true),
            Err(object_store::Error::AlreadyExists { .. }) => Ok(false),
            Err(e) => Err(self.failed(e)),
        }
    }

    /// The stored payload of solution `id`, or None when there is none.
    pub async fn get(&self, id: &str) -> Result<Option<Vec<u8>>, PayloadError> {
        let found = match self.store.get(&self.path(id)).await {
            Ok(found) => found,
            Err(object_store::Error::NotFound { .. }) => return Ok(None),
            Err(e) => return Err(self.failed(e)),
        };
        found.bytes().await.map(|b| Some(b.to_vec())).map_err(|e| self.failed(e))
    }

    /// Removes the payload of solution `id` (nothing when there is none).
    pub async fn delete(&self, id: &str) -> Result<(), PayloadError> {
        match self.store.delete(&self.path(id)).await {
            Ok(()) | Err(object_store::Error::NotFound { .. }) => Ok(()),
            Err(e) => Err(self.failed(e)),
        }
    }

    /// The ids of the stored payloads, sorted.
    pub async fn ids(&self) -> Result<Vec<String>, PayloadError> {
        use futures_util::TryStreamExt;
        let listed: Vec<_> = self.store.list(Some(&self.prefix)).try_collect().await.map_err(|e| self.failed(e))?;
        let mut ids: Vec<String> = listed
            .iter()
            .filter_map(|meta| meta.location.filename()?.strip_suffix(".sol").map(str::to_string))
            .collect();
        ids.sort();
        Ok(ids)
    }
}

#[cfg(test)]
mod tests {
    use super::Payloads;

    fn runtime() -> tokio::runtime::Runtime {
        tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap()
    }

    /// The first writer wins, later ones leave its bytes, and no staging file stays behind.
    #[test]
    fn payloads_are_written_once() {
        let dir = std::env::temp_dir().join(format!("rotorphase-payloads-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        runtime().block_on(async {
            let payloads = Payloads::directory(&dir).unwrap();
            assert!(payloads.put_once("abc", b"first".to_vec()).await.unwrap());
            assert!(!payloads.put_once("abc", b"second".to_vec()).await.unwrap());
            assert_eq!(payloads.get("abc").await.unwrap().as_deref(), Some(&b"first"[..]));
            assert_eq!(payloads.get("missing").await.unwrap(), None);
            assert_eq!(payloads.ids().await.unwrap(), ["abc"]);
            let files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
            assert_eq!(files, ["abc.sol"], "only the payload");
            payloads.delete("abc").await.unwrap();
            payloads.delete("abc").await.unwrap();
            assert_eq!(payloads.get("abc").await.unwrap(), None);
        });
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Locations that cannot be opened are refused with the reason.
    #[test]
    fn bad_locations_are_refused() {
        for (url, why) in [
            ("bucket/prefix", "expected file://"),
            ("file://relative/dir", "absolute path"),
            ("s3:///prefix", "no bucket"),
            ("gs://bucket", "unknown scheme gs"),
        ] {
            let e = Payloads::from_url(url).unwrap_err().to_string();
            assert!(e.contains(why), "{url}: {e}");
        }
    }
}
