//! Validation (ladder rung 5): the NASA dual-rotor experiment, ΔPWL of the BPF tone through the
//! lower hemisphere at 1.9 m, thesis table 4.5. Acceptance |ΔPWL − experiment| ≤ 0.5 dB per case,
//! fast isolated-rotor model, one geometry calibration for all cases.

use rotorphase::phasing::{FieldCache, FieldOptions};
use rotorphase::validate;

#[test]
fn nasa_delta_pwl_within_half_a_decibel_of_the_experiment() {
    let cases = validate::nasa(
        FieldOptions { bpf_harmonics: 1, samples_per_revolution: 120 },
        &FieldCache::default(),
        &|_, _| {},
    )
    .unwrap();
    assert_eq!(cases.len(), 6);
    for c in &cases {
        println!(
            "NASA {} {:18} ΔΨ {:>5?}: ΔPWL {:+.2} dB (band {:+.2}), experiment {:+.1}, thesis {:+.1}; thrust {:.2} N (experiment {}, thesis {})",
            c.id,
            c.configuration,
            c.phase_deg,
            c.delta_pwl_db,
            c.band_delta_pwl_db,
            c.experiment_delta_pwl_db,
            c.thesis_delta_pwl_db,
            c.thrust_n,
            c.experiment_thrust_n,
            c.thesis_thrust_n
        );
        assert!((c.delta_pwl_db - c.experiment_delta_pwl_db).abs() <= 0.5, "case {}", c.id);
        assert_eq!(c.polar_0_deg.len(), 32);
        assert_eq!(c.polar_minus_45_deg.len(), 32);
    }
}
