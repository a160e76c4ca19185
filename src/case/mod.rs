//! Case files: raw TOML (or JSON) mirrors → validated, SI-unit values. The only place that reads files.

pub mod vehicle;
