//! `rotorphase run CASE [--phases …] --out DIR`: everything for one case, with pictures.

use super::{Failure, common, plots};
use anyhow::Context;
use rotorphase::acoustics::{HemisphereResolution, ObserverGrid};
use rotorphase::phasing::{FieldCache, FieldOptions, Weighting};
use rotorphase::pipeline::{self, FastRotorModel};
use rotorphase::report::run::{self, Maps, RunFields};
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Case file (TOML) or shipped case name, e.g. hexa_forward
    pub case: String,
    /// Phases ΔΨ_k [deg], one per rotor (default: all zero)
    #[arg(long, allow_hyphen_values = true)]
    pub phases: Option<String>,
    /// Output directory (created)
    #[arg(long)]
    pub out: PathBuf,
    /// BPF harmonics kept
    #[arg(long, default_value_t = 20)]
    pub bpf_harmonics: usize,
    /// Single-rotor solutions superposed: bemt (default; blade elements) or vortex (every rotor
    /// simulated alone with its free wake, as the thesis superposed isolated UPM rotors; a minute
    /// or so)
    #[arg(long, default_value_t = FastRotorModel::Bemt, value_parser = common::enum_parser::<FastRotorModel>())]
    pub rotor_model: FastRotorModel,
    /// summary.json on stdout as well
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: RunArgs) -> Result<(), Failure> {
    let case = common::load_case(&args.case)?;
    let spinner = common::spinner(
        args.json || args.rotor_model == FastRotorModel::Bemt,
        "trim, then each rotor alone with its free wake",
    );
    let (config, trim) = pipeline::fast_configuration(&case, args.rotor_model).map_err(common::pipeline_failure)?;
    spinner.finish_and_clear();
    let phases = match &args.phases {
        Some(text) => common::phases(text, config.rotors(), "--phases")?,
        None => vec![0.0; config.rotors()],
    };
    std::fs::create_dir_all(&args.out).map_err(|e| Failure::bad_input(format!("{}: {e}", args.out.display())))?;
    let options = FieldOptions::for_harmonics(args.bpf_harmonics, config.blades());
    let cache = FieldCache::default();
    let ground = ObserverGrid::thesis_ground();
    let hemisphere = ObserverGrid::hemisphere(14.5, HemisphereResolution::DEFAULT).expect("fixed layout");
    let ground_fields = common::evaluator(&config, &ground, options, &cache, args.json)?;
    let hemisphere_fields = common::evaluator(&config, &hemisphere, options, &cache, args.json)?;
    let fields = RunFields {
        config: &config,
        ground: &ground,
        ground_fields: &ground_fields,
        hemisphere: &hemisphere,
        hemisphere_fields: &hemisphere_fields,
    };
    let maps = Maps::new(&fields, &phases).map_err(Failure::bad_input)?;
    let summary = run::summary(&case.name, &fields, &maps, &phases).map_err(Failure::bad_input)?;
    let write = |name: &str, text: String| {
        std::fs::write(args.out.join(name), text)
            .map_err(|e| Failure::bad_input(format!("{}: {e}", args.out.join(name).display())))
    };
    let json = serde_json::json!({
        "summary": summary,
        "rotor_model": args.rotor_model,
        "trim": super::trim::TrimReport::from(&trim),
    });
    write("summary.json", serde_json::to_string_pretty(&json).map_err(|e| Failure::other(e.into()))?)?;

    let (levels, baseline) = (&maps.ground_db, &maps.ground_baseline_db);
    let levels_a = ground_fields.levels_db(&phases, Weighting::A).map_err(Failure::bad_input)?;
    let mut csv = String::from("x_m,y_m,z_m,oaspl_db,oaspl_a_db,baseline_oaspl_db,difference_db\n");
    for (i, p) in ground.points_m.iter().enumerate() {
        csv.push_str(&format!(
            "{},{},{},{:.4},{:.4},{:.4},{:.4}\n",
            p.x,
            p.y,
            p.z,
            levels[i],
            levels_a[i],
            baseline[i],
            levels[i] - baseline[i]
        ));
    }
    write("ground_footprint.csv", csv)?;
    for (name, svg) in plots::run_pictures(&case.name, &fields, &summary, &maps, &phases)? {
        write(&name, svg)?;
    }

    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &json).context("writing JSON")?;
        writeln!(out).context("writing")?;
        return Ok(());
    }
    let (r, p) = (&summary.reference, &summary.phased);
    writeln!(
        out,
        "{} with phases {:?} deg, rotor model {} → {}",
        case.name,
        summary.phases_deg,
        args.rotor_model,
        args.out.display()
    )
    .context("writing")?;
    writeln!(out, "hemisphere r = 14.5 m      reference    phased").context("writing")?;
    writeln!(out, "  max SPL [dB]            {:>9.1} {:>9.1}", r.max_spl_db, p.max_spl_db).context("writing")?;
    writeln!(out, "  min SPL [dB]            {:>9.1} {:>9.1}", r.min_spl_db, p.min_spl_db).context("writing")?;
    writeln!(out, "  mean SPL [dB]           {:>9.1} {:>9.1}", r.mean_spl_db, p.mean_spl_db).context("writing")?;
    writeln!(out, "  sound power [W]         {:>9.3} {:>9.3}", r.sound_power_w, p.sound_power_w).context("writing")?;
    writeln!(out, "  ΔPWL vs reference [dB]  {:>9.2} {:>9.2}", 0.0, p.delta_pwl_vs_reference_db).context("writing")?;
    writeln!(out, "ground, 150 m below       baseline    phased    change").context("writing")?;
    for g in &summary.ground {
        writeln!(
            out,
            "  {:10} mean OASPL  {:>8.1} {:>9.1} {:>+9.1} dB",
            g.sector, g.baseline_mean_oaspl_db, g.mean_oaspl_db, g.change_db
        )
        .context("writing")?;
    }
    Ok(())
}
