//! Integration tests: one binary, one module per rung of the testing ladder.

mod anopp2;
mod util;
