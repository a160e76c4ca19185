"""Ground impedance and reflection coefficient references for rotorphase's tests.

The formulas are written here as published, in the e^{-iωt} convention of outdoor acoustics
(Attenborough, Li & Horoshenkov, "Predicting Outdoor Sound", 2007), and only the final values are
conjugated into rotorphase's e^{+iωt} convention. Independent checks run before anything is printed:
- Delany–Bazley against python-acoustics (PyPI `acoustics` 0.2.6, BSD-3-Clause,
  `acoustics.reflection.impedance_delany_and_bazley`, e^{+jωt}, σ in Pa·s/m²);
- Miki against the e^{+jωt} form of the APMR pages (Matelys, "Delany-Bazley-Miki model"), σ in Pa·s/m²;
- the numerical distance and boundary-loss factor against python-acoustics'
  `numerical_distance` and its expression for F (its `reflection_factor_spherical_wave` itself
  returns R·(1 − R)·F, a misprint of R + (1 − R)·F, and is not used).
Run from this folder: `python generate.py` writes impedance.csv and spherical.csv (see README.md).
"""

import numpy as np
from scipy.special import erfc, wofz
from acoustics import reflection as pa


def delany_bazley(f, sigma_kpa):
    """Z/(ρc), e^{-iωt}, σ in kPa·s/m²: 1 + 9.08 (f/σ)^-0.75 + i 11.9 (f/σ)^-0.73."""
    x = f / sigma_kpa
    return 1.0 + 9.08 * x**-0.75 + 1j * 11.9 * x**-0.73


def miki(f, sigma_kpa):
    """Z/(ρc), e^{-iωt}, σ in kPa·s/m²: 1 + 5.50 (f/σ)^-0.632 + i 8.43 (f/σ)^-0.632."""
    x = f / sigma_kpa
    return 1.0 + 5.50 * x**-0.632 + 1j * 8.43 * x**-0.632


MODELS = {"delany-bazley": delany_bazley, "miki": miki}


def spherical(z, k, r2, psi):
    """Q = R_p + (1 − R_p) F(w), e^{-iωt}; ψ grazing angle, r₂ image path, k wavenumber."""
    beta = 1.0 / z
    s, c = np.sin(psi), np.cos(psi)
    rp = (s - beta) / (s + beta)
    # Exact saddle-point numerical distance, w² = i k r₂ (1 − cos(θ − θ_p)), θ = π/2 − ψ from the
    # normal and cos θ_p = −β; for a passive ground its argument lies in (0, π/2), so the principal
    # root is the one continuous with the grazing approximation ½(1 + i)√(k r₂)(sin ψ + β).
    w = np.sqrt(1j * k * r2 * (1.0 + beta * s - np.sqrt(1.0 - beta**2) * c))
    f = 1.0 + 1j * np.sqrt(np.pi) * w * wofz(w)
    return rp + (1.0 - rp) * f, w, f


def close(a, b, tol):
    assert abs(a - b) <= tol * abs(b), (a, b)


FREQUENCIES_HZ = [50.0, 200.0, 1000.0, 4000.0]
SIGMAS_KPA = [20.0, 200.0, 2000.0, 20000.0]

with open("impedance.csv", "w") as out:
    out.write("model,frequency_hz,flow_resistivity_kpa_s_m2,re_z,im_z\n")
    for name, model in MODELS.items():
        for f in FREQUENCIES_HZ:
            for sigma in SIGMAS_KPA:
                z = np.conj(model(f, sigma))  # into e^{+iωt}
                if name == "delany-bazley":
                    close(z, pa.impedance_delany_and_bazley(f, 1000.0 * sigma), 1e-12)
                else:
                    x = 1e3 * f / (1000.0 * sigma)
                    close(z, 1.0 + 5.50 * x**-0.632 - 1j * 8.43 * x**-0.632, 1e-12)
                out.write(f"{name},{f!r},{sigma!r},{float(z.real)!r},{float(z.imag)!r}\n")

C_M_S = 343.0
with open("spherical.csv", "w") as out:
    out.write("model,frequency_hz,flow_resistivity_kpa_s_m2,speed_of_sound_m_s,image_path_m,"
              "grazing_angle_deg,re_q,im_q\n")
    for name, model in MODELS.items():
        for f in [100.0, 500.0, 2000.0]:
            for sigma in [50.0, 300.0]:
                for r2 in [5.0, 50.0, 300.0]:
                    for psi_deg in [0.0, 2.0, 10.0, 45.0, 90.0]:
                        psi = np.radians(psi_deg)
                        k = 2.0 * np.pi * f / C_M_S
                        zm = model(f, sigma)
                        q, w, ff = spherical(zm, k, r2, psi)
                        # python-acoustics, e^{+jωt}, angle from the normal; its F(w) is
                        # the conjugate of ours evaluated at −w̄.
                        w_pa = pa.numerical_distance(np.conj(zm), np.pi / 2 - psi, r2, k)
                        close(w_pa, np.conj(w), 1e-12)
                        with np.errstate(all="ignore"):
                            f_pa = 1.0 - 1j * np.sqrt(np.pi) * w_pa * np.exp(-w_pa**2) * erfc(1j * w_pa)
                        if np.isfinite(f_pa) and abs(w) < 5:
                            close(f_pa, np.conj(ff), 1e-8)
                        q = np.conj(q)  # into e^{+iωt}
                        out.write(f"{name},{f!r},{sigma!r},{C_M_S!r},{r2!r},{psi_deg!r},"
                                  f"{float(q.real)!r},{float(q.imag)!r}\n")
