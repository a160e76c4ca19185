//! Induced inflow: Glauert momentum per annulus with Prandtl tip and root loss, and the first-harmonic
//! skew of the Pitt–Peters steady model.
//!
//! Model (velocities positive down through the disc):
//! v(r, ψ) = v₀(r) − k_x·(r/R)·v̄·cos(ψ − β), where v₀(r) balances the annulus thrust of the blade
//! elements against Glauert's momentum thrust dT = 4π·ρ·r·F·v₀·V′ dr,
//! V′ = √(V_∥² + (V_z + v₀)²); v̄ is the area mean of v₀ over the blade annulus; β is the in-plane
//! direction of flight; k_x = 15π/32·tan(χ/2) with the wake skew χ = atan(μ/λ). The harmonic is
//! largest downstream (ψ − β = 180°), as in Pitt–Peters. Pitt–Peters is the default because its
//! k_x follows from actuator-disc theory without empirical terms; Drees (with its lateral
//! k_y = −2μ, applied in the rotation sense so a cw rotor stays the mirror image) is the
//! alternative (`bemt::SkewModel`).
//!
//! # Reference
//! Glauert, ARC R&M 1111 (1926); Prandtl in Betz, *Schraubenpropeller mit geringstem Energieverlust*
//! (1919); Pitt & Peters, Vertica 5 (1981) 21–34; Leishman, *Principles of Helicopter
//! Aerodynamics* 2nd ed. (2006), §3.5 (BEMT with tip loss) and §10.1.3 (linear inflow models).

use std::f64::consts::{FRAC_PI_2, PI};

/// Prandtl loss factor F = F_tip·F_root at `r_over_radius` for `blade_count` blades with the root
/// of the lifting blade at `root_cutout`, given the axial inflow angle `sin_phi` = sin(atan(U_P/Ωr)).
///
/// Returns 1 when the inflow is not downward (no helical wake to lose lift to).
pub fn prandtl_loss(blade_count: usize, r_over_radius: f64, root_cutout: f64, sin_phi: f64) -> f64 {
    if sin_phi <= 1e-9 {
        return 1.0;
    }
    let half_b = blade_count as f64 / 2.0;
    let f = |gap: f64| {
        let e = (-half_b * gap / (r_over_radius * sin_phi)).exp();
        2.0 / PI * e.clamp(0.0, 1.0).acos()
    };
    f(1.0 - r_over_radius) * f(r_over_radius - root_cutout)
}

/// Pitt–Peters longitudinal inflow gradient k_x = 15π/32·tan(χ/2) for advance ratio `mu` and total
/// inflow ratio `lambda` (both over Ω·R); χ = atan2(μ, λ) limited to 90° (edgewise).
pub fn pitt_peters_kx(mu: f64, lambda: f64) -> f64 {
    let chi = mu.abs().atan2(lambda.max(0.0)).min(FRAC_PI_2);
    15.0 * PI / 32.0 * (chi / 2.0).tan()
}

/// Glauert momentum thrust per unit span of an annulus [N/m] at radius `r_m` with loss factor `f`,
/// mean induced velocity `v_m_s` (positive down), edgewise speed `v_par_m_s` and axial climb speed
/// `v_z_m_s`.
pub fn momentum_thrust_per_span(density_kg_m3: f64, r_m: f64, f: f64, v_m_s: f64, v_par_m_s: f64, v_z_m_s: f64) -> f64 {
    let resultant = (v_par_m_s * v_par_m_s + (v_z_m_s + v_m_s).powi(2)).sqrt();
    4.0 * PI * density_kg_m3 * r_m * f * v_m_s * resultant
}

/// Root of a decreasing function `h` near `guess`: bracket by expanding steps of `step`, then the
/// Illinois variant of regula falsi until the bracket is narrower than `tol`.
///
/// Returns `None` if no sign change is found within `limit` of the guess or after `max_evals`.
///
/// # Reference
/// Dowell & Jarratt, BIT 11 (1971) 168–174 (the Illinois method).
pub fn solve_decreasing(
    mut h: impl FnMut(f64) -> f64,
    guess: f64,
    step: f64,
    tol: f64,
    limit: f64,
    max_evals: usize,
) -> Option<f64> {
    let mut evals = 1;
    let h0 = h(guess);
    if h0 == 0.0 {
        return Some(guess);
    }
    let dir = if h0 > 0.0 { 1.0 } else { -1.0 };
    let (mut a, mut fa) = (guess, h0);
    let mut s = step;
    let (mut b, mut fb);
    loop {
        b = guess + dir * s;
        fb = h(b);
        evals += 1;
        if fb == 0.0 {
            return Some(b);
        }
        if fb.signum() != fa.signum() {
            break;
        }
        a = b;
        fa = fb;
        s *= 2.0;
        if s > limit || evals >= max_evals {
            return None;
        }
    }
    // Illinois: halve the retained end's value when the same end is kept twice.
    let mut side = 0;
    while (b - a).abs() > tol {
        if evals >= max_evals {
            return None;
        }
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = h(c);
        evals += 1;
        if fc == 0.0 {
            return Some(c);
        }
        if fc.signum() == fb.signum() {
            b = c;
            fb = fc;
            if side == -1 {
                fa /= 2.0;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb /= 2.0;
            }
            side = 1;
        }
    }
    Some((a * fb - b * fa) / (fb - fa))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// F → 0 at the tip and root, → 1 mid-span for small inflow; F(r) for B = 2, λ = 0.05 at
    /// r = 0.9: exp(−1·0.1/0.05) → F_tip = 2/π·acos(e^−2) = 0.9138 (hand value, 1e-4).
    #[test]
    fn prandtl_values() {
        let sin_phi = 0.05 / 0.9;
        let f = prandtl_loss(2, 0.9, 0.0, sin_phi);
        let tip = 2.0 / PI * (-2f64).exp().acos();
        assert!((f - tip * 1.0).abs() < 1e-4, "{f}");
        assert!(prandtl_loss(2, 1.0, 0.3, 0.1) < 1e-12);
        assert!(prandtl_loss(2, 0.3, 0.3, 0.1) < 1e-12);
        assert_eq!(prandtl_loss(2, 0.6, 0.3, -0.1), 1.0);
    }

    /// k_x: 0 in hover, 15π/32 edgewise (χ = 90°), 15π/32·tan(22.5°) at μ = λ (1e-12).
    #[test]
    fn kx_limits() {
        assert_eq!(pitt_peters_kx(0.0, 0.05), 0.0);
        assert!((pitt_peters_kx(0.2, 0.0) - 15.0 * PI / 32.0).abs() < 1e-12);
        let mid = 15.0 * PI / 32.0 * (PI / 8.0).tan();
        assert!((pitt_peters_kx(0.1, 0.1) - mid).abs() < 1e-12);
    }

    /// Illinois finds √2 of 2 − x² from a far guess to 1e-12.
    #[test]
    fn root_finder() {
        let r = solve_decreasing(|x| 2.0 - x * x, 0.1, 0.05, 1e-13, 100.0, 200).unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-12);
        assert!(solve_decreasing(|_| 1.0, 0.0, 0.1, 1e-9, 10.0, 100).is_none());
    }
}
