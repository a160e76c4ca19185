//! Pictures written by the report commands (SVG, from `report::svg`).

use super::Failure;
use rotorphase::acoustics::Sector;
use rotorphase::acoustics::signal::a_weighting_db;
use rotorphase::phasing;
use rotorphase::report::run::{Maps, RunFields, Summary};
use rotorphase::report::svg::{self, Axis, Heatmap, Marker, Overlay, Scale, SectorOutline, Series};
use rotorphase::validate::NasaCase;
use std::path::Path;

fn series(label: &str, points: Vec<(f64, f64)>, dashed: bool) -> Series {
    Series { label: label.into(), points, color: None, dashed }
}

fn axis(label: &str, scale: Scale) -> Axis {
    Axis { label: label.into(), scale, range: None }
}

fn write(dir: &Path, name: &str, text: String) -> Result<(), Failure> {
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|e| Failure::bad_input(format!("{}: {e}", path.display())))
}

/// `cases.json` and the BPF polars at 0° and −45° elevation of the NASA validation.
pub fn nasa(dir: &Path, cases: &[NasaCase]) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| Failure::bad_input(format!("{}: {e}", dir.display())))?;
    let json =
        serde_json::to_string_pretty(&serde_json::json!({ "cases": cases })).map_err(|e| Failure::other(e.into()))?;
    write(dir, "cases.json", json)?;
    for c in cases {
        let all = c.polar_0_deg.iter().chain(&c.polar_minus_45_deg).map(|p| p.1);
        let top = all.clone().fold(f64::NEG_INFINITY, f64::max).ceil();
        let title = format!(
            "NASA {}: {}{}, BPF at 1.9 m (ΔPWL {:+.2} dB)",
            c.id,
            c.configuration,
            c.phase_deg.map_or(String::new(), |p| format!(" ΔΨ = {p:.0}°")),
            c.delta_pwl_db,
        );
        let chart = svg::polar_chart(
            &title,
            "BPF SPL [dB]",
            (top - 40.0, top + 2.0),
            &[
                series("elevation 0°", c.polar_0_deg.clone(), false),
                series("elevation −45°", c.polar_minus_45_deg.clone(), true),
            ],
        );
        write(dir, &format!("nasa_{}_{}_bpf_polar.svg", c.id, c.case), chart)?;
    }
    Ok(())
}

/// Ground maps, hemisphere polars, spectra and pressure histories of one run: (file name, SVG).
pub fn run_pictures(
    case: &str,
    f: &RunFields,
    summary: &Summary,
    maps: &Maps,
    phases: &[f64],
) -> Result<Vec<(String, String)>, Failure> {
    let bad = |e: phasing::PhasingError| Failure::bad_input(e);
    let mut out = Vec::new();
    let ground = f.ground;
    let (levels, baseline) = (&maps.ground_db, &maps.ground_baseline_db);
    let difference: Vec<f64> = levels.iter().zip(baseline).map(|(a, b)| a - b).collect();
    let sectors: Vec<SectorOutline> = ["front", "port", "starboard"]
        .iter()
        .map(|n| SectorOutline::of(&Sector::named(n).expect("named"), n))
        .collect();
    let rotor_markers: Vec<Marker> = f
        .config
        .placement
        .hubs
        .iter()
        .map(|h| Marker { x_m: h.position_m.x, y_m: h.position_m.y, label: format!("{}", h.number) })
        .collect();
    let mut markers = rotor_markers.clone();
    for g in &summary.ground {
        markers.push(Marker { x_m: g.max_observer_m[0], y_m: g.max_observer_m[1], label: format!("{} max", g.sector) });
        markers.push(Marker { x_m: g.min_observer_m[0], y_m: g.min_observer_m[1], label: format!("{} min", g.sector) });
    }
    let contour = |values: &[f64], step: f64| {
        let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let mut levels = Vec::new();
        let mut v = (lo / step).ceil() * step;
        while v <= hi {
            levels.push(v);
            v += step;
        }
        levels
    };
    let phase_text: Vec<String> = summary.phases_deg.iter().map(|p| format!("{p:.0}")).collect();
    let phase_text = phase_text.join(", ");
    let map = |values: Vec<f64>, label: &str, diverging: bool| {
        Heatmap::on_grid(ground.points_m.iter().map(|p| (p.x, p.y)), values, label, diverging)
    };
    out.push((
        "ground_footprint.svg".into(),
        svg::contour_map(
            &format!("{case}: ground OASPL 150 m below, ΔΨ = [{phase_text}]°"),
            &map(levels.clone(), "OASPL [dB]", false),
            &Overlay { sectors: sectors.clone(), markers: markers.clone(), contour_levels: contour(levels, 5.0) },
        ),
    ));
    out.push((
        "ground_baseline.svg".into(),
        svg::contour_map(
            &format!("{case}: unsynchronised ground OASPL 150 m below"),
            &map(baseline.clone(), "OASPL [dB]", false),
            &Overlay {
                sectors: sectors.clone(),
                markers: rotor_markers.clone(),
                contour_levels: contour(baseline, 5.0),
            },
        ),
    ));
    out.push((
        "ground_difference.svg".into(),
        svg::contour_map(
            &format!("{case}: change vs unsynchronised, ΔΨ = [{phase_text}]°"),
            &map(difference.clone(), "ΔOASPL [dB]", true),
            &Overlay { sectors, markers, contour_levels: contour(&difference, 5.0) },
        ),
    ));

    let (hemi_levels, hemi_base) = (&maps.hemisphere_db, &maps.hemisphere_baseline_db);
    let angles = f.hemisphere.angles_deg.as_ref().expect("hemisphere has angles");
    let top = hemi_levels.iter().chain(hemi_base).fold(f64::NEG_INFINITY, |a, &b| a.max(b)).ceil();
    for elevation in [0.0, -15.0, -30.0, -45.0, -60.0] {
        let ring = |values: &[f64]| -> Vec<(f64, f64)> {
            angles
                .iter()
                .zip(values)
                .filter(|((el, _), _)| (*el - elevation).abs() < 1e-9)
                .map(|((_, az), v)| (*az, *v))
                .collect()
        };
        out.push((
            format!("hemisphere_polar_el{:03}.svg", -elevation as i64),
            svg::polar_chart(
                &format!("{case}: OASPL on the 14.5 m hemisphere, elevation {elevation}°"),
                "OASPL [dB]",
                (top - 40.0, top + 2.0),
                &[
                    series(&format!("ΔΨ = [{phase_text}]°"), ring(hemi_levels), false),
                    series("unsynchronised", ring(hemi_base), true),
                ],
            ),
        ));
    }

    let objective = &summary.ground[0];
    let blades = f.config.blades();
    for (which, xy) in [("max", objective.max_observer_m), ("min", objective.min_observer_m)] {
        let index = ground.points_m.iter().position(|p| p.x == xy[0] && p.y == xy[1]).expect("observer on the grid");
        let spectrum = f.ground_fields.spectrum(index, phases).map_err(bad)?;
        let orders = f.ground_fields.orders();
        let f0 = f.ground_fields.fundamental_hz();
        let spl = |ms: f64| phasing::level_db(ms);
        let phased: Vec<(f64, f64)> =
            orders.iter().zip(&spectrum).map(|(&n, p)| (n as f64 * f0, spl(2.0 * p.norm_sqr()))).collect();
        let base: Vec<(f64, f64)> = (0..orders.len())
            .map(|m| {
                let ms: f64 = (0..f.config.rotors())
                    .map(|k| 2.0 * f.ground_fields.rotor_harmonic(index, m, k, 0.0).norm_sqr())
                    .sum();
                (orders[m] as f64 * f0, spl(ms))
            })
            .collect();
        let weighted: Vec<(f64, f64)> = phased.iter().map(|&(fr, l)| (fr, l + a_weighting_db(fr))).collect();
        let lowest = phased.iter().chain(&base).map(|p| p.1).fold(f64::INFINITY, f64::min).max(-20.0).floor();
        let y = Axis {
            label: "SPL [dB]".into(),
            scale: Scale::Linear,
            range: Some((lowest, objective.max_oaspl_db.ceil() + 5.0)),
        };
        out.push((
            format!("spectrum_front_{which}.svg"),
            svg::stem_chart(
                &format!(
                    "{case}: spectrum at front {which} ({:.0}, {:.0}) m, BPF {:.1} Hz",
                    xy[0],
                    xy[1],
                    f0 * blades as f64
                ),
                &axis("frequency [Hz]", Scale::Linear),
                &y,
                &[
                    series(&format!("ΔΨ = [{phase_text}]°"), phased, false),
                    series("unsynchronised", base, true),
                    series("A-weighted, phased", weighted, false),
                ],
            ),
        ));
        let t = f.ground_fields.time_series(index, phases, 360).map_err(bad)?;
        let period_ms = 1e3 / f0;
        let mut lines: Vec<Series> = t
            .per_rotor_pa
            .iter()
            .enumerate()
            .map(|(k, p)| {
                series(&format!("rotor {}", k + 1), t.time_s.iter().zip(p).map(|(&s, &v)| (s * 1e3, v)).collect(), true)
            })
            .collect();
        lines.push(series("total", t.time_s.iter().zip(&t.total_pa).map(|(&s, &v)| (s * 1e3, v)).collect(), false));
        out.push((
            format!("pressure_front_{which}.svg"),
            svg::line_chart(
                &format!("{case}: pressure at front {which}, one revolution ({period_ms:.1} ms)"),
                &axis("time [ms]", Scale::Linear),
                &axis("pressure [Pa]", Scale::Linear),
                &lines,
            ),
        ));
    }
    Ok(out)
}
