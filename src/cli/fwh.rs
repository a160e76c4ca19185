//! `rotorphase fwh INPUT.json`: the acoustic solver alone on prescribed blade loads.

use super::Failure;
use anyhow::Context;
use rotorphase::acoustics::{self, AcousticsError};
use rotorphase::case::{FwhInputError, fwh};
use rotorphase::report::fwh::{FwhReport, ObserverReport};
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct FwhArgs {
    /// Input JSON (see README: "fwh input"); `-` reads standard input.
    pub input: PathBuf,
    /// Machine-readable JSON on stdout (the default; kept for symmetry with other subcommands).
    #[arg(long, conflicts_with = "table")]
    pub json: bool,
    /// A table per observer (p_rms, OASPL, A-weighted OASPL) instead of JSON.
    #[arg(long)]
    pub table: bool,
}

pub fn run(args: FwhArgs) -> Result<(), Failure> {
    let text = if args.input.as_os_str() == "-" {
        std::io::read_to_string(std::io::stdin()).map_err(|e| Failure::bad_input(format!("stdin: {e}")))?
    } else {
        std::fs::read_to_string(&args.input)
            .map_err(|e| Failure::bad_input(format!("{}: {e}", args.input.display())))?
    };
    let input = fwh::parse(&text).map_err(|e| Failure::bad_input(format!("{}: {e}", args.input.display())))?;
    let signals = acoustics::received::solve_received(&input.problem, &input.propagation)
        .map_err(|e| Failure::bad_input(located(e)))?;
    let report = FwhReport {
        observers: input
            .problem
            .observers
            .iter()
            .zip(&input.moves_with_rotor)
            .zip(&signals)
            .map(|((o, &moves), s)| ObserverReport::new(o.position_m.into(), moves, s))
            .collect(),
    };
    let mut out = std::io::stdout().lock();
    if args.table {
        print_table(&mut out, &report)?;
    } else {
        serde_json::to_writer(&mut out, &report).context("writing JSON")?;
        writeln!(out).context("writing JSON")?;
    }
    Ok(())
}

/// Solver errors name observers and elements by index; say which input fields those are.
fn located(error: AcousticsError) -> FwhInputError {
    match &error {
        AcousticsError::SupersonicSource { observer, .. } | AcousticsError::ObserverOnSource { observer, .. } => {
            FwhInputError::new(format!("observers[{observer}]"), error.to_string())
        }
        _ => FwhInputError::new("input", error.to_string()),
    }
}

fn print_table(out: &mut impl Write, report: &FwhReport) -> anyhow::Result<()> {
    writeln!(
        out,
        "{:>4}  {:>28}  {:>8}  {:>10}  {:>10}  {:>10}",
        "obs", "position [m]", "periodic", "p_rms [Pa]", "OASPL [dB]", "[dB(A)]"
    )?;
    for (i, o) in report.observers.iter().enumerate() {
        let [x, y, z] = o.position_m;
        writeln!(
            out,
            "{i:>4}  {:>28}  {:>8}  {:>10.4e}  {:>10.2}  {:>10.2}",
            format!("({x:.2}, {y:.2}, {z:.2})"),
            if o.periodic { "yes" } else { "no" },
            o.p_rms_pa,
            o.oaspl_db,
            o.oaspl_a_db
        )?;
    }
    Ok(())
}
