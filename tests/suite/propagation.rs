//! Propagation against independent references (tests/data/iso9613_1, faddeeva and ground, each
//! with a README giving provenance and the script that made it): ISO 9613-1 absorption from
//! python-acoustics, the Faddeeva function from scipy's `wofz`, and ground impedances and
//! spherical-wave reflection coefficients from the published formulas as written in that script.

use rotorphase::acoustics::propagation::{Absorption, Ground, ImpedanceModel, faddeeva};
use rustfft::num_complex::Complex64;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");

/// Rows of a CSV file under tests/data, header dropped, split on commas.
fn rows(name: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(format!("{DATA}/{name}")).unwrap_or_else(|e| panic!("{name}: {e}"));
    text.lines().skip(1).filter(|l| !l.is_empty()).map(|l| l.split(',').map(str::to_string).collect()).collect()
}

fn number(s: &str) -> f64 {
    s.parse().unwrap_or_else(|e| panic!("{s:?}: {e}"))
}

fn model(name: &str) -> ImpedanceModel {
    match name {
        "delany-bazley" => ImpedanceModel::DelanyBazley,
        "miki" => ImpedanceModel::Miki,
        other => panic!("unknown model {other}"),
    }
}

/// Every row of the 1440-row table (50 Hz–10 kHz, 0–30 °C, 10–100 % RH, 80–101.325 kPa) within
/// 0.5 % (the acceptance asked for); both codes write the same equations, so the measured worst
/// case is at rounding level.
#[test]
fn absorption_matches_python_acoustics() {
    let table = rows("iso9613_1/reference.csv");
    assert_eq!(table.len(), 1440);
    let mut worst = 0.0_f64;
    for r in &table {
        let a = Absorption {
            temperature_c: number(&r[0]),
            relative_humidity_pct: number(&r[1]),
            pressure_kpa: number(&r[2]),
        };
        a.validate().unwrap();
        let expected = number(&r[4]);
        let got = 1e3 * a.coefficient_db_per_m(number(&r[3]));
        let error = (got - expected).abs() / expected;
        assert!(error < 5e-3, "{r:?}: {got} dB/km");
        worst = worst.max(error);
    }
    // The table has 10 significant digits; an error above 1e-8 would mean a different formula.
    assert!(worst < 1e-8, "worst relative error {worst:e}");
    println!("ISO 9613-1: worst relative error {worst:e}");
}

/// 327 points, |z| from 0.01 to 100 in all four quadrants, within 1e-11 relative (measured worst
/// about 5e-13, at |z| = 100 in the lower half-plane, from rounding in e^{−z²}).
#[test]
fn faddeeva_matches_scipy_wofz() {
    let table = rows("faddeeva/reference.csv");
    assert_eq!(table.len(), 327);
    // Worst relative error in the upper and in the lower half-plane.
    let mut worst = [0.0_f64; 2];
    for r in &table {
        let v: Vec<f64> = r.iter().map(|s| number(s)).collect();
        let (z, expected) = (Complex64::new(v[0], v[1]), Complex64::new(v[2], v[3]));
        let error = (faddeeva(z) - expected).norm() / expected.norm();
        let half = usize::from(z.im < 0.0);
        worst[half] = worst[half].max(error);
        assert!(error < 1e-11, "w({z}) = {} vs {expected}: {error:e}", faddeeva(z));
    }
    println!("faddeeva: worst relative error {:e} for Im z >= 0, {:e} below", worst[0], worst[1]);
}

/// Delany–Bazley and Miki at 4 frequencies × 4 flow resistivities, within 1e-12 relative.
#[test]
fn impedance_matches_the_published_formulas() {
    let table = rows("ground/impedance.csv");
    assert_eq!(table.len(), 32);
    let mut worst = 0.0_f64;
    for r in &table {
        let g = Ground { height_m: 0.0, flow_resistivity_kpa_s_m2: Some(number(&r[2])), model: model(&r[0]) };
        let expected = Complex64::new(number(&r[3]), number(&r[4]));
        let z = g.normalised_impedance(number(&r[1])).unwrap();
        let error = (z - expected).norm() / expected.norm();
        assert!(error < 1e-12, "{r:?}: {z}");
        worst = worst.max(error);
    }
    println!("impedance: worst relative error {worst:e}");
}

/// Q at 180 geometries (grazing to normal incidence, r₂ from 5 to 300 m, 100 Hz–2 kHz), within
/// 1e-10 relative: the script evaluates the same formulas in the e^{−iωt} convention with scipy's
/// `wofz`, so this checks the convention change as much as the arithmetic.
#[test]
fn spherical_reflection_matches_the_conjugated_published_form() {
    let table = rows("ground/spherical.csv");
    assert_eq!(table.len(), 180);
    let mut worst = 0.0_f64;
    for r in &table {
        let g = Ground { height_m: 0.0, flow_resistivity_kpa_s_m2: Some(number(&r[2])), model: model(&r[0]) };
        let expected = Complex64::new(number(&r[6]), number(&r[7]));
        let q = g.spherical_reflection(number(&r[1]), number(&r[3]), number(&r[4]), number(&r[5]).to_radians());
        let error = (q - expected).norm() / expected.norm();
        assert!(error < 1e-10, "{r:?}: {q}");
        worst = worst.max(error);
    }
    println!("spherical reflection: worst relative error {worst:e}");
}
