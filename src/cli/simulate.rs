//! `rotorphase simulate CASE --phases … --out DIR`: the full simulation (all rotors and wakes
//! interacting) at a phase vector: loads, thrust history, wake geometry, ground footprint.

use super::{Failure, common};
use anyhow::Context;
use rotorphase::acoustics::ObserverGrid;
use rotorphase::aero::vortex::{SegmentKind, VortexOptions, VortexWarning, WakeModel};
use rotorphase::phasing::{FieldOptions, wrapped_deg};
use rotorphase::report::svg::{self, Axis, Heatmap, Overlay, SectorOutline, Series};
use rotorphase::report::vtk;
use rotorphase::simulate::{self, SimulateError};
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Case file (TOML) or shipped case name, e.g. hexa_forward
    pub case: String,
    /// Phases ΔΨ_k [deg], one per rotor (default: the case's rig phases, or all zero)
    #[arg(long, allow_hyphen_values = true)]
    pub phases: Option<String>,
    /// Revolution budget; the run stops earlier once the thrust is periodic
    #[arg(long, default_value_t = VortexOptions::default().max_revolutions)]
    pub revolutions: usize,
    /// Rotor turn per time step [deg]; 360/step must be a multiple of the blade count
    #[arg(long, default_value_t = VortexOptions::default().step_deg)]
    pub step_deg: f64,
    /// Lifting-line elements per blade
    #[arg(long, default_value_t = VortexOptions::default().sections)]
    pub sections: usize,
    /// Rotor turn for which a blade's trailed and shed sheet is kept before it rolls up into tip
    /// and root vortices [deg]
    #[arg(long, default_value_t = VortexOptions::default().near_wake_deg)]
    pub near_wake_deg: f64,
    /// Initial vortex core radius over the chord at 0.75 R
    #[arg(long, default_value_t = VortexOptions::default().core_over_chord75)]
    pub core_over_c75: f64,
    /// Far wake: filaments (rolled-up tip and root vortices throughout) or particles (the
    /// filaments become vortex particles after --conversion-revolutions)
    #[arg(long, default_value_t = VortexOptions::default().wake, value_parser = common::enum_parser::<WakeModel>())]
    pub wake: WakeModel,
    /// Age at which filaments become particles, with --wake particles [rev]
    #[arg(long, default_value_t = VortexOptions::default().conversion_revolutions)]
    pub conversion_revolutions: f64,
    /// a₁ of the particles' turbulent core growth δ = 1 + a₁·Γ_max/ν, with --wake particles
    #[arg(long, default_value_t = VortexOptions::default().particle_core_growth_a1)]
    pub particle_core_growth_a1: f64,
    /// Ground sector whose mean OASPL is reported (front, port, starboard, custom:…)
    #[arg(long, default_value = "front")]
    pub sector: String,
    /// BPF harmonics kept in the footprint
    #[arg(long, default_value_t = 20)]
    pub bpf_harmonics: usize,
    /// Output directory (created)
    #[arg(long)]
    pub out: PathBuf,
    /// Also simulate each rotor alone (its own free wake, same collective and interference
    /// inflow) and superpose them: the full simulation's difference from that is the interaction of
    /// rotors and wakes alone (ground_interaction.svg, extra CSV columns and summary fields)
    #[arg(long)]
    pub isolated: bool,
    /// summary.json on stdout as well
    #[arg(long)]
    pub json: bool,
}

/// A JSON number, or null when not finite.
fn finite(v: f64) -> serde_json::Value {
    if v.is_finite() { serde_json::json!(v) } else { serde_json::Value::Null }
}

fn failure(e: SimulateError) -> Failure {
    if e.is_bad_input() { Failure::bad_input(e) } else { Failure::other(anyhow::Error::new(e)) }
}

pub fn run(args: SimulateArgs) -> Result<(), Failure> {
    let case = common::load_case(&args.case)?;
    let sector = common::sector(&args.sector)?;
    let (fast, trim) = common::configuration(&case)?;
    let phases = match (&args.phases, &case.kind) {
        (Some(text), _) => common::phases(text, fast.rotors(), "--phases")?,
        (None, rotorphase::case::vehicle::CaseKind::Rig { phases_rad, .. }) => phases_rad.clone(),
        (None, _) => vec![0.0; fast.rotors()],
    };
    let options = VortexOptions {
        step_deg: args.step_deg,
        max_revolutions: args.revolutions,
        sections: args.sections,
        near_wake_deg: args.near_wake_deg,
        core_over_chord75: args.core_over_c75,
        wake: args.wake,
        conversion_revolutions: args.conversion_revolutions,
        particle_core_growth_a1: args.particle_core_growth_a1,
        ..VortexOptions::default()
    };
    // the set-up validates the options: a refused run writes nothing
    let mut sim = simulate::simulation(&case, &trim, &phases, options).map_err(failure)?;
    std::fs::create_dir_all(&args.out).map_err(|e| Failure::bad_input(format!("{}: {e}", args.out.display())))?;
    let bar = common::progress(args.json, "full simulation, revolutions");
    bar.set_length(args.revolutions as u64);
    let outcome = sim.run(&|rev, _| bar.set_position(rev as u64)).map_err(|e| failure(SimulateError::Vortex(e)))?;
    bar.finish_and_clear();

    let write = |name: &str, text: String| {
        std::fs::write(args.out.join(name), text)
            .map_err(|e| Failure::bad_input(format!("{}: {e}", args.out.join(name).display())))
    };
    let to_json = |v: &serde_json::Value| serde_json::to_string_pretty(v).map_err(|e| Failure::other(e.into()));

    // Loads (the acoustic solver's input) and the thrust history.
    write("loads.json", to_json(&serde_json::to_value(outcome.loads()).map_err(|e| Failure::other(e.into()))?)?)?;
    let period = std::f64::consts::TAU / fast.loads[0].omega_rad_s;
    let mut csv = String::from("time_s,revolution");
    (1..=fast.rotors()).for_each(|k| csv.push_str(&format!(",thrust_rotor{k}_n")));
    csv.push('\n');
    for (t, row) in outcome.time_s.iter().zip(&outcome.thrust_history_n) {
        csv.push_str(&format!("{t:.6},{:.4}", t / period));
        row.iter().for_each(|v| csv.push_str(&format!(",{v:.4}")));
        csv.push('\n');
    }
    write("thrust_history.csv", csv)?;
    let series: Vec<Series> = (0..fast.rotors())
        .map(|k| {
            let points =
                outcome.time_s.iter().zip(&outcome.thrust_history_n).map(|(t, r)| (t / period, r[k])).collect();
            Series::new(format!("rotor {}", k + 1), points)
        })
        .collect();
    write(
        "thrust_history.svg",
        svg::line_chart(
            &format!("{}: rotor thrust from the impulsive start", case.name),
            &Axis::linear("revolutions"),
            &Axis::linear("thrust [N]"),
            &series,
        ),
    )?;

    // Wake geometry for ParaView.
    let segments = sim.segment_list();
    let ends: Vec<([f64; 3], [f64; 3])> = segments.iter().map(|s| (s.start_m.into(), s.end_m.into())).collect();
    let kind = |k: SegmentKind| match k {
        SegmentKind::Bound => 0.0,
        SegmentKind::Trailed => 1.0,
        SegmentKind::Shed => 2.0,
    };
    write(
        "wake.vtk",
        vtk::segments(
            &format!("rotorphase {} wake, body frame [m]", case.name),
            &ends,
            &[
                ("circulation_m2_s", segments.iter().map(|s| s.circulation_m2_s).collect()),
                ("core_radius_m", segments.iter().map(|s| s.core_m).collect()),
                ("rotor", segments.iter().map(|s| (s.rotor + 1) as f64).collect()),
                ("kind_bound0_trailed1_shed2", segments.iter().map(|s| kind(s.kind)).collect()),
            ],
        ),
    )?;

    let particles = sim.particles();
    if !particles.is_empty() {
        write(
            "wake_particles.vtk",
            vtk::points(
                &format!("rotorphase {} wake particles, body frame [m]", case.name),
                &particles.iter().map(|p| p.position_m.into()).collect::<Vec<_>>(),
                &[("strength_m3_s", particles.iter().map(|p| p.strength_m3_s.into()).collect())],
                &[("core_m", particles.iter().map(|p| p.core_m).collect())],
            ),
        )?;
    }

    // Footprint of the simulated loads beside the fast model's: the thesis ground plane for a
    // vehicle, the microphone arcs for a rig (no sector there).
    let full = simulate::full_configuration(&fast, &outcome).map_err(failure)?;
    let is_rig = matches!(case.kind, rotorphase::case::vehicle::CaseKind::Rig { .. });
    let ground = if is_rig { ObserverGrid::nasa_arcs() } else { ObserverGrid::thesis_ground() };
    let field_options = FieldOptions::for_harmonics(args.bpf_harmonics, fast.blades());
    let sector_used = if is_rig { None } else { Some(&sector) };
    let cmp = simulate::compare(&fast, &full, &ground, sector_used, &phases, field_options).map_err(failure)?;
    // Each rotor alone in its own wake, superposed (the same grid and phases).
    let isolated = if args.isolated {
        let spinner = common::spinner(args.json, &format!("each of the {} rotors alone", fast.rotors()));
        let config = simulate::isolated_configuration(&case, &fast, &trim, options).map_err(failure)?;
        spinner.finish_and_clear();
        let indices = sector_used.map(|s| s.select(&ground)).unwrap_or_default();
        Some((simulate::levels(&config, &ground, &indices, &phases, field_options).map_err(failure)?, config))
    } else {
        None
    };
    let mut csv = String::from("x_m,y_m,z_m,full_oaspl_db,fast_oaspl_db,difference_db");
    if isolated.is_some() {
        csv.push_str(",isolated_oaspl_db,interaction_db");
    }
    csv.push('\n');
    for (i, p) in ground.points_m.iter().enumerate() {
        let (a, b) = (cmp.full_db[i], cmp.fast_db[i]);
        csv.push_str(&format!("{},{},{},{a:.4},{b:.4},{:.4}", p.x, p.y, p.z, a - b));
        if let Some((alone, _)) = &isolated {
            csv.push_str(&format!(",{:.4},{:.4}", alone.map_db[i], a - alone.map_db[i]));
        }
        csv.push('\n');
    }
    write(if is_rig { "arcs_levels.csv" } else { "ground_footprint.csv" }, csv)?;
    if !is_rig {
        let outline = Overlay { sectors: vec![SectorOutline::of(&sector, &args.sector)], ..Overlay::default() };
        let ground_map = |file: &str, title: &str, values: Vec<f64>, label: &str, diverging: bool| {
            let map = Heatmap::on_grid(ground.points_m.iter().map(|p| (p.x, p.y)), values, label, diverging);
            write(file, svg::contour_map(&format!("{}: {title}", case.name), &map, &outline))
        };
        let minus = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<f64>>();
        let full_title = "ground OASPL 150 m below, full simulation";
        ground_map("ground_footprint.svg", full_title, cmp.full_db.clone(), "OASPL [dB]", false)?;
        let difference = minus(&cmp.full_db, &cmp.fast_db);
        ground_map("ground_difference.svg", "full simulation − fast model", difference, "ΔOASPL [dB]", true)?;
        if let Some((alone, _)) = &isolated {
            let title = "full simulation − isolated free-wake rotors (interaction)";
            ground_map("ground_interaction.svg", title, minus(&cmp.full_db, &alone.map_db), "ΔOASPL [dB]", true)?;
        }
    }

    let (reason, revolutions, change) = outcome.termination.parts();
    let rotors: Vec<serde_json::Value> = outcome
        .rotors
        .iter()
        .zip(&fast.loads)
        .enumerate()
        .map(|(k, (r, f))| {
            let mut rotor = serde_json::json!({
                "rotor": k + 1,
                "thrust_full_n": r.loads.hub.thrust_n,
                "thrust_fast_n": f.hub.thrust_n,
                "power_full_w": r.loads.hub.power_w,
                "power_fast_w": f.hub.power_w,
            });
            if let Some((_, config)) = &isolated {
                rotor["thrust_isolated_n"] = serde_json::json!(config.loads[k].hub.thrust_n);
                rotor["power_isolated_w"] = serde_json::json!(config.loads[k].hub.power_w);
            }
            rotor
        })
        .collect();
    let mut warnings: Vec<String> = outcome.warnings.iter().map(VortexWarning::to_string).collect();
    if let Some((_, config)) = &isolated {
        for (k, loads) in config.loads.iter().enumerate() {
            warnings.extend(loads.warnings.iter().map(|w| format!("rotor {} alone: {w}", k + 1)));
        }
    }
    let mut summary = serde_json::json!({
        "case": case.name,
        "phases_deg": wrapped_deg(&phases, fast.blades()),
        "step_deg": options.step_deg,
        "sections": options.sections,
        "near_wake_deg": options.near_wake_deg,
        "core_over_c75": options.core_over_chord75,
        "wake": options.wake,
        "conversion_revolutions": options.conversion_revolutions,
        "particle_core_growth_a1": options.particle_core_growth_a1,
        "termination": reason,
        "revolutions": revolutions,
        "last_change": finite(change),
        "wake_segments": outcome.wake_segments,
        "wake_particles": outcome.wake_particles,
        "particle_merges": outcome.particle_merges,
        "rotors": rotors,
        "sector": if is_rig { serde_json::Value::Null } else { serde_json::json!(args.sector) },
        "sector_mean_oaspl_full_db": finite(cmp.full_sector_mean_db),
        "sector_mean_oaspl_fast_db": finite(cmp.fast_sector_mean_db),
        "warnings": warnings,
    });
    if let Some((alone, _)) = &isolated {
        summary["sector_mean_oaspl_isolated_db"] = finite(alone.sector_mean_db);
        summary["interaction_db"] = finite(cmp.full_sector_mean_db - alone.sector_mean_db);
    }
    write("summary.json", to_json(&summary)?)?;

    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &summary).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return Ok(());
    }
    writeln!(
        out,
        "{}: {reason} after {revolutions} revolutions, {} wake segments, {} particles ({} merges) → {}",
        case.name,
        outcome.wake_segments,
        outcome.wake_particles,
        outcome.particle_merges,
        args.out.display()
    )
    .context("writing")?;
    writeln!(out, "rotor   thrust full [N]   fast [N]").context("writing")?;
    for (k, (r, f)) in outcome.rotors.iter().zip(&fast.loads).enumerate() {
        writeln!(out, "{:>5} {:>17.1} {:>10.1}", k + 1, r.loads.hub.thrust_n, f.hub.thrust_n).context("writing")?;
    }
    if !is_rig {
        writeln!(
            out,
            "ground sector {}: mean OASPL full {:.2} dB, fast {:.2} dB ({:+.2} dB)",
            args.sector,
            cmp.full_sector_mean_db,
            cmp.fast_sector_mean_db,
            cmp.full_sector_mean_db - cmp.fast_sector_mean_db
        )
        .context("writing")?;
        if let Some((alone, _)) = &isolated {
            writeln!(
                out,
                "ground sector {}: isolated free-wake rotors {:.2} dB, interaction (full − isolated) {:+.2} dB",
                args.sector,
                alone.sector_mean_db,
                cmp.full_sector_mean_db - alone.sector_mean_db
            )
            .context("writing")?;
        }
    }
    for w in &warnings {
        writeln!(out, "warning: {w}").context("writing")?;
    }
    Ok(())
}
