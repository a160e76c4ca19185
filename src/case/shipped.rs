//! The case files shipped in `cases/`, compiled into the binary so every command (and the
//! service) has them wherever it runs.

use super::vehicle::{Case, CaseError};

/// (name, TOML text) of every shipped case.
pub const CASES: [(&str, &str); 16] = [
    ("nasa_single", include_str!("../../cases/nasa_single.toml")),
    ("nasa_counter_0", include_str!("../../cases/nasa_counter_0.toml")),
    ("nasa_counter_90", include_str!("../../cases/nasa_counter_90.toml")),
    ("nasa_co_0", include_str!("../../cases/nasa_co_0.toml")),
    ("nasa_co_45", include_str!("../../cases/nasa_co_45.toml")),
    ("nasa_co_90", include_str!("../../cases/nasa_co_90.toml")),
    ("quad_forward", include_str!("../../cases/quad_forward.toml")),
    ("hexa_forward", include_str!("../../cases/hexa_forward.toml")),
    ("octa_forward", include_str!("../../cases/octa_forward.toml")),
    ("quad_slow", include_str!("../../cases/quad_slow.toml")),
    ("quad_climb", include_str!("../../cases/quad_climb.toml")),
    ("quad_descent", include_str!("../../cases/quad_descent.toml")),
    ("quad_turn", include_str!("../../cases/quad_turn.toml")),
    ("hexa_turn", include_str!("../../cases/hexa_turn.toml")),
    ("ring12_forward", include_str!("../../cases/ring12_forward.toml")),
    ("ring18_forward", include_str!("../../cases/ring18_forward.toml")),
];

/// The shipped case `name`, parsed and validated.
pub fn case(name: &str) -> Option<Result<Case, CaseError>> {
    CASES.iter().find(|(n, _)| *n == name).map(|(n, text)| Case::parse(text, &format!("cases/{n}.toml")))
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_shipped_case_parses() {
        for (name, _) in super::CASES {
            let case = super::case(name).unwrap().unwrap();
            assert_eq!(case.name, name);
        }
    }
}
