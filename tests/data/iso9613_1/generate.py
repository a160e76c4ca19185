"""ISO 9613-1:1993 pure-tone absorption reference table for rotorphase's tests.

Uses python-acoustics (PyPI `acoustics` 0.2.6, BSD-3-Clause), an implementation independent of
rotorphase's. Run from this folder: `python generate.py > reference.csv` (see README.md for the
environment).
"""

import numpy as np
from acoustics.standards import iso_9613_1_1993 as iso

P_REF_KPA = 101.325
T_REF_K = 293.15

# Exact base-10 one-third-octave mid-band frequencies 1000·10^(k/10), 50 Hz to 10 kHz.
FREQUENCIES_HZ = 1000.0 * 10.0 ** (np.arange(-13, 11) / 10.0)
TEMPERATURES_C = [0.0, 10.0, 20.0, 30.0]
HUMIDITIES_PCT = [10.0, 30.0, 50.0, 70.0, 100.0]
PRESSURES_KPA = [101.325, 90.0, 80.0]

print("temperature_c,relative_humidity_pct,pressure_kpa,frequency_hz,alpha_db_per_km")
for p in PRESSURES_KPA:
    for t_c in TEMPERATURES_C:
        t = t_c + 273.15
        for rh in HUMIDITIES_PCT:
            h = iso.molar_concentration_water_vapour(rh, iso.saturation_pressure(t), p)
            fr_o = iso.relaxation_frequency_oxygen(p, h)
            fr_n = iso.relaxation_frequency_nitrogen(p, t, h)
            for f in FREQUENCIES_HZ:
                alpha = iso.attenuation_coefficient(p, t, P_REF_KPA, T_REF_K, fr_n, fr_o, f)
                print(f"{t_c:g},{rh:g},{p:g},{f:.10g},{1000.0 * alpha:.10g}")
