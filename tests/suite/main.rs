//! Integration tests: one binary, one module per rung of the testing ladder.

mod anopp2;
mod cli;
mod closed_forms;
mod invariants;
mod util;
