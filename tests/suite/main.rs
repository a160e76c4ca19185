//! Integration tests: one binary, one module per rung of the testing ladder.

mod aero;
mod anopp2;
mod browser;
mod cases;
mod cli;
mod closed_forms;
mod commands;
mod constraints;
mod deploy;
mod flyover;
mod invariants;
mod manoeuvres;
mod nasa;
mod objects;
mod optim;
mod phasing;
mod pipeline;
mod postgres;
mod propagation;
mod reception;
mod service;
mod trim;
mod util;
mod vortex;
mod workers;
