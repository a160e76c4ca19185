//! What happens to a tone between source and observer besides spherical spreading: ISO 9613-1
//! atmospheric absorption, and reflection by a flat, locally reacting ground (image source, plane-
//! and spherical-wave reflection coefficients, Delany–Bazley and Miki impedances).
//!
//! Time convention: e^{+iωt}, that of [`super::Harmonics`] (`p(t) = Σ P_n e^{inΩt} + c.c.`). Outdoor
//! acoustics usually publishes its ground formulas for e^{−iωt}; each is conjugated here and says
//! so. In this convention a passive porous ground has Re Z > 0 and Im Z < 0, a reflected tone is
//! `Q·P·e^{−ikr₂}/r₂`, and the boundary-loss factor is F(w) = 1 + i√π·w·w(w) with w(·) the
//! Faddeeva function.

use nalgebra::Vector3;
use rustfft::num_complex::Complex64;
use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;

/// Why a propagation description was refused.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PropagationError {
    /// An [`Absorption`] is outside the range its formulas are written for.
    #[error("invalid atmospheric absorption: {0}")]
    Absorption(String),
    /// A [`Ground`] has a non-finite height or a flow resistivity that is not positive.
    #[error("invalid ground: {0}")]
    Ground(String),
}

/// ISO 9613-1 pure-tone atmospheric absorption.
///
/// # Reference
/// ISO 9613-1:1993, *Acoustics — Attenuation of sound during propagation outdoors — Part 1:
/// Calculation of the absorption of sound by the atmosphere*, equations (3)–(5) and Annex B.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Absorption {
    /// Air temperature [°C], −60 to 60 (ISO 9613-1 quotes ±10 % accuracy from −20 to 50 °C).
    pub temperature_c: f64,
    /// Relative humidity [%], above 0 and at most 100.
    pub relative_humidity_pct: f64,
    /// Ambient pressure [kPa], positive (101.325 at sea level in the standard atmosphere).
    pub pressure_kpa: f64,
}

/// Reference pressure p_r of ISO 9613-1 [kPa].
const REFERENCE_PRESSURE_KPA: f64 = 101.325;
/// Reference temperature T₀ of ISO 9613-1 [K].
const REFERENCE_TEMPERATURE_K: f64 = 293.15;
/// Triple-point isotherm temperature T₀₁ of ISO 9613-1 Annex B [K].
const TRIPLE_POINT_K: f64 = 273.16;

impl Absorption {
    /// Ok when every field is finite, 0 < RH ≤ 100 %, p > 0 and −60 ≤ T ≤ 60 °C.
    pub fn validate(&self) -> Result<(), PropagationError> {
        let bad = |what: String| Err(PropagationError::Absorption(what));
        if !(self.temperature_c.is_finite() && (-60.0..=60.0).contains(&self.temperature_c)) {
            return bad(format!("temperature {} °C is not within -60..=60 °C", self.temperature_c));
        }
        if !(self.relative_humidity_pct > 0.0 && self.relative_humidity_pct <= 100.0) {
            return bad(format!("relative humidity {} % is not within (0, 100] %", self.relative_humidity_pct));
        }
        if !(self.pressure_kpa.is_finite() && self.pressure_kpa > 0.0) {
            return bad(format!("pressure {} kPa is not positive and finite", self.pressure_kpa));
        }
        Ok(())
    }

    /// Absorption coefficient α [dB/m] of a pure tone of `frequency_hz`, for a validated value:
    /// ISO 9613-1 equation (5) with the relaxation frequencies of equations (3) and (4), the molar
    /// concentration of water vapour h = h_r·(p_sat/p_r)/(p_a/p_r) from the saturation pressure of
    /// Annex B, p_sat/p_r = 10^C, C = −6.8346·(T₀₁/T)^1.261 + 4.6151.
    pub fn coefficient_db_per_m(&self, frequency_hz: f64) -> f64 {
        let t = self.temperature_c + 273.15;
        let p_rel = self.pressure_kpa / REFERENCE_PRESSURE_KPA;
        let t_rel = t / REFERENCE_TEMPERATURE_K;
        let saturation_rel = 10f64.powf(-6.8346 * (TRIPLE_POINT_K / t).powf(1.261) + 4.6151);
        // Molar concentration of water vapour [%].
        let h = self.relative_humidity_pct * saturation_rel / p_rel;
        let fr_oxygen = p_rel * (24.0 + 4.04e4 * h * (0.02 + h) / (0.391 + h));
        let fr_nitrogen =
            p_rel * t_rel.powf(-0.5) * (9.0 + 280.0 * h * (-4.170 * (t_rel.powf(-1.0 / 3.0) - 1.0)).exp());
        let f2 = frequency_hz * frequency_hz;
        let classical = 1.84e-11 / p_rel * t_rel.sqrt();
        let oxygen = 0.01275 * (-2239.1 / t).exp() / (fr_oxygen + f2 / fr_oxygen);
        let nitrogen = 0.1068 * (-3352.0 / t).exp() / (fr_nitrogen + f2 / fr_nitrogen);
        8.686 * f2 * (classical + t_rel.powf(-2.5) * (oxygen + nitrogen))
    }

    /// Factor on the pressure amplitude of a tone of `frequency_hz` after `distance_m` of path,
    /// 10^(−α·r/20).
    pub fn amplitude_factor(&self, frequency_hz: f64, distance_m: f64) -> f64 {
        10f64.powf(-self.coefficient_db_per_m(frequency_hz) * distance_m / 20.0)
    }
}

/// Ground impedance model: both are one-parameter empirical fits in the flow resistivity σ of a
/// semi-infinite porous medium, taken as the surface impedance of a locally reacting ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ImpedanceModel {
    /// Delany & Bazley (1970), the default of outdoor prediction schemes (Nord2000, Harmonoise).
    #[default]
    DelanyBazley,
    /// Miki (1990), a refit of the same data whose real part stays positive at low f/σ.
    Miki,
}

/// A flat ground z = height_m (local frame, z up): hard when flow_resistivity is None.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Ground {
    /// Height of the ground plane in the local frame [m].
    pub height_m: f64,
    /// Effective flow resistivity σ [kPa·s/m²] (= cgs rayl/cm), positive; `None` (the default)
    /// for an acoustically hard ground. Typical: 10–50 forest floor, 150–300 grass, 20 000+ asphalt.
    #[serde(default)]
    pub flow_resistivity_kpa_s_m2: Option<f64>,
    /// How the impedance follows from σ (default Delany–Bazley).
    #[serde(default)]
    pub model: ImpedanceModel,
}

impl Ground {
    /// Ok when the height is finite and a flow resistivity, if any, is finite and positive.
    pub fn validate(&self) -> Result<(), PropagationError> {
        if !self.height_m.is_finite() {
            return Err(PropagationError::Ground(format!("height {} m is not finite", self.height_m)));
        }
        match self.flow_resistivity_kpa_s_m2 {
            Some(sigma) if !(sigma.is_finite() && sigma > 0.0) => {
                Err(PropagationError::Ground(format!("flow resistivity {sigma} kPa s/m² is not positive and finite")))
            }
            _ => Ok(()),
        }
    }

    /// Image of `point_m` through the ground plane.
    pub fn mirror(&self, point_m: Vector3<f64>) -> Vector3<f64> {
        Vector3::new(point_m.x, point_m.y, 2.0 * self.height_m - point_m.z)
    }

    /// Normalised specific surface impedance Z/(ρc) in the e^{+iωt} convention; None when hard.
    /// Needs `frequency_hz > 0`.
    ///
    /// With X = f/σ (σ in kPa·s/m²), as given for e^{−iωt} by Attenborough, Li & Horoshenkov,
    /// *Predicting Outdoor Sound* (2007), and conjugated here:
    /// - Delany–Bazley: Z = 1 + 9.08·X^−0.75 − i·11.9·X^−0.73 (Delany & Bazley, Appl. Acoust. 3,
    ///   105–116, 1970, refitted to X in these units; python-acoustics' `impedance_delany_and_bazley`
    ///   has the same e^{+jωt} form with σ in Pa·s/m²);
    /// - Miki: Z = 1 + 5.50·X^−0.632 − i·8.43·X^−0.632 (Miki, J. Acoust. Soc. Jpn (E) 11(1), 19–24,
    ///   1990; this e^{+jωt} form with 10³f/σ, σ in Pa·s/m², is that of the APMR pages, Matelys).
    pub fn normalised_impedance(&self, frequency_hz: f64) -> Option<Complex64> {
        let x = frequency_hz / self.flow_resistivity_kpa_s_m2?;
        Some(match self.model {
            ImpedanceModel::DelanyBazley => Complex64::new(1.0 + 9.08 * x.powf(-0.75), -11.9 * x.powf(-0.73)),
            ImpedanceModel::Miki => {
                let y = x.powf(-0.632);
                Complex64::new(1.0 + 5.50 * y, -8.43 * y)
            }
        })
    }

    /// Plane-wave reflection coefficient at grazing angle ψ (angle above the ground plane), locally
    /// reacting: (sin ψ − 1/Z)/(sin ψ + 1/Z); 1 when hard. The same in either time convention.
    pub fn plane_wave_reflection(&self, frequency_hz: f64, grazing_angle_rad: f64) -> Complex64 {
        let Some(z) = self.normalised_impedance(frequency_hz) else {
            return Complex64::new(1.0, 0.0);
        };
        let (s, beta) = (grazing_angle_rad.sin(), z.inv());
        (s - beta) / (s + beta)
    }

    /// Spherical-wave reflection coefficient Q = R_p + (1 − R_p)·F(w) (boundary-loss factor,
    /// numerical distance w from the image path length r₂ and wavenumber k = 2πf/c), e^{+iωt};
    /// 1 when hard.
    ///
    /// F(w) = 1 + i√π·w·[`faddeeva`](w) with the saddle-point numerical distance
    /// w² = −i·k·r₂·(1 + β sin ψ − √(1 − β²) cos ψ), β = 1/Z, and w the root with Re w ≤ 0: the
    /// conjugate-convention image (w ↦ −w̄) of the e^{−iωt} root ½(1 + i)√(k r₂)(sin ψ + β) near
    /// grazing, on which the published F is defined.
    ///
    /// # Reference
    /// Attenborough, Li & Horoshenkov, *Predicting Outdoor Sound* (2007), ch. 2 (Weyl–Van der Pol
    /// solution); Chien & Soroka, J. Sound Vib. 43, 9–20 (1975) for the exact numerical distance,
    /// the form python-acoustics' `numerical_distance` uses.
    pub fn spherical_reflection(
        &self,
        frequency_hz: f64,
        speed_of_sound_m_s: f64,
        image_path_m: f64,
        grazing_angle_rad: f64,
    ) -> Complex64 {
        let Some(z) = self.normalised_impedance(frequency_hz) else {
            return Complex64::new(1.0, 0.0);
        };
        let one = Complex64::new(1.0, 0.0);
        let beta = z.inv();
        let (s, c) = grazing_angle_rad.sin_cos();
        let r_p = (s - beta) / (s + beta);
        let k = TAU * frequency_hz / speed_of_sound_m_s;
        // 1 − √(1 − β²)·cos ψ rewritten without the cancellation it suffers near grazing over a
        // hard ground (small β and ψ).
        let root = (one - beta * beta).sqrt();
        let shape = 2.0 * (0.5 * grazing_angle_rad).sin().powi(2) + c * beta * beta / (one + root) + beta * s;
        // Passive ground (Re β > 0, Im β > 0): arg(shape) ∈ (0, π), so arg(w²) ∈ (−π/2, π/2), well
        // off the principal root's branch cut.
        let w = -(Complex64::new(0.0, -k * image_path_m) * shape).sqrt();
        let f = one + Complex64::new(0.0, PI.sqrt()) * w * faddeeva(w);
        r_p + (one - r_p) * f
    }
}

/// Terms of Weideman's rational series.
const WEIDEMAN_N: usize = 40;

/// The Faddeeva function w(z) = e^{−z²} erfc(−iz), for the boundary-loss factor (hand-written: no
/// maintained Rust crate offers the complex error function).
///
/// Weideman's rational expansion with N = 40 terms in the upper half-plane, and
/// w(z) = 2e^{−z²} − w(−z) below it. Against `scipy.special.wofz` the relative error is below
/// 2e-14 for Im z ≥ 0 and below 1e-12 elsewhere for |z| ≤ 100 (there the rounding of z² in e^{−z²}
/// dominates); where e^{−z²} overflows (Im z ≪ −|Re z|) the result is not finite.
///
/// # Reference
/// J. A. C. Weideman, "Computation of the complex error function", SIAM J. Numer. Anal. 31(5),
/// 1497–1518 (1994), the `cef` algorithm.
pub fn faddeeva(z: Complex64) -> Complex64 {
    if z.im < 0.0 {
        return 2.0 * (-z * z).exp() - faddeeva(-z);
    }
    let (a, l) = weideman_coefficients();
    let l = Complex64::new(*l, 0.0);
    let iz = Complex64::new(-z.im, z.re);
    let zz = (l + iz) / (l - iz);
    let p = a.iter().rev().fold(Complex64::new(0.0, 0.0), |acc, &an| acc * zz + an);
    2.0 * p / ((l - iz) * (l - iz)) + (1.0 / PI.sqrt()) / (l - iz)
}

/// Weideman's coefficients a_1..a_N (a_n multiplies Z^{n−1}) and his scale L = √(N/√2): the
/// cosine transform of e^{−t²}(L² + t²) sampled at t = L·tan(kπ/2M), M = 2N.
fn weideman_coefficients() -> &'static ([f64; WEIDEMAN_N], f64) {
    static COEFFICIENTS: OnceLock<([f64; WEIDEMAN_N], f64)> = OnceLock::new();
    COEFFICIENTS.get_or_init(|| {
        let m = 2 * WEIDEMAN_N;
        let l = (WEIDEMAN_N as f64 / 2f64.sqrt()).sqrt();
        let sample = |k: usize| {
            let t = l * (k as f64 * PI / (2 * m) as f64).tan();
            (-t * t).exp() * (l * l + t * t)
        };
        let mut a = [0.0; WEIDEMAN_N];
        for (i, an) in a.iter_mut().enumerate() {
            let n = (i + 1) as f64;
            // The samples are even in k and vanish at k = ±M (t → ∞).
            let sum: f64 = (1..m).map(|k| sample(k) * (PI * k as f64 * n / m as f64).cos()).sum();
            *an = (sample(0) + 2.0 * sum) / (2 * m) as f64;
        }
        (a, l)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn air() -> Absorption {
        Absorption { temperature_c: 20.0, relative_humidity_pct: 70.0, pressure_kpa: 101.325 }
    }

    fn grass(model: ImpedanceModel) -> Ground {
        Ground { height_m: 0.0, flow_resistivity_kpa_s_m2: Some(200.0), model }
    }

    /// The values quoted for ISO 9613-1 at 20 °C, 70 %, 101.325 kPa, 4.98 dB/km at 1 kHz and
    /// 0.335 dB/km at 125 Hz, to half a unit of their last digit (the formulas give 4.9778 and
    /// 0.33499).
    #[test]
    fn absorption_matches_the_standard_table() {
        let a = air();
        assert!((1e3 * a.coefficient_db_per_m(1000.0) - 4.98).abs() < 0.005);
        assert!((1e3 * a.coefficient_db_per_m(125.0) - 0.335).abs() < 0.0005);
    }

    /// Exact identity of the definition, to rounding (1e-14 relative).
    #[test]
    fn amplitude_factor_is_the_decibel_loss() {
        let a = air();
        for (f, r) in [(125.0, 10.0), (1000.0, 300.0), (8000.0, 2500.0)] {
            let expected = 10f64.powf(-a.coefficient_db_per_m(f) * r / 20.0);
            assert!((a.amplitude_factor(f, r) - expected).abs() <= 1e-14 * expected);
        }
        assert_eq!(a.amplitude_factor(1000.0, 0.0), 1.0);
    }

    #[test]
    fn absorption_validation() {
        assert_eq!(air().validate(), Ok(()));
        for bad in [
            Absorption { temperature_c: -61.0, ..air() },
            Absorption { temperature_c: f64::NAN, ..air() },
            Absorption { relative_humidity_pct: 0.0, ..air() },
            Absorption { relative_humidity_pct: 100.5, ..air() },
            Absorption { pressure_kpa: 0.0, ..air() },
            Absorption { pressure_kpa: f64::INFINITY, ..air() },
        ] {
            assert!(matches!(bad.validate(), Err(PropagationError::Absorption(_))), "{bad:?}");
        }
    }

    #[test]
    fn ground_validation_and_serde() {
        assert_eq!(grass(ImpedanceModel::Miki).validate(), Ok(()));
        for bad in [
            Ground { height_m: f64::NAN, ..grass(ImpedanceModel::Miki) },
            Ground { flow_resistivity_kpa_s_m2: Some(0.0), ..grass(ImpedanceModel::Miki) },
            Ground { flow_resistivity_kpa_s_m2: Some(f64::NAN), ..grass(ImpedanceModel::Miki) },
        ] {
            assert!(matches!(bad.validate(), Err(PropagationError::Ground(_))), "{bad:?}");
        }
        let hard: Ground = serde_json::from_str(r#"{"height_m": -1.5}"#).unwrap();
        assert_eq!(
            hard,
            Ground { height_m: -1.5, flow_resistivity_kpa_s_m2: None, model: ImpedanceModel::DelanyBazley }
        );
        let soft: Ground =
            serde_json::from_str(r#"{"height_m": 0, "flow_resistivity_kpa_s_m2": 200, "model": "miki"}"#).unwrap();
        assert_eq!(soft, grass(ImpedanceModel::Miki));
        assert!(serde_json::from_str::<Ground>(r#"{"height_m": 0, "sigma": 1}"#).is_err());
    }

    /// Exact: reflecting twice returns the point (to rounding of 2h − z, 1e-15 m).
    #[test]
    fn mirror_twice_is_the_identity() {
        let g = Ground { height_m: 1.25, ..grass(ImpedanceModel::DelanyBazley) };
        let p = Vector3::new(3.0, -4.0, 7.5);
        let image = g.mirror(p);
        assert_eq!(image, Vector3::new(3.0, -4.0, -5.0));
        assert!((g.mirror(image) - p).norm() < 1e-15);
    }

    #[test]
    fn hard_ground_reflects_fully() {
        let g = Ground { height_m: 0.0, flow_resistivity_kpa_s_m2: None, model: ImpedanceModel::Miki };
        assert_eq!(g.normalised_impedance(500.0), None);
        assert_eq!(g.plane_wave_reflection(500.0, 0.1), Complex64::new(1.0, 0.0));
        assert_eq!(g.spherical_reflection(500.0, 343.0, 30.0, 0.0), Complex64::new(1.0, 0.0));
    }

    /// Passive e^{+iωt} ground: Re Z > 1 and Im Z < 0, both models, over f/σ from 1e-3 to 10.
    /// The sign is that of a rigid-frame porous medium's low-frequency limit: its effective
    /// density tends to σ/(iω), so Z ∝ (iω)^(−1/2), phase −45°.
    #[test]
    fn porous_impedance_has_the_e_plus_i_omega_t_sign() {
        for model in [ImpedanceModel::DelanyBazley, ImpedanceModel::Miki] {
            for f in [0.2, 10.0, 200.0, 2000.0] {
                let z = grass(model).normalised_impedance(f).unwrap();
                assert!(z.re > 1.0 && z.im < 0.0, "{model:?} {f} Hz: {z}");
            }
        }
    }

    /// Normal incidence: (Z − 1)/(Z + 1) to 1e-14; grazing: −1 to 1e-14; 1e-6 rad above grazing
    /// within 1e-4 of −1 (the coefficient departs linearly, by about 2ψZ).
    #[test]
    fn plane_wave_reflection_limits() {
        for model in [ImpedanceModel::DelanyBazley, ImpedanceModel::Miki] {
            let g = grass(model);
            let z = g.normalised_impedance(500.0).unwrap();
            let normal = g.plane_wave_reflection(500.0, PI / 2.0);
            assert!((normal - (z - 1.0) / (z + 1.0)).norm() < 1e-14);
            assert!((g.plane_wave_reflection(500.0, 0.0) + 1.0).norm() < 1e-14);
            assert!((g.plane_wave_reflection(500.0, 1e-6) + 1.0).norm() < 1e-4);
        }
    }

    /// Grazing: R_p = −1, so Q = −1 + 2F(w) exactly, w² = −i k r₂ (1 − √(1 − β²)); checked to
    /// 1e-13 with F written out independently of `spherical_reflection`.
    #[test]
    fn spherical_reflection_at_grazing_is_the_boundary_loss_factor() {
        let g = grass(ImpedanceModel::DelanyBazley);
        for (f, r2) in [(100.0, 10.0), (500.0, 50.0), (2000.0, 300.0)] {
            let beta = g.normalised_impedance(f).unwrap().inv();
            let k = TAU * f / 343.0;
            let w = -(Complex64::new(0.0, -k * r2) * (1.0 - (1.0 - beta * beta).sqrt())).sqrt();
            let big_f = 1.0 + Complex64::new(0.0, PI.sqrt()) * w * faddeeva(w);
            let q = g.spherical_reflection(f, 343.0, r2, 0.0);
            assert!((q - (2.0 * big_f - 1.0)).norm() < 1e-13, "{f} Hz, {r2} m: {q}");
        }
    }

    /// Normal incidence far away: F(w) ~ −1/(2w²) with |w|² = k r₂ |1 + β|, so Q → R_p; at
    /// k r₂ ≈ 1.8e5 (5 kHz, 2 km) within 1e-5 of R_p, and the gap shrinks like 1/(k r₂).
    #[test]
    fn spherical_reflection_tends_to_the_plane_wave_one() {
        for model in [ImpedanceModel::DelanyBazley, ImpedanceModel::Miki] {
            let g = grass(model);
            let r_p = g.plane_wave_reflection(5000.0, PI / 2.0);
            let near = (g.spherical_reflection(5000.0, 343.0, 200.0, PI / 2.0) - r_p).norm();
            let far = (g.spherical_reflection(5000.0, 343.0, 2000.0, PI / 2.0) - r_p).norm();
            assert!(far < 1e-5, "{model:?}: {far}");
            assert!((near / far - 10.0).abs() < 0.01, "{model:?}: {near} / {far}");
        }
    }

    /// The conjugate convention, by hand: the e^{−iωt} formulas of Attenborough et al. (Z̄,
    /// w⁻ = +√(i k r₂ (…)), F⁻ = 1 + i√π w⁻ w(w⁻)) give the conjugate of Q, to 1e-13.
    #[test]
    fn spherical_reflection_is_the_conjugate_of_the_published_e_minus_i_omega_t_form() {
        let g = grass(ImpedanceModel::Miki);
        let (f, c, r2, psi) = (300.0, 340.0, 40.0, 0.05_f64);
        let beta = g.normalised_impedance(f).unwrap().conj().inv();
        let k = TAU * f / c;
        let rp = (psi.sin() - beta) / (psi.sin() + beta);
        let shape = 1.0 + beta * psi.sin() - (1.0 - beta * beta).sqrt() * psi.cos();
        let w = (Complex64::new(0.0, k * r2) * shape).sqrt();
        let big_f = 1.0 + Complex64::new(0.0, PI.sqrt()) * w * faddeeva(w);
        let q_published = rp + (1.0 - rp) * big_f;
        let q = g.spherical_reflection(f, c, r2, psi);
        assert!((q - q_published.conj()).norm() < 1e-13, "{q} vs {}", q_published.conj());
        // Near grazing w⁻ is close to its small-angle form ½(1 + i)√(k r₂)(sin ψ + β).
        let approx = Complex64::new(0.5, 0.5) * (k * r2).sqrt() * (psi.sin() + beta);
        assert!((w - approx).norm() < 0.05 * approx.norm(), "{w} vs {approx}");
    }

    /// Closed forms: w(0) = 1 and, on the imaginary axis, w(iy) = e^{y²} erfc(y) (libm erfc,
    /// about 1e-15); symmetry w(−z̄) = conj w(z) across the branch used below the axis; 1e-13.
    #[test]
    fn faddeeva_closed_forms() {
        assert!((faddeeva(Complex64::new(0.0, 0.0)) - 1.0).norm() < 1e-14);
        for y in [0.1_f64, 1.0, 3.0] {
            let expected = (y * y).exp() * libm::erfc(y);
            assert!((faddeeva(Complex64::new(0.0, y)).re - expected).abs() < 1e-13 * expected);
        }
        for z in [Complex64::new(1.5, -0.7), Complex64::new(-4.0, 2.0), Complex64::new(0.3, -3.0)] {
            let (a, b) = (faddeeva(-z.conj()), faddeeva(z).conj());
            assert!((a - b).norm() < 1e-13 * b.norm(), "{z}");
        }
    }
}
