//! Calibration of the trim constants against thesis table 5.1 (docs/validation.md, rotor model and trim).
//!
//! `cargo run --release --example calibrate_trim` evaluates the constants in the shipped case
//! files; `-- --search` also runs a compass search from them. Fitted: the four drag constants and
//! the wake far-downwash factor κ, one set for quad and hexa (the octa is reported). Cost: squared
//! deviations normalised by the acceptance tolerances (Θ / 1° weighted ×10, θ₀ per rotor / 0.5°,
//! thrust per rotor / 5 %), summed over quad and hexa, plus a steep penalty 100·(|z| − 0.9)² on any
//! normalised deviation z beyond 0.9 so that no figure is traded outside its tolerance. Heights
//! held in a physical box: the centre of gravity between the rotor plane and the fuselage centre of
//! pressure (SPEC §3), rotor plane 0.1–1.0 m above it (the rotors stand above the cabin roof),
//! fuselage centre of pressure 0–1.5 m below it and at most 1.5 m below the rotor plane (a cabin
//! about 1.5–2 m tall under the rotors); κ in 0–2.

use rotorphase::aero::Bemt;
use rotorphase::case::vehicle::Case;
use std::path::Path;

/// Fitted keys of `[vehicle]`, their search box and initial compass step.
const KEYS: [(&str, f64, f64, f64); 5] = [
    ("fuselage_area_per_rotor_m2", 0.0, 0.5, 0.005),
    ("boom_area_per_length_m", 0.0, 0.5, 0.005),
    ("rotor_plane_height_m", 0.1, 1.0, 0.1),
    ("fuselage_cp_below_cg_m", 0.0, 1.5, 0.1),
    ("wake_far_downwash_factor", 0.0, 2.0, 0.2),
];

/// Deepest fuselage centre of pressure below the rotor plane [m].
const MAX_CP_BELOW_ROTOR_PLANE_M: f64 = 1.5;

struct Target {
    name: &'static str,
    pitch_deg: f64,
    collective_deg: &'static [f64],
    thrust_n: &'static [f64],
}

const TARGETS: [Target; 2] = [
    Target {
        name: "quad_forward",
        pitch_deg: -9.3,
        collective_deg: &[1.0, 2.5, 2.5, 1.0],
        thrust_n: &[742.4, 777.6, 774.0, 743.3],
    },
    Target {
        name: "hexa_forward",
        pitch_deg: -12.1,
        collective_deg: &[2.1, 2.5, 2.9, 2.9, 2.5, 2.1],
        thrust_n: &[751.1, 772.5, 760.8, 761.6, 772.7, 750.9],
    },
];

fn text(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("cases/{name}.toml"))).unwrap()
}

/// The case text with the fitted keys set to `x`.
fn with_constants(text: &str, x: &[f64]) -> String {
    text.lines()
        .map(|line| {
            match KEYS.iter().zip(x).find(|((k, ..), _)| line.split('=').next().is_some_and(|l| l.trim() == *k)) {
                Some(((k, ..), v)) => format!("{k} = {v}"),
                None => line.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn initial(text: &str) -> Vec<f64> {
    KEYS.iter()
        .map(|(k, ..)| {
            let line = text.lines().find(|l| l.split('=').next().is_some_and(|n| n.trim() == *k)).unwrap();
            line.split('=').nth(1).unwrap().trim().parse().unwrap()
        })
        .collect()
}

/// Cost of `x` and, when `print`, the trimmed figures of every vehicle.
fn cost(texts: &[(String, String)], x: &[f64], print: bool) -> f64 {
    let mut total = 0.0;
    for (name, t) in texts {
        let case = Case::parse(&with_constants(t, x), name).unwrap();
        let result = match case.trim(&Bemt { options: case.model }) {
            Ok(r) => r,
            Err(e) => {
                if print {
                    println!("{name}: {e}");
                }
                return f64::INFINITY;
            }
        };
        let s = &result.state;
        let pitch = s.pitch_attitude_rad.to_degrees();
        let collective: Vec<f64> = s.collective_rad.iter().map(|c| c.to_degrees()).collect();
        let thrust: Vec<f64> = s.rotor_loads.iter().map(|l| l.thrust_n).collect();
        if print {
            let f = |v: &[f64], p: usize| v.iter().map(|x| format!("{x:.p$}")).collect::<Vec<_>>().join(", ");
            println!(
                "{name}: Θ {pitch:.2}°, θ₀ [{}]°, T [{}] N, Δv [{}] m/s, {} iterations",
                f(&collective, 2),
                f(&thrust, 1),
                f(&s.interference_inflow_m_s, 3),
                s.iterations
            );
        }
        if let Some(target) = TARGETS.iter().find(|t| t.name == name) {
            let term = |z: f64, weight: f64| weight * z * z + 100.0 * (z.abs() - 0.9).max(0.0).powi(2);
            total += term(pitch - target.pitch_deg, 10.0);
            total += collective.iter().zip(target.collective_deg).map(|(a, b)| term((a - b) / 0.5, 1.0)).sum::<f64>();
            total += thrust.iter().zip(target.thrust_n).map(|(a, b)| term((a / b - 1.0) / 0.05, 1.0)).sum::<f64>();
        }
    }
    total
}

fn main() {
    let search = std::env::args().any(|a| a == "--search");
    let texts: Vec<(String, String)> =
        ["quad_forward", "hexa_forward"].iter().map(|n| (n.to_string(), text(n))).collect();
    let mut x = initial(&texts[0].1);
    let mut best = cost(&texts, &x, false);
    if search {
        let mut step: Vec<f64> = KEYS.iter().map(|k| k.3).collect();
        for _ in 0..4 {
            let mut improved = true;
            while improved {
                improved = false;
                for i in 0..KEYS.len() {
                    for sign in [1.0, -1.0] {
                        let mut y = x.clone();
                        y[i] = (y[i] + sign * step[i]).clamp(KEYS[i].1, KEYS[i].2);
                        if y[2] + y[3] > MAX_CP_BELOW_ROTOR_PLANE_M {
                            continue;
                        }
                        let c = cost(&texts, &y, false);
                        if c < best {
                            (x, best, improved) = (y, c, true);
                        }
                    }
                }
            }
            step.iter_mut().for_each(|s| *s /= 2.0);
        }
    }
    for ((k, ..), v) in KEYS.iter().zip(&x) {
        println!("{k} = {v:.4}");
    }
    println!("cost {best:.3}");
    let mut all = texts.clone();
    all.push(("octa_forward".to_string(), text("octa_forward")));
    cost(&all, &x, true);
}
