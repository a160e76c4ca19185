//! `rotorphase flyover CASE [--phases …|--schedule FILE|--optimise-segments N --area X,Y,R]`: the
//! vehicle at its trimmed state on a straight level pass over microphones on the ground; LAmax,
//! SEL and the 10 dB-down duration at each, and a phase schedule for a fixed ground area.

use super::{Failure, common};
use anyhow::Context;
use rotorphase::phasing::flyover::FlyoverPoint;
use rotorphase::pipeline::flyover::{AreaSpec, FlyoverReport, FlyoverRequest, ScheduleSpec};
use rotorphase::pipeline::request::{Layout, Limits};
use rotorphase::pipeline::{self, FastRotorModel};
use rotorphase::report::svg::{self, Heatmap, Marker, Overlay};
use std::io::Write;
use std::path::PathBuf;

/// The flags map one-to-one onto `FlyoverRequest`.
#[derive(Debug, clap::Args)]
pub struct FlyoverArgs {
    /// Case file (TOML) or shipped case name, e.g. quad_forward
    pub case: String,
    /// Constant phases ΔΨ_k [deg], one per rotor (default all 0)
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["schedule", "optimise_segments"])]
    pub phases: Option<String>,
    /// A phase schedule, JSON {"boundaries_m": [...], "phases_deg": [[...], ...]}
    #[arg(long, conflicts_with = "optimise_segments")]
    pub schedule: Option<PathBuf>,
    /// Path length from x = 0 [m] (default 600)
    #[arg(long)]
    pub length_m: Option<f64>,
    /// Microphone spacing and the vehicle's step [m] (default 10)
    #[arg(long)]
    pub spacing_m: Option<f64>,
    /// Microphones either side of the track [m] (default 150)
    #[arg(long)]
    pub half_width_m: Option<f64>,
    /// Height of the vehicle above the microphones [m] (default 150)
    #[arg(long)]
    pub height_m: Option<f64>,
    /// A ground area X,Y,RADIUS [m] (x along the track from the path's start): its mean SEL
    #[arg(long, allow_hyphen_values = true)]
    pub area: Option<String>,
    /// Optimise a schedule of N equal segments for the area's mean SEL (with --area)
    #[arg(long)]
    pub optimise_segments: Option<u32>,
    /// Seed of the schedule search (default 0)
    #[arg(long)]
    pub seed: Option<u64>,
    /// BPF harmonics kept, 1 to 40 (default 20)
    #[arg(long)]
    pub bpf_harmonics: Option<u32>,
    /// bemt (default) or vortex isolated rotors
    #[arg(long, value_parser = common::enum_parser::<FastRotorModel>())]
    pub rotor_model: Option<FastRotorModel>,
    /// SEL maps (phased, unsynchronised, their difference; with a search the constant phases' and
    /// the schedule's difference too) written to this directory as SVG
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// JSON on stdout: the document of the service's flyover job result
    #[arg(long)]
    pub json: bool,
}

fn area(text: &str) -> Result<AreaSpec, Failure> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| Failure::bad_input(format!("--area: `{text}` is not X,Y,RADIUS [m]")))?;
    match v[..] {
        [x_m, y_m, radius_m] => Ok(AreaSpec { x_m, y_m, radius_m }),
        _ => Err(Failure::bad_input(format!("--area: `{text}` is not X,Y,RADIUS [m]"))),
    }
}

pub fn run(args: FlyoverArgs) -> Result<(), Failure> {
    let case = common::load_case(&args.case)?;
    let layout = Layout::of_case(&case);
    let phases_deg = match &args.phases {
        None => None,
        Some(text) => Some(common::phases(text, layout.rotors, "--phases")?.iter().map(|p| p.to_degrees()).collect()),
    };
    let schedule = match &args.schedule {
        None => None,
        Some(path) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| Failure::bad_input(format!("{}: {e}", path.display())))?;
            Some(
                serde_json::from_str::<ScheduleSpec>(&text)
                    .map_err(|e| Failure::bad_input(format!("{}: {e}", path.display())))?,
            )
        }
    };
    let request = FlyoverRequest {
        phases_deg,
        schedule,
        length_m: args.length_m,
        spacing_m: args.spacing_m,
        half_width_m: args.half_width_m,
        height_m: args.height_m,
        area: args.area.as_deref().map(area).transpose()?,
        optimise_segments: args.optimise_segments,
        seed: args.seed,
    };
    let valid = request.validate(layout, &Limits::UNBOUNDED).map_err(common::input_failure)?;
    let (solution, config, options) = common::fast_solution(&case, args.bpf_harmonics, args.rotor_model)?;
    let bar = common::progress(args.json, "flyover fields");
    let report =
        pipeline::flyover::flyover(&solution.id(&case), &case.name, &config, options, &valid, &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })
        .map_err(common::pipeline_failure)?;
    bar.finish_and_clear();
    if let Some(dir) = &args.svg {
        pictures(dir, &report)?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &report).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return Ok(());
    }
    for line in table(&report) {
        writeln!(out, "{line}").context("writing")?;
    }
    Ok(())
}

fn loudest(points: &[FlyoverPoint]) -> &FlyoverPoint {
    points.iter().max_by(|a, b| a.sel_db.total_cmp(&b.sel_db)).expect("at least one microphone")
}

/// The report as a table with units.
fn table(r: &FlyoverReport) -> Vec<String> {
    let phased = loudest(&r.points);
    let unsynchronised = loudest(&r.unsynchronised_points);
    let mut lines = vec![
        format!(
            "case {} at {:.2} m/s, {:.0} m above the microphones, path 0 to {:.0} m, {} microphones every {:.0} m",
            r.case,
            r.speed_m_s,
            r.height_m,
            r.length_m,
            r.points.len(),
            r.spacing_m
        ),
        format!(
            "highest SEL {:.2} dB(A) at ({:.0}, {:.0}) m (LAmax {:.2} dB(A), 10 dB-down {:.2} s); unsynchronised {:.2} dB(A)",
            phased.sel_db, phased.x_m, phased.y_m, phased.lamax_db, phased.duration_s, unsynchronised.sel_db
        ),
    ];
    for (k, p) in r.schedule.phases_deg.iter().enumerate() {
        let from = if k == 0 { 0.0 } else { r.schedule.boundaries_m[k - 1] };
        let to = r.schedule.boundaries_m.get(k).copied().unwrap_or(r.length_m);
        let text: Vec<String> = p.iter().map(|v| format!("{v:.1}")).collect();
        lines.push(format!("phases from {from:.0} to {to:.0} m: [{}] deg", text.join(", ")));
    }
    if let Some(a) = &r.area {
        lines.push(format!(
            "area ({:.0}, {:.0}) m radius {:.0} m, {} microphones: mean SEL {:.2} dB(A) (unsynchronised {:.2}), max LAmax {:.2} dB(A)",
            a.area.x_m, a.area.y_m, a.area.radius_m, a.microphones, a.mean_sel_db, a.unsynchronised_mean_sel_db, a.max_lamax_db
        ));
    }
    if let Some(o) = &r.optimisation {
        let text: Vec<String> = o.constant_phases_deg.iter().map(|v| format!("{v:.1}")).collect();
        lines.push(format!(
            "best constant phases [{}] deg: area mean SEL {:.2} dB(A); schedule of {} segments {:.2} dB(A) ({:+.2} dB); unsynchronised {:.2} dB(A); {} evaluations",
            text.join(", "),
            o.constant_mean_sel_db,
            o.segments,
            o.scheduled_mean_sel_db,
            o.schedule_gain_db,
            o.unsynchronised_mean_sel_db,
            o.evaluations
        ));
    }
    lines
}

fn map(points: &[FlyoverPoint], values: Vec<f64>, label: &str, diverging: bool) -> Heatmap {
    Heatmap::on_grid(points.iter().map(|p| (p.x_m, p.y_m)), values, label, diverging)
}

/// SEL maps of the report, with the area's outline as markers.
fn pictures(dir: &std::path::Path, r: &FlyoverReport) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| Failure::bad_input(format!("{}: {e}", dir.display())))?;
    let overlay = Overlay {
        markers: r
            .area
            .iter()
            .flat_map(|a| {
                (0..24).map(move |i| {
                    let t = std::f64::consts::TAU * i as f64 / 24.0;
                    let label = if i == 0 { "area".to_string() } else { String::new() };
                    Marker {
                        x_m: a.area.x_m + a.area.radius_m * t.cos(),
                        y_m: a.area.y_m + a.area.radius_m * t.sin(),
                        label,
                    }
                })
            })
            .collect(),
        ..Overlay::default()
    };
    let sel = |p: &[FlyoverPoint]| p.iter().map(|p| p.sel_db).collect::<Vec<f64>>();
    let difference =
        |a: &[FlyoverPoint], b: &[FlyoverPoint]| a.iter().zip(b).map(|(a, b)| a.sel_db - b.sel_db).collect();
    let mut pictures = vec![
        (
            "flyover_sel.svg",
            format!("{}: SEL of the pass", r.case),
            map(&r.points, sel(&r.points), "SEL [dB(A)]", false),
        ),
        (
            "flyover_sel_unsynchronised.svg",
            format!("{}: SEL unsynchronised", r.case),
            map(&r.points, sel(&r.unsynchronised_points), "SEL [dB(A)]", false),
        ),
        (
            "flyover_sel_change.svg",
            format!("{}: SEL change from unsynchronised", r.case),
            map(&r.points, difference(&r.points, &r.unsynchronised_points), "ΔSEL [dB]", true),
        ),
    ];
    if let Some(o) = &r.optimisation {
        pictures.push((
            "flyover_sel_constant.svg",
            format!("{}: SEL with the best constant phases", r.case),
            map(&r.points, sel(&o.constant_points), "SEL [dB(A)]", false),
        ));
        pictures.push((
            "flyover_sel_schedule_gain.svg",
            format!("{}: SEL, schedule minus constant phases", r.case),
            map(&r.points, difference(&r.points, &o.constant_points), "ΔSEL [dB]", true),
        ));
    }
    for (name, title, heatmap) in pictures {
        let path = dir.join(name);
        std::fs::write(&path, svg::contour_map(&title, &heatmap, &overlay))
            .map_err(|e| Failure::bad_input(format!("{}: {e}", path.display())))?;
    }
    Ok(())
}
