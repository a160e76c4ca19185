//! Rotor-model acceptance and invariants (issue 3), through the public API.

use rotorphase::aero::{AeroError, Bemt, BemtOptions, BladeLoads, OperatingPoint, RotorModel, SkewModel};
use rotorphase::atmosphere::isa;
use rotorphase::case::vehicle::{Case, CaseKind};
use rotorphase::geometry::{Rotation, Rotor};
use rotorphase::trim::{TrimOptions, collective_for_thrust};

pub fn case(name: &str) -> Case {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("cases/{name}.toml"));
    Case::load(&path).unwrap()
}

/// The manned rotor of the vehicle cases and its forward-flight operating point at attitude Θ.
fn manned(theta_deg: f64) -> (Rotor, OperatingPoint) {
    let c = case("hexa_forward");
    let CaseKind::Vehicle { flight, .. } = c.kind else { unreachable!() };
    (c.rotor, flight.operating_point(theta_deg.to_radians()))
}

/// One CF125 stand-in rotor, 5100 rpm, sea level 23 °C, after the pitch-offset calibration:
/// 4.9 N ± 5 % (thesis table 4.4, case a, measured).
#[test]
fn cf125_thrust_after_calibration() {
    let c = case("nasa_single");
    let loads = Bemt::default().solve(&c.rotor, &OperatingPoint::hover(c.air)).unwrap();
    let t = loads.hub.thrust_n;
    assert!((t - 4.9).abs() <= 0.05 * 4.9, "thrust {t} N");
}

/// Manned rotor in hover at 735.75 N (tip speed 121 m/s, 150 m ISA + 8 K): θ₀ = 3.5° ± 1.0°
/// (thesis §3.2.1).
#[test]
fn manned_hover_collective() {
    let c = case("quad_forward");
    let op = OperatingPoint::hover(c.air);
    let (theta, loads) =
        collective_for_thrust(&Bemt::default(), &c.rotor, &op, 735.75, &TrimOptions::default()).unwrap();
    assert!((loads.hub.thrust_n - 735.75).abs() < 0.1);
    let deg = theta.to_degrees();
    assert!((deg - 3.5).abs() <= 1.0, "hover collective {deg}°");
}

fn peak(loads: &BladeLoads) -> (f64, f64) {
    let mut best = (f64::MIN, 0.0);
    for (j, row) in loads.thrust_per_span_n_m.iter().enumerate() {
        for v in row {
            if *v > best.0 {
                best = (*v, loads.azimuth_deg[j]);
            }
        }
    }
    best
}

/// Rigid ccw blade in the thesis' forward flight (Θ = −12.1°, θ₀ = 2.5°): the peak sectional normal
/// load lies at azimuth 250°–310° (SPEC §4: near 280–290°, advancing side at 270°).
#[test]
fn forward_flight_peak_on_advancing_side() {
    let (rotor, op) = manned(-12.1);
    let loads = Bemt::default().solve(&rotor.with_collective(2.5f64.to_radians()), &op).unwrap();
    let (_, az) = peak(&loads);
    assert!((250.0..=310.0).contains(&az), "peak at {az}°");
}

/// A cw rotor is the exact mirror image of the ccw one about the x–z plane: a direct cw solve equals
/// the mirrored ccw solve to rounding (relative 1e-9 of the largest load), for both skew models.
#[test]
fn cw_is_mirror_of_ccw() {
    for skew in [SkewModel::PittPeters, SkewModel::Drees] {
        check_mirror(Bemt { options: BemtOptions { skew, ..BemtOptions::default() } });
    }
}

fn check_mirror(model: Bemt) {
    let (rotor, op) = manned(-9.3);
    let rotor = rotor.with_collective(1.5f64.to_radians());
    let ccw = model.solve(&rotor.with_rotation(Rotation::Ccw), &op).unwrap();
    let cw = model.solve(&rotor.with_rotation(Rotation::Cw), &op).unwrap();
    let mirrored = ccw.mirrored();
    let scale = peak(&ccw).0;
    for (a, b) in
        [(&cw.thrust_per_span_n_m, &mirrored.thrust_per_span_n_m), (&cw.drag_per_span_n_m, &mirrored.drag_per_span_n_m)]
    {
        for (ra, rb) in a.iter().zip(b) {
            for (x, y) in ra.iter().zip(rb) {
                assert!((x - y).abs() <= 1e-9 * scale, "{x} vs {y}");
            }
        }
    }
    let (h, m) = (cw.hub, mirrored.hub);
    for (x, y) in [
        (h.thrust_n, m.thrust_n),
        (h.h_force_n, m.h_force_n),
        (h.y_force_n, m.y_force_n),
        (h.torque_nm, m.torque_nm),
        (h.roll_moment_nm, m.roll_moment_nm),
        (h.pitch_moment_nm, m.pitch_moment_nm),
    ] {
        assert!((x - y).abs() <= 1e-9 * h.thrust_n.abs(), "{x} vs {y}");
    }
    // The mirror really changes something: the side force and roll moment flip sign.
    assert!(ccw.hub.roll_moment_nm.abs() > 10.0);
    assert!((cw.hub.roll_moment_nm + ccw.hub.roll_moment_nm).abs() < 1e-9 * h.thrust_n);
}

/// The stored tables integrate back to the hub thrust (1e-9 relative), carry 0.6851·(t/c)·c² areas
/// and a uniform 360° azimuth grid.
#[test]
fn blade_loads_contract() {
    let (rotor, op) = manned(-12.1);
    let loads = Bemt::default().solve(&rotor.with_collective(0.04), &op).unwrap();
    let n = loads.azimuth_deg.len();
    assert_eq!(n, 180);
    assert_eq!(loads.section_radius_m.len(), 20);
    for (j, a) in loads.azimuth_deg.iter().enumerate() {
        assert!((a - 360.0 * j as f64 / n as f64).abs() < 1e-9);
    }
    let mean_blade: f64 = loads.blade_thrust_n().iter().sum::<f64>() / n as f64;
    let rotor_thrust = mean_blade * loads.blade_count as f64;
    assert!((rotor_thrust / loads.hub.thrust_n - 1.0).abs() < 1e-9);
    let span: f64 = loads.section_span_m.iter().sum();
    assert!((span - 0.7 * 1.1).abs() < 1e-12, "span {span}");
    for (r, (a, c)) in loads.section_radius_m.iter().zip(loads.section_area_m2.iter().zip(&loads.section_chord_m)) {
        let t = rotor.blade.section(r / 1.1).thickness_ratio;
        assert!((a - 0.6851 * t * c * c).abs() < 1e-15);
    }
}

/// Hover is axisymmetric: every azimuth carries the same loads (1e-9 relative).
#[test]
fn hover_is_axisymmetric() {
    let c = case("nasa_single");
    let loads = Bemt::default().solve(&c.rotor, &OperatingPoint::hover(c.air)).unwrap();
    let first = &loads.thrust_per_span_n_m[0];
    let scale = first.iter().cloned().fold(0.0, f64::max);
    for row in &loads.thrust_per_span_n_m {
        for (a, b) in row.iter().zip(first) {
            assert!((a - b).abs() <= 1e-9 * scale);
        }
    }
    assert!(loads.hub.roll_moment_nm.abs() < 1e-9 && loads.hub.h_force_n.abs() < 1e-9);
}

/// Hover figure of merit T·√(T/2ρA)/P lies in 0.5–0.8, the range of real small and full-scale
/// rotors (Leishman, Principles of Helicopter Aerodynamics, §2.9).
#[test]
fn hover_figure_of_merit() {
    for name in ["nasa_single", "quad_forward"] {
        let c = case(name);
        let op = OperatingPoint::hover(c.air);
        let rotor = if name == "quad_forward" { c.rotor.with_collective(3.5f64.to_radians()) } else { c.rotor.clone() };
        let l = Bemt::default().solve(&rotor, &op).unwrap().hub;
        let ideal = l.thrust_n * (l.thrust_n / (2.0 * c.air.density_kg_m3 * rotor.disc_area_m2())).sqrt();
        let fm = ideal / l.power_w;
        assert!((0.5..=0.8).contains(&fm), "{name}: FM {fm}");
    }
}

/// Resolution: doubling sections and azimuth steps changes forward-flight thrust by < 1 %.
#[test]
fn resolution_converged() {
    let (rotor, op) = manned(-12.1);
    let rotor = rotor.with_collective(2.5f64.to_radians());
    let coarse = Bemt::default().solve(&rotor, &op).unwrap().hub.thrust_n;
    let fine = Bemt { options: BemtOptions { sections: 40, azimuth_steps: 360, ..BemtOptions::default() } }
        .solve(&rotor, &op)
        .unwrap()
        .hub
        .thrust_n;
    assert!((coarse / fine - 1.0).abs() < 0.01, "{coarse} vs {fine}");
}

/// Unusable inputs are typed errors, never panics or NaN loads.
#[test]
fn bad_operating_points_are_errors() {
    let (rotor, mut op) = manned(0.0);
    op.hub_velocity_m_s.x = f64::NAN;
    assert!(matches!(Bemt::default().solve(&rotor, &op), Err(AeroError::OperatingPoint { .. })));
    let op = OperatingPoint::hover(isa(0.0, 0.0).unwrap());
    let odd = Bemt { options: BemtOptions { azimuth_steps: 181, ..BemtOptions::default() } };
    assert!(matches!(odd.solve(&rotor, &op), Err(AeroError::Options { .. })));
}

/// Every element stays bounded at extreme collective (stall everywhere): finite loads and a stall
/// warning.
#[test]
fn deep_stall_is_bounded_and_reported() {
    let (rotor, op) = manned(-12.1);
    let loads = Bemt::default().solve(&rotor.with_collective(45f64.to_radians()), &op).unwrap();
    assert!(loads.thrust_per_span_n_m.iter().flatten().all(|v| v.is_finite()));
    assert!(loads.warnings.iter().any(|w| matches!(w, rotorphase::aero::AeroWarning::Stall { .. })));
}
