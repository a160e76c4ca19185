"""Faddeeva function reference values w(z) = exp(-z²)·erfc(-iz) for rotorphase's tests.

Values from scipy.special.wofz (SciPy, BSD-3-Clause; it wraps S. G. Johnson's Faddeeva package,
MIT). Run from this folder: `python generate.py > reference.csv` (see README.md).
"""

import numpy as np
from scipy.special import wofz

MODULI = [0.01, 0.03, 0.1, 0.3, 0.7, 1.0, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0, 20.0, 30.0, 50.0, 100.0]
# All four quadrants, both axes and rays close to the real axis.
ANGLES_DEG = [0, 0.5, 10, 30, 45, 60, 80, 90, 100, 135, 170, 179.5, 180, 190, 225, 260, 270,
              280, 315, 350, 359.5]

print("re_z,im_z,re_w,im_w")
for r in MODULI:
    for a in ANGLES_DEG:
        z = r * np.exp(1j * np.radians(a))
        with np.errstate(over="ignore", invalid="ignore"):
            w = wofz(z)
        # Deep in the lower half-plane exp(-z²) overflows; such points are left out.
        if not (np.isfinite(w.real) and np.isfinite(w.imag) and abs(w) < 1e300):
            continue
        print(",".join(repr(float(v)) for v in (z.real, z.imag, w.real, w.imag)))
