//! International Standard Atmosphere (troposphere) with a temperature offset.
//!
//! # Reference
//! ISO 2533:1975; SPEC §2: the offset shifts temperature only, pressure keeps its standard profile.

use serde::{Deserialize, Serialize};

/// Specific gas constant of dry air [J/(kg·K)].
pub const GAS_CONSTANT_J_KG_K: f64 = 287.053;
/// Ratio of specific heats of air [-].
pub const GAMMA: f64 = 1.4;
/// Sea-level standard temperature [K].
pub const SEA_LEVEL_TEMPERATURE_K: f64 = 288.15;
/// Sea-level standard pressure [Pa].
pub const SEA_LEVEL_PRESSURE_PA: f64 = 101_325.0;
/// Tropospheric lapse rate [K/m].
pub const LAPSE_RATE_K_M: f64 = 0.0065;
/// Barometric exponent g/(R·L) of the standard troposphere [-].
const BAROMETRIC_EXPONENT: f64 = 5.25588;
/// Upper edge of the troposphere, where this model stops being valid [m].
pub const TROPOPAUSE_M: f64 = 11_000.0;

/// Thermodynamic state of still air at one altitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Air {
    /// Static temperature, offset included [K].
    pub temperature_k: f64,
    /// Static pressure, the standard profile whatever the offset [Pa].
    pub pressure_pa: f64,
    /// Density ρ = p/(R·T) [kg/m³].
    pub density_kg_m3: f64,
    /// Speed of sound c = √(γ·R·T) [m/s].
    pub speed_of_sound_m_s: f64,
}

/// Why [`isa`] refused an altitude or temperature offset.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AtmosphereError {
    /// The altitude is not finite or lies outside −500 m … [`TROPOPAUSE_M`].
    #[error("altitude {altitude_m} m is outside the troposphere model (-500 m to 11000 m)")]
    AltitudeOutOfRange {
        /// Altitude asked for, above mean sea level [m].
        altitude_m: f64,
    },
    /// The offset is not finite or brings the absolute temperature at that altitude to zero or
    /// below.
    #[error("temperature offset {offset_k} K gives a non-positive absolute temperature")]
    NonPhysicalTemperature {
        /// Temperature offset ΔT asked for [K].
        offset_k: f64,
    },
}

/// ISA air at `altitude_m` above mean sea level with the temperature raised by `offset_k`.
///
/// `T = 288.15 + ΔT − 0.0065·h`, `p = 101325·(1 − 0.0065·h/288.15)^5.25588`, `ρ = p/(R·T)`,
/// `c = √(γ·R·T)`.
pub fn isa(altitude_m: f64, offset_k: f64) -> Result<Air, AtmosphereError> {
    if !altitude_m.is_finite() || !(-500.0..=TROPOPAUSE_M).contains(&altitude_m) {
        return Err(AtmosphereError::AltitudeOutOfRange { altitude_m });
    }
    let temperature_k = SEA_LEVEL_TEMPERATURE_K + offset_k - LAPSE_RATE_K_M * altitude_m;
    if !offset_k.is_finite() || temperature_k <= 0.0 {
        return Err(AtmosphereError::NonPhysicalTemperature { offset_k });
    }
    let pressure_pa =
        SEA_LEVEL_PRESSURE_PA * (1.0 - LAPSE_RATE_K_M * altitude_m / SEA_LEVEL_TEMPERATURE_K).powf(BAROMETRIC_EXPONENT);
    Ok(Air {
        temperature_k,
        pressure_pa,
        density_kg_m3: pressure_pa / (GAS_CONSTANT_J_KG_K * temperature_k),
        speed_of_sound_m_s: (GAMMA * GAS_CONSTANT_J_KG_K * temperature_k).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Check values of SPEC §2, to the digits quoted there.
    #[test]
    fn spec_check_values() {
        let check = |h: f64, dt: f64, rho: f64, c: f64| {
            let air = isa(h, dt).unwrap();
            assert!((air.density_kg_m3 - rho).abs() < 5e-6, "rho {air:?}");
            assert!((air.speed_of_sound_m_s - c).abs() < 5e-4, "c {air:?}");
        };
        check(150.0, 8.0, 1.17473, 344.417);
        check(0.0, 23.0 - 15.0, 1.19191, 344.986);
    }

    #[test]
    fn standard_sea_level() {
        let air = isa(0.0, 0.0).unwrap();
        assert!((air.density_kg_m3 - 1.225).abs() < 1e-3);
        assert!((air.speed_of_sound_m_s - 340.294).abs() < 1e-3);
    }

    #[test]
    fn rejects_out_of_range() {
        assert!(isa(20_000.0, 0.0).is_err());
        assert!(isa(0.0, -400.0).is_err());
        assert!(isa(f64::NAN, 0.0).is_err());
    }
}
