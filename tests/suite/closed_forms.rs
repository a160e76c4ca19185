//! Analytic rung: far-field closed forms of tests/data/README.md (Gutin loading, compact
//! thickness, Garrick-triangle forward flight, two-rotor phase law) and the reception time.

use crate::util::{C, RHO, RING, fixed, order_rms, polar_point, problem, relative_error, solve_one};
use nalgebra::Vector3;
use rotorphase::acoustics::Observer;
use std::f64::consts::PI;

/// Bessel function of the first kind J_n(x), by its integral form with the trapezoidal rule
/// (spectrally accurate for a periodic integrand).
fn bessel_j(n: usize, x: f64) -> f64 {
    let k = 4096;
    (0..k).map(|i| (n as f64 * (PI * i as f64 / k as f64) - x * (PI * i as f64 / k as f64).sin()).cos()).sum::<f64>()
        / k as f64
        - 0.5 * ((0.0f64).cos() - (n as f64 * PI - x * PI.sin()).cos()) / k as f64
}

/// Far-field rms loading and thickness of BPF harmonic m of the ring in hover (Gutin / compact).
fn gutin(m: usize, r: f64, theta_deg: f64) -> (f64, f64) {
    let (b, omega, re) = (RING.blades as f64, RING.omega(), RING.radius_m);
    let mb = m as f64 * b;
    let theta = theta_deg.to_radians();
    let j = bessel_j(m * RING.blades, mb * omega * re * theta.sin() / C);
    let loading = mb * omega / (2.0 * 2f64.sqrt() * PI * C * r)
        * (-RING.thrust_n * theta.cos() + RING.torque_nm * C / (omega * re * re)).abs()
        * j.abs();
    let thickness = RHO * b * RING.volume_m3 * (mb * omega).powi(2) * j.abs() / (2.0 * 2f64.sqrt() * PI * r);
    (loading, thickness)
}

#[test]
fn bessel_function_reference_values() {
    // Abramowitz & Stegun table 9.1 / 9.4.
    assert!((bessel_j(0, 1.0) - 0.765_197_686_6).abs() < 1e-9);
    assert!((bessel_j(2, 3.0) - 0.486_091_260_6).abs() < 1e-9);
    assert!((bessel_j(4, 5.0) - 0.391_232_360_4).abs() < 1e-9);
}

/// Hover, r = 300 m: the table of tests/data/README.md, and the closed forms for m = 1..3 at
/// every tabulated angle; relative error < 1e-3 (the README: a correct compact F1A gets < 1e-4).
#[test]
fn gutin_loading_and_compact_thickness_in_hover() {
    let table = [
        (30.0, 1, 0.029803, 0.0009469),
        (60.0, 1, 0.04183, 0.0026539),
        (90.0, 1, 0.019496, 0.0034187),
        (90.0, 2, 0.017177, 0.0060242),
        (120.0, 1, 0.072098, 0.0026539),
        (150.0, 3, 0.0022528, 0.00015761),
    ];
    let angles = [30.0, 60.0, 90.0, 120.0, 150.0];
    let observers = angles.iter().map(|&t| fixed(polar_point(300.0, t))).collect();
    let signals = rotorphase::acoustics::solve(&problem(vec![RING.hovering()], observers, 360, None)).unwrap();
    let mut worst = 0.0f64;
    for (theta, m, loading, thickness) in table {
        let s = &signals[angles.iter().position(|&a| a == theta).unwrap()];
        let (th, lo, _) = order_rms(s, m * RING.blades);
        worst = worst.max(relative_error(lo, loading)).max(relative_error(th, thickness));
        assert!(relative_error(lo, loading) < 1e-3, "θ {theta} m {m}: loading {lo} vs {loading}");
        assert!(relative_error(th, thickness) < 1e-3, "θ {theta} m {m}: thickness {th} vs {thickness}");
    }
    for (s, &theta) in signals.iter().zip(&angles) {
        for m in 1..=3 {
            let (lo_exact, th_exact) = gutin(m, 300.0, theta);
            let (th, lo, _) = order_rms(s, m * RING.blades);
            worst = worst.max(relative_error(lo, lo_exact)).max(relative_error(th, th_exact));
            assert!(relative_error(lo, lo_exact) < 1e-3, "θ {theta} m {m}: loading {lo} vs {lo_exact}");
            assert!(relative_error(th, th_exact) < 1e-3, "θ {theta} m {m}: thickness {th} vs {th_exact}");
        }
    }
    println!("hover closed forms at 300 m: worst relative error {worst:.2e}");
}

/// In hover thickness and loading harmonics are in quadrature in the far field (README): the
/// departure, cos of their phase difference, is a near-field effect and falls like 1/r.
#[test]
fn thickness_and_loading_in_quadrature_in_the_far_field() {
    let cos_at = |r: f64| {
        let s = solve_one(&problem(vec![RING.hovering()], vec![fixed(polar_point(r, 60.0))], 360, None));
        let h = s.harmonics.unwrap();
        let (t, l) = (h.thickness.coefficients[1], h.loading.coefficients[1]);
        (t * l.conj()).re / (t.norm() * l.norm())
    };
    let (near, far) = (cos_at(3_000.0), cos_at(30_000.0));
    assert!(far.abs() < 2e-4, "cos at 30 km {far}");
    assert!((near / far - 10.0).abs() < 0.1, "1/r decay: {near} at 3 km, {far} at 30 km");
}

/// Garrick triangle: rotor flying along its thrust axis at Mach M, observer moving with it at
/// S = 300 m and flight-fixed polar angle θ from the flight direction; emission-time geometry.
fn garrick(m: usize, mach: f64, theta_deg: f64, s: f64) -> (f64, f64) {
    let (b, omega, re) = (RING.blades as f64, RING.omega(), RING.radius_m);
    let mb = m as f64 * b;
    let th = theta_deg.to_radians();
    let root = (1.0 - mach * mach * th.sin().powi(2)).sqrt();
    let sr = s * (mach * th.cos() + root) / (1.0 - mach * mach);
    let cos_r = th.cos() * root + mach * th.sin().powi(2);
    let sin_r = (1.0 - cos_r * cos_r).sqrt();
    let d = 1.0 - mach * cos_r;
    let j = bessel_j(m * RING.blades, mb * omega * re * sin_r / (C * d));
    let loading = mb * omega / (2.0 * 2f64.sqrt() * PI * C * sr * d)
        * (-RING.thrust_n * cos_r / d + RING.torque_nm * C / (omega * re * re)).abs()
        * j.abs();
    let thickness =
        RHO * b * RING.volume_m3 * (mb * omega).powi(2) * j.abs() / (2.0 * 2f64.sqrt() * PI * sr * d.powi(3));
    (loading, thickness)
}

#[test]
fn garrick_triangle_forward_flight_with_observers_moving_with_the_rotor() {
    let s = 300.0;
    let reference = [(0.2, 45.0, 1, 0.066298, 0.0026707), (0.3, 90.0, 2, 0.03115, 0.0089038)];
    let mut worst = 0.0f64;
    for (mach, theta, m, loading, thickness) in reference {
        let velocity = Vector3::new(0.0, 0.0, mach * C);
        let rotor = RING.rotor(Vector3::z(), Vector3::x(), Vector3::zeros(), velocity);
        let observers: Vec<Observer> = [theta, 30.0, 120.0]
            .iter()
            .map(|&t| Observer { position_m: polar_point(s, t), velocity_m_s: velocity })
            .collect();
        let signals = rotorphase::acoustics::solve(&problem(vec![rotor], observers, 360, None)).unwrap();
        let (th, lo, _) = order_rms(&signals[0], m * RING.blades);
        assert!(relative_error(lo, loading) < 1e-3, "M {mach} θ {theta}: loading {lo} vs {loading}");
        assert!(relative_error(th, thickness) < 1e-3, "M {mach} θ {theta}: thickness {th} vs {thickness}");
        for (signal, t) in signals.iter().zip([theta, 30.0, 120.0]) {
            for order in 1..=3 {
                let (lo_exact, th_exact) = garrick(order, mach, t, s);
                let (th, lo, _) = order_rms(signal, order * RING.blades);
                worst = worst.max(relative_error(lo, lo_exact)).max(relative_error(th, th_exact));
                assert!(relative_error(lo, lo_exact) < 1e-3, "M {mach} θ {t} m {order}: loading {lo} vs {lo_exact}");
                assert!(relative_error(th, th_exact) < 1e-3, "M {mach} θ {t} m {order}: thickness {th} vs {th_exact}");
            }
        }
    }
    println!("forward-flight closed forms at 300 m: worst relative error {worst:.2e}");
}

/// Two identical co-rotating hovering rings at (±1.5, 0, 0) m, rotor 2 advanced by ΔΨ, observer
/// (0, 20, −30) m: |P_sum| = 2|P_single|·|cos(n(ΔΨ − Δφ)/2)|, Δφ = −8.58°; README values 0.7893,
/// 0.4739, 0.1191 Pa (4 digits: tolerance 1e-3 relative) and a null at 81.42°.
#[test]
fn two_rotor_phase_law() {
    let observer = fixed(Vector3::new(0.0, 20.0, -30.0));
    let bpf = RING.blades;
    let pair = |phase_deg: f64| {
        let one = RING.rotor(Vector3::z(), Vector3::x(), Vector3::new(1.5, 0.0, 0.0), Vector3::zeros());
        let mut two = RING.rotor(Vector3::z(), Vector3::x(), Vector3::new(-1.5, 0.0, 0.0), Vector3::zeros());
        two.motion.blade1_azimuth_rad = phase_deg.to_radians();
        order_rms(&solve_one(&problem(vec![one, two], vec![observer], 360, None)), bpf).2
    };
    let single = order_rms(
        &solve_one(&problem(
            vec![RING.rotor(Vector3::z(), Vector3::x(), Vector3::new(1.5, 0.0, 0.0), Vector3::zeros())],
            vec![observer],
            360,
            None,
        )),
        bpf,
    )
    .2;
    let dphi = (20f64.atan2(1.5) - 20f64.atan2(-1.5)).to_degrees();
    assert!((dphi + 8.58).abs() < 5e-3);
    for (phase, expected) in [(0.0, 0.7893), (45.0, 0.4739), (90.0, 0.1191)] {
        let got = pair(phase);
        println!("phase law ΔΨ = {phase}°: BPF rms {got:.5} Pa (README {expected})");
        let law = 2.0 * single * (bpf as f64 * (phase - dphi).to_radians() / 2.0).cos().abs();
        assert!(relative_error(got, law) < 1e-6, "ΔΨ {phase}: {got} vs law {law}");
        assert!(relative_error(got, expected) < 1e-3, "ΔΨ {phase}: {got} vs {expected}");
    }
    assert!(pair(90.0 + dphi) < 1e-6 * single, "null at ΔΨ = 90° + Δφ");
}
