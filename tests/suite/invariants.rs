//! Numerical properties of the solver: convergence order in the source time step, invariance
//! under a rigid motion of the whole scene, consistency of tabulated and constant loads, and the
//! errors for unphysical requests.

use crate::util::{RING, fixed, polar_point, problem, solve_one};
use nalgebra::{Rotation3, Vector3};
use rotorphase::acoustics::{AcousticsError, CompactRotor, Observer, ObserverTime, SectionLoads, solve};
use std::f64::consts::TAU;

/// The ring in forward flight (edgewise, 30 m/s along +x) with loads that vary around the azimuth,
/// observed by points moving with it.
fn edgewise() -> (CompactRotor, Vec<Observer>) {
    let velocity = Vector3::new(30.0, 0.0, 0.0);
    let mut rotor = RING.rotor(Vector3::z(), Vector3::x(), Vector3::zeros(), velocity);
    let SectionLoads::Constant { thrust_per_span_n_m: t, drag_per_span_n_m: d } = rotor.loads.clone() else {
        unreachable!()
    };
    let azimuths: Vec<f64> = (0..24).map(|i| TAU * i as f64 / 24.0).collect();
    rotor.loads = SectionLoads::Tabulated {
        thrust_per_span_n_m: azimuths
            .iter()
            .map(|a| vec![t[0] * (1.0 + 0.3 * (a - 1.2).cos() + 0.1 * (2.0 * a).sin())])
            .collect(),
        drag_per_span_n_m: azimuths.iter().map(|a| vec![d[0] * (1.0 + 0.2 * a.sin())]).collect(),
        azimuth_rad: azimuths,
    };
    let observers = [polar_point(20.0, 120.0), Vector3::new(-5.0, 12.0, -3.0), Vector3::new(3.0, -2.0, 1.5)]
        .into_iter()
        .map(|p| Observer { position_m: p, velocity_m_s: velocity })
        .collect();
    (rotor, observers)
}

/// Largest |a − b|; panics on a non-finite value (f64::max would hide a NaN).
fn max_abs_difference(a: &[f64], b: &[f64]) -> f64 {
    assert!(a.iter().chain(b).all(|x| x.is_finite()), "non-finite pressure");
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn peak_to_peak(a: &[f64]) -> f64 {
    a.iter().copied().fold(f64::NEG_INFINITY, f64::max) - a.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Error in p(t) on a fixed observer grid against a 4096-sample reference falls at least like
/// Δτ² (the requirement) when the source step halves; the measured order is printed.
#[test]
fn source_time_step_converges_at_least_at_second_order() {
    let (rotor, observers) = edgewise();
    let start = solve(&problem(vec![rotor.clone()], observers.clone(), 64, None)).unwrap()[0].time_s[0] + 0.01;
    let window = Some(ObserverTime { start_s: start, duration_s: rotor.motion.period_s(), samples: 200 });
    let run = |n| solve(&problem(vec![rotor.clone()], observers.clone(), n, window)).unwrap();
    let reference = run(4096);
    let error = |n| {
        run(n)
            .iter()
            .zip(&reference)
            .map(|(s, r)| max_abs_difference(&s.total_pa, &r.total_pa) / peak_to_peak(&r.total_pa))
            .fold(0.0, f64::max)
    };
    let errors: Vec<f64> = [32, 64, 128].into_iter().map(error).collect();
    let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    println!("source-step convergence: errors {errors:?}, observed orders {orders:.2?}");
    assert!(orders.iter().all(|&p| p >= 2.0), "orders {orders:?}");
}

/// Rotating and translating the whole scene (axes, hub, velocity, observers) leaves p(t)
/// unchanged to rounding (1e-9 of the peak-to-peak).
#[test]
fn rigid_motion_of_the_scene_leaves_the_signal_unchanged() {
    let (rotor, observers) = edgewise();
    let q = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(0.3, -1.0, 0.5)), 1.1);
    let shift = Vector3::new(120.0, -40.0, 7.0);
    let mut moved = rotor.clone();
    moved.motion.axis = q * rotor.motion.axis;
    moved.motion.azimuth_zero = q * rotor.motion.azimuth_zero;
    moved.motion.hub_m = q * rotor.motion.hub_m + shift;
    moved.motion.velocity_m_s = q * rotor.motion.velocity_m_s;
    let moved_observers: Vec<Observer> = observers
        .iter()
        .map(|o| Observer { position_m: q * o.position_m + shift, velocity_m_s: q * o.velocity_m_s })
        .collect();
    let a = solve(&problem(vec![rotor], observers, 180, None)).unwrap();
    let b = solve(&problem(vec![moved], moved_observers, 180, None)).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!(max_abs_difference(&x.time_s, &y.time_s) < 1e-12);
        assert!(max_abs_difference(&x.total_pa, &y.total_pa) < 1e-9 * peak_to_peak(&x.total_pa));
    }
}

/// A table of equal loads at every azimuth is the constant-load case (to 1e-12 relative).
#[test]
fn tabulated_constant_loads_equal_constant_loads() {
    let rotor = RING.hovering();
    let SectionLoads::Constant { thrust_per_span_n_m: t, drag_per_span_n_m: d } = rotor.loads.clone() else {
        unreachable!()
    };
    let azimuths: Vec<f64> = [0.0, 0.7, 2.0, 3.5, 5.9].to_vec();
    let mut tabulated = rotor.clone();
    tabulated.loads = SectionLoads::Tabulated {
        thrust_per_span_n_m: vec![t.clone(); azimuths.len()],
        drag_per_span_n_m: vec![d.clone(); azimuths.len()],
        azimuth_rad: azimuths,
    };
    let observer = vec![fixed(polar_point(40.0, 110.0))];
    let a = solve_one(&problem(vec![rotor], observer.clone(), 128, None));
    let b = solve_one(&problem(vec![tabulated], observer, 128, None));
    assert!(max_abs_difference(&a.total_pa, &b.total_pa) < 1e-12 * peak_to_peak(&a.total_pa));
}

/// A periodic signal's spectrum comes from exactly one revolution even when the requested window
/// is longer; the window repeats the signal with the period.
#[test]
fn long_windows_of_periodic_signals() {
    let rotor = RING.hovering();
    let period = rotor.motion.period_s();
    let observer = vec![fixed(polar_point(30.0, 100.0))];
    let one = solve_one(&problem(vec![rotor.clone()], observer.clone(), 256, None));
    let long = ObserverTime { start_s: one.time_s[0], duration_s: 2.5 * period, samples: 640 };
    let two = solve_one(&problem(vec![rotor], observer, 256, Some(long)));
    let (h1, h2) = (one.harmonics.unwrap(), two.harmonics.unwrap());
    assert!((h1.total.amplitude_pa(2) - h2.total.amplitude_pa(2)).abs() < 1e-12 * h1.total.amplitude_pa(2));
    assert!(max_abs_difference(&two.total_pa[0..256], &two.total_pa[256..512]) < 1e-12 * peak_to_peak(&two.total_pa));
}

/// The default window starts once every element's signal has arrived and lasts one revolution.
#[test]
fn default_window_is_one_revolution_after_first_arrival() {
    let rotor = RING.hovering();
    let r = 50.0;
    let s = solve_one(&problem(vec![rotor.clone()], vec![fixed(polar_point(r, 90.0))], 100, None));
    assert_eq!(s.time_s.len(), 100);
    // Blade 1 starts on +x, blade 2 on −x: the farther one arrives last.
    let last_arrival = (r * r + RING.radius_m * RING.radius_m).sqrt().max(r + RING.radius_m) / crate::util::C;
    assert!((s.time_s[0] - last_arrival).abs() < 1e-12);
    assert!((s.time_s[1] - s.time_s[0] - rotor.motion.period_s() / 100.0).abs() < 1e-15);
}

#[test]
fn supersonic_element_is_an_error_naming_it() {
    let mut rotor = RING.hovering();
    rotor.motion.omega_rad_s = 1.2 * crate::util::C / RING.radius_m;
    let err =
        solve(&problem(vec![rotor], vec![fixed(polar_point(30.0, 90.0)), fixed(polar_point(30.0, 90.0))], 64, None))
            .unwrap_err();
    assert!(matches!(err, AcousticsError::SupersonicSource { observer: 0, rotor: 0, section: 0, .. }), "{err}");
    assert!(err.to_string().contains("observer 0"), "{err}");
}

#[test]
fn observer_on_a_source_is_an_error() {
    let rotor = RING.hovering();
    let on_blade = Vector3::new(RING.radius_m, 0.0, 0.0);
    let err =
        solve(&problem(vec![rotor], vec![fixed(polar_point(30.0, 90.0)), fixed(on_blade)], 64, None)).unwrap_err();
    assert!(matches!(err, AcousticsError::ObserverOnSource { observer: 1, blade: 0, .. }), "{err}");
}

/// A cw rotor is the mirror image of a ccw one about the x–z plane: mirrored blade azimuth, load
/// table and observers give the same p(t) (to 1e-9 of the peak-to-peak).
#[test]
fn clockwise_rotor_is_the_mirror_image_of_the_counter_clockwise_one() {
    let (rotor, observers) = edgewise();
    let mirror = |v: Vector3<f64>| Vector3::new(v.x, -v.y, v.z);
    let mut cw = rotor.clone();
    cw.motion.rotation = rotorphase::acoustics::Rotation::Cw;
    cw.motion.blade1_azimuth_rad = -rotor.motion.blade1_azimuth_rad;
    // L_cw(ψ) = L_ccw(−ψ): the knots mirror to −ψ, re-sorted into [0, 2π).
    if let SectionLoads::Tabulated { azimuth_rad, thrust_per_span_n_m, drag_per_span_n_m } = &mut cw.loads {
        let mut rows: Vec<(f64, Vec<f64>, Vec<f64>)> = azimuth_rad
            .iter()
            .zip(thrust_per_span_n_m.iter())
            .zip(drag_per_span_n_m.iter())
            .map(|((a, t), d)| ((TAU - a) % TAU, t.clone(), d.clone()))
            .collect();
        rows.sort_by(|x, y| x.0.total_cmp(&y.0));
        *azimuth_rad = rows.iter().map(|r| r.0).collect();
        *thrust_per_span_n_m = rows.iter().map(|r| r.1.clone()).collect();
        *drag_per_span_n_m = rows.iter().map(|r| r.2.clone()).collect();
    }
    let mirrored: Vec<Observer> = observers
        .iter()
        .map(|o| Observer { position_m: mirror(o.position_m), velocity_m_s: mirror(o.velocity_m_s) })
        .collect();
    let a = solve(&problem(vec![rotor], observers, 180, None)).unwrap();
    let b = solve(&problem(vec![cw], mirrored, 180, None)).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!(max_abs_difference(&x.total_pa, &y.total_pa) < 1e-9 * peak_to_peak(&x.total_pa));
    }
}
