//! Shared by the phasing subcommands: reading a case (a file or a shipped name), building the
//! configuration and its rotor fields with progress on stderr, parsing phase vectors.

use super::Failure;
use clap::builder::TypedValueParser;
use indicatif::{ProgressBar, ProgressStyle};
use rotorphase::acoustics::{ObserverGrid, Sector};
use rotorphase::case::{shipped, vehicle::Case};
use rotorphase::phasing::{Configuration, FieldCache, FieldOptions, PhaseEvaluator};
use rotorphase::pipeline::request::SolutionOptions;
use rotorphase::pipeline::{self, FastRotorModel, GridSpec, InputError, PipelineError, SolvedGrid};
use rotorphase::trim::TrimResult;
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
    pipeline::solve(case).map_err(pipeline_failure)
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

/// A spinner on stderr for work of unknown length, hidden when `quiet`.
pub fn spinner(quiet: bool, message: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let spinner = ProgressBar::new_spinner();
    spinner.set_message(message.to_string());
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    spinner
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

/// `ground[:SPACING_M]` (thesis plane, 450 × 300 m at 150 m, 5 m) or `hemisphere[:STEP_DEG]`
/// (14.5 m, 5° × 5°).
pub fn grid(text: &str) -> Result<GridSpec, Failure> {
    GridSpec::parse(text).map_err(input_failure)
}

/// The flags of a solution's options, shared by `evaluate` and `optimise`.
#[derive(Debug, clap::Args)]
pub struct SolutionArgs {
    /// ground[:SPACING_M] (default, 5 m) or hemisphere[:STEP_DEG] (default 5°)
    #[arg(long)]
    pub grid: Option<String>,
    /// BPF harmonics kept, 1 to 40 (default 20)
    #[arg(long)]
    pub bpf_harmonics: Option<u32>,
    /// Single-rotor solutions the fast model superposes: bemt (default; blade elements,
    /// milliseconds) or vortex (every rotor simulated alone with its free wake at the default
    /// vortex options, as the thesis superposed isolated UPM rotors; a minute or so). The trim
    /// stays the blade-element one
    #[arg(long, value_parser = enum_parser::<FastRotorModel>())]
    pub rotor_model: Option<FastRotorModel>,
}

impl SolutionArgs {
    /// The solution options the flags spell (the grid, when given, is the solution's one grid).
    pub fn options(&self) -> Result<SolutionOptions, Failure> {
        let grids = self.grid.as_deref().map(grid).transpose()?.map(|g| vec![g]);
        Ok(SolutionOptions { grids, bpf_harmonics: self.bpf_harmonics, rotor_model: self.rotor_model })
    }
}

/// `front`, `port`, `starboard`, or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M`.
pub fn sector(spec: &str) -> Result<Sector, Failure> {
    pipeline::parse_sector(spec).map_err(input_failure)
}

/// A request the library refused, naming the flag: the request's `a.b_c` is `--a-b-c` (`grids` is
/// `--grid`, `phases_deg` `--phases`, `constraints` `--constraint`, `case` the case argument).
pub fn input_failure(e: InputError) -> Failure {
    let flag = match e.field.as_str() {
        "case" | "case_toml" => "case".to_string(),
        "grids" => "--grid".to_string(),
        "phases_deg" => "--phases".to_string(),
        "constraints" => "--constraint".to_string(),
        f => format!("--{}", f.replace(['_', '.'], "-")),
    };
    Failure::bad_input(format!("{flag}: {}", e.reason))
}

/// A clap parser of an enum's names as strum spells them (the same table serde reads), listing
/// them in `--help` and in the error for a name that is not one of them.
pub fn enum_parser<T>() -> impl TypedValueParser<Value = T>
where
    T: strum::VariantNames + std::str::FromStr + Clone + Send + Sync + 'static,
{
    clap::builder::PossibleValuesParser::new(T::VARIANTS).map(|name| match name.parse::<T>() {
        Ok(value) => value,
        Err(_) => unreachable!("`{name}` is one of the names strum lists"),
    })
}

/// Exit code 2 for rejected input, 1 for a failed computation.
pub fn pipeline_failure(e: PipelineError) -> Failure {
    match e {
        PipelineError::Input(e) => input_failure(e),
        e if e.is_bad_input() => Failure::bad_input(e),
        e => Failure::other(anyhow::Error::new(e)),
    }
}

/// The rotor fields of a configuration on the grid of `spec` and their evaluator.
pub fn solved_grid(
    config: &Configuration,
    spec: GridSpec,
    options: FieldOptions,
    cache: &FieldCache,
    quiet: bool,
) -> Result<SolvedGrid, Failure> {
    let bar = progress(quiet, &format!("rotor fields on the {} grid", spec.name()));
    let solved = SolvedGrid::build(config, spec, options, cache, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .map_err(pipeline_failure)?;
    bar.finish_and_clear();
    Ok(solved)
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

/// The fast configuration of `case` with the default grid's solution options (the solution id a
/// command reports) and the field options of its harmonics: what `flyover` and `listen` compute
/// their own fields from.
pub fn fast_solution(
    case: &Case,
    bpf_harmonics: Option<u32>,
    rotor_model: Option<FastRotorModel>,
) -> Result<(rotorphase::pipeline::request::ValidSolution, Configuration, FieldOptions), Failure> {
    let solution = SolutionOptions { grids: None, bpf_harmonics, rotor_model }.validate().map_err(input_failure)?;
    let (config, _) = pipeline::fast_configuration(case, solution.rotor_model).map_err(pipeline_failure)?;
    let options = FieldOptions::for_harmonics(solution.bpf_harmonics, config.blades());
    Ok((solution, config, options))
}
