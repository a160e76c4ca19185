//! Writes one chart of each kind from `rotorphase::report::svg` into the directory given as the
//! first argument, on made-up but plausible data, so the pictures can be looked at.
//!
//! `cargo run --release --example svg_gallery -- gallery` (writes into ./gallery)

use anyhow::{Context, bail};
use rotorphase::report::svg::{
    Axis, Heatmap, Marker, Overlay, SectorOutline, Series, contour_map, line_chart, polar_chart, stem_chart,
};
use std::f64::consts::PI;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let Some(dir) = std::env::args_os().nth(1).map(PathBuf::from) else {
        bail!("usage: svg_gallery OUTPUT_DIR");
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let charts = [
        ("time_series.svg", time_series()),
        ("spectrum_envelope.svg", spectrum_envelope()),
        ("tonal_spectrum.svg", tonal_spectrum()),
        ("directivity.svg", directivity()),
        ("ground_levels.svg", ground(false)),
        ("ground_difference.svg", ground(true)),
    ];
    for (name, svg) in charts {
        let path = dir.join(name);
        std::fs::write(&path, svg).with_context(|| format!("writing {}", path.display()))?;
        println!("{}", path.display());
    }
    Ok(())
}

/// Blade-passing frequency of a two-bladed rotor at 5400 rpm [Hz].
const BPF_HZ: f64 = 180.0;

fn time_series() -> String {
    let signal = |phase: f64, amp: f64| -> Vec<(f64, f64)> {
        (0..400)
            .map(|k| {
                let t = k as f64 * 5.0e-5;
                let w = 2.0 * PI * BPF_HZ * t + phase;
                (t, amp * (w.sin() + 0.35 * (2.0 * w).sin() + 0.1 * (3.0 * w).cos()))
            })
            .collect()
    };
    let front = Series::new("front pair", signal(0.0, 0.8));
    let rear = Series { dashed: true, ..Series::new("rear pair, phased 90°", signal(PI / 2.0, 0.6)) };
    let total: Vec<(f64, f64)> = front.points.iter().zip(&rear.points).map(|(a, b)| (a.0, a.1 + b.1)).collect();
    line_chart(
        "Acoustic pressure at the 1 m observer",
        &Axis::linear("time [s]"),
        &Axis::linear("acoustic pressure [Pa]"),
        &[front, rear, Series::new("total", total)],
    )
}

fn spectrum_envelope() -> String {
    let envelope = |l0: f64, slope: f64| -> Vec<(f64, f64)> {
        (0..200)
            .map(|k| 20.0 * 10f64.powf(k as f64 / 66.0))
            .map(|f| (f, l0 - slope * (f / BPF_HZ).log10().max(0.0)))
            .collect()
    };
    line_chart(
        "Tonal envelope, hover vs cruise",
        &Axis::log10("frequency [Hz]").with_range(20.0, 20000.0),
        &Axis::linear("SPL [dB re 20 µPa]"),
        &[Series::new("hover", envelope(78.0, 25.0)), Series::new("cruise 15 m/s", envelope(82.0, 18.0))],
    )
}

fn tonal_spectrum() -> String {
    let tones = |l1: f64, drop: f64| -> Vec<(f64, f64)> {
        (1..=10).map(|k| (k as f64 * BPF_HZ, l1 - drop * (k as f64).ln())).collect()
    };
    stem_chart(
        "Harmonics of the blade-passing frequency",
        &Axis::linear("frequency [Hz]"),
        &Axis::linear("SPL [dB re 20 µPa]").with_range(20.0, 90.0),
        &[
            Series::new("in phase", tones(84.0, 12.0)),
            Series::new("optimised phases", tones(76.0, 10.0)),
            Series::new("isolated rotor", tones(78.0, 14.0)),
        ],
    )
}

fn directivity() -> String {
    let lobe = |l0: f64, a: f64, lobe_deg: f64| -> Vec<(f64, f64)> {
        (0..72).map(|k| k as f64 * 5.0).map(|az| (az, l0 + a * (az - lobe_deg).to_radians().cos())).collect()
    };
    polar_chart(
        "Ground-plane directivity, 30 m radius",
        "OASPL [dB]",
        (40.0, 80.0),
        &[
            Series::new("in phase", lobe(66.0, 8.0, 90.0)),
            Series { dashed: true, ..Series::new("optimised", lobe(58.0, 4.0, 200.0)) },
        ],
    )
}

fn ground(difference: bool) -> String {
    let c: Vec<f64> = (0..61).map(|k| -150.0 + 5.0 * k as f64).collect();
    let level = |x: f64, y: f64, lobe: f64| {
        let r = (x * x + y * y + 30.0 * 30.0).sqrt();
        let az = y.atan2(x);
        85.0 - 20.0 * (r / 30.0).log10() + 4.0 * (az - lobe).cos()
    };
    let values: Vec<f64> = c
        .iter()
        .flat_map(|&x| {
            c.iter().map(move |&y| {
                let base = level(x, y, PI / 2.0);
                if difference { level(x, y, -PI / 3.0) - 3.0 - base } else { base }
            })
        })
        .collect();
    let map = Heatmap {
        x_m: c.clone(),
        y_m: c,
        values,
        label: if difference { "ΔOASPL, optimised − in phase [dB]".into() } else { "OASPL [dB re 20 µPa]".into() },
        diverging: difference,
    };
    let overlay = Overlay {
        sectors: vec![SectorOutline {
            centre_deg: 90.0,
            half_width_deg: 30.0,
            radius_m: 120.0,
            label: "port sector".into(),
        }],
        markers: vec![
            Marker { x_m: 0.0, y_m: 0.0, label: "vehicle".into() },
            Marker { x_m: 40.0, y_m: 135.0, label: "max".into() },
        ],
        contour_levels: if difference {
            vec![-6.0, -3.0, 0.0, 3.0]
        } else {
            vec![50.0, 55.0, 60.0, 65.0, 70.0, 75.0, 80.0]
        },
    };
    let title =
        if difference { "Ground level change from phasing, 30 m altitude" } else { "Ground OASPL, 30 m altitude" };
    contour_map(title, &map, &overlay)
}
