//! Result documents: the JSON shapes of the command-line and HTTP contracts.

pub mod fwh;
pub mod run;
