//! Subcommands. Each parses its inputs through the library's validated types, calls library
//! functions and prints the result; nothing here computes physics.

use clap::{Parser, Subcommand};

mod common;
mod evaluate;
mod flyover;
mod fwh;
mod listen;
mod optimise;
mod plots;
mod run;
#[cfg(feature = "service")]
mod serve;
mod simulate;
mod trim;
mod validate;

/// Exit code for input the program rejected (bad file, bad value, unphysical request).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for everything else that went wrong.
pub const EXIT_FAILURE: u8 = 1;

#[derive(Debug, Parser)]
#[command(name = "rotorphase", version, about = "Tonal noise of multirotors and the rotor phases that steer it")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Acoustic solver alone: compact F1A on prescribed blade loads, JSON in and out.
    Fwh(fwh::FwhArgs),
    /// Trim state of a vehicle case (or the loads of a fixed-pitch rig case)
    Trim(trim::TrimArgs),
    /// Metrics of phase vectors by phase superposition (ground or hemisphere, a sector)
    Evaluate(evaluate::EvaluateArgs),
    /// Rotor phases minimising a sector's mean OASPL (surrogate or reference optimisers)
    Optimise(optimise::OptimiseArgs),
    /// Everything for one case and phase vector: summary, footprint CSV, pictures
    Run(run::RunArgs),
    /// A straight level pass over microphones on the ground: LAmax, SEL, duration; phase schedules
    Flyover(flyover::FlyoverArgs),
    /// The pressure at one observer as WAV files (phased and unsynchronised) with spectrograms
    Listen(listen::ListenArgs),
    /// Full simulation, all rotors and wakes interacting: loads, thrust history, wake (VTK), footprint
    Simulate(simulate::SimulateArgs),
    /// Reproduce a validation experiment: `nasa`, the dual-rotor phase-synchronisation rig
    Validate(validate::ValidateArgs),
    /// The HTTP service: cached solutions, evaluations, optimisation jobs
    #[cfg(feature = "service")]
    Serve(serve::ServeArgs),
    /// The service's OpenAPI description (YAML, as in api/openapi.yaml) on stdout
    #[cfg(feature = "service")]
    Openapi,
}

/// A failed run: the one-line message for stderr and the process exit code.
#[derive(Debug)]
pub struct Failure {
    pub message: String,
    pub exit_code: u8,
}

impl Failure {
    pub fn bad_input(message: impl std::fmt::Display) -> Self {
        Failure { message: message.to_string(), exit_code: EXIT_BAD_INPUT }
    }

    pub fn other(error: anyhow::Error) -> Self {
        Failure { message: format!("{error:#}"), exit_code: EXIT_FAILURE }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        Failure::other(error)
    }
}

pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Fwh(args) => fwh::run(args),
        Command::Trim(args) => trim::run(args),
        Command::Evaluate(args) => evaluate::run(args),
        Command::Validate(args) => validate::run(args),
        Command::Run(args) => run::run(args),
        Command::Optimise(args) => optimise::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Flyover(args) => flyover::run(args),
        Command::Listen(args) => listen::run(args),
        #[cfg(feature = "service")]
        Command::Serve(args) => serve::run(args),
        #[cfg(feature = "service")]
        Command::Openapi => serve::openapi(),
    }
}
