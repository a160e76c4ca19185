//! Input files: raw serde mirrors of what users write (TOML case files, JSON solver inputs),
//! validated into the library's typed, SI-unit inputs. Every error names the offending field.

pub mod fwh;
pub mod shipped;
pub mod vehicle;

/// A rejected input: the field path (`rotor.sections.span_m[2]`) and what is wrong with it.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{field}: {message}")]
pub struct CaseError {
    pub field: String,
    pub message: String,
}

impl CaseError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        CaseError { field: field.into(), message: message.into() }
    }
}
