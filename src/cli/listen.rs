//! `rotorphase listen CASE --phases … --observer X,Y,Z --out FILE.wav [--seconds S] [--pass]`: the
//! pressure at one observer at 44.1 kHz, phased and unsynchronised, as WAV files with spectrograms.

use super::{Failure, common};
use anyhow::Context;
use rotorphase::pipeline::listen::{ListenRequest, Listening};
use rotorphase::pipeline::request::{Layout, Limits};
use rotorphase::pipeline::{self, FastRotorModel};
use rotorphase::report::sound;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Spectrogram window [samples]: four blade-passing periods or more, so neighbouring harmonics
/// fall in separate bins.
fn window(rate_hz: f64, bpf_hz: f64) -> usize {
    ((4.0 * rate_hz / bpf_hz).ceil() as usize).next_power_of_two().clamp(1024, 16_384)
}

#[derive(Debug, clap::Args)]
pub struct ListenArgs {
    /// Case file (TOML) or shipped case name, e.g. quad_forward
    pub case: String,
    /// Phases ΔΨ_k [deg], one per rotor (default all 0)
    #[arg(long, allow_hyphen_values = true)]
    pub phases: Option<String>,
    /// Observer X,Y,Z relative to the vehicle centre, local horizontal frame [m]; with --pass where
    /// the microphone is when the vehicle is half-way through the record
    #[arg(long, allow_hyphen_values = true)]
    pub observer: String,
    /// Record length [s] (default 10)
    #[arg(long)]
    pub seconds: Option<f64>,
    /// A microphone fixed on the ground while the vehicle passes, instead of one moving with it
    #[arg(long)]
    pub pass: bool,
    /// The phased record; beside it FILE-unsynchronised.wav, and a spectrogram SVG of each
    #[arg(long)]
    pub out: PathBuf,
    /// BPF harmonics kept, 1 to 40 (default 20)
    #[arg(long)]
    pub bpf_harmonics: Option<u32>,
    /// bemt (default) or vortex isolated rotors
    #[arg(long, value_parser = common::enum_parser::<FastRotorModel>())]
    pub rotor_model: Option<FastRotorModel>,
    /// A JSON summary on stdout (files, scales, the harmonics at the observer)
    #[arg(long)]
    pub json: bool,
}

fn observer(text: &str) -> Result<[f64; 3], Failure> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| Failure::bad_input(format!("--observer: `{text}` is not X,Y,Z [m]")))?;
    v.try_into().map_err(|_| Failure::bad_input(format!("--observer: `{text}` is not X,Y,Z [m]")))
}

/// `FILE.wav` → `FILE-unsynchronised.wav`, and either's `.svg`.
fn sibling(path: &Path, suffix: &str, extension: &str) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "listen".into());
    path.with_file_name(format!("{stem}{suffix}.{extension}"))
}

pub fn run(args: ListenArgs) -> Result<(), Failure> {
    let case = common::load_case(&args.case)?;
    let layout = Layout::of_case(&case);
    let phases_deg = match &args.phases {
        None => None,
        Some(text) => Some(common::phases(text, layout.rotors, "--phases")?.iter().map(|p| p.to_degrees()).collect()),
    };
    let request =
        ListenRequest { phases_deg, observer_m: observer(&args.observer)?, seconds: args.seconds, pass: args.pass };
    let valid = request.validate(layout, &Limits::UNBOUNDED).map_err(common::input_failure)?;
    let (_, config, options) = common::fast_solution(&case, args.bpf_harmonics, args.rotor_model)?;
    let spinner = common::spinner(args.json, "fields and synthesis");
    let listening = pipeline::listen::listen(&config, options, &valid).map_err(common::pipeline_failure)?;
    spinner.finish_and_clear();
    let files = write_records(&args.out, &listening)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        let summary = serde_json::json!({
            "sample_rate_hz": listening.sample_rate_hz,
            "samples": listening.phased_pa.len(),
            "files": files.iter().map(|(path, scale)| serde_json::json!({
                "path": path.display().to_string(), "pa_per_full_scale": scale,
            })).collect::<Vec<_>>(),
            "tones": listening.tones,
        });
        serde_json::to_writer(&mut out, &summary).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return Ok(());
    }
    for (path, scale) in &files {
        writeln!(out, "{} ({scale:.4e} Pa full scale)", path.display()).context("writing")?;
    }
    for t in &listening.tones {
        writeln!(out, "{:8.1} Hz {:6.2} dB", t.frequency_hz, t.spl_db).context("writing")?;
    }
    Ok(())
}

/// The two WAV files and their spectrograms; (path, Pa per full scale) of each WAV.
fn write_records(out: &Path, l: &Listening) -> Result<Vec<(PathBuf, f64)>, Failure> {
    let rate = l.sample_rate_hz;
    let mut files = Vec::new();
    for (suffix, record, title) in
        [("", &l.phased_pa, "phased"), ("-unsynchronised", &l.unsynchronised_pa, "unsynchronised")]
    {
        let wav = sibling(out, suffix, "wav");
        let file = std::fs::File::create(&wav).map_err(|e| Failure::bad_input(format!("{}: {e}", wav.display())))?;
        let scale = sound::write_wav(std::io::BufWriter::new(file), record, rate)
            .map_err(|e| Failure::other(anyhow::anyhow!("{}: {e}", wav.display())))?;
        let top = l.tones.last().map_or(5000.0, |t| 1.2 * t.frequency_hz);
        let picture = sound::spectrogram_svg(
            &format!("{}: {title}", wav.file_name().map(|n| n.to_string_lossy()).unwrap_or_default()),
            &sound::spectrogram(
                record,
                rate as f64,
                window(rate as f64, l.tones.first().map_or(100.0, |t| t.frequency_hz)),
            ),
            top,
            60.0,
        );
        let svg = sibling(out, suffix, "svg");
        std::fs::write(&svg, picture).map_err(|e| Failure::bad_input(format!("{}: {e}", svg.display())))?;
        files.push((wav, scale));
    }
    Ok(files)
}
