//! Flyovers and listening: the SEL of a steady omnidirectional pass against its closed form, a
//! phase schedule for a school beside the best constant phases, and the WAV of a listening record
//! against the harmonics it was made of.

use rotorphase::aero::Bemt;
use rotorphase::case::shipped;
use rotorphase::phasing::flyover::{FlyoverField, FlyoverGeometry, PhaseSchedule, pass_metrics};
use rotorphase::phasing::{Configuration, FieldOptions, PhaseEvaluator, RotorField};
use rotorphase::pipeline::flyover::{AreaSpec, FlyoverRequest, flyover};
use rotorphase::pipeline::request::{Layout, Limits};
use rustfft::num_complex::Complex64;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rotorphase");

#[test]
fn sel_of_a_steady_omnidirectional_pass() {
    // A source of one tone whose pressure falls as 1/r, no Doppler amplification, passing at
    // V = 28.33 m/s with closest distance d = 150 m: p²(t) = p²_max·d²/(d² + V²t²), so
    // SEL = L_max + 10·log10(π·d/(V·1 s)) (criterion 0.1 dB; the 30 km path's finite ends cost
    // 10·log10(2/π·atan(100)) = −0.028 dB) and the 10 dB-down duration is 6·d/V (|Vt| ≤ 3d;
    // criterion 0.5 %: the crossings are interpolated in dB between 10 m steps).
    let (d, v) = (150.0, 28.33);
    let geometry = FlyoverGeometry { height_m: d, length_m: 30_000.0, spacing_m: 10.0, half_width_m: 0.0 };
    let points = FlyoverField::strip_points(&geometry);
    let amplitude = 0.05; // |P| at the closest point [Pa]
    let field = RotorField {
        grid_name: "strip".into(),
        blades: 1,
        fundamental_hz: 100.0,
        orders: vec![1],
        harmonics: points.iter().map(|x| Complex64::new(amplitude * d / x.norm(), 0.0)).collect(),
        observers: points.len(),
        truncation_loss: 0.0,
    };
    let evaluator = PhaseEvaluator::new(&[field]).unwrap();
    let pass = FlyoverField::from_parts(geometry, v, false, evaluator, vec![0.0; points.len()]).unwrap();
    let schedule = PhaseSchedule::constant(vec![0.0]);
    let metrics = pass.metrics(&schedule).unwrap();
    let middle = metrics.iter().find(|p| p.x_m == 15_000.0).unwrap();
    let expected = middle.lamax_db + 10.0 * (std::f64::consts::PI * d / v).log10();
    println!(
        "SEL {:.4} dB vs {expected:.4} dB; duration {:.4} s vs {:.4} s",
        middle.sel_db,
        middle.duration_s,
        6.0 * d / v
    );
    assert!((middle.sel_db - expected).abs() < 0.1);
    assert!((middle.duration_s / (6.0 * d / v) - 1.0).abs() < 0.005);
    let lmax = 10.0 * (2.0 * amplitude * amplitude / 4e-10_f64).log10();
    assert!((middle.lamax_db - lmax).abs() < 1e-4, "{} vs {lmax}", middle.lamax_db);
    // the history is what the metrics summarise
    let history = pass.history(&schedule, metrics.iter().position(|p| p.x_m == 15_000.0).unwrap()).unwrap();
    let ms: Vec<f64> = history.level_db.iter().map(|l| 4e-10 * 10f64.powf(l / 10.0)).collect();
    let (lmax, sel, duration) = pass_metrics(&ms, history.time_s[1] - history.time_s[0]);
    assert!((lmax - middle.lamax_db).abs() < 1e-9 && (sel - middle.sel_db).abs() < 1e-9);
    assert!((duration - middle.duration_s).abs() < 1e-9);
}

#[test]
fn a_phase_schedule_quietens_a_school_more_than_constant_phases() {
    // The quad at 28.33 m/s, 150 m up, over a 100 m-radius area whose centre lies on the track
    // 300 m after the path's start (20 m microphones): the best schedule of six 100 m segments
    // gives a lower mean SEL over the area than the best constant phases; both reported.
    let case = shipped::case("quad_forward").unwrap().unwrap();
    let (config, _) = Configuration::from_case(&case, &Bemt::default()).unwrap();
    let request = FlyoverRequest {
        spacing_m: Some(20.0),
        half_width_m: Some(100.0),
        area: Some(AreaSpec { x_m: 300.0, y_m: 0.0, radius_m: 100.0 }),
        optimise_segments: Some(6),
        ..FlyoverRequest::default()
    };
    let valid = request.validate(Layout::of_case(&case), &Limits::UNBOUNDED).unwrap();
    let options = FieldOptions::for_harmonics(20, config.blades());
    let report = flyover("id", "quad_forward", &config, options, &valid, &|_, _| {}).unwrap();
    let o = report.optimisation.as_ref().unwrap();
    let area = report.area.as_ref().unwrap();
    println!(
        "area mean SEL: unsynchronised {:.2}, best constant {:.2} ({:?} deg), scheduled {:.2} dB(A); {} evaluations",
        o.unsynchronised_mean_sel_db,
        o.constant_mean_sel_db,
        o.constant_phases_deg,
        o.scheduled_mean_sel_db,
        o.evaluations
    );
    assert!(o.scheduled_mean_sel_db < o.constant_mean_sel_db - 0.01);
    assert!(o.constant_mean_sel_db < o.unsynchronised_mean_sel_db);
    // the search's value is the report's, recomputed microphone by microphone (1e-9 dB)
    assert!(
        (area.mean_sel_db - o.scheduled_mean_sel_db).abs() < 1e-9,
        "{} vs {}",
        area.mean_sel_db,
        o.scheduled_mean_sel_db
    );
    let constant_area: f64 = {
        let mics: Vec<_> = o
            .constant_points
            .iter()
            .filter(|p| (p.x_m - 300.0).powi(2) + p.y_m.powi(2) <= 100.0f64.powi(2) * (1.0 + 1e-12))
            .collect();
        mics.iter().map(|p| p.sel_db).sum::<f64>() / mics.len() as f64
    };
    assert!((constant_area - o.constant_mean_sel_db).abs() < 1e-9);
    // equal segments at one phase vector are the constant phases
    let field = FlyoverField::build(&config, valid.geometry, options, true, &|_, _| {}).unwrap();
    let phases: Vec<f64> = o.constant_phases_deg.iter().map(|d| d.to_radians()).collect();
    let one = field.metrics(&PhaseSchedule::constant(phases.clone())).unwrap();
    let three = field.metrics(&PhaseSchedule::equal(3, valid.geometry.length_m, phases)).unwrap();
    assert_eq!(one, three);
}

#[test]
fn listen_writes_the_harmonics_it_computed() {
    // hexa in forward flight, an observer moving with it 100 m below and 50 m to starboard: the
    // WAV is RIFF/WAVE 16-bit PCM mono at 44.1 kHz, 2 s long; its spectrum (one-bin DFT at each
    // BPF harmonic over the whole record, Hann window, samples × the reported Pa per full scale)
    // equals the computed harmonics within 0.1 dB, all 20 of them (the quietest 68 dB below the
    // BPF).
    let dir = std::env::temp_dir().join(format!("rotorphase-listen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let wav = dir.join("hexa.wav");
    let out = Command::new(BIN)
        .args(["listen", "hexa_forward", "--phases", "0,-18,-57,54,-43,58", "--observer", "0,-50,-100"])
        .args(["--seconds", "2", "--json", "--out", wav.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let scale = summary["files"][0]["pa_per_full_scale"].as_f64().unwrap();
    let bytes = std::fs::read(&wav).unwrap();
    assert_eq!(&bytes[0..4], b"RIFF");
    assert_eq!(&bytes[8..12], b"WAVE");
    let mut reader = hound::WavReader::open(&wav).unwrap();
    let spec = reader.spec();
    assert_eq!((spec.channels, spec.sample_rate, spec.bits_per_sample), (1, 44_100, 16));
    assert_eq!(spec.sample_format, hound::SampleFormat::Int);
    let samples: Vec<f64> = reader.samples::<i16>().map(|s| s.unwrap() as f64 * scale / 32767.0).collect();
    assert_eq!(samples.len(), 88_200);
    assert!(dir.join("hexa-unsynchronised.wav").exists() && dir.join("hexa.svg").exists());
    let n = samples.len() as f64;
    let window: Vec<f64> =
        (0..samples.len()).map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n).cos()).collect();
    let tones = summary["tones"].as_array().unwrap();
    let mut worst = 0.0f64;
    for t in tones {
        let (f, expected) = (t["frequency_hz"].as_f64().unwrap(), t["spl_db"].as_f64().unwrap());

        let bin: Complex64 = samples
            .iter()
            .zip(&window)
            .enumerate()
            .map(|(i, (p, w))| Complex64::from_polar(p * w, -std::f64::consts::TAU * f * i as f64 / 44_100.0))
            .sum();
        let amplitude = 2.0 * bin.norm() / window.iter().sum::<f64>();
        let level = 10.0 * (0.5 * amplitude * amplitude / 4e-10).log10();
        worst = worst.max((level - expected).abs());
        assert!((level - expected).abs() < 0.1, "{f:.1} Hz: WAV {level:.3} dB, computed {expected:.3} dB");
    }
    assert_eq!(tones.len(), 20);
    println!("WAV against the computed harmonics: worst {worst:.4} dB over 20 harmonics");
    std::fs::remove_dir_all(&dir).ok();
}
