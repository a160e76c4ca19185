//! Input files: raw serde mirrors of what users write (TOML case files, JSON solver inputs),
//! validated into the library's typed, SI-unit inputs. Every error names the offending field.

pub mod fwh;
pub mod shipped;
pub mod vehicle;

/// A rejected input: the field path (`rotor.sections.span_m[2]`) and what is wrong with it.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{field}: {message}")]
pub struct FwhInputError {
    /// Path of the offending field, `input` when the document as a whole is wrong.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

impl FwhInputError {
    /// An error about `field` (a path such as `rotor.sections.span_m[2]`).
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        FwhInputError { field: field.into(), message: message.into() }
    }
}
