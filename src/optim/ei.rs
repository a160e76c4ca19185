//! Expected improvement for minimisation in its logarithmic form, accurate where EI itself
//! underflows (far from the incumbent), so an infill search still sees a gradient there.
//!
//! # Reference
//! Jones, Schonlau & Welch (1998), Efficient global optimization of expensive black-box functions,
//! J. Global Optim. 13, eq. 15; Ament, Daulton, Eriksson, Balandat & Bakshy (2023), Unexpected
//! improvements to expected improvement for Bayesian optimization, NeurIPS, eq. 9 (log h).

use std::f64::consts::{PI, SQRT_2};

/// Scaled complementary error function e^{x²}·erfc(x), to ≈ 1e-13 relative.
pub fn erfcx(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 * (x * x).exp() - erfcx(-x);
    }
    if x < 2.0 {
        // Maclaurin series of erf; alternating terms stay below 3 for x < 2, so ≈ 1 digit is lost
        let (mut term, mut sum, x2) = (x, x, x * x);
        for n in 1..80 {
            term *= -x2 / n as f64;
            let add = term / (2 * n + 1) as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        return x2.exp() * (1.0 - 2.0 / PI.sqrt() * sum);
    }
    // Laplace continued fraction erfc(x) = e^{−x²}/√π · 1/(x + ½/(x + 1/(x + 3/2/(x + …)))),
    // evaluated backwards; 120 levels converge to rounding for x ≥ 2
    let mut t = x;
    for k in (1..=120).rev() {
        t = x + 0.5 * k as f64 / t;
    }
    1.0 / (PI.sqrt() * t)
}

/// Complementary error function from [`erfcx`].
pub fn erfc(x: f64) -> f64 {
    if x >= 0.0 { (-x * x).exp() * erfcx(x) } else { 2.0 - erfc(-x) }
}

/// Standard normal density.
pub fn norm_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * PI).sqrt()
}

/// Standard normal distribution function.
pub fn norm_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / SQRT_2)
}

/// log h(z), h(z) = φ(z) + z·Φ(z) = E[max(0, z + N(0, 1))]: finite for every finite z.
pub fn log_h(z: f64) -> f64 {
    let c1 = 0.5 * (2.0 * PI).ln();
    if z > -1.0 {
        return (norm_pdf(z) + z * norm_cdf(z)).ln();
    }
    // h = φ(z)·(1 − |z|·erfcx(|z|/√2)·√(π/2)): the bracket cancels, so take it as log1mexp
    if z > -1.0 / f64::EPSILON.sqrt() {
        let c2 = 0.5 * (PI / 2.0).ln();
        let a = (erfcx(-z / SQRT_2) * -z).ln() + c2;
        let log1mexp = if a > -std::f64::consts::LN_2 { (-a.exp_m1()).ln() } else { (-a.exp()).ln_1p() };
        return -0.5 * z * z - c1 + log1mexp;
    }
    -0.5 * z * z - c1 - 2.0 * (-z).ln()
}

/// log EI(x) for minimisation, with predictive mean and standard deviation at x and the best value
/// so far: log σ + log h((best − mean)/σ). −∞ when σ = 0 and the mean does not improve.
pub fn log_expected_improvement(mean: f64, sd: f64, best: f64) -> f64 {
    if sd <= 0.0 {
        return if mean < best { (best - mean).ln() } else { f64::NEG_INFINITY };
    }
    sd.ln() + log_h((best - mean) / sd)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// erfc against Python's math.erfc (double precision, Cody's rational fits), 1e-12 relative.
    #[test]
    fn erfc_matches_reference_values() {
        let reference = [
            (0.0, 1.0),
            (0.5, 0.4795001221869535),
            (1.9, 0.0072095707647425325),
            (2.1, 0.002979466656332984),
            (4.0, 1.541725790028002e-08),
            (10.0, 2.088487583762545e-45),
        ];
        for (x, e) in reference {
            assert!((erfc(x) / e - 1.0).abs() < 1e-12, "erfc({x}) = {} vs {e}", erfc(x));
        }
    }

    /// log h(z) against h computed directly in double precision with Python's math.erfc (to 1e-10
    /// relative in log h), and for z = −40 against the asymptotic series
    /// h ≈ φ(z)(z⁻² − 3z⁻⁴ + 15z⁻⁶ − 105z⁻⁸ + 945z⁻¹⁰) (Abramowitz & Stegun 7.1.23), to 1e-9.
    #[test]
    fn log_h_matches_reference_values() {
        let reference = [
            (0.0, -0.9189385332046727),
            (1.5, 0.42481455676225943),
            (-0.5, -1.6205162643873197),
            (-3.0, -7.869686059603037),
            (-5.0, -16.744301162661053),
        ];
        for (z, e) in reference {
            assert!(((log_h(z) - e) / e).abs() < 1e-10, "log h({z}) = {} vs {e}", log_h(z));
        }
        let z: f64 = -40.0;
        let series = -0.5 * z * z - 0.5 * (2.0 * PI).ln()
            + (z.powi(-2) - 3.0 * z.powi(-4) + 15.0 * z.powi(-6) - 105.0 * z.powi(-8) + 945.0 * z.powi(-10)).ln();
        assert!((log_h(z) - series).abs() < 1e-9, "{} vs {series}", log_h(z));
        assert!(log_h(-1e9).is_finite());
        // EI(μ = best, σ = 2) = 2·φ(0) (Jones et al. 1998 eq. 15)
        assert!((log_expected_improvement(1.0, 2.0, 1.0) - (2.0 * norm_pdf(0.0)).ln()).abs() < 1e-14);
    }
}
