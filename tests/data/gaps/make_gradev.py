#!/usr/bin/env python3
"""The reference for gyrolab's gap-aware Allan deviation on angle (phase) input.

Writes `phase_gaps.csv` (t,angle at 1 Hz, the rows of the missing phase points absent: several
short holes and one long one) and `gradev.json`: allantools' gap-resistant overlapping ADEV
(`gradev`) of the same phase with NaN at the missing points, at octave tau. Only the deviation
and the term count are compared (gradev's interval assumes a noise type given by hand).

    pip install allantools==2024.6 numpy
    python3 tests/data/gaps/make_gradev.py
"""
import json
import os

import allantools
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
rng = np.random.default_rng(20261220)
n = 3000
# white FM plus random-walk FM, integrated to phase, plus a frequency offset
y = 1e-3 + rng.normal(0.0, 1.0, n) + np.cumsum(rng.normal(0.0, 0.02, n))
x = np.concatenate([[0.0], np.cumsum(y)])  # n + 1 phase points, rate 1 Hz
present = np.ones(n + 1, dtype=bool)
for a, b in [(200, 201), (777, 780), (1500, 1502), (1900, 2300), (2650, 2657)]:
    present[a:b] = False
with open(os.path.join(HERE, "phase_gaps.csv"), "w") as f:
    f.write("t,angle\n")
    for k in np.flatnonzero(present):
        f.write(f"{k:d},{float(x[k])!r}\n")
xn = np.where(present, x, np.nan)
ms = [2**j for j in range(0, 10)]
taus, dev, _err, ns = allantools.gradev(xn, rate=1.0, data_type="phase", taus=[float(m) for m in ms])
out = {
    "tool": f"allantools {allantools.__version__}, numpy {np.__version__}",
    "rate_hz": 1.0,
    "points": [
        {"m": int(round(t)), "dev": float(d), "n": int(c)}
        for t, d, c in zip(taus, dev, ns)
    ],
}
with open(os.path.join(HERE, "gradev.json"), "w") as f:
    json.dump(out, f, indent=1)
    f.write("\n")
print(out["tool"], len(out["points"]), "points")
