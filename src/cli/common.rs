//! Shared by the phasing subcommands: reading a case (a file or a shipped name), building the
//! configuration and its rotor fields with progress on stderr, parsing phase vectors.

use super::Failure;
use indicatif::{ProgressBar, ProgressStyle};
use rotorphase::acoustics::{HemisphereResolution, ObserverGrid, Sector};
use rotorphase::aero::Bemt;
use rotorphase::case::{shipped, vehicle::Case};
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator};
use rotorphase::trim::{TrimError, TrimResult};
use std::path::Path;

/// A case file, or the name of a shipped case (`quad_forward`, `nasa_co_90`, …).
pub fn load_case(spec: &str) -> Result<Case, Failure> {
    if Path::new(spec).exists() {
        return Case::load(Path::new(spec)).map_err(Failure::bad_input);
    }
    match shipped::case(spec) {
        Some(case) => case.map_err(Failure::bad_input),
        None => {
            let names: Vec<&str> = shipped::CASES.iter().map(|(n, _)| *n).collect();
            Err(Failure::bad_input(format!("{spec}: no such file, nor a shipped case ({})", names.join(", "))))
        }
    }
}

/// Trim (rigs: fixed pitch) and the isolated solution of every rotor.
pub fn configuration(case: &Case) -> Result<(Configuration, TrimResult), Failure> {
    Configuration::from_case(case, &Bemt { options: case.model }).map_err(|e| match e {
        TrimError::Aero(_) => Failure::other(anyhow::Error::new(e)),
        other => Failure::bad_input(other),
    })
}

/// A progress bar on stderr, hidden when `quiet` (JSON runs keep stderr for errors only).
pub fn progress(quiet: bool, message: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({elapsed})")
            .expect("template")
            .progress_chars("=> "),
    );
    bar.set_message(message.to_string());
    bar
}

/// The evaluator of a configuration on a grid, building (or reusing) the rotor fields.
pub fn evaluator(
    config: &Configuration,
    grid: &ObserverGrid,
    options: FieldOptions,
    cache: &FieldCache,
    quiet: bool,
) -> Result<PhaseEvaluator, Failure> {
    let bar = progress(quiet, &format!("rotor fields on {} ({} observers)", grid.name, grid.len()));
    let fields = config
        .fields(grid, options, cache, &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })
        .map_err(Failure::bad_input)?;
    bar.finish_and_clear();
    PhaseEvaluator::new(&fields).map_err(Failure::bad_input)
}

/// `ground` (thesis plane, 450 × 300 m at 150 m, 5 m) or `hemisphere` (14.5 m, 5° × 5°).
pub fn grid(name: &str) -> Result<ObserverGrid, Failure> {
    match name {
        "ground" => Ok(ObserverGrid::thesis_ground()),
        "hemisphere" => Ok(ObserverGrid::hemisphere(14.5, HemisphereResolution::DEFAULT).expect("fixed layout")),
        other => Err(Failure::bad_input(format!("--grid {other}: expected ground or hemisphere"))),
    }
}

/// `front`, `port`, `starboard`, or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M`.
pub fn sector(spec: &str) -> Result<Sector, Failure> {
    if let Some(s) = Sector::named(spec) {
        return Ok(s);
    }
    let bad = || {
        Failure::bad_input(format!(
            "--sector {spec}: expected front, port, starboard or custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M"
        ))
    };
    let parts: Vec<&str> = spec.strip_prefix("custom:").ok_or_else(bad)?.split(':').collect();
    let numbers: Vec<f64> =
        parts.iter().map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    match numbers[..] {
        [centre_deg, half_width_deg, radius_m]
            if centre_deg.is_finite() && half_width_deg > 0.0 && half_width_deg <= 180.0 && radius_m > 0.0 =>
        {
            Ok(Sector { centre_deg, half_width_deg, radius_m })
        }
        _ => Err(bad()),
    }
}

/// A comma-separated phase vector in degrees with one value per rotor → radians.
pub fn phases(text: &str, rotors: usize, what: &str) -> Result<Vec<f64>, Failure> {
    let values: Vec<f64> =
        text.split(',').map(|v| v.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| {
            Failure::bad_input(format!("{what}: `{text}` is not a comma-separated list of numbers [deg]"))
        })?;
    if values.len() != rotors || values.iter().any(|v| !v.is_finite()) {
        return Err(Failure::bad_input(format!("{what}: {} finite phases for {rotors} rotors", values.len())));
    }
    Ok(values.iter().map(|v| v.to_radians()).collect())
}
